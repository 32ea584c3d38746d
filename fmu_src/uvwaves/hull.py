"""Hull shapes: volume, centre of buoyancy, mass estimates, clearance and panels.

Body axes are fore, starboard, down (SNAME) with the origin at the centre of
buoyancy (CB), the centroid of the displaced volume. Each shape gives what
eq. (3) and the plant need of a hull besides its added mass:

* ``volume`` [m^3] and ``length`` [m];
* ``frontal_area`` and ``planform_area`` [m^2] (the projected areas along
  ``b1`` and ``b3``, for the lift/drag coefficients);
* ``uniform_inertia(mass)``: the inertia of a uniform solid of that shape
  about the CB [kg m^2], the documented estimate when a vehicle file gives
  none;
* ``clearance_discs()``: discs normal to ``b1`` (centre, radius) whose union
  contains the hull's cross-sections at stations along it, from which the
  plant finds the hull's highest point (``None`` for the ellipsoid, whose
  highest point is found exactly);
* ``panels(n_axial, n_around)``: a quadrilateral surface mesh of the
  starboard half (y >= 0), for the boundary-element solver;
* ``sections(n)``: the hull cut into ``n`` equal lengths along ``b1``, each
  with its volume centroid ``x`` [m], volume [m^3] and the integrals over
  it of the cross-section's 2-D added mass per density for sway and heave
  [m^3] (an ellipse of half-width p and half-height q: ``pi q^2`` across,
  ``pi p^2`` up and down), for the strip model of the wave forcing.

:class:`EllipsoidHull` is the paper's; :class:`MyringHull` the nose - parallel
middle body - tail profile of Myring (1976) that REMUS uses (Prestero 2001);
:class:`MeshHull` wraps the vertices and faces of any closed surface mesh;
:class:`TabulatedHull` holds what a mesh hull gave (``MeshHull.summary``), so
that nothing downstream needs the mesh.
"""

import math

import numpy as np

from .ellipsoid import uniform_inertia as ellipsoid_inertia
from .validation import require_integer, require_nonnegative, require_positive

__all__ = ["EllipsoidHull", "MyringHull", "MeshHull", "TabulatedHull", "CLEARANCE_DISCS",
           "NO_SECTIONS", "MAX_SECTIONS"]

#: Number of clearance discs an axisymmetric or mesh hull is cut into.
CLEARANCE_DISCS = 48
#: Most sections the strip model takes.
MAX_SECTIONS = 64
#: Why a mesh hull takes no strip model (also the plant FMU's message: kernel.abi).
NO_SECTIONS = ("parameter 'wave_forcing' = 'strip' is not allowed for a mesh hull: the strip "
               "model needs the hull's cross-sections (an ellipsoid or a Myring profile)")

# Gauss-Legendre nodes for the integrals over the profile (exact for the
# polynomial parts, converged to rounding for the nose)
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(64)


class EllipsoidHull:
    """A triaxial ellipsoid with semi-axes ``a``, ``b``, ``c`` [m] along ``b1, b2, b3``."""

    shape = "ellipsoid"

    def __init__(self, a, b, c):
        self.a, self.b, self.c = (require_positive("hull.semi_axes[0]", a),
                                  require_positive("hull.semi_axes[1]", b),
                                  require_positive("hull.semi_axes[2]", c))

    @property
    def semi_axes(self):
        return self.a, self.b, self.c

    @property
    def volume(self):
        return 4.0 / 3.0 * math.pi * self.a * self.b * self.c

    @property
    def length(self):
        return 2.0 * self.a

    @property
    def frontal_area(self):
        return math.pi * self.b * self.c

    @property
    def planform_area(self):
        return math.pi * self.a * self.b

    def uniform_inertia(self, mass):
        return ellipsoid_inertia(mass, self.a, self.b, self.c)

    def clearance_discs(self):
        return None

    def sections(self, n):
        # cross-section at x: an ellipse of semi-axes b r, c r with r^2 = 1 - x^2/a^2
        profile = lambda x: np.sqrt(np.clip(1.0 - (x / self.a) ** 2, 0.0, None))  # noqa: E731
        return _sections(-self.a, self.a, n, lambda x: (
            math.pi * self.b * self.c * profile(x) ** 2, math.pi * (self.c * profile(x)) ** 2,
            math.pi * (self.b * profile(x)) ** 2))

    def panels(self, n_axial, n_around):
        stations = _cosine_stations(self.a, -self.a, n_axial)   # nose first
        radius = np.sqrt(np.clip(1.0 - (stations / self.a) ** 2, 0.0, None))
        return _revolve(stations, radius, n_around, scale=(self.b, self.c))

    def wetted_panels(self, n_axial, n_around, depth):
        """The starboard half of the level hull's wetted surface with its CB
        ``depth`` [m] under the calm surface (the plane z = -depth in body
        axes), the waterline a line of the mesh: each station's ring runs
        from the waterline down to the keel, and the stations cluster at
        the nose, the tail and the waterline's two ends, where the waterplane
        narrows (the whole hull's :meth:`panels` where it is all under or
        all above). Clipping the whole hull's panels at the surface instead
        cuts them along chords that miss the waterline's ends: on 60 x 24
        panels at the floating depth of the paper's hull the waterplane's
        area comes out 1.5 % small, against 0.25 % here
        (``tests/test_radiation.py``)."""
        depth = float(depth)
        if not -self.c < depth < self.c:
            return self.panels(n_axial, n_around)
        n = require_integer("n_axial", n_axial, 6)
        end = self.a * math.sqrt(1.0 - (depth / self.c) ** 2)   # the waterline's ends
        if depth >= 0.0:    # wetted from nose to tail, the waterline on the middle part
            outer = min(max(2, round(n * (self.a - end) / (2.0 * self.a))), (n - 2) // 2)
            stations = np.concatenate((_cosine_stations(self.a, end, outer),
                                       _cosine_stations(end, -end, n - 2 * outer)[1:],
                                       _cosine_stations(-end, -self.a, outer)[1:]))
        else:               # a cap under the surface, between the waterline's ends
            stations = _cosine_stations(end, -end, n)
        radius = np.sqrt(np.clip(1.0 - (stations / self.a) ** 2, 0.0, None))
        # a ring's angle runs from its top (0) to the keel (pi), wetted where
        # -c r cos(angle) >= -depth: from arccos(depth / (c r)) on
        half_height = self.c * radius
        ratio = np.divide(depth, half_height, out=np.ones_like(half_height),
                          where=half_height > abs(depth))
        if depth < 0.0:
            ratio[half_height <= abs(depth)] = -1.0     # the waterline's ends: the keel
        tops = np.arccos(np.clip(ratio, -1.0, 1.0))
        return _revolve(stations, radius, n_around, scale=(self.b, self.c), tops=tops)


class MyringHull:
    """Myring's hull profile: a nose, a parallel middle body and a tail.

    With ``xi`` measured aft from the tip of the untruncated nose, the radius
    is ``d/2 (1 - ((xi - a)/a)^2)^(1/n)`` on the nose (``0 <= xi <= a``),
    ``d/2`` on the middle body (``a <= xi <= a + b``) and
    ``d/2 - (3d/(2c^2) - tan(theta)/c) s^2 + (d/c^3 - tan(theta)/c^2) s^3``
    on the tail (``s = xi - a - b``, ``0 <= s <= c``), which closes with the
    half-angle ``theta``. The hull spans ``nose_offset <= xi <= a + b + c -
    tail_offset``: REMUS's blunt nose and tail are the profile cut flat there.

    Parameters
    ----------
    nose_length, mid_length, tail_length : float
        ``a``, ``b``, ``c`` [m].
    diameter : float
        Largest diameter ``d`` [m].
    nose_exponent : float
        ``n`` [-] (2: an elliptic nose).
    tail_angle : float
        ``theta`` [rad], the tail's half-angle at its (untruncated) tip.
    nose_offset, tail_offset : float
        Lengths cut off the profile's tips [m].
    """

    shape = "myring"

    def __init__(self, nose_length, mid_length, tail_length, diameter, nose_exponent=2.0,
                 tail_angle=0.436, nose_offset=0.0, tail_offset=0.0):
        self.nose_length = require_positive("hull.nose_length", nose_length)
        self.mid_length = require_nonnegative("hull.mid_length", mid_length)
        self.tail_length = require_positive("hull.tail_length", tail_length)
        self.diameter = require_positive("hull.diameter", diameter)
        self.nose_exponent = require_positive("hull.nose_exponent", nose_exponent)
        self.tail_angle = require_nonnegative("hull.tail_angle", tail_angle)
        self.nose_offset = require_nonnegative("hull.nose_offset", nose_offset)
        self.tail_offset = require_nonnegative("hull.tail_offset", tail_offset)
        if self.nose_offset >= self.nose_length:
            raise ValueError(f"parameter 'hull.nose_offset' = {nose_offset!r} is not allowed: "
                             f"must be < hull.nose_length = {self.nose_length!r}")
        if self.tail_offset >= self.tail_length:
            raise ValueError(f"parameter 'hull.tail_offset' = {tail_offset!r} is not allowed: "
                             f"must be < hull.tail_length = {self.tail_length!r}")
        if np.any(self._profile(self._quadrature_points()[0]) < 0.0):
            raise ValueError(f"parameter 'hull.tail_angle' = {tail_angle!r} is not allowed: the "
                             "tail profile crosses the axis (a smaller angle or a longer tail)")
        self._xi_cb = self._moment(1) / self._moment(0)

    def _profile(self, xi):
        a, b, c, d = self.nose_length, self.mid_length, self.tail_length, self.diameter
        xi = np.asarray(xi, dtype=float)
        nose = 0.5 * d * np.clip(1.0 - ((xi - a) / a) ** 2, 0.0, None) ** (1.0 / self.nose_exponent)
        s = xi - a - b
        tan = math.tan(self.tail_angle)
        tail = 0.5 * d - (1.5 * d / c**2 - tan / c) * s**2 + (d / c**3 - tan / c**2) * s**3
        return np.where(xi < a, nose, np.where(xi <= a + b, 0.5 * d, tail))

    def radius(self, x):
        """Hull radius [m] at body ``x`` (forward of the CB positive); 0 outside."""
        xi = self._xi_cb - np.asarray(x, dtype=float)
        inside = (xi >= self.nose_offset) & (xi <= self._xi_end)
        return np.where(inside, self._profile(np.clip(xi, self.nose_offset, self._xi_end)), 0.0)

    @property
    def _xi_end(self):
        return self.nose_length + self.mid_length + self.tail_length - self.tail_offset

    def _quadrature_points(self):
        # each piece of the profile on its own, so that the rule sees smooth integrands
        a, b = self.nose_length, self.mid_length
        pieces = [(self.nose_offset, a), (a, a + b), (a + b, self._xi_end)]
        points, weights = [], []
        for low, high in pieces:
            if high > low:
                points.append(0.5 * (high - low) * _NODES + 0.5 * (high + low))
                weights.append(0.5 * (high - low) * _WEIGHTS)
        return np.concatenate(points), np.concatenate(weights)

    def _moment(self, power, radius_power=2, origin=0.0):
        xi, weights = self._quadrature_points()
        return float(np.sum(weights * self._profile(xi) ** radius_power * (xi - origin) ** power))

    @property
    def volume(self):
        return math.pi * self._moment(0)

    @property
    def length(self):
        return self._xi_end - self.nose_offset

    @property
    def frontal_area(self):
        return 0.25 * math.pi * self.diameter**2

    @property
    def planform_area(self):
        return 2.0 * self._moment(0, radius_power=1)

    def uniform_inertia(self, mass):
        density = require_positive("mass", mass) / self.volume
        axial = 0.5 * math.pi * density * self._moment(0, radius_power=4)
        transverse = math.pi * density * (0.25 * self._moment(0, radius_power=4)
                                          + self._moment(2, origin=self._xi_cb))
        return np.diag((axial, transverse, transverse))

    def sections(self, n):
        def areas(x):
            circle = math.pi * self.radius(x) ** 2
            return circle, circle, circle
        return _sections(self._xi_cb - self._xi_end, self._xi_cb - self.nose_offset, n, areas)

    def clearance_discs(self):
        # exact radii at cosine-spaced stations, ends included; between two
        # stations a convex profile lies within the chord's sagitta (< 1 mm
        # for REMUS at 48 stations)
        xi = _cosine_stations(self.nose_offset, self._xi_end, CLEARANCE_DISCS - 1)
        discs = np.zeros((CLEARANCE_DISCS, 4))
        discs[:, 0] = self._xi_cb - xi
        discs[:, 3] = self._profile(xi)
        return discs

    def panels(self, n_axial, n_around):
        xi = _cosine_stations(self.nose_offset, self._xi_end, n_axial)
        return _revolve(self._xi_cb - xi, self._profile(xi), n_around)


class MeshHull:
    """A closed surface mesh of the hull in body axes (any origin).

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex coordinates [m], x fore, y starboard, z down.
    faces : array_like, shape (m, 3) or (m, 4)
        Vertex indices of each triangle or quadrilateral, ordered
        anticlockwise seen from outside (outward normals); a quadrilateral
        repeating a vertex is a triangle.

    The vertices are moved so that the origin is the mesh's centroid (the
    CB); ``offset`` is the CB in the mesh's own coordinates.
    """

    shape = "mesh"

    def __init__(self, vertices, faces):
        vertices = np.array(vertices, dtype=float)
        faces = np.array(faces, dtype=np.int64)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or not np.all(np.isfinite(vertices)):
            raise ValueError(f"parameter 'hull.vertices' of shape {vertices.shape} is not "
                             "allowed: must be n x 3 finite coordinates")
        if faces.ndim != 2 or faces.shape[1] not in (3, 4) or faces.min() < 0 \
                or faces.max() >= len(vertices):
            raise ValueError(f"parameter 'hull.faces' of shape {faces.shape} is not allowed: "
                             "must be m x 3 or m x 4 indices of vertices")
        self.faces = faces
        tetrahedra = self._tetrahedra(vertices)
        volumes = np.einsum("ij,ij->i", tetrahedra[:, 0], np.cross(tetrahedra[:, 1],
                                                                    tetrahedra[:, 2])) / 6.0
        total = float(volumes.sum())
        if not total > 0.0:
            raise ValueError(f"the mesh encloses a volume of {total!r} m^3: it must be closed "
                             "with outward normals (faces anticlockwise seen from outside)")
        self.offset = (volumes @ tetrahedra.sum(axis=1)) / (4.0 * total)
        self.vertices = vertices - self.offset
        self._volume = total

    def _tetrahedra(self, vertices):
        # each face fanned into triangles, each triangle a tetrahedron with the origin
        corners = [self.faces[:, [0, 1, 2]]]
        if self.faces.shape[1] == 4:
            corners.append(self.faces[:, [0, 2, 3]])
        triangles = np.concatenate(corners)
        triangles = triangles[(triangles[:, 0] != triangles[:, 1])
                              & (triangles[:, 1] != triangles[:, 2])
                              & (triangles[:, 0] != triangles[:, 2])]
        return vertices[triangles]

    @property
    def volume(self):
        return self._volume

    @property
    def length(self):
        return float(np.ptp(self.vertices[:, 0]))

    @property
    def frontal_area(self):
        return _projected_area(self.vertices[self.faces], axis=0)

    @property
    def planform_area(self):
        return _projected_area(self.vertices[self.faces], axis=2)

    def uniform_inertia(self, mass):
        # second moments of the signed tetrahedra (origin, a, b, c):
        # int x x^T dV = V/20 (a a^T + b b^T + c c^T + s s^T), s = a + b + c
        tetrahedra = self._tetrahedra(self.vertices)
        volumes = np.einsum("ij,ij->i", tetrahedra[:, 0], np.cross(tetrahedra[:, 1],
                                                                    tetrahedra[:, 2])) / 6.0
        sums = tetrahedra.sum(axis=1)
        second = (np.einsum("t,tki,tkj->ij", volumes, tetrahedra, tetrahedra)
                  + np.einsum("t,ti,tj->ij", volumes, sums, sums)) / 20.0
        density = require_positive("mass", mass) / self._volume
        return density * (np.trace(second) * np.eye(3) - second)

    def clearance_discs(self):
        # each disc as wide as the widest vertex of its slice: the discs hold
        # the hull (for a mesh fine against the slice width)
        x = self.vertices[:, 0]
        edges = np.linspace(x.min(), x.max(), CLEARANCE_DISCS + 1)
        slices = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, CLEARANCE_DISCS - 1)
        radial = np.hypot(self.vertices[:, 1], self.vertices[:, 2])
        discs = np.zeros((CLEARANCE_DISCS, 4))
        discs[:, 0] = 0.5 * (edges[:-1] + edges[1:])
        np.maximum.at(discs[:, 3], slices, radial)
        # a slice wider than its disc's station: the disc holds the slice's x extent too
        discs[:, 3] += 0.5 * (edges[1] - edges[0])
        return discs

    def summary(self):
        """What the plant needs of this hull, for :meth:`TabulatedHull.from_mapping`."""
        return {"volume": self.volume, "length": self.length,
                "frontal_area": self.frontal_area, "planform_area": self.planform_area,
                "inertia_per_mass": self.uniform_inertia(1.0).tolist(),
                "center_of_buoyancy": self.offset.tolist(),
                "clearance_discs": self.clearance_discs().tolist()}


class TabulatedHull:
    """A hull known by its tabulated properties (a mesh hull's ``summary``)."""

    shape = "mesh"

    def __init__(self, volume, length, frontal_area, planform_area, inertia_per_mass,
                 clearance_discs):
        self.volume = require_positive("hull.volume", volume)
        self.length = require_positive("hull.length", length)
        self.frontal_area = require_positive("hull.frontal_area", frontal_area)
        self.planform_area = require_positive("hull.planform_area", planform_area)
        self._inertia_per_mass = np.array(inertia_per_mass, dtype=float).reshape(3, 3)
        self._discs = np.array(clearance_discs, dtype=float).reshape(-1, 4)

    @classmethod
    def from_mapping(cls, table):
        keys = ("volume", "length", "frontal_area", "planform_area", "inertia_per_mass",
                "clearance_discs")
        return cls(**{key: table[key] for key in keys})

    def uniform_inertia(self, mass):
        return require_positive("mass", mass) * self._inertia_per_mass

    def clearance_discs(self):
        return self._discs.copy()

    def sections(self, n):
        raise ValueError(NO_SECTIONS)


def _sections(start, end, n, areas):
    """``n`` equal lengths of [start, end] along the axis: centroid x, volume
    and the sway and heave 2-D added-mass integrals of ``areas(x)`` = (cross-section
    area, sway, heave) [m^2], each by 16-point Gauss-Legendre (arrays of n)."""
    n = require_integer("n_sections", n, 1)
    nodes, weights = np.polynomial.legendre.leggauss(16)
    edges = np.linspace(start, end, n + 1)
    half = 0.5 * np.diff(edges)
    x = (0.5 * (edges[:-1] + edges[1:]))[:, None] + half[:, None] * nodes[None, :]
    w = half[:, None] * weights[None, :]
    area, sway, heave = (np.asarray(values) for values in areas(x))
    volume = np.sum(w * area, axis=1)
    centroid = np.sum(w * area * x, axis=1) / volume
    return centroid, volume, np.sum(w * sway, axis=1), np.sum(w * heave, axis=1)


def _cosine_stations(start, end, n_intervals):
    """``n_intervals + 1`` stations from ``start`` to ``end``, clustered at both ends."""
    n = require_integer("n_axial", n_intervals, 2)
    return start + (end - start) * 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, n + 1)))


def _revolve(x, radius, n_around, scale=(1.0, 1.0), tops=None):
    """The starboard half (y >= 0) of the surface of revolution of ``radius``
    at stations ``x``, in ``n_around`` angular steps from the top (angle 0)
    to the keel (pi), with flat end caps where the radius does not close; or
    from each station's angle ``tops`` on, open there (a wetted surface, its
    rings ending at the waterline); y and z scaled by ``scale``."""
    n_around = require_integer("n_around", n_around, 2)
    vertices = []
    for xs, r, top in zip(x, radius, np.zeros(len(x)) if tops is None else tops):
        angle = np.linspace(top, math.pi, n_around + 1)
        vertices.extend(zip(np.full(n_around + 1, xs), r * (np.sin(angle) * scale[0]),
                            r * (-np.cos(angle) * scale[1])))
    width = n_around + 1
    faces = [(i * width + j, (i + 1) * width + j, (i + 1) * width + j + 1, i * width + j + 1)
             for i in range(len(x) - 1) for j in range(n_around)]
    for end, station in ((0, 0), (1, len(x) - 1)):
        if radius[station] > 0.0 and tops is None:   # a flat cap, fanned from a centre vertex
            centre = len(vertices)
            vertices.append((x[station], 0.0, 0.0))
            ring = [station * width + j for j in range(width)]
            for j in range(n_around):
                pair = (ring[j], ring[j + 1]) if end == 0 else (ring[j + 1], ring[j])
                faces.append((centre, pair[0], pair[1], centre))
    return np.array(vertices), np.array(faces, dtype=np.int64)


def _projected_area(face_vertices, axis):
    # half the summed |projected area| of a closed surface's faces
    others = [i for i in range(3) if i != axis]
    points = face_vertices[..., others]
    shifted = np.roll(points, -1, axis=1)
    area = 0.5 * np.abs(np.sum(points[..., 0] * shifted[..., 1]
                               - shifted[..., 0] * points[..., 1], axis=1))
    return float(0.5 * area.sum())
