"""The wetted hull in the kernel: :mod:`uvwaves.hydrostatics`
(docs/theory.rst §16) in scalar form over the packed constants (``abi.MODEL``)."""

import math

from . import compiled, compiled_inline
from .abi import MODEL
from .seaway import surface

__all__ = ["surely_submerged", "hull_wetted", "wetted_under", "wetted_ellipsoid", "wetted_discs",
           "wetted_sections", "reach_along"]

_SEMI_AXES, _SLOPE, _CREST, _HULL_REACH = (MODEL.semi_axes, MODEL.slope, MODEL.crest,
                                           MODEL.hull_reach)
_N_DISCS, _DISCS, _DISC_SHARES = MODEL.n_discs, MODEL.discs, MODEL.disc_shares
_N_SECTIONS, _SECTIONS, _SHAPES = MODEL.n_sections, MODEL.sections, MODEL.section_shapes


@compiled
def surely_submerged(z, model):
    """Whether a hull whose CB is at depth ``z`` is under water whatever the
    waves do (VehicleModel.wetted's test): deeper than the highest crest and
    the hull's reach along the steepest slope."""
    return z - model[_CREST] > model[_HULL_REACH] * math.sqrt(1.0 + model[_SLOPE] * model[_SLOPE])


@compiled
def wetted_ellipsoid(model, rot, depth, slope_x, slope_y):
    """The ellipsoid's wetted volume fraction and its centroid (body axes, from
    the CB [m]) under the plane of slopes ``slope_x, slope_y`` [-] with the CB
    ``depth`` below it [m]; ``rot`` the rotation, row-major."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    a, b, c = model[_SEMI_AXES], model[_SEMI_AXES + 1], model[_SEMI_AXES + 2]
    # m = diag(abc) R^T (slope_x, slope_y, 1)
    m0 = a * (r00 * slope_x + r10 * slope_y + r20)
    m1 = b * (r01 * slope_x + r11 * slope_y + r21)
    m2 = c * (r02 * slope_x + r12 * slope_y + r22)
    reach = math.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
    height = 1.0 + depth / reach
    if height >= 2.0:
        return 1.0, 0.0, 0.0, 0.0
    if height <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    fraction = height * height * (3.0 - height) / 4.0
    offset = 3.0 * (2.0 - height) ** 2 / (4.0 * (3.0 - height)) / reach
    return fraction, a * m0 * offset, b * m1 * offset, c * m2 * offset


@compiled_inline
def _segment(depth, reach):
    """A disc's wet fraction and first moment over pi, in its radius, towards
    the water (uvwaves.hydrostatics.segment_fraction, segment_moment), its
    centre ``depth`` under the plane and its points ``reach`` either side."""
    if depth >= reach:
        return 1.0, 0.0
    if depth <= -reach:
        return 0.0, 0.0
    u = depth / reach
    root = math.sqrt(1.0 - u * u)
    return (math.acos(-u) + u * root) / math.pi, 2.0 / 3.0 * root * root * root / math.pi


@compiled
def hull_wetted(s, rot, t, model, waves):
    """VehicleModel.wetted at the state ``s`` (its rotation ``rot``): 1 and no
    centroid where the hull is surely submerged; the strip sections' under
    their own planes with the strip model; the hull's under the plane over
    the CB otherwise."""
    if surely_submerged(s[2], model):
        return 1.0, 0.0, 0.0, 0.0
    if model[_N_SECTIONS] > 0.0:
        return wetted_sections(s, rot, t, model, waves)
    eta, slope_x, slope_y = surface(s[0], s[1], t, waves)
    return wetted_under(s, rot, t, model, waves, eta, slope_x, slope_y)


@compiled
def wetted_under(s, rot, t, model, waves, eta, slope_x, slope_y):
    """:func:`hull_wetted` given the surface over the CB (its elevation and
    slopes), which the strip sections leave for their own."""
    if model[_N_SECTIONS] > 0.0:
        return wetted_sections(s, rot, t, model, waves)
    if model[_N_DISCS] == 0.0:
        return wetted_ellipsoid(model, rot, s[2] + eta, slope_x, slope_y)
    return wetted_discs(model, rot, s[2] + eta, slope_x, slope_y)


@compiled
def wetted_sections(s, rot, t, model, waves):
    """:func:`uvwaves.hydrostatics.wetted_sections` of the packed strip
    sections, each under the plane tangent to the surface over its centroid."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    fraction = cx = cy = cz = mean_x = 0.0
    whole = True
    for i in range(int(model[_N_SECTIONS])):
        x = model[_SECTIONS + 4 * i]
        share, half_width, half_height = (model[_SHAPES + 3 * i], model[_SHAPES + 3 * i + 1],
                                          model[_SHAPES + 3 * i + 2])
        mean_x += share * x
        eta, slope_x, slope_y = surface(s[0] + r00 * x, s[1] + r10 * x, t, waves)
        depth = s[2] + r20 * x + eta
        n1 = r01 * slope_x + r11 * slope_y + r21      # R^T (slope_x, slope_y, 1), y and z
        n2 = r02 * slope_x + r12 * slope_y + r22
        reach = math.sqrt((n1 * half_width) ** 2 + (n2 * half_height) ** 2)
        wet, first = _segment(depth, reach)
        whole = whole and wet == 1.0
        if first != 0.0:
            lever = share * first / reach
            cy += lever * half_width * half_width * n1
            cz += lever * half_height * half_height * n2
        fraction += share * wet
        cx += share * wet * x
    if whole:
        return 1.0, 0.0, 0.0, 0.0
    if fraction == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    cx -= fraction * mean_x
    return fraction, cx / fraction, cy / fraction, cz / fraction


@compiled
def wetted_discs(model, rot, depth, slope_x, slope_y):
    """:func:`uvwaves.hydrostatics.wetted_discs` of the packed discs and their shares."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    n0 = r00 * slope_x + r10 * slope_y + r20      # R^T (slope_x, slope_y, 1)
    n1 = r01 * slope_x + r11 * slope_y + r21
    n2 = r02 * slope_x + r12 * slope_y + r22
    across = math.sqrt(n1 * n1 + n2 * n2)
    n_discs = int(model[_N_DISCS])
    # the first moments about the CB, and the discs' own centroid (their shares')
    fraction = cx = cy = cz = segment = mean_x = mean_y = mean_z = 0.0
    whole = True
    for i in range(n_discs):
        share, disc = model[_DISC_SHARES + i], _DISCS + 4 * i
        x, y, z, radius = model[disc], model[disc + 1], model[disc + 2], model[disc + 3]
        mean_x += share * x
        mean_y += share * y
        mean_z += share * z
        centre_depth = depth + n0 * x + n1 * y + n2 * z
        wet, first = _segment(centre_depth, across * radius)
        whole = whole and wet == 1.0
        segment += share * radius * first
        fraction += share * wet
        cx += share * wet * x
        cy += share * wet * y
        cz += share * wet * z
    if whole:
        return 1.0, 0.0, 0.0, 0.0
    if fraction == 0.0:
        return 0.0, 0.0, 0.0, 0.0
    cx -= fraction * mean_x
    cy -= fraction * mean_y
    cz -= fraction * mean_z
    if across > 0.0:
        cy += segment * n1 / across
        cz += segment * n2 / across
    return fraction, cx / fraction, cy / fraction, cz / fraction


@compiled
def reach_along(model, d0, d1, d2):
    """:func:`uvwaves.hydrostatics.reach_along`: how far the hull reaches from
    its CB along the body-axes direction (d0, d1, d2)."""
    n_discs = int(model[_N_DISCS])
    if n_discs == 0:
        a, b, c = model[_SEMI_AXES] * d0, model[_SEMI_AXES + 1] * d1, model[_SEMI_AXES + 2] * d2
        return math.sqrt(a * a + b * b + c * c)
    across = math.sqrt(d1 * d1 + d2 * d2)
    farthest = -math.inf
    for i in range(n_discs):
        disc = _DISCS + 4 * i
        farthest = max(farthest, model[disc] * d0 + model[disc + 1] * d1 + model[disc + 2] * d2
                       + model[disc + 3] * across)
    return farthest
