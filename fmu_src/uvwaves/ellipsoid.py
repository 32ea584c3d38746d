"""Mass properties of a triaxial ellipsoid: volume, inertia, Lamb's added mass.

Body axes are fore, starboard, down with the origin at the centre of
buoyancy (the ellipsoid centre); the semi-axes ``a``, ``b``, ``c`` [m] lie
along ``b1``, ``b2``, ``b3`` (docs/theory.rst §4). The Table I vehicle has
``a = L/2 = 1.0``, ``b = B/2 = 0.135`` and ``c = D/2 = 0.15`` m.
"""

import math

import numpy as np

from .jit import jitable
from .validation import require_nonnegative, require_positive

__all__ = ["volume", "carlson_rd", "carlson_rd_unchecked", "lamb_coefficients", "added_mass", "uniform_inertia",
           "rigid_body_mass", "hat", "rotational_added_inertia", "surface_radiation"]


def hat(vector):
    """Skew-symmetric matrix with ``hat(a) @ b == cross(a, b)``."""
    x, y, z = vector
    return np.array(((0.0, -z, y), (z, 0.0, -x), (-y, x, 0.0)))


def _semi_axes(a, b, c):
    return (require_positive("a", a), require_positive("b", b),
            require_positive("c", c))


def volume(a, b, c):
    """Ellipsoid volume ``V = 4/3 pi a b c`` [m^3]."""
    a, b, c = _semi_axes(a, b, c)
    return 4.0 / 3.0 * math.pi * a * b * c


def carlson_rd(x, y, z):
    """Carlson's symmetric elliptic integral of the second kind,
    ``R_D(x, y, z) = 3/2 int_0^inf dt / ((t + z) sqrt((t + x)(t + y)(t + z)))``.

    For x, y >= 0 (not both 0) and z > 0, by Carlson's duplication algorithm
    (B. C. Carlson, "Numerical computation of real or complex elliptic
    integrals", Numer. Algorithms 10, 1995, sect. 2) to about 1e-16
    relative: the algorithm scipy.special.elliprd implements too (the tests
    hold the two together), written out so that a plant starts without
    importing scipy (a fifth of a second).
    """
    x, y = require_nonnegative("x", x), require_nonnegative("y", y)
    z = require_positive("z", z)
    if x + y == 0.0:
        raise ValueError("parameters 'x' = 0.0 and 'y' = 0.0 are not allowed: at most one may be 0")
    return carlson_rd_unchecked(x, y, z)


@jitable
def carlson_rd_unchecked(x, y, z):
    """:func:`carlson_rd` for checked arguments (the compiled kernel calls it)."""
    tolerance = 1e-17      # the truncated series is then below double rounding
    mean0 = (x + y + 3.0 * z) / 5.0
    reach = (tolerance / 4.0) ** (-1.0 / 6.0) * max(abs(mean0 - x), abs(mean0 - y),
                                                    abs(mean0 - z))
    x0, y0 = x, y
    mean, scale, tail = mean0, 1.0, 0.0      # scale = 4^-m after m duplications
    while scale * reach >= abs(mean):
        sx, sy, sz = math.sqrt(x), math.sqrt(y), math.sqrt(z)
        lam = sx * sy + sx * sz + sy * sz
        tail += scale / (sz * (z + lam))
        scale *= 0.25
        x, y, z, mean = (x + lam) / 4.0, (y + lam) / 4.0, (z + lam) / 4.0, (mean + lam) / 4.0
    dx = (mean0 - x0) * scale / mean
    dy = (mean0 - y0) * scale / mean
    dz = -(dx + dy) / 3.0
    e2 = dx * dy - 6.0 * dz * dz
    e3 = (3.0 * dx * dy - 8.0 * dz * dz) * dz
    e4 = 3.0 * (dx * dy - dz * dz) * dz * dz
    e5 = dx * dy * dz * dz * dz
    series = (1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0 - 3.0 * e4 / 22.0
              - 9.0 * e2 * e3 / 52.0 + 3.0 * e5 / 26.0)
    return scale * mean ** -1.5 * series + 3.0 * tail


def lamb_coefficients(a, b, c):
    """Lamb's integrals ``(alpha0, beta0, gamma0)`` of the ellipsoid [-].

    ``alpha0 = abc int_0^inf dl / ((a^2+l) Delta)`` with
    ``Delta = sqrt((a^2+l)(b^2+l)(c^2+l))``, evaluated as
    ``(2/3) abc R_D(b^2, c^2, a^2)`` (Carlson's symmetric integral);
    ``beta0`` and ``gamma0`` cyclically. They sum to 2.
    """
    a, b, c = _semi_axes(a, b, c)
    scale = 2.0 / 3.0 * a * b * c
    a2, b2, c2 = a * a, b * b, c * c
    return (scale * carlson_rd(b2, c2, a2),
            scale * carlson_rd(c2, a2, b2),
            scale * carlson_rd(a2, b2, c2))


@jitable
def rotational_added_inertia(displaced_mass, p2, q2, coef_p, coef_q):
    """Lamb's added inertia for rotation in the plane of semi-axes p, q.

    ``(rho V/5) (p^2-q^2)^2 (c_q - c_p) / (2(p^2-q^2) + (p^2+q^2)(c_p - c_q))``.
    For ``p = q`` the expression is 0/0 and its limit is zero (rotation
    about an axis of symmetry moves no fluid). The compiled kernel calls it
    too (``kernel.vehicle``).
    """
    difference = p2 - q2
    if abs(difference) <= 1e-12 * (p2 + q2):
        return 0.0
    # difference * difference, not ** 2: CPython takes libm's pow for that,
    # numba a product, which differ in the last bit now and then
    return (displaced_mass / 5.0 * (difference * difference) * (coef_q - coef_p)
            / (2.0 * difference + (p2 + q2) * (coef_p - coef_q)))


def added_mass(a, b, c, rho):
    """Added-mass matrix of an ellipsoid about its centre (Lamb §114-115).

    Parameters
    ----------
    a, b, c : float
        Semi-axes along ``b1``, ``b2``, ``b3`` [m], > 0.
    rho : float
        Fluid density ``rho`` [kg/m^3], > 0.

    Returns
    -------
    ndarray, shape (6, 6)
        ``M_f = diag(m11, m22, m33, m44, m55, m66)``: translational terms in
        kg, rotational terms in kg m^2. For example
        ``m11 = alpha0 / (2 - alpha0) rho V``.
    """
    a, b, c = _semi_axes(a, b, c)
    rho = require_positive("rho", rho)
    displaced_mass = rho * volume(a, b, c)
    alpha0, beta0, gamma0 = lamb_coefficients(a, b, c)
    a2, b2, c2 = a * a, b * b, c * c
    diagonal = (
        alpha0 / (2.0 - alpha0) * displaced_mass,
        beta0 / (2.0 - beta0) * displaced_mass,
        gamma0 / (2.0 - gamma0) * displaced_mass,
        rotational_added_inertia(displaced_mass, b2, c2, beta0, gamma0),
        rotational_added_inertia(displaced_mass, c2, a2, gamma0, alpha0),
        rotational_added_inertia(displaced_mass, a2, b2, alpha0, beta0),
    )
    return np.diag(diagonal)


def surface_radiation(a, b, c, rho, g):
    """The ellipsoid's added mass and radiation damping near the free surface
    (:class:`~uvwaves.radiation.SurfaceRadiation`): the paper's ellipsoid's
    BEM table (:mod:`uvwaves.ellipsoid_surface_table`) carried to these
    semi-axes [m], density [kg/m^3] and gravity [m/s^2] by
    :func:`~uvwaves.radiation.scaled_table` on the half height ``c`` and
    Lamb's deep added mass (docs/theory.rst §17)."""
    from . import ellipsoid_surface_table as table
    from .radiation import scaled_table
    deep = np.diag(added_mass(a, b, c, rho))
    return scaled_table(table.DEPTHS, table.ADDED_MASS, table.DAMPING, c, deep, g)


def uniform_inertia(mass, a, b, c):
    """Inertia of a uniform solid ellipsoid about its centre [kg m^2].

    ``diag(m(b^2+c^2)/5, m(a^2+c^2)/5, m(a^2+b^2)/5)``.
    """
    mass = require_positive("mass", mass)
    a, b, c = _semi_axes(a, b, c)
    return np.diag((mass * (b * b + c * c) / 5.0, mass * (a * a + c * c) / 5.0,
                    mass * (a * a + b * b) / 5.0))


def rigid_body_mass(mass, inertia_cb, center_of_mass):
    """Generalised rigid-body mass ``M_b`` about the body origin (the CB).

    Parameters
    ----------
    mass : float
        Vehicle mass ``m`` [kg].
    inertia_cb : array_like, shape (3, 3)
        Inertia tensor about the CB [kg m^2].
    center_of_mass : array_like, shape (3,)
        ``r_cm``, the CM in body axes relative to the CB [m].

    Returns
    -------
    ndarray, shape (6, 6)
        ``[[m I, -m hat(r_cm)], [m hat(r_cm), J_CB]]``, so that
        ``M_b @ (v; omega)`` is the linear and angular momentum about the CB.
    """
    mass = require_nonnegative("mass", mass)
    cm_hat = hat(np.asarray(center_of_mass, dtype=float))
    matrix = np.zeros((6, 6))
    matrix[:3, :3] = mass * np.eye(3)
    matrix[:3, 3:] = -mass * cm_hat
    matrix[3:, :3] = mass * cm_hat
    matrix[3:, 3:] = np.asarray(inertia_cb, dtype=float)
    return matrix
