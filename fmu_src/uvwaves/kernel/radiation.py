"""The added mass and wave damping near the surface in the kernel:
:meth:`uvwaves.dynamics.VehicleModel.near_surface` (docs/theory.rst §17)
over the packed table (``abi.MODEL``'s surface fields)."""

from . import compiled
from .abi import MODEL
from .seaway import surface_motion

__all__ = ["near_surface", "blended_row", "blended_product", "slope_row"]

_CREST, _N_DEPTHS, _DEPTHS = MODEL.crest, MODEL.n_depths, MODEL.surface_depths


@compiled
def near_surface(s, t, model, waves):
    """``(k, w, g, slope_x, slope_y, rise)``: the table's interval holding the
    hull's submergence at the state ``s`` (the CB's depth below the surface
    over it), the weight of its upper end (SurfaceRadiation.interval), one
    over its length (0 above the table: its values held), and the surface's
    slopes and rate of rise over the CB (VehicleModel.near_surface); ``k``
    -1 from the table's last depth on, and without a table: the deep model."""
    n = int(model[_N_DEPTHS])
    if n == 0:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0
    deepest = model[_DEPTHS + n - 1]
    if s[2] - model[_CREST] >= deepest:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0
    eta, slope_x, slope_y, rise = surface_motion(s[0], s[1], t, waves)
    depth = s[2] + eta
    if depth >= deepest:
        return -1, 0.0, 0.0, 0.0, 0.0, 0.0
    if depth <= model[_DEPTHS]:
        return 0, 0.0, 0.0, slope_x, slope_y, rise
    k = 0
    while model[_DEPTHS + k + 1] <= depth:
        k += 1
    length = model[_DEPTHS + k + 1] - model[_DEPTHS + k]
    return k, (depth - model[_DEPTHS + k]) / length, 1.0 / length, slope_x, slope_y, rise


@compiled
def blended_row(model, offset, k, w, i, vector, n, start):
    """``start + sum_j M[i, j] vector[j]`` over ``j < n`` for the table's 6 x 6
    matrices at ``model[offset]`` interpolated in interval ``k`` at weight
    ``w``: ``M = (1 - w) M_k + w M_k+1``."""
    value = start
    low = offset + 36 * k + 6 * i
    for j in range(n):
        value += ((1.0 - w) * model[low + j] + w * model[low + 36 + j]) * vector[j]
    return value


@compiled
def slope_row(model, offset, k, g, i, vector):
    """``sum_j dM[i, j]/dh vector[j]`` for the table's matrices at
    ``model[offset]`` in interval ``k``, ``g`` one over its length."""
    value = 0.0
    low = offset + 36 * k + 6 * i
    for j in range(6):
        value += (model[low + 36 + j] - model[low + j]) * g * vector[j]
    return value


@compiled
def blended_product(model, offset, k, w, vector):
    """The interpolated matrix of :func:`blended_row` times a 6-vector."""
    return (blended_row(model, offset, k, w, 0, vector, 6, 0.0),
            blended_row(model, offset, k, w, 1, vector, 6, 0.0),
            blended_row(model, offset, k, w, 2, vector, 6, 0.0),
            blended_row(model, offset, k, w, 3, vector, 6, 0.0),
            blended_row(model, offset, k, w, 4, vector, 6, 0.0),
            blended_row(model, offset, k, w, 5, vector, 6, 0.0))
