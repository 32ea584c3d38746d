"""Eq. (3) in the kernel: the vehicle's derivative, its hull, its outputs.

The same model as :meth:`uvwaves.dynamics.VehicleModel.derivative` and
:meth:`~uvwaves.dynamics.VehicleModel.outputs` (docs/theory.rst §1), in
scalar form over the packed constants (``abi.MODEL``) of a plant's arrays
(:class:`~uvwaves.kernel.PlantArrays`).
"""

import math

from . import compiled, compiled_inline
from ..dynamics import OUTPUT_NAMES
from .abi import IMMERSION, FLOW, MODEL, QUATERNION_PULL, STEP_BAD_INPUT, STEP_NOT_FINITE, STEP_OK
from .hydrostatics import hull_wetted, reach_along, surely_submerged, wetted_under
from .radiation import blended_product, blended_row, near_surface, slope_row
from ..matrices import invert
from .seaway import (current_at, exact_phases, flow_at, place, reach, shifted_sums,
                     sums, surface, with_current)

__all__ = ["rotation", "body_flow", "strip_forcing", "derivative", "continuous_derivative",
           "derivative_in_flow",
           "euler_angles", "pose_outputs", "plant_outputs", "outputs", "look", "hull_bottom",
           "fin_forcing"]

_FLUID, _BODY, _INVERSE = MODEL.fluid, MODEL.body, MODEL.inverse
_K_MAX = MODEL.k_max
_DRAG, _NET_WEIGHT, _DAMPING, _LIMIT = MODEL.drag, MODEL.net_weight, MODEL.damping, MODEL.limit
_BUOYANCY = MODEL.buoyancy
_ARM, _WEIGHT_ARM, _HEAVE_SIGN = MODEL.arm, MODEL.weight_arm, MODEL.heave_sign
_FINS = MODEL.fins
_N_SECTIONS, _SECTIONS = MODEL.n_sections, MODEL.sections
_SECTION_ADDED, _SURFACE_SECTIONS = MODEL.section_added, MODEL.surface_sections
_IMMERSION = IMMERSION
_WETTED, _ANTENNA_CLEARANCE = (OUTPUT_NAMES.index("wetted_fraction"),
                               OUTPUT_NAMES.index("antenna_clearance"))
_ANTENNA = MODEL.antenna
_POINT, _ORIGIN = FLOW.point, FLOW.origin
_S_FLUID, _S_MASS, _S_DAMPING = MODEL.surface_fluid, MODEL.surface_mass, MODEL.surface_damping
_SCRATCH = MODEL.surface_scratch


@compiled
def rotation(q0, q1, q2, q3):
    """Body-to-inertial rotation of a (not necessarily unit) quaternion, row-major."""
    scale = 2.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return (1.0 - scale * (q2 * q2 + q3 * q3), scale * (q1 * q2 - q0 * q3),
            scale * (q1 * q3 + q0 * q2), scale * (q1 * q2 + q0 * q3),
            1.0 - scale * (q1 * q1 + q3 * q3), scale * (q2 * q3 - q0 * q1),
            scale * (q1 * q3 - q0 * q2), scale * (q2 * q3 + q0 * q1),
            1.0 - scale * (q1 * q1 + q2 * q2))


@compiled
def body_flow(rot, flow, u, v, w, p, q, r, shear):
    """v_f = R^T V, vf_dot = v_f x omega + R^T dV/dt + Phi^T v and Phi = R^T G^T R
    (VehicleModel.flow_in_body): the waves' G is symmetric, a sheared current's
    ``shear`` (dV_x/dz, dV_y/dz: current_at) adds to its xz and yz entries only."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    vx, vy, vz, ax, ay, az, gxx, gxy, gyy, gzz, gxz, gyz, _ = flow
    zx, zy = gxz + shear[0], gyz + shear[1]      # G^T's last row: G_xz, G_yz
    fu = r00 * vx + r10 * vy + r20 * vz
    fv = r01 * vx + r11 * vy + r21 * vz
    fw = r02 * vx + r12 * vy + r22 * vz
    a00 = gxx * r00 + gxy * r10 + gxz * r20      # A = G^T R
    a01 = gxx * r01 + gxy * r11 + gxz * r21
    a02 = gxx * r02 + gxy * r12 + gxz * r22
    a10 = gxy * r00 + gyy * r10 + gyz * r20
    a11 = gxy * r01 + gyy * r11 + gyz * r21
    a12 = gxy * r02 + gyy * r12 + gyz * r22
    a20 = zx * r00 + zy * r10 + gzz * r20
    a21 = zx * r01 + zy * r11 + gzz * r21
    a22 = zx * r02 + zy * r12 + gzz * r22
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


@compiled
def strip_forcing(t, s, rot, plant, du, dv, dw, k, wk):
    """The strip model's share of the flow's variation along the hull
    (VehicleModel.strip_sections): force and moment, given the flow's rate
    (du, dv, dw) at the CB; near the surface (``k`` >= 0: the table's
    interval, ``wk`` the weight of its upper end) with the sections' added
    masses there (VehicleModel.surface_sections). The plant's ``work`` is
    the seaway's scratch."""
    model = plant.model
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    u, v, w, p, q, r = s[7], s[8], s[9], s[10], s[11], s[12]
    f0 = f1 = f2 = m1 = m2 = 0.0
    c = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if k >= 0:
        low = _SURFACE_SECTIONS + 6 * k
        c = ((1.0 - wk) * model[low] + wk * model[low + 6],
             (1.0 - wk) * model[low + 1] + wk * model[low + 7],
             (1.0 - wk) * model[low + 2] + wk * model[low + 8],
             (1.0 - wk) * model[low + 3] + wk * model[low + 9],
             (1.0 - wk) * model[low + 4] + wk * model[low + 10],
             (1.0 - wk) * model[low + 5] + wk * model[low + 11])
    for i in range(int(model[_N_SECTIONS])):
        section = _SECTIONS + 4 * i
        x = model[section]
        mass0, mass1, mass2 = model[section + 1], model[section + 2], model[section + 3]
        if k >= 0:
            square, added = x * x, _SECTION_ADDED + 3 * i
            mass0 = mass0 + model[added] * (c[0] + c[1] * square)
            mass1 = mass1 + model[added + 1] * (c[2] + c[3] * square)
            mass2 = mass2 + model[added + 2] * (c[4] + c[5] * square)
        depth = s[2] + r20 * x
        flow = flow_at(s[0] + r00 * x, s[1] + r10 * x, depth, t, plant.waves,
                       plant.coefficients, plant.work, model)
        _, _, shear_x, shear_y = current_at(depth, model)
        # the section moves with v + omega x (x, 0, 0) = (u, v + r x, w - q x)
        _, _, _, su, sv, sw, _ = body_flow(rot, flow, u, v + r * x, w - q * x, p, q, r,
                                           (shear_x, shear_y))
        g0 = mass0 * (su - du)
        g1 = mass1 * (sv - dv)
        g2 = mass2 * (sw - dw)
        f0 += g0
        f1 += g1
        f2 += g2
        m1 -= x * g2          # (x, 0, 0) x (g0, g1, g2) = (0, -x g2, x g1)
        m2 += x * g1
    return f0, f1, f2, 0.0, m1, m2


@compiled
def fin_forcing(t, s, rot, plant, delta_s, delta_r):
    """The fins' sway and heave force and their pitch and yaw moment at the
    angles ``delta_s``, ``delta_r`` (uvwaves.fins.fin_wrench; the flow at the
    fins' own position; docs/theory.rst §15)."""
    model = plant.model
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    x_f = model[_FINS + 2]
    flow = flow_at(s[0] + r00 * x_f, s[1] + r10 * x_f, s[2] + r20 * x_f, t, plant.waves,
                   plant.coefficients, plant.work, model)
    vx, vy, vz = flow[0], flow[1], flow[2]
    # the body's velocity at (x_f, 0, 0), v + omega x r_f = (u, v + r x_f, w - q x_f), less R^T V
    u_f = s[7] - (r00 * vx + r10 * vy + r20 * vz)
    v_f = s[8] + s[12] * x_f - (r01 * vx + r11 * vy + r21 * vz)
    w_f = s[9] - s[11] * x_f - (r02 * vx + r12 * vy + r22 * vz)
    scale, stall = model[_FINS + 1], model[_FINS + 3]
    heave = -scale * (u_f * u_f + w_f * w_f) * min(stall, max(-stall, math.atan2(w_f, u_f)
                                                               + delta_s))
    sway = -scale * (u_f * u_f + v_f * v_f) * min(stall, max(-stall, math.atan2(v_f, u_f)
                                                              - delta_r))
    return sway, heave, -x_f * heave, x_f * sway


@compiled
def row(model, offset, i, vector, n, start):
    """``start + sum_j M[i, j] vector[j]`` over ``j < n`` for the 6 x 6 row-major
    matrix at ``model[offset]``, summed in that order."""
    value = start
    for j in range(n):
        value += model[offset + 6 * i + j] * vector[j]
    return value


@compiled
def product(model, offset, vector):
    """The 6 x 6 row-major matrix at ``model[offset]`` times a 6-vector."""
    return (row(model, offset, 0, vector, 6, 0.0), row(model, offset, 1, vector, 6, 0.0),
            row(model, offset, 2, vector, 6, 0.0), row(model, offset, 3, vector, 6, 0.0),
            row(model, offset, 4, vector, 6, 0.0), row(model, offset, 5, vector, 6, 0.0))


@compiled
def derivative(t, s, control, out, plant):
    """State derivative of eq. (3) (see ``VehicleModel.derivative``) into
    ``out``, for the plant's arrays (:class:`~uvwaves.kernel.PlantArrays`)."""
    flow = flow_at(s[0], s[1], s[2], t, plant.waves, plant.coefficients, plant.work, plant.model)
    derivative_in_flow(s, control, out, plant, flow, t)


@compiled
def normalized(s, unit):
    """The state ``s`` with its quaternion normalized, into ``unit``; returns
    the quaternion's squared norm, or 0.0 (``unit`` not written) where that is
    not finite or is 0: a Model Exchange host's state may have any quaternion."""
    norm_sq = s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6]
    if not (math.isfinite(norm_sq) and norm_sq > 0.0):
        return 0.0
    norm = math.sqrt(norm_sq)
    for i in range(13):
        unit[i] = s[i] / norm if 3 <= i < 7 else s[i]
    return norm_sq


@compiled
def continuous_derivative(t, s, values, references, unit, out, plant):
    """The state derivative a Model Exchange host integrates (docs/theory.rst
    §12): eq. (3) at the state with its quaternion normalized (into ``unit``),
    the inputs read from ``values`` at ``references[0:3]`` as the plant's step
    reads them, and the quaternion's rate ``|q| qdot(q/|q|) + QUATERNION_PULL
    (1 - |q|^2) q``, whose last term makes the unit sphere attract: ``d|q|^2/dt
    = 2 QUATERNION_PULL (1 - |q|^2) |q|^2``. Returns STEP_OK, STEP_BAD_INPUT
    (an input not finite) or STEP_NOT_FINITE (the state or its derivative)."""
    control = (values[references[0]], values[references[1]], values[references[2]])
    for i in range(3):
        if not math.isfinite(control[i]):
            return STEP_BAD_INPUT
    norm_sq = normalized(s, unit)
    if norm_sq == 0.0:
        return STEP_NOT_FINITE
    norm = math.sqrt(norm_sq)
    derivative(t, unit, control, out, plant)
    pull = QUATERNION_PULL * (1.0 - norm_sq)
    for i in range(3, 7):
        out[i] = norm * out[i] + pull * s[i]
    for i in range(13):
        if not math.isfinite(out[i]):
            return STEP_NOT_FINITE
    return STEP_OK


@compiled
def derivative_in_flow(s, control, out, plant, flow, t):
    """The state derivative given the seaway's flow at the CB (see
    seaway.flow_at); the strip model evaluates the seaway along the hull at
    time ``t`` too."""
    model = plant.model
    u, v, w, p, q, r = s[7], s[8], s[9], s[10], s[11], s[12]
    q0, q1, q2, q3 = s[3], s[4], s[5], s[6]
    rot = rotation(q0, q1, q2, q3)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    _, _, shear_x, shear_y = current_at(s[2], model)
    fu, fv, fw, du, dv, dw, phi = body_flow(rot, flow, u, v, w, p, q, r, (shear_x, shear_y))
    # near the surface: the table's interval k at weight wk (VehicleModel.near_surface)
    k, wk, gk, sx, sy, rise = near_surface(s, t, model, plant.waves)
    if model[_N_SECTIONS] > 0.0:
        s0, s1, s2, s3, s4, s5 = strip_forcing(t, s, rot, plant, du, dv, dw, k, wk)
    else:
        s0 = s1 = s2 = s3 = s4 = s5 = 0.0
    # the hull at the surface: its wetted fraction and centroid (VehicleModel.wetted)
    fraction, cx, cy, cz = hull_wetted(s, rot, t, model, plant.waves)
    if fraction < 1.0:
        # the flow acts on the wetted part only
        fu, fv, fw, du, dv, dw = (fraction * fu, fraction * fv, fraction * fw, fraction * du,
                                  fraction * dv, fraction * dw)
        phi = (fraction * phi[0], fraction * phi[1], fraction * phi[2], fraction * phi[3],
               fraction * phi[4], fraction * phi[5], fraction * phi[6], fraction * phi[7],
               fraction * phi[8])
        s0, s1, s2, s3, s4, s5 = (fraction * s0, fraction * s1, fraction * s2, fraction * s3,
                                  fraction * s4, fraction * s5)
    p00, p01, p02, p10, p11, p12, p20, p21, p22 = phi
    ur = u - fu
    vr = v - fv
    wr = w - fw

    # --- momenta: (M_f + Mbar) nu_r and (M_b - Mbar) nu (model[0:36], model[36:72]);
    # near the surface M_f from the table
    relative = (ur, vr, wr, p, q, r)
    absolute = (u, v, w, p, q, r)
    if k < 0:
        fl0, fl1, fl2, fa0, fa1, fa2 = product(model, _FLUID, relative)
    else:
        fl0, fl1, fl2, fa0, fa1, fa2 = blended_product(model, _S_FLUID, k, wk, relative)
    bl0, bl1, bl2, ba0, ba1, ba2 = product(model, _BODY, absolute)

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

    # --- thrust and stern planes: the moments (control.stern_plane_wrench) or the fins
    if model[_FINS] != 0.0:
        fin_y, fin_z, tau_theta, tau_psi = fin_forcing(t, s, rot, plant, control[1], control[2])
    else:
        limit = model[_LIMIT]
        tau_theta = min(limit, max(-limit, control[1]))
        tau_psi = min(limit, max(-limit, control[2]))
        r_sp = model[_ARM]
        fin_y, fin_z = -tau_psi / r_sp, model[_HEAVE_SIGN] * tau_theta / r_sp

    # --- generalized force (f; tau)
    net_weight = model[_NET_WEIGHT]
    mx, my, mz = model[_WEIGHT_ARM], model[_WEIGHT_ARM + 1], model[_WEIGHT_ARM + 2]
    f0 = (net_weight * r20 + lx + control[0] - (q * fl2 - r * fl1)
          - (p00 * fl0 + p01 * fl1 + p02 * fl2) - (q * bl2 - r * bl1))
    f1 = (net_weight * r21 + ly + fin_y - (r * fl0 - p * fl2)
          - (p10 * fl0 + p11 * fl1 + p12 * fl2) - (r * bl0 - p * bl2))
    f2 = (net_weight * r22 + lz + fin_z - (p * fl1 - q * fl0)
          - (p20 * fl0 + p21 * fl1 + p22 * fl2) - (p * bl1 - q * bl0))
    m0 = ((my * r22 - mz * r21) - model[_DAMPING] * p
          - (vr * fl2 - wr * fl1) - (q * fa2 - r * fa1) - (v * bl2 - w * bl1) - (q * ba2 - r * ba1))
    m1 = ((mz * r20 - mx * r22) - model[_DAMPING + 1] * q + tau_theta
          - (wr * fl0 - ur * fl2) - (r * fa0 - p * fa2) - (w * bl0 - u * bl2) - (r * ba0 - p * ba2))
    m2 = ((mx * r21 - my * r20) - model[_DAMPING + 2] * r + tau_psi
          - (ur * fl1 - vr * fl0) - (p * fa1 - q * fa0) - (u * bl1 - v * bl0) - (p * ba1 - q * ba0))
    if fraction < 1.0 or cx != 0.0 or cy != 0.0 or cz != 0.0:
        # the buoyancy the dry part has lost, at the wetted part's centroid
        lost = model[_BUOYANCY] * (1.0 - fraction)
        f0 += lost * r20
        f1 += lost * r21
        f2 += lost * r22
        held = model[_BUOYANCY] * fraction
        m0 -= held * (cy * r22 - cz * r21)
        m1 -= held * (cz * r20 - cx * r22)
        m2 -= held * (cx * r21 - cy * r20)
    f0 += s0
    f1 += s1
    f2 += s2
    m0 += s3
    m1 += s4
    m2 += s5
    rate = (du, dv, dw)     # (M_f + Mbar)[:, :3] vf_dot joins the generalized force
    if k < 0:
        total = (row(model, _FLUID, 0, rate, 3, f0), row(model, _FLUID, 1, rate, 3, f1),
                 row(model, _FLUID, 2, rate, 3, f2), row(model, _FLUID, 3, rate, 3, m0),
                 row(model, _FLUID, 4, rate, 3, m1), row(model, _FLUID, 5, rate, 3, m2))
        rates = product(model, _INVERSE, total)
    else:
        # the radiation damping -B nu_r, and the added mass's own rate: -dA/dh
        # h_dot nu_r + 1/2 (nu_r^T dA/dh nu_r) R^T (eta_x, eta_y, 1) (VehicleModel.near_surface)
        b0, b1, b2, b3, b4, b5 = blended_product(model, _S_DAMPING, k, wk, relative)
        h_rate = ((r20 * u + r21 * v + r22 * w) + rise + sx * (r00 * u + r01 * v + r02 * w)
                  + sy * (r10 * u + r11 * v + r12 * w))
        d0, d1, d2, d3, d4, d5 = (slope_row(model, _S_FLUID, k, gk, 0, relative),
                                  slope_row(model, _S_FLUID, k, gk, 1, relative),
                                  slope_row(model, _S_FLUID, k, gk, 2, relative),
                                  slope_row(model, _S_FLUID, k, gk, 3, relative),
                                  slope_row(model, _S_FLUID, k, gk, 4, relative),
                                  slope_row(model, _S_FLUID, k, gk, 5, relative))
        half = 0.5 * (ur * d0 + vr * d1 + wr * d2 + p * d3 + q * d4 + r * d5)
        n0 = r00 * sx + r10 * sy + r20      # R^T (eta_x, eta_y, 1)
        n1 = r01 * sx + r11 * sy + r21
        n2 = r02 * sx + r12 * sy + r22
        total = (blended_row(model, _S_FLUID, k, wk, 0, rate, 3,
                             f0 - b0 - h_rate * d0 + half * n0),
                 blended_row(model, _S_FLUID, k, wk, 1, rate, 3,
                             f1 - b1 - h_rate * d1 + half * n1),
                 blended_row(model, _S_FLUID, k, wk, 2, rate, 3,
                             f2 - b2 - h_rate * d2 + half * n2),
                 blended_row(model, _S_FLUID, k, wk, 3, rate, 3, m0 - b3 - h_rate * d3),
                 blended_row(model, _S_FLUID, k, wk, 4, rate, 3, m1 - b4 - h_rate * d4),
                 blended_row(model, _S_FLUID, k, wk, 5, rate, 3, m2 - b5 - h_rate * d5))
        # nu_dot = M(h)^-1 (...), M(h) interpolated and inverted in the model's scratch
        scratch = model[_SCRATCH:_SCRATCH + 144]
        for i in range(36):
            low = _S_MASS + 36 * k + i
            scratch[i] = (1.0 - wk) * model[low] + wk * model[low + 36]
        if not invert(scratch[0:36], scratch[36:72], scratch[72:144]):
            for i in range(36):
                scratch[36 + i] = math.nan    # (a singular mass: the step is refused)
        rates = product(scratch, 36, total)

    # --- kinematics and nu_dot = M^-1 (...)
    out[0] = r00 * u + r01 * v + r02 * w
    out[1] = r10 * u + r11 * v + r12 * w
    out[2] = r20 * u + r21 * v + r22 * w
    out[3] = 0.5 * (-q1 * p - q2 * q - q3 * r)
    out[4] = 0.5 * (q0 * p + q2 * r - q3 * q)
    out[5] = 0.5 * (q0 * q + q3 * p - q1 * r)
    out[6] = 0.5 * (q0 * r + q1 * q - q2 * p)
    for i in range(6):
        out[7 + i] = rates[i]


@compiled
def euler_angles(rot):
    """ZYX Euler angles (phi, theta, psi) of a rotation (euler_from_rotation)."""
    return (math.atan2(rot[7], rot[8]), -math.asin(min(1.0, max(-1.0, rot[6]))),
            math.atan2(rot[3], rot[0]))


@compiled_inline
def pose_outputs(s, rot, out):
    """The first 12 plant outputs (``dynamics.OUTPUT_NAMES``: the pose and the
    velocities) at the state ``s`` with its rotation, into ``out[0:12]``."""
    out[0], out[1], out[2] = s[0], s[1], s[2]
    out[3], out[4], out[5] = euler_angles(rot)
    for i in range(6):
        out[6 + i] = s[7 + i]


@compiled
def plant_outputs(s, rot, flow, out, model):
    """The kinematic plant outputs (``dynamics.KINEMATIC_OUTPUT_NAMES``, 19) at
    the state ``s`` (with its rotation) into ``out[0:19]``, given the seaway's
    ``flow`` at the CB: :func:`pose_outputs`, then the elevation and the flow
    in body axes."""
    pose_outputs(s, rot, out)
    _, _, shear_x, shear_y = current_at(s[2], model)
    fu, fv, fw, du, dv, dw, _ = body_flow(rot, flow, s[7], s[8], s[9], s[10], s[11], s[12],
                                          (shear_x, shear_y))
    out[12] = flow[12]
    out[13], out[14], out[15] = fu, fv, fw
    out[16], out[17], out[18] = du, dv, dw


@compiled
def outputs(t, s, out, plant, fresh, flow_out, reported):
    """The plant outputs (``dynamics.OUTPUT_NAMES``) into ``out[:abi.N_OUTPUTS]``, and the
    seaway's flow at the CB into ``flow_out``, for the next step; without
    ``reported`` only the kinematic ones a law reads (the wetted fraction and
    the antenna's clearance, which only the FMU reports, are left as they are).

    The flow comes from the plant's ``base`` phases (see abi.FLOW) unless a
    step as long as the one from the point of its ``flow`` would then carry
    the shifts beyond the series' range (seaway.reach): then the phases are
    evaluated afresh into ``fresh`` (which may be ``base``) and True
    returned: the point is to become the origin.

    ``out[abi.IMMERSION]`` has the sign of the hull's immersion
    (``VehicleModel.immersion``): the CB's depth below the surface, a lower
    bound of it, where the hull is surely submerged, the immersion itself
    otherwise.
    """
    model, waves, coefficients, flow = plant.model, plant.waves, plant.coefficients, plant.flow
    x, y, z = s[0], s[1], s[2]
    renew = not (reach(x, y, z, t, flow, _ORIGIN, model) + reach(x, y, z, t, flow, _POINT, model)
                 <= 1.0)
    if renew:
        exact_phases(x, y, z, t, waves, fresh, model[_K_MAX])
        flow_at_cb = with_current(sums(fresh, waves, coefficients), z, model)
    else:
        flow_at_cb = with_current(shifted_sums(x - flow[_ORIGIN], y - flow[_ORIGIN + 1],
                                               z - flow[_ORIGIN + 2], t - flow[_ORIGIN + 3], waves,
                                               coefficients, plant.base), z, model)
    for i in range(13):
        flow_out[i] = flow_at_cb[i]
    rot = rotation(s[3], s[4], s[5], s[6])
    plant_outputs(s, rot, flow_at_cb, out, model)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot
    depth = z + out[12]
    if surely_submerged(z, model):
        out[_WETTED] = 1.0
        # the lowest point lies deeper than the CB (which is inside the hull)
        out[_IMMERSION] = depth
    else:
        eta, slope_x, slope_y = surface(x, y, t, waves)
        if reported:
            out[_WETTED] = wetted_under(s, rot, t, model, waves, eta, slope_x, slope_y)[0]
        out[_IMMERSION] = depth + reach_along(model, r00 * slope_x + r10 * slope_y + r20,
                                              r01 * slope_x + r11 * slope_y + r21,
                                              r02 * slope_x + r12 * slope_y + r22)
    if not reported:
        return renew
    antenna_x, antenna_z = model[_ANTENNA], model[_ANTENNA + 1]
    ax, ay = x + r00 * antenna_x + r02 * antenna_z, y + r10 * antenna_x + r12 * antenna_z
    out[_ANTENNA_CLEARANCE] = -(z + r20 * antenna_x + r22 * antenna_z) - surface(
        ax, ay, t, waves)[0]
    return renew


@compiled
def look(t, s, out, plant, reported):
    """:func:`outputs` at (s, t), moving the plant's ``flow`` (and ``base``) there."""
    renewed = outputs(t, s, out, plant, plant.base, plant.flow, reported)
    place(plant.flow, s[0], s[1], s[2], t, renewed)


@compiled
def hull_bottom(s, rot, model):
    """Depth of the hull's lowest point [m] (VehicleModel.hull_bottom)."""
    return s[2] + reach_along(model, rot[6], rot[7], rot[8])
