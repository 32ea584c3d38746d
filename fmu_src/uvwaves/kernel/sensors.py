"""The sensors of :mod:`uvwaves.sensors` in the kernel.

Three functions over the Sensors FMU's arrays: the parameters (``settings``,
:class:`uvwaves.sensors.SensorSettings`' fields in order), the state
(``abi.SENSORS``), the generator (``kernel.random``: 4 words) and the FMU's
values with the references of its inputs (SENSED) then outputs (MEASURED).

The measurements at a communication point are a function of the state and
of the true signals set there (direct feedthrough): everything random about
that point was drawn when the point was reached, so setting the inputs
again draws nothing. :func:`step` commits the present point (the lag's
value, the samples taken) and reaches the next: the biases walk over the
step, and the noise of the samples due there is drawn. So the numbers
depend on the seed and the communication points alone, and an FMU state
(these arrays) continues a run bit for bit. Theory: docs/theory.rst §14.
"""

import dataclasses
import math

from ..control import saturate, wrap_angle
from ..sensors import MEASURED, SENSED, SensorSettings
from . import all_finite, compiled, compiled_inline
from .abi import SENSORS, STEP_BAD_INPUT
from .random import next_double, seed

__all__ = ["start", "update", "step"]

_FIELD = {field.name: i for i, field in enumerate(dataclasses.fields(SensorSettings))}
_SEED = _FIELD["seed"]
_DEPTH_RATE, _DEPTH_NOISE, _DEPTH_BIAS = (_FIELD["depth_rate"], _FIELD["depth_noise"],
                                          _FIELD["depth_bias"])
_RESOLUTION, _TIME_CONSTANT = _FIELD["depth_resolution"], _FIELD["depth_time_constant"]
_DEPTH_RANGE, _RATE_RANGE, _DVL_RANGE = (_FIELD["depth_range"], _FIELD["rate_range"],
                                         _FIELD["dvl_velocity_range"])
_IMU_RATE, _ATTITUDE_NOISE, _HEADING_NOISE = (_FIELD["imu_rate"], _FIELD["attitude_noise"],
                                              _FIELD["heading_noise"])
_RATE_NOISE, _BIAS_WALK = _FIELD["rate_noise"], _FIELD["rate_bias_walk"]
_DVL_RATE, _DVL_NOISE = _FIELD["dvl_rate"], _FIELD["dvl_noise"]
_MIN_DEPTH, _MIN_ALTITUDE, _MAX_ALTITUDE = (_FIELD["dvl_min_depth"], _FIELD["dvl_min_altitude"],
                                            _FIELD["dvl_max_altitude"])
_WATER_DEPTH = _FIELD["water_depth"]
_GPS_RATE, _GPS_NOISE, _MIN_CLEARANCE = (_FIELD["gps_rate"], _FIELD["gps_noise"],
                                         _FIELD["gps_min_clearance"])
#: each sensor's update-rate parameter: depth, IMU, DVL, GPS (SENSORS.count, .due order)
_UPDATE_RATES = (_DEPTH_RATE, _IMU_RATE, _DVL_RATE, _GPS_RATE)
_N_SENSORS = len(_UPDATE_RATES)

_TIME, _LAST, _READY, _LAG = SENSORS.time, SENSORS.last, SENSORS.ready, SENSORS.lag
_BIAS, _ORIGIN, _COUNT, _DUE = SENSORS.bias, SENSORS.origin, SENSORS.count, SENSORS.due
_NOISE, _HELD = SENSORS.noise, SENSORS.held
_N = len(SENSED)
_TWO_PI = 2.0 * math.pi
# SENSED positions: depth; the Euler angles; the body velocity; the body rates;
# the position North and East; the elevation over the CB; the antenna's clearance
_Z, _ANGLES, _VELOCITY, _BODY_RATES = (SENSED.index("z"), SENSED.index("phi"),
                                       SENSED.index("u"), SENSED.index("p"))
_POSITION, _ELEVATION, _CLEARANCE = (SENSED.index("x"), SENSED.index("wave_elevation"),
                                     SENSED.index("antenna_clearance"))
# MEASURED positions beyond the one-for-one measurements (whose are SENSED's)
_VALID, _GPS_POSITION, _FIX = (MEASURED.index("dvl_valid"), MEASURED.index("measured_x"),
                               MEASURED.index("gps_fix"))


@compiled_inline
def _gaussian(generator):
    """A standard normal deviate (Box-Muller, the cosine branch, from two doubles)."""
    first = next_double(generator)
    second = next_double(generator)
    return math.sqrt(-2.0 * math.log(1.0 - first)) * math.cos(_TWO_PI * second)


@compiled_inline
def _tolerance(t):
    """How close to a sample instant a communication point counts as on it [s]."""
    return 1e-9 * max(1.0, abs(t))


@compiled_inline
def _mark_due(settings, state, t):
    """Which sensors sample at the point ``t``: each at every point (rate 0)
    or at origin + k / rate, k its next sample."""
    for sensor in range(_N_SENSORS):
        rate = settings[_UPDATE_RATES[sensor]]
        due = rate <= 0.0 or t >= state[_ORIGIN] + state[_COUNT + sensor] / rate - _tolerance(t)
        state[_DUE + sensor] = 1.0 if due else 0.0


@compiled_inline
def _draw(settings, state, generator):
    """The noise of the present point's samples, drawn in a fixed order
    (the draws do not depend on which sensors are due, nor on the noise
    levels: one sensor's settings leave the others' numbers as they are)."""
    noise = _NOISE
    state[noise + _Z] = settings[_DEPTH_NOISE] * _gaussian(generator)
    state[noise + _ANGLES] = settings[_ATTITUDE_NOISE] * _gaussian(generator)
    state[noise + _ANGLES + 1] = settings[_ATTITUDE_NOISE] * _gaussian(generator)
    state[noise + _ANGLES + 2] = settings[_HEADING_NOISE] * _gaussian(generator)
    for i in range(3):
        state[noise + _VELOCITY + i] = settings[_DVL_NOISE] * _gaussian(generator)
    for i in range(3):
        state[noise + _BODY_RATES + i] = settings[_RATE_NOISE] * _gaussian(generator)
    for i in range(2):
        state[noise + _POSITION + i] = settings[_GPS_NOISE] * _gaussian(generator)


@compiled_inline
def _dvl_tracks(settings, depth):
    """Whether the DVL holds its bottom lock at ``depth``."""
    if depth < settings[_MIN_DEPTH]:
        return False
    water_depth = settings[_WATER_DEPTH]
    if water_depth <= 0.0:
        return True
    altitude = water_depth - depth
    return settings[_MIN_ALTITUDE] <= altitude <= settings[_MAX_ALTITUDE]


@compiled_inline
def _measure(settings, state, values, references):
    """The measurements at the present point into the outputs; returns the
    depth lag's value there."""
    out = _N   # the outputs' references follow the inputs'
    depth = values[references[_Z]]
    # the port (at the CB) out of the water reads the air's pressure: 0 m
    wet = depth + values[references[_ELEVATION]] >= 0.0
    reading = depth if wet else 0.0
    time_constant = settings[_TIME_CONSTANT]
    lagged = reading
    if state[_READY] != 0.0 and time_constant > 0.0:
        decay = math.exp(-(state[_TIME] - state[_LAST]) / time_constant)
        lagged = decay * state[_LAG] + (1.0 - decay) * reading
    noise, held = _NOISE, _HELD
    if state[_DUE] != 0.0:
        measured = saturate(lagged + settings[_DEPTH_BIAS] + state[noise + _Z],
                         settings[_DEPTH_RANGE])
        resolution = settings[_RESOLUTION]
        if resolution > 0.0:
            measured = resolution * math.floor(measured / resolution + 0.5)
        values[references[out + _Z]] = measured
    else:
        values[references[out + _Z]] = state[held + _Z]
    imu = state[_DUE + 1] != 0.0
    for i in range(3):
        angle, rate = _ANGLES + i, _BODY_RATES + i
        if imu:
            values[references[out + angle]] = wrap_angle(values[references[angle]]
                                                    + state[noise + angle])
            values[references[out + rate]] = saturate(values[references[rate]] + state[_BIAS + i]
                                                   + state[noise + rate], settings[_RATE_RANGE])
        else:
            values[references[out + angle]] = state[held + angle]
            values[references[out + rate]] = state[held + rate]
    tracks = state[_DUE + 2] != 0.0 and _dvl_tracks(settings, depth)
    for i in range(3):
        axis = _VELOCITY + i
        values[references[out + axis]] = (
            saturate(values[references[axis]] + state[noise + axis], settings[_DVL_RANGE])
            if tracks else state[held + axis])
    if state[_DUE + 2] != 0.0:
        values[references[out + _VALID]] = 1.0 if tracks else 0.0
    else:
        values[references[out + _VALID]] = state[held + _VALID]
    due = state[_DUE + 3] != 0.0
    fix = due and values[references[_CLEARANCE]] >= settings[_MIN_CLEARANCE]
    for i in range(2):
        values[references[out + _GPS_POSITION + i]] = (
            values[references[_POSITION + i]] + state[noise + _POSITION + i] if fix
            else state[held + _GPS_POSITION + i])
    values[references[out + _FIX]] = (1.0 if fix else 0.0) if due else state[held + _FIX]
    return lagged


@compiled
def start(t, settings, state, generator, values, references):
    """The sensors at the first communication point ``t``: the generator
    seeded, every sensor due, the first noise drawn and, for finite inputs,
    the first measurements. Returns 0."""
    for i in range(len(state)):
        state[i] = 0.0
    seed(generator, settings[_SEED])
    state[_TIME] = t
    state[_LAST] = t
    state[_ORIGIN] = t
    _mark_due(settings, state, t)
    _draw(settings, state, generator)
    if all_finite(values, references, _N):
        _measure(settings, state, values, references)
    return 0


@compiled
def update(settings, state, generator, values, references):
    """The measurements for the inputs just set: 0, or 1 (the outputs left
    as they were) when an input is not finite."""
    if not all_finite(values, references, _N):
        return 1
    _measure(settings, state, values, references)
    return 0


@compiled
def step(t, step_size, settings, state, generator, values, references):
    """From the communication point ``t`` to ``t + step_size`` (> 0), the
    inputs held: the present point committed (the lag's value, each due
    sensor's sample held and its next sample counted), the biases walked
    over the step, the next point's noise drawn and its measurements
    written. Returns 0, or STEP_BAD_INPUT (nothing changed) when an input is
    not finite."""
    if not all_finite(values, references, _N):
        return STEP_BAD_INPUT
    state[_TIME] = t
    lagged = _measure(settings, state, values, references)
    state[_LAG], state[_LAST], state[_READY] = lagged, t, 1.0
    for i in range(len(MEASURED)):
        state[_HELD + i] = values[references[_N + i]]
    for sensor in range(_N_SENSORS):
        rate = settings[_UPDATE_RATES[sensor]]
        if state[_DUE + sensor] != 0.0 and rate > 0.0:
            state[_COUNT + sensor] = math.floor((t + _tolerance(t) - state[_ORIGIN]) * rate) + 1.0
    walk = settings[_BIAS_WALK] * math.sqrt(step_size)
    for i in range(3):
        state[_BIAS + i] += walk * _gaussian(generator)
    state[_TIME] = t + step_size
    _mark_due(settings, state, state[_TIME])
    _draw(settings, state, generator)
    _measure(settings, state, values, references)
    return 0
