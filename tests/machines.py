"""Where an FMU lands, made here: a machine with no Python at all (a mount
namespace hiding every interpreter, venv, site-packages and cache), and
Windows x86-64 under Wine. The hosts run there are C programs
(``orchestrator/toolchain/plant_host.c``), so nothing of this process comes along."""

import atexit
import glob
import os
import pathlib
import shutil
import site
import subprocess
import sys
import tempfile

import pytest

from uvwaves_orchestrator.toolchain import native as native_code

__all__ = ["python_everywhere", "run_without_python", "wine", "wine_environment", "windows_host"]


def python_everywhere(hidden=()):
    """(folders, files) holding every interpreter, venv, site-packages and
    cache on this machine, and the folders ``hidden``, to be hidden."""
    home = pathlib.Path.home()
    folders = {sys.prefix, sys.base_prefix, sys.exec_prefix, *site.getsitepackages(),
               site.getusersitepackages(), str(home / ".pyenv"), str(home / ".cache"),
               str(home / ".local"), os.environ.get("UVWAVES_CACHE_DIR", ""),
               *glob.glob("/usr/lib/python3*"), *glob.glob("/usr/local/lib/python3*"),
               *glob.glob("/usr/lib/x86_64-linux-gnu/python3*"), *map(str, hidden)}
    files = set()
    for folder in ("/usr/bin", "/bin", "/usr/local/bin", "/usr/sbin", "/sbin"):
        for path in glob.glob(f"{folder}/python*"):
            files |= {path, os.path.realpath(path)}
    for pattern in ("/usr/lib/x86_64-linux-gnu/libpython*", "/usr/local/lib/libpython*",
                    "/usr/lib/libpython*"):
        files |= {os.path.realpath(path) for path in glob.glob(pattern)}
    folders = sorted(os.path.realpath(f) for f in folders if f and os.path.isdir(f))
    kept = [f for f in folders if not any(f != other and f.startswith(other + "/")
                                          for other in folders)]
    files = sorted(f for f in files if os.path.isfile(f)
                   and not any(f.startswith(folder + "/") for folder in kept))
    return kept, files


_NO_PYTHON = r"""
set -e
folders=$1; files=$2; library=$3; shift 3
for folder in $folders; do mount -t tmpfs none "$folder"; done
for file in $files; do mount --bind /dev/null "$file"; done
for name in python3 python python3.10 python3.11 python3.12 python3.13; do
    if command -v "$name" >/dev/null 2>&1 && "$name" -c pass >/dev/null 2>&1; then
        echo "PYTHON RUNS: $name"
    fi
done
if [ -s "$library" ]; then echo "LIBPYTHON READABLE: $library"; fi
exec env -i PATH=/usr/bin:/bin "$@"
"""


def run_without_python(arguments, fmu, hidden=()):
    """The command in a mount namespace where no interpreter, venv,
    site-packages or cache of this machine (nor the folders ``hidden``) can
    be found, under ``env -i``; ``fmu`` is the unzipped FMU it runs (it must
    stay visible; the interpreter its build recorded must not)."""
    if shutil.which("unshare") is None:
        pytest.skip("no unshare (util-linux) to hide Python in a mount namespace")
    probe = subprocess.run(["unshare", "-m", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"unshare -m is refused here ({probe.stderr.strip()}): it needs root")
    folders, files = python_everywhere(hidden)
    for path in folders + files:   # the FMUs and the host must stay visible
        assert not str(fmu).startswith(path + "/"), path
    config = (pathlib.Path(fmu) / "resources" / "uvwaves_python.cfg").read_text()
    library = next(line.split("=", 1)[1] for line in config.splitlines()
                   if line.startswith("library="))
    run = subprocess.run(["unshare", "-m", "sh", "-c", _NO_PYTHON, "sh", " ".join(folders),
                          " ".join(files), library, *arguments], capture_output=True, text=True,
                         timeout=300)
    assert "PYTHON RUNS" not in run.stdout and "LIBPYTHON READABLE" not in run.stdout, run.stdout
    return run


def wine():
    """Wine's 64-bit loader, or None."""
    return shutil.which("wine64") or next(
        (path for path in ("/usr/lib/wine/wine64",) if os.access(path, os.X_OK)), None)


_WINE_PREFIX = []


def _remove_wine_prefix(environment):
    """Stop the prefix's wineserver (it holds the folder open), then delete the
    prefix: some 700 MB a test process would otherwise leave behind."""
    server = shutil.which("wineserver") or "/usr/lib/wine/wineserver"
    if os.access(server, os.X_OK):
        subprocess.run([server, "-k"], env=environment, capture_output=True, timeout=60)
    shutil.rmtree(environment["WINEPREFIX"], ignore_errors=True)


def wine_environment():
    """The environment for Wine: this process's own prefix (made by the first
    run, a few seconds; one process's runs follow each other; removed when the
    process exits), no debug output."""
    if not _WINE_PREFIX:
        _WINE_PREFIX.append({**os.environ, "WINEPREFIX": tempfile.mkdtemp(prefix="uvwaves-wine-"),
                             "WINEDEBUG": "-all"})
        atexit.register(_remove_wine_prefix, _WINE_PREFIX[0])
    return _WINE_PREFIX[0]


def windows_host(folder):
    """``run(arguments)``: the mingw-w64 build of plant_host.c (made in
    ``folder``) run under Wine; skips where Wine or mingw-w64 is missing.
    FMU folders are given to it as ``Z:`` paths."""
    loader = wine()
    host = native_code.compile_host(folder, "windows") if loader is not None else None
    if host is None:
        pytest.skip("Wine (wine64) or mingw-w64 (gcc-mingw-w64-x86-64) is missing; .ci/run "
                    "installs both")
    environment = wine_environment()

    def run(arguments):
        return subprocess.run([loader, str(host), *arguments], capture_output=True, text=True,
                              env=environment, timeout=600)
    return run
