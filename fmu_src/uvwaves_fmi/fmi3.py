"""The FMI 3.0 adapter (pythonfmu3)."""

from pythonfmu3 import Fmi3Slave
from pythonfmu3.enums import Fmi3Causality, Fmi3Initial, Fmi3Status, Fmi3Variability
from pythonfmu3.fmi3slave import Fmi3StepResult
from pythonfmu3.variables import Float64, Int32

from .core import (ActuatorsCore, EmptyCore, FeedthroughCore, SensorsCore, SlaveCore, fmi_roles, insert_unit_definitions,
                   output_dependencies)

__all__ = ["AdapterSlave", "FeedthroughSlave", "SensorsSlave", "ActuatorsSlave", "EmptySlave"]

class AdapterSlave(SlaveCore, Fmi3Slave):
    """Base class of the uvwaves FMI 3.0 slaves; adds the independent ``time``
    (kept apart from any ``time`` attribute a model uses for its own clock)."""

    def __init__(self, **kwargs):
        self._independent_time = 0.0
        super().__init__(**kwargs)
        self.register_variable(Float64("time", causality=Fmi3Causality.independent,
                                       variability=Fmi3Variability.continuous,
                                       description="Simulation time [s]",
                                       getter=lambda: self._independent_time))

    def _register(self, variable):
        causality, variability, initial = fmi_roles(variable)
        scalar_type = Int32 if variable.kind == "Integer" else Float64
        self.register_variable(scalar_type(
            variable.name, causality=getattr(Fmi3Causality, causality),
            variability=getattr(Fmi3Variability, variability),
            initial=None if initial is None else getattr(Fmi3Initial, initial),
            description=variable.description))

    @staticmethod
    def _status(name):
        return getattr(Fmi3Status, name)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._independent_time = float(start_time)
        super().setup_experiment(start_time)

    def do_step(self, current_time, step_size):
        if self._step(current_time, step_size):
            self._independent_time = current_time + step_size
            return Fmi3StepResult()
        return Fmi3StepResult(status=Fmi3Status.discard)

    def get_float64(self, vrs):
        self._before_get()
        return super().get_float64(vrs)

    def set_float64(self, vrs, values):
        super().set_float64(vrs, values)
        self._after_set()

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        elements = {element.get("name"): element for element in root.find("ModelVariables")
                    if element.tag == "Float64"}
        insert_unit_definitions(root, type(self).VARIABLES, elements)
        # value references follow VARIABLES
        stepping = output_dependencies(type(self).VARIABLES, lambda index: index)
        starting = output_dependencies(type(self).VARIABLES, lambda index: index, initial=True)
        names = {element.get("valueReference"): element.get("name")
                 for element in root.find("ModelVariables")}
        structure = root.find("ModelStructure")
        for kind, dependencies in (("Output", stepping), ("InitialUnknown", starting)):
            for unknown in structure.iter(kind):
                unknown.set("dependencies", dependencies[names[unknown.get("valueReference")]])
        return root


class FeedthroughSlave(FeedthroughCore, AdapterSlave):
    """A stateless controller law as an FMI 3.0 slave."""


class SensorsSlave(SensorsCore, AdapterSlave):
    """The sensors as an FMI 3.0 slave."""


class ActuatorsSlave(ActuatorsCore, AdapterSlave):
    """The actuators as an FMI 3.0 slave."""


class EmptySlave(EmptyCore, AdapterSlave):
    """An interface without a model as an FMI 3.0 slave (benchmark fixtures)."""
