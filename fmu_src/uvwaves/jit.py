"""numba, imported on the first compiled call and not before.

Importing numba and setting up its CPU target costs about 0.4 s in a fresh
process; the plant FMU with its precompiled kernel library never needs it.
So the package marks its kernels here instead of decorating them with numba
directly: :func:`kernel` stands in for ``numba.njit`` and :func:`jitable` for
``numba.extending.register_jitable``, and :func:`load` - called by the first
call of any kernel - imports numba, installs the package's kernel cache and
replaces each placeholder in its module by the compiled dispatcher. Without
numba (or with ``NUMBA_DISABLE_JIT=1``) the kernels stay plain Python.
"""

import importlib.util
import os
import platform
import sys
import threading

__all__ = ["AVAILABLE", "kernel", "jitable", "load", "KernelDispatcher"]

#: True when numba is installed and not disabled (``NUMBA_DISABLE_JIT``).
AVAILABLE = (importlib.util.find_spec("numba") is not None
             and os.environ.get("NUMBA_DISABLE_JIT", "0").strip() in ("", "0"))

_kernels = []    # the placeholders, in definition order
_jitables = []   # (function, options)
_numba = []      # the numba module once loaded


class _Kernel:
    """A kernel before numba compiled it: calling it loads numba and calls the dispatcher."""

    def __init__(self, function, options):
        self.function, self.options, self.dispatcher = function, options, None
        self.__doc__ = function.__doc__

    def __call__(self, *args):
        load()
        return self.dispatcher(*args)


def kernel(**options):
    """Decorator: the function is a numba ``njit`` kernel with ``options``
    (``cache=True`` is added where numba has a cache folder)."""
    def mark(function):
        if not AVAILABLE:
            return function
        placeholder = _Kernel(function, options)
        _kernels.append(placeholder)
        return placeholder
    return mark


def jitable(function=None, **options):
    """Decorator: a plain Python function that compiled kernels may call
    (numba's ``register_jitable`` once numba is loaded)."""
    def mark(function):
        if AVAILABLE:
            _jitables.append((function, options))
        return function
    return mark if function is None else mark(function)


def load():
    """Import numba (once), compile-on-demand every kernel, return the numba module."""
    if _numba:
        return _numba[0]
    _target_level()
    import numba
    from numba.extending import register_jitable

    from . import kernel_cache
    kernel_cache.install()
    for function, options in _jitables:
        (register_jitable(**options) if options else register_jitable)(function)
    global KernelDispatcher
    KernelDispatcher = _kernel_dispatcher(numba, kernel_cache.compile_lock)
    for placeholder in _kernels:
        dispatcher = KernelDispatcher(py_func=placeholder.function, locals={},
                                      targetoptions={"nopython": True, **placeholder.options})
        try:
            dispatcher.enable_caching()
        except RuntimeError:   # no cache folder numba can use: compile in each process
            pass
        placeholder.dispatcher = dispatcher
    _replace_placeholders()
    _numba.append(numba)
    return numba


def __getattr__(name):
    # the dispatchers' class exists once numba is loaded (unpickling one loads it)
    if name == "KernelDispatcher":
        load()
        return globals()[name]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _kernel_dispatcher(numba, lock):
    """numba's CPU dispatcher, as the package's kernels take it (see the class)."""
    from numba.core import errors, types
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.registry import CPUDispatcher
    compiling = threading.local()

    class KernelDispatcher(CPUDispatcher):
        """numba's dispatcher with two changes for the package's kernels.

        A kernel called from compiled code with a constant integer argument
        (a field's offset, a row's index) is compiled once for the integer's
        type: numba's own specializes it on each constant's value (the
        plant's kernels were 172 specializations of 104 signatures; without
        them numba's JIT of every kernel takes 26 % less time, and numba's
        lowering for the FMUs' kernel library 14 % less). Where a kernel needs the constant (a tuple
        indexed by an argument), the constant's specialization is made as
        numba's would be.

        A process's outermost compile holds the cache's lock
        (:func:`uvwaves.kernel_cache.compile_lock`), so that processes
        started at once compile a kernel once: the others wait for it, then
        load it from the cache.
        """

        def get_call_template(self, args, kws):
            plain = tuple(types.unliteral(a) for a in args)
            plain_keywords = {key: types.unliteral(value) for key, value in kws.items()}
            if plain != tuple(args) or plain_keywords != kws:
                try:
                    return super().get_call_template(plain, plain_keywords)
                except errors.TypingError:
                    pass
            return super().get_call_template(args, kws)

        def compile(self, sig):
            if getattr(compiling, "active", False):
                return super().compile(sig)
            # numba's own (in-process, reentrant) lock first, then the cache's:
            # a thread inside another compile holds numba's when it gets here
            with global_compiler_lock:
                compiling.active = True
                try:
                    with lock():
                        return super().compile(sig)
                finally:
                    compiling.active = False

    KernelDispatcher.__module__, KernelDispatcher.__qualname__ = __name__, "KernelDispatcher"
    return KernelDispatcher


def _replace_placeholders():
    """Put each kernel's dispatcher in place of its placeholder in every module
    of its package that holds it (the defining module, and those that import
    it by name), so that compiled callers see a dispatcher, not a Python object."""
    dispatchers = {id(placeholder): placeholder.dispatcher for placeholder in _kernels}
    packages = {placeholder.function.__module__.split(".")[0] for placeholder in _kernels}
    for name, module in list(sys.modules.items()):
        if module is None or name.split(".")[0] not in packages:
            continue
        for attribute, value in list(vars(module).items()):
            if isinstance(value, _Kernel) and id(value) in dispatchers:
                setattr(module, attribute, dispatchers[id(value)])


def _target_level():
    """Make numba compile for the x86-64 level the precompiled kernel runs on
    this CPU (``kernel.levels.CPU_LEVELS``: the best it has, by CPUID, or the one
    ``UVWAVES_CPU`` names), so that the JIT kernel and an FMU's library
    compute the same bits. Only before numba's import (numba reads its target
    then, for the whole process); a ``NUMBA_CPU_NAME`` already set (the user's,
    or a uvwaves parent process's) is kept unless ``UVWAVES_CPU`` names a
    level. Raises ``kernel.levels.CpuLevelError`` for a ``UVWAVES_CPU`` that
    is refused."""
    from .kernel.levels import CPU_VARIABLE, choose_level, level_features
    requested = os.environ.get(CPU_VARIABLE, "").strip()
    if "numba" in sys.modules or ("NUMBA_CPU_NAME" in os.environ and not requested) or \
            platform.machine().lower() not in ("x86_64", "amd64"):
        return
    import llvmlite.binding as llvm
    features = {name for name, present in llvm.get_host_cpu_features().items() if present}
    level = choose_level(requested, lambda candidate: set(level_features(candidate)) <= features)
    if level is not None:
        os.environ["NUMBA_CPU_NAME"], os.environ["NUMBA_CPU_FEATURES"] = level, ""
