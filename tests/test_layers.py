"""The physics package stays free of FMI, file and plotting code."""

import ast
import pathlib
import re
import subprocess
import sys

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "fmu_src" / "uvwaves"
FORBIDDEN_MODULES = {"fmpy", "pythonfmu", "pythonfmu3", "uvwaves_fmi", "matplotlib", "tqdm",
                     "uvwaves_orchestrator", "csv", "json", "pickle", "pathlib", "os", "io", "shutil"}


#: The modules that touch the file system: numba's compile cache, and the reader
#: of vehicle files (which writes nothing; `uvwaves vehicle compute` writes).
KERNEL_CACHE = "kernel_cache.py"
FILE_READERS = (KERNEL_CACHE, "vehicle_file.py")
#: Modules allowed one forbidden import, and why: numba's loader reads NUMBA_DISABLE_JIT.
ALLOWED = {"jit.py": {"os"}}


def test_physics_package_imports_only_numerics():
    for path in PACKAGE.rglob("*.py"):
        if path.name in FILE_READERS:
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""] if node.level == 0 else []
            elif isinstance(node, ast.Call) and getattr(node.func, "id", None) == "open":
                raise AssertionError(f"{path.name}:{node.lineno} opens a file")
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                assert top not in FORBIDDEN_MODULES - ALLOWED.get(path.name, set()), \
                    f"{path.name} imports {name}"


def test_importing_uvwaves_loads_no_fmi_or_plotting_module():
    code = ("import sys, uvwaves, uvwaves.cylinder; "
            "bad = sorted(m for m in ('fmpy', 'pythonfmu', 'matplotlib', 'tqdm') if m in sys.modules); "
            "print(','.join(bad))")
    output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert output.stdout.strip() == ""


def test_only_the_compiled_kernel_uses_the_kernel_cache():
    users = sorted(path.name for path in PACKAGE.rglob("*.py")
                   if "kernel_cache" in path.read_text() and path.name != KERNEL_CACHE)
    assert users == ["fastpath.py", "jit.py"]


def test_the_vehicle_file_reader_only_reads():
    source = (PACKAGE / "vehicle_file.py").read_text()
    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "open":
            modes = [arg.value for arg in node.args[1:] if isinstance(arg, ast.Constant)]
            assert modes == ["rb"], f"vehicle_file.py:{node.lineno} opens a file for {modes}"
        if isinstance(node, ast.Attribute):
            assert node.attr not in ("write_text", "write_bytes", "unlink", "mkdir"), node.lineno


ROOT = PACKAGE.parents[1]
#: The project's packages, by folder: every import among their modules counts.
PACKAGES = {"uvwaves": ROOT / "fmu_src" / "uvwaves", "uvwaves_fmi": ROOT / "fmu_src" / "uvwaves_fmi",
            "uvwaves_orchestrator": ROOT / "orchestrator"}


def module_imports():
    """{module: {project modules it imports}}, function-level imports included."""
    graph = {}
    for package, folder in PACKAGES.items():
        for path in folder.rglob("*.py"):
            name = ".".join((package, *path.relative_to(folder).with_suffix("").parts))
            name = name.removesuffix(".__init__")
            parent = name if path.name == "__init__.py" else name.rpartition(".")[0]
            found = set()
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.Import):
                    targets = [alias.name for alias in node.names]
                elif isinstance(node, ast.ImportFrom):
                    base = parent
                    for _ in range(node.level - 1):
                        base = base.rpartition(".")[0]
                    module = node.module or ""
                    prefix = (f"{base}.{module}" if module else base) if node.level else module
                    # "from . import x" may name a module x
                    targets = [prefix] + [f"{prefix}.{alias.name}" for alias in node.names]
                else:
                    continue
                found.update(target for target in targets if target.split(".")[0] in PACKAGES)
            graph[name] = found
    return {name: {target for target in targets if target in graph and target != name}
            for name, targets in graph.items()}


def assert_no_cycles(graph):
    """Fail naming the first cycles of ``graph`` ({node: {nodes it reaches}})."""
    cycles = []
    for start in graph:
        stack, seen = [(start, (start,))], set()
        while stack:
            node, path = stack.pop()
            for target in graph[node]:
                if target == start:
                    cycles.append(path + (start,))
                elif target not in seen:
                    seen.add(target)
                    stack.append((target, path + (target,)))
    assert cycles == [], " ; ".join(" -> ".join(cycle) for cycle in cycles[:5])


def test_no_import_cycles():
    """No module of the project imports, directly or through others, a module
    that imports it (lazy imports inside functions count too). A package's
    ``__init__`` importing its own modules is the one allowed direction."""
    graph = module_imports()
    for name, targets in graph.items():   # a module may import its package's __init__
        graph[name] = {t for t in targets if not name.startswith(t + ".")}
    assert_no_cycles(graph)


def test_the_c_sources_keep_their_format():
    """The C sources as .clang-format formats them (skipped without clang-format)."""
    import shutil
    formatter = shutil.which("clang-format")
    if formatter is None:
        import pytest
        pytest.skip("clang-format is not installed (Debian package clang-format)")
    sources = sorted([*(ROOT / "fmu_src" / "native").glob("*.[ch]"),
                      *(ROOT / "fmu_src" / "c_fmus").glob("*.c"), *(ROOT / "tests").glob("*.[ch]"),
                      *(ROOT / "orchestrator").rglob("*.c")])
    run = subprocess.run([formatter, "--dry-run", "--Werror", *map(str, sources)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr[-2000:]


def _c_definitions(text):
    """The functions and data a C file defines for others (not static)."""
    names = set()
    for line in text.splitlines():
        if line.startswith(("static", " ", "\t", "#", "/", "}", "{", "typedef")):
            continue
        function = re.match(r"[A-Za-z_][\w \*]*?\b(\w+)\(", line)
        data = re.match(r"(?:const )?[\w \*]+?\b(\w+)(?:\[\])?\s*=", line)
        if data is not None:
            names.add(data.group(1))
        elif function is not None and not line.rstrip().endswith(";"):
            names.add(function.group(1))
    return names


def test_the_native_library_calls_in_one_direction():
    """The native library's C files, linked by the functions and tables one
    defines and another uses, have no circle: the FMI adapters call the
    generic layer, which reaches the backends only through backends.c's
    table; the backends call what they share with it (slave_shared.c) and the
    fast path, never the generic layer's FMI-facing functions."""
    files = sorted((ROOT / "fmu_src" / "native").glob("*.c"))
    texts = {path.name: re.sub(r"/\*.*?\*/|//[^\n]*|\"(\\.|[^\"\\])*\"", " ",
                               path.read_text(), flags=re.S) for path in files}
    defined = {name: _c_definitions(text) for name, text in texts.items()}
    assert "slave_new" in defined["slave.c"] and "SLAVE_BACKENDS" in defined["backends.c"]
    # (no_python.c and python_slave.c define the same opener: never linked together)
    graph = {name: {other for other, names in defined.items() if other != name
                    and (names - defined[name]) & set(re.findall(r"\b\w+\b", text))}
             for name, text in texts.items()}
    assert "compiled.c" not in graph["slave.c"] and "python_slave.c" not in graph["slave.c"]
    assert "slave.c" not in graph["compiled.c"] and "slave.c" not in graph["python_slave.c"]
    assert_no_cycles(graph)


def test_the_orchestrator_rooms_depend_one_way():
    """studies use the co-simulation and the toolchain, the co-simulation the
    toolchain (to find or build its FMUs); never the other way."""
    graph = module_imports()
    order = {"toolchain": 0, "cosim": 1, "studies": 2}
    for name, targets in graph.items():
        room = name.split(".")[1] if name.startswith("uvwaves_orchestrator.") else None
        for target in targets:
            other = target.split(".")[1] if target.startswith("uvwaves_orchestrator.") else None
            if room in order and other in order:
                assert order[other] <= order[room], f"{name} imports {target}"
