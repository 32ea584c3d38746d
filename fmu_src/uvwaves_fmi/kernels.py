"""The precompiled kernel an FMU carries in its resources (``orchestrator/toolchain/build.py``).

``resources/uvwaves_kernels.so`` holds the plant's step and outputs and the
controllers' laws as C functions (``kernels.c``, written from
``uvwaves.kernel.abi`` by the build), over numba's code for each x86-64
level of ``abi.CPU_LEVELS``. The library runs the best level the CPU has
(CPUID), or the one ``UVWAVES_CPU`` names: a level the CPU lacks, or a name
that is no level, is refused with a message (the FMU then fails to
instantiate, naming it), never run. Where the FMU has no library, or no
level runs on this CPU, :func:`precompiled` is None and the FMU compiles (or
loads from the kernel cache) the same kernel with numba; :func:`choice`
says which in one line. ``UVWAVES_PRECOMPILED=0`` in the environment makes
it None too.
"""

import ctypes
import os
import pathlib

from uvwaves.kernel import abi

__all__ = ["KERNELS_LIBRARY", "LIBRARY", "MODEL_FILE", "PrecompiledKernels", "precompiled", "choice"]

#: The library's file name in an FMU's resources (without its suffix, and Linux's).
KERNELS_LIBRARY = abi.KERNELS_LIBRARY
LIBRARY = f"{KERNELS_LIBRARY}.so"
#: The FMU's model file in its resources: what the native library needs to run
#: it with no Python (``abi.DESCRIPTORS``' "model" records; ``bridge.model_file``).
MODEL_FILE = abi.MODEL_FILE


def _data(array):
    return array.ctypes.data


class PrecompiledKernels:
    """The kernel library's functions in place of the numba kernels
    ``integrator.step``, ``body.look``, ``body.continuous_derivative``, ``integrator.observe``, ``laws.control``,
    ``initialization.initialize`` and ``n_components`` and those of
    ``sensors`` in ``uvwaves.kernel``, taking the same arguments, for
    ``FastPlant``, ``FastLaw``, ``FastSensors`` and ``FastActuators`` (their ``kernels`` argument). Arrays must be C-contiguous
    float64 (int64 for references), as the FastPlant and FastLaw arrays are.
    """

    def __init__(self, path, requested=None):
        self.path = str(path)
        self._library = ctypes.CDLL(self.path)
        select = self._library.uvwaves_select
        select.argtypes = (ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int64)
        select.restype = ctypes.c_int
        message = ctypes.create_string_buffer(512)
        chosen = select((requested or "").encode(), message, len(message))
        if chosen < 0:
            raise abi.CpuLevelError(message.value.decode())
        level = self._library.uvwaves_level
        level.restype = ctypes.c_char_p
        #: the CPU level the library runs ("" when none runs on this CPU)
        self.level = level().decode()
        self._functions = {}
        for name in abi.ENTRIES:
            function = getattr(self._library, f"uvwaves_{name}")
            function.argtypes = abi.ctypes_arguments(name)
            function.restype = ctypes.c_int64
            self._functions[name] = function

    def address(self, name):
        """The C function ``uvwaves_<name>`` (an entry of ``abi.ENTRIES``) as an address."""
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

    def continuous_derivative(self, t, state, values, references, unit, out, plant):
        return self._functions["derivative"](
            t, _data(state), _data(values), values.size, _data(references), _data(unit),
            _data(out), _data(plant.model), _data(plant.waves), plant.waves.shape[1],
            _data(plant.coefficients), _data(plant.flow), _data(plant.base), _data(plant.work))

    def observe(self, t, state, values, references, scratch, plant):
        return self._functions["observe"](
            t, _data(state), _data(values), values.size, _data(references), _data(scratch),
            _data(plant.model), _data(plant.waves), plant.waves.shape[1],
            _data(plant.coefficients), _data(plant.flow), _data(plant.base), _data(plant.work))

    def n_components(self, parameters):
        return self._functions["components"](_data(parameters))

    def initialize(self, t, parameters, table, state, values, references, plant, work,
                   generator, report):
        return self._functions["initialize"](
            t, _data(parameters), _data(table), table.size, _data(state), _data(values),
            values.size, _data(references), _data(plant.model), _data(plant.waves),
            plant.waves.shape[1], _data(plant.coefficients), _data(plant.flow),
            _data(plant.base), _data(work), _data(generator), _data(report))

    def control(self, law, gains, values, references, n_inputs):
        return self._functions["control"](law, _data(gains), gains.size, _data(values),
                                          values.size, _data(references), n_inputs)


    def _sensors(self, name, *arguments):
        # (the times, then settings, state, generator, values, references)
        *times, settings, state, generator, values, references = arguments
        return self._functions[name](*times, _data(settings), settings.size, _data(state),
                                     _data(generator), _data(values), values.size,
                                     _data(references))

    def sensors_start(self, t, *arrays):
        return self._sensors("sensors_start", t, *arrays)

    def sensors_update(self, *arrays):
        return self._sensors("sensors_update", *arrays)

    def sensors_step(self, t, step, *arrays):
        return self._sensors("sensors_step", t, step, *arrays)

    def actuators_start(self, t, *arrays):
        return self._sensors("actuators_start", t, *arrays)

    def actuators_update(self, *arrays):
        return self._sensors("actuators_update", *arrays)

    def actuators_step(self, t, step, *arrays):
        return self._sensors("actuators_step", t, step, *arrays)

_loaded = []


def precompiled(resources):
    """The :class:`PrecompiledKernels` in the FMU's ``resources`` folder at the
    level chosen for this CPU, or None where it has none or none of its
    levels runs here (loaded once per process: every instance of the FMU's
    bundle shares them). Raises ``abi.CpuLevelError`` for a ``UVWAVES_CPU`` it refuses."""
    if not _loaded:
        library = None if resources is None else pathlib.Path(resources) / LIBRARY
        kernels = None
        try:
            if (os.environ.get(abi.PRECOMPILED_VARIABLE, "1").strip() != "0"
                    and library is not None and library.exists()):
                kernels = PrecompiledKernels(library, os.environ.get(abi.CPU_VARIABLE))
                if not kernels.level:
                    kernels = None
        except abi.CpuLevelError as refused:   # UVWAVES_CPU: refused in every instance
            kernels = refused
        except (OSError, AttributeError):   # unreadable, or not a library for this process
            kernels = None
        _loaded.append(kernels)
    if isinstance(_loaded[0], abi.CpuLevelError):
        raise abi.CpuLevelError(str(_loaded[0]))
    return _loaded[0]


def choice(kernels):
    """One line saying which kernel an FMU runs: ``kernels`` as
    :func:`precompiled` gave it."""
    if kernels is not None:
        how = (abi.KERNEL_FORCED if os.environ.get(abi.CPU_VARIABLE, "").strip()
               else abi.KERNEL_BEST)
        return abi.KERNEL_CHOICE.format(level=kernels.level, how=how, runner="")
    return ("kernel: numba's, compiled on this machine (the FMU's precompiled kernel is missing, "
            "switched off by UVWAVES_PRECOMPILED=0, or has no level this CPU runs)")
