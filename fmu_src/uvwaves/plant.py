"""The plant's parameters, each described once.

A plant (the wave-plus-vehicle FMU, ``uvwaves.simulate``) is set by four
sets of parameters, each a :class:`~uvwaves.validation.ParameterSet` whose
fields carry name, unit, description, default and range:

* the seaway, :class:`uvwaves.waves.SeawayParameters`;
* the vehicle, :class:`uvwaves.vehicle.VehicleParameters` (Table I and the
  fins; its Python-only modelling choices are no FMU parameters);
* the start, :class:`InitialConditions`;
* how it runs, :class:`PlantOptions`.

Everything else is made from them (:data:`PLANT_PARAMETERS`): the plant
FMU's parameter variables (``uvwaves_fmi.interfaces``), the compiled
kernel's parameter layouts (``uvwaves.kernel.abi``: ``SEAWAY``, ``VEHICLE``,
``PLANT``), the checks the FMU makes in Python and in C (each field's
:class:`~uvwaves.validation.Allowed`) and the reference's tables. A new plant
parameter is a field here (or in the seaway's or the vehicle's set) and the
physics that reads it.
"""

import dataclasses

from .hull import MAX_SECTIONS
from .validation import (ANGLES, DEPTHS, SPEEDS, ParameterSet, one_of, parameter,
                         parameter_fields, whole, within)
from .vehicle import VehicleParameters
from .waves import POSITION_RANGE, SeawayParameters

__all__ = ["InitialConditions", "PlantOptions", "PLANT_PARAMETERS", "MIN_MAX_STEP",
           "MAX_MAX_STEP", "plant_fields"]

#: Smallest max_step of the plant FMU [s]: the vehicle's fastest modes take
#: tenths of a second, so finer steps change nothing but the run time.
MIN_MAX_STEP = 1e-6
#: Largest max_step [s]: beyond, RK4 on the vehicle's modes means nothing.
MAX_MAX_STEP = 10.0
#: A horizontal start position [m]: where the wave phases keep their precision.
_IN_RANGE = within(-POSITION_RANGE, POSITION_RANGE, "m",
                   f"must be within {POSITION_RANGE:g} m of the origin, where the wave phases "
                   "keep their precision")
#: A body rate [rad/s]: a turn in a fraction of a second, either way.
_RATES = within(-10.0, 10.0, "rad/s")


@dataclasses.dataclass(frozen=True)
class InitialConditions(ParameterSet):
    """The plant's initial state: the CB's position (NED), the ZYX Euler
    angles and the body velocity."""

    x0: float = parameter(0.0, "m", "Initial North position", _IN_RANGE)
    y0: float = parameter(0.0, "m", "Initial East position", _IN_RANGE)
    z0: float = parameter(12.0, "m", "Initial depth of the CB (at the surface: part of the hull "
                          "out of the water, never all of it)", DEPTHS)
    phi0: float = parameter(0.0, "rad", "Initial roll angle", ANGLES)
    theta0: float = parameter(0.0, "rad", "Initial pitch angle", ANGLES)
    psi0: float = parameter(0.0, "rad", "Initial yaw angle", ANGLES)
    u0: float = parameter(0.0, "m/s", "Initial surge velocity", SPEEDS)
    v0: float = parameter(0.0, "m/s", "Initial sway velocity", SPEEDS)
    w0: float = parameter(0.0, "m/s", "Initial heave velocity", SPEEDS)
    p0: float = parameter(0.0, "rad/s", "Initial roll rate", _RATES)
    q0: float = parameter(0.0, "rad/s", "Initial pitch rate", _RATES)
    r0: float = parameter(0.0, "rad/s", "Initial yaw rate", _RATES)

    @property
    def position(self):
        return self.x0, self.y0, self.z0

    @property
    def attitude(self):
        return self.phi0, self.theta0, self.psi0

    @property
    def velocity(self):
        return self.u0, self.v0, self.w0, self.p0, self.q0, self.r0


@dataclasses.dataclass(frozen=True)
class PlantOptions(ParameterSet):
    """How the plant runs: its RK4 substep, its wave forcing and what its fins
    take."""

    max_step: float = parameter(
        0.01, "s", "Largest internal RK4 step; a communication step h is split into "
        "ceil(h/max_step) equal substeps",
        within(MIN_MAX_STEP, MAX_MAX_STEP, "s",
               f"must be from {MIN_MAX_STEP!r} s (finer steps change nothing but the time a "
               f"step takes) to {MAX_MAX_STEP:g} s"))
    wave_forcing: int = parameter(
        0, "1", "Wave forcing: 0 the paper's point model (the flow at the CB), 1 the strip model "
        "(the flow along the hull, for runs near the surface)", one_of(0, 1), integer=True)
    n_sections: int = parameter(16, "1", "Strip model: number of hull sections (1 to 64)",
                                whole(1, MAX_SECTIONS), integer=True)
    fin_input: int = parameter(
        0, "1", "What the fins take: 0 the moments fin_pitch_moment, fin_yaw_moment (the paper's "
        "eq. 9), 1 the angles stern_plane_angle, rudder_angle (their lift in the flow at the "
        "fins)", one_of(0, 1), integer=True)


#: The plant's parameter sets, in the order of its FMU variables.
PLANT_PARAMETERS = (SeawayParameters, VehicleParameters, InitialConditions, PlantOptions)


def plant_fields(sets=PLANT_PARAMETERS):
    """The plant's parameter fields (``dataclasses.Field``, their metadata
    the unit, description, range and FMI kind), in order."""
    fields = tuple(field for settings in sets for field in parameter_fields(settings))
    names = [field.name for field in fields]
    if len(set(names)) != len(names):
        twice = sorted({name for name in names if names.count(name) > 1})
        raise ValueError(f"plant parameters named twice: {twice}")
    return fields
