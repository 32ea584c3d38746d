"""The vehicle's sensors: a pressure depth sensor, an attitude and rate sensor, a DVL, a GPS.

A controller on a real vehicle reads measurements, not the true state: this
module states the sensors' model (docs/theory.rst §14) and its parameters.
Each sensor samples the true signals at its own update rate and holds the
sample in between:

* **depth** (a pressure sensor, its port at the CB): the depth, or 0 where
  the port is out of the water (the CB above the free surface over it:
  ``z + wave_elevation < 0``), through a first-order lag of time constant
  ``depth_time_constant``, plus a constant ``depth_bias`` and white noise of
  standard deviation ``depth_noise``, saturated at its full scale
  ``depth_range`` either way and quantized to steps of ``depth_resolution``;
* **attitude and rates** (an IMU with its attitude filter): the Euler angles
  plus white noise (``attitude_noise`` on roll and pitch, ``heading_noise``
  on yaw); the body rates plus white noise (``rate_noise`` per sample) and a
  bias that walks as a Wiener process from 0, ``rate_bias_walk`` its standard
  deviation after one second (the walk's intensity K in rad/s per root
  second: FMI units take whole exponents); the angles put out wrapped to
  (-pi, pi], the rates saturated at the gyros' ``rate_range``;
* **DVL** (bottom track): the body velocity over ground plus white noise
  ``dvl_noise``, saturated at its ``dvl_velocity_range``; it drops out (holds its last sample, ``dvl_valid`` = 0)
  when the vehicle is shallower than ``dvl_min_depth`` or, over a bottom
  (``water_depth`` > 0), closer to it than ``dvl_min_altitude`` or farther
  than ``dvl_max_altitude``;
* **GPS**: a fix (``gps_fix`` = 1) at a sample where the antenna stands at
  least ``gps_min_clearance`` above the water (the plant's
  ``antenna_clearance``), the position North and East plus white noise
  ``gps_noise`` per axis; without a fix it holds its last position
  (``gps_fix`` = 0). A fix takes no acquisition time here: a receiver kept
  warm regains its fix within a second or two of clearing the water.

All draws come from one generator seeded by ``seed`` (numpy's PCG64 and
SeedSequence, as the wave phases: ``kernel.random``), standard normal
deviates by the Box-Muller transform. The model itself is the compiled
kernel's (``uvwaves.kernel.sensors``); ``uvwaves.fastpath.FastSensors``
runs it on arrays, and :func:`allan_deviation` characterizes what it puts
out.

The defaults are of the datasheet classes named by each parameter: a
Keller Series 33X-class piezoresistive depth sensor of 10 bar (100 m) full
scale, a tactical-grade (Honeywell HG1700-class) IMU, a 600 kHz DVL
(Teledyne RDI Workhorse Navigator-class). They are representative of the
class, not of one tested unit: put your own unit's figures in.
"""

import dataclasses
import math

import numpy as np

from .validation import SPEEDS, ParameterSet, parameter, up_to, whole, within

__all__ = ["SENSED", "ONE_FOR_ONE", "REPORTED", "MEASURED", "SensorSettings", "IDEAL", "allan_deviation"]

#: The true signals the sensors read (plant outputs, by name), in the order
#: the kernel takes them: depth, attitude, body velocity, body rates (the
#: signals measured one for one), then the position North and East, the
#: surface's elevation over the CB (the depth sensor's port is there) and the
#: antenna's clearance above the water.
SENSED = ("z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "x", "y",
          "wave_elevation", "antenna_clearance")
#: The signals measured one for one, ``measured_<name>`` each.
ONE_FOR_ONE = SENSED[:10]
#: What the sensors put out beyond those: name, unit, description and the
#: true signals each follows.
REPORTED = (
    ("dvl_valid", "1", "DVL: 1 when its velocity is this point's sample, 0 in a dropout (the "
                       "last valid sample held)", ("z",)),
    ("measured_x", "m", "GPS: North position of the fix (the last fix held without one)",
     ("x", "antenna_clearance")),
    ("measured_y", "m", "GPS: East position of the fix (the last fix held without one)",
     ("y", "antenna_clearance")),
    ("gps_fix", "1", "GPS: 1 when its last sample had a fix (the antenna gps_min_clearance or "
                     "more above the water), 0 without one", ("antenna_clearance",)),
)
#: What the sensors put out: ``measured_<name>`` for each of ONE_FOR_ONE, then REPORTED.
MEASURED = tuple(f"measured_{name}" for name in ONE_FOR_ONE) + tuple(
    name for name, _, _, _ in REPORTED)

# 0.125 deg/sqrt(h), the HG1700 class's angle random walk, in rad/sqrt(s)
_ANGLE_RANDOM_WALK = math.radians(0.125) / 60.0
_IMU_RATE = 100.0   # Hz


@dataclasses.dataclass(frozen=True)
class SensorSettings(ParameterSet):
    """The sensors' parameters (SI units), each a field made by
    :func:`uvwaves.validation.parameter`; their FMU variables follow from
    them. An update rate of 0 samples at every communication point; a noise,
    bias, lag or resolution of 0 leaves that effect out."""

    seed: int = parameter(0, "1", "Seed of the sensors' random generator", whole(0, 2**31 - 1))
    # depth: a Keller Series 33X-class sensor, 10 bar full scale
    depth_rate: float = parameter(10.0, "Hz", "Depth sensor: update rate (0 = every "
                                  "communication point)", within(0.0, 1000.0, "Hz"))
    depth_noise: float = parameter(0.005, "m", "Depth sensor: white-noise standard deviation "
                                   "per sample", within(0.0, 10.0, "m"))
    depth_bias: float = parameter(0.01, "m", "Depth sensor: constant bias (0.01 % of a 100 m "
                                  "full scale)", within(-100.0, 100.0, "m"))
    depth_resolution: float = parameter(0.002, "m", "Depth sensor: quantization step (0 = "
                                        "none)", within(0.0, 10.0, "m"))
    depth_time_constant: float = parameter(0.1, "s", "Depth sensor: time constant of its "
                                           "first-order lag (0 = none)", within(0.0, 100.0, "s"))
    depth_range: float = parameter(100.0, "m", "Depth sensor: full scale, at which its "
                                   "reading saturates either way (10 bar)", up_to(11000.0, "m"))
    # attitude and rates: a tactical-grade IMU and its attitude filter
    imu_rate: float = parameter(_IMU_RATE, "Hz", "IMU: update rate (0 = every communication "
                                "point)", within(0.0, 10000.0, "Hz"))
    attitude_noise: float = parameter(math.radians(0.05), "rad", "IMU: roll and pitch "
                                      "white-noise standard deviation", within(0.0, 0.5, "rad"))
    heading_noise: float = parameter(math.radians(0.2), "rad", "IMU: heading white-noise "
                                     "standard deviation", within(0.0, 1.0, "rad"))
    rate_noise: float = parameter(_ANGLE_RANDOM_WALK * math.sqrt(_IMU_RATE), "rad/s",
                                  "IMU: body-rate white-noise standard deviation per sample "
                                  "(angle random walk N: N * sqrt(imu_rate))", within(0.0, 1.0, "rad/s"))
    rate_range: float = parameter(math.radians(1000.0), "rad/s", "IMU: the gyros' range, at "
                                  "which a body rate's reading saturates either way",
                                  up_to(100.0, "rad/s"))
    rate_bias_walk: float = parameter(1e-6, "rad/s", "IMU: the body-rate biases' random walk, "
                                      "its standard deviation after 1 s (K in rad/s per root "
                                      "second, times 1 s^0.5)", within(0.0, 0.01, "rad/s"))
    # DVL: a 600 kHz bottom-tracking DVL
    dvl_rate: float = parameter(5.0, "Hz", "DVL: update rate (0 = every communication point)",
                                within(0.0, 100.0, "Hz"))
    dvl_noise: float = parameter(0.003, "m/s", "DVL: velocity white-noise standard deviation "
                                 "per sample and axis", within(0.0, 1.0, "m/s"))
    dvl_velocity_range: float = parameter(10.0, "m/s", "DVL: the velocity range, at which a "
                                          "reading saturates either way",
                                          up_to(SPEEDS.high, "m/s"))
    dvl_min_depth: float = parameter(1.0, "m", "DVL: it drops out above this depth (0 = "
                                     "never)", within(0.0, 11000.0, "m"))
    dvl_min_altitude: float = parameter(0.7, "m", "DVL: it drops out closer to the bottom "
                                        "than this", within(0.0, 1000.0, "m"))
    dvl_max_altitude: float = parameter(90.0, "m", "DVL: it drops out farther from the "
                                        "bottom than this", within(0.0, 1000.0, "m"))
    water_depth: float = parameter(0.0, "m", "Water depth for the DVL's altitude (0 = deep "
                                   "water: the bottom is taken as in range)", within(0.0, 11000.0, "m"))
    # GPS: a single-frequency receiver (u-blox class) on the antenna mast
    gps_rate: float = parameter(1.0, "Hz", "GPS: update rate (0 = every communication point)",
                                within(0.0, 100.0, "Hz"))
    gps_noise: float = parameter(1.5, "m", "GPS: position white-noise standard deviation per "
                                 "axis (North, East)", within(0.0, 100.0, "m"))
    gps_min_clearance: float = parameter(0.05, "m", "GPS: the antenna's least height above "
                                         "the water for a fix (wave wash)",
                                         within(-1.0, 10.0, "m"))


#: Sensors that pass the true signals through: no noise, bias, lag or
#: quantization, a sample at every communication point, no dropout (deep
#: water: the DVL's altitude limits do not apply), the widest ranges.
IDEAL = SensorSettings(depth_rate=0.0, depth_noise=0.0, depth_bias=0.0, depth_resolution=0.0,
                       depth_time_constant=0.0, depth_range=11000.0, imu_rate=0.0,
                       attitude_noise=0.0, heading_noise=0.0, rate_noise=0.0, rate_bias_walk=0.0,
                       rate_range=100.0, dvl_rate=0.0, dvl_noise=0.0,
                       dvl_velocity_range=SPEEDS.high, dvl_min_depth=0.0, water_depth=0.0,
                       gps_rate=0.0, gps_noise=0.0)


def allan_deviation(samples, interval, cluster_sizes):
    """The overlapping Allan deviation of evenly spaced samples.

    Parameters
    ----------
    samples : array_like
        The rate (or any quantity) sampled every ``interval`` seconds.
    interval : float
        The sampling interval [s].
    cluster_sizes : sequence of int
        The averaging times as numbers of samples, m >= 1, m <= n / 2.

    Returns
    -------
    tau, deviation : ndarray
        The averaging times m * interval [s] and the deviations (the
        samples' unit).

    Notes
    -----
    sigma^2(tau) = <(xbar_{k+m} - xbar_k)^2> / 2 over every overlapping
    pair of consecutive averages of m samples. White noise of standard
    deviation s gives s sqrt(interval / tau) (slope -1/2 on a log-log plot);
    a random walk of intensity K gives K sqrt(tau / 3) (slope +1/2).
    """
    samples = np.asarray(samples, dtype=float)
    cumulative = np.concatenate(([0.0], np.cumsum(samples)))
    deviations = []
    for m in cluster_sizes:
        if not 1 <= m <= len(samples) // 2:
            raise ValueError(f"cluster size {m!r} is not allowed: must lie in [1, "
                             f"{len(samples) // 2}] for {len(samples)} samples")
        averages = (cumulative[m:] - cumulative[:-m]) / m
        differences = averages[m:] - averages[:-m]
        deviations.append(math.sqrt(0.5 * np.mean(differences ** 2)))
    return np.asarray(cluster_sizes, dtype=float) * interval, np.asarray(deviations)
