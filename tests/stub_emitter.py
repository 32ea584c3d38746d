"""A stand-in for the kernel emitter (uvwaves_orchestrator.toolchain.emit_kernels,
same arguments): it writes object files that are not object code, for a test
whose linker fails anyway."""

import json
import pathlib
import sys

if __name__ == "__main__":
    folder, group, job = sys.argv[1:]
    for level, pairs in json.loads(job)["levels"].items():
        for target, _ in pairs:
            pathlib.Path(folder, f"kernels-{group}-{level}-{target}.o").write_text("object")
