"""Vehicles: the paper's Table I, its open choices, and any vehicle of a file.

:class:`Vehicle` is what eq. (3) needs of any vehicle: a hull
(:mod:`uvwaves.hull`), mass properties about the CB, the added mass, the
lift/drag and damping coefficients and the stern planes.
:class:`VehicleParameters` is the paper's ellipsoid by its Table I numbers,
with the paper's values as defaults; ``VehicleParameters().vehicle()`` is
its :class:`Vehicle`. Where the paper is silent (docs/theory.rst §9)
the choice is a documented field rather than a hidden constant:

* ``reference_area`` - lift/drag reference area; ``None`` is the frontal
  area ``pi b c`` (docs/theory.rst §6.2, cruise speed 2.34 m/s at 50 N);
* ``coefficient_angle_unit`` - ``"rad"``: ``cd1`` per rad^2 and ``cl_alpha``
  per rad (docs/theory.rst §6.1); ``"deg"`` reads them per degree;
* ``neutral_buoyancy`` - ``True``: buoyancy equals weight, so gravity and
  buoyancy only make the restoring moment (docs/theory.rst §1.4); ``False``:
  buoyancy is ``rho V g`` of the ellipsoid;
* ``inertia_reference`` - ``"cm"``: uniform-ellipsoid inertia about the
  CM, shifted to the CB by the parallel-axis theorem (docs/theory.rst §5);
  ``"cb"``: the uniform values taken about the CB;
* ``heave_fin_sign`` - ``+1``: heave fin force ``+tau_theta/r_sp``, the
  sign consistent with stern planes aft of the CB; ``-1``: the sign as
  printed in eq. (9) (docs/theory.rst §7.2).
"""

import dataclasses
import math

import numpy as np

from .ellipsoid import added_mass, surface_radiation
from .hull import EllipsoidHull
from .validation import (DENSITIES, ParameterSet, parameter, parameter_fields, require_choice,
                         require_positive, up_to, within)

__all__ = ["Vehicle", "VehicleParameters", "inertia_about_cb", "HULL_PARAMETERS", "PLANT_VEHICLE_FIELDS",
           "HULL_SIZES", "FIN_POSITIONS", "FIN_STALL_LIMIT", "PAPER_FIN_STALL_ANGLE", "PAPER_FIN_LIFT_SLOPE"]

#: Smallest and largest hull dimension (length, beam, draft) [m]: from a model
#: in a tank to a submarine, with margins; beyond, the hull's integrals under-
#: or overflow.
HULL_SIZES = (1e-3, 1e3)
#: Largest stall angle a fin may have [rad]: 60 degrees, well past any real
#: foil's (15-30 degrees), where the linear lift law means nothing any more.
FIN_STALL_LIMIT = math.radians(60.0)
#: Where the fins may sit on the body x axis [m]: aft of the CB, at a hull
#: size's distance (HULL_SIZES).
FIN_POSITIONS = (-HULL_SIZES[1], -HULL_SIZES[0])

#: The paper's vehicle's fins (it gives none: docs/theory.rst §15). The stall
#: angle is the scenario's servo limit, 25 degrees; the lift slope Prestero's
#: (2001) for REMUS's low-aspect-ratio fins, 3.12 per rad; the area of a pair
#: is what gives the paper's saturation, 69.6 N m, at the stall angle at the
#: nominal speed, 2.34 m/s at 50 N (docs/theory.rst §6.2), with the planes at
#: the stern-plane arm r_sp = 0.8 m aft.
PAPER_FIN_STALL_ANGLE = math.radians(25.0)
PAPER_FIN_LIFT_SLOPE = 3.12
_PAPER_CRUISE_SPEED_SQ = 50.0 / (0.5 * 1025.0 * math.pi * 0.135 * 0.15 * 0.28)
_PAPER_FIN_AREA = 69.6 / (0.8 * 0.5 * 1025.0 * PAPER_FIN_LIFT_SLOPE * PAPER_FIN_STALL_ANGLE
                          * _PAPER_CRUISE_SPEED_SQ)


#: The ranges of a vehicle's quantities (the plant's parameters), for the
#: vehicles this tool is for, a model in a tank to a submarine, with margins.
MASSES = within(1e-3, 1e7, "kg")
HULL_SIZE = within(*HULL_SIZES, "m")
#: Gravity: Earth's (9.78 to 9.83 m/s^2) or another world's with seas (Titan's
#: 1.35 m/s^2), up to Jupiter's 25 m/s^2.
GRAVITIES = up_to(25.0, "m/s2")
#: A point of the vehicle from the CB [m] (its centre of mass, its antenna):
#: a hull's size either way.
BODY_OFFSETS = within(-HULL_SIZES[1], HULL_SIZES[1], "m")
DRAG_COEFFICIENTS = within(0.0, 10.0, "")
INDUCED_DRAG_COEFFICIENTS = within(0.0, 100.0, "per rad^2")
LIFT_SLOPES = within(-100.0, 100.0, "per rad")
DAMPINGS = within(0.0, 1e9, "N.m.s")
#: Reserve buoyancy: none up to a fifth of the weight (AUVs carry 0.5 to 2 %).
RESERVES = within(0.0, 0.2, "")
FIN_MOMENTS = within(0.0, 1e9, "N.m")
FIN_AREAS = within(0.0, 1e4, "m2")
#: A fin's lift slope: up to thin-airfoil theory's 2 pi per rad, with room.
FIN_LIFT_SLOPES = within(0.0, 10.0, "per rad")
FIN_POSITION_RANGE = within(*FIN_POSITIONS, "m")
FIN_STALL_ANGLES = within(0.0, FIN_STALL_LIMIT, "rad")


def inertia_about_cb(inertia_cm, mass, center_of_mass):
    """Parallel-axis shift of an inertia about the CM to the CB [kg m^2]:
    ``J_cm + m (|r|^2 I - r r^T)`` with ``r = r_cm`` from the CB."""
    r_cm = np.asarray(center_of_mass, dtype=float)
    return inertia_cm + mass * (np.dot(r_cm, r_cm) * np.eye(3) - np.outer(r_cm, r_cm))


@dataclasses.dataclass(frozen=True, eq=False)
class Vehicle:
    """Everything eq. (3) and the plant need of one vehicle, in SI units.

    Body axes fore, starboard, down; the origin is the centre of buoyancy.

    Parameters
    ----------
    name : str
        The vehicle's name (a plant FMU built for it is named after it).
    hull : EllipsoidHull, MyringHull or MeshHull
        The shape (:mod:`uvwaves.hull`): volume, clearance to the surface.
    mass : float
        ``m`` [kg].
    center_of_mass : array_like, shape (3,)
        ``r_cm`` from the CB [m].
    inertia : array_like, shape (3, 3)
        Inertia about the CB [kg m^2].
    added_mass : array_like, shape (6, 6)
        ``M_f`` about the CB at density ``rho`` [kg, kg m, kg m^2].
    displaced_mass : float
        The mass in ``Mbar = diag(m_d, m_d, m_d, 0, 0, 0)`` [kg]: the displaced
        fluid's, ``rho V`` of the hull, or ``m`` where a vehicle is taken to
        displace its own mass (the paper's rule for its neutral vehicle).
    neutral_buoyancy : bool
        The whole hull's buoyancy equal to weight (``True``) or ``rho V g``
        (``False``), times ``1 + reserve_buoyancy``.
    rho, g : float
        Water density [kg/m^3] and gravity [m/s^2].
    reference_area : float
        Lift/drag reference area ``S`` [m^2].
    reserve_buoyancy : float
        The fraction by which the whole hull's buoyancy exceeds the above
        [-]: a vehicle that floats when nothing drives it down. Only the
        wetted part of the hull buoys it (:mod:`uvwaves.hydrostatics`).
    cd0, cd1, cl_alpha : float
        Parasite drag [-], induced drag [per rad^2], lift slope [per rad].
    damping : array_like, shape (3,)
        Linear roll, pitch, yaw damping [N m s].
    r_sp, fin_moment_limit : float
        Stern-plane arm behind the CB [m] and moment saturation [N m].
    heave_fin_sign : {1, -1}
        Sign of the stern planes' heave force ``+-tau_theta / r_sp``.
    fin_area, fin_lift_slope, fin_position, fin_stall_angle : float
        The fins as lifting surfaces (:mod:`uvwaves.fins`, used when the
        plant takes fin angles): one pair's planform area [m^2], its lift
        slope [per rad], its position on the axis [m] (< 0: aft of the CB),
        its stall angle [rad]. Stern planes and rudder are taken alike.
    finless_damping : tuple of 3 floats or None
        The damping [N m s] without the fins' share, used when the plant
        takes fin angles (the fin model then gives that share itself);
        ``None``: ``damping`` (it holds no fin share).
    antenna_x, antenna_z : float
        The GPS antenna's point on the centre plane, body axes from the CB
        [m]: the plant reports its height above the free surface.
    surface_radiation : uvwaves.radiation.SurfaceRadiation or None
        The hull's added mass and wave-making damping near the free surface
        (at density ``rho``); ``None``: the deep added mass everywhere.
    """

    name: str
    hull: object
    mass: float
    center_of_mass: tuple
    inertia: np.ndarray
    added_mass: np.ndarray
    displaced_mass: float
    neutral_buoyancy: bool = True
    rho: float = 1025.0
    g: float = 9.81
    reference_area: float = 1.0
    reserve_buoyancy: float = 0.0
    cd0: float = 0.0
    cd1: float = 0.0
    cl_alpha: float = 0.0
    damping: tuple = (0.0, 0.0, 0.0)
    r_sp: float = 1.0
    fin_moment_limit: float = 0.0
    heave_fin_sign: int = 1
    fin_area: float = 0.0
    fin_lift_slope: float = 0.0
    fin_position: float = -1.0
    fin_stall_angle: float = 0.0
    finless_damping: tuple = None
    antenna_x: float = 0.0
    antenna_z: float = -0.2
    surface_radiation: object = None

    def __post_init__(self):
        # the plant parameters' ranges (VehicleParameters) where a field is one
        for name, allowed in _SHARED_RANGES.items():
            allowed.check(name, getattr(self, name))
        for name in ("reference_area", "displaced_mass"):
            require_positive(name, getattr(self, name))
        for i, value in enumerate(self.damping):
            DAMPINGS.check(f"damping[{i}]", value)
        for i, value in enumerate(self.finless_damping or ()):
            DAMPINGS.check(f"finless_damping[{i}]", value)
        for i, value in enumerate(self.center_of_mass):
            BODY_OFFSETS.check(f"center_of_mass[{i}]", value)
        require_choice("heave_fin_sign", self.heave_fin_sign, (1, -1))
        require_choice("neutral_buoyancy", self.neutral_buoyancy, (True, False))
        for name, shape in (("inertia", (3, 3)), ("added_mass", (6, 6))):
            matrix = np.asarray(getattr(self, name), dtype=float)
            if matrix.shape != shape or not np.all(np.isfinite(matrix)):
                raise ValueError(f"parameter '{name}' is not allowed: must be a finite "
                                 f"{shape[0]} x {shape[1]} matrix, got shape {matrix.shape}")
            if np.max(np.abs(matrix - matrix.T)) > 1e-9 * max(1.0, np.max(np.abs(matrix))):
                # (BEM gives symmetric matrices to its accuracy, far better than this)
                raise ValueError(f"parameter '{name}' is not allowed: must be symmetric")
            scale = max(1.0, np.max(np.abs(matrix)))
            if np.min(np.linalg.eigvalsh(0.5 * (matrix + matrix.T))) < -1e-12 * scale:
                raise ValueError(f"parameter '{name}' is not allowed: must be positive "
                                 "semi-definite")

    def tuned(self, **changes):
        """A copy with some fields changed, the dependent ones following: a new
        ``mass`` scales the inertia with it (the same distribution) and, for a
        neutrally buoyant vehicle, the displaced mass; a new ``rho`` scales the
        added mass and its near-surface table."""
        mass = changes.get("mass", self.mass)
        rho = changes.get("rho", self.rho)
        if mass != self.mass:
            changes.setdefault("inertia", np.asarray(self.inertia) * (mass / self.mass))
            if self.displaced_mass == self.mass:     # Mbar holds m (the paper's rule)
                changes.setdefault("displaced_mass", mass)
        if rho != self.rho:
            changes.setdefault("added_mass", np.asarray(self.added_mass) * (rho / self.rho))
            if self.surface_radiation is not None:
                changes.setdefault("surface_radiation",
                                   self.surface_radiation.scaled(rho / self.rho))
            if self.displaced_mass == self.rho * self.hull.volume:   # Mbar holds rho V
                changes.setdefault("displaced_mass", rho * self.hull.volume)
        return dataclasses.replace(self, **changes)

    def plant_values(self):
        """This vehicle's values of the plant FMU's vehicle parameters
        (:class:`VehicleParameters`' but the ellipsoid's ``length``, ``beam``
        and ``draft``): a field of the same name, but ``r_cm``, the centre of
        mass's z, and the damping by axis. :meth:`plant_tuned` reads them back."""
        values = {name: getattr(self, name) for name in _SAME_NAMED}
        values["r_cm"] = self.center_of_mass[2]
        values.update(zip(_DAMPINGS, self.damping))
        return values

    def plant_tuned(self, values):
        """This vehicle as the plant FMU's parameters tune it (:meth:`tuned`):
        ``values`` maps the names of :meth:`plant_values` to numbers."""
        x, y, _ = self.center_of_mass
        return self.tuned(**{name: values[name] for name in _SAME_NAMED},
                          center_of_mass=(x, y, values["r_cm"]),
                          damping=tuple(values[name] for name in _DAMPINGS))


@dataclasses.dataclass(frozen=True)
class VehicleParameters(ParameterSet):
    """The ellipsoidal, bottom-heavy vehicle of Battista & Woolsey, Table I.

    Parameters
    ----------
    mass : float
        Vehicle mass ``m`` [kg].
    length, beam, draft : float
        Hull length ``L``, beam ``B`` and draft ``D`` [m]; the semi-axes are
        ``(L/2, B/2, D/2)``.
    rho : float
        Water density ``rho`` [kg/m^3] (the paper gives none; sea water).
    g : float
        Gravitational acceleration [m/s^2].
    r_cm : float
        Distance of the CM below the CB along ``b3`` [m] (bottom-heaviness).
    r_sp : float
        Moment arm of the stern planes behind the CB [m].
    cd0, cd1, cl_alpha : float
        Parasite drag, induced drag and lift-curve slope [-] (see
        ``coefficient_angle_unit``).
    roll_damping, pitch_damping, yaw_damping : float
        Linear rotational damping coefficients [N m s].
    fin_moment_limit : float
        Saturation of the commanded stern-plane moments [N m].
    fin_area, fin_lift_slope, fin_position, fin_stall_angle : float
        The fins as lifting surfaces (:class:`Vehicle`; ``PAPER_FIN_*``
        and docs/theory.rst §15 for the defaults): one pair's area [m^2]
        (0.0228 m^2), lift slope [per rad], position [m] and stall angle [rad].
    reserve_buoyancy : float
        The fraction by which the whole hull's buoyancy exceeds the weight
        [-] (0, the paper's: neutral).
    antenna_x, antenna_z : float
        The GPS antenna's point, body axes from the CB [m] (:class:`Vehicle`).
    reference_area : float or None
        Lift/drag reference area ``S`` [m^2]; ``None`` is ``pi B D / 4``.
    coefficient_angle_unit : {"rad", "deg"}
        Angle unit in which ``cd1`` and ``cl_alpha`` are given.
    neutral_buoyancy : bool
        Buoyancy equal to weight (``True``) or ``rho V g`` (``False``).
    inertia_reference : {"cm", "cb"}
        Point about which the uniform-ellipsoid inertia is taken.
    heave_fin_sign : {1, -1}
        Sign of the heave fin force ``heave_fin_sign * tau_theta / r_sp``.
    """

    mass: float = parameter(88.7, "kg", "Vehicle mass m", MASSES)
    length: float = parameter(2.0, "m", "Hull length L (ellipsoid semi-axis L/2)", HULL_SIZE)
    beam: float = parameter(0.27, "m", "Hull beam B (semi-axis B/2)", HULL_SIZE)
    draft: float = parameter(0.30, "m", "Hull draft D (semi-axis D/2)", HULL_SIZE)
    rho: float = parameter(1025.0, "kg/m3", "Water density", DENSITIES)
    g: float = parameter(9.81, "m/s2", "Gravitational acceleration", GRAVITIES)
    r_cm: float = parameter(0.04, "m", "Centre of mass below the centre of buoyancy",
                            BODY_OFFSETS)
    r_sp: float = parameter(0.8, "m", "Stern-plane moment arm behind the centre of buoyancy",
                            HULL_SIZE)
    cd0: float = parameter(0.28, "1", "Parasite drag coefficient C_D0 (on the reference area)",
                           DRAG_COEFFICIENTS)
    cd1: float = parameter(0.0056, "1", "Induced drag coefficient C_D1, per rad^2",
                           INDUCED_DRAG_COEFFICIENTS)
    cl_alpha: float = parameter(0.15, "1", "Lift-curve slope C_L_alpha, per rad", LIFT_SLOPES)
    roll_damping: float = parameter(0.1, "N.m.s", "Linear roll damping", DAMPINGS)
    pitch_damping: float = parameter(0.1, "N.m.s", "Linear pitch damping", DAMPINGS)
    yaw_damping: float = parameter(0.1, "N.m.s", "Linear yaw damping", DAMPINGS)
    fin_moment_limit: float = parameter(69.6, "N.m", "Saturation of the stern-plane moments",
                                        FIN_MOMENTS)
    fin_area: float = parameter(_PAPER_FIN_AREA, "m2", "Fins: the planform area of a pair "
                                "(stern planes; the rudder alike)", FIN_AREAS)
    fin_lift_slope: float = parameter(PAPER_FIN_LIFT_SLOPE, "1", "Fins: lift-curve slope, per rad",
                                      FIN_LIFT_SLOPES)
    fin_position: float = parameter(-0.8, "m", "Fins: position on the body x axis (< 0: aft of "
                                    "the CB)", FIN_POSITION_RANGE)
    fin_stall_angle: float = parameter(PAPER_FIN_STALL_ANGLE, "rad", "Fins: stall angle, the "
                                       "largest effective angle of attack (the lift holds beyond "
                                       "it)", FIN_STALL_ANGLES)
    reserve_buoyancy: float = parameter(
        0.0, "1", "Reserve buoyancy: the fraction by which the whole hull's buoyancy exceeds "
        "the weight (0: neutral, the paper's; real AUVs carry 0.005 to 0.02)", RESERVES)
    antenna_x: float = parameter(0.0, "m", "GPS antenna: its position on the body x axis (> 0: "
                                 "forward of the CB)", BODY_OFFSETS)
    antenna_z: float = parameter(-0.2, "m", "GPS antenna: its position on the body z axis (< 0: "
                                 "above the CB; the default a 5 cm mast on the paper's hull)",
                                 BODY_OFFSETS)
    reference_area: float | None = None
    coefficient_angle_unit: str = "rad"
    neutral_buoyancy: bool = True
    inertia_reference: str = "cm"
    heave_fin_sign: int = 1

    def __post_init__(self):
        super().__post_init__()   # the plant parameters' ranges
        if self.reference_area is not None:
            require_positive("reference_area", self.reference_area)
        require_choice("coefficient_angle_unit", self.coefficient_angle_unit,
                       ("rad", "deg"))
        require_choice("neutral_buoyancy", self.neutral_buoyancy, (True, False))
        require_choice("inertia_reference", self.inertia_reference, ("cm", "cb"))
        require_choice("heave_fin_sign", self.heave_fin_sign, (1, -1))
        if abs(self.r_cm) >= 0.5 * self.draft:
            raise ValueError(f"parameter 'r_cm' = {self.r_cm!r} is not allowed: "
                             f"the CM must lie inside the hull, |r_cm| < draft/2 = "
                             f"{0.5 * self.draft!r}")

    @property
    def semi_axes(self):
        """``(a, b, c) = (L/2, B/2, D/2)`` [m]."""
        return 0.5 * self.length, 0.5 * self.beam, 0.5 * self.draft

    @property
    def volume(self):
        """Displaced volume ``V = 4/3 pi a b c`` [m^3]."""
        a, b, c = self.semi_axes
        return 4.0 / 3.0 * math.pi * a * b * c

    @property
    def lift_drag_area(self):
        """The lift/drag reference area ``S`` in use [m^2]."""
        if self.reference_area is not None:
            return float(self.reference_area)
        _, b, c = self.semi_axes
        return math.pi * b * c

    def replace(self, **changes):
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def vehicle(self, name="PaperEllipsoid"):
        """This vehicle as a :class:`Vehicle` (the choices above applied)."""
        hull = EllipsoidHull(*self.semi_axes)
        a, b, c = self.semi_axes
        inertia = hull.uniform_inertia(self.mass)
        r_cm = (0.0, 0.0, self.r_cm)
        if self.inertia_reference == "cm":
            inertia = inertia_about_cb(inertia, self.mass, r_cm)
        per_radian = 1.0 if self.coefficient_angle_unit == "rad" else 180.0 / math.pi
        # The paper's Mbar holds m (= rho V for its neutrally buoyant vehicle),
        # also when the literal buoyancy rho V g is chosen (docs/theory.rst §1.4).
        return Vehicle(
            name=name, hull=hull, mass=self.mass, center_of_mass=r_cm, inertia=inertia,
            added_mass=added_mass(a, b, c, self.rho), displaced_mass=self.mass,
            neutral_buoyancy=self.neutral_buoyancy, rho=self.rho, g=self.g,
            reference_area=self.lift_drag_area, cd0=self.cd0, cd1=self.cd1 * per_radian**2,
            cl_alpha=self.cl_alpha * per_radian,
            damping=(self.roll_damping, self.pitch_damping, self.yaw_damping), r_sp=self.r_sp,
            fin_moment_limit=self.fin_moment_limit, heave_fin_sign=self.heave_fin_sign,
            fin_area=self.fin_area, fin_lift_slope=self.fin_lift_slope,
            fin_position=self.fin_position, fin_stall_angle=self.fin_stall_angle,
            reserve_buoyancy=self.reserve_buoyancy, antenna_x=self.antenna_x,
            antenna_z=self.antenna_z, surface_radiation=surface_radiation(a, b, c, self.rho, self.g))


#: The plant parameters' ranges by name, which a :class:`Vehicle`'s fields of
#: the same name are held to too.
_RANGES = {field.name: field.metadata["allowed"] for field in parameter_fields(VehicleParameters)}
_VEHICLE_FIELDS = {field.name for field in dataclasses.fields(Vehicle)}
_SHARED_RANGES = {name: allowed for name, allowed in _RANGES.items() if name in _VEHICLE_FIELDS}
#: The ellipsoid's dimensions among the vehicle parameters: a plant built for a
#: vehicle file has no such parameters (its hull is the file's).
HULL_PARAMETERS = ("length", "beam", "draft")
#: The vehicle parameters of a plant built for a vehicle file, which tune it:
#: those a Vehicle field of the same name holds, r_cm (the CM's z) and the
#: damping by axis.
PLANT_VEHICLE_FIELDS = tuple(name for name in _RANGES if name not in HULL_PARAMETERS)
_SAME_NAMED = tuple(name for name in PLANT_VEHICLE_FIELDS if name in _SHARED_RANGES)
_DAMPINGS = ("roll_damping", "pitch_damping", "yaw_damping")
