"""The FMU interfaces: every variable of every uvwaves FMU, defined once.

Names, causalities, units, descriptions and start values. The parameters
are made from their descriptions in the physics package (the plant's:
``uvwaves.plant``; a law's, the sensors', the actuators': their settings),
with the paper's case for defaults, so an FMU and ``uvwaves.simulate`` start
from the same numbers. Scenario files, other FMI
tools and other controller FMUs rely on these names.
"""

from uvwaves.control import LAWS
from uvwaves.dynamics import OUTPUTS, STATES
from uvwaves.actuators import ACTUATED, ACTUATOR_OUTPUTS, ActuatorSettings
from uvwaves.plant import plant_fields
from uvwaves.sensors import MEASURED, ONE_FOR_ONE, REPORTED, SENSED, SensorSettings
from uvwaves.validation import parameter_fields
from uvwaves.vehicle import HULL_PARAMETERS

from . import Variable

__all__ = ["PLANT_VARIABLES", "SENSORS_VARIABLES", "ACTUATORS_VARIABLES",
           "CONTROLLER_VARIABLES", "controller_variables", "plant_variables"]


def _variable(field):
    """The FMU parameter of a :func:`uvwaves.validation.parameter` field."""
    metadata = field.metadata
    return Variable(field.name, "parameter", metadata["unit"], metadata["description"],
                    field.default, metadata["kind"], allowed=(metadata["allowed"],))


def parameter_variables(fields):
    """The FMU parameters of :func:`uvwaves.validation.parameter` fields (a
    settings dataclass's, the plant's: ``uvwaves.plant.plant_fields``), with
    their units, descriptions, defaults and checks, in order."""
    return tuple(_variable(field) for field in fields)


def _parameters(settings):
    """The parameters of a model's settings dataclass (a law's, the sensors')."""
    return parameter_variables(parameter_fields(settings))


#: A continuous state's nominal by name, and the unit of a rate of each unit.
_NOMINALS = {name: nominal for name, _, nominal, _ in STATES}
_RATE_UNITS = {"m": "m/s", "1": "1/s", "m/s": "m/s2", "rad/s": "rad/s2"}

#: The plant's variables: its inputs, its outputs, its parameters, then the
#: quaternion and every state's derivative (the Model Exchange interface's).
PLANT_VARIABLES = (
    Variable("thrust", "input", "N", "Propeller thrust along the body x axis", 0.0),
    Variable("fin_pitch_moment", "input", "N.m",
             "Commanded stern-plane pitch moment (saturated at fin_moment_limit)", 0.0),
    Variable("fin_yaw_moment", "input", "N.m",
             "Commanded stern-plane yaw moment (saturated at fin_moment_limit)", 0.0),
    Variable("stern_plane_angle", "input", "rad",
             "Stern-plane angle delta_s, read when fin_input = 1 (positive: the stern "
             "lifted, the nose pitched down)", 0.0),
    Variable("rudder_angle", "input", "rad",
             "Rudder angle delta_r, read when fin_input = 1 (positive: the stern pushed to "
             "starboard, the nose turned to port)", 0.0),
) + tuple(Variable(name, "output", unit, description, nominal=_NOMINALS.get(name))
          for name, unit, description in OUTPUTS) + parameter_variables(plant_fields()) + tuple(
    Variable(name, "local", unit, description, nominal=nominal)
    for name, unit, nominal, description in STATES if description is not None) + tuple(
    Variable(f"der({name})", "local", _RATE_UNITS[unit], f"Time derivative of {name}",
             derivative_of=name) for name, unit, _, _ in STATES)


def plant_variables(vehicle):
    """The plant's variables for a :class:`uvwaves.vehicle.Vehicle`: those of
    PLANT_VARIABLES without the ellipsoid's dimensions, the vehicle's values
    as the parameters' start values."""
    starts = vehicle.plant_values()
    return tuple(variable._replace(start=starts.get(variable.name, variable.start))
                 for variable in PLANT_VARIABLES if variable.name not in HULL_PARAMETERS)


#: Plant outputs a controller reads, with their plant descriptions.
_PLANT = {variable.name: variable for variable in PLANT_VARIABLES}


def _of_plant(name, what):
    """The plant output ``name``'s description after ``what``: "Measured: depth ..."."""
    description = _PLANT[name].description
    return f"{what}: {description[0].lower()}{description[1:]}"


def _plant_input(name, what="Measured"):
    """An input fed by the plant output ``name`` (a controller's, the
    sensors'); it starts at the plant's initial value (``z`` at ``z0``) where
    the plant has one."""
    initial = _PLANT.get(name + "0")
    return Variable(name, "input", _PLANT[name].unit, _of_plant(name, what),
                    initial.start if initial else 0.0)


def _commands(inputs):
    """A controller's outputs: a constant thrust, and moments that follow the
    measured ``inputs`` at once (direct feedthrough)."""
    return (
        Variable("thrust", "output", "N", "Commanded propeller thrust f_u"),
        Variable("fin_pitch_moment", "output", "N.m",
                 "Commanded stern-plane pitch moment tau_theta", depends_on=tuple(inputs)),
        Variable("fin_yaw_moment", "output", "N.m", "Commanded stern-plane yaw moment tau_psi",
                 depends_on=tuple(inputs)),
    )


def controller_variables(settings):
    """A controller FMU's variables for a law of ``uvwaves.control.LAWS`` (its
    dataclass): the plant outputs it reads, its commands, then its parameters
    (the dataclass's fields, with their units, descriptions and defaults),
    tunable: a mission changes a law's set-points between steps."""
    return (tuple(_plant_input(name) for name in settings.inputs) + _commands(settings.inputs)
            + tuple(variable._replace(tunable=True) for variable in _parameters(settings)))


#: Every controller FMU's variables: model identifier -> variables, one per
#: law of uvwaves.control.LAWS.
CONTROLLER_VARIABLES = {law.name: controller_variables(law.settings) for law in LAWS}


#: The Sensors FMU's variables: the true signals it reads (plant outputs, by
#: name), its measurements (each following the inputs at once: a sensor due at
#: a communication point samples the signal set there) and its parameters.
_SENSOR_DEPENDENCIES = {
    "z": ("z", "wave_elevation"),   # the port out of the water reads 0
    # the DVL's dropout depends on the depth
    "u": ("u", "z"), "v": ("v", "z"), "w": ("w", "z")}
SENSORS_VARIABLES = (tuple(_plant_input(name, "True") for name in SENSED) + tuple(
    Variable(measured, "output", _PLANT[name].unit, _of_plant(name, "Measured"),
             depends_on=_SENSOR_DEPENDENCIES.get(name, (name,)))
    for measured, name in zip(MEASURED, ONE_FOR_ONE)) + tuple(
    Variable(name, "output", unit, description, depends_on=follows)
    for name, unit, description, follows in REPORTED) + _parameters(SensorSettings))


#: The Actuators FMU's variables: the commands it takes (a law's moments and
#: thrust by their names, angle commands, the measured speed for the
#: allocation), the angles and thrust it puts out (the state's: no direct
#: feedthrough) and its parameters. Its angles feed a plant of fin_input = 1
#: by name; its thrust feeds the plant's by a connection (the law's thrust
#: has the plant input's name).
_COMMANDS = {
    "stern_plane_command": ("rad", "Commanded stern-plane angle (added to the allocated one)"),
    "rudder_command": ("rad", "Commanded rudder angle (added to the allocated one)"),
    "fin_pitch_moment": ("N.m", "Commanded pitch moment tau_theta, allocated to the stern "
                                "planes at the measured speed"),
    "fin_yaw_moment": ("N.m", "Commanded yaw moment tau_psi, allocated to the rudder at the "
                              "measured speed"),
    "thrust": ("N", "Commanded propeller thrust"),
    "u": ("m/s", "Measured surge speed, for the allocation"),
}
_REACHED = {
    "stern_plane_angle": ("rad", "Stern-plane angle reached by its servo"),
    "rudder_angle": ("rad", "Rudder angle reached by its servo"),
    "propeller_thrust": ("N", "Thrust reached by the propeller"),
}
ACTUATORS_VARIABLES = (tuple(Variable(name, "input", *_COMMANDS[name], 0.0) for name in ACTUATED)
                       + tuple(Variable(name, "output", *_REACHED[name])
                               for name in ACTUATOR_OUTPUTS)
                       + _parameters(ActuatorSettings))
