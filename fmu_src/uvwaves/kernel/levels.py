"""The x86-64 levels the precompiled kernel is built for, and the choice among them.

Stated once, here: the build emits one kernel per level, the library's C
(``abi_c.c_kernels_source``) picks one by CPUID with these messages, and
numba's JIT targets the same level (``uvwaves.jit``). No imports: numba's
loader reads it before numba is imported.
"""

__all__ = ["CPU_LEVELS", "CPU_VARIABLE", "UNKNOWN_LEVEL", "MISSING_LEVEL", "CpuLevelError",
           "level_suffix", "level_features", "choose_level"]

#: The x86-64 micro-architecture levels (the psABI's) the precompiled kernel is
#: built for, lowest first, each with the CPU features (LLVM's names) it adds to
#: the one before. The library holds all three and runs the best the CPU has.
CPU_LEVELS = {
    "x86-64-v2": ("cx16", "sahf", "popcnt", "sse3", "sse4.1", "sse4.2", "ssse3"),
    "x86-64-v3": ("avx", "avx2", "bmi", "bmi2", "f16c", "fma", "lzcnt", "movbe", "xsave"),
    "x86-64-v4": ("avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"),
}
#: The environment variable that forces a level (unset or empty: the best).
CPU_VARIABLE = "UVWAVES_CPU"
#: The messages of a refused UVWAVES_CPU ({value}: its value; {best}: the best level here).
UNKNOWN_LEVEL = ("UVWAVES_CPU = '{value}' is not allowed: must be one of "
                 f"{', '.join(CPU_LEVELS)} (or unset: the best level this CPU runs)")
MISSING_LEVEL = ("UVWAVES_CPU = '{value}' is not allowed on this machine: its CPU lacks "
                 "instructions of that level; the best it runs is {best}")


class CpuLevelError(ValueError):
    """A UVWAVES_CPU that is refused: no level, or one this CPU lacks."""


def level_suffix(level):
    """The suffix of a level's symbols in the library: ``v3`` for ``x86-64-v3``
    (a level named with no dash, such as another architecture's ``generic``,
    is its own suffix)."""
    return level.rsplit("-", 1)[-1]


def level_features(level):
    """Every CPU feature a level needs (its own and the lower levels')."""
    names = list(CPU_LEVELS)
    return tuple(feature for lower in names[:names.index(level) + 1]
                 for feature in CPU_LEVELS[lower])


def choose_level(requested, runs):
    """The level to run: the one ``requested`` names (UVWAVES_CPU's value), or
    for None or "" the best of CPU_LEVELS for which ``runs(level)`` is true
    (None when none is). Raises CpuLevelError, naming UVWAVES_CPU, for an unknown
    level or one this CPU lacks (the C library says the same: abi_c.c_kernels_source)."""
    best = next((level for level in reversed(list(CPU_LEVELS)) if runs(level)), None)
    requested = (requested or "").strip()
    if not requested:
        return best
    if requested not in CPU_LEVELS:
        raise CpuLevelError(UNKNOWN_LEVEL.format(value=requested))
    if not runs(requested):
        raise CpuLevelError(MISSING_LEVEL.format(value=requested, best=best or "none"))
    return requested
