"""FMI 2.0 adapter layer shared by the uvwaves FMU scripts (pythonfmu).

An FMU script declares its interface once, as a tuple of :class:`Variable`,
and implements three hooks on a subclass of :class:`AdapterSlave`:

* ``initialize_model()`` - build the model from the parameter values at the
  end of initialization and compute the initial outputs; raise
  ``ValueError`` for an invalid parameter;
* ``advance(time, step)`` - one communication step; return ``None`` on
  success or a message saying why the step is refused (Discard);
* ``internal_state()`` / ``restore_internal_state(state)`` - everything
  beyond the FMI variables that the FMU state must cover.

The base class turns that into a pythonfmu slave whose modelDescription
carries units, display units, descriptions and a complete ModelStructure,
whose FMU state is complete and serialisable bit for bit, and which never
lets an exception reach the host as fmi2Fatal: pythonfmu 0.7.0 maps every
Python exception to fmi2Fatal, and only ``do_step`` can report a
non-fatal failure (fmi2Discard).
"""

import json
import math
import sys
import uuid
from typing import NamedTuple
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

__all__ = ["Variable", "AdapterSlave", "FeedthroughSlave", "UNITS"]

#: SI units used by the interfaces: name -> (base-unit exponents, display units).
#: A display unit is (name, factor) with value_display = factor * value.
UNITS = {
    "1": ({}, ()),
    "m": ({"m": 1}, ()),
    "s": ({"s": 1}, ()),
    "kg": ({"kg": 1}, ()),
    "rad": ({"rad": 1}, (("deg", 180.0 / math.pi),)),
    "m/s": ({"m": 1, "s": -1}, ()),
    "rad/s": ({"rad": 1, "s": -1}, (("deg/s", 180.0 / math.pi),)),
    "m/s2": ({"m": 1, "s": -2}, ()),
    "kg/m3": ({"kg": 1, "m": -3}, ()),
    "N": ({"kg": 1, "m": 1, "s": -2}, ()),
    "N.m": ({"kg": 1, "m": 2, "s": -2}, ()),
    "N.m.s": ({"kg": 1, "m": 2, "s": -1}, ()),
    "N.m/rad": ({"kg": 1, "m": 2, "s": -2, "rad": -1}, ()),
    "N.m.s/rad": ({"kg": 1, "m": 2, "s": -1, "rad": -1}, ()),
}


class Variable(NamedTuple):
    """One FMI variable of an FMU interface.

    ``causality`` is ``"parameter"``, ``"input"`` or ``"output"``; ``kind``
    is ``"Real"`` or ``"Integer"``. Parameters and inputs need a ``start``;
    outputs are calculated at initialization and have none.
    """

    name: str
    causality: str
    unit: str
    description: str
    start: float = None
    kind: str = "Real"


#: References that make up for a reference-count bug of pythonfmu 0.7.0's
#: loader: every fmi2Instantiate releases one reference to the script
#: module's namespace that it never took (``Py_DECREF`` of the borrowed
#: ``PyModule_GetDict`` result in ``findClass``, right after importing the
#: script and executing its source once more). Without this the namespace is
#: freed and the host crashes, on the second instance of a script with few
#: functions. A reference is taken when a slave class is defined (which that
#: re-execution repeats) and one per instance; they cost 8 bytes each.
_NAMESPACE_REFERENCES = []


def _escape(message):
    # pythonfmu hands the message to the FMI logger as a printf format.
    return str(message).replace("%", "%%")


class AdapterSlave(Fmi2Slave):
    """Base class of the uvwaves FMU slaves.

    Subclasses set ``VARIABLES`` (a tuple of :class:`Variable`), ``BUILD_TAG``
    (set by ``build_fmu.py`` to a hash of the bundled sources, so that the
    GUID identifies the source version) and implement the hooks listed in
    the module docstring.
    """

    VARIABLES = ()
    BUILD_TAG = "development"

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        module = sys.modules.get(cls.__module__)
        if module is not None:
            _NAMESPACE_REFERENCES.append(vars(module))

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        cls = type(self)
        _NAMESPACE_REFERENCES.append(vars(sys.modules[cls.__module__]))
        self.guid = uuid.uuid5(uuid.NAMESPACE_URL, f"uvwaves/{cls.__name__}/{cls.BUILD_TAG}")
        self.version = cls.BUILD_TAG
        self.initialized = False
        self.in_initialization = False
        self.failure = None
        self._names = [variable.name for variable in cls.VARIABLES]
        self._inputs = [v.name for v in cls.VARIABLES if v.causality == "input"]
        self._outputs = [v.name for v in cls.VARIABLES if v.causality == "output"]
        self._parameters = [v.name for v in cls.VARIABLES if v.causality == "parameter"]
        for variable in cls.VARIABLES:
            value = variable.start
            if value is None:
                value = 0 if variable.kind == "Integer" else math.nan
            setattr(self, variable.name, value)
            self.register_variable(self._make_scalar(variable))

    @staticmethod
    def _make_scalar(variable):
        if variable.causality == "parameter":
            causality, variability, initial = (Fmi2Causality.parameter, Fmi2Variability.fixed,
                                               Fmi2Initial.exact)
        elif variable.causality == "input":
            causality, variability, initial = (Fmi2Causality.input, Fmi2Variability.continuous,
                                               None)
        else:
            causality, variability, initial = (Fmi2Causality.output, Fmi2Variability.continuous,
                                               Fmi2Initial.calculated)
        if variable.kind == "Integer":
            variability = Fmi2Variability.fixed if causality == Fmi2Causality.parameter \
                else Fmi2Variability.discrete
        scalar_type = Integer if variable.kind == "Integer" else Real
        return scalar_type(variable.name, causality=causality, variability=variability,
                           initial=initial, description=variable.description)

    # ------------------------------------------------------------------
    # logging
    def log_event(self, message, status=Fmi2Status.ok):
        """Log a message safely (``%`` escaped) with an FMI status."""
        self.log(_escape(message), status)

    # ------------------------------------------------------------------
    # FMI life cycle
    def enter_initialization_mode(self):
        self.in_initialization = True

    def get_real(self, vrs):
        if self.in_initialization:
            self._preview_outputs()
        return super().get_real(vrs)

    def _preview_outputs(self):
        """Outputs read in initialization mode follow the values set so far
        (FMI 2.0 allows such reads; libcosim's initialization does them). An
        invalid parameter is reported at exitInitializationMode instead."""
        try:
            self.initialize_model()
        except Exception:
            pass

    def exit_initialization_mode(self):
        self.in_initialization = False
        try:
            self.initialize_model()
        except ValueError as error:
            self.failure = f"initialization failed: {error}"
            self.log_event(self.failure, Fmi2Status.error)
        except Exception as error:  # never fmi2Fatal: report and refuse to step
            self.failure = f"initialization failed: {type(error).__name__}: {error}"
            self.log_event(self.failure, Fmi2Status.error)
        else:
            self.initialized = True

    def do_step(self, current_time, step_size):
        if self.failure is not None:
            self.log_event(f"doStep at t = {current_time!r} s refused: {self.failure}",
                           Fmi2Status.discard)
            return False
        if not self.initialized:
            self.log_event("doStep refused: the FMU was not initialized", Fmi2Status.discard)
            return False
        try:
            refusal = self.advance(current_time, step_size)
        except Exception as error:
            refusal = f"internal error at t = {current_time!r} s: {type(error).__name__}: {error}"
        if refusal is not None:
            self.log_event(refusal, Fmi2Status.discard)
            return False
        return True

    def nonfinite_inputs(self):
        """Names and values of inputs that are NaN or infinite."""
        return [(name, getattr(self, name)) for name in self._inputs
                if not math.isfinite(getattr(self, name))]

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

    # ------------------------------------------------------------------
    # modelDescription: units, display units, InitialUnknowns
    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        cls = type(self)
        used = sorted({variable.unit for variable in cls.VARIABLES if variable.kind == "Real"})
        definitions = Element("UnitDefinitions")
        for name in used:
            exponents, display_units = UNITS[name]
            unit = SubElement(definitions, "Unit", {"name": name})
            SubElement(unit, "BaseUnit", {key: str(value) for key, value in exponents.items()})
            for display, factor in display_units:
                SubElement(unit, "DisplayUnit", {"name": display, "factor": repr(factor)})
        # The schema orders UnitDefinitions right after CoSimulation.
        position = list(root).index(root.find("CoSimulation")) + 1
        root.insert(position, definitions)

        by_name = {variable.name: variable for variable in cls.VARIABLES}
        for scalar in root.find("ModelVariables"):
            variable = by_name[scalar.get("name")]
            real = scalar.find("Real")
            if real is not None:
                real.set("unit", variable.unit)
                if UNITS[variable.unit][1]:
                    real.set("displayUnit", UNITS[variable.unit][1][0][0])

        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for unknown in outputs:
                SubElement(initial, "Unknown", {"index": unknown.get("index")})
        return root


class FeedthroughSlave(AdapterSlave):
    """A stateless law ``outputs = law(**inputs)``, for controller FMUs.

    Subclasses set ``LAW``, a class built from the parameter values as
    keyword arguments and called with the inputs as keyword arguments,
    returning the outputs in declaration order. The outputs are recomputed
    whenever an input is set (direct feedthrough), so a Gauss-Seidel master
    reads the commands for the inputs it has just given. A NaN or infinite
    input leaves the last good outputs in place and makes ``doStep``
    return Discard.
    """

    LAW = None

    def initialize_model(self):
        self.law = type(self).LAW(**{name: getattr(self, name) for name in self._parameters})
        self._update_outputs()

    def _update_outputs(self):
        if self.nonfinite_inputs():
            return
        commands = self.law(**{name: getattr(self, name) for name in self._inputs})
        for name, value in zip(self._outputs, commands):
            setattr(self, name, float(value))

    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        if self.initialized:
            self._update_outputs()

    def advance(self, time, step):
        bad = self.nonfinite_inputs()
        if bad:
            listing = ", ".join(f"'{name}' = {value!r}" for name, value in bad)
            return f"doStep at t = {time!r} s refused: input {listing} is not finite"
        return None

    def restore_internal_state(self, state):
        self.initialize_model()
