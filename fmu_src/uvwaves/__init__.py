"""uvwaves: an underwater vehicle in ocean waves (Battista & Woolsey).

The physical model only; it imports no FMI or plotting code, and reads files
in two places only: vehicle files (vehicle_file) and numba's kernel cache.

Modules
-------
waves      plane progressive waves, seaways, Pierson-Moskowitz and JONSWAP
ellipsoid  ellipsoid volume, rigid-body mass, Lamb's added mass
hull       hull shapes: ellipsoid, Myring profile, surface mesh
vehicle    any vehicle, the Table I parameters and the documented modelling choices
vehicle_file  vehicle files (TOML) and their hull coefficients
plant      the plant's parameters (seaway, vehicle, start, options), each described once
fins       the fins as lifting surfaces (the plant's fin angles)
attitude   quaternions, rotation matrices, ZYX Euler angles
dynamics   eq. (3) with its forces, the state vector, RK4
control    look-ahead depth guidance, the PD law (eq. 8), feedforward, LQR, fin mapping (eq. 9)
sensors    the depth sensor, IMU and DVL: their parameters, the Allan deviation
actuators  the fin servos and the propeller: their parameters and allocation
linearize  trim and linearization of the plant, its named modes
design     LQR design (python-control)
simulate   monolithic vehicle + seaway + controller simulation
cylinder   the Figure 3 check: a fixed cylinder in a wave, exact vs model
"""

from .control import DepthHeadingFeedforward, DepthHeadingLQR, DepthHeadingPD
from .dynamics import VehicleModel, initial_state
from .sensors import SensorSettings, allan_deviation
from .simulate import SimulationError, SimulationResult, simulate
from .vehicle import Vehicle, VehicleParameters
from .waves import Seaway, SeawayParameters

__version__ = "0.1.0"

__all__ = ["DepthHeadingFeedforward", "DepthHeadingLQR", "DepthHeadingPD", "Seaway", "SeawayParameters",
           "SensorSettings", "SimulationError", "SimulationResult", "Vehicle", "VehicleModel",
           "VehicleParameters", "allan_deviation", "initial_state", "simulate"]
