"""Added mass and wave-making damping near the free surface (docs/theory.rst §17).

Deep under the surface a hull's added mass is the unbounded fluid's ``M_f``
and it makes no waves. Near the surface both change: the free surface
reflects the flow the hull drives (the added mass grows or shrinks, by
direction and frequency) and the hull radiates waves that carry energy away
(radiation damping). A :class:`SurfaceRadiation` holds both, computed by BEM
(``uvwaves vehicle surface``) for the level hull at a set of submergences
``h`` (the CB's depth below the surface), each mode at the floating hull's
natural frequency (frequency-independent coefficients). Between the table's
depths they are interpolated linearly; above its first (a hull half out of
the water or more) they hold its values; from its last on (deep enough to
count as unbounded fluid, where both are zero) the deep model applies
unchanged.
"""

import dataclasses
import math

import numpy as np

__all__ = ["SurfaceRadiation", "MAX_DEPTHS", "scaled_table"]

#: The most depths a table may hold (the packed arrays' room).
MAX_DEPTHS = 24


@dataclasses.dataclass(frozen=True, eq=False)
class SurfaceRadiation:
    """A hull's added mass and radiation damping over its submergence.

    Parameters
    ----------
    depths : array_like, shape (n,)
        Submergences ``h`` [m]: the CB's depth below the free surface,
        increasing, from 0 (half the hull out of the water) or above; at the
        last both tables are zero (the unbounded fluid).
    added_mass : array_like, shape (n, 6, 6)
        The change of the added mass from the deep ``M_f`` at each depth,
        body axes about the CB [kg, kg m, kg m^2].
    damping : array_like, shape (n, 6, 6)
        The radiation damping ``B`` [kg/s, kg m/s, kg m^2/s]: the force
        ``-B nu_r`` on the velocity relative to the flow.
    """

    depths: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray

    def __post_init__(self):
        depths = np.array(self.depths, dtype=float)
        n = len(depths)
        if depths.ndim != 1 or not 2 <= n <= MAX_DEPTHS or not np.all(np.isfinite(depths)) \
                or np.any(np.diff(depths) <= 0.0):
            raise ValueError(f"parameter 'surface_radiation.depths' = {self.depths!r} is not "
                             f"allowed: must be 2 to {MAX_DEPTHS} finite, increasing depths [m]")
        object.__setattr__(self, "depths", depths)
        for name in ("added_mass", "damping"):
            table = np.array(getattr(self, name), dtype=float)
            if table.shape != (n, 6, 6) or not np.all(np.isfinite(table)):
                raise ValueError(f"parameter 'surface_radiation.{name}' is not allowed: must be "
                                 f"{n} finite 6 x 6 matrices, got shape {table.shape}")
            if np.any(table[-1] != 0.0):
                raise ValueError(f"parameter 'surface_radiation.{name}' is not allowed: must be "
                                 "zero at the last depth (the unbounded fluid)")
            object.__setattr__(self, name, table)

    def __eq__(self, other):
        return isinstance(other, SurfaceRadiation) and all(
            np.array_equal(getattr(self, name), getattr(other, name))
            for name in ("depths", "added_mass", "damping"))

    __hash__ = None

    @property
    def deepest(self):
        """The last depth [m]: from there on, the deep model."""
        return float(self.depths[-1])

    def interval(self, depth):
        """``(k, w)``: the table's interval holding ``depth`` [m] and the
        weight of its upper end (``depth`` = depths[k] + w (depths[k+1] -
        depths[k])); above the first depth, its values (k 0, w 0)."""
        depths = self.depths
        if depth <= depths[0]:
            return 0, 0.0
        k = min(int(np.searchsorted(depths, depth, side="right")) - 1, len(depths) - 2)
        return k, (depth - depths[k]) / (depths[k + 1] - depths[k])

    def scaled(self, factor):
        """The table at a density ``factor`` times its own."""
        return SurfaceRadiation(self.depths, self.added_mass * factor, self.damping * factor)


def scaled_table(depths, added_mass, damping, height, deep, gravity):
    """A dimensional :class:`SurfaceRadiation` from a table made dimensionless
    on the hull's half height and deep added mass (the rule that carries an
    ellipsoid's table to other dimensions, docs/theory.rst §17): depths
    ``h / c``, added-mass changes over ``sqrt(A_ii A_jj)``, damping over
    ``sqrt(A_ii A_jj) sqrt(g / c)``, with ``A`` the deep added mass's
    diagonal ``deep``, ``c`` the half ``height`` [m], ``g`` the ``gravity``.
    Exact for a hull scaled alike in all three directions (Froude scaling,
    the frequencies with ``sqrt(g / c)``); ``depths`` (n), ``added_mass`` and
    ``damping`` (n * 36, row-major) flat sequences, the operations those of
    the kernel's ``pack_ellipsoid``."""
    n = len(depths)
    frequency = math.sqrt(gravity / height)
    change, radiation = np.zeros((n, 6, 6)), np.zeros((n, 6, 6))
    for k in range(n):
        for i in range(6):
            for j in range(6):
                scale = math.sqrt(deep[i] * deep[j])
                change[k, i, j] = added_mass[36 * k + 6 * i + j] * scale
                radiation[k, i, j] = damping[36 * k + 6 * i + j] * scale * frequency
    return SurfaceRadiation(np.array([d * height for d in depths]), change, radiation)
