"""The loader of a uvwaves FMU's Python code: a package whose modules import
each other by their plain names and still never meet the host's.

A pythonfmu FMU runs its Python code in the host's interpreter, which may
hold another ``uvwaves`` (a user's, or another FMU's of other sources), or
``pythonfmu`` itself. So the build puts every package an FMU carries
(``uvwaves``, ``uvwaves_fmi``, pythonfmu's files) inside one package named
after the FMU's build tag, ``uvwaves_bundle_<tag>``, whose ``__init__.py``
is this file, and leaves their sources as they are. Importing it installs a
finder for its own submodules only; each module the finder loads gets an
``__import__`` that reads ``import uvwaves...`` (or any package the bundle
holds) as the bundle's copy. Relative imports, and every import of a
package the bundle does not hold (numpy, the standard library), are the
interpreter's own: nothing outside the bundle sees a change.
"""

import builtins
import importlib.abc
import importlib.machinery
import os
import sys

_FOLDER = os.path.dirname(os.path.abspath(__file__))
#: The packages this bundle holds: each folder of it with an __init__.py.
PACKAGES = frozenset(name for name in os.listdir(_FOLDER)
                     if os.path.isfile(os.path.join(_FOLDER, name, "__init__.py")))


def _import(name, globals=None, locals=None, fromlist=(), level=0):
    """``__import__`` for the bundle's modules: an absolute import of a package
    it holds is of that package's copy, bound under the name written."""
    top = name.partition(".")[0]
    if level != 0 or top not in PACKAGES:
        return builtins.__import__(name, globals, locals, fromlist, level)
    module = builtins.__import__(f"{__name__}.{name}", globals, locals, fromlist, 0)
    # ``import uvwaves.waves`` binds ``uvwaves``: the bundle's copy, not the bundle
    return module if fromlist else sys.modules[f"{__name__}.{top}"]


#: The builtins of every module the bundle loads.
BUILTINS = {**vars(builtins), "__import__": _import}


class _Loader(importlib.machinery.SourceFileLoader):
    def exec_module(self, module):
        module.__builtins__ = BUILTINS
        super().exec_module(module)


class _Finder(importlib.abc.MetaPathFinder):
    """Finds this bundle's submodules where the standard finder would, and loads
    them with the bundle's builtins."""

    def find_spec(self, name, path=None, target=None):
        if not name.startswith(f"{__name__}."):
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path, target)
        if spec is not None and isinstance(spec.loader, importlib.machinery.SourceFileLoader):
            spec.loader = _Loader(spec.loader.name, spec.loader.path)
        return spec


sys.meta_path.insert(0, _Finder())
