"""A stand-in for the kernel emitter (uvwaves_orchestrator.toolchain.emit_kernels,
same arguments): it writes object files that are not object code, for a test
whose linker fails anyway."""

import pathlib
import sys

if __name__ == "__main__":
    _, level, folder, *pairs = sys.argv[1:]
    for target in pairs[::2]:
        pathlib.Path(folder, f"kernels-{level}-{target}.o").write_text("object")
