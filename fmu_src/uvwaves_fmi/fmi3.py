"""The FMI 3.0 adapter (pythonfmu3)."""

from pythonfmu3 import Fmi3Slave
from pythonfmu3.enums import Fmi3Causality, Fmi3Initial, Fmi3Status, Fmi3Variability
from pythonfmu3.fmi3slave import Fmi3StepResult
from pythonfmu3.variables import Float64, Int32

from .core import (ActuatorsCore, EmptyCore, FeedthroughCore, SensorsCore, SlaveCore,
                   exchange_dependencies, fmi_roles, insert_model_exchange, insert_unit_definitions,
                   output_dependencies, state_attributes)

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
        variables = type(self).VARIABLES
        insert_unit_definitions(root, variables, elements)
        # value references follow VARIABLES
        stepping = output_dependencies(variables, lambda index: index)
        starting = output_dependencies(variables, lambda index: index, initial=True)
        names = {element.get("valueReference"): element.get("name")
                 for element in root.find("ModelVariables")}
        references = {name: reference for reference, name in names.items()}
        structure = root.find("ModelStructure")
        for kind, dependencies in (("Output", stepping), ("InitialUnknown", starting)):
            for unknown in structure.iter(kind):
                unknown.set("dependencies", dependencies[names[unknown.get("valueReference")]])
        for name, attributes in state_attributes(variables, references.get).items():
            elements[name].attrib.update(attributes)
        derivatives, initially = exchange_dependencies(variables, references.get)
        if derivatives:
            _add_model_exchange(root, structure, derivatives, initially, references)
        return root


def _add_model_exchange(root, structure, derivatives, initially, references):
    """The Model Exchange interface beside co-simulation (the plant's): its
    element with the co-simulation's identifier and capabilities, and in the
    model structure a ``ContinuousStateDerivative`` per derivative (after the
    outputs) and the states' and derivatives' ``InitialUnknown``, the
    initial unknowns in value reference order."""
    insert_model_exchange(root, ("modelIdentifier", "needsExecutionTool",
                                 "canBeInstantiatedOnlyOncePerProcess", "canGetAndSetFMUState",
                                 "canSerializeFMUState"),
                          {"needsCompletedIntegratorStep": "true",
                           "providesDirectionalDerivatives": "true"})
    initial = {unknown.get("valueReference"): unknown
               for unknown in structure.findall("InitialUnknown")}
    for unknown in initial.values():
        structure.remove(unknown)
    for name, dependencies in initially.items():
        initial.setdefault(references[name], structure.makeelement("InitialUnknown", {
            "valueReference": references[name], "dependencies": dependencies}))
    for name, dependencies in derivatives:
        structure.append(structure.makeelement("ContinuousStateDerivative", {
            "valueReference": references[name], "dependencies": dependencies}))
    for reference in sorted(initial, key=int):
        structure.append(initial[reference])


class FeedthroughSlave(FeedthroughCore, AdapterSlave):
    """A stateless controller law as an FMI 3.0 slave."""


class SensorsSlave(SensorsCore, AdapterSlave):
    """The sensors as an FMI 3.0 slave."""


class ActuatorsSlave(ActuatorsCore, AdapterSlave):
    """The actuators as an FMI 3.0 slave."""


class EmptySlave(EmptyCore, AdapterSlave):
    """An interface without a model as an FMI 3.0 slave (benchmark fixtures)."""
