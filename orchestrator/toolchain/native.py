"""The FMUs' native code: compilers, targets, the FMI library and the kernel library.

An FMU carries, for each target it runs on (:data:`TARGETS`: x86-64 Linux,
Windows where Debian's mingw-w64 cross-compiler is found, and, for FMI 3.0,
aarch64 Linux where Debian's gcc-aarch64-linux-gnu is), the native FMI
library of ``fmu_src/native/`` as its ``binaries/<platform>/`` binary and
the kernel library (``resources/uvwaves_kernels`` with the platform's
suffix, ``abi.KERNELS_SUFFIXES``): the plant's initialization and step and
the controllers' laws as numba emits them, for each x86-64 level of
``uvwaves.kernel.abi.CPU_LEVELS`` (aarch64: its baseline alone). With both
the FMU runs with no Python in the process (the compiled backend,
``fmu_src/native/compiled.c``); the Linux library also has the Python
backend (``python_slave.c``) for what the kernel does not cover. Windows
builds have no Python backend: no Windows Python is at hand to test one.

Every compilation goes through :func:`compile_library`.
"""

import hashlib
import json
import os
import pathlib
import platform
import shutil
import subprocess
import sys
import tempfile
from importlib import metadata
from typing import NamedTuple

from ..project import NATIVE, package_folder

__all__ = ["Target", "TARGETS", "compiler", "compile_library", "compile_native", "write_abi",
           "precompiled_folder", "compile_kernels", "HOST", "compile_host"]

#: A C host of the FMI 2.0 co-simulation API with no Python of its own
#: (``uvwaves bench`` times the plant's start in it; the tests run the FMUs
#: in it, on Linux and under Wine).
HOST = pathlib.Path(__file__).resolve().parent / "plant_host.c"


class Target(NamedTuple):
    """A platform the FMUs' native code is built for."""

    #: its name: "linux", "windows"
    name: str
    #: the C compiler's command (None: $CC, cc or gcc)
    command: str
    #: the LLVM target triple of its kernel objects (None: this machine's)
    triple: str
    #: shared libraries' suffix
    suffix: str
    #: FMI version -> the FMU's folder of binaries for it (an FMI version with no
    #: standard platform name for it is absent)
    binaries: dict
    #: the native FMI library's sources besides the FMI adapter (fmi2.c, fmi3.c)
    sources: tuple
    #: compiler flags and libraries of its shared libraries
    flags: tuple
    libraries: tuple
    #: its kernel is the portable level's (not numba's per x86-64 level)
    portable: bool = False


#: The native library's sources every platform's has: the generic layer, its
#: table of backends, the fast path, the compiled backend and the resources.
_COMMON = ("slave.c", "slave_shared.c", "backends.c", "fast_path.c", "compiled.c",
           "compiled_model.c", "compiled_plant.c", "compiled_devices.c", "resources.c")
TARGETS = {target.name: target for target in (
    Target("linux", None, None, ".so", {2: "binaries/linux64", 3: "binaries/x86_64-linux"},
           (*_COMMON, "python_slave.c", "python_api.c"), ("-fPIC",), ("-lm",)),
    # C99's printf (the messages' numbers as Linux writes them), libgcc linked in
    Target("windows", "x86_64-w64-mingw32-gcc", "x86_64-w64-windows-gnu", ".dll",
           {2: "binaries/win64", 3: "binaries/x86_64-windows"},
           (*_COMMON, "no_python.c"), ("-D__USE_MINGW_ANSI_STDIO=1",),
           ("-static-libgcc", "-lm")),
    # FMI 2.0 names no aarch64 platform (fmpy reads none): FMI 3.0 only
    Target("linux-aarch64", "aarch64-linux-gnu-gcc", "aarch64-unknown-linux-gnu", ".so",
           {3: "binaries/aarch64-linux"},
           (*_COMMON, "no_python.c"), ("-fPIC",), ("-lm",), True),
)}
#: Flags of every compilation: C11, optimized, warnings on.
_FLAGS = ("-shared", "-O2", "-std=c11", "-Wall", "-Wextra", "-Wno-unused-parameter")


def compiler(target="linux"):
    """The C compiler for ``target`` (a name of :data:`TARGETS`), or None."""
    command = TARGETS[target].command
    if command is None:
        if not sys.platform.startswith("linux"):
            return None
        return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    return shutil.which(command)


def compile_library(sources, output, include=(), flags=(), libraries=(), what="a library",
                    target="linux", shared=True):
    """Compile C ``sources`` (paths; object files may be among them) into the
    shared library (or, not ``shared``, the program) ``output`` for
    ``target``, written atomically (parallel builds never see half a file);
    RuntimeError with the compiler's message when it fails."""
    output = pathlib.Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    partial = output.with_name(f"{output.name}.{os.getpid()}.tmp")
    kind = _FLAGS if shared else _FLAGS[1:]
    command = [compiler(target), *kind, *TARGETS[target].flags, *flags,
               *(f"-I{folder}" for folder in include), *map(str, sources), "-o", str(partial),
               *libraries, *TARGETS[target].libraries]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"compiling {what} failed:\n{' '.join(command)}\n{result.stderr}")
    os.replace(partial, output)
    return output


def _fmi_headers():
    import fmpy   # the official FMI headers ship with fmpy
    return pathlib.Path(fmpy.__file__).parent / "c-code"


def compile_native(fmi, directory, target="linux"):
    """The native FMI library for ``fmi`` (2 or 3) and ``target``, compiled
    into ``directory`` (reused while its sources are unchanged), or None
    without a compiler for that target.

    pythonfmu's own binaries link no libpython (native hosts cannot load
    them), corrupt the heap at process exit (a static shared_ptr destroyed
    twice) and can return only OK or Fatal from initialization; this
    library has none of these problems (``fmu_src/native/``).
    """
    command = compiler(target)
    if command is None or fmi not in TARGETS[target].binaries:
        return None
    spec = TARGETS[target]
    sources = [NATIVE / f"fmi{fmi}.c", *(NATIVE / name for name in spec.sources)]
    digest = hashlib.sha256(f"{command} {spec}".encode())
    for path in sources + sorted(NATIVE.glob("*.h")):
        digest.update(path.read_bytes())
    abi = write_abi(directory)
    digest.update(abi.name.encode())
    library = pathlib.Path(directory) / f"uvwaves-fmi{fmi}-{digest.hexdigest()[:12]}{spec.suffix}"
    if not library.exists():
        hidden = ("-fvisibility=hidden",) if target == "linux" else ()
        libraries = ("-ldl", "-lpthread") if target == "linux" else ()
        compile_library(sources, library, (_fmi_headers(), NATIVE, abi), hidden, libraries,
                        f"the native FMI library ({target})", target)
    return library


def compile_host(folder, target="linux"):
    """:data:`HOST` compiled for ``target`` into ``folder`` (a ``.exe`` for
    Windows), or None without a compiler for it."""
    if compiler(target) is None:
        return None
    program = pathlib.Path(folder) / ("plant_host.exe" if target == "windows" else "plant_host")
    libraries = ("-ldl",) if target == "linux" else ()
    return compile_library((HOST,), program, (_fmi_headers(),), ("-Werror",), libraries,
                           f"the C host ({target})", target, shared=False)


def write_abi(directory):
    """A folder under ``directory`` holding ``kernel_abi.h`` and ``kernels.c``,
    written from ``uvwaves.kernel.abi`` (the kernel's contract, stated once);
    its name carries their digest."""
    from uvwaves.kernel import abi, abi_c
    files = {"kernel_abi.h": abi_c.c_header(), "kernels.c": abi_c.c_kernels_source(),
             "kernels_portable.c": abi_c.c_kernels_source((abi.PORTABLE_LEVEL,))}
    digest = hashlib.sha256("".join(files.values()).encode()).hexdigest()[:12]
    folder = pathlib.Path(directory) / f"abi-{digest}"
    if not folder.exists():
        partial = folder.with_name(f"{folder.name}.{os.getpid()}.tmp")
        partial.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (partial / name).write_text(text)
        try:
            os.replace(partial, folder)   # atomic: parallel builds never see half of it
        except OSError:                   # another build wrote it first
            shutil.rmtree(partial, ignore_errors=True)
    return folder


#: The module that emits a group of entries' object code in a process of its own.
_EMITTER = "uvwaves_orchestrator.toolchain.emit_kernels"
#: Names of kernel libraries that failed to emit or link in this process: the FMUs
#: built after the first do without them, without trying (and waiting) again.
_UNEMITTED = set()


def precompiled_folder():
    """Where compiled kernel libraries and the native FMI libraries are kept:
    the user's uvwaves cache (``$UVWAVES_CACHE_DIR`` or ``~/.cache/uvwaves``),
    shared by every build."""
    from uvwaves.kernel_cache import cache_root
    return pathlib.Path(cache_root()) / "precompiled"


def _entry_groups():
    """The entries each emitting process compiles, one group a process, about
    equal in numba's work (from an empty cache, one core: the step 45 s, the
    outputs and the laws 3 s more beside it, 23 s on their own; the
    initialization 25 s, the sensors and actuators 16 s)."""
    from uvwaves.kernel.entries import ENTRY_NAMES
    first = ("step", "outputs", "control")
    return (first, tuple(name for name in ENTRY_NAMES if name not in first))


def _emit(levels, folder):
    """Object code emitted by numba in fresh processes at once, one per group
    of entries (:func:`_entry_groups`; numba's cache keeps no IR): ``levels``
    is {level: [target, ...]}. Returns ({(level, target): [object file per
    group]}, {level: the reason it failed})."""
    job = {"levels": {level: [[target, TARGETS[target].triple or ""] for target in targets]
                      for level, targets in levels.items()}}
    runs = []
    for group, names in enumerate(_entry_groups()):
        environment = {**os.environ, "UVWAVES_CACHE_DIR": str(folder / f"cache-{group}"),
                       "NUMBA_OPT": "0",
                       "PYTHONWARNINGS": "ignore"}   # numba's notes on its cache: not errors
        runs.append(subprocess.Popen(
            [sys.executable, "-m", _EMITTER, str(folder), str(group),
             json.dumps({**job, "entries": list(names)})],
            env=environment, stdout=subprocess.PIPE, stderr=subprocess.PIPE))
    objects = {(level, target): [folder / f"kernels-{group}-{level}-{target}.o"
                                 for group in range(len(runs))]
               for level, targets in levels.items() for target in targets}
    errors = [run.communicate()[1].decode(errors="replace").strip().splitlines()
              for run in runs]
    failures = {}
    for level, targets in levels.items():
        lines = next((lines for group, lines in enumerate(errors) if not all(
            objects[level, target][group].exists() for target in targets)), None)
        if lines is not None:   # the first group that did not write all of the level's
            named = [line for line in lines if line.startswith(f"{level}: ")]
            failures[level] = (named or lines or [f"{level}: nothing emitted"])[-1]
    return objects, failures


def compile_kernels(directory=None):
    """The plant's and the controllers' kernel compiled ahead of time into a
    shared library per target with a compiler here ({target name: path} in
    ``directory``, default :func:`precompiled_folder`; reused while the package
    and numba are unchanged: numba's front end, once for every target, is
    most of the time), without those where that cannot be done (no numba,
    not x86-64 Linux; a one-line note where numba or the linker fails).

    Each library holds the kernel for each x86-64 level of
    ``uvwaves.kernel.abi.CPU_LEVELS`` and runs the best one the CPU has
    (CPUID), or the one ``UVWAVES_CPU`` names. An FMU that carries it runs
    with no Python (the native library's compiled backend), and its Python
    slave without importing numba. numba lowers the entries to LLVM IR once
    (two processes, each a group of entries) and LLVM optimizes it for each
    level and architecture (``uvwaves.kernel.entries.level_objects``); on
    Linux the library computes what the JIT kernel, which targets the same
    level (``uvwaves.jit``), does, bit for bit; on Windows the same code
    calls that system's libm.
    """
    from uvwaves.kernel.abi import CPU_LEVELS
    if platform.machine() != "x86_64" or not sys.platform.startswith("linux"):
        return {}
    try:
        versions = f"numba {metadata.version('numba')} llvmlite {metadata.version('llvmlite')}"
    except metadata.PackageNotFoundError:
        return {}
    digest = hashlib.sha256(f"{versions} {' '.join(CPU_LEVELS)}".encode())
    for path in sorted(package_folder("uvwaves").rglob("*.py")):
        if "__pycache__" not in path.parts:
            digest.update(path.read_bytes())
    folder = pathlib.Path(directory or precompiled_folder())
    libraries = {}
    for target in TARGETS.values():
        command = compiler(target.name)
        if command is not None:
            mark = hashlib.sha256(command.encode()).hexdigest()[:6]
            libraries[target.name] = folder / \
                f"uvwaves-kernels-{digest.hexdigest()[:12]}-{mark}{target.suffix}"
    missing = {name: path for name, path in libraries.items()
               if not path.exists() and path.name not in _UNEMITTED}
    if missing:
        folder.mkdir(parents=True, exist_ok=True)
        import fcntl   # POSIX, as is this build (Linux only)
        with open(folder / f"uvwaves-kernels-{digest.hexdigest()[:12]}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)   # builds at once (test workers) emit once
            missing = {name: path for name, path in missing.items() if not path.exists()}
            if missing:
                _emit_and_link(missing, CPU_LEVELS)
    return {name: path for name, path in libraries.items() if path.exists()}


def _emit_and_link(libraries, levels):
    """:func:`compile_kernels`' work: the levels emitted for the targets of
    ``libraries`` ({target: path}; a portable target's, its one level), each
    linked into its path. A group's failure leaves the other's libraries."""
    from uvwaves.kernel.abi import PORTABLE_LEVEL
    failures = []
    with tempfile.TemporaryDirectory(prefix="uvwaves_kernels_") as temp:
        temp = pathlib.Path(temp)
        portable = [target for target in libraries if TARGETS[target].portable]
        levelled = [target for target in libraries if target not in portable]
        emitted = {level: levelled for level in (levels if levelled else ())}
        if portable:
            emitted[PORTABLE_LEVEL] = portable
        objects, refused = _emit(emitted, temp)
        failure = next((refused[level] for level in levels if level in refused), None)
        failure_portable = refused.get(PORTABLE_LEVEL)
        abi = write_abi(temp)
        for target, library in libraries.items():
            failed = failure_portable if target in portable else failure
            if failed is not None:
                failures.append(f"{target}: {failed} ({_WITHOUT[target]})")
                continue
            partial = library.with_suffix(f".{os.getpid()}.tmp")
            undefined = ("-Wl,--no-undefined",) if target == "linux" else ()
            sources = ((abi / "kernels_portable.c", *objects[PORTABLE_LEVEL, target])
                       if target in portable else
                       (abi / "kernels.c", *(path for level in levels
                                             for path in objects[level, target])))
            try:
                compile_library(sources, partial, (abi,), (), undefined,
                                f"the precompiled kernel ({target})", target)
                os.replace(partial, library)   # atomic: parallel builds never see half of it
            except RuntimeError as error:
                lines = str(error).strip().splitlines()
                failures.append(f"{target}: linking failed: {lines[-1]} ({_WITHOUT[target]})")
    if failures:
        print(f"no precompiled kernel for {'; '.join(failures)}", file=sys.stderr)
        _UNEMITTED.update(path.name for path in libraries.values() if not path.exists())


#: What an FMU does without a target's kernel library.
_WITHOUT = {"linux": "the FMUs will use numba at run time",
            "windows": "the FMUs get no Windows binaries",
            "linux-aarch64": "the FMI 3.0 FMUs get no aarch64 binaries"}
