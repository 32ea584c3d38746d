"""Where the project's own files are: the FMUs' sources, the shipped
scenarios, sweeps and vehicle files, and the packages an FMU bundles.

In a checkout (an editable install) they are the checkout's folders; from a
wheel they are data of the installed distribution (the packages
``uvwaves_orchestrator.fmu_src``, ``.scenarios``, ``.sweeps`` and
``.vehicles``, folders beside this module). Either way the same files, so an
FMU built from a wheel has the tag (and the kernel cache entry) of one built
from the checkout it came from.

The temporary folders a command needs (an SSP archive's FMUs, a sweep
worker's copies of the FMUs) are made here too, and go when the process ends.
"""

import atexit
import importlib.util
import pathlib
import shutil
import tempfile

__all__ = ["FMU_SOURCES", "NATIVE", "SCENARIOS", "SWEEPS", "VEHICLES", "package_folder",
           "shipped", "SHIPPED_KINDS", "shipped_files", "shipped_command", "scratch_folder"]

_HERE = pathlib.Path(__file__).resolve().parent


def _folder(name):
    installed = _HERE / name
    return installed if installed.is_dir() else _HERE.parent / name


#: The FMUs' scripts (``fmu_src/*.py``), the native library's C sources
#: (``native/``) and the C FMUs' (``c_fmus/``).
FMU_SOURCES = _folder("fmu_src")
NATIVE = FMU_SOURCES / "native"
#: The shipped scenario, sweep and vehicle files.
SCENARIOS, SWEEPS, VEHICLES = _folder("scenarios"), _folder("sweeps"), _folder("vehicles")
#: What ``shipped`` finds by name: kind -> its folder.
SHIPPED_KINDS = {"scenario": SCENARIOS, "sweep": SWEEPS, "vehicle": VEHICLES}


def package_folder(package):
    """The folder of an importable package (``uvwaves``, ``uvwaves_fmi``), wherever
    it is installed."""
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError(f"the package {package!r} is not installed")
    return pathlib.Path(next(iter(spec.submodule_search_locations))).resolve()


def scratch_folder(purpose):
    """A new temporary folder ``uvwaves_<purpose>_*``, removed with all it holds
    when this process exits (a sweep's worker processes included)."""
    folder = tempfile.mkdtemp(prefix=f"uvwaves_{purpose}_")
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    return folder


def shipped(kind, name):
    """The shipped ``kind`` file (a key of SHIPPED_KINDS) called ``name`` (with or
    without ``.toml``), or None when there is none of that name."""
    path = SHIPPED_KINDS[kind] / (name if name.endswith(".toml") else f"{name}.toml")
    return path if path.is_file() else None


def _title(kind, data):
    if kind == "sweep":
        return (f"varies {', '.join(data.get('vary', {}))} over "
                f"{pathlib.PurePosixPath(data.get('scenario', '')).stem}")
    return data.get("title") or data.get("description") or ""


def shipped_files():
    """{kind: [(name, title)]} of the shipped files: a scenario's title, what a
    sweep varies over which scenario, a vehicle's description (the hull
    tables a vehicle file names are not listed)."""
    from .cosim.scenario import read_toml
    listing = {}
    for kind, folder in SHIPPED_KINDS.items():
        rows = []
        for path in sorted(folder.glob("*.toml")):
            data = read_toml(path)
            if kind == "vehicle" and "mass" not in data:
                continue   # a hull's coefficient table, not a vehicle
            rows.append((path.stem, _title(kind, data)))
        listing[kind] = rows
    return listing


def shipped_command():
    """``uvwaves scenarios``: the shipped files by kind, name and title; returns 0."""
    for kind, rows in shipped_files().items():
        print(f"{kind}s ({SHIPPED_KINDS[kind]}):")
        width = max((len(name) for name, _ in rows), default=0)
        for name, title in rows:
            print(f"  {name:<{width}}  {title}")
    return 0
