"""Emits the kernel's object code for one CPU level, in a process of its own.

``python -m uvwaves_orchestrator.toolchain.emit_kernels KIND LEVEL FOLDER
[TARGET TRIPLE]...`` writes ``FOLDER/kernels-LEVEL-TARGET.o`` for each
target (its LLVM triple; "" for this machine's). KIND ``levelled``: numba's
code for the x86-64 ``LEVEL`` the process was started for (``NUMBA_CPU_NAME``:
numba reads it when first imported, so each level needs a process);
``portable``: the portable level's, from numba's unoptimized IR
(``NUMBA_OPT=0``: IR with no x86-64 intrinsic in it). ``native.compile_kernels``
runs one such process per level at once, and links what they write.
"""

import pathlib
import sys


def emit(kind, level, folder, pairs):
    """Write the object files of ``pairs`` ((target, triple), ...) into ``folder``."""
    from uvwaves.kernel import entries
    if kind == "levelled":
        objects = entries.native_objects(level, [triple or None for _, triple in pairs])
    elif kind == "portable":
        objects = entries.portable_objects([triple for _, triple in pairs])
    else:
        raise ValueError(f"kind {kind!r} is not allowed: must be 'levelled' or 'portable'")
    for target, triple in pairs:
        pathlib.Path(folder, f"kernels-{level}-{target}.o").write_bytes(
            objects[triple or None] if kind == "levelled" else objects[triple])


def main(argv=None):
    kind, level, folder, *rest = sys.argv[1:] if argv is None else argv
    emit(kind, level, folder, list(zip(rest[::2], rest[1::2])))


if __name__ == "__main__":
    main()
