"""The FMU interfaces: every variable of every uvwaves FMU, defined once.

Names, causalities, units, descriptions and start values. The start values
come from the physics package's defaults (the paper's case), so an FMU and
``uvwaves.simulate`` start from the same numbers. Scenario files, other FMI
tools and other controller FMUs rely on these names.
"""

import dataclasses
import math

from uvwaves import VehicleParameters
from uvwaves.control import LAWS
from uvwaves.kernel.abi import HULL_PARAMETERS, MAX_SECTIONS, MIN_MAX_STEP, VEHICLE
from uvwaves.actuators import ACTUATED, ACTUATOR_OUTPUTS, ActuatorSettings
from uvwaves.sensors import MEASURED, SENSED, SensorSettings
from uvwaves.validation import FINITE, NONNEGATIVE, POSITIVE, one_of, up_to, whole, within
from uvwaves.vehicle import FIN_POSITIONS, FIN_STALL_LIMIT, HULL_SIZES
from uvwaves.waves import (CALM, JONSWAP, MAX_WAVE_FREQUENCY, MAX_WAVES, PIERSON_MOSKOWITZ,
                           POSITION_RANGE, REGULAR,
                           pierson_moskowitz_peak_frequency,
                           pierson_moskowitz_significant_wave_height)

from . import Variable

__all__ = ["PLANT_VARIABLES", "SENSORS_VARIABLES", "ACTUATORS_VARIABLES",
           "CONTROLLER_VARIABLES", "controller_variables", "plant_variables",
           "TUNABLE_VEHICLE_FIELDS"]

_VEHICLE = VehicleParameters()
# the seaway parameters each wave model reads (the others are not checked)
_REGULAR = ("wave_model", REGULAR)
_SPECTRAL = ("wave_model", PIERSON_MOSKOWITZ, JONSWAP)
_JONSWAP = ("wave_model", JONSWAP)
_WAVY = ("wave_model", REGULAR, PIERSON_MOSKOWITZ, JONSWAP)
#: A wave frequency: > 0, up to the highest a seaway takes.
_WAVE_FREQUENCY = up_to(MAX_WAVE_FREQUENCY, "rad/s")
_HULL_SIZE = within(*HULL_SIZES, "m")
_IN_RANGE = within(-POSITION_RANGE, POSITION_RANGE, "m",
                   f"must be within {POSITION_RANGE:g} m of the origin, where the wave phases "
                   "keep their precision")
_AFT = within(*FIN_POSITIONS, "m")
_FINE_ENOUGH = within(MIN_MAX_STEP, math.inf, "s",
                      f"must be >= {MIN_MAX_STEP!r} s (finer steps change nothing but the time a "
                      "step takes)")


_STATE_OUTPUTS = (
    ("x", "m", "North position of the centre of buoyancy (NED)"),
    ("y", "m", "East position of the centre of buoyancy (NED)"),
    ("z", "m", "Depth of the centre of buoyancy (NED, positive down)"),
    ("phi", "rad", "Roll angle (ZYX Euler)"),
    ("theta", "rad", "Pitch angle (ZYX Euler, positive nose up)"),
    ("psi", "rad", "Yaw angle (ZYX Euler, from North towards East)"),
    ("u", "m/s", "Surge velocity, body axes"),
    ("v", "m/s", "Sway velocity, body axes"),
    ("w", "m/s", "Heave velocity, body axes"),
    ("p", "rad/s", "Roll rate, body axes"),
    ("q", "rad/s", "Pitch rate, body axes"),
    ("r", "rad/s", "Yaw rate, body axes"),
)

#: The initial attitude and body velocity, parameters of the plant.
_INITIAL_MOTION = (
    ("phi0", "rad", "Initial roll angle"),
    ("theta0", "rad", "Initial pitch angle"),
    ("psi0", "rad", "Initial yaw angle"),
    ("u0", "m/s", "Initial surge velocity"),
    ("v0", "m/s", "Initial sway velocity"),
    ("w0", "m/s", "Initial heave velocity"),
    ("p0", "rad/s", "Initial roll rate"),
    ("q0", "rad/s", "Initial pitch rate"),
    ("r0", "rad/s", "Initial yaw rate"),
)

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
) + tuple(Variable(name, "output", unit, description) for name, unit, description in _STATE_OUTPUTS) + (
    Variable("wave_elevation", "output", "m", "Free-surface elevation above the vehicle (positive up)"),
    Variable("flow_u", "output", "m/s", "Background flow at the CB, body x component"),
    Variable("flow_v", "output", "m/s", "Background flow at the CB, body y component"),
    Variable("flow_w", "output", "m/s", "Background flow at the CB, body z component"),
    Variable("flow_du", "output", "m/s2",
             "Total time derivative of the body-axes flow along the motion, x component"),
    Variable("flow_dv", "output", "m/s2",
             "Total time derivative of the body-axes flow along the motion, y component"),
    Variable("flow_dw", "output", "m/s2",
             "Total time derivative of the body-axes flow along the motion, z component"),
    # seaway
    Variable("wave_model", "parameter", "1",
             "Seaway: 0 calm, 1 regular wave, 2 Pierson-Moskowitz, 3 JONSWAP", PIERSON_MOSKOWITZ,
             "Integer",
             allowed=(one_of(CALM, REGULAR, PIERSON_MOSKOWITZ, JONSWAP),)),
    Variable("wave_amplitude", "parameter", "m", "Regular wave: amplitude A", 0.7396,
             allowed=(NONNEGATIVE.only_when(*_REGULAR),)),
    Variable("wave_frequency", "parameter", "rad/s", "Regular wave: angular frequency omega", 0.8603,
             allowed=(_WAVE_FREQUENCY.only_when(*_REGULAR),)),
    Variable("wave_phase", "parameter", "rad", "Regular wave: phase epsilon", 0.0,
             allowed=(FINITE.only_when(*_REGULAR),)),
    Variable("wave_heading", "parameter", "rad",
             "Propagation direction of the waves (mean direction for a spread sea), from North "
             "towards East", 0.0,
             allowed=(FINITE.only_when(*_WAVY),)),
    Variable("wind_speed", "parameter", "m/s", "Pierson-Moskowitz: wind speed at 19.5 m", 10.0,
             allowed=(NONNEGATIVE.only_when("wave_model", PIERSON_MOSKOWITZ),)),
    Variable("n_waves", "parameter", "1", "Spectral seaways: number of wave components", 15,
             "Integer",
             allowed=(whole(1, MAX_WAVES).only_when(*_SPECTRAL),)),
    Variable("omega_min", "parameter", "rad/s", "Spectral seaways: lowest component frequency", 0.6,
             allowed=(_WAVE_FREQUENCY.only_when(*_SPECTRAL),)),
    Variable("omega_max", "parameter", "rad/s", "Spectral seaways: highest component frequency", 2.0,
             allowed=(_WAVE_FREQUENCY.only_when(*_SPECTRAL),)),
    Variable("seed", "parameter", "1", "Spectral seaways: seed of the random phases (and headings)",
             0, "Integer",
             allowed=(whole(0).only_when(*_SPECTRAL),)),
    Variable("significant_wave_height", "parameter", "m", "JONSWAP: significant wave height Hs",
             pierson_moskowitz_significant_wave_height(10.0),
             allowed=(NONNEGATIVE.only_when(*_JONSWAP),)),
    Variable("peak_period", "parameter", "s", "JONSWAP: peak period Tp",
             2.0 * math.pi / pierson_moskowitz_peak_frequency(10.0),
             allowed=(POSITIVE.only_when(*_JONSWAP),)),
    Variable("jonswap_gamma", "parameter", "1", "JONSWAP: peak enhancement factor gamma (1 = PM)", 3.3,
             allowed=(within(1.0, 7.0, "", "must lie in [1, 7]").only_when(*_JONSWAP),)),
    Variable("spreading_exponent", "parameter", "1",
             "Spectral seaways: cos-2s spreading exponent s (0 = unidirectional)", 0.0,
             allowed=(NONNEGATIVE.only_when(*_SPECTRAL),)),
    Variable("water_depth", "parameter", "m", "Water depth (0 = deep water)", 0.0,
             allowed=(NONNEGATIVE,)),
    Variable("current_speed", "parameter", "m/s", "Ocean current: its speed (at the surface)", 0.0,
             allowed=(NONNEGATIVE,)),
    Variable("current_direction", "parameter", "rad",
             "Ocean current: the direction it flows towards, from North towards East", 0.0,
             allowed=(FINITE,)),
    Variable("current_bottom_speed", "parameter", "m/s",
             "Sheared current: its speed at current_shear_depth (uniform below)", 0.0,
             allowed=(NONNEGATIVE,)),
    Variable("current_shear_depth", "parameter", "m",
             "Sheared current: the depth over which its speed goes linearly from current_speed "
             "to current_bottom_speed (0 = a uniform current)", 0.0, allowed=(NONNEGATIVE,)),
    # vehicle (Table I)
    Variable("mass", "parameter", "kg", "Vehicle mass m", _VEHICLE.mass,
             allowed=(POSITIVE,)),
    Variable("length", "parameter", "m", "Hull length L (ellipsoid semi-axis L/2)", _VEHICLE.length,
             allowed=(_HULL_SIZE,)),
    Variable("beam", "parameter", "m", "Hull beam B (semi-axis B/2)", _VEHICLE.beam,
             allowed=(_HULL_SIZE,)),
    Variable("draft", "parameter", "m", "Hull draft D (semi-axis D/2)", _VEHICLE.draft,
             allowed=(_HULL_SIZE,)),
    Variable("rho", "parameter", "kg/m3", "Water density", _VEHICLE.rho,
             allowed=(POSITIVE,)),
    Variable("g", "parameter", "m/s2", "Gravitational acceleration", _VEHICLE.g,
             allowed=(POSITIVE,)),
    Variable("r_cm", "parameter", "m", "Centre of mass below the centre of buoyancy", _VEHICLE.r_cm,
             allowed=(FINITE,)),
    Variable("r_sp", "parameter", "m", "Stern-plane moment arm behind the centre of buoyancy",
             _VEHICLE.r_sp,
             allowed=(POSITIVE,)),
    Variable("cd0", "parameter", "1", "Parasite drag coefficient C_D0 (on the reference area)",
             _VEHICLE.cd0,
             allowed=(NONNEGATIVE,)),
    Variable("cd1", "parameter", "1", "Induced drag coefficient C_D1, per rad^2", _VEHICLE.cd1,
             allowed=(NONNEGATIVE,)),
    Variable("cl_alpha", "parameter", "1", "Lift-curve slope C_L_alpha, per rad", _VEHICLE.cl_alpha,
             allowed=(FINITE,)),
    Variable("roll_damping", "parameter", "N.m.s", "Linear roll damping", _VEHICLE.roll_damping,
             allowed=(NONNEGATIVE,)),
    Variable("pitch_damping", "parameter", "N.m.s", "Linear pitch damping", _VEHICLE.pitch_damping,
             allowed=(NONNEGATIVE,)),
    Variable("yaw_damping", "parameter", "N.m.s", "Linear yaw damping", _VEHICLE.yaw_damping,
             allowed=(NONNEGATIVE,)),
    Variable("fin_moment_limit", "parameter", "N.m", "Saturation of the stern-plane moments",
             _VEHICLE.fin_moment_limit,
             allowed=(NONNEGATIVE,)),
    Variable("fin_input", "parameter", "1",
             "What the fins take: 0 the moments fin_pitch_moment, fin_yaw_moment (the paper's "
             "eq. 9), 1 the angles stern_plane_angle, rudder_angle (their lift in the flow at "
             "the fins)", 0, "Integer", allowed=(one_of(0, 1),)),
    Variable("fin_area", "parameter", "m2", "Fins: the planform area of a pair (stern planes; "
             "the rudder alike)", _VEHICLE.fin_area, allowed=(NONNEGATIVE,)),
    Variable("fin_lift_slope", "parameter", "1", "Fins: lift-curve slope, per rad",
             _VEHICLE.fin_lift_slope, allowed=(NONNEGATIVE,)),
    Variable("fin_position", "parameter", "m", "Fins: position on the body x axis (< 0: aft of "
             "the CB)", _VEHICLE.fin_position, allowed=(_AFT,)),
    Variable("fin_stall_angle", "parameter", "rad", "Fins: stall angle, the largest effective "
             "angle of attack (the lift holds beyond it)", _VEHICLE.fin_stall_angle,
             allowed=(within(0.0, FIN_STALL_LIMIT, "rad"),)),
    # initial state
    Variable("x0", "parameter", "m", "Initial North position", 0.0,
             allowed=(_IN_RANGE,)),
    Variable("y0", "parameter", "m", "Initial East position", 0.0,
             allowed=(_IN_RANGE,)),
    Variable("z0", "parameter", "m", "Initial depth (> 0)", 12.0,
             allowed=(POSITIVE, _IN_RANGE)),
) + tuple(Variable(name, "parameter", unit, description, 0.0, allowed=(FINITE,))
        for name, unit, description in _INITIAL_MOTION) + (
    # numerics
    Variable("max_step", "parameter", "s",
             "Largest internal RK4 step; a communication step h is split into ceil(h/max_step) "
             "equal substeps", 0.01,
             allowed=(POSITIVE, _FINE_ENOUGH)),
    # wave forcing
    Variable("wave_forcing", "parameter", "1",
             "Wave forcing: 0 the paper's point model (the flow at the CB), 1 the strip model "
             "(the flow along the hull, for runs near the surface)", 0, "Integer",
             allowed=(one_of(0, 1),)),
    Variable("n_sections", "parameter", "1", "Strip model: number of hull sections (1 to 64)",
             16, "Integer",
             allowed=(whole(1, MAX_SECTIONS),)),
)

#: The parameters of a plant built for a vehicle file (the hull is the file's).
TUNABLE_VEHICLE_FIELDS = tuple(name for name, _, _ in VEHICLE.fields
                               if name not in HULL_PARAMETERS)


def plant_variables(vehicle):
    """The plant's variables for a :class:`uvwaves.vehicle.Vehicle`: those of
    PLANT_VARIABLES without the ellipsoid's dimensions, the vehicle's values
    as the parameters' start values."""
    starts = {"mass": vehicle.mass, "rho": vehicle.rho, "g": vehicle.g,
              "r_cm": vehicle.center_of_mass[2], "r_sp": vehicle.r_sp, "cd0": vehicle.cd0,
              "cd1": vehicle.cd1, "cl_alpha": vehicle.cl_alpha,
              "roll_damping": vehicle.damping[0], "pitch_damping": vehicle.damping[1],
              "yaw_damping": vehicle.damping[2], "fin_moment_limit": vehicle.fin_moment_limit,
              "fin_area": vehicle.fin_area, "fin_lift_slope": vehicle.fin_lift_slope,
              "fin_position": vehicle.fin_position, "fin_stall_angle": vehicle.fin_stall_angle}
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
    (the dataclass's fields, with their units, descriptions and defaults)."""
    return (tuple(_plant_input(name) for name in settings.inputs) + _commands(settings.inputs)
            + _parameters(settings))


def _parameters(settings):
    """The parameters of a model's settings dataclass (a law's, the sensors'):
    its fields with their units, descriptions, defaults and checks, in order."""
    return tuple(Variable(field.name, "parameter", field.metadata["unit"],
                          field.metadata["description"], field.default,
                          allowed=(field.metadata["allowed"],))
                 for field in dataclasses.fields(settings))


#: Every controller FMU's variables: model identifier -> variables, one per
#: law of uvwaves.control.LAWS.
CONTROLLER_VARIABLES = {law.name: controller_variables(law.settings) for law in LAWS}


#: The Sensors FMU's variables: the true signals it reads (plant outputs, by
#: name), its measurements (each following the inputs at once: a sensor due at
#: a communication point samples the signal set there) and its parameters.
SENSORS_VARIABLES = (tuple(_plant_input(name, "True") for name in SENSED) + tuple(
    Variable(measured, "output", _PLANT[name].unit, _of_plant(name, "Measured"),
             # the DVL's dropout depends on the depth
             depends_on=(name, "z") if name in ("u", "v", "w") else (name,))
    for measured, name in zip(MEASURED, SENSED)) + (
    Variable(MEASURED[-1], "output", "1", "DVL: 1 when its velocity is this point's sample, 0 "
             "in a dropout (the last valid sample held)", depends_on=("z",)),)
    + _parameters(SensorSettings))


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
