"""The wetted ellipsoid in the kernel: :func:`uvwaves.hydrostatics.wetted_ellipsoid`
(docs/theory.rst §16) in scalar form over the packed constants (``abi.MODEL``)."""

import math

from . import compiled
from .abi import MODEL

__all__ = ["surely_submerged", "wetted_ellipsoid"]

_SEMI_AXES, _SLOPE, _CREST, _HULL_REACH = (MODEL.semi_axes, MODEL.slope, MODEL.crest,
                                           MODEL.hull_reach)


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
