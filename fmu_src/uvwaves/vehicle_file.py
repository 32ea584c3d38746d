"""Vehicle files: a vehicle described in TOML, and its hull-coefficients file.

::

    name = "REMUS100"                  # letters, digits, _ (the plant FMU's name)
    description = "..."                # optional
    source = "..."                     # optional: where the numbers come from

    [hull]
    shape = "myring"                   # "ellipsoid", "myring" or "mesh"
    # ellipsoid: semi_axes = [a, b, c]                         m
    # myring: nose_length, mid_length, tail_length, diameter   m
    #         nose_exponent (-), tail_angle (rad), nose_offset, tail_offset (m)
    # mesh: file = "hull.stl"          any format capytaine (meshio) reads,
    #                                  body axes: x fore, y starboard, z down, m
    coefficients = "remus100.hull.toml"   # written by `uvwaves vehicle compute`

    [mass]
    mass = 30.48                       # kg
    center_of_mass = [0.0, 0.0, 0.0196]   # m, from the CB (body axes)
    inertia = [0.177, 3.45, 3.45]      # kg m^2 about the CB: diagonal or 3 x 3;
                                       # omitted: a uniform solid of the hull's
                                       # shape about the CM, moved to the CB
    buoyancy = "neutral"               # buoyancy = weight, or "displaced" (rho V g)
    # displaced_mass = 30.48           # kg in Mbar; omitted: rho V of the hull

    [added_mass]
    method = "bem"                     # "lamb" (ellipsoids), "bem" (the
                                       # coefficients file) or "given"
    # matrix = [[...], ...]            # "given": 6 x 6 about the CB, kg, kg m, kg m^2

    [hydrodynamics]
    rho = 1030.0                       # kg/m^3
    g = 9.81                           # m/s^2
    reference_area = 0.0285            # m^2; omitted: the hull's frontal area
    cd0 = 0.2                          # parasite drag, -
    cd1 = 3.4                          # induced drag, per rad^2
    cl_alpha = 1.5                     # lift slope, per rad
    damping = [0.1, 9.6, 9.6]          # roll, pitch, yaw, N m s

    [stern_planes]
    arm = 0.6827                       # m behind the CB
    moment_limit = 7.8                 # N m
    heave_sign = 1                     # +1: heave force +tau_theta/arm

    [antenna]                          # optional: the GPS antenna's point
    x = 0.0                            # m, body axes from the CB
    z = -0.2                           # m (< 0: above the CB)

:func:`load_vehicle` reads a file into a :class:`~uvwaves.vehicle.Vehicle`;
every problem raises one :class:`VehicleFileError` naming the file, the key
and what is allowed. This module and the kernel cache are the physics
package's only file readers; writing the coefficients is the orchestrator's.
"""

import math
import pathlib
import re

import numpy as np

from .ellipsoid import added_mass as lamb_added_mass
from .ellipsoid import surface_radiation as ellipsoid_surface_radiation
from .radiation import scaled_table
from .hull import EllipsoidHull, MyringHull, TabulatedHull
from .vehicle import PAPER_FIN_STALL_ANGLE, Vehicle, inertia_about_cb

__all__ = ["VehicleFileError", "load_vehicle", "read_vehicle_file", "vehicle_from_mapping",
           "hull_from_mapping",
           "coefficients_path", "SCHEMA"]

#: table -> its keys (None: the top level).
SCHEMA = {
    None: ("name", "description", "source", "hull", "mass", "added_mass", "hydrodynamics",
           "stern_planes", "fins", "antenna"),
    "hull": ("shape", "semi_axes", "nose_length", "mid_length", "tail_length", "diameter",
             "nose_exponent", "tail_angle", "nose_offset", "tail_offset", "file", "coefficients"),
    "mass": ("mass", "center_of_mass", "inertia", "buoyancy", "displaced_mass"),
    "added_mass": ("method", "matrix"),
    "hydrodynamics": ("rho", "g", "reference_area", "cd0", "cd1", "cl_alpha", "damping"),
    "stern_planes": ("arm", "moment_limit", "heave_sign"),
    # the fins as lifting surfaces, for a plant that takes fin angles (uvwaves.fins)
    "fins": ("area", "lift_slope", "position", "stall_angle", "finless_damping"),
    # the GPS antenna's point (body x and z from the CB), whose height above the
    # surface the plant reports
    "antenna": ("x", "z"),
}
_MYRING_KEYS = ("nose_length", "mid_length", "tail_length", "diameter", "nose_exponent",
                "tail_angle", "nose_offset", "tail_offset")
_SHAPES = ("ellipsoid", "myring", "mesh")
_METHODS = ("lamb", "bem", "given")


class VehicleFileError(ValueError):
    """A vehicle file that cannot be used; the message names file and key."""


def read_vehicle_file(path):
    """The file's TOML as a dict (raises :class:`VehicleFileError`)."""
    try:   # here, not at the top: a plant FMU builds its vehicle from tables, in any Python
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    try:
        with open(path, "rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise VehicleFileError(f"{path}: no such vehicle file") from None
    except tomllib.TOMLDecodeError as error:
        raise VehicleFileError(f"{path}: not valid TOML: {error}") from None


def coefficients_path(path, data):
    """The hull-coefficients file a vehicle file names (beside it), or None."""
    name = (data.get("hull") or {}).get("coefficients")
    return None if name is None else pathlib.Path(path).parent / str(name)


def load_vehicle(path):
    """The :class:`~uvwaves.vehicle.Vehicle` of a vehicle file, with its hull
    coefficients read from the file it names."""
    data = read_vehicle_file(path)
    sidecar = coefficients_path(path, data)
    coefficients = None
    if sidecar is not None and sidecar.exists():
        coefficients = read_vehicle_file(sidecar)
    return vehicle_from_mapping(data, coefficients, where=str(path))


def hull_from_mapping(data, coefficients=None, where="vehicle"):
    """The hull of a vehicle file's tables (see :func:`vehicle_from_mapping`)."""
    return _Reader(data, where).hull(coefficients)


def vehicle_from_mapping(data, coefficients=None, where="vehicle"):
    """A :class:`~uvwaves.vehicle.Vehicle` from a vehicle file's tables (and
    its coefficients file's, or None); ``where`` names the file in errors."""
    reader = _Reader(data, where)
    name = reader.string(None, "name")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        reader.fail(None, "name", name, "must be letters, digits and _, not starting with a digit")
    hull = reader.hull(coefficients)
    mass = reader.number("mass", "mass", positive=True)
    center = reader.vector("mass", "center_of_mass", 3, default=(0.0, 0.0, 0.0))
    buoyancy = reader.choice("mass", "buoyancy", ("neutral", "displaced"), "neutral")
    inertia = reader.get("mass", "inertia")
    if inertia is None:
        inertia = inertia_about_cb(hull.uniform_inertia(mass), mass, center)
    else:
        inertia = reader.matrix("mass", "inertia", 3, allow_diagonal=True)

    rho = reader.number("hydrodynamics", "rho", positive=True, default=1025.0)
    g = reader.number("hydrodynamics", "g", default=9.81, nonnegative=True)
    method = reader.choice("added_mass", "method", _METHODS,
                           "lamb" if hull.shape == "ellipsoid" else "bem")
    radiation = None   # the deep added mass everywhere, but for the ellipsoid's table
    if method == "lamb":
        if hull.shape != "ellipsoid":
            reader.fail("added_mass", "method", method,
                        f"Lamb's formulas hold for ellipsoids only, not a {hull.shape} hull: "
                        "use \"bem\" (uvwaves vehicle compute) or \"given\"")
        matrix = lamb_added_mass(*hull.semi_axes, rho)
        # near the surface, the paper's ellipsoid's BEM table carried to these semi-axes
        radiation = ellipsoid_surface_radiation(*hull.semi_axes, rho, g)
    elif method == "given":
        matrix = reader.matrix("added_mass", "matrix", 6)
    else:
        matrix = reader.bem_added_mass(coefficients, rho)
        radiation = reader.surface_radiation(coefficients, matrix, g)
    area = reader.get("hydrodynamics", "reference_area")
    area = hull.frontal_area if area is None else reader.number(
        "hydrodynamics", "reference_area", positive=True)
    displaced = reader.get("mass", "displaced_mass")
    displaced = rho * hull.volume if displaced is None else reader.number(
        "mass", "displaced_mass", positive=True)
    neutral = buoyancy == "neutral"
    try:
        return Vehicle(
            name=name, hull=hull, mass=mass, center_of_mass=center, inertia=inertia,
            added_mass=matrix, displaced_mass=displaced,
            neutral_buoyancy=neutral, rho=rho, g=g, reference_area=area,
            cd0=reader.number("hydrodynamics", "cd0", nonnegative=True),
            cd1=reader.number("hydrodynamics", "cd1", nonnegative=True),
            cl_alpha=reader.number("hydrodynamics", "cl_alpha"),
            damping=reader.vector("hydrodynamics", "damping", 3),
            r_sp=reader.number("stern_planes", "arm", positive=True),
            fin_moment_limit=reader.number("stern_planes", "moment_limit", nonnegative=True),
            heave_fin_sign=reader.choice("stern_planes", "heave_sign", (1, -1), 1),
            fin_area=reader.number("fins", "area", 0.0, nonnegative=True),
            fin_lift_slope=reader.number("fins", "lift_slope", 0.0, nonnegative=True),
            fin_position=reader.number("fins", "position", -reader.number("stern_planes", "arm")),
            fin_stall_angle=reader.number("fins", "stall_angle", PAPER_FIN_STALL_ANGLE,
                                          nonnegative=True),
            finless_damping=(reader.vector("fins", "finless_damping", 3)
                             if reader.get("fins", "finless_damping") is not None else None),
            antenna_x=reader.number("antenna", "x", Vehicle.antenna_x),
            antenna_z=reader.number("antenna", "z", Vehicle.antenna_z),
            surface_radiation=radiation)
    except ValueError as error:   # a check across keys (inertia, added mass)
        raise VehicleFileError(f"{where}: {error}") from None


class _Reader:
    """Typed access to a vehicle file's tables, failing with the key's name."""

    def __init__(self, data, where):
        self.data, self.where = data, where
        if not isinstance(data, dict):
            raise VehicleFileError(f"{where}: must hold TOML tables")
        for table, keys in SCHEMA.items():
            values = data if table is None else data.get(table, {})
            if not isinstance(values, dict):
                self.fail(None, table, values, "must be a table")
            for key in values:
                if key not in keys:
                    self.fail(table, key, values[key], "unknown key; allowed: " + ", ".join(keys))

    def fail(self, table, key, value, allowed):
        full = key if table is None else f"{table}.{key}"
        raise VehicleFileError(f"{self.where}: key '{full}' = {value!r} is not allowed: "
                               f"{allowed}")

    def get(self, table, key, default=None):
        values = self.data if table is None else self.data.get(table, {})
        return values.get(key, default)

    def _required(self, table, key, default):
        value = self.get(table, key, default)
        if value is None:
            full = key if table is None else f"{table}.{key}"
            raise VehicleFileError(f"{self.where}: key '{full}' is missing")
        return value

    def string(self, table, key):
        value = self._required(table, key, None)
        if not isinstance(value, str):
            self.fail(table, key, value, "must be a string")
        return value

    def number(self, table, key, default=None, positive=False, nonnegative=False):
        value = self._required(table, key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            self.fail(table, key, value, "must be a finite number")
        if positive and value <= 0:
            self.fail(table, key, value, "must be > 0")
        if nonnegative and value < 0:
            self.fail(table, key, value, "must be >= 0")
        return float(value)

    def choice(self, table, key, choices, default):
        value = self.get(table, key, default)
        if value not in choices or isinstance(value, bool):
            self.fail(table, key, value, "must be one of " + ", ".join(map(repr, choices)))
        return value

    def vector(self, table, key, size, default=None):
        value = self._required(table, key, default)
        if not isinstance(value, (list, tuple)) or len(value) != size or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in value):
            self.fail(table, key, value, f"must be a list of {size} finite numbers")
        return tuple(float(x) for x in value)

    def matrix(self, table, key, size, allow_diagonal=False):
        value = self._required(table, key, None)
        if allow_diagonal and isinstance(value, list) and len(value) == size and all(
                isinstance(x, (int, float)) for x in value):
            return np.diag(self.vector(table, key, size))
        rows = value if isinstance(value, list) and len(value) == size else None
        if rows is None or not all(isinstance(row, list) and len(row) == size and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in row) for row in rows):
            shape = f"{size} numbers (a diagonal) or " if allow_diagonal else ""
            self.fail(table, key, value, f"must be {shape}{size} rows of {size} finite numbers")
        return np.array(rows, dtype=float)

    def hull(self, coefficients):
        shape = self.choice("hull", "shape", _SHAPES, None)
        if shape == "ellipsoid":
            return EllipsoidHull(*self.vector("hull", "semi_axes", 3))
        if shape == "myring":
            numbers = {key: self.number("hull", key, default=default) for key, default in zip(
                _MYRING_KEYS, (None, None, None, None, 2.0, 0.436, 0.0, 0.0))}
            try:
                return MyringHull(**numbers)
            except ValueError as error:
                raise VehicleFileError(f"{self.where}: {error}") from None
        self.string("hull", "file")
        summary = (coefficients or {}).get("hull")
        if summary is None:
            self.fail("hull", "coefficients", self.get("hull", "coefficients"),
                      "a mesh hull needs its coefficients file: run `uvwaves vehicle compute` "
                      "on this vehicle file")
        return TabulatedHull.from_mapping(summary)

    def bem_added_mass(self, coefficients, rho):
        table = (coefficients or {}).get("added_mass")
        if table is None:
            self.fail("hull", "coefficients", self.get("hull", "coefficients"),
                      "added_mass.method = \"bem\" needs the hull-coefficients file: run "
                      "`uvwaves vehicle compute` on this vehicle file")
        matrix = np.array(table["matrix"], dtype=float)
        # BEM added mass is proportional to the density it was computed at
        return matrix * (rho / float(table["rho"]))

    def surface_radiation(self, coefficients, added_mass, g):
        """The hull-coefficients file's near-surface table (``uvwaves vehicle
        surface``), dimensionless, carried to the deep ``added_mass`` (at the
        vehicle's density) and gravity; None where the file has none."""
        table = (coefficients or {}).get("surface_radiation")
        if table is None:
            return None
        return scaled_table(table["depths"], table["added_mass"], table["damping"],
                            float(table["half_height"]), np.diag(added_mass), g)
