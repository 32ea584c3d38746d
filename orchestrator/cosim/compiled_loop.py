"""The master's inner loop compiled: ``step_loop.c`` over the FMUs fmpy loaded.

fmpy reads, extracts, loads and instantiates the FMUs as before
(:class:`~uvwaves_orchestrator.cosim.master.FMUInstance`); this module hands
the C loop what the Python loop (``master._StepLoop``) calls per step: each
FMU's doStep and its Real get and set functions (fmpy's ctypes function
pointers), its instance handle, the value references and the very ctypes
buffers the Python loop reads and writes, and the connections as runs of
values to copy. The C loop makes the same calls in the same order, so its
results are the Python loop's bit for bit (``tests/test_master.py``); it
runs a chunk of steps and returns, and events, checkpoints, the progress bar
and Ctrl-C stay with the master between chunks.

A C helper rather than numba calling the ctypes pointers: numba bakes a
ctypes function's address into the compiled code, so the loop would be
compiled again for every run (seconds, against a run's fraction of a
second), while the helper is compiled once per machine with the C compiler
the FMUs' build uses and kept in the precompiled folder. Without a C
compiler, or with a connection or record of a Boolean, Integer or String
variable (values the loop moves as doubles only), the master keeps the
Python loop.
"""

import ctypes
import hashlib
import pathlib
import warnings

__all__ = ["available", "CompiledSteps", "STAGE", "OUTCOME", "CALLS"]

_SOURCE = pathlib.Path(__file__).with_name("step_loop.c")
_DOUBLE = ctypes.sizeof(ctypes.c_double)

#: ``uvw_stage`` of step_loop.c: one FMU in the loop
STAGE = type("STAGE", (ctypes.Structure,), {"_fields_": [
    ("fmi3", ctypes.c_int), ("feedthrough", ctypes.c_int),
    ("component", ctypes.c_void_p), ("get", ctypes.c_void_p), ("set", ctypes.c_void_p),
    ("do_step", ctypes.c_void_p),
    ("get_references", ctypes.POINTER(ctypes.c_uint)), ("n_get", ctypes.c_size_t),
    ("outputs", ctypes.POINTER(ctypes.c_double)),
    ("set_references", ctypes.POINTER(ctypes.c_uint)), ("n_set", ctypes.c_size_t),
    ("inputs", ctypes.POINTER(ctypes.c_double)),
    ("n_copies", ctypes.c_size_t),
    ("copy_to", ctypes.POINTER(ctypes.c_void_p)), ("copy_from", ctypes.POINTER(ctypes.c_void_p)),
    ("copy_count", ctypes.POINTER(ctypes.c_size_t)),
    ("step_times", ctypes.POINTER(ctypes.c_double)), ("n_step_times", ctypes.c_size_t)]})

#: ``uvw_outcome``: where a run of steps ended (and, paced, its late steps)
OUTCOME = type("OUTCOME", (ctypes.Structure,), {"_fields_": [
    ("steps_done", ctypes.c_long), ("rows", ctypes.c_long), ("stage", ctypes.c_int),
    ("status", ctypes.c_int), ("call", ctypes.c_int), ("time", ctypes.c_double),
    ("late", ctypes.c_long), ("worst_late", ctypes.c_double), ("waited", ctypes.c_double)]})

#: ``uvw_pacing``: wall seconds per simulated second (0: not paced), the
#: origin on the monotonic clock [s], the simulated time there [s], and how
#: far behind its deadline a step counts as late [s] (master.Pacer)
PACING = type("PACING", (ctypes.Structure,), {"_fields_": [
    ("pace", ctypes.c_double), ("origin", ctypes.c_double), ("origin_time", ctypes.c_double),
    ("late_after", ctypes.c_double)]})

#: the ``UVW_CALL_*`` codes: which call of a stage failed
CALLS = {1: "set", 2: "get", 3: "step", 4: "terminate"}

_library = None


def _load():
    """The compiled loop's ``uvw_run_steps``, built into the precompiled
    folder on first use (named by the digest of its source and compiler);
    None without a C compiler for this machine, or (with one warning) where
    it cannot be built or loaded: the master keeps its Python loop."""
    global _library
    if _library is None:
        from ..toolchain import native
        command = native.compiler()
        if command is None:
            _library = False
            return None
        digest = hashlib.sha256(_SOURCE.read_bytes() + command.encode()).hexdigest()[:12]
        path = native.precompiled_folder() / f"uvwaves-step-loop-{digest}.so"
        try:
            if not path.exists():
                native.compile_library((_SOURCE,), path, flags=("-fPIC",),
                                       what="the master's step loop")
            function = ctypes.CDLL(str(path)).uvw_run_steps
        except (OSError, RuntimeError) as error:
            warnings.warn(f"the master's compiled step loop is not available ({error}); "
                          "running the Python loop", RuntimeWarning, stacklevel=2)
            _library = False
        else:
            function.restype = ctypes.c_int
            function.argtypes = (
                ctypes.POINTER(STAGE), ctypes.c_int, ctypes.c_int, ctypes.c_double,
                ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_long, ctypes.c_long,
                ctypes.c_long, ctypes.c_long, ctypes.POINTER(ctypes.c_void_p), ctypes.c_int,
                ctypes.POINTER(ctypes.c_double), ctypes.c_long, ctypes.POINTER(PACING),
                ctypes.c_long, ctypes.POINTER(OUTCOME))
            _library = function
    return _library or None


def available(loop):
    """Whether the compiled loop can run the master's ``loop``
    (``master._StepLoop``): a C compiler here, and every stage's outputs and
    inputs Real."""
    return all(stage.get_access is not None and (stage.inputs is None
                                                 or stage.set_access is not None)
               for stage in loop.stages) and _load() is not None


def _address(function):
    return ctypes.cast(function, ctypes.c_void_p).value


class CompiledSteps:
    """The master's ``loop`` (``master._StepLoop``) as the C loop's stages,
    with room for ``capacity`` recorded rows a chunk, paced by ``pacer``
    (``master.Pacer``; its origin, taken when it was made, is the C loop's
    too). :meth:`run` runs steps ``first ... end - 1`` of the scenario's
    ``n_steps``; ``outcome.late``, ``outcome.worst_late`` and
    ``outcome.waited`` count over all of them."""

    def __init__(self, loop, jacobi, pacer=None, timing=None, capacity=4096):
        self._run = _load()
        self.timing = timing
        self.pacing = PACING() if pacer is None else PACING(
            pacer.pace, pacer.origin, pacer.origin_time, pacer.LATE_AFTER)
        self.jacobi = jacobi
        self.stages = (STAGE * len(loop.stages))()
        self._kept = []     # the arrays the stages point into
        for target, stage in zip(self.stages, loop.stages):
            function, component, size, references, buffer = stage.get_access
            target.fmi3, target.feedthrough = stage.instance.fmi3, stage.feedthrough
            target.component = component
            target.get, target.do_step = _address(function), _address(
                stage.instance.step_function())
            target.get_references, target.n_get, target.outputs = references, size, buffer
            if stage.set_access is not None:
                function, _, size, references, buffer = stage.set_access
                target.set = _address(function)
                target.set_references, target.n_set, target.inputs = references, size, buffer
            count = len(stage.copies)
            copy_to, copy_from = (ctypes.c_void_p * max(1, count))(), \
                (ctypes.c_void_p * max(1, count))()
            copy_count = (ctypes.c_size_t * max(1, count))()
            for i, (to, source, size) in enumerate(stage.copies):
                copy_to[i], copy_from[i], copy_count[i] = to, source, size // _DOUBLE
            target.n_copies, target.copy_to, target.copy_from, target.copy_count = (
                count, copy_to, copy_from, copy_count)
            times = (ctypes.c_double * capacity)()
            target.step_times, target.n_step_times = times, 0
            self._kept += [copy_to, copy_from, copy_count, times]
        self.n_record = len(loop.record)
        self.record = (ctypes.c_void_p * max(1, self.n_record))(
            *(ctypes.addressof(buffer) + index * _DOUBLE for buffer, index in loop.record))
        self.capacity = capacity
        self.rows = (ctypes.c_double * (capacity * (1 + self.n_record)))()
        self.outcome = OUTCOME()

    def run(self, scenario, first, end):
        """Steps ``first ... end - 1`` (at most ``capacity`` of them), or
        fewer: up to a failure or a full record buffer. Returns ``(failed,
        rows)``: ``failed`` True at a failure (``self.outcome`` says where),
        ``rows`` the recorded ``(time, values)`` pairs;
        ``self.outcome.steps_done`` the steps done. The sampled doStep times
        go to the ``timing`` (``master.StepTiming``)."""
        end = min(end, first + self.capacity)
        every = 0 if self.timing is None else self.timing.SAMPLE_EVERY
        failed = self._run(self.stages, len(self.stages), int(self.jacobi), scenario.start,
                           scenario.step, scenario.last_step, scenario.stop, first, end,
                           scenario.n_steps, scenario.record_every, self.record, self.n_record,
                           self.rows, self.capacity, ctypes.byref(self.pacing), every,
                           ctypes.byref(self.outcome))
        if self.timing is not None:
            for index, stage in enumerate(self.stages):
                self.timing.add(index, stage.step_times[:stage.n_step_times])
                stage.n_step_times = 0
        width = 1 + self.n_record
        values = self.rows[:self.outcome.rows * width]
        return bool(failed), [(values[i], values[i + 1:i + width])
                              for i in range(0, len(values), width)]
