"""Hydrostatics of the wetted hull: how much of it is under the free surface,
and where the centre of that volume lies (docs/theory.rst §16).

A hull that reaches the surface displaces only its wetted part, and its
buoyancy acts at that part's centroid. For the paper's ellipsoid under a
plane surface both are exact: the affine map ``u -> R diag(a, b, c) u``
from the unit ball onto the hull takes the plane to a plane and the wetted
part to a spherical cap, whose volume and centroid are closed forms, and it
takes centroids to centroids (volumes scale by ``abc``).

Any other hull is known to the plant by discs normal to ``b1``
(``Hull.clearance_discs``), each standing for its share of the volume
(:func:`disc_shares`): a plane cuts a disc in a chord, and the wet part of
the disc is a circular segment, whose area and first moment are closed
forms. Summed over the discs this is the trapezoidal rule of the hull's
wetted volume along its axis.

The strip model's sections (``VehicleModel.strip_sections``) are slabs of
elliptic cross-section, each under the plane tangent to the surface over
its own centroid (:func:`wetted_sections`): the ellipse's segment, by the
same closed forms after its map to the unit disc.

The plane is the one tangent to the free surface at the CB's horizontal
position (the point model of the wave forcing takes the flow there too):
``z = -eta - (d eta/dx) (x - x_B) - (d eta/dy) (y - y_B)``, NED with ``z``
down, ``eta`` positive up.
"""

import math

import numpy as np

__all__ = ["cap_fraction", "cap_centroid", "wetted_ellipsoid", "segment_fraction",
           "segment_moment", "disc_shares", "wetted_discs", "section_shapes", "wetted_sections",
           "reach_along"]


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


def segment_fraction(u):
    """The fraction of the unit disc's area on the far side of a chord at
    signed distance ``-u`` from its centre (``u`` in [-1, 1]: -1 none, 0 half,
    1 all): ``(acos(-u) + u sqrt(1 - u^2)) / pi``."""
    u = np.clip(u, -1.0, 1.0)
    return (np.arccos(-u) + u * np.sqrt(1.0 - u * u)) / math.pi


def segment_moment(u):
    """The first moment, over the unit disc's area ``pi``, of that segment
    about the disc's centre, towards the segment: ``2/3 (1 - u^2)^(3/2) / pi``
    (its centroid lies that over :func:`segment_fraction` from the centre)."""
    u = np.clip(u, -1.0, 1.0)
    return 2.0 / 3.0 * (1.0 - u * u) ** 1.5 / math.pi


def _segments(depth, reach):
    """The wet fraction and first moment (:func:`segment_fraction`,
    :func:`segment_moment`) of discs whose centres lie ``depth`` under the
    plane and whose points reach ``reach`` either side of that (0: a disc
    edge-on, all wet or all dry)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(reach > 0.0, depth / reach, np.where(depth >= 0.0, 1.0, -1.0))
    return segment_fraction(u), segment_moment(u)


def disc_shares(discs):
    """Each disc's share of the hull's volume: ``r^2`` times its half-spacing
    to its neighbours along the axis (the trapezoidal rule; the discs in
    order along ``b1``), normalized to sum to 1.

    Parameters
    ----------
    discs : array_like, shape (n, 4)
        Centre x, y, z and radius of each disc [m].
    """
    discs = np.asarray(discs, dtype=float)
    x = discs[:, 0]
    if len(x) == 1:
        return np.ones(1)
    gaps = np.abs(np.diff(x))
    spacing = 0.5 * (np.concatenate((gaps, [0.0])) + np.concatenate(([0.0], gaps)))
    weights = discs[:, 3] ** 2 * spacing
    return weights / weights.sum()


def reach_along(semi_axes, discs, direction):
    """How far the hull reaches from its CB along a body-axes ``direction``
    (not necessarily unit): ``max(direction . b)`` over the hull, which is
    ``|diag(a, b, c) direction|`` for the ellipsoid (``discs`` None) and
    ``max(direction . c_i + r_i |direction_yz|)`` over the discs otherwise.

    Along ``R^T (eta_x, eta_y, 1)`` it is how far the hull's lowest point lies
    below the surface plane, measured down from the CB's depth below it; along
    ``R^T i3`` how far below the CB the hull's lowest point lies.
    """
    direction = np.asarray(direction, dtype=float)
    if discs is None:
        scaled = np.asarray(semi_axes, dtype=float) * direction
        return math.sqrt(float(scaled @ scaled))
    discs = np.asarray(discs, dtype=float)
    across = math.hypot(direction[1], direction[2])
    return float(np.max(discs[:, :3] @ direction + discs[:, 3] * across))


def wetted_discs(discs, shares, rotation, depth, slope=(0.0, 0.0)):
    """The wetted part of a hull of discs under a plane surface.

    Parameters
    ----------
    discs : array_like, shape (n, 4)
        Centre x, y, z [m] (body axes, from the CB) and radius [m] of each
        disc, normal to ``b1``.
    shares : array_like, shape (n,)
        Each disc's share of the volume (:func:`disc_shares`).
    rotation, depth, slope
        As for :func:`wetted_ellipsoid`.

    Returns
    -------
    fraction, centroid
        As for :func:`wetted_ellipsoid`: the shares' sum of each disc's wet
        segment fraction, and the centre of their first moments, the discs
        taken about their own centroid (which the rule puts within a
        fraction of a millimetre of the CB for the shipped hulls).
    """
    discs = np.asarray(discs, dtype=float)
    normal = rotation.T @ np.array((slope[0], slope[1], 1.0))   # depth gained per body metre
    centres, radii = discs[:, :3], discs[:, 3]
    centre_depth = depth + centres @ normal
    across = math.hypot(normal[1], normal[2])
    # a disc's points lie centre_depth + rho across cos(angle) below the plane
    wet, first = _segments(centre_depth, across * radii)
    if np.all(wet == 1.0):
        return 1.0, np.zeros(3)
    fraction = float(shares @ wet)
    if fraction == 0.0:
        return 0.0, np.zeros(3)
    towards_water = np.zeros(3) if across == 0.0 else np.array((0.0, normal[1], normal[2])) / across
    # about the discs' own centroid (the CB up to the rule's error), so that
    # the whole hull's centroid is the CB and the moment is continuous there
    centres = centres - shares @ centres
    moment = (shares @ (wet[:, None] * centres)
              + float(shares @ (radii * first)) * towards_water)
    return fraction, moment / fraction


def section_shapes(hull, n_sections):
    """The strip model's sections as slabs: each one's share of the volume and
    the mean half-width and half-height of its cross-section [m], from the
    sway and heave integrals of ``hull.sections`` (``pi q^2`` and ``pi p^2``
    over the section's length ``L / n``).

    Returns
    -------
    ndarray, shape (n, 3)
        ``(share, p, q)`` per section.
    """
    _, volume, sway, heave = hull.sections(n_sections)
    length = hull.length / n_sections
    return np.column_stack((volume / volume.sum(), np.sqrt(heave / (math.pi * length)),
                            np.sqrt(sway / (math.pi * length))))


def wetted_sections(x, shapes, rotation, depths, slopes):
    """The wetted part of a hull of strip sections, each under its own plane.

    Parameters
    ----------
    x : array_like, shape (n,)
        The sections' centroids on the body x axis, from the CB [m].
    shapes : array_like, shape (n, 3)
        :func:`section_shapes`.
    rotation : ndarray, shape (3, 3)
        Body-to-inertial rotation.
    depths : array_like, shape (n,)
        Each centroid's depth below its plane [m].
    slopes : array_like, shape (n, 2)
        Each plane's slopes.

    Returns
    -------
    fraction, centroid
        As for :func:`wetted_ellipsoid`, the sections taken about their own
        centroid.
    """
    x = np.asarray(x, dtype=float)
    share, half_width, half_height = np.asarray(shapes, dtype=float).T
    slopes = np.asarray(slopes, dtype=float)
    normals = np.column_stack((slopes, np.ones(len(x)))) @ rotation   # rows: R^T n_i
    reach = np.hypot(normals[:, 1] * half_width, normals[:, 2] * half_height)
    wet, first = _segments(np.asarray(depths, dtype=float), reach)
    if np.all(wet == 1.0):
        return 1.0, np.zeros(3)
    fraction = float(share @ wet)
    if fraction == 0.0:
        return 0.0, np.zeros(3)
    moment = np.zeros(3)
    moment[0] = share @ (wet * (x - share @ x))
    with np.errstate(divide="ignore", invalid="ignore"):
        lever = np.where(reach > 0.0, share * first / reach, 0.0)
    moment[1] = lever @ (half_width ** 2 * normals[:, 1])
    moment[2] = lever @ (half_height ** 2 * normals[:, 2])
    return fraction, moment / fraction
