"""Scenario files: a co-simulation experiment described in TOML.

::

    [experiment]
    start = 0.0                 # s
    stop = 60.0                 # s, > start (off the step grid: a shorter last step)
    step = 0.01                 # s, the communication step h
    algorithm = "gauss-seidel"  # or "jacobi"
    order = ["controller", "plant"]   # Gauss-Seidel order (default: as listed)
    checkpoint_every = 600.0    # s, optional: save every FMU's state (uvwaves run --resume)
    real_time = 1.0             # optional: pace the steps to the wall clock at this factor
                                # (1: real time; uvwaves run --real-time)

    [instances.plant]
    fmu = "UnderwaterVehicle.fmu"     # a path (relative to this file) or a built FMU's name
    [instances.plant.parameters]
    wave_model = 2

    [[connections]]             # optional: an input no entry feeds is fed by the
    from = "plant.z"            # output of the same name on another instance
    to = "controller.z"

    [[connections]]             # a pattern: each input of the controller fed by the
    from = "sensors.measured_*" # sensors' output of its name with "measured_" before it
    to = "controller.*"         # (where the sensors have one)

    [[events]]                  # optional: a tunable parameter changed at a time
    time = 30.0                 # s: before the step from the first point at or after it
    instance = "controller"
    parameter = "depth_setpoint"
    value = 5.0

    [record]
    variables = ["plant.z"]     # default: every output of every instance
    every = 1                   # record every n-th communication point

:func:`load_scenario` checks the file's structure; :meth:`Scenario.bind`
checks it against the FMUs' model descriptions. Each problem raises one
:class:`ScenarioError` naming the file, the key and what is allowed.
"""

import dataclasses
import math
import pathlib

from uvwaves.kernel.abi import FIN_INPUT_VARIABLES

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

__all__ = ["ScenarioError", "Scenario", "Instance", "Connection", "Event", "load_scenario",
           "parse_scenario", "ALGORITHMS", "value_kind"]

ALGORITHMS = ("gauss-seidel", "jacobi")
#: What a real-time factor (experiment.real_time, the master's pacing) must be.
REAL_TIME_ALLOWED = "a real-time factor > 0 (1: real time, 10: ten times faster)"


def is_real_time_factor(value):
    """Whether ``value`` is a real-time factor :data:`REAL_TIME_ALLOWED` allows."""
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


_TOP_KEYS = ("title", "description", "experiment", "instances", "connections", "events",
             "record")
_EXPERIMENT_KEYS = ("start", "stop", "step", "algorithm", "order", "checkpoint_every",
                    "real_time")
_INSTANCE_KEYS = ("fmu", "parameters")
_CONNECTION_KEYS = ("from", "to")
_RECORD_KEYS = ("variables", "every")
_EVENT_KEYS = ("time", "instance", "parameter", "value")


#: FMI 2.0 and 3.0 variable types -> the kind of value they hold.
_KINDS = {"Real": "Real", "Float64": "Real", "Float32": "Real",
          "Integer": "Integer", "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer",
          "UInt16": "Integer", "Int32": "Integer", "UInt32": "Integer", "Int64": "Integer",
          "UInt64": "Integer", "Enumeration": "Integer",
          "Boolean": "Boolean", "String": "String"}


def value_kind(variable_type):
    """"Real", "Integer", "Boolean" or "String" for an FMI 2.0 or 3.0 type name,
    so that FMUs of both versions connect."""
    return _KINDS.get(variable_type, variable_type)


class ScenarioError(ValueError):
    """A scenario that cannot run, with the file and key at fault."""

    def __init__(self, source, key, problem):
        self.source, self.key, self.problem = source, key, problem
        super().__init__(f"{source}: {key}: {problem}")


@dataclasses.dataclass
class Instance:
    """One FMU instance: its name, FMU file and parameter (or start) values."""

    name: str
    fmu: str
    parameters: dict


@dataclasses.dataclass(frozen=True)
class Event:
    """A tunable parameter of an instance set to ``value`` between
    communication steps: before the step from the first communication point
    at or after ``time``, so the step from that point runs with it."""

    time: float
    instance: str
    parameter: str
    value: float

    def step(self, start, step):
        """The number of the communication step the event comes before."""
        return max(0, math.ceil((self.time - start) / step - 1e-9))


@dataclasses.dataclass(frozen=True)
class Connection:
    """An output of one instance feeding an input of another; or, with one
    ``*`` in each variable name, a pattern of such connections: the inputs
    of the target instance that ``to`` matches, each fed by the output that
    ``from`` names with the same text for the ``*``."""

    source: str      # "instance.variable"
    target: str

    @property
    def source_instance(self):
        return self.source.split(".", 1)[0]

    @property
    def source_variable(self):
        return self.source.split(".", 1)[1]

    @property
    def target_instance(self):
        return self.target.split(".", 1)[0]

    @property
    def target_variable(self):
        return self.target.split(".", 1)[1]

    @property
    def is_pattern(self):
        return "*" in self.target_variable

    def expand(self, sources, targets):
        """The connections of a pattern: ``sources`` the names of the source
        instance's outputs, ``targets`` of the target instance's inputs."""
        if not self.is_pattern:
            return [self]
        before, _, after = self.target_variable.partition("*")
        head, _, tail = self.source_variable.partition("*")
        matched = []
        for name in targets:
            if name.startswith(before) and name.endswith(after) and \
                    len(name) >= len(before) + len(after):
                source = head + name[len(before):len(name) - len(after)] + tail
                if source in sources:
                    matched.append(Connection(f"{self.source_instance}.{source}",
                                              f"{self.target_instance}.{name}"))
        return matched


@dataclasses.dataclass
class Scenario:
    """A checked scenario; see the module docstring for the file format."""

    source: str
    title: str
    start: float
    stop: float
    step: float
    algorithm: str
    order: list
    instances: dict
    connections: list          # the file's [[connections]] (None: it has none)
    record: list               # None: every output
    record_every: int
    base_directory: pathlib.Path
    checkpoint_every: float = None
    events: tuple = ()         # Event, in time order
    real_time: float = None    # the pacing's real-time factor (None: as fast as it goes)

    @property
    def n_steps(self):
        """Number of communication steps: ``(stop - start) / step``, rounded up."""
        return max(1, math.ceil((self.stop - self.start) / self.step - 1e-9))

    @property
    def last_step(self):
        """The last communication step [s]: ``step``, or shorter where ``stop`` is
        off the step grid."""
        return self.stop - (self.start + (self.n_steps - 1) * self.step)

    @property
    def uneven(self):
        """True when the last step is shorter than the others."""
        return abs(self.last_step - self.step) > 1e-9 * self.step

    @property
    def checkpoint_steps(self):
        """Steps between checkpoints (0: none)."""
        return 0 if self.checkpoint_every is None else round(self.checkpoint_every / self.step)

    def with_overrides(self, experiment=None, parameters=None, fmus=None):
        """A copy with experiment values, parameters ("inst.name": value) or
        FMU paths ({instance: path}) replaced, checked again."""
        data = self.to_dict()
        for key, value in (experiment or {}).items():
            data["experiment"][key] = value
        for key, value in (parameters or {}).items():
            instance, _, name = key.partition(".")
            if instance not in data["instances"]:
                raise ScenarioError(self.source, key, f"no instance '{instance}'; instances are "
                                    f"{', '.join(data['instances'])}")
            data["instances"][instance].setdefault("parameters", {})[name] = value
        for instance, path in (fmus or {}).items():
            if instance not in data["instances"]:
                raise ScenarioError(self.source, f"{instance}.fmu", f"no instance '{instance}'")
            data["instances"][instance]["fmu"] = str(path)
        return parse_scenario(data, self.source, self.base_directory)

    def to_dict(self):
        """The scenario as the TOML structure it came from."""
        data = {"title": self.title,
                "experiment": {"start": self.start, "stop": self.stop, "step": self.step,
                               "algorithm": self.algorithm, "order": list(self.order),
                               **({} if self.checkpoint_every is None else
                                  {"checkpoint_every": self.checkpoint_every}),
                               **({} if self.real_time is None else
                                  {"real_time": self.real_time})},
                "instances": {name: {"fmu": instance.fmu, "parameters": dict(instance.parameters)}
                              for name, instance in self.instances.items()},
                "record": {"every": self.record_every}}
        if self.connections is not None:
            data["connections"] = [{"from": c.source, "to": c.target} for c in self.connections]
        if self.record is not None:
            data["record"]["variables"] = list(self.record)
        if self.events:
            data["events"] = [dataclasses.asdict(event) for event in self.events]
        return data

    # ------------------------------------------------------------------
    def _check_capabilities(self, descriptions):
        """What the experiment asks of the FMUs against what they declare."""
        if not self.uneven and self.checkpoint_every is None:
            return
        for name, description in descriptions.items():
            capabilities = description.coSimulation
            model = capabilities.modelIdentifier
            if self.uneven and not capabilities.canHandleVariableCommunicationStepSize:
                raise ScenarioError(
                    self.source, "experiment.stop", f"{self.stop!r} is off the grid of "
                    f"{self.step!r} s steps from {self.start!r} s, so the last step would be "
                    f"{self.last_step:.6g} s, but instance '{name}' ({model}) cannot handle a "
                    "variable communication step size: make stop - start a whole number of steps")
            if self.checkpoint_every is not None and not (
                    capabilities.canGetAndSetFMUstate and capabilities.canSerializeFMUstate):
                raise ScenarioError(
                    self.source, "experiment.checkpoint_every", f"instance '{name}' ({model}) "
                    "cannot get and serialize its FMU state, which checkpoints need: remove "
                    "checkpoint_every or use another FMU")

    def bind(self, descriptions):
        """Check the scenario against the FMUs and resolve implicit parts.

        Parameters
        ----------
        descriptions : dict
            Instance name -> fmpy ``ModelDescription``.

        Returns
        -------
        (connections, record) : list of Connection, list of str
            The connections (the file's, its patterns expanded, then by name
            for every input they leave unfed) and the recorded variables.
        """
        variables = {name: {v.name: v for v in description.modelVariables}
                     for name, description in descriptions.items()}
        self._check_capabilities(descriptions)
        for name, instance in self.instances.items():
            for key, value in instance.parameters.items():
                self._check_start_value(name, key, value, variables[name])
        connections, keys = [], []
        for index, connection in enumerate(self.connections or ()):
            key = f"connections[{index}]"
            expanded = self._expand(variables, connection, key)
            connections += expanded
            keys += [key] * len(expanded)
        by_name = self._connections_by_name(variables, {c.target for c in connections})
        connections += by_name
        keys += ["connections"] * len(by_name)
        fed = {}
        for connection, key in zip(connections, keys):
            source = self._variable(variables, connection.source, f"{key}.from")
            target = self._variable(variables, connection.target, f"{key}.to")
            if source.causality != "output":
                raise ScenarioError(self.source, f"{key}.from", f"'{connection.source}' has "
                                    f"causality '{source.causality}'; a connection must start "
                                    "at an output")
            if target.causality != "input":
                raise ScenarioError(self.source, f"{key}.to", f"'{connection.target}' has "
                                    f"causality '{target.causality}'; a connection must end "
                                    "at an input")
            if value_kind(source.type) != value_kind(target.type):
                raise ScenarioError(self.source, key, f"'{connection.source}' is {source.type} "
                                    f"but '{connection.target}' is {target.type}; types must "
                                    "match")
            if connection.target in fed:
                raise ScenarioError(self.source, f"{key}.to", f"'{connection.target}' is "
                                    f"already fed by '{fed[connection.target]}'; an input takes "
                                    "one connection")
            fed[connection.target] = connection.source
        self._check_fin_inputs(variables, fed)
        for index, event in enumerate(self.events):
            self._check_event(variables, event, f"events[{index}]")
        if self.record is None:
            record = [f"{name}.{v.name}" for name, description in descriptions.items()
                      for v in description.modelVariables if v.causality == "output"]
        else:
            record = list(self.record)
            for index, name in enumerate(record):
                self._variable(variables, name, f"record.variables[{index}]")
        return connections, record

    def _check_fin_inputs(self, variables, fed):
        """A plant whose ``fin_input`` parameter makes it read the fin angles
        (abi.FIN_INPUT_VARIABLES) must have them fed or given values: left at
        their start value, the controller's moments would go unread."""
        for name, instance in self.instances.items():
            choice = instance.parameters.get("fin_input")
            if not choice or "fin_input" not in variables[name]:
                continue
            reads = FIN_INPUT_VARIABLES[int(choice)]
            unfed = [variable for variable in reads if f"{name}.{variable}" not in fed
                     and variable in variables[name] and variable not in instance.parameters]
            if unfed:
                raise ScenarioError(
                    self.source, f"instances.{name}.parameters.fin_input",
                    f"= {choice!r}: the plant reads its fins' angles ({', '.join(reads)}), but "
                    f"no output feeds {', '.join(repr(f'{name}.{v}') for v in unfed)} and no "
                    "value is given, so the controller's moments would go unread; put the "
                    "Actuators FMU between controller and plant (see "
                    "scenarios/natural_seaway_actuators.toml) or set fin_input = 0")

    def _check_event(self, variables, event, key):
        """An event sets a tunable parameter of the FMU (FMI's variability
        "tunable"): a fixed one cannot change after initialization."""
        variable = self._variable(variables, f"{event.instance}.{event.parameter}",
                                  f"{key}.parameter")
        if variable.causality != "parameter" or variable.variability != "tunable":
            tunable = sorted(name for name, v in variables[event.instance].items()
                             if v.causality == "parameter" and v.variability == "tunable")
            raise ScenarioError(
                self.source, f"{key}.parameter", f"'{event.parameter}' of '{event.instance}' "
                f"is not a tunable parameter (causality '{variable.causality}', variability "
                f"'{variable.variability}'), so it cannot change while the run goes; "
                + (f"its tunable parameters are {', '.join(tunable)}" if tunable
                   else "it has no tunable parameters"))
        self._check_start_value(event.instance, event.parameter, event.value,
                                variables[event.instance])

    def _variable(self, variables, qualified, key):
        instance, _, name = qualified.partition(".")
        if instance not in variables:
            raise ScenarioError(self.source, key, f"'{qualified}' names no instance; instances "
                                f"are {', '.join(variables)}")
        if name not in variables[instance]:
            raise ScenarioError(self.source, key, f"'{qualified}': {instance} has no variable "
                                f"'{name}'; it has {', '.join(sorted(variables[instance]))}")
        return variables[instance][name]

    def _check_start_value(self, instance, key, value, variables):
        where = f"instances.{instance}.parameters.{key}"
        if key not in variables:
            settable = sorted(n for n, v in variables.items()
                              if v.causality in ("parameter", "input"))
            raise ScenarioError(self.source, where, f"the FMU has no variable '{key}'; its "
                                f"parameters and inputs are {', '.join(settable)}")
        variable = variables[key]
        kind = value_kind(variable.type)
        if variable.causality not in ("parameter", "input"):
            raise ScenarioError(self.source, where, f"'{key}' has causality "
                                f"'{variable.causality}'; only parameters and inputs take values")
        if kind == "Real":
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) \
                and math.isfinite(value)
        elif kind == "Integer":
            ok = isinstance(value, int) and not isinstance(value, bool) \
                or isinstance(value, float) and value.is_integer()
        elif kind == "Boolean":
            ok = isinstance(value, bool)
        else:
            ok = isinstance(value, str)
        if not ok:
            raise ScenarioError(self.source, where, f"{value!r} is not allowed: '{key}' is "
                                f"{variable.type}" + (" (a finite number)"
                                                      if kind == "Real" else ""))

    def _expand(self, variables, connection, key):
        """A connection of the file, a pattern's expanded (none matched: an error)."""
        if not connection.is_pattern:
            return [connection]
        for end, instance in (("from", connection.source_instance),
                              ("to", connection.target_instance)):
            if instance not in variables:
                raise ScenarioError(self.source, f"{key}.{end}", f"'{instance}' names no "
                                    f"instance; instances are {', '.join(variables)}")
        names = {end: [v.name for v in variables[instance].values() if v.causality == causality]
                 for end, instance, causality in (
                     ("from", connection.source_instance, "output"),
                     ("to", connection.target_instance, "input"))}
        expanded = connection.expand(names["from"], names["to"])
        if not expanded:
            raise ScenarioError(self.source, key, f"the pattern from '{connection.source}' to "
                                f"'{connection.target}' matches no output and input pair")
        return expanded

    def _connections_by_name(self, variables, fed=()):
        """An input not in ``fed`` ("instance.variable") fed by the output of
        its name on another instance (two such: an error)."""
        outputs = {}
        for instance, names in variables.items():
            for name, variable in names.items():
                if variable.causality == "output":
                    outputs.setdefault(name, []).append(instance)
        connections = []
        for instance, names in variables.items():
            for name, variable in names.items():
                if variable.causality != "input" or f"{instance}.{name}" in fed:
                    continue
                sources = [other for other in outputs.get(name, ()) if other != instance]
                if len(sources) > 1:
                    raise ScenarioError(self.source, "connections", f"input '{instance}.{name}' "
                                        f"could be fed by {', '.join(s + '.' + name for s in sources)};"
                                        " give [[connections]] explicitly")
                if sources:
                    connections.append(Connection(f"{sources[0]}.{name}", f"{instance}.{name}"))
        return connections


# ----------------------------------------------------------------------
def _table(source, data, key, allowed):
    if not isinstance(data, dict):
        raise ScenarioError(source, key, f"must be a table with keys {', '.join(allowed)}")
    for name in data:
        if name not in allowed:
            raise ScenarioError(source, f"{key}.{name}" if key else name,
                                f"unknown key; allowed keys are {', '.join(allowed)}")
    return data


def _number(source, key, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(source, key, f"{value!r} is not allowed: must be a finite number")
    return float(value)


def parse_scenario(data, source="<scenario>", base_directory="."):
    """Check a scenario given as the dict a TOML file parses into."""
    _table(source, data, "", _TOP_KEYS)
    experiment = _table(source, data.get("experiment"), "experiment", _EXPERIMENT_KEYS) \
        if "experiment" in data else None
    if experiment is None:
        raise ScenarioError(source, "experiment", "missing; give a table with stop and step")
    start = _number(source, "experiment.start", experiment.get("start", 0.0))
    if "stop" not in experiment:
        raise ScenarioError(source, "experiment.stop", "missing; the end time in s")
    if "step" not in experiment:
        raise ScenarioError(source, "experiment.step", "missing; the communication step in s")
    stop = _number(source, "experiment.stop", experiment["stop"])
    step = _number(source, "experiment.step", experiment["step"])
    if step <= 0.0:
        raise ScenarioError(source, "experiment.step", f"{step!r} is not allowed: must be > 0 s")
    if stop <= start:
        raise ScenarioError(source, "experiment.stop", f"{stop!r} is not allowed: must be > "
                            f"experiment.start = {start!r}")
    checkpoint_every = experiment.get("checkpoint_every")
    if checkpoint_every is not None:
        checkpoint_every = _number(source, "experiment.checkpoint_every", checkpoint_every)
        multiple = checkpoint_every / step
        if checkpoint_every <= 0.0 or abs(multiple - round(multiple)) > 1e-9 * max(1.0, multiple):
            raise ScenarioError(source, "experiment.checkpoint_every", f"{checkpoint_every!r} is "
                                f"not allowed: must be a whole number of steps of {step!r} s")
    real_time = experiment.get("real_time")
    if real_time is not None:
        real_time = _number(source, "experiment.real_time", real_time)
        if not is_real_time_factor(real_time):
            raise ScenarioError(source, "experiment.real_time",
                                f"{real_time!r} is not allowed: {REAL_TIME_ALLOWED}")
    algorithm = experiment.get("algorithm", "gauss-seidel")
    if algorithm not in ALGORITHMS:
        raise ScenarioError(source, "experiment.algorithm", f"{algorithm!r} is not allowed: "
                            f"must be one of {', '.join(ALGORITHMS)}")

    instances_data = data.get("instances")
    if not isinstance(instances_data, dict) or not instances_data:
        raise ScenarioError(source, "instances", "missing; give at least one [instances.NAME] "
                            "table with an fmu")
    instances = {}
    for name, spec in instances_data.items():
        key = f"instances.{name}"
        if not name.isidentifier():
            raise ScenarioError(source, key, "an instance name must be a plain identifier "
                                "(letters, digits, underscores)")
        _table(source, spec, key, _INSTANCE_KEYS)
        if not isinstance(spec.get("fmu"), str) or not spec["fmu"]:
            raise ScenarioError(source, f"{key}.fmu", "missing; a path to an .fmu file or the "
                                "name of a built FMU")
        parameters = spec.get("parameters", {})
        if not isinstance(parameters, dict):
            raise ScenarioError(source, f"{key}.parameters", "must be a table of name = value")
        instances[name] = Instance(name, spec["fmu"], dict(parameters))

    order = experiment.get("order", list(instances))
    if not isinstance(order, list) or sorted(order) != sorted(instances):
        raise ScenarioError(source, "experiment.order", f"{order!r} is not allowed: must list "
                            f"each instance once ({', '.join(instances)})")

    connections = None
    if "connections" in data:
        if not isinstance(data["connections"], list):
            raise ScenarioError(source, "connections", "must be an array of tables "
                                "([[connections]] with from and to)")
        connections = []
        for index, spec in enumerate(data["connections"]):
            key = f"connections[{index}]"
            _table(source, spec, key, _CONNECTION_KEYS)
            for end in _CONNECTION_KEYS:
                value = spec.get(end)
                if not isinstance(value, str) or value.count(".") < 1:
                    raise ScenarioError(source, f"{key}.{end}", f"{value!r} is not allowed: "
                                        "must be \"instance.variable\"")
            stars = [spec[end].count("*") for end in _CONNECTION_KEYS]
            for end in _CONNECTION_KEYS:
                if "*" in spec[end].partition(".")[0] or stars != [stars[0]] * 2 or stars[0] > 1:
                    raise ScenarioError(source, f"{key}.{end}", f"{spec[end]!r} is not allowed: "
                                        "a pattern has one '*' in the variable name of both "
                                        "from and to")
            connections.append(Connection(spec["from"], spec["to"]))

    record_data = _table(source, data.get("record", {}), "record", _RECORD_KEYS)
    record = record_data.get("variables")
    if record is not None and (not isinstance(record, list)
                               or not all(isinstance(v, str) and "." in v for v in record)):
        raise ScenarioError(source, "record.variables", "must be a list of \"instance.variable\"")
    every = record_data.get("every", 1)
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ScenarioError(source, "record.every", f"{every!r} is not allowed: must be a whole "
                            "number >= 1")
    events = _events(source, data.get("events", []), instances, start, stop)
    title = data.get("title", pathlib.Path(source).stem)
    return Scenario(source=str(source), title=str(title), start=start, stop=stop, step=step,
                    algorithm=algorithm, order=list(order), instances=instances,
                    connections=connections, record=record, record_every=every,
                    base_directory=pathlib.Path(base_directory),
                    checkpoint_every=checkpoint_every, events=events, real_time=real_time)


def _events(source, data, instances, start, stop):
    """The [[events]] tables, checked for their structure, in time order."""
    if not isinstance(data, list):
        raise ScenarioError(source, "events", "must be an array of tables ([[events]] with "
                            "time, instance, parameter and value)")
    events = []
    for index, spec in enumerate(data):
        key = f"events[{index}]"
        _table(source, spec, key, _EVENT_KEYS)
        for name in _EVENT_KEYS:
            if name not in spec:
                raise ScenarioError(source, f"{key}.{name}", "missing; an event has "
                                    + ", ".join(_EVENT_KEYS))
        time = _number(source, f"{key}.time", spec["time"])
        if not start <= time < stop:
            raise ScenarioError(source, f"{key}.time", f"{time!r} is not allowed: must be from "
                                f"experiment.start = {start!r} to before experiment.stop = "
                                f"{stop!r} s")
        if spec["instance"] not in instances:
            raise ScenarioError(source, f"{key}.instance", f"{spec['instance']!r} names no "
                                f"instance; instances are {', '.join(instances)}")
        if not isinstance(spec["parameter"], str):
            raise ScenarioError(source, f"{key}.parameter", f"{spec['parameter']!r} is not "
                                "allowed: must be a parameter's name")
        value = spec["value"]
        if not (isinstance(value, (int, float)) and not isinstance(value, bool)):
            raise ScenarioError(source, f"{key}.value", f"{value!r} is not allowed: must be a "
                                "number")
        events.append(Event(time, spec["instance"], spec["parameter"], value))
    return tuple(sorted(events, key=lambda event: event.time))


def load_scenario(path):
    """Read and check a scenario file (structure only; see :meth:`Scenario.bind`).

    An SSP archive is read by :func:`uvwaves_orchestrator.cosim.ssp.load_ssp`; either by
    :func:`uvwaves_orchestrator.cosim.systems.load_system`.
    """
    path = pathlib.Path(path)
    return parse_scenario(read_toml(path), str(path), path.resolve().parent)


def read_toml(path):
    """A TOML file as a dict; a missing or malformed file is a ScenarioError."""
    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise ScenarioError(path, "file", "not found (a shipped scenario runs by its name: "
                            "uvwaves scenarios lists them)") from None
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(path, "file", f"not valid TOML: {error}") from None
