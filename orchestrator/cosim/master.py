"""The co-simulation master: FMI 2.0 and 3.0 co-simulation FMUs driven through fmpy.

Two layers, as in fmpy itself:

* :class:`FMUInstance` - one FMU instance (FMI 2.0 or 3.0, so systems may mix
  them): instantiation with a logger that
  keeps the FMU's messages, typed and batched value access by name,
  initialization, stepping that reports the FMI status, and a ``close``
  that always frees the instance;
* :func:`cosimulate` - the master algorithm: fixed communication step
  ``h`` with integer step counting (``t_k = t0 + k h``), Gauss-Seidel in a
  stated order (default) or Jacobi, initial outputs propagated through the
  connections before the first step, one get and one set call per FMU and
  step, results handed to a recorder as they are produced, and every
  instance terminated and freed on every path (success, FMU failure,
  Ctrl-C). Its steps run in the compiled loop (:mod:`.compiled_loop`, the
  same calls) where it can, else in the Python loop here, the reference;
  either paces them to the wall clock (:class:`Pacer`) and samples each
  instance's step time (:class:`StepTiming`).

Gauss-Seidel: for each instance in order, set its inputs from the latest
outputs, step it, read its outputs; a later instance sees the new outputs
of an earlier one. An instance with direct feedthrough (an output its
modelDescription declares dependent on an input) is read after its inputs
are set and before it steps: its outputs at ``t_k`` for the inputs of
``t_k``, which is what the next instance must see (after the step they
would be those of ``t_k + h`` with the inputs held: the same for a stateless
law, not for the sensors). With a controller first and the plant second
this is the controller sampled at ``t_k`` and held over the step; with
sensors, controller, plant the controller reads the measurements of ``t_k``.
Jacobi: every instance gets the outputs of ``t_k``, then all step.
"""

import atexit
import ctypes
import dataclasses
import os
import shutil
import statistics
import time as clock

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.fmi3 import FMU3Slave

from . import compiled_loop
from .scenario import REAL_TIME_ALLOWED, is_real_time_factor, value_kind

__all__ = ["FMUInstance", "CosimulationResult", "cosimulate", "Pacer", "StepTiming",
           "STATUS_NAMES", "STEP_LOOPS"]

#: who runs a co-simulation's steps (:func:`cosimulate`'s ``step_loop``)
STEP_LOOPS = ("auto", "compiled", "python")
#: the compiled loop's chunks last about this long [s]: Ctrl-C and progress between them
CHUNK_SECONDS = 0.05

STATUS_NAMES = ("ok", "warning", "discard", "error", "fatal", "pending")
_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = (ctypes.c_size_t, ctypes.c_size_t)
_libc.free.argtypes = (ctypes.c_void_p,)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(_libc.free)
_MAX_MESSAGES = 200
#: (path, modification time, size) of an FMU -> its folder, extracted once per process
_EXTRACTED = {}


def _extracted(path):
    """The FMU's unzipped folder, shared by its instances (its files are read
    only): a sweep's thousands of runs unzip each FMU once, and the FMU's
    resources enter ``sys.path`` once. The folders go at exit."""
    status = os.stat(path)
    key = (os.path.realpath(path), status.st_mtime_ns, status.st_size)
    folder = _EXTRACTED.get(key)
    if folder is None or not os.path.isdir(folder):
        if not _EXTRACTED:
            atexit.register(_remove_extracted)
        folder = _EXTRACTED[key] = extract(path)
    return folder


def _remove_extracted():
    for folder in _EXTRACTED.values():
        shutil.rmtree(folder, ignore_errors=True)
    _EXTRACTED.clear()


class FMUInstance:
    """One instance of an FMI 2.0 or FMI 3.0 co-simulation FMU.

    Parameters
    ----------
    path : str or Path
        The ``.fmu`` file.
    name : str
        Instance name (shown in the FMU's log messages).
    description : fmpy ModelDescription, optional
        Read from the file when not given.
    """

    def __init__(self, path, name, description=None):
        self.path = str(path)
        self.name = name
        self.description = description or read_model_description(self.path)
        if self.description.coSimulation is None:
            raise ValueError(f"{self.path}: not a co-simulation FMU")
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.messages = []
        self.fatal = False
        self.fmi3 = self.description.fmiVersion.startswith("3")
        self._directory = _extracted(self.path)
        slave = FMU3Slave if self.fmi3 else FMU2Slave
        self._fmu = slave(guid=self.description.guid, unzipDirectory=self._directory,
                          modelIdentifier=self.description.coSimulation.modelIdentifier,
                          instanceName=name)
        self._instantiated = False
        self._do_step = None
        try:
            if self.fmi3:
                self._fmu.instantiate(loggingOn=True, logMessage=self._log3)
            else:
                self._callbacks = fmi2CallbackFunctions()
                self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log2)
                self._callbacks.allocateMemory = _ALLOCATE
                self._callbacks.freeMemory = _FREE
                self._fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        except Exception:
            self._fmu.freeLibrary()
            raise
        self._instantiated = True

    def _log2(self, environment, instance, status, category, message):
        self._log(status, message)

    def _log3(self, environment, status, category, message):
        self._log(status, message)

    def _log(self, status, message):
        self.messages.append((STATUS_NAMES[status] if 0 <= status < 6 else str(status),
                              message.decode("utf-8", "replace")))
        del self.messages[:-_MAX_MESSAGES]

    @property
    def fmu(self):
        """The underlying fmpy :class:`~fmpy.fmi2.FMU2Slave` or :class:`~fmpy.fmi3.FMU3Slave`."""
        return self._fmu

    def last_problem(self):
        """The latest warning/discard/error/fatal message, or ''."""
        for status, message in reversed(self.messages):
            if status != "ok":
                return message
        return ""

    # ------------------------------------------------------------------
    def _groups(self, names):
        groups = {}
        for position, name in enumerate(names):
            variable = self.variables[name]
            vrs, positions = groups.setdefault(value_kind(variable.type), ([], []))
            vrs.append(variable.valueReference)
            positions.append(position)
        return groups

    def _raw_real(self, name, vrs):
        """fmi2Get/SetReal (fmi3Get/SetFloat64) through fmpy's ctypes function
        with preallocated arrays: fmpy's Python wrapper costs more than the call."""
        function = self._fmu._functions[name]
        component = self._fmu.component
        size = len(vrs)
        references = (ctypes.c_uint * size)(*vrs)
        buffer = (ctypes.c_double * max(1, size))()
        return function, component, size, references, buffer

    def _raw_call(self, kind, vrs):
        """``(call, buffer, access)`` for kind "Get" or "Set" of Real variables
        ``vrs``: ``access`` is ``(function, component, size, references,
        buffer)``, what the compiled loop calls (compiled_loop)."""
        name = f"fmi3{kind}Float64" if self.fmi3 else f"fmi2{kind}Real"
        access = self._raw_real(name, vrs)
        function, component, size, references, buffer = access
        if self.fmi3:
            return (lambda: function(component, references, size, buffer, size)), buffer, access
        return (lambda: function(component, references, size, buffer)), buffer, access

    def buffered_getter(self, names):
        """``(get, buffer, access)``: ``get()`` reads ``names`` into the ctypes
        array ``buffer`` (by position) and returns the FMI status; one FMI call
        for Real variables (``access`` its function and arguments, see
        :meth:`_raw_call`), through fmpy's wrappers per type otherwise
        (``access`` None)."""
        groups = self._groups(names)
        if list(groups) == ["Real"]:
            return self._raw_call("Get", groups["Real"][0])
        buffer = (ctypes.c_double * max(1, len(names)))()
        functions = self._get

        def get():
            for kind, (vrs, positions) in groups.items():
                for position, value in zip(positions, functions[kind](vrs)):
                    buffer[position] = float(value)
            return 0
        return get, buffer, None

    def buffered_setter(self, names):
        """``(set, buffer, access)``: ``set()`` writes the ctypes array
        ``buffer`` to ``names`` (by position) and returns the FMI status
        (``access`` as :meth:`buffered_getter`'s)."""
        groups = self._groups(names)
        if list(groups) == ["Real"]:
            return self._raw_call("Set", groups["Real"][0])
        buffer = (ctypes.c_double * max(1, len(names)))()
        functions = self._set

        def set_():
            for kind, (vrs, positions) in groups.items():
                functions[kind](vrs, [buffer[p] for p in positions])
            return 0
        return set_, buffer, None

    def setter(self, names):
        """A function that sets ``names`` from a list of values, one FMI call per type."""
        call, buffer, _ = self.buffered_setter(names)
        size = len(names)

        def set_values(values):
            buffer[:size] = [float(value) for value in values]
            status = call()
            if status > 1:
                raise FMICallException("set", status)
        return set_values

    def getter(self, names):
        """A function returning the values of ``names`` as a list, one FMI call per type."""
        groups = self._groups(names)
        if list(groups) != ["Real"]:   # keep Integer values integers
            functions, size = self._get, len(names)

            def get():
                result = [None] * size
                for kind, (vrs, positions) in groups.items():
                    for position, value in zip(positions, functions[kind](vrs)):
                        result[position] = value
                return result
            return get
        call, buffer, _ = self._raw_call("Get", groups["Real"][0])
        size = len(names)

        def get_real():
            status = call()
            if status > 1:
                raise FMICallException("get", status)
            return buffer[:size]
        return get_real

    def step_function(self):
        """fmpy's ctypes function of the FMU's doStep (fmi2DoStep, fmi3DoStep)."""
        return self._fmu._functions["fmi3DoStep" if self.fmi3 else "fmi2DoStep"]

    def raw_step(self):
        """A function ``(time, step) -> status`` calling doStep directly."""
        component = self._fmu.component
        function = self.step_function()
        if self.fmi3:
            flags = [ctypes.c_bool(False) for _ in range(3)]
            last = ctypes.c_double()
            pointers = [ctypes.byref(flag) for flag in flags] + [ctypes.byref(last)]

            def do_step(time, step):
                status = function(component, time, step, 1, *pointers)
                if flags[1].value and status < 2:   # terminateSimulation
                    self.messages.append(("error", "the FMU asked to terminate the simulation"))
                    return 3
                return status
            return do_step
        return lambda time, step: function(component, time, step, 1)

    def step_status(self, status):
        """The status name of a doStep result (marks the instance dead on Fatal)."""
        if status == 4:
            self.fatal = True
        return STATUS_NAMES[status] if 0 <= status < 6 else str(status)

    def set_values(self, values):
        """Set variables by name ({name: value})."""
        self.setter(list(values))(list(values.values()))

    def get_values(self, names):
        """Values of ``names`` as a list."""
        return self.getter(list(names))()

    @property
    def _set(self):
        fmu = self._fmu
        if self.fmi3:
            return {"Real": fmu.setFloat64,
                    "Integer": lambda vrs, v: fmu.setInt32(vrs, [int(x) for x in v]),
                    "Boolean": lambda vrs, v: fmu.setBoolean(vrs, [bool(x) for x in v]),
                    "String": lambda vrs, v: fmu.setString(vrs, [str(x) for x in v])}
        return {"Real": fmu.setReal,
                "Integer": lambda vrs, v: fmu.setInteger(vrs, [int(x) for x in v]),
                "Boolean": lambda vrs, v: fmu.setBoolean(vrs, [bool(x) for x in v]),
                "String": lambda vrs, v: fmu.setString(vrs, [str(x).encode() for x in v])}

    @property
    def _get(self):
        fmu = self._fmu
        if self.fmi3:
            return {"Real": fmu.getFloat64, "Integer": fmu.getInt32, "Boolean": fmu.getBoolean,
                    "String": fmu.getString}
        return {"Real": fmu.getReal, "Integer": fmu.getInteger, "Boolean": fmu.getBoolean,
                "String": lambda vrs: [s.decode() for s in fmu.getString(vrs)]}

    def initialize(self, start_time, stop_time, start_values):
        """Enter initialization mode at ``start_time``, set the start values, exit.

        Returns the status name of exitInitializationMode: "ok", or "error"
        where the FMU refuses its parameters (its log says why).
        """
        if self.fmi3:
            self._fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        else:
            self._fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
            self._fmu.enterInitializationMode()
        if start_values:
            self.set_values(start_values)
        try:
            self._fmu.exitInitializationMode()
        except FMICallException as error:
            if error.status == 4:
                self.fatal = True
            return STATUS_NAMES[error.status]
        return "ok"

    def step(self, time, step):
        """doStep; returns the status name ("ok", "warning", "discard", ...)."""
        if self._do_step is None:
            self._do_step = self.raw_step()
        return self.step_status(self._do_step(time, step))

    def save_state(self):
        """The instance's FMU state, serialized (bytes)."""
        state = self.fmu.getFMUState()
        try:
            return bytes(self.fmu.serializeFMUState(state))
        finally:
            self.fmu.freeFMUState(state)

    def restore_state(self, data):
        """Put the instance in a state :meth:`save_state` gave."""
        deserialize = getattr(self.fmu, "deSerializeFMUstate", None) or \
            self.fmu.deserializeFMUState
        state = deserialize(data)
        try:
            self.fmu.setFMUState(state)
        finally:
            self.fmu.freeFMUState(state)

    def close(self):
        """Terminate (unless the FMU died) and free the instance; idempotent."""
        if self._instantiated:
            self._instantiated = False
            try:
                if not self.fatal:
                    self._fmu.terminate()
            except FMICallException:
                pass
            finally:
                self._fmu.freeInstance()


@dataclasses.dataclass
class CosimulationResult:
    """How a co-simulation ended.

    ``status`` is "ok", "discard", "error", "fatal" or "interrupted";
    ``message`` says why it stopped early (with the FMU's own log message);
    ``time`` is the last communication point reached [s]; ``step_loop``
    who ran the steps ("compiled" or "python"); ``stepping_time`` the wall
    time from the first step to the end [s]; paced runs (``real_time``, the
    factor asked for) count the steps later than ``Pacer.LATE_AFTER`` and the
    worst lateness [s]; ``step_timing`` is :meth:`StepTiming.summary` (None
    untimed).
    """

    status: str
    message: str
    time: float
    steps: int
    wall_time: float
    guids: dict
    step_loop: str = "python"
    stepping_time: float = 0.0
    real_time: float = None
    late_steps: int = 0
    worst_lateness: float = 0.0
    step_timing: dict = None


class Pacer:
    """Real-time pacing: each communication step ends at an absolute
    deadline from the origin (the monotonic clock when this is made, the
    simulated time ``origin_time`` there), ``origin + (t - origin_time) /
    factor``, so that no drift builds up; a step whose end (or wake-up from
    the sleep to its deadline) is more than :attr:`LATE_AFTER` behind it is
    late. The compiled loop does the same in C (``step_loop.c``)."""

    #: how far behind its deadline a step counts as late [s]
    LATE_AFTER = 1e-3

    def __init__(self, factor, origin_time):
        check_real_time(factor)
        self.factor, self.pace = float(factor), 1.0 / float(factor)
        self.origin, self.origin_time = clock.monotonic(), origin_time
        self.late, self.worst_late, self.waited = 0, 0.0, 0.0

    def __call__(self, t):
        """Sleep to the deadline of the step that ended at ``t`` [s]."""
        deadline = self.origin + (t - self.origin_time) * self.pace
        now = clock.monotonic()
        if now < deadline:
            clock.sleep(deadline - now)
            woken = clock.monotonic()
            self.waited += woken - now
            now = woken
        self.worst_late = max(self.worst_late, now - deadline)
        self.late += now - deadline > self.LATE_AFTER


def check_real_time(factor):
    """A ValueError naming ``real_time`` where ``factor`` is no real-time factor."""
    if not is_real_time_factor(factor):
        raise ValueError(f"parameter 'real_time' = {factor!r} is not allowed: "
                         f"{REAL_TIME_ALLOWED}")


class StepTiming:
    """Each instance's doStep wall time, sampled every
    :attr:`SAMPLE_EVERY`-th step (counted from the run's start) by either
    loop, and the master's own share of the stepping time: what is not the
    instances' steps (their mean sampled time times the steps) nor a paced
    run's sleeps, that is the gets, sets, copies, recording and the loop
    itself. Two clock reads per instance on one step in sixteen cost the
    loop about 0.1 % of a 5 us step."""

    #: one step in this many is timed
    SAMPLE_EVERY = 16

    def __init__(self, names):
        self.names = list(names)
        self.samples = [[] for _ in self.names]

    def add(self, index, times):
        """The sampled doStep times [s] of instance ``index``."""
        self.samples[index].extend(times)

    def summary(self, stepping_time, steps, waited=0.0):
        """``{instance: {median_us, p99_us, samples}, "master_share": ...}``
        for a run of ``steps`` steps in ``stepping_time`` [s] of which it
        slept ``waited`` [s] to its deadlines (the share None without
        samples)."""
        summary, stepped = {}, 0.0
        for name, samples in zip(self.names, self.samples):
            ordered = sorted(samples)
            if not ordered:
                summary[name] = {"median_us": None, "p99_us": None, "samples": 0}
                continue
            summary[name] = {"median_us": 1e6 * statistics.median(ordered),
                             "p99_us": 1e6 * ordered[min(len(ordered) - 1,
                                                         int(0.99 * len(ordered)))],
                             "samples": len(ordered)}
            stepped += statistics.fmean(ordered) * steps
        working = stepping_time - waited
        sampled = all(self.samples) and working > 0.0
        summary["master_share"] = 1.0 - stepped / working if sampled else None
        return summary


class _Wiring:
    """Precomputed per-instance value-reference lists for the step loop."""

    def __init__(self, instances, connections, record):
        self.reads = {name: [] for name in instances}
        for connection in connections:
            if connection.source_variable not in self.reads[connection.source_instance]:
                self.reads[connection.source_instance].append(connection.source_variable)
        for qualified in record:
            instance, _, variable = qualified.partition(".")
            if variable not in self.reads[instance]:
                self.reads[instance].append(variable)
        # Inputs of each instance: (target variable, source instance, index in its reads).
        self.feeds = {name: [] for name in instances}
        for connection in connections:
            self.feeds[connection.target_instance].append(
                (connection.target_variable, connection.source_instance,
                 self.reads[connection.source_instance].index(connection.source_variable)))
        self.record = [(q.partition(".")[0], self.reads[q.partition(".")[0]].index(q.partition(".")[2]))
                       for q in record]


class _Stage:
    """One instance in the step loop: its raw doStep, its output buffer, and its
    inputs' buffer with where each input comes from."""

    def __init__(self, name, instance, reads, targets):
        self.name, self.instance = name, instance
        inputs = {v.name for v in instance.description.modelVariables if v.causality == "input"}
        #: an output declared to depend on an input: read before the step
        self.feedthrough = any(v.name in inputs for unknown in instance.description.outputs
                               for v in unknown.dependencies or ())
        self.do_step = instance.raw_step()
        self.get, self.outputs, self.get_access = instance.buffered_getter(reads)
        self.set, self.inputs, self.set_access = (instance.buffered_setter(targets) if targets
                                                  else (None, None, None))
        self.feeds = []
        self.copies = []

    def plan_copies(self):
        """The feeds as runs of consecutive values: (to, from, bytes) for memmove."""
        size = ctypes.sizeof(ctypes.c_double)
        runs = []
        for position, outputs, index in self.feeds:
            if runs and runs[-1][1] is outputs and runs[-1][0] + runs[-1][3] == position \
                    and runs[-1][2] + runs[-1][3] == index:
                runs[-1][3] += 1
            else:
                runs.append([position, outputs, index, 1])
        base = ctypes.addressof(self.inputs) if self.inputs is not None else 0
        self.copies = [(base + position * size, ctypes.addressof(outputs) + index * size,
                        count * size) for position, outputs, index, count in runs]


class _StepLoop:
    """The per-step work of :func:`cosimulate`, prepared once: every value
    moves between preallocated ctypes buffers, one get and one set call per
    FMU and step, with no per-step lists."""

    def __init__(self, instances, wiring, order):
        targets = {name: [target for target, _, _ in wiring.feeds[name]] for name in instances}
        self.stages = [_Stage(name, instances[name], wiring.reads[name], targets[name])
                       for name in order]
        by_name = {stage.name: stage for stage in self.stages}
        for stage in self.stages:
            stage.feeds = [(position, by_name[source].outputs, index) for position,
                           (_, source, index) in enumerate(wiring.feeds[stage.name])]
            stage.plan_copies()
        self.record = [(by_name[name].outputs, index) for name, index in wiring.record]

    @staticmethod
    def feed(stage, memmove=ctypes.memmove):
        for target, source, size in stage.copies:
            memmove(target, source, size)
        status = stage.set()
        if status > 1:
            raise FMICallException("set", status)

    def read_all(self):
        for stage in self.stages:
            self.check(stage, stage.get())

    @staticmethod
    def check(stage, status):
        if status > 1:
            raise FMICallException("get/set", status)


def cosimulate(scenario, fmu_paths, connections, record, recorder=None, progress=None,
               descriptions=None, checkpoint=None, resume=None, step_loop="auto",
               real_time=None, timing=True):
    """Run a bound scenario.

    Parameters
    ----------
    scenario : uvwaves_orchestrator.cosim.scenario.Scenario
        Experiment, instances, algorithm and order.
    fmu_paths : dict
        Instance name -> FMU file.
    connections : list of Connection
        As returned by ``Scenario.bind``.
    record : list of str
        Recorded "instance.variable" names.
    recorder : callable, optional
        ``recorder(time, values)`` for every recorded communication point,
        called as the run goes (so results survive a failure).
    progress : callable, optional
        ``progress(steps_done, n_steps)`` after every step.
    descriptions : dict, optional
        Instance name -> its FMU's fmpy ModelDescription, when already read.
    checkpoint : callable, optional
        ``checkpoint(steps_done, time, states)`` every ``scenario.checkpoint_steps``
        steps, ``states`` the FMUs' serialized states by instance name.
    resume : (int, dict), optional
        ``(steps_done, states)`` of a checkpoint: the FMUs are initialized,
        put in those states, and the run goes on from there.
    step_loop : {"auto", "compiled", "python"}
        Who runs the steps: the compiled loop (:mod:`.compiled_loop`; the
        same calls, so the same results bit for bit), the Python loop (the
        reference), or (auto) the compiled one wherever it can (a C compiler
        here, Real connections and records), else the Python one.
    real_time : float, optional
        Pace the steps to the wall clock at this real-time factor (1: real
        time; :class:`Pacer`), from the first step.
    timing : bool
        Sample each instance's doStep time (:class:`StepTiming`).

    Returns
    -------
    CosimulationResult
    """
    if step_loop not in STEP_LOOPS:
        raise ValueError(f"parameter 'step_loop' = {step_loop!r} is not allowed: one of "
                         f"{', '.join(STEP_LOOPS)}")
    if real_time is not None:
        check_real_time(real_time)   # before anything is loaded
    instances = {}
    run = _Run(clock.perf_counter(), instances)
    status, message, steps_done = "ok", "", 0
    time_now = scenario.start
    try:
        for name in scenario.instances:
            instances[name] = FMUInstance(fmu_paths[name], name,
                                          (descriptions or {}).get(name))
        for name, spec in scenario.instances.items():
            outcome = instances[name].initialize(scenario.start, scenario.stop, spec.parameters)
            problem = [m for s, m in instances[name].messages if s in ("error", "fatal")]
            if outcome != "ok" or problem:
                status = outcome if outcome in ("error", "fatal") else "error"
                message = f"{name}: {problem[-1] if problem else 'initialization ' + outcome}"
                return _result(status, message, time_now, 0, run)

        wiring = _Wiring(instances, connections, record)
        loop = _StepLoop(instances, wiring, scenario.order)
        # Initial outputs through the connections (twice: any order settles
        # for feedthrough chains of length two, like controller and plant).
        loop.read_all()
        for _ in range(2):
            for stage in loop.stages:
                loop.feed(stage)
                loop.check(stage, stage.get())

        def emit(t):
            if recorder is not None:
                recorder(t, [buffer[index] for buffer, index in loop.record])

        first = 0
        if resume is not None:
            first, states = resume
            for name, data in states.items():
                instances[name].restore_state(data)
            loop.read_all()
        else:
            emit(scenario.start)
        n_steps, step = scenario.n_steps, scenario.step
        last, every = n_steps - 1, scenario.checkpoint_steps
        jacobi = scenario.algorithm == "jacobi"
        stages, feed = loop.stages, loop.feed
        events = {}
        for event in scenario.events:
            events.setdefault(event.step(scenario.start, step), []).append(event)
        compiled = step_loop != "python" and compiled_loop.available(loop)
        if step_loop == "compiled" and not compiled:
            raise ValueError("step_loop 'compiled' is not possible here: it needs a C compiler "
                             "and Real connections and records only")
        run.stepping, run.first = clock.perf_counter(), first
        run.pacer = None if real_time is None else Pacer(real_time, scenario.start
                                                         + first * scenario.step)
        pacer = run.pacer
        run.timing = StepTiming(stage.name for stage in loop.stages) if timing else None
        timed = run.timing is not None
        if compiled:
            run.step_loop = "compiled"
            return _run_compiled(scenario, run, loop, events, first, recorder, progress,
                                 checkpoint)
        for k in range(first, n_steps):
            time_now = scenario.start + k * step
            if k == last:
                step = scenario.last_step
            if k in events:
                problem = _apply_events(instances, events[k], time_now)
                if problem:
                    return _result("error", problem, time_now, k, run)
                loop.read_all()   # the commands of the new parameters, for either algorithm
            if jacobi:
                for stage in stages:
                    feed(stage)
            for index, stage in enumerate(stages):
                if not jacobi and stage.feeds:
                    feed(stage)
                if not jacobi and stage.feedthrough and stage.get() > 1:
                    loop.check(stage, 3)
                if timed and k % StepTiming.SAMPLE_EVERY == 0:
                    began = clock.monotonic()
                    status = stage.do_step(time_now, step)
                    run.timing.add(index, (clock.monotonic() - began,))
                else:
                    status = stage.do_step(time_now, step)
                if status > 1:
                    status = stage.instance.step_status(status)
                    message = (f"{stage.name} returned {status} in the step from "
                               f"t = {time_now:.6g} s: "
                               f"{stage.instance.last_problem() or 'no message'}")
                    return _result(status, message, time_now, k, run)
                if not jacobi and not stage.feedthrough and stage.get() > 1:
                    loop.check(stage, 3)
            if jacobi:
                loop.read_all()
            steps_done = k + 1
            time_now = scenario.stop if k == last else scenario.start + steps_done * step
            if pacer is not None:
                pacer(time_now)
            if steps_done % scenario.record_every == 0 or steps_done == n_steps:
                emit(time_now)
            _between_steps(instances, steps_done, time_now, n_steps, every, checkpoint,
                           progress)
        return _result("ok", "", time_now, steps_done, run)
    except KeyboardInterrupt:
        return _interrupted(time_now, steps_done, run)
    finally:
        for instance in instances.values():
            instance.close()


def _run_compiled(scenario, run, loop, events, first, recorder, progress, checkpoint):
    """:func:`cosimulate`'s steps from ``first`` on in the compiled loop, in
    chunks that end at every event, checkpoint and full record buffer and
    last about :data:`CHUNK_SECONDS` (Ctrl-C and the progress bar between
    them); the same results and outcomes as the Python loop."""
    instances, pacer = run.instances, run.pacer
    steps = compiled_loop.CompiledSteps(loop, scenario.algorithm == "jacobi", pacer, run.timing)
    n_steps, every = scenario.n_steps, scenario.checkpoint_steps
    k, chunk, time_now = first, 100, scenario.start + first * scenario.step
    try:
        while k < n_steps:
            time_now = scenario.start + k * scenario.step
            if k in events:
                problem = _apply_events(instances, events[k], time_now)
                if problem:
                    return _result("error", problem, time_now, k, run)
                loop.read_all()
            end = min(n_steps, k + chunk, *(event for event in events if event > k))
            if every:
                end = min(end, (k // every + 1) * every)
            began = clock.perf_counter()
            failed, rows = steps.run(scenario, k, end)
            elapsed = clock.perf_counter() - began
            if recorder is not None:
                for row_time, values in rows:
                    recorder(row_time, values)
            done, time_now = steps.outcome.steps_done, steps.outcome.time
            if pacer is not None:
                pacer.late, pacer.worst_late, pacer.waited = (
                    steps.outcome.late, steps.outcome.worst_late, steps.outcome.waited)
            if failed:
                return _compiled_failure(steps.outcome, loop, run)
            if done > k and elapsed > 0.0:
                chunk = max(1, min(steps.capacity, int((done - k) * CHUNK_SECONDS / elapsed)))
            k = done
            _between_steps(instances, k, time_now, n_steps, every, checkpoint, progress)
        return _result("ok", "", time_now, k, run)
    except KeyboardInterrupt:
        return _interrupted(time_now, k, run)


def _between_steps(instances, steps_done, time_now, n_steps, every, checkpoint, progress):
    """After ``steps_done`` steps (either loop): a checkpoint where one is
    due (not after the last step), and the progress report."""
    if checkpoint is not None and every and steps_done % every == 0 and steps_done < n_steps:
        checkpoint(steps_done, time_now,
                   {name: instance.save_state() for name, instance in instances.items()})
    if progress is not None:
        progress(steps_done, n_steps)


def _interrupted(time_now, steps_done, run):
    return _result("interrupted", f"interrupted by the user at t = {time_now:.6g} s", time_now,
                   steps_done, run)


def _compiled_failure(outcome, loop, run):
    """The compiled loop's failure as the Python loop reports it: a refused
    get or set raises, a refused step is the run's outcome with the FMU's
    message."""
    stage, call = loop.stages[outcome.stage], compiled_loop.CALLS[outcome.call]
    if call == "set":
        raise FMICallException("set", outcome.status)
    if call == "get":
        raise FMICallException("get/set", 3)
    if call == "terminate":
        stage.instance.messages.append(("error", "the FMU asked to terminate the simulation"))
    status = stage.instance.step_status(outcome.status)
    message = (f"{stage.name} returned {status} in the step from t = {outcome.time:.6g} s: "
               f"{stage.instance.last_problem() or 'no message'}")
    return _result(status, message, outcome.time, outcome.steps_done, run)


def _apply_events(instances, events, time_now):
    """Set the events' parameters; the first refusal's message, or None."""
    for event in events:
        instance = instances[event.instance]
        try:
            instance.set_values({event.parameter: event.value})
        except FMICallException:
            return (f"{event.instance} refused the event at t = {time_now:.6g} s setting "
                    f"'{event.parameter}' = {event.value!r}: "
                    f"{instance.last_problem() or 'no message'}")
    return None


@dataclasses.dataclass
class _Run:
    """A run's bookkeeping for its result: when it started (perf_counter),
    its instances, who steps it, its pacer and when its steps began."""

    started: float
    instances: dict
    step_loop: str = "python"
    pacer: object = None
    stepping: float = None
    timing: object = None
    first: int = 0


def _result(status, message, time_now, steps, run):
    guids = {name: instance.description.guid for name, instance in run.instances.items()}
    now = clock.perf_counter()
    pacer, stepping = run.pacer, 0.0 if run.stepping is None else now - run.stepping
    return CosimulationResult(status, message, time_now, steps, now - run.started, guids,
                              run.step_loop, stepping, None if pacer is None else pacer.factor,
                              0 if pacer is None else pacer.late,
                              0.0 if pacer is None else pacer.worst_late,
                              None if run.timing is None else run.timing.summary(
                                  stepping, steps - run.first,
                                  0.0 if pacer is None else pacer.waited))
