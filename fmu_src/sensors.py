"""The Sensors FMU: the vehicle's depth sensor, IMU and DVL between the plant
and any controller (``uvwaves.sensors``; docs/theory.rst §14).

Its inputs are the plant outputs of the same names (the true signals), its
outputs the measurements ``measured_<name>`` and ``dvl_valid``; a scenario
feeds a controller from them with one pattern connection (see
``scenarios/natural_seaway_sensors.toml``).
"""

from uvwaves_fmi import SensorsSlave
from uvwaves_fmi.interfaces import SENSORS_VARIABLES


class Sensors(SensorsSlave):
    """Depth (pressure), attitude and rate (IMU) and velocity (DVL) sensors with noise, bias,
    lag, quantization, update rates and dropout, seeded."""

    author = "uvwaves"
    description = ("uvwaves sensors: a pressure depth sensor, an IMU and a DVL with noise, "
                   "bias random walk, lag, quantization, update rates and dropout")
    VARIABLES = SENSORS_VARIABLES
