"""The FMI 2.0 adapter (pythonfmu)."""

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

from .core import (ActuatorsCore, EmptyCore, FeedthroughCore, SensorsCore, SlaveCore,
                   exchange_dependencies, fmi_roles, insert_model_exchange, insert_unit_definitions,
                   output_dependencies, state_attributes)

__all__ = ["AdapterSlave", "FeedthroughSlave", "SensorsSlave", "ActuatorsSlave", "EmptySlave"]

class AdapterSlave(SlaveCore, Fmi2Slave):
    """Base class of the uvwaves FMI 2.0 slaves."""

    def _register(self, variable):
        causality, variability, initial = fmi_roles(variable)
        scalar_type = Integer if variable.kind == "Integer" else Real
        self.register_variable(scalar_type(
            variable.name, causality=getattr(Fmi2Causality, causality),
            variability=getattr(Fmi2Variability, variability),
            initial=None if initial is None else getattr(Fmi2Initial, initial),
            description=variable.description))

    @staticmethod
    def _status(name):
        return getattr(Fmi2Status, name)

    def do_step(self, current_time, step_size):
        return self._step(current_time, step_size)

    # pythonfmu's get_real/set_real check each variable's type and call a
    # getter per variable; the values are an array indexed by value reference.
    def get_real(self, vrs):
        if self.in_initialization:
            self._before_get()
        return self.reals[vrs].tolist()

    def set_real(self, vrs, values):
        self.reals[vrs] = values
        self._after_set()

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        variables = type(self).VARIABLES
        elements = {scalar.get("name"): scalar.find("Real")
                    for scalar in root.find("ModelVariables")}
        insert_unit_definitions(root, variables, elements)
        names = [scalar.get("name") for scalar in root.find("ModelVariables")]
        index = {name: position + 1 for position, name in enumerate(names)}   # 1-based
        for name, attributes in state_attributes(variables, index.get).items():
            elements[name].attrib.update(attributes)
        structure = root.find("ModelStructure")
        unknowns = {}   # index -> its dependencies at initialization
        outputs = structure.find("Outputs")
        if outputs is not None:
            stepping = output_dependencies(variables, lambda position: position + 1)
            starting = output_dependencies(variables, lambda position: position + 1, initial=True)
            for unknown in outputs:
                name = names[int(unknown.get("index")) - 1]
                unknown.set("dependencies", stepping[name])
                unknowns[index[name]] = starting[name]
        stepping, initially = exchange_dependencies(variables, index.get)
        if stepping:
            _add_model_exchange(root, structure, stepping, index)
            for name, dependencies in initially.items():
                unknowns.setdefault(index[name], dependencies)
        if unknowns:
            initial = structure.makeelement("InitialUnknowns", {})
            structure.append(initial)
            for position in sorted(unknowns):
                initial.append(initial.makeelement("Unknown", {
                    "index": str(position), "dependencies": unknowns[position]}))
        return root


def _add_model_exchange(root, structure, derivatives, index):
    """The Model Exchange interface beside co-simulation (the plant's): its
    element with the co-simulation's identifier and capabilities, no event
    indicators, and the ``Derivatives`` of the model structure (``derivatives``:
    each one's name and dependencies)."""
    insert_model_exchange(root, ("modelIdentifier", "needsExecutionTool",
                                 "canNotUseMemoryManagementFunctions", "canGetAndSetFMUstate",
                                 "canSerializeFMUstate"),
                          {"completedIntegratorStepNotNeeded": "false",
                           "providesDirectionalDerivative": "true"})
    root.set("numberOfEventIndicators", "0")
    element = structure.makeelement("Derivatives", {})
    for name, dependencies in derivatives:
        element.append(element.makeelement("Unknown", {"index": str(index[name]),
                                                       "dependencies": dependencies}))
    outputs = structure.find("Outputs")
    structure.insert(0 if outputs is None else list(structure).index(outputs) + 1, element)


class FeedthroughSlave(FeedthroughCore, AdapterSlave):
    """A stateless controller law as an FMI 2.0 slave."""


class SensorsSlave(SensorsCore, AdapterSlave):
    """The sensors as an FMI 2.0 slave."""


class ActuatorsSlave(ActuatorsCore, AdapterSlave):
    """The actuators as an FMI 2.0 slave."""


class EmptySlave(EmptyCore, AdapterSlave):
    """An interface without a model as an FMI 2.0 slave (benchmark fixtures)."""
