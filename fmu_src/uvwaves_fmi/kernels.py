"""The precompiled kernel an FMU carries in its resources (``orchestrator/build.py``).

``resources/uvwaves_kernels.so`` holds the plant's step and outputs and the
controllers' laws as C functions (``kernels.c``, written from
``uvwaves.kernel.abi`` by the build, over numba's
code for the build machine's CPU), ``resources/uvwaves_kernels.cpu`` the CPU
flags that code needs. On a CPU with all of them the FMU runs the library and
never imports numba (start-up in a fresh process falls from about 0.6 s to
a few hundredths); elsewhere, or without the files, :func:`precompiled` is
None and the FMU compiles (or loads from the kernel cache) the same kernel
with numba. ``UVWAVES_PRECOMPILED=0`` in the environment makes it None too
(for CPU emulators such as valgrind, which report flags they cannot run).
"""

import ctypes
import os
import pathlib

from uvwaves.kernel import abi

__all__ = ["LIBRARY", "TARGET", "PrecompiledKernels", "cpu_flags", "precompiled"]

# resources/<this package>_<tag>/kernels.py -> resources/
_RESOURCES = pathlib.Path(__file__).resolve().parent.parent
#: The library's and its CPU flags' file names in an FMU's resources.
LIBRARY, TARGET = "uvwaves_kernels.so", "uvwaves_kernels.cpu"



def _data(array):
    return array.ctypes.data


class PrecompiledKernels:
    """The kernel library's functions in place of the numba kernels
    ``integrator.step``, ``body.look`` and ``laws.control`` of
    ``uvwaves.kernel``, taking the same arguments, for ``FastPlant`` and
    ``FastLaw`` (their ``kernels`` argument). Arrays must be C-contiguous
    float64 (int64 for references), as the FastPlant and FastLaw arrays are.
    """

    def __init__(self, path):
        self.path = str(path)
        self._library = ctypes.CDLL(self.path)
        self._functions = {}
        for name in abi.ENTRIES:
            function = getattr(self._library, f"uvwaves_{name}")
            function.argtypes = abi.ctypes_arguments(name)
            function.restype = ctypes.c_int64
            self._functions[name] = function

    def address(self, name):
        """The C function ``uvwaves_<name>`` (step, control, outputs) as an address."""
        return ctypes.cast(self._functions[name], ctypes.c_void_p).value

    def step(self, t, t_end, step, substeps, state, values, references, scratch, plant,
             next_base):
        return self._functions["step"](
            t, t_end, step, substeps, _data(state), _data(values), values.size,
            _data(references), _data(scratch), _data(plant.model), _data(plant.waves),
            plant.waves.shape[1], _data(plant.coefficients), _data(plant.flow),
            _data(plant.base), _data(next_base), _data(plant.work))

    def outputs(self, t, state, out, plant):
        self._functions["outputs"](t, _data(state), _data(out), _data(plant.model),
                                   _data(plant.waves), plant.waves.shape[1],
                                   _data(plant.coefficients), _data(plant.flow),
                                   _data(plant.base))

    def control(self, law, gains, values, references, n_inputs):
        return self._functions["control"](law, _data(gains), gains.size, _data(values),
                                          values.size, _data(references), n_inputs)


def cpu_flags():
    """This machine's CPU flags (``/proc/cpuinfo``), a set; empty where unknown."""
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


_loaded = []


def precompiled(resources=_RESOURCES):
    """The FMU's :class:`PrecompiledKernels`, or None where it has none or this
    CPU lacks a flag its code needs (loaded once per process)."""
    if not _loaded:
        library, target = pathlib.Path(resources) / LIBRARY, pathlib.Path(resources) / TARGET
        kernels = None
        try:
            if (os.environ.get("UVWAVES_PRECOMPILED", "1").strip() != "0" and library.exists()
                    and set(target.read_text().split()) <= cpu_flags()):
                kernels = PrecompiledKernels(library)
        except (OSError, AttributeError):   # unreadable, or not a library for this process
            kernels = None
        _loaded.append(kernels)
    return _loaded[0]
