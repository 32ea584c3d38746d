"""What every uvwaves FMU does, whatever the FMI version.

An FMU script declares its interface once, as a tuple of :class:`Variable`
(see ``interfaces.py``), and implements three hooks on a subclass of the
adapter base class:

* ``initialize_model()`` - build the model from the parameter values at the
  end of initialization and compute the initial outputs; raise
  ``ValueError`` for an invalid parameter;
* ``advance(time, step)`` - one communication step (of a size > 0); return
  ``None`` on success or a message saying why the step is refused (Discard):
  a plain ``str`` when the instance cannot go on (fmi2Terminated), a
  :class:`Retryable` one when the same step could succeed with another size;
* ``internal_state()`` / ``restore_internal_state(state)`` - everything
  beyond the FMI variables that the FMU state must cover.

:class:`SlaveCore` holds that logic; ``fmi2.py`` and ``fmi3.py`` adapt it to
pythonfmu and pythonfmu3: how variables are registered, how statuses are
spelled, how a step reports Discard, and what the modelDescription adds
(units with display units, InitialUnknowns). ``bridge.py`` drives the same
slaves from the project's own FMI library (``fmu_src/native/``).

The values of the variables live in two arrays indexed by value reference,
``reals`` and ``integers``; each variable is also an attribute (a property
over its element). Under the native library the arrays are views of the
library's own buffers, so a host's get and set calls never enter Python.
No exception reaches the host as Fatal.
"""

import json
import math
import sys
import uuid
from typing import NamedTuple
from xml.etree.ElementTree import Element, SubElement

import numpy as np

from uvwaves.actuators import ActuatorSettings
from uvwaves.fastpath import FastActuators, FastLaw, FastSensors, ensure_compiled
from uvwaves.kernel.abi import (MODEL_ACTUATORS, MODEL_EMPTY, MODEL_LAW, MODEL_SENSORS,
                                STEP_BAD_INPUT, STEP_MESSAGES, STEP_SIZE_MESSAGE)
from uvwaves.sensors import SensorSettings

from .kernels import choice, precompiled

__all__ = ["Variable", "UNITS", "SlaveCore", "FeedthroughCore", "EmptyCore", "Retryable",
           "escape", "fmi_roles", "output_dependencies", "unit_definitions",
           "exchange_dependencies", "state_attributes", "insert_model_exchange"]

#: SI units used by the interfaces: name -> (base-unit exponents, display units).
#: A display unit is (name, factor) with value_display = factor * value.
UNITS = {
    "1": ({}, ()),
    "m": ({"m": 1}, ()),
    "m2": ({"m": 2}, ()),
    "s": ({"s": 1}, ()),
    "Hz": ({"s": -1}, ()),
    "kg": ({"kg": 1}, ()),
    "rad": ({"rad": 1}, (("deg", 180.0 / math.pi),)),
    "m/s": ({"m": 1, "s": -1}, ()),
    "rad/s": ({"rad": 1, "s": -1}, (("deg/s", 180.0 / math.pi),)),
    "1/s": ({"s": -1}, ()),
    "m/s2": ({"m": 1, "s": -2}, ()),
    "rad/s2": ({"rad": 1, "s": -2}, (("deg/s2", 180.0 / math.pi),)),
    "kg/m3": ({"kg": 1, "m": -3}, ()),
    "N": ({"kg": 1, "m": 1, "s": -2}, ()),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, ()),
    "N.m.s": ({"kg": 1, "m": 2, "s": -1}, ()),
    "N.m/rad": ({"kg": 1, "m": 2, "s": -2, "rad": -1}, ()),
    "N.m.s/rad": ({"kg": 1, "m": 2, "s": -1, "rad": -1}, ()),
    "N.m/m": ({"kg": 1, "m": 1, "s": -2}, ()),
    "N.m.s/m": ({"kg": 1, "m": 1, "s": -1}, ()),
}


class Retryable(str):
    """A step's refusal that another step size could avoid: the instance stays
    able to step (fmi2Terminated false). Any other refusal ends its run."""


class Variable(NamedTuple):
    """One FMI variable of an FMU interface.

    ``causality`` is ``"parameter"``, ``"input"``, ``"output"`` or ``"local"``
    (the plant's quaternion and its states' derivatives, for a Model Exchange
    host; calculated, never set); ``kind``
    is ``"Real"`` or ``"Integer"`` (Float64 and Int32 in FMI 3.0).
    Parameters and inputs need a ``start``; outputs are calculated at
    initialization and have none. ``depends_on`` names the inputs an output
    follows within a communication point (direct feedthrough; the
    modelDescription's ``dependencies``): none for a plant's outputs.
    ``allowed`` are the checks of a parameter (``uvwaves.validation.Allowed``,
    in order), which the FMU makes at the end of initialization in Python or
    in the native library alike. A ``tunable`` parameter may also be set
    between steps (FMI's variability "tunable"): the FMU checks it then and
    takes it from the next output on (a law's set-points and gains).
    ``nominal`` is a continuous state's magnitude [its unit], and
    ``derivative_of`` names the state a derivative's variable is the rate of.
    """

    name: str
    causality: str
    unit: str
    description: str
    start: float = None
    kind: str = "Real"
    depends_on: tuple = ()
    allowed: tuple = ()
    tunable: bool = False
    nominal: float = None
    derivative_of: str = None


def output_dependencies(variables, key, initial=False):
    """``{output name: "its dependencies attribute"}``: the inputs each output
    depends on (with ``initial``, at initialization: those and every
    parameter), as ``key(position)`` spells one (FMI 2.0 the 1-based index,
    FMI 3.0 the value reference: both follow VARIABLES), space separated."""
    position = {variable.name: index for index, variable in enumerate(variables)}
    parameters = [v.name for v in variables if initial and v.causality == "parameter"]
    return {v.name: " ".join(str(key(position[name])) for name in (*v.depends_on, *parameters))
            for v in variables if v.causality == "output"}


def exchange_dependencies(variables, key):
    """The Model Exchange structure of an interface with continuous states
    (its variables with ``derivative_of``), FMI 2.0 and 3.0 alike: ``[(a
    derivative's name, its dependencies)]`` (the states and the inputs), and
    ``{a state's or a derivative's name: its dependencies at initialization}``
    (a state the parameters, a derivative the inputs too), each spelled as
    ``key(name)`` spells a variable (FMI 2.0 its 1-based index, 3.0 its value
    reference), space separated; empty for an interface without states."""
    derivatives = [v for v in variables if v.derivative_of is not None]
    inputs = [v.name for v in variables if v.causality == "input"]
    parameters = [v.name for v in variables if v.causality == "parameter"]
    states = [v.derivative_of for v in derivatives]

    def spelled(names):
        return " ".join(str(key(name)) for name in names)
    initial = {state: spelled(parameters) for state in states}
    initial.update({v.name: spelled(inputs + parameters) for v in derivatives})
    return [(v.name, spelled(states + inputs)) for v in derivatives], initial


def insert_model_exchange(root, shared, capabilities):
    """A ``ModelExchange`` element before the modelDescription's
    ``CoSimulation``, with the co-simulation's ``shared`` attributes (those of
    them it has) and the ``capabilities`` ({attribute: value}) of its own."""
    cosimulation = root.find("CoSimulation")
    exchange = root.makeelement("ModelExchange", {
        key: cosimulation.get(key) for key in shared if cosimulation.get(key) is not None})
    exchange.attrib.update(capabilities)
    root.insert(list(root).index(cosimulation), exchange)


def state_attributes(variables, key):
    """``{name: attributes}`` of the variables of the continuous states and
    their derivatives: a state's ``nominal``, a derivative's ``derivative``
    (its state as ``key(name)`` spells it, as in :func:`exchange_dependencies`)."""
    attributes = {}
    for variable in variables:
        if variable.nominal is not None:
            attributes.setdefault(variable.name, {})["nominal"] = repr(variable.nominal)
        if variable.derivative_of is not None:
            attributes.setdefault(variable.name, {})["derivative"] = str(key(variable.derivative_of))
    return attributes


def fmi_roles(variable):
    """``(causality, variability, initial)`` names of a variable in FMI 2.0 and 3.0
    alike (``initial`` None where the standard's default applies)."""
    causality = variable.causality
    fixed = "tunable" if variable.tunable else "fixed"
    if variable.kind == "Integer":
        variability = fixed if causality == "parameter" else "discrete"
    else:
        variability = fixed if causality == "parameter" else "continuous"
    initial = {"parameter": "exact", "input": None, "output": "calculated",
               "local": "calculated"}[causality]
    return causality, variability, initial


def escape(message):
    """A log message with ``%`` doubled: hosts use it as a printf format."""
    return str(message).replace("%", "%%")


def unit_definitions(variables):
    """The ``UnitDefinitions`` element for the Real variables' units."""
    definitions = Element("UnitDefinitions")
    for name in sorted({v.unit for v in variables if v.kind == "Real"}):
        exponents, display_units = UNITS[name]
        unit = SubElement(definitions, "Unit", {"name": name})
        SubElement(unit, "BaseUnit", {key: str(value) for key, value in exponents.items()})
        for display, factor in display_units:
            SubElement(unit, "DisplayUnit", {"name": display, "factor": repr(factor)})
    return definitions


def insert_unit_definitions(root, variables, scalar_elements):
    """Add UnitDefinitions after CoSimulation (where both schemas put it) and
    ``unit``/``displayUnit`` to each Real variable's element.

    ``scalar_elements`` maps variable name -> the XML element that carries
    the unit attribute (``Real`` in FMI 2.0, ``Float64`` in FMI 3.0).
    """
    position = list(root).index(root.find("CoSimulation")) + 1
    root.insert(position, unit_definitions(variables))
    for variable in variables:
        element = scalar_elements.get(variable.name)
        if element is None or variable.kind != "Real":
            continue
        element.set("unit", variable.unit)
        if UNITS[variable.unit][1]:
            element.set("displayUnit", UNITS[variable.unit][1][0][0])


#: References that make up for a reference-count bug of pythonfmu 0.7.0's
#: loader: every fmi2Instantiate releases one reference to the script
#: module's namespace that it never took (``Py_DECREF`` of the borrowed
#: ``PyModule_GetDict`` result in ``findClass``, right after importing the
#: script and executing its source once more). Without this the namespace is
#: freed and the host crashes, on the second instance of a script with few
#: functions. A reference is taken when a slave class is defined (which that
#: re-execution repeats) and one per instance; they cost 8 bytes each.
_NAMESPACE_REFERENCES = []


def _hold_namespace(cls):
    # A builder may run the script without registering it in sys.modules.
    module = sys.modules.get(cls.__module__)
    if module is not None:
        _NAMESPACE_REFERENCES.append(vars(module))


def _real_property(index):
    return property(lambda self: float(self.reals[index]),
                    lambda self, value: self.reals.__setitem__(index, value))


def _integer_property(index):
    return property(lambda self: int(self.integers[index]),
                    lambda self, value: self.integers.__setitem__(index, value))


class SlaveCore:
    """Version-independent logic of a uvwaves FMU slave (a mixin).

    The FMI-version adapter supplies ``_register(variable)``,
    ``_status(name)`` (the pythonfmu status enum member for "ok",
    "discard", "error") and calls :meth:`_step`, :meth:`_before_get` and
    :meth:`_after_set` from its own entry points.
    """

    VARIABLES = ()
    BUILD_TAG = "development"
    #: Whether the FMU runs the compiled kernel (the plant, the controllers): it
    #: is chosen at instantiation, and which one runs is logged then.
    USES_KERNEL = False
    #: What the native library runs with no Python (``abi.MODEL_PLANT``,
    #: ``abi.MODEL_LAW``; see ``bridge.model_file``); None: the Python slave.
    MODEL_KIND = None

    @classmethod
    def model_table(cls):
        """What the model file carries besides the variables and their checks
        (the plant's vehicle table, ``abi.TABLE``), or None."""
        return None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        _hold_namespace(cls)
        if "VARIABLES" in cls.__dict__:
            # value reference = position in VARIABLES (the order of registration)
            for index, variable in enumerate(cls.VARIABLES):
                make = _integer_property if variable.kind == "Integer" else _real_property
                setattr(cls, variable.name, make(index))

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        cls = type(self)
        _hold_namespace(cls)
        for attribute in ("description", "author"):   # pythonfmu3 reads the instance's
            setattr(self, attribute, getattr(cls, attribute, None))
        self.guid = cls.build_guid()
        self.version = cls.BUILD_TAG
        self.initialized = False
        self.in_initialization = False
        self.failure = None
        self.terminated = False
        self._names = [variable.name for variable in cls.VARIABLES]
        self._inputs = [v.name for v in cls.VARIABLES if v.causality == "input"]
        self._outputs = [v.name for v in cls.VARIABLES if v.causality == "output"]
        self._parameters = [v.name for v in cls.VARIABLES if v.causality == "parameter"]
        self.reals = np.zeros(len(cls.VARIABLES))
        self.integers = np.zeros(len(cls.VARIABLES), dtype=np.int32)
        for variable in cls.VARIABLES:
            value = variable.start
            if value is None:
                value = 0 if variable.kind == "Integer" else math.nan
            setattr(self, variable.name, value)
            self._register(variable)
            if self.vars[len(self.vars) - 1].name != variable.name:
                raise RuntimeError(f"{variable.name}: value references must follow VARIABLES")
        if cls.USES_KERNEL:
            # a UVWAVES_CPU it refuses fails the instantiation
            self.kernels = precompiled(self.resources)
            self.log_event(choice(self.kernels))

    @classmethod
    def build_guid(cls):
        """The GUID (instantiation token) of this class's FMU: its name and build tag."""
        return uuid.uuid5(uuid.NAMESPACE_URL, f"uvwaves/{cls.__name__}/{cls.BUILD_TAG}")

    def references(self, names):
        """Value references (indices into ``reals``/``integers``) of ``names``."""
        return np.array([self._names.index(name) for name in names], dtype=np.intp)

    def attach(self, reals, integers):
        """Move the values into ``reals`` and ``integers`` (arrays at least as
        long as VARIABLES; the native library's buffers) and keep them there."""
        n = len(self._names)
        reals[:n], integers[:n] = self.reals, self.integers
        self.reals, self.integers = reals[:n], integers[:n]

    # ------------------------------------------------------------------
    def log_event(self, message, status="ok"):
        """Log a message safely (``%`` escaped) with a status name."""
        self.log(escape(message), self._status(status))

    def enter_initialization_mode(self):
        self.in_initialization = True

    def _before_get(self):
        """Outputs read in initialization mode follow the values set so far
        (FMI allows such reads; libcosim's initialization does them). An
        invalid parameter is reported at exitInitializationMode instead."""
        if self.in_initialization:
            try:
                self._initialize()
            except Exception:
                pass

    def _after_set(self):
        """Hook after values are set (feedthrough slaves recompute outputs)."""

    def refresh_locals(self):
        """Hook before local variables are read (the plant fills its own)."""

    def exit_initialization_mode(self):
        self.in_initialization = False
        try:
            self._initialize()
        except ValueError as error:
            self.failure = f"initialization failed: {error}"
            self.log_event(self.failure, "error")
        except Exception as error:  # never Fatal: report and refuse to step
            self.failure = f"initialization failed: {type(error).__name__}: {error}"
            self.log_event(self.failure, "error")
        else:
            self.initialized = True

    def _initialize(self):
        """The parameters checked (``Variable.allowed``, in VARIABLES order: the
        first refused raises ValueError), then the model initialized."""
        values = {name: getattr(self, name) for name in self._parameters}
        for variable in type(self).VARIABLES:
            for allowed in variable.allowed:
                if allowed.applies(values):
                    allowed.check(variable.name, values[variable.name])
        self.initialize_model()

    def _step(self, current_time, step_size):
        """One step; True on success, False (with a logged reason) for Discard,
        setting :attr:`terminated` when the instance cannot go on."""
        if self.failure is not None:
            refusal = f"doStep at t = {current_time!r} s refused: {self.failure}"
        elif not self.initialized:
            refusal = "doStep refused: the FMU was not initialized"
        elif not (step_size > 0.0 and math.isfinite(step_size)):
            refusal = Retryable(STEP_SIZE_MESSAGE.format(t=current_time, step=step_size))
        else:
            try:
                refusal = self.advance(current_time, step_size)
            except Exception as error:
                refusal = (f"internal error at t = {current_time!r} s: {type(error).__name__}: "
                           f"{error}")
        self.terminated = refusal is not None and not isinstance(refusal, Retryable)
        if refusal is not None:
            self.log_event(refusal, "discard")
            return False
        return True

    def nonfinite_inputs(self):
        """Names and values of inputs that are NaN or infinite."""
        return [(name, getattr(self, name)) for name in self._inputs
                if not math.isfinite(getattr(self, name))]

    def nonfinite_listing(self):
        """The inputs that are NaN or infinite, as a refusal lists them."""
        return ", ".join(f"'{name}' = {value!r}" for name, value in self.nonfinite_inputs())

    def bad_input_refusal(self, time):
        """The refusal of a step at ``time`` whose inputs are not all finite."""
        return STEP_MESSAGES[STEP_BAD_INPUT].format(t=time, listing=self.nonfinite_listing())

    # ------------------------------------------------------------------
    # FMU state: every variable plus the subclass's internal state
    def _get_fmu_state(self):
        return {
            "variables": {name: getattr(self, name) for name in self._names},
            "initialized": self.initialized,
            "failure": self.failure,
            "internal": self.internal_state() if self.initialized else None,
        }

    def _set_fmu_state(self, state):
        for name, value in state["variables"].items():
            setattr(self, name, value)
        self.initialized = state["initialized"]
        self.failure = state["failure"]
        self.terminated = False   # a restored state has not been refused
        if state["internal"] is not None:
            self.restore_internal_state(state["internal"])

    @staticmethod
    def _fmu_state_to_bytes(state):
        # json writes floats with repr, so the round trip is exact.
        return json.dumps(state).encode("utf-8")

    @staticmethod
    def _fmu_state_from_bytes(data):
        return json.loads(data.decode("utf-8"))

    def internal_state(self):
        """JSON-compatible internal state beyond the FMI variables."""
        return {}

    def restore_internal_state(self, state):
        """Restore what :meth:`internal_state` returned."""


class FeedthroughCore:
    """A stateless law ``outputs = law(**inputs)``, for controller FMUs (a mixin).

    Subclasses set ``LAW``, a class built from the parameter values as
    keyword arguments and called with the inputs as keyword arguments,
    returning the outputs in declaration order; the laws of
    :mod:`uvwaves.control` run in the compiled kernel (``FastLaw``). The
    outputs are recomputed whenever an input is set (direct feedthrough),
    so a Gauss-Seidel master reads the commands for the inputs it has just
    given. A NaN or infinite input leaves the last good outputs in place and
    makes the step return Discard. A step changes nothing else, so the
    native library takes it without entering Python (``stateless``).
    """

    LAW = None
    feedthrough = True
    stateless = True
    USES_KERNEL = True
    MODEL_KIND = MODEL_LAW

    def initialize_model(self):
        self.law = type(self).LAW(**{name: getattr(self, name) for name in self._parameters})
        self._input_references = self.references(self._inputs)
        self._output_references = self.references(self._outputs)
        self._fast_law = None
        kernels = self.kernels
        if FastLaw.supports(self.law, kernels):
            if kernels is None:   # numba's kernel, compiled or from the kernel cache
                ensure_compiled("laws")
            self._fast_law = FastLaw(self.law, self.references(self._inputs + self._outputs),
                                     kernels)
        self._update_outputs()

    def _update_outputs(self):
        if self._fast_law is not None:
            self._fast_law.update(self.reals)
            return
        values = self.reals[self._input_references].tolist()
        if all(map(math.isfinite, values)):
            self.reals[self._output_references] = self.law(**dict(zip(self._inputs, values)))

    def _after_set(self):
        if self.initialized:
            self._update_outputs()

    def retune(self):
        """The law of the parameters as they are now, a tunable one set between
        steps (a ValueError naming it, the law unchanged, where it is refused)."""
        self.initialize_model()

    def advance(self, time, step):
        return self.bad_input_refusal(time) if self.nonfinite_inputs() else None

    def restore_internal_state(self, state):
        self.initialize_model()


class DeviceCore:
    """A stateful device run by the compiled kernel as an FMU (a mixin): the
    sensors or the actuators, ``DEVICE`` (a ``fastpath`` device class) over the
    FMU's values with ``SETTINGS`` (its parameters' dataclass). Its state, a
    generator's words included, is the FMU state."""

    USES_KERNEL = True
    DEVICE = SETTINGS = None
    start_time = 0.0

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time)
        super().setup_experiment(start_time, stop_time, tolerance)

    def initialize_model(self):
        settings = self.SETTINGS(**{name: getattr(self, name) for name in self._parameters})
        self.device = self.DEVICE(settings, self.start_time, self.reals,
                                  self.references(self._inputs + self._outputs), self.kernels)

    def _after_set(self):
        if self.initialized:
            self.device.update()

    def advance(self, time, step):
        return self.bad_input_refusal(time) if self.device.step(time, step) != 0 else None

    def internal_state(self):
        # the generator's words as text: JSON numbers are doubles
        return {"state": self.device.state.tolist(),
                "generator": [str(word) for word in self.device.generator]}

    def restore_internal_state(self, state):
        self.initialize_model()
        self.device.state[:] = state["state"]
        self.device.generator[:] = [int(word) for word in state["generator"]]
        self.device.update()   # the outputs: those of the restored state and inputs


class SensorsCore(DeviceCore):
    """The sensors of :mod:`uvwaves.sensors` as an FMU (a mixin): outputs that
    follow the inputs at once (direct feedthrough)."""

    MODEL_KIND = MODEL_SENSORS
    DEVICE, SETTINGS = FastSensors, SensorSettings
    feedthrough = True


class ActuatorsCore(DeviceCore):
    """The actuators of :mod:`uvwaves.actuators` as an FMU (a mixin): outputs
    of the state alone (no direct feedthrough)."""

    MODEL_KIND = MODEL_ACTUATORS
    DEVICE, SETTINGS = FastActuators, ActuatorSettings


class EmptyCore:
    """An interface with no model (a mixin): outputs stay 0, a step changes
    nothing but check the inputs. Benchmark fixtures use it to measure the
    master's floor; the native library runs it compiled, as it runs the plant."""

    MODEL_KIND = MODEL_EMPTY

    def initialize_model(self):
        for name in self._outputs:
            setattr(self, name, 0.0)

    def advance(self, time, step):
        return self.bad_input_refusal(time) if self.nonfinite_inputs() else None
