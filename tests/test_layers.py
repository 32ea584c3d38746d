"""The physics package stays free of FMI, file and plotting code."""

import ast
import pathlib
import subprocess
import sys

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "fmu_src" / "uvwaves"
FORBIDDEN_MODULES = {"fmpy", "pythonfmu", "matplotlib", "tqdm", "orchestrator", "csv", "json",
                     "pickle", "pathlib", "os", "io", "shutil"}


#: The modules that touch the file system: numba's compile cache, and the reader
#: of vehicle files (which writes nothing; `uvwaves vehicle compute` writes).
KERNEL_CACHE = "kernel_cache.py"
FILE_READERS = (KERNEL_CACHE, "vehicle_file.py")
#: Modules allowed one forbidden import, and why: numba's loader reads NUMBA_DISABLE_JIT.
ALLOWED = {"jit.py": {"os"}}


def test_physics_package_imports_only_numerics():
    for path in PACKAGE.glob("*.py"):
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
    users = sorted(path.name for path in PACKAGE.glob("*.py")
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
