"""Emits the kernel's object code for a group of entries, in a process of its own.

``python -m uvwaves_orchestrator.toolchain.emit_kernels FOLDER GROUP JOB``,
``JOB`` a JSON object ``{"entries": [name, ...], "levels": {level: [[target,
triple], ...]}}``, writes ``FOLDER/kernels-GROUP-LEVEL-TARGET.o`` for each
level and target (a triple "" is this machine's). numba lowers the entries
once, with ``NUMBA_OPT=0`` set before its import (``entries.kernel_ir``);
LLVM optimizes that IR for each level and emits it for each of the level's
targets (``entries.level_objects``). A level that fails is named on stderr
(``LEVEL: message``, its last line) and the others are still written; the
exit status is then 1. ``native.compile_kernels`` runs one such process per
group of entries at once, and links what they write.
"""

import json
import pathlib
import sys


def emit(folder, group, job):
    """Write the object files of ``job`` (the JOB above, as a dict) into
    ``folder``; the levels that failed ({level: message})."""
    import llvmlite.binding as llvm
    from uvwaves.kernel import entries
    ir = entries.kernel_ir(job["entries"])
    failed = {}
    for level, pairs in job["levels"].items():
        triples = [triple or llvm.get_process_triple() for _, triple in pairs]
        try:
            objects = entries.level_objects(ir, level, triples)
        except Exception as error:   # one architecture's backend; the others go on
            failed[level] = f"{type(error).__name__}: {error}"
            continue
        for (target, _), triple in zip(pairs, triples):
            pathlib.Path(folder, f"kernels-{group}-{level}-{target}.o").write_bytes(
                objects[triple])
    return failed


def main(argv=None):
    folder, group, job = sys.argv[1:] if argv is None else argv
    failed = emit(folder, group, json.loads(job))
    for level, message in failed.items():
        print(f"{level}: {message}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
