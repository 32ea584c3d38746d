"""The FMU tests drive FMUs through the orchestrator's low-level layer; a plain
fmpy process's site."""

import ctypes
import importlib.util
import pathlib
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Model, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Real

from uvwaves_orchestrator.cosim.master import FMUInstance

#: Scenario overrides of a run that the plant ends mid-way with Discard: a
#: set-point below the sea bottom, which the hull hits about 4.6 s in.
GROUNDING = {"controller.depth_setpoint": 30.0, "plant.water_depth": 14.0}


class Instance(FMUInstance):
    """An FMUInstance initialized on creation, with dict-style set and list get."""

    def __init__(self, path, name="instance", parameters=None, start_time=0.0, initialize=True):
        super().__init__(path, name)
        self.start_time = start_time
        if initialize:
            self.initialize(parameters or {})

    def initialize(self, parameters):
        self.initialization = super().initialize(self.start_time, None, parameters)

    def set(self, values):
        self.set_values(values)

    def get(self, names):
        return self.get_values(names)


def run_inputs(instance, inputs_at, outputs, first, n, step, save_at=None):
    """Points ``first`` to ``n`` of an instance fed ``inputs_at(k)`` ({name:
    value}) at each point k, stepping ``step`` after each: its ``outputs`` there
    (rows), and its serialized FMU state at the point ``save_at`` (None: not
    saved)."""
    rows, saved = [], None
    for k in range(first, n):
        instance.set(inputs_at(k))
        rows.append(instance.get(list(outputs)))
        if k == save_at:
            saved = instance.save_state()
        assert instance.step(k * step, step) == "ok"
    return np.array(rows), saved


def save_and_restore(path, inputs_at, outputs, n, step):
    """An FMU run over n points fed ``inputs_at(k)``, its serialized state saved
    half way, and the second half run again in a fresh instance restored from
    it: (the whole run's rows, the restored run's rows)."""
    first = Instance(path, "saved")
    try:
        assert first.initialization == "ok"
        rows, saved = run_inputs(first, inputs_at, outputs, 0, n, step, save_at=n // 2)
    finally:
        first.close()
    restored = Instance(path, "restored")
    try:
        restored.restore_state(saved)
        again, _ = run_inputs(restored, inputs_at, outputs, n // 2, n, step)
    finally:
        restored.close()
    return rows, again


def check_refusals(path, bad_parameter, parameter_message, nan_input, step=0.01):
    """An FMU refuses ``bad_parameter`` ({name: value}) at initialization with
    ``parameter_message`` alone, and, made anew, a step of size 0 and a step
    with ``nan_input`` NaN, each with its message, stepping on after the first."""
    instance = Instance(path, "bad", parameters=bad_parameter)
    try:
        assert instance.initialization == "error"
        problems = [m for s, m in instance.messages if s in ("error", "fatal", "discard")]
        assert problems == [f"initialization failed: {parameter_message}"]
    finally:
        instance.close()
    instance = Instance(path, "nan")
    try:
        assert instance.step(0.0, 0.0) == "discard"   # another step size may do
        assert instance.messages[-1][1] == "doStep at t = 0.0 s refused: step size 0.0 must be > 0"
        assert instance.step(0.0, step) == "ok"
        instance.set({nan_input: float("nan")})
        assert instance.step(step, step) == "discard"
        assert instance.messages[-1][1] == (f"doStep at t = {step!r} s refused: input "
                                            f"'{nan_input}' = nan is not finite")
    finally:
        instance.close()


def run_plain_fmpy(folder, code, timeout=120):
    """Run ``code`` in a plain Python process (``-I -S``) whose only site is
    ``folder`` made to hold fmpy, numpy and scipy (and fmpy's own
    dependencies), as links: it checks first that neither uvwaves nor
    pythonfmu nor numba is importable. Returns the finished process."""
    folder = pathlib.Path(folder)
    folder.mkdir(exist_ok=True)
    for name in ("numpy", "scipy", "fmpy", "attr", "attrs", "lxml"):
        origin = pathlib.Path(importlib.util.find_spec(name).origin).parent
        if not (folder / name).exists():
            (folder / name).symlink_to(origin)
        for libs in origin.parent.glob(f"{name}.libs"):
            if not (folder / libs.name).exists():
                (folder / libs.name).symlink_to(libs)
    prologue = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(folder)!r})
        for forbidden in ("uvwaves", "pythonfmu", "orchestrator", "numba"):
            try:
                __import__(forbidden)
            except ImportError:
                pass
            else:
                raise SystemExit(forbidden + " is importable")
    """)
    return subprocess.run([sys.executable, "-I", "-S", "-c", prologue + textwrap.dedent(code)],
                          capture_output=True, text=True, timeout=timeout)


class Exchanged:
    """The plant as a Model Exchange instance in plain fmpy: initialized with
    ``start_values``, in continuous-time mode; logged messages kept."""

    def __init__(self, path, directory, start_values=None):
        description = read_model_description(str(path))
        self.references = {v.name: v.valueReference for v in description.modelVariables}
        self.messages = []
        self._logger = fmi2CallbackLoggerTYPE(
            lambda env, name, status, category, message: self.messages.append(
                (status, message.decode())))
        self.fmu = FMU2Model(guid=description.guid, unzipDirectory=str(_unzip(path, directory)),
                             modelIdentifier=description.modelExchange.modelIdentifier,
                             instanceName="plant")
        self.fmu.instantiate(callbacks=fmi2CallbackFunctions(logger=self._logger))
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in (start_values or {}).items():
            self.fmu.setReal([self.references[name]], [value])
        self.fmu.exitInitializationMode()
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        self.x, self.dx = np.zeros(13), np.zeros(13)
        self._x = self.x.ctypes.data_as(ctypes.POINTER(fmi2Real))
        self._dx = self.dx.ctypes.data_as(ctypes.POINTER(fmi2Real))
        self.fmu.getContinuousStates(self._x, 13)
        self.time = 0.0

    def euler(self, step, stop):
        """Explicit Euler to ``stop``: True, or False where the FMU said stop."""
        for k in range(round(stop / step)):
            self.fmu.getDerivatives(self._dx, 13)
            self.x += step * self.dx
            self.time = (k + 1) * step
            self.fmu.setTime(self.time)
            self.fmu.setContinuousStates(self._x, 13)
            if self.fmu.completedIntegratorStep()[1]:
                return False
        return True

    def get(self, *names):
        return self.fmu.getReal([self.references[name] for name in names])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def _unzip(path, directory):
    directory.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path) as archive:
        archive.extractall(directory)
    return directory
