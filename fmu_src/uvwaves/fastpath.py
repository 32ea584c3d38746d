"""The hot path: eq. (3) and RK4 as one compiled kernel (numba), with a fallback.

:meth:`uvwaves.dynamics.VehicleModel.derivative` is the reference
implementation of eq. (3), written with block matrices as the paper states
it. This module evaluates the same model (the same matrices and
coefficients, taken from a :class:`~uvwaves.dynamics.VehicleModel` and a
:class:`~uvwaves.waves.Seaway`) in scalar form, so that numba can compile a
whole communication step - all RK4 substeps - into machine code. It agrees
with the reference to rounding (a test holds it to 1e-12 relative on random
states).

numba is optional: without it :class:`FastPlant` falls back to the
reference implementation (``VehicleModel.derivative``, ``rk4_step``,
``VehicleModel.outputs``), which gives the same numbers to rounding, at
numpy speed. The plant FMU steps through :class:`FastPlant`.
"""

import math

import numpy as np

from . import jit, kernel_cache
from .control import (DepthHeadingFeedforward, DepthHeadingLQR, DepthHeadingPD, LawNumber,
                      feedforward_law, lqr_law, pd_law)
from .dynamics import OUTPUT_NAMES, rk4_step
from . import kernel_abi
from .hull import CLEARANCE_DISCS
from .kernel_abi import FLOW, MAX_SECTIONS, MODEL
from .kernel_abi import RK_SCRATCH as _RK
from .kernel_abi import STEP_SCRATCH as _SCRATCH
from .waves import POSITION_RANGE

#: numba, once a compiled kernel has been called (jit.load); the C entries need it
numba = None

__all__ = ["COMPILED", "FastPlant", "FastLaw", "ensure_compiled", "simulate_compiled",
           "STEP_OK", "STEP_BAD_INPUT", "STEP_NOT_FINITE", "STEP_BROACHED", "STEP_GROUNDED",
           "STEP_OUT_OF_RANGE"]

#: True when the kernel is compiled by numba (not with NUMBA_DISABLE_JIT set).
COMPILED = jit.AVAILABLE
#: Outcomes of FastPlant.step.
STEP_OK, STEP_BAD_INPUT, STEP_NOT_FINITE, STEP_BROACHED, STEP_GROUNDED, STEP_OUT_OF_RANGE = range(6)


# The laws' numbers, as the kernel compares them.
_PD, _FEEDFORWARD, _LQR = int(LawNumber.PD), int(LawNumber.FEEDFORWARD), int(LawNumber.LQR)
# Offsets into the packed arrays, from their one description (kernel_abi);
# numba takes module constants as compile-time constants.
_FLUID, _BODY, _INVERSE = MODEL.fluid, MODEL.body, MODEL.inverse
_SEMI_AXES, _SLOPE, _K_MAX, _OMEGA_MAX = MODEL.semi_axes, MODEL.slope, MODEL.k_max, MODEL.omega_max
_WATER_DEPTH, _HULL_REACH = MODEL.water_depth, MODEL.hull_reach
_DRAG, _NET_WEIGHT, _DAMPING, _LIMIT = MODEL.drag, MODEL.net_weight, MODEL.damping, MODEL.limit
_ARM, _WEIGHT_ARM, _HEAVE_SIGN = MODEL.arm, MODEL.weight_arm, MODEL.heave_sign
_N_DISCS, _DISCS = MODEL.n_discs, MODEL.discs
_N_SECTIONS, _SECTIONS = MODEL.n_sections, MODEL.sections
_PACKED_SIZE = MODEL.size
#: The RK4 scratch of _advance and FastPlant.scratch (kernel_abi.RK_SCRATCH, .STEP_SCRATCH).
RK_SCRATCH, STEP_SCRATCH = _RK.size, _SCRATCH.size
_RK_K1, _RK_K2, _RK_K3, _RK_K4 = _RK.k1, _RK.k2, _RK.k3, _RK.k4
_RK_STAGE, _RK_INPUTS, _RK_COMMANDS = _RK.stage, _RK.inputs, _RK.commands
_S_OUTPUTS, _S_FLOW, _S_INPUTS, _S_RK = (_SCRATCH.outputs, _SCRATCH.flow, _SCRATCH.inputs,
                                         _SCRATCH.rk)


#: numba options of every kernel: no GIL, and IEEE results (inf, nan) instead of
#: Python's ZeroDivisionError, so that no code path raises and the kernel links
#: without numba's runtime (the outcome checks catch the non-finite values).
_OPTIONS = {"nogil": True, "error_model": "numpy"}
_jit = jit.kernel(**_OPTIONS)
# reassociation lets the reduction over components vectorize
_jit_sums = jit.kernel(fastmath={"reassoc", "contract"}, **_OPTIONS)


# --- the seaway, vectorizable --------------------------------------------------
#
# Every wave component needs cos and sin of its phase and exp(-k z) at every
# RK4 stage. numba cannot vectorize the calls to libm, so these are written
# as arithmetic the compiler vectorizes over components: at an origin point
# the phases are evaluated exactly (range reduction by a three-part 2 pi,
# half-angle Taylor series, exp by scaling and squaring; ~1e-16 relative),
# and every later point rotates those by its phase change since (Taylor
# series of cos, sin and exp of the increment). The origin is kept from step
# to step while the increments stay small (_MAX_SHIFT), so most steps
# evaluate no phase afresh; every point's phases come from the exact ones in
# one rotation, so no error builds up. The weighted sums (velocity,
# acceleration, gradient, elevation) are a loop of their own.
#
# A plant's ``flow`` array carries this from step to step: the flow (13) at
# a point, that point (x, y, z, t), then the origin (x, y, z, t) at which
# the plant's ``base`` phases are exact (NaN: none yet).
_FLOW_SIZE, _POINT, _ORIGIN = FLOW.size, FLOW.point, FLOW.origin
# A plant's ``waves``: rows kx, ky, omega, phase, k, bottom reflection (0 in
# deep water), amplitude; its ``coefficients``: the weights of
# Seaway._precompute for vx, vy (hc), vz (vs), ax, ay, gxx, gxy, gyy (hs),
# az, gxz, gyz (vc), times the finite-depth norm.
_WAVE_ROWS = 7
_WEIGHT_ROWS = 11

_TWO_PI_HI = 6.2831853069365025      # 2 pi in three parts; turns * part is exact
_TWO_PI_MID = 2.4308402025215864e-10
_TWO_PI_LO = 8.089064995183803e-21
_INV_TWO_PI = 1.0 / (2.0 * math.pi)
#: largest phase increment [rad] and depth change times k the shifted evaluation takes
_MAX_SHIFT = 0.25
_MAX_DECAY = 1.0 / 32.0


@_jit
def _exact_phases(x, y, z, t, waves, out, k_max):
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


@_jit
def _sums(phases, waves, coefficients):
    """Velocity, local acceleration and gradient of the seaway (Seaway.kinematics),
    and the free-surface elevation over the point (Seaway.elevation), from the
    components' phases there (_exact_phases): :func:`_shifted_sums` with no
    shift, whose series then give exactly 1 and 0."""
    return _shifted_sums(0.0, 0.0, 0.0, 0.0, waves, coefficients, phases)


@_jit
def _flow_at(x, y, z, t, waves, coefficients, work):
    """The seaway's flow and elevation at (x, y, z, t) (see _sums); ``work``
    (4 x the components) is scratch."""
    k_max = 0.0
    for i in range(waves.shape[1]):
        k_max = max(k_max, waves[4, i])
    _exact_phases(x, y, z, t, waves, work, k_max)
    return _sums(work, waves, coefficients)


@_jit_sums
def _shifted_sums(dx, dy, dz, dt, waves, coefficients, base):
    """The seaway's velocity, local acceleration, gradient and elevation (as
    Seaway.kinematics and Seaway.elevation) at a point moved by (dx, dy, dz)
    and dt from that of the phases ``base``, rotating them through each
    component's phase increment, in one vectorizable loop."""
    vx = vy = vz = ax = ay = az = 0.0
    gxx = gxy = gyy = gxz = gyz = 0.0
    elevation = 0.0
    for i in range(waves.shape[1]):
        # Taylor series to within 3e-18 for increments up to _MAX_SHIFT
        d = waves[0, i] * dx + waves[1, i] * dy - waves[2, i] * dt
        d2 = d * d
        sd = d * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (
            1.0 / 362880.0 - d2 / 39916800.0)))))
        cd = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0 + d2 * (
            -1.0 / 3628800.0 + d2 / 479001600.0)))))
        c = base[0, i] * cd - base[1, i] * sd
        sn = base[1, i] * cd + base[0, i] * sd
        # exp(u) = even + odd, exp(-u) = even - odd, to within 3e-17 for |u| up to
        # _MAX_DECAY: the decays (exp(-k z) +- image) move to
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


@_jit
def _reach(x, y, z, t, flow, at, model):
    """How far (x, y, z, t) lies from the point ``flow[at:at + 4]`` for the
    shifted evaluation: the largest change of any component's phase over
    _MAX_SHIFT or of its k z over _MAX_DECAY (NaN when the point is unset)."""
    k_max = model[_K_MAX]
    return max((k_max * (abs(x - flow[at]) + abs(y - flow[at + 1]))
                + model[_OMEGA_MAX] * abs(t - flow[at + 3])) / _MAX_SHIFT,
               k_max * abs(z - flow[at + 2]) / _MAX_DECAY)


@_jit
def _flow_near(x, y, z, t, flow, base, work, model, waves, coefficients):
    """The flow at (x, y, z, t), from the ``base`` phases at the origin of
    ``flow`` when the increments are small enough, else evaluated afresh
    (into ``work``)."""
    if _reach(x, y, z, t, flow, _ORIGIN, model) <= 1.0:
        return _shifted_sums(x - flow[_ORIGIN], y - flow[_ORIGIN + 1], z - flow[_ORIGIN + 2],
                             t - flow[_ORIGIN + 3], waves, coefficients, base)
    _exact_phases(x, y, z, t, waves, work, model[_K_MAX])
    return _sums(work, waves, coefficients)


@_jit
def _renew(x, y, z, t, flow, base, model, waves, coefficients):
    """Make (x, y, z, t) the origin and the point of ``flow``: ``base``
    evaluated there afresh, and the flow from it."""
    _exact_phases(x, y, z, t, waves, base, model[_K_MAX])
    values = _sums(base, waves, coefficients)
    for i in range(13):
        flow[i] = values[i]
    _place(flow, x, y, z, t, True)


@_jit
def _place(flow, x, y, z, t, origin):
    """Record (x, y, z, t) as the point of ``flow`` (with ``origin``, as its
    origin too)."""
    flow[_POINT], flow[_POINT + 1], flow[_POINT + 2], flow[_POINT + 3] = x, y, z, t
    if origin:
        flow[_ORIGIN], flow[_ORIGIN + 1], flow[_ORIGIN + 2], flow[_ORIGIN + 3] = x, y, z, t


@_jit
def _rotation(q0, q1, q2, q3):
    """Body-to-inertial rotation of a (not necessarily unit) quaternion, row-major."""
    scale = 2.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return (1.0 - scale * (q2 * q2 + q3 * q3), scale * (q1 * q2 - q0 * q3),
            scale * (q1 * q3 + q0 * q2), scale * (q1 * q2 + q0 * q3),
            1.0 - scale * (q1 * q1 + q3 * q3), scale * (q2 * q3 - q0 * q1),
            scale * (q1 * q3 - q0 * q2), scale * (q2 * q3 + q0 * q1),
            1.0 - scale * (q1 * q1 + q2 * q2))


@_jit
def _body_flow(rot, flow, u, v, w, p, q, r):
    """v_f = R^T V, vf_dot = v_f x omega + R^T dV/dt + Phi^T v and Phi = R^T G R
    (VehicleModel.flow_in_body; G is symmetric)."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    vx, vy, vz, ax, ay, az, gxx, gxy, gyy, gzz, gxz, gyz, _ = flow
    fu = r00 * vx + r10 * vy + r20 * vz
    fv = r01 * vx + r11 * vy + r21 * vz
    fw = r02 * vx + r12 * vy + r22 * vz
    a00 = gxx * r00 + gxy * r10 + gxz * r20      # A = G R
    a01 = gxx * r01 + gxy * r11 + gxz * r21
    a02 = gxx * r02 + gxy * r12 + gxz * r22
    a10 = gxy * r00 + gyy * r10 + gyz * r20
    a11 = gxy * r01 + gyy * r11 + gyz * r21
    a12 = gxy * r02 + gyy * r12 + gyz * r22
    a20 = gxz * r00 + gyz * r10 + gzz * r20
    a21 = gxz * r01 + gyz * r11 + gzz * r21
    a22 = gxz * r02 + gyz * r12 + gzz * r22
    p00 = r00 * a00 + r10 * a10 + r20 * a20      # Phi = R^T A
    p01 = r00 * a01 + r10 * a11 + r20 * a21
    p02 = r00 * a02 + r10 * a12 + r20 * a22
    p10 = r01 * a00 + r11 * a10 + r21 * a20
    p11 = r01 * a01 + r11 * a11 + r21 * a21
    p12 = r01 * a02 + r11 * a12 + r21 * a22
    p20 = r02 * a00 + r12 * a10 + r22 * a20
    p21 = r02 * a01 + r12 * a11 + r22 * a21
    p22 = r02 * a02 + r12 * a12 + r22 * a22
    du = (fv * r - fw * q) + (r00 * ax + r10 * ay + r20 * az) + (p00 * u + p10 * v + p20 * w)
    dv = (fw * p - fu * r) + (r01 * ax + r11 * ay + r21 * az) + (p01 * u + p11 * v + p21 * w)
    dw = (fu * q - fv * p) + (r02 * ax + r12 * ay + r22 * az) + (p02 * u + p12 * v + p22 * w)
    return fu, fv, fw, du, dv, dw, (p00, p01, p02, p10, p11, p12, p20, p21, p22)


@_jit
def _strip_forcing(t, s, rot, model, waves, coefficients, work, du, dv, dw):
    """The strip model's share of the flow's variation along the hull
    (VehicleModel.strip_sections): force and moment, given the flow's rate
    (du, dv, dw) at the CB; ``work`` is scratch for the seaway."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    u, v, w, p, q, r = s[7], s[8], s[9], s[10], s[11], s[12]
    f0 = f1 = f2 = m1 = m2 = 0.0
    for i in range(int(model[_N_SECTIONS])):
        section = _SECTIONS + 4 * i
        x = model[section]
        flow = _flow_at(s[0] + r00 * x, s[1] + r10 * x, s[2] + r20 * x, t, waves, coefficients,
                        work)
        # the section moves with v + omega x (x, 0, 0) = (u, v + r x, w - q x)
        _, _, _, su, sv, sw, _ = _body_flow(rot, flow, u, v + r * x, w - q * x, p, q, r)
        g0 = model[section + 1] * (su - du)
        g1 = model[section + 2] * (sv - dv)
        g2 = model[section + 3] * (sw - dw)
        f0 += g0
        f1 += g1
        f2 += g2
        m1 -= x * g2          # (x, 0, 0) x (g0, g1, g2) = (0, -x g2, x g1)
        m2 += x * g1
    return f0, f1, f2, 0.0, m1, m2


@_jit
def _row(model, offset, i, vector, n, start):
    """``start + sum_j M[i, j] vector[j]`` over ``j < n`` for the 6 x 6 row-major
    matrix at ``model[offset]``, summed in that order."""
    value = start
    for j in range(n):
        value += model[offset + 6 * i + j] * vector[j]
    return value


@_jit
def _product(model, offset, vector):
    """The 6 x 6 row-major matrix at ``model[offset]`` times a 6-vector."""
    return (_row(model, offset, 0, vector, 6, 0.0), _row(model, offset, 1, vector, 6, 0.0),
            _row(model, offset, 2, vector, 6, 0.0), _row(model, offset, 3, vector, 6, 0.0),
            _row(model, offset, 4, vector, 6, 0.0), _row(model, offset, 5, vector, 6, 0.0))


@_jit
def _derivative(t, s, control, out, model, waves, coefficients):
    """State derivative of eq. (3) (see ``VehicleModel.derivative``) into ``out``.

    ``model`` packs the vehicle constants (see :func:`_pack_model`), ``waves``
    the per-component wave numbers and ``coefficients`` their weights (see
    _WAVE_ROWS).
    """
    work = np.empty((4, waves.shape[1]))
    flow = _flow_at(s[0], s[1], s[2], t, waves, coefficients, work)
    _derivative_in_flow(s, control, out, model, flow, t, waves, coefficients, work)


@_jit
def _derivative_in_flow(s, control, out, model, flow, t, waves, coefficients, work):
    """The state derivative given the seaway's flow at the CB (see _flow_at);
    the strip model evaluates the seaway along the hull at time ``t`` too
    (``work``, 4 x the components, is its scratch)."""
    u, v, w, p, q, r = s[7], s[8], s[9], s[10], s[11], s[12]
    q0, q1, q2, q3 = s[3], s[4], s[5], s[6]
    rot = _rotation(q0, q1, q2, q3)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    fu, fv, fw, du, dv, dw, phi = _body_flow(rot, flow, u, v, w, p, q, r)
    p00, p01, p02, p10, p11, p12, p20, p21, p22 = phi
    ur = u - fu
    vr = v - fv
    wr = w - fw

    # --- momenta: (M_f + Mbar) nu_r and (M_b - Mbar) nu (model[0:36], model[36:72])
    relative = (ur, vr, wr, p, q, r)
    absolute = (u, v, w, p, q, r)
    fl0, fl1, fl2, fa0, fa1, fa2 = _product(model, _FLUID, relative)
    bl0, bl1, bl2, ba0, ba1, ba2 = _product(model, _BODY, absolute)

    # --- lift and drag on the relative velocity (VehicleModel.lift_drag)
    lx = ly = lz = 0.0
    speed_sq = ur * ur + vr * vr + wr * wr
    if speed_sq != 0.0:
        speed = math.sqrt(speed_sq)
        alpha = math.atan2(wr, ur)
        beta = math.asin(max(-1.0, min(1.0, vr / speed)))
        pressure_area = model[_DRAG] * speed_sq
        drag = pressure_area * (model[_DRAG + 1] + model[_DRAG + 2] * (alpha * alpha + beta * beta))
        lift = pressure_area * model[_DRAG + 3] * alpha
        side = -pressure_area * model[_DRAG + 3] * beta
        ca = math.cos(alpha)
        sa = math.sin(alpha)
        cb = math.cos(beta)
        sb = math.sin(beta)
        lx = -drag * ca * cb - side * ca * sb + lift * sa
        ly = -drag * sb + side * cb
        lz = -drag * sa * cb - side * sa * sb - lift * ca

    # --- thrust and stern planes (control.stern_plane_wrench)
    limit = model[_LIMIT]
    tau_theta = min(limit, max(-limit, control[1]))
    tau_psi = min(limit, max(-limit, control[2]))
    r_sp = model[_ARM]

    # --- generalized force (f; tau)
    net_weight = model[_NET_WEIGHT]
    mx, my, mz = model[_WEIGHT_ARM], model[_WEIGHT_ARM + 1], model[_WEIGHT_ARM + 2]
    f0 = (net_weight * r20 + lx + control[0] - (q * fl2 - r * fl1)
          - (p00 * fl0 + p01 * fl1 + p02 * fl2) - (q * bl2 - r * bl1))
    f1 = (net_weight * r21 + ly - tau_psi / r_sp - (r * fl0 - p * fl2)
          - (p10 * fl0 + p11 * fl1 + p12 * fl2) - (r * bl0 - p * bl2))
    f2 = (net_weight * r22 + lz + model[_HEAVE_SIGN] * tau_theta / r_sp - (p * fl1 - q * fl0)
          - (p20 * fl0 + p21 * fl1 + p22 * fl2) - (p * bl1 - q * bl0))
    m0 = ((my * r22 - mz * r21) - model[_DAMPING] * p
          - (vr * fl2 - wr * fl1) - (q * fa2 - r * fa1) - (v * bl2 - w * bl1) - (q * ba2 - r * ba1))
    m1 = ((mz * r20 - mx * r22) - model[_DAMPING + 1] * q + tau_theta
          - (wr * fl0 - ur * fl2) - (r * fa0 - p * fa2) - (w * bl0 - u * bl2) - (r * ba0 - p * ba2))
    m2 = ((mx * r21 - my * r20) - model[_DAMPING + 2] * r + tau_psi
          - (ur * fl1 - vr * fl0) - (p * fa1 - q * fa0) - (u * bl1 - v * bl0) - (p * ba1 - q * ba0))
    if model[_N_SECTIONS] > 0.0:
        s0, s1, s2, s3, s4, s5 = _strip_forcing(t, s, rot, model, waves, coefficients, work, du,
                                                    dv, dw)
        f0 += s0
        f1 += s1
        f2 += s2
        m0 += s3
        m1 += s4
        m2 += s5
    rate = (du, dv, dw)     # (M_f + Mbar)[:, :3] vf_dot joins the generalized force
    total = (_row(model, _FLUID, 0, rate, 3, f0), _row(model, _FLUID, 1, rate, 3, f1),
             _row(model, _FLUID, 2, rate, 3, f2), _row(model, _FLUID, 3, rate, 3, m0),
             _row(model, _FLUID, 4, rate, 3, m1), _row(model, _FLUID, 5, rate, 3, m2))

    # --- kinematics and nu_dot = M^-1 (...)
    out[0] = r00 * u + r01 * v + r02 * w
    out[1] = r10 * u + r11 * v + r12 * w
    out[2] = r20 * u + r21 * v + r22 * w
    out[3] = 0.5 * (-q1 * p - q2 * q - q3 * r)
    out[4] = 0.5 * (q0 * p + q2 * r - q3 * q)
    out[5] = 0.5 * (q0 * q + q3 * p - q1 * r)
    out[6] = 0.5 * (q0 * r + q1 * q - q2 * p)
    rates = _product(model, _INVERSE, total)
    for i in range(6):
        out[7 + i] = rates[i]


@_jit
def _euler_angles(rot):
    """ZYX Euler angles (phi, theta, psi) of a rotation (euler_from_rotation)."""
    return (math.atan2(rot[7], rot[8]), -math.asin(min(1.0, max(-1.0, rot[6]))),
            math.atan2(rot[3], rot[0]))


@_jit
def _commands(law, gains, s, flow, inputs, control):
    """The commands of law number ``law`` (see _law) at the state ``s`` with the
    seaway's ``flow`` there, into ``control``; ``inputs`` is scratch (12)."""
    rot = _rotation(s[3], s[4], s[5], s[6])
    inputs[0] = s[2]
    inputs[1], inputs[2], inputs[3] = _euler_angles(rot)
    if law == _LQR:      # the LQR law reads the whole velocity
        for i in range(6):
            inputs[4 + i] = s[7 + i]
    else:
        inputs[4] = s[11]
        inputs[5] = s[12]
    if law == _FEEDFORWARD:
        fu, fv, fw, du, dv, dw, _ = _body_flow(rot, flow, s[7], s[8], s[9], s[10], s[11], s[12])
        inputs[6], inputs[7], inputs[8] = fu, fv, fw
        inputs[9], inputs[10], inputs[11] = du, dv, dw
    commands = _law(law, gains, inputs)
    for i in range(3):
        control[i] = commands[i]


@_jit
def _stage(t, s, held, law, gains, out, model, flow, inputs, control, waves, coefficients, work):
    """One RK4 stage's derivative at time ``t``: the held commands, or (law >= 0)
    the law's at this stage (continuous control)."""
    if law >= 0:
        _commands(law, gains, s, flow, inputs, control)
        _derivative_in_flow(s, control, out, model, flow, t, waves, coefficients, work)
    else:
        _derivative_in_flow(s, held, out, model, flow, t, waves, coefficients, work)


@_jit
def _advance(t, state, step, substeps, control, model, waves, coefficients, flow, base, work, rk,
             law, gains):
    """``substeps`` RK4 steps of ``step`` from ``t`` (as ``dynamics.rk4_step``).

    ``flow`` holds the seaway's flow at ``(state[0:3], t)``, which the first
    stage would otherwise compute again, and the origin of the phases
    ``base`` (see _FLOW_SIZE), which the later stages shift. With ``law`` < 0
    the commands ``control`` are held over the step; otherwise the law of
    that number (with ``gains``) gives them at every stage. The caller's
    scratch: ``work`` like ``base``, ``rk`` (RK_SCRATCH) whose first 13
    entries the new state is returned in: nothing here allocates, so the
    kernel runs without numba's runtime (the precompiled library).
    """
    s = rk[0:13]
    k1 = rk[_RK_K1:_RK_K1 + 13]
    k2 = rk[_RK_K2:_RK_K2 + 13]
    k3 = rk[_RK_K3:_RK_K3 + 13]
    k4 = rk[_RK_K4:_RK_K4 + 13]
    stage = rk[_RK_STAGE:_RK_STAGE + 13]
    inputs = rk[_RK_INPUTS:_RK_INPUTS + 12]
    commands = rk[_RK_COMMANDS:_RK_COMMANDS + 3]
    for i in range(13):
        s[i] = state[i]
    for n in range(substeps):
        time = t + n * step
        if n == 0:
            start = (flow[0], flow[1], flow[2], flow[3], flow[4], flow[5], flow[6], flow[7],
                     flow[8], flow[9], flow[10], flow[11], flow[12])
        else:
            start = _flow_near(s[0], s[1], s[2], time, flow, base, work, model, waves,
                               coefficients)
        _stage(time, s, control, law, gains, k1, model, start, inputs, commands, waves,
               coefficients, work)
        for i in range(13):
            stage[i] = s[i] + (0.5 * step) * k1[i]
        middle = _flow_near(stage[0], stage[1], stage[2], time + 0.5 * step, flow, base, work,
                            model, waves, coefficients)
        _stage(time + 0.5 * step, stage, control, law, gains, k2, model, middle, inputs,
               commands, waves, coefficients, work)
        for i in range(13):
            stage[i] = s[i] + (0.5 * step) * k2[i]
        middle = _flow_near(stage[0], stage[1], stage[2], time + 0.5 * step, flow, base, work,
                            model, waves, coefficients)
        _stage(time + 0.5 * step, stage, control, law, gains, k3, model, middle, inputs,
               commands, waves, coefficients, work)
        for i in range(13):
            stage[i] = s[i] + step * k3[i]
        end = _flow_near(stage[0], stage[1], stage[2], time + step, flow, base, work, model,
                         waves, coefficients)
        _stage(time + step, stage, control, law, gains, k4, model, end, inputs, commands, waves,
               coefficients, work)
        for i in range(13):
            s[i] = s[i] + (step / 6.0) * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        norm = math.sqrt(s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6])
        for i in range(3, 7):
            s[i] /= norm
    return s


@_jit
def _simulate(t0, step, k_begin, k_end, n_steps, state, control, law, gains, hold_steps,
              record_every, check_surface, model, waves, coefficients, flow, phases, work, out,
              times, states, controls, n_recorded):
    """Steps ``k_begin`` to ``k_end`` of a monolithic run (``uvwaves.simulate``),
    recording into ``times``, ``states``, ``controls`` from row ``n_recorded``.

    ``state``, ``control``, ``flow`` and ``phases`` (see _FLOW_SIZE) and
    ``out`` (the outputs at the current point) carry the run between calls. ``law`` < 0 holds
    ``control``; with ``hold_steps`` 0 the law acts at every RK4 stage,
    else it is sampled every ``hold_steps`` steps. Returns ``(rows recorded,
    outcome, step)``: outcome 0 ok, 1 non-finite state, 2 broached.
    """
    inputs = np.empty(12)
    rk = np.empty(RK_SCRATCH)
    continuous = law >= 0 and hold_steps == 0
    for k in range(k_begin, k_end):
        t = t0 + k * step
        if law >= 0 and hold_steps > 0 and k % hold_steps == 0:
            _commands(law, gains, state, flow[:13], inputs, control)
        new = _advance(t, state, step, 1, control, model, waves, coefficients, flow, phases,
                       work, rk, law if continuous else -1, gains)
        t_next = t0 + (k + 1) * step
        for i in range(13):
            if not math.isfinite(new[i]):
                return n_recorded, 1, k
        _look(t_next, new, out, model, waves, coefficients, flow, phases)
        for i in range(13):
            state[i] = new[i]
        broached = check_surface and out[19] < 0.0
        if broached or (k + 1) % record_every == 0 or k + 1 == n_steps:
            if continuous and not broached:
                _commands(law, gains, state, flow[:13], inputs, control)
            times[n_recorded] = t_next
            states[n_recorded, :] = state
            controls[n_recorded, :] = control
            n_recorded += 1
        if broached:
            return n_recorded, 2, k
    return n_recorded, 0, k_end


@_jit
def _outputs(t, s, out, model, waves, coefficients, flow, base, fresh, flow_out):
    """The plant outputs (``dynamics.OUTPUT_NAMES``) into ``out[0:19]``, and the
    seaway's flow at the CB into ``flow_out``, for the next step.

    The flow comes from ``base`` (see _FLOW_SIZE) unless a step as long as
    the one from the point of ``flow`` would then carry the shifts beyond
    the series' range (_reach): then the phases are evaluated afresh into ``fresh`` (which
    may be ``base``) and True returned: the point is to become the origin.

    ``out[19]`` has the sign of the hull clearance below the free surface
    (``VehicleModel.hull_clearance``): a lower bound of it when the hull is
    clearly submerged, the clearance itself otherwise.
    """
    x, y, z = s[0], s[1], s[2]
    renew = not (_reach(x, y, z, t, flow, _ORIGIN, model) + _reach(x, y, z, t, flow, _POINT, model)
                 <= 1.0)
    if renew:
        _exact_phases(x, y, z, t, waves, fresh, model[_K_MAX])
        flow_at_cb = _sums(fresh, waves, coefficients)
    else:
        flow_at_cb = _shifted_sums(x - flow[_ORIGIN], y - flow[_ORIGIN + 1],
                                   z - flow[_ORIGIN + 2], t - flow[_ORIGIN + 3], waves,
                                   coefficients, base)
    for i in range(13):
        flow_out[i] = flow_at_cb[i]
    u, v, w, p, q, r = s[7], s[8], s[9], s[10], s[11], s[12]
    rot = _rotation(s[3], s[4], s[5], s[6])
    fu, fv, fw, du, dv, dw, _ = _body_flow(rot, flow_at_cb, u, v, w, p, q, r)
    out[0], out[1], out[2] = x, y, z
    out[3], out[4], out[5] = _euler_angles(rot)
    for i in range(6):
        out[6 + i] = s[7 + i]
    elevation = flow_at_cb[12]
    out[12] = elevation
    out[13], out[14], out[15] = fu, fv, fw
    out[16], out[17], out[18] = du, dv, dw
    top_x, top_y, top_z = _hull_support(s, rot, model, 1.0)
    # The surface over the top point differs from that over the CB by at most the
    # steepest slope sum(A k) times the horizontal offset: only a hull that may be
    # near the surface needs the second sum.
    offset = math.sqrt((top_x - x) ** 2 + (top_y - y) ** 2)
    bound = top_z + elevation - model[_SLOPE] * offset
    out[19] = bound if bound > 0.0 else top_z + _elevation(top_x, top_y, t, waves)
    return renew


@_jit
def _look(t, s, out, model, waves, coefficients, flow, base):
    """:func:`_outputs` at (s, t), moving ``flow`` (and ``base``) there."""
    renewed = _outputs(t, s, out, model, waves, coefficients, flow, base, base, flow)
    _place(flow, s[0], s[1], s[2], t, renewed)


@_jit
def _hull_support(s, rot, model, up):
    """The hull's highest point (``up`` = 1; VehicleModel.hull_clearance) or
    lowest (``up`` = -1; VehicleModel.hull_bottom): the support point of the
    ellipsoid, or of the clearance discs, towards -up i3."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    n_discs = int(model[_N_DISCS])
    if n_discs == 0:
        a, b, c = model[_SEMI_AXES], model[_SEMI_AXES + 1], model[_SEMI_AXES + 2]
        ua, ub, uc = -up * r20 * a, -up * r21 * b, -up * r22 * c
        extent = math.sqrt(ua * ua + ub * ub + uc * uc)
        return (s[0] + (r00 * a * ua + r01 * b * ub + r02 * c * uc) / extent,
                s[1] + (r10 * a * ua + r11 * b * ub + r12 * c * uc) / extent,
                s[2] + (r20 * a * ua + r21 * b * ub + r22 * c * uc) / extent)
    up0, up1, up2 = -up * r20, -up * r21, -up * r22
    across = math.hypot(up1, up2)
    o1 = o2 = 0.0
    if across != 0.0:
        o1, o2 = up1 / across, up2 / across
    best = 0
    highest = -math.inf
    for i in range(n_discs):
        disc = _DISCS + 4 * i
        height = (model[disc] * up0 + model[disc + 1] * up1 + model[disc + 2] * up2
                  + model[disc + 3] * across)
        if height > highest:
            highest, best = height, i
    disc = _DISCS + 4 * best
    px = model[disc]
    py = model[disc + 1] + model[disc + 3] * o1
    pz = model[disc + 2] + model[disc + 3] * o2
    return (s[0] + r00 * px + r01 * py + r02 * pz, s[1] + r10 * px + r11 * py + r12 * pz,
            s[2] + r20 * px + r21 * py + r22 * pz)


@_jit
def _elevation(x, y, t, waves):
    total = 0.0
    for i in range(waves.shape[1]):
        total += waves[6, i] * math.cos(waves[0, i] * x + waves[1, i] * y - waves[2, i] * t
                                        + waves[3, i])
    return total


@_jit
def _step(t, t_end, step, substeps, state, values, references, scratch, model, waves,
          coefficients, flow, base, next_base, work):
    """One communication step of the plant FMU, committed only when it succeeds
    (``substeps`` RK4 steps of ``step`` from ``t``; the outputs at ``t_end``).

    The inputs (thrust, fin moments) are read from ``values`` at
    ``references[0:3]``; on success the state moves on in place, the 19
    outputs go to ``values`` at ``references[3:22]`` and ``flow`` (with
    ``base``, see _FLOW_SIZE) to the new point. Returns a ``STEP_*``
    outcome; on failure nothing changes but ``scratch`` (new state, outputs
    and clearance, flow: 13 + 20 + 13, then the inputs and the RK4 scratch:
    STEP_SCRATCH in all) and ``next_base``, and ``flow`` and ``base``, if
    they did not belong to the start, are moved there.
    """
    control = scratch[_S_INPUTS:_S_INPUTS + 3]
    for i in range(3):
        control[i] = values[references[i]]
        if not math.isfinite(control[i]):
            return 1
    if not (flow[_POINT] == state[0] and flow[_POINT + 1] == state[1]
            and flow[_POINT + 2] == state[2] and flow[_POINT + 3] == t):
        _renew(state[0], state[1], state[2], t, flow, base, model, waves, coefficients)
    new_flow = scratch[_S_FLOW:_S_FLOW + 13]
    new = _advance(t, state, step, substeps, control, model, waves, coefficients, flow, base,
                   work, scratch[_S_RK:_S_RK + RK_SCRATCH], -1, control)
    for i in range(13):
        scratch[i] = new[i]
        if not math.isfinite(new[i]):
            return 2
    out = scratch[_S_OUTPUTS:_S_OUTPUTS + 20]
    renewed = _outputs(t_end, new, out, model, waves, coefficients, flow, base, next_base,
                       new_flow)
    for i in range(20):
        if not math.isfinite(out[i]):
            return 2
    if out[19] < 0.0:
        return 3
    if new[2] + model[_HULL_REACH] >= model[_WATER_DEPTH]:
        bottom = _hull_support(new, _rotation(new[3], new[4], new[5], new[6]), model, -1.0)
        if bottom[2] >= model[_WATER_DEPTH]:
            return 4
    if not (abs(new[0]) <= POSITION_RANGE and abs(new[1]) <= POSITION_RANGE):
        return 5
    for i in range(13):
        state[i] = new[i]
        flow[i] = new_flow[i]
    _place(flow, new[0], new[1], new[2], t_end, renewed)
    if renewed:
        for row in range(4):
            for i in range(base.shape[1]):
                base[row, i] = next_base[row, i]
    for i in range(19):
        values[references[3 + i]] = out[i]
    return 0


@_jit
def _law(number, gains, inputs):
    """Commands of the law ``number`` (a ``control.LawNumber``) for the plant
    outputs ``inputs`` it reads, in its ``inputs`` order."""
    if number == _LQR:
        return lqr_law(gains, inputs[0], inputs[1], inputs[2], inputs[3], inputs[4], inputs[5],
                       inputs[6], inputs[7], inputs[8], inputs[9])
    if number == _PD:
        return pd_law(gains, inputs[0], inputs[1], inputs[2], inputs[3], inputs[4], inputs[5],
                      0.0, 0.0)
    return feedforward_law(gains, inputs[0], inputs[1], inputs[2], inputs[3], inputs[4],
                           inputs[5], inputs[6], inputs[7], inputs[8], inputs[9], inputs[10],
                           inputs[11])


@_jit
def _input(values, references, n_inputs, i):
    return values[references[i]] if i < n_inputs else 0.0


@_jit
def _control(number, gains, values, references, n_inputs):
    """A controller FMU's outputs: the law's commands from ``values`` at
    ``references[:n_inputs]`` into ``values`` at the next three references.
    Returns 1 (changing nothing) when an input is not finite, else 0."""
    for i in range(n_inputs):
        if not math.isfinite(values[references[i]]):
            return 1
    inputs = (_input(values, references, n_inputs, 0), _input(values, references, n_inputs, 1),
              _input(values, references, n_inputs, 2), _input(values, references, n_inputs, 3),
              _input(values, references, n_inputs, 4), _input(values, references, n_inputs, 5),
              _input(values, references, n_inputs, 6), _input(values, references, n_inputs, 7),
              _input(values, references, n_inputs, 8), _input(values, references, n_inputs, 9),
              _input(values, references, n_inputs, 10), _input(values, references, n_inputs, 11))
    commands = _law(number, gains, inputs)
    for i in range(3):
        values[references[n_inputs + i]] = commands[i]
    return 0


class FastLaw:
    """A control law of :mod:`uvwaves.control` evaluated by the compiled kernel.

    Parameters
    ----------
    law : DepthHeadingPD or DepthHeadingFeedforward
        See :meth:`supports`.
    references : sequence of int
        Indices into the value array of the law's inputs (in ``law.inputs``
        order), then of ``thrust``, ``fin_pitch_moment``, ``fin_yaw_moment``.
    kernels : optional
        A precompiled kernel library (``uvwaves_fmi.kernels.PrecompiledKernels``)
        to run instead of numba's.
    """

    #: law number -> the law's own __call__ the kernel reproduces
    _LAWS = {law.law_number: law.__call__
             for law in (DepthHeadingPD, DepthHeadingFeedforward, DepthHeadingLQR)}

    def __init__(self, law, references, kernels=None):
        self.kernels = kernels
        self.number = int(law.law_number)
        self.gains = np.array(law.gains, dtype=float)
        self.references = np.asarray(references, dtype=np.int64)
        self.n_inputs = len(law.inputs)

    @classmethod
    def supports(cls, law, kernels=None):
        """True for a law the kernel (numba's, or the precompiled ``kernels``)
        reproduces (not a subclass overriding ``__call__``)."""
        number = getattr(law, "law_number", None)
        return ((COMPILED or kernels is not None) and number in cls._LAWS
                and type(law).__call__ is cls._LAWS[number])

    def update(self, values):
        """Write the commands for the inputs in ``values``; False (nothing
        written) when an input is not finite."""
        control = _control if self.kernels is None else self.kernels.control
        return control(self.number, self.gains, values, self.references, self.n_inputs) == 0

    def native(self):
        """The law for a caller in C: the fields of ``kernel_abi``'s "control"
        descriptor, ``function`` the address of its entry (what :meth:`update`
        does, 1 for a non-finite input) and the arrays' addresses, valid while
        this object lives. None without numba."""
        address = self.kernels.address("control") if self.kernels is not None else getattr(
            _cfunc("control"), "address", None)
        if address is None:
            return None
        return {"function": address, "law": self.number, "gains": self.gains.ctypes.data,
                "n_gains": len(self.gains), "references": self.references.ctypes.data,
                "n_inputs": self.n_inputs}


def _control_entry(law, gains, n_gains, values, n_values, references, n_inputs):
    return _control(law, numba.carray(gains, n_gains), numba.carray(values, n_values),
                    numba.carray(references, n_inputs + 3), n_inputs)


def _step_entry(t, t_end, step, substeps, state, values, n_values, references, scratch, model,
                waves, n_waves, coefficients, flow, phases, next_phases, work):
    return _step(t, t_end, step, substeps, numba.carray(state, 13),
                 numba.carray(values, n_values), numba.carray(references, 22),
                 numba.carray(scratch, STEP_SCRATCH), numba.carray(model, _PACKED_SIZE),
                 numba.carray(waves, (_WAVE_ROWS, n_waves)),
          numba.carray(coefficients, (_WEIGHT_ROWS, n_waves)),
                 numba.carray(flow, _FLOW_SIZE), numba.carray(phases, (4, n_waves)),
                 numba.carray(next_phases, (4, n_waves)), numba.carray(work, (4, n_waves)))


def _outputs_entry(t, state, out, model, waves, n_waves, coefficients, flow, phases):
    _look(t, numba.carray(state, 13), numba.carray(out, 20), numba.carray(model, _PACKED_SIZE),
          numba.carray(waves, (_WAVE_ROWS, n_waves)),
          numba.carray(coefficients, (_WEIGHT_ROWS, n_waves)),
          numba.carray(flow, _FLOW_SIZE), numba.carray(phases, (4, n_waves)))
    return 0


#: kernel_abi.ENTRIES name -> the function numba compiles for it
_ENTRY_FUNCTIONS = {"control": _control_entry, "step": _step_entry, "outputs": _outputs_entry}
#: name -> (entry, C signature), made when numba is at hand
_C_ENTRIES = {name: (lambda function=function, name=name:
                     (function, kernel_abi.numba_signature(name, numba.types)))
              for name, function in _ENTRY_FUNCTIONS.items()}
_C_OPTIONS = {"nopython": True, "error_model": "numpy"}
_cfuncs = {}


def _load_numba():
    global numba
    numba = jit.load()
    return numba


def _cfunc(name):
    """A C entry of _C_ENTRIES (step, control, outputs) as a C function (a
    numba cfunc), made on first use so that importing the package stays cheap."""
    if not COMPILED:
        return None
    if name not in _cfuncs:
        _load_numba()
        entry, signature = _C_ENTRIES[name]()
        try:
            _cfuncs[name] = numba.cfunc(signature, cache=True, **_C_OPTIONS)(entry)
        except RuntimeError:   # no cache folder numba can use
            _cfuncs[name] = numba.cfunc(signature, **_C_OPTIONS)(entry)
        except Exception:      # cannot be compiled here: callers keep the Python path
            _cfuncs[name] = None
    return _cfuncs[name]


def _pack_model(model):
    """The vehicle constants as one flat array (layout read by ``_derivative``)."""
    packed = np.zeros(_PACKED_SIZE)
    packed[_FLUID:_FLUID + 36] = model.fluid_mass.ravel()
    packed[_BODY:_BODY + 36] = model.body_mass_excess.ravel()
    packed[_DRAG:_DRAG + 4] = (model.drag_scale, model.cd0, model.cd1, model.cl_alpha)
    packed[_NET_WEIGHT] = model.net_weight
    packed[_DAMPING:_DAMPING + 3] = model.damping
    packed[_LIMIT] = model.fin_moment_limit
    packed[_ARM] = model.r_sp
    packed[_WEIGHT_ARM:_WEIGHT_ARM + 3] = model.weight_moment_arm
    packed[_HEAVE_SIGN] = model.heave_fin_sign
    packed[_INVERSE:_INVERSE + 36] = model.inverse_mass.ravel()
    packed[_HULL_REACH] = model.hull_reach
    if model.semi_axes is not None:
        packed[_SEMI_AXES:_SEMI_AXES + 3] = model.semi_axes
    if model.hull_discs is not None:
        discs = model.hull_discs
        if len(discs) > CLEARANCE_DISCS:
            raise ValueError(f"a hull of {len(discs)} clearance discs is not allowed: "
                             f"at most {CLEARANCE_DISCS}")
        packed[_N_DISCS] = len(discs)
        packed[_DISCS:_DISCS + discs.size] = discs.ravel()
    if model.strip is not None:
        x, masses = model.strip
        if len(x) > MAX_SECTIONS:
            raise ValueError(f"parameter 'n_sections' = {len(x)} is not allowed: at most "
                             f"{MAX_SECTIONS}")
        packed[_N_SECTIONS] = len(x)
        packed[_SECTIONS:_SECTIONS + 4 * len(x)] = np.column_stack((x, masses)).ravel()
    return packed


class FastPlant:
    """A vehicle model and seaway prepared for the compiled kernel.

    Parameters
    ----------
    model : uvwaves.dynamics.VehicleModel
    seaway : uvwaves.waves.Seaway
    compiled : bool, optional
        Use the numba kernel (default: when numba is installed); False uses
        the reference implementation.
    kernels : optional
        A precompiled kernel library (``uvwaves_fmi.kernels.PrecompiledKernels``)
        for :meth:`outputs`, :meth:`step` and :meth:`native_step` instead of
        numba's (an FMU's, which then never imports numba).
    """

    def __init__(self, model, seaway, compiled=COMPILED, kernels=None):
        self.reference_model, self.seaway = model, seaway
        self.kernels = kernels
        self.compiled = kernels is not None or (bool(compiled) and COMPILED)
        self.model = _pack_model(model)
        n = seaway.n_waves
        self.waves = np.zeros((_WAVE_ROWS, n))
        self.waves[0], self.waves[1] = seaway._kx, seaway._ky
        self.waves[2], self.waves[3], self.waves[4] = (seaway.frequency, seaway.phase,
                                                       seaway.wavenumber)
        self.waves[6] = seaway.amplitude
        weights = np.vstack((seaway._coef_hc, seaway._coef_vs, seaway._coef_hs[:5],
                             seaway._coef_vc)) if n else np.zeros((_WEIGHT_ROWS, 0))
        if not math.isinf(seaway.water_depth):   # else no bottom image (reflection 0)
            self.waves[5] = seaway._bottom_reflection
            weights = weights * seaway._finite_norm
        self.coefficients = np.ascontiguousarray(weights)
        self.model[_SLOPE] = float(np.sum(seaway.amplitude * seaway.wavenumber))
        self.model[_WATER_DEPTH] = seaway.water_depth
        if n:
            self.model[_K_MAX] = float(np.max(seaway.wavenumber))
            self.model[_OMEGA_MAX] = float(np.max(seaway.frequency))
        # the flow where outputs() last looked, reused by advance(), and the phases
        # at its origin (see _FLOW_SIZE)
        self._flow = np.full(_FLOW_SIZE, np.nan)
        self._phases = np.zeros((4, n))
        self._next_phases = np.zeros((4, n))
        self._work = np.zeros((4, n))
        self.scratch = np.zeros(STEP_SCRATCH)

    def derivative(self, t, state, control):
        """The state derivative [13]."""
        state = np.asarray(state, dtype=float)
        if not self.compiled:
            return self.reference_model.derivative(t, state, self.seaway, tuple(control))
        out = np.empty(13)
        _derivative(float(t), state, np.asarray(control, dtype=float), out, self.model,
                    self.waves, self.coefficients)
        return out

    def derivative_in_flow(self, state, control, flow):
        """The state derivative [13] of the point model in a given flow at the CB
        instead of the seaway's: ``flow`` holds the inertial velocity [m/s] and
        local acceleration [m/s^2] (3 each), the gradient (xx, xy, yy, zz, xz,
        yz) [1/s] and the elevation [m], as :func:`_sums` gives them."""
        if self.reference_model.strip is not None:
            raise ValueError("derivative_in_flow is the point model's: the strip model needs "
                             "the flow along the hull")
        out = np.empty(13)
        _derivative_in_flow(np.asarray(state, dtype=float), np.asarray(control, dtype=float),
                            out, self.model, tuple(float(value) for value in flow), 0.0,
                            self.waves, self.coefficients, self._work)
        return out

    def outputs(self, t, state):
        """The 19 plant outputs (``dynamics.OUTPUT_NAMES``) and, last, a number with the
        sign of the hull clearance [m] (exact when it is not clearly positive)."""
        state = np.asarray(state, dtype=float)
        if not self.compiled:
            values = self.reference_model.outputs(state, self.seaway, t)
            return np.array([values[name] for name in OUTPUT_NAMES] + [
                self.reference_model.hull_clearance(state, self.seaway, t)])
        out = np.empty(20)
        look = _look if self.kernels is None else self.kernels.outputs
        look(float(t), state, out, self.model, self.waves, self.coefficients, self._flow,
             self._phases)
        return out

    def advance(self, t, state, step, substeps, control):
        """The state after ``substeps`` RK4 steps of ``step`` [s] from ``t``."""
        state = np.asarray(state, dtype=float)
        if not self.compiled:
            model, seaway, held = self.reference_model, self.seaway, tuple(control)
            for n in range(substeps):
                state = rk4_step(lambda time, s: model.derivative(time, s, seaway, held),
                                 t + n * step, state, step)
            return state
        if not np.array_equal(self._flow[_POINT:_POINT + 4], (state[0], state[1], state[2], t)):
            _renew(state[0], state[1], state[2], float(t), self._flow, self._phases, self.model,
                   self.waves, self.coefficients)
        control = np.asarray(control, dtype=float)
        rk = np.empty(RK_SCRATCH)
        _advance(float(t), state, float(step), int(substeps), control, self.model, self.waves,
                 self.coefficients, self._flow, self._phases, self._work, rk, -1, control)
        return rk[:13].copy()

    def memory(self):
        """What the plant carries from step to step besides the state: the flow
        at the last point and the phases at its origin (see _FLOW_SIZE), for
        an FMU state that continues bit for bit (:meth:`restore_memory`)."""
        return {"flow": self._flow.tolist(), "phases": self._phases.tolist()}

    def restore_memory(self, memory):
        """Take back what :meth:`memory` gave (in place: the native library
        holds these arrays' addresses)."""
        self._flow[:] = memory["flow"]
        self._phases[:] = memory["phases"]

    def step(self, t, t_end, state, step, substeps, values, references):
        """One communication step for an FMU: ``substeps`` RK4 steps of ``step``
        from ``t`` to ``t_end`` with the inputs read from ``values[references[0:3]]``.

        On success the state (a float array) moves on in place and the 19
        outputs go to ``values[references[3:22]]``. Returns a ``STEP_*``
        outcome; on failure ``state`` and ``values`` are unchanged and
        :attr:`scratch` ``[13:33]`` holds the refused outputs (the clearance last).
        """
        if not self.compiled:
            return self._step_reference(t, t_end, state, step, substeps, values, references)
        kernel = _step if self.kernels is None else self.kernels.step
        return kernel(t, t_end, step, substeps, state, values, references, self.scratch,
                      self.model, self.waves, self.coefficients, self._flow, self._phases,
                      self._next_phases, self._work)

    def native_step(self, state, references):
        """:meth:`step` for a caller in C: the fields of ``kernel_abi``'s "step"
        descriptor this plant knows, ``function`` the address of the step
        entry and the addresses of the arrays (``state`` and ``references`` as
        given; ``values`` is the caller's), valid while this object and those
        arrays live. None without numba."""
        if not self.compiled:
            return None
        address = self.kernels.address("step") if self.kernels is not None else getattr(
            _cfunc("step"), "address", None)
        if address is None:
            return None
        arrays = {"state": state, "references": references, "scratch": self.scratch,
                  "model": self.model, "waves": self.waves, "coefficients": self.coefficients,
                  "flow": self._flow, "phases": self._phases, "next_phases": self._next_phases,
                  "work": self._work}
        return {"function": address, "n_waves": self.waves.shape[1],
                **{name: array.ctypes.data for name, array in arrays.items()}}

    def _step_reference(self, t, t_end, state, step, substeps, values, references):
        control = values[references[:3]]
        if not np.all(np.isfinite(control)):
            return STEP_BAD_INPUT
        new = self.advance(t, state, step, substeps, control)
        self.scratch[:13] = new
        if not np.all(np.isfinite(new)):
            return STEP_NOT_FINITE
        out = self.outputs(t_end, new)
        self.scratch[_S_OUTPUTS:_S_OUTPUTS + 20] = out
        if not np.all(np.isfinite(out)):
            return STEP_NOT_FINITE
        if out[19] < 0.0:
            return STEP_BROACHED
        if self.reference_model.hull_bottom(new) >= self.seaway.water_depth:
            return STEP_GROUNDED
        if not (abs(new[0]) <= POSITION_RANGE and abs(new[1]) <= POSITION_RANGE):
            return STEP_OUT_OF_RANGE
        state[:] = new
        values[references[3:]] = out[:19]
        return STEP_OK


def simulate_compiled(plant, law, state, start_time, step, n_steps, control, hold_steps,
                      record_every, check_surface, progress=None, chunk=2000):
    """A monolithic run on the compiled kernel (``uvwaves.simulate`` with
    ``reference=False``): ``plant`` a :class:`FastPlant`, ``law`` a control law
    :meth:`FastLaw.supports` (or None: ``control`` held), ``hold_steps`` 0 for
    continuous control. Returns ``(times, states, controls, outcome, step)``
    with the outcome of :func:`_simulate`."""
    state = np.array(state, dtype=float)
    rows = n_steps // record_every + 3
    times, states, controls = np.empty(rows), np.empty((rows, 13)), np.empty((rows, 3))
    out = plant.outputs(start_time, state)
    number = -1 if law is None else int(law.law_number)
    gains = np.array(law.gains if law is not None else (0.0,), dtype=float)
    control = np.array(control, dtype=float)
    if law is not None:
        names = list(OUTPUT_NAMES)
        control[:] = law(*[out[names.index(name)] for name in law.inputs])
    times[0], states[0], controls[0] = start_time, state, control
    recorded, outcome, k = 1, 0, 0
    for begin in range(0, n_steps, chunk):
        end = min(n_steps, begin + chunk)
        recorded, outcome, k = _simulate(
            float(start_time), float(step), begin, end, n_steps, state, control, number, gains,
            int(hold_steps), int(record_every), bool(check_surface), plant.model, plant.waves,
            plant.coefficients, plant._flow, plant._phases, plant._work, out, times, states,
            controls, recorded)
        if outcome:
            break
        if progress is not None:
            progress(end, n_steps)
    plant._flow[_POINT:_POINT + 4] = np.nan   # the flow left behind is at no recorded point
    return times[:recorded], states[:recorded], controls[:recorded], outcome, k


def ensure_compiled(*parts):
    """Compile (or load from the cache) the kernels of ``parts`` - "plant"
    (the plant FMU's step), "laws" (the controller FMUs), "simulate"
    (:func:`uvwaves.simulate`); all by default - once per process, so that no
    FMU call pays for it later. A cache entry that fails to load is deleted
    and compiled again."""
    parts = [part for part in parts or _EXERCISES if part not in _compiled]
    if not COMPILED or not parts:
        return
    from .dynamics import VehicleModel, initial_state
    from .vehicle import VehicleParameters
    from .waves import Seaway
    model = VehicleModel.from_parameters(VehicleParameters())
    for part in parts:
        try:
            _EXERCISES[part](model, Seaway, initial_state)
        except Exception:   # a cache entry that does not load: compile afresh
            kernel_cache.clear()
            _EXERCISES[part](model, Seaway, initial_state)
        _compiled.append(part)
    kernel_cache.record()


def _exercise_plant(model, seaway_type, initial_state):
    # the FMU's step path: outputs, then fused steps (the rest loads when used)
    plant = FastPlant(model, seaway_type.pierson_moskowitz(10.0, n_waves=2, seed=0))
    state = initial_state()
    plant.outputs(0.0, state)
    plant.step(0.0, 0.01, state, 0.01, 1, np.zeros(22), np.arange(22))
    _cfunc("step")


def _exercise_laws(model, seaway_type, initial_state):
    for law in (DepthHeadingPD(), DepthHeadingFeedforward(), DepthHeadingLQR()):
        FastLaw(law, np.arange(len(law.inputs) + 3)).update(np.ones(len(law.inputs) + 3))
    _cfunc("control")


def _exercise_simulate(model, seaway_type, initial_state):
    plant = FastPlant(model, seaway_type.pierson_moskowitz(10.0, n_waves=2, seed=0))
    for law in (None, DepthHeadingPD(), DepthHeadingFeedforward(), DepthHeadingLQR()):
        for hold in (0, 1):
            simulate_compiled(plant, law, initial_state(), 0.0, 0.01, 2, (50.0, 0.0, 0.0), hold,
                              1, True)
    plant.derivative(0.0, initial_state(), (0.0, 0.0, 0.0))


_EXERCISES = {"plant": _exercise_plant, "laws": _exercise_laws, "simulate": _exercise_simulate}
_compiled = []


def native_object():
    """The kernel's entry points as one relocatable object file (bytes, ELF on
    Linux) for an ahead-of-time library: ``uvwaves_<name>_kernel`` for each
    C entry (step, control, outputs), every other symbol local.

    Each takes numba's calling convention, ``int32 f(int64 *result, void
    **exception, arguments...)`` with the arguments of :func:`_cfunc`'s C
    signature; it returns 0 (no kernel raises: they allocate nothing and
    use IEEE arithmetic), and ``kernel_abi.c_kernels_source`` gives them C
    signatures. The code is numba's for this machine's CPU (the JIT's
    target, position-independent), so the library computes what the JIT
    kernel computes, bit for bit, and needs only libm. The kernels must be
    compiled in this process (numba's cache keeps no IR): call it in a fresh
    process with an empty kernel cache."""
    import llvmlite.binding as llvm
    _load_numba()
    merged, codegen = None, None
    for name, make in _C_ENTRIES.items():
        entry, signature = make()
        dispatcher = numba.njit(signature, no_cpython_wrapper=True, no_cfunc_wrapper=True,
                                **_OPTIONS)(entry)
        compiled = dispatcher.overloads[signature.args]
        library = compiled.library
        library._ensure_finalized()
        codegen = library._codegen
        module = llvm.parse_bitcode(library._final_module.as_bitcode())
        for symbol in module.functions:
            if symbol.is_declaration:
                continue
            if symbol.name == compiled.fndesc.mangled_name:
                symbol.name = f"uvwaves_{name}_kernel"
            else:
                symbol.linkage = "internal"
        for variable in module.global_variables:
            if not variable.is_declaration:
                variable.linkage = "internal"
        if merged is None:
            merged = module
        else:
            merged.link_in(module)
    machine = llvm.Target.from_triple(codegen._tm.triple).create_target_machine(
        cpu=codegen._get_host_cpu_name(), features=codegen._get_host_cpu_features(), opt=3,
        reloc="pic", codemodel="default")
    return machine.emit_object(merged)
