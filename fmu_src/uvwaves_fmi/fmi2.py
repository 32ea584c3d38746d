"""The FMI 2.0 adapter (pythonfmu)."""

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

from .core import (ActuatorsCore, EmptyCore, FeedthroughCore, SensorsCore, SlaveCore, fmi_roles, insert_unit_definitions,
                   output_dependencies)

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
        elements = {scalar.get("name"): scalar.find("Real")
                    for scalar in root.find("ModelVariables")}
        insert_unit_definitions(root, type(self).VARIABLES, elements)
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            variables = type(self).VARIABLES
            stepping = output_dependencies(variables, lambda index: index + 1)   # 1-based
            starting = output_dependencies(variables, lambda index: index + 1, initial=True)
            names = [scalar.get("name") for scalar in root.find("ModelVariables")]
            initial = structure.makeelement("InitialUnknowns", {})
            structure.append(initial)
            for unknown in outputs:
                name = names[int(unknown.get("index")) - 1]
                unknown.set("dependencies", stepping[name])
                initial.append(initial.makeelement("Unknown", {"index": unknown.get("index"),
                                                               "dependencies": starting[name]}))
        return root


class FeedthroughSlave(FeedthroughCore, AdapterSlave):
    """A stateless controller law as an FMI 2.0 slave."""


class SensorsSlave(SensorsCore, AdapterSlave):
    """The sensors as an FMI 2.0 slave."""


class ActuatorsSlave(ActuatorsCore, AdapterSlave):
    """The actuators as an FMI 2.0 slave."""


class EmptySlave(EmptyCore, AdapterSlave):
    """An interface without a model as an FMI 2.0 slave (benchmark fixtures)."""
