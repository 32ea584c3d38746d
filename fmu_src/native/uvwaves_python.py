"""Describe this Python interpreter for the FMUs' native library.

Run by ``orchestrator/toolchain/build.py`` with the interpreter that builds the FMUs; its output
becomes ``resources/uvwaves_python.cfg``, which a native host (one without a
Python of its own) uses to start that interpreter. The FMUs carry this file
too: with ``UVWAVES_PYTHON=/path/to/python`` set, the library runs it with
that interpreter instead and uses what it prints. Standard library only.

Prints ``key=value`` lines: ``library`` (the shared libpython), ``home``
(PYTHONHOME), ``stdlib``, ``executable``, ``numpy`` (its ``__init__.py``,
empty without numpy) and one ``path`` per sys.path entry.
"""

import importlib.util
import os
import sys
import sysconfig


def shared_library():
    """The interpreter's shared libpython, or '' where it has none."""
    variables = sysconfig.get_config_vars()
    version = variables.get("LDVERSION") or variables.get("VERSION", "")
    names = [variables.get("INSTSONAME"), variables.get("LDLIBRARY"),
             f"libpython{version}.so.1.0", f"libpython{version}.so"]
    folders = [variables.get("LIBDIR"), variables.get("LIBPL")]
    if variables.get("LIBDIR") and variables.get("MULTIARCH"):
        folders.insert(1, os.path.join(variables["LIBDIR"], variables["MULTIARCH"]))
    for folder in filter(None, folders):
        for name in filter(None, names):
            candidate = os.path.join(folder, name)
            if ".so" in name and os.path.exists(candidate):
                return os.path.realpath(candidate)
    return ""


def description():
    """The lines the native library reads."""
    home = sys.base_prefix if sys.base_prefix == sys.base_exec_prefix else (
        f"{sys.base_prefix}{os.pathsep}{sys.base_exec_prefix}")
    lines = [f"library={shared_library()}", f"home={home}",
             f"stdlib={sysconfig.get_path('stdlib')}", f"executable={sys.executable}"]
    numpy = importlib.util.find_spec("numpy")   # found, not imported: quick
    lines.append(f"numpy={numpy.origin if numpy is not None and numpy.origin else ''}")
    lines += [f"path={entry}" for entry in sys.path
              if entry and os.path.exists(entry) and entry != os.path.dirname(__file__)]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.stdout.write(description())
