"""numba's compile cache for the package's kernels, kept across processes.

numba keys its cache by the source file's path and modification time and
keeps it beside the file. An FMU extracts its copy of this package into a
new temporary folder in every process, so that cache never hit and every
process compiled the kernels again (about 1.5 s). This module gives numba a
cache locator for the package's own functions that keys them by the
*content* of the package's source files instead (the kernels inline
functions of other modules), with the numba and llvmlite versions:

    $UVWAVES_CACHE_DIR, else $XDG_CACHE_HOME/uvwaves, else ~/.cache/uvwaves
        kernels/<module>-<hash>/ numba's index (.nbi) and data (.nbc) files
                                 and our manifest of their SHA-256 digests

numba writes each file to a temporary name and renames it, so processes
filling the cache at once (Dask workers) never see half a file. A file whose
digest does not match the manifest, or that fails to load, is deleted and
compiled again, never loaded. A cache folder that cannot be written is
skipped with a one-line warning (the kernels are then compiled in each
process).

This is the one module of the physics package that touches the file system,
and only for numba's compiled code.
"""

import contextlib
import hashlib
import os
import sys
import tempfile
import warnings

__all__ = ["install", "cache_root", "compile_lock", "verify", "record", "clear"]

MANIFEST = "manifest.sha256"
_sources = {}        # source file -> its cache folder, or None when unusable
_warned = []


def cache_root():
    """The user's cache folder for uvwaves."""
    chosen = os.environ.get("UVWAVES_CACHE_DIR")
    if chosen:
        return chosen
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "uvwaves")


@contextlib.contextmanager
def compile_lock():
    """Hold the cache's compile lock (``kernels/compile.lock``, an exclusive
    ``flock``) for the block: processes that start at once (test workers,
    Dask workers) compile a kernel one at a time, each after the other has
    written it to the cache, so the later ones load it instead (``uvwaves.jit``
    takes it around a process's outermost compile). Where the folder cannot be
    written, or the system has no ``fcntl`` (Windows), the block runs unlocked."""
    handle = None
    try:
        import fcntl
        folder = os.path.join(cache_root(), "kernels")
        os.makedirs(folder, exist_ok=True)
        handle = open(os.path.join(folder, "compile.lock"), "a")
        fcntl.flock(handle, fcntl.LOCK_EX)
    except (ImportError, OSError):
        if handle is not None:
            handle.close()
            handle = None
    try:
        yield
    finally:
        if handle is not None:
            handle.close()   # releases the lock


def _folder_for(source_file, module):
    """The cache folder for the kernels of ``source_file``, imported as ``module``
    (None if unusable). The module's name is part of the key: numba's cached
    code imports it by name (an FMU's copy has a name of its own)."""
    if source_file in _sources:
        return _sources[source_file]
    import llvmlite
    import numba
    # numba inlines the functions the kernels call from other modules (the
    # control laws, the attitude helpers): every module of the package is in the key
    digest = hashlib.sha256()
    package = _package_root(os.path.dirname(os.path.abspath(source_file)))
    for folder, subfolders, names in os.walk(package):   # top-down, subfolders in order
        subfolders[:] = sorted(name for name in subfolders if name != "__pycache__")
        for name in sorted(names):
            if name.endswith(".py"):
                path = os.path.join(folder, name)
                with open(path, "rb") as source:
                    relative = os.path.relpath(path, package).replace(os.sep, "/")
                    digest.update(relative.encode() + b"\0" + source.read())
    digest.update(f"numba {numba.__version__} llvmlite {llvmlite.__version__} "
                  f"python {sys.version}".encode())
    folder = os.path.join(cache_root(), "kernels", f"{module}-{digest.hexdigest()[:20]}")
    try:
        os.makedirs(folder, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as error:
        if not _warned:
            _warned.append(folder)
            warnings.warn(f"uvwaves: kernel cache folder {folder} is not usable ({error}); the "
                          "kernels are compiled in every process (set UVWAVES_CACHE_DIR to a "
                          "writable folder)", RuntimeWarning, stacklevel=2)
        folder = None
    else:
        verify(folder)
    _sources[source_file] = folder
    return folder


def _package_root(folder):
    """The top package's folder above ``folder`` (the last with an __init__.py)."""
    while os.path.isfile(os.path.join(os.path.dirname(folder), "__init__.py")):
        folder = os.path.dirname(folder)
    return folder


def _digest(path):
    with open(path, "rb") as data:
        return hashlib.sha256(data.read()).hexdigest()


def _cache_files(folder):
    return sorted(name for name in os.listdir(folder) if name.endswith((".nbi", ".nbc")))


def verify(folder):
    """Delete the cache files of ``folder`` whose content changed since the
    manifest recorded it; returns their names. (A file written after the
    manifest, by a process filling the folder meanwhile, is checked by
    loading it: see ``fastpath``.)"""
    try:
        with open(os.path.join(folder, MANIFEST)) as manifest:
            recorded = dict(reversed(line.split()) for line in manifest if line.strip())
    except (OSError, ValueError):
        recorded = {}
    removed = []
    for name in _cache_files(folder):
        path = os.path.join(folder, name)
        try:
            changed = name in recorded and _digest(path) != recorded[name]
        except OSError:
            continue
        if changed:
            removed.append(name)
            _remove(path)
    return removed


def _remove(path):
    try:
        os.remove(path)
    except OSError:
        pass


def record(folder=None):
    """Write the manifest of ``folder`` (every folder in use when None) after
    the kernels compiled and loaded without error in this process."""
    for target in [folder] if folder else [f for f in _sources.values() if f]:
        lines = [f"{_digest(os.path.join(target, name))} {name}\n"
                 for name in _cache_files(target)]
        handle, partial = tempfile.mkstemp(dir=target, prefix=".manifest.")
        with os.fdopen(handle, "w") as manifest:
            manifest.writelines(lines)
        os.replace(partial, os.path.join(target, MANIFEST))


def clear():
    """Delete every cache file of the folders in use (a load failed)."""
    for folder in filter(None, _sources.values()):
        for name in _cache_files(folder) + [MANIFEST]:
            _remove(os.path.join(folder, name))


def install():
    """Make numba cache this package's jitted functions in :func:`cache_root`.

    Returns False (with a one-line warning) where this numba has no cache
    locators to extend; its own caching then applies.
    """
    try:
        from numba.core import caching
        base = caching._CacheLocator
        # CacheImpl in numba >= 0.58, _CacheImpl before
        implementations = getattr(caching, "CacheImpl", None) or caching._CacheImpl
        implementations = implementations._locator_classes
    except (ImportError, AttributeError):
        warnings.warn("uvwaves: this numba has no cache locators; the kernels are compiled in "
                      "every process", RuntimeWarning, stacklevel=2)
        return False
    if any(getattr(cls, "uvwaves", False) for cls in implementations):
        return True   # installed by another copy of this package (an FMU's, or the host's)

    class KernelCacheLocator(base):
        """Cache this package's functions by source content, not path."""

        uvwaves = True

        def __init__(self, folder, stamp, py_func, py_file):
            self._folder, self._stamp = folder, stamp
            # numba names these when it refuses to cache a function
            self._py_file, self._lineno = py_file, py_func.__code__.co_firstlineno

        def get_cache_path(self):
            return self._folder

        def get_source_stamp(self):
            return self._stamp

        def get_disambiguator(self):
            return ""

        @classmethod
        def from_function(cls, py_func, py_file):
            package = py_func.__module__.split(".")[0]
            # this package, or an FMU's copy of it (in uvwaves_bundle_<build tag>)
            if not (package == "uvwaves" or package.startswith("uvwaves_")) or \
                    not os.path.isfile(py_file):
                return None
            folder = _folder_for(py_file, py_func.__module__)
            return None if folder is None else cls(folder, os.path.basename(folder), py_func, py_file)

    implementations.insert(0, KernelCacheLocator)
    return True
