"""The seaway's flow in the kernel, written so that it vectorizes.

The same flow as :meth:`uvwaves.waves.Seaway.kinematics` and
:meth:`~uvwaves.waves.Seaway.elevation` (docs/theory.rst §2), from the
arrays :class:`uvwaves.fastpath.FastPlant` makes of a ``Seaway``.
"""

import math

import numpy as np

from . import compiled, compiled_inline, compiled_sums
from .abi import FLOW, MODEL, WAVE_ROWS, WEIGHT_ROWS

__all__ = ["WAVE_ROWS", "WEIGHT_ROWS", "MAX_SHIFT", "MAX_DECAY", "exact_phases", "sums",
           "flow_at", "shifted_sums", "current_at", "with_current", "reach", "flow_near", "renew",
           "place", "surface", "surface_motion"]

_K_MAX, _OMEGA_MAX, _CURRENT = MODEL.k_max, MODEL.omega_max, MODEL.current

# Every wave component needs cos and sin of its phase and exp(-k z) at every
# RK4 stage. numba cannot vectorize the calls to libm, so these are written
# as arithmetic the compiler vectorizes over components: at an origin point
# the phases are evaluated exactly (range reduction by a three-part 2 pi,
# half-angle Taylor series, exp by scaling and squaring; ~1e-16 relative),
# and every later point rotates those by its phase change since (Taylor
# series of cos, sin and exp of the increment). The origin is kept from step
# to step while the increments stay small (MAX_SHIFT), so most steps
# evaluate no phase afresh; every point's phases come from the exact ones in
# one rotation, so no error builds up. The weighted sums (velocity,
# acceleration, gradient, elevation) are a loop of their own.
#
# A plant's ``flow`` (abi.FLOW) carries this from step to step: the flow
# at a point, that point, and the origin at which its ``base`` phases are
# exact (NaN: none yet).
_POINT, _ORIGIN = FLOW.point, FLOW.origin

_TWO_PI_HI = 6.2831853069365025      # 2 pi in three parts; turns * part is exact
_TWO_PI_MID = 2.4308402025215864e-10
_TWO_PI_LO = 8.089064995183803e-21
_INV_TWO_PI = 1.0 / (2.0 * math.pi)
#: largest phase increment [rad] and depth change times k the shifted evaluation takes
MAX_SHIFT = 0.25
MAX_DECAY = 1.0 / 32.0


@compiled
def exact_phases(x, y, z, t, waves, out, k_max):
    """cos and sin of every component's phase and its horizontal and vertical
    decay exp(-k z) +- reflection / exp(-k z) (the bottom's image, 0 in deep
    water), into out[0:4]; ``k_max`` is the largest wavenumber."""
    # exp(-k z) = exp(-k z / 2^m)^(2^m), with |k z| / 2^m <= 1/4 for the series
    kz_max = abs(z) * k_max
    squarings = 6
    while kz_max > 0.25 * 2.0 ** squarings and squarings < 1100:
        squarings += 1
    scale = 0.5 ** squarings
    for i in range(waves.shape[1]):
        theta = waves[0, i] * x + waves[1, i] * y - waves[2, i] * t + waves[3, i]
        turns = np.floor(theta * _INV_TWO_PI + 0.5)
        r = ((theta - turns * _TWO_PI_HI) - turns * _TWO_PI_MID) - turns * _TWO_PI_LO
        h = 0.5 * r                      # |h| <= pi/2 (and a little)
        h2 = h * h
        sh = h * (1.0 + h2 * (-1.0 / 6.0 + h2 * (1.0 / 120.0 + h2 * (-1.0 / 5040.0 + h2 * (
            1.0 / 362880.0 + h2 * (-1.0 / 39916800.0 + h2 * (1.0 / 6227020800.0 + h2 * (
                -1.0 / 1307674368000.0 + h2 * (1.0 / 355687428096000.0 + h2 * (
                    -1.0 / 121645100408832000.0 + h2 / 51090942171709440000.0))))))))))
        ch = 1.0 + h2 * (-0.5 + h2 * (1.0 / 24.0 + h2 * (-1.0 / 720.0 + h2 * (1.0 / 40320.0 + h2 * (
            -1.0 / 3628800.0 + h2 * (1.0 / 479001600.0 + h2 * (-1.0 / 87178291200.0 + h2 * (
                1.0 / 20922789888000.0 + h2 * (-1.0 / 6402373705728000.0 + h2 * (
                    1.0 / 2432902008176640000.0 - h2 / 1124000727777607680000.0))))))))))
        out[0, i] = ch * ch - sh * sh
        out[1, i] = 2.0 * sh * ch
        u = -waves[4, i] * z * scale
        e = 1.0 + u * (1.0 + u * (0.5 + u * (1.0 / 6.0 + u * (1.0 / 24.0 + u * (1.0 / 120.0 + u * (
            1.0 / 720.0 + u * (1.0 / 5040.0 + u * (1.0 / 40320.0 + u * (1.0 / 362880.0 + u * (
                1.0 / 3628800.0 + u * (1.0 / 39916800.0 + u / 479001600.0)))))))))))
        e *= e
        e *= e
        e *= e
        e *= e
        e *= e
        e *= e
        out[2, i] = e
    for _ in range(squarings - 6):   # only far below the waves' reach
        for i in range(waves.shape[1]):
            out[2, i] = out[2, i] * out[2, i]
    for i in range(waves.shape[1]):
        direct = out[2, i]
        image = waves[5, i] / direct
        out[2, i] = direct + image
        out[3, i] = direct - image


@compiled_inline
def current_at(z, model):
    """The current at depth ``z`` (Seaway.current_at): its velocity (North,
    East) [m/s] and their rates with depth d/dz [1/s]; linear from its surface
    value to its bottom value over the shear depth, uniform below and above."""
    ux, uy = model[_CURRENT], model[_CURRENT + 1]
    change_x, change_y, depth = model[_CURRENT + 2], model[_CURRENT + 3], model[_CURRENT + 4]
    if depth > 0.0 and z > 0.0:
        if z < depth:
            share = z / depth
            return ux + change_x * share, uy + change_y * share, change_x / depth, change_y / depth
        return ux + change_x, uy + change_y, 0.0, 0.0
    return ux, uy, 0.0, 0.0


@compiled_inline
def with_current(values, z, model):
    """The waves' flow ``values`` (see sums) with the current at depth ``z`` added."""
    ux, uy, _, _ = current_at(z, model)
    vx, vy, vz, ax, ay, az, gxx, gxy, gyy, gzz, gxz, gyz, elevation = values
    return vx + ux, vy + uy, vz, ax, ay, az, gxx, gxy, gyy, gzz, gxz, gyz, elevation


@compiled
def sums(phases, waves, coefficients):
    """Velocity, local acceleration and gradient of the seaway (Seaway.kinematics),
    and the free-surface elevation over the point (Seaway.elevation), from the
    components' phases there (exact_phases): :func:`shifted_sums` with no
    shift, whose series then give exactly 1 and 0."""
    return shifted_sums(0.0, 0.0, 0.0, 0.0, waves, coefficients, phases)


@compiled
def flow_at(x, y, z, t, waves, coefficients, work, model):
    """The seaway's flow and elevation at (x, y, z, t) (see sums); ``work``
    (4 x the components) is scratch."""
    k_max = 0.0
    for i in range(waves.shape[1]):
        k_max = max(k_max, waves[4, i])
    exact_phases(x, y, z, t, waves, work, k_max)
    return with_current(sums(work, waves, coefficients), z, model)


@compiled_sums
def shifted_sums(dx, dy, dz, dt, waves, coefficients, base):
    """The seaway's velocity, local acceleration, gradient and elevation (as
    Seaway.kinematics and Seaway.elevation) at a point moved by (dx, dy, dz)
    and dt from that of the phases ``base``, rotating them through each
    component's phase increment, in one vectorizable loop (the waves alone:
    :func:`with_current` adds the current)."""
    vx = vy = vz = ax = ay = az = 0.0
    gxx = gxy = gyy = gxz = gyz = 0.0
    elevation = 0.0
    for i in range(waves.shape[1]):
        # Taylor series to within 3e-18 for increments up to MAX_SHIFT
        d = waves[0, i] * dx + waves[1, i] * dy - waves[2, i] * dt
        d2 = d * d
        sd = d * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (
            1.0 / 362880.0 - d2 / 39916800.0)))))
        cd = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0 + d2 * (
            -1.0 / 3628800.0 + d2 / 479001600.0)))))
        c = base[0, i] * cd - base[1, i] * sd
        sn = base[1, i] * cd + base[0, i] * sd
        # exp(u) = even + odd, exp(-u) = even - odd, to within 3e-17 for |u| up to
        # MAX_DECAY: the decays (exp(-k z) +- image) move to
        # horizontal even + vertical odd and vertical even + horizontal odd
        u = -waves[4, i] * dz
        u2 = u * u
        even = 1.0 + u2 * (0.5 + u2 * (1.0 / 24.0 + u2 / 720.0))
        odd = u * (1.0 + u2 * (1.0 / 6.0 + u2 * (1.0 / 120.0 + u2 / 5040.0)))
        horizontal = base[2, i] * even + base[3, i] * odd
        vertical = base[3, i] * even + base[2, i] * odd
        elevation += waves[6, i] * c
        hc = horizontal * c
        vs = vertical * sn
        hs = horizontal * sn
        vc = vertical * c
        vx += coefficients[0, i] * hc
        vy += coefficients[1, i] * hc
        vz += coefficients[2, i] * vs
        ax += coefficients[3, i] * hs
        ay += coefficients[4, i] * hs
        gxx += coefficients[5, i] * hs
        gxy += coefficients[6, i] * hs
        gyy += coefficients[7, i] * hs
        az += coefficients[8, i] * vc
        gxz += coefficients[9, i] * vc
        gyz += coefficients[10, i] * vc
    # every component is a potential flow: the gradient is traceless
    return vx, vy, vz, ax, ay, az, gxx, gxy, gyy, -(gxx + gyy), gxz, gyz, elevation


@compiled_inline
def reach(x, y, z, t, flow, at, model):
    """How far (x, y, z, t) lies from the point ``flow[at:at + 4]`` for the
    shifted evaluation: the largest change of any component's phase over
    MAX_SHIFT or of its k z over MAX_DECAY (NaN when the point is unset)."""
    k_max = model[_K_MAX]
    return max((k_max * (abs(x - flow[at]) + abs(y - flow[at + 1]))
                + model[_OMEGA_MAX] * abs(t - flow[at + 3])) / MAX_SHIFT,
               k_max * abs(z - flow[at + 2]) / MAX_DECAY)


@compiled_inline
def flow_near(x, y, z, t, plant):
    """The flow at (x, y, z, t), from the plant's ``base`` phases at the
    origin of its ``flow`` when the increments are small enough, else
    evaluated afresh (into its ``work``)."""
    flow = plant.flow
    if reach(x, y, z, t, flow, _ORIGIN, plant.model) <= 1.0:
        return with_current(shifted_sums(
            x - flow[_ORIGIN], y - flow[_ORIGIN + 1], z - flow[_ORIGIN + 2], t - flow[_ORIGIN + 3],
            plant.waves, plant.coefficients, plant.base), z, plant.model)
    exact_phases(x, y, z, t, plant.waves, plant.work, plant.model[_K_MAX])
    return with_current(sums(plant.work, plant.waves, plant.coefficients), z, plant.model)


@compiled
def renew(x, y, z, t, plant):
    """Make (x, y, z, t) the origin and the point of the plant's ``flow``:
    its ``base`` phases evaluated there afresh, and the flow from them."""
    exact_phases(x, y, z, t, plant.waves, plant.base, plant.model[_K_MAX])
    values = with_current(sums(plant.base, plant.waves, plant.coefficients), z, plant.model)
    for i in range(13):
        plant.flow[i] = values[i]
    place(plant.flow, x, y, z, t, True)


@compiled_inline
def place(flow, x, y, z, t, origin):
    """Record (x, y, z, t) as the point of ``flow`` (with ``origin``, as its
    origin too)."""
    flow[_POINT], flow[_POINT + 1], flow[_POINT + 2], flow[_POINT + 3] = x, y, z, t
    if origin:
        flow[_ORIGIN], flow[_ORIGIN + 1], flow[_ORIGIN + 2], flow[_ORIGIN + 3] = x, y, z, t


@compiled
def surface(x, y, t, waves):
    """The free surface over (x, y): its elevation [m] and its slopes
    (d eta/dx, d eta/dy) [-], summed directly (Seaway.surface)."""
    total, slope_x, slope_y, _ = surface_motion(x, y, t, waves)
    return total, slope_x, slope_y


@compiled
def surface_motion(x, y, t, waves):
    """The free surface over (x, y): its elevation [m], its slopes [-] and
    the rate it rises at [m/s] (Seaway.surface_motion), in one
    sum."""
    total = slope_x = slope_y = rate = 0.0
    for i in range(waves.shape[1]):
        theta = waves[0, i] * x + waves[1, i] * y - waves[2, i] * t + waves[3, i]
        total += waves[6, i] * math.cos(theta)
        fall = waves[6, i] * math.sin(theta)
        slope_x -= waves[0, i] * fall
        slope_y -= waves[1, i] * fall
        rate += waves[2, i] * fall
    return total, slope_x, slope_y, rate
