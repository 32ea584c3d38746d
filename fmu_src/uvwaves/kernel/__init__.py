"""The compiled model: eq. (3), the seaway and RK4 as numba kernels.

:mod:`uvwaves.dynamics` and :mod:`uvwaves.waves` are the readable statement
of the model and the tests' oracle; this subpackage evaluates the same model
in scalar form, so that numba compiles a whole communication step - every
RK4 substep - into machine code that allocates nothing and calls only libm.
It agrees with the reference to rounding (1e-12 relative on random states).

Modules, in the order they build on each other
----------------------------------------------
abi         the contract with the C library, as data: packed layouts, entry
            points, descriptors (no numba; the FMU's Python half reads it)
abi_c       the contract written in C: kernel_abi.h, the kernels' level picker
seaway      the seaway's flow: phases by arithmetic that vectorizes, the
            weighted sums, the phase origin carried from step to step
body        eq. (3) in scalar form, the hull's support points, the outputs
laws        the control laws of ``uvwaves.control.LAWS`` by number
integrator  RK4 over a communication step, a plant FMU's step, a monolithic run
entries     the C entry points and their ahead-of-time emission
random      numpy's default generator (PCG64, SeedSequence), draw for draw
synthesis   a plant's wave arrays from its seaway parameters (every plant FMU's),
            the reference's to the bit
vehicle     a plant's vehicle packed from its parameters and table (every plant
            FMU's), the reference's to the bit
initialization  a plant's arrays, initial state and outputs from its parameters

:mod:`uvwaves.fastpath` is the front that prepares the arrays
(``FastPlant``, ``FastLaw``). The kernels take their arrays bundled as
:class:`PlantArrays` and :class:`LawArrays` (numba passes a named tuple as
one structure); only the C entry points take flat pointers.

Nothing here compiles at import: :mod:`uvwaves.jit` marks the kernels and
numba is imported on the first call.
"""

import math
from collections import namedtuple

from .. import jit

__all__ = ["compiled", "compiled_sums", "compiled_inline", "PlantArrays", "LawArrays",
           "all_finite"]

#: numba options of every kernel: no GIL, and IEEE results (inf, nan) instead of
#: Python's ZeroDivisionError, so that no code path raises and the kernel links
#: without numba's runtime (the outcome checks catch the non-finite values).
OPTIONS = {"nogil": True, "error_model": "numpy"}
#: Decorator of a kernel.
compiled = jit.kernel(**OPTIONS)
#: Decorator of a kernel summing over wave components: reassociation lets the
#: reduction vectorize.
compiled_sums = jit.kernel(fastmath={"reassoc", "contract"}, **OPTIONS)
#: Decorator of a small kernel numba inlines into its callers (in its own IR):
#: a call that passes arrays costs their reference counting, tens of ns.
compiled_inline = jit.kernel(inline="always", **OPTIONS)

#: The arrays of one plant: the packed vehicle constants (``abi.MODEL``), the
#: wave components (``seaway.WAVE_ROWS`` x n) and their weights
#: (``seaway.WEIGHT_ROWS`` x n), the flow carried from step to step
#: (``abi.FLOW``), the phases at its origin and a scratch of phases (4 x n each).
PlantArrays = namedtuple("PlantArrays", "model waves coefficients flow base work")

#: A control law for the kernels: its number (``uvwaves.control.LawNumber``;
#: -1: the commands are held), its gains, and the indices into the plant
#: outputs (``dynamics.OUTPUT_NAMES``) of the inputs it reads.
LawArrays = namedtuple("LawArrays", "number gains inputs")


@compiled_inline
def all_finite(values, references, n):
    """Whether ``values`` at ``references[:n]`` (an FMU's inputs) are all finite."""
    for i in range(n):
        if not math.isfinite(values[references[i]]):
            return False
    return True
