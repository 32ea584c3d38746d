"""Hydrostatics of the wetted hull: how much of it is under the free surface,
and where the centre of that volume lies (docs/theory.rst §16).

A hull that reaches the surface displaces only its wetted part, and its
buoyancy acts at that part's centroid. For the paper's ellipsoid under a
plane surface both are exact: the affine map ``u -> R diag(a, b, c) u``
from the unit ball onto the hull takes the plane to a plane and the wetted
part to a spherical cap, whose volume and centroid are closed forms, and it
takes centroids to centroids (volumes scale by ``abc``).

The plane is the one tangent to the free surface at the CB's horizontal
position (the point model of the wave forcing takes the flow there too):
``z = -eta - (d eta/dx) (x - x_B) - (d eta/dy) (y - y_B)``, NED with ``z``
down, ``eta`` positive up.
"""

import math

import numpy as np

__all__ = ["cap_fraction", "cap_centroid", "wetted_ellipsoid"]


def cap_fraction(height):
    """The fraction of the unit ball's volume in a cap of ``height``
    ``H`` in [0, 2], measured from its pole: ``H^2 (3 - H) / 4``."""
    return height * height * (3.0 - height) / 4.0


def cap_centroid(height):
    """The distance from the unit ball's centre to the centroid of a cap of
    ``height`` ``H`` in (0, 2], towards its pole: ``3 (2 - H)^2 / (4 (3 - H))``
    (1 for a vanishing cap, 0 for the whole ball)."""
    return 3.0 * (2.0 - height) ** 2 / (4.0 * (3.0 - height))


def wetted_ellipsoid(semi_axes, rotation, depth, slope=(0.0, 0.0)):
    """The wetted part of an ellipsoidal hull under a plane surface.

    Parameters
    ----------
    semi_axes : array_like, shape (3,)
        ``(a, b, c)`` [m], along the body axes, centred on the CB.
    rotation : ndarray, shape (3, 3)
        Body-to-inertial (NED) rotation ``R``.
    depth : float
        Depth of the CB below the surface plane [m] (``z_B + eta``; negative
        above it).
    slope : tuple of 2 floats
        The plane's slope ``(d eta/dx, d eta/dy)`` [-].

    Returns
    -------
    fraction : float
        Wetted volume over the hull's volume, in [0, 1].
    centroid : ndarray, shape (3,)
        Centre of the wetted volume relative to the CB, body axes [m]; zero
        when all or none of the hull is wet.
    """
    semi_axes = np.asarray(semi_axes, dtype=float)
    # The wet side is n . (X - X_B) > -depth with n = (eta_x, eta_y, 1), which
    # the map makes m . u > -depth with m = diag(abc) R^T n in the unit ball.
    down = np.array((slope[0], slope[1], 1.0))
    towards_water = semi_axes * (rotation.T @ down)
    reach = math.sqrt(float(towards_water @ towards_water))
    height = 1.0 + depth / reach   # of the wet cap, from its pole in the water
    if height >= 2.0:
        return 1.0, np.zeros(3)
    if height <= 0.0:
        return 0.0, np.zeros(3)
    return cap_fraction(height), semi_axes * towards_water * (cap_centroid(height) / reach)
