"""The actuators of :mod:`uvwaves.actuators` in the kernel.

Three functions over the Actuators FMU's arrays, of the Sensors entries'
shape (``kernel.sensors``): the parameters (``settings``,
:class:`uvwaves.actuators.ActuatorSettings`' fields in order), the state
(``abi.ACTUATORS``), a generator (unused: the actuators draw nothing) and
the FMU's values with the references of its inputs (ACTUATED) then outputs
(ACTUATOR_OUTPUTS).

The outputs are the state's; :func:`step` moves the servos and the
propeller over the step with the commands of its start held, solving each
exactly (docs/theory.rst §15).
"""

import dataclasses
import math

from ..actuators import ACTUATED, ActuatorSettings
from ..control import saturate
from . import all_finite, compiled, compiled_inline
from .abi import ACTUATORS, STEP_BAD_INPUT

__all__ = ["start", "update", "step", "servo"]

_FIELD = {field.name: i for i, field in enumerate(dataclasses.fields(ActuatorSettings))}
_TIME_CONSTANT, _RATE, _LIMIT = (_FIELD["fin_time_constant"], _FIELD["fin_rate_limit"],
                                 _FIELD["fin_angle_limit"])
_PROPELLER, _THRUST_LIMIT = _FIELD["propeller_time_constant"], _FIELD["thrust_limit"]
_RHO, _AREA, _SLOPE, _POSITION = (_FIELD["rho"], _FIELD["fin_area"], _FIELD["fin_lift_slope"],
                                  _FIELD["fin_position"])
_MIN_SPEED = _FIELD["allocation_min_speed"]
_ANGLES, _THRUST = ACTUATORS.angles, ACTUATORS.thrust
_N = len(ACTUATED)
# ACTUATED positions
_STERN, _RUDDER, _PITCH, _YAW, _COMMANDED_THRUST, _SPEED = range(_N)


@compiled
def servo(angle, command, time_constant, rate, h):
    """The angle after ``h`` of ``d angle/dt = sat((command - angle) / T, rate)``
    from ``angle``, the command held: while the lag would be faster than the
    rate it ramps at the rate, then it decays as the lag (T = 0: the ramp
    alone, up to the command)."""
    gap = command - angle
    reach = rate * time_constant   # the gap below which the lag is slower than the rate
    size = abs(gap)
    direction = 1.0 if gap >= 0.0 else -1.0
    if size > reach:
        ramp = (size - reach) / rate   # how long the ramp lasts
        if h <= ramp:
            return angle + direction * rate * h
        if time_constant == 0.0:
            return command
        return command - direction * reach * math.exp(-(h - ramp) / time_constant)
    if time_constant == 0.0:
        return command
    return command - gap * math.exp(-h / time_constant)


@compiled_inline
def _write(state, values, references):
    """The outputs (ACTUATOR_OUTPUTS): the angles, then the thrust."""
    out = _N   # the outputs' references follow the inputs'
    values[references[out]] = state[_ANGLES]
    values[references[out + 1]] = state[_ANGLES + 1]
    values[references[out + 2]] = state[_THRUST]


@compiled
def start(t, settings, state, generator, values, references):
    """The servos and the propeller at rest at the first point: the angles
    and the thrust 0. Returns 0."""
    for i in range(len(state)):
        state[i] = 0.0
    _write(state, values, references)
    return 0


@compiled
def update(settings, state, generator, values, references):
    """The outputs (the state's; the inputs set do not change them). Returns 0."""
    _write(state, values, references)
    return 0


@compiled
def step(t, step_size, settings, state, generator, values, references):
    """From ``t`` to ``t + step_size`` (> 0) with the commands of ``t`` held:
    the commanded angles (the angle commands plus the moments' allocation at
    the measured speed, clipped at the angle limit) through the servos, the
    commanded thrust, clipped at the thrust limit, through the propeller's lag. Returns 0, or
    STEP_BAD_INPUT (nothing changed) when an input is not finite."""
    if not all_finite(values, references, _N):
        return STEP_BAD_INPUT
    speed = max(abs(values[references[_SPEED]]), settings[_MIN_SPEED])
    # uvwaves.fins.allocate with no flow angles: tau / (x_f k u^2)
    per_moment = 1.0 / (settings[_POSITION] * (0.5 * settings[_RHO] * settings[_AREA]
                                                * settings[_SLOPE]) * (speed * speed))
    limit = settings[_LIMIT]
    for fin in range(2):
        command = (values[references[_STERN + fin]]
                   + values[references[_PITCH + fin]] * per_moment)
        command = saturate(command, limit)
        state[_ANGLES + fin] = servo(state[_ANGLES + fin], command, settings[_TIME_CONSTANT],
                                     settings[_RATE], step_size)
    commanded = saturate(values[references[_COMMANDED_THRUST]], settings[_THRUST_LIMIT])
    lag = settings[_PROPELLER]
    if lag > 0.0:
        state[_THRUST] = commanded - (commanded - state[_THRUST]) * math.exp(-step_size / lag)
    else:
        state[_THRUST] = commanded
    _write(state, values, references)
    return 0

