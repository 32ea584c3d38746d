"""The paper's ellipsoid vehicle packed in the kernel from its parameters.

What :meth:`uvwaves.vehicle.VehicleParameters.vehicle`,
:meth:`uvwaves.dynamics.VehicleModel.from_vehicle` and
:func:`uvwaves.fastpath.pack_model` compute in Python for the plant FMU's
default vehicle (the ellipsoid of Table I with the point model of the wave
forcing; docs/theory.rst §4-§5), in the same operations and order: the
volume, Lamb's integrals (Carlson's R_D, ``ellipsoid.carlson_rd_unchecked``,
the same function), the uniform inertia moved to the CB, the rigid-body and
fluid mass matrices, their inverse (``matrices.invert``, which the reference
calls too), the drag scale, the weight's moment arm. Every field is Python's
to the last bit.

The parameters come checked (``VehicleParameters``' checks are the
reference), laid out by ``abi.VEHICLE``.
"""

import math

import numpy as np

from ..ellipsoid import carlson_rd_unchecked, rotational_added_inertia
from ..matrices import invert
from .synthesis import pairwise_sum
from . import compiled
from .abi import MODEL, VEHICLE

__all__ = ["pack_ellipsoid"]

_FLUID, _BODY, _INVERSE = MODEL.fluid, MODEL.body, MODEL.inverse
_SEMI_AXES, _HULL_REACH = MODEL.semi_axes, MODEL.hull_reach
_DRAG, _NET_WEIGHT, _DAMPING, _LIMIT = MODEL.drag, MODEL.net_weight, MODEL.damping, MODEL.limit
_ARM, _WEIGHT_ARM, _HEAVE_SIGN = MODEL.arm, MODEL.weight_arm, MODEL.heave_sign
_FINS = MODEL.fins
_N_DISCS, _N_SECTIONS, _SECTIONS = MODEL.n_discs, MODEL.n_sections, MODEL.sections
# hull._sections' 16-point Gauss-Legendre rule, numpy's numbers
_NODES, _WEIGHTS = (tuple(float(value) for value in values)
                    for values in np.polynomial.legendre.leggauss(16))
# the parameters' offsets, as numbers numba takes as constants
_P_BEAM = VEHICLE.beam
_P_CD0 = VEHICLE.cd0
_P_CD1 = VEHICLE.cd1
_P_CL_ALPHA = VEHICLE.cl_alpha
_P_DRAFT = VEHICLE.draft
_P_FIN_MOMENT_LIMIT = VEHICLE.fin_moment_limit
_P_FIN_AREA = VEHICLE.fin_area
_P_FIN_LIFT_SLOPE = VEHICLE.fin_lift_slope
_P_FIN_POSITION = VEHICLE.fin_position
_P_FIN_STALL_ANGLE = VEHICLE.fin_stall_angle
_P_G = VEHICLE.g
_P_LENGTH = VEHICLE.length
_P_MASS = VEHICLE.mass
_P_PITCH_DAMPING = VEHICLE.pitch_damping
_P_R_CM = VEHICLE.r_cm
_P_R_SP = VEHICLE.r_sp
_P_RHO = VEHICLE.rho
_P_ROLL_DAMPING = VEHICLE.roll_damping
_P_YAW_DAMPING = VEHICLE.yaw_damping


@compiled
def _sum16(values):
    """numpy's pairwise sum of 16 values (8 partial sums)."""
    r = (values[0] + values[8], values[1] + values[9], values[2] + values[10],
         values[3] + values[11], values[4] + values[12], values[5] + values[13],
         values[6] + values[14], values[7] + values[15])
    return ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))


@compiled
def _strip(packed, a, b, c, n, added, body_mass, work):
    """The strip model's sections of the ellipsoid (``VehicleModel.strip_sections``
    over ``EllipsoidHull.sections``, in numpy's operations): their centroids
    and masses into ``packed``. ``work`` is scratch of 5 MAX_SECTIONS + 64."""
    volume, sway, heave = work[0:n], work[n:2 * n], work[2 * n:3 * n]
    terms = work[5 * n:5 * n + 64]
    step = (a - -a) / n                       # numpy.linspace(-a, a, n + 1)
    for i in range(n):
        low = i * step + -a
        high = a if i == n - 1 else (i + 1) * step + -a
        half = 0.5 * (high - low)
        middle = 0.5 * (low + high)
        for j in range(16):
            x = middle + half * _NODES[j]
            w = half * _WEIGHTS[j]
            ratio = x / a
            profile = math.sqrt(max(1.0 - ratio * ratio, 0.0))
            area = math.pi * b * c * (profile * profile)
            terms[j] = w * area
            terms[16 + j] = w * area * x
            across, upright = c * profile, b * profile
            terms[32 + j] = w * (math.pi * (across * across))
            terms[48 + j] = w * (math.pi * (upright * upright))
        volume[i] = _sum16(terms[0:16])
        packed[_SECTIONS + 4 * i] = _sum16(terms[16:32]) / volume[i]
        sway[i], heave[i] = _sum16(terms[32:48]), _sum16(terms[48:64])
    total_volume = pairwise_sum(volume, 0, n)
    total_sway, total_heave = pairwise_sum(sway, 0, n), pairwise_sum(heave, 0, n)
    fluid0, fluid1, fluid2 = added[0] + body_mass, added[1] + body_mass, added[2] + body_mass
    for i in range(n):
        share = volume[i] / total_volume
        packed[_SECTIONS + 4 * i + 1] = fluid0 * share
        packed[_SECTIONS + 4 * i + 2] = (fluid1 - added[1]) * share + added[1] * sway[i] / total_sway
        packed[_SECTIONS + 4 * i + 3] = ((fluid2 - added[2]) * share
                                         + added[2] * heave[i] / total_heave)
    packed[_N_SECTIONS] = n


@compiled
def pack_ellipsoid(parameters, packed, work, n_sections):
    """The vehicle's fields of ``packed`` (``abi.MODEL``; the seaway's are
    left as they are) for the ellipsoid ``parameters`` (``abi.VEHICLE``),
    neutrally buoyant, inertia uniform about the CM; the point model of the
    wave forcing for ``n_sections`` 0, else the strip model in that many
    sections. ``work`` is scratch of ``abi.VEHICLE_WORK``. Returns False for
    a singular mass matrix."""
    mass, rho, g = parameters[_P_MASS], parameters[_P_RHO], parameters[_P_G]
    a, b, c = (0.5 * parameters[_P_LENGTH], 0.5 * parameters[_P_BEAM],
               0.5 * parameters[_P_DRAFT])
    r_cm = parameters[_P_R_CM]
    # Lamb's added mass (ellipsoid.added_mass)
    displaced_mass = rho * (4.0 / 3.0 * math.pi * a * b * c)
    scale = 2.0 / 3.0 * a * b * c
    a2, b2, c2 = a * a, b * b, c * c
    alpha0 = scale * carlson_rd_unchecked(b2, c2, a2)
    beta0 = scale * carlson_rd_unchecked(c2, a2, b2)
    gamma0 = scale * carlson_rd_unchecked(a2, b2, c2)
    added = (alpha0 / (2.0 - alpha0) * displaced_mass, beta0 / (2.0 - beta0) * displaced_mass,
             gamma0 / (2.0 - gamma0) * displaced_mass,
             rotational_added_inertia(displaced_mass, b2, c2, beta0, gamma0),
             rotational_added_inertia(displaced_mass, c2, a2, gamma0, alpha0),
             rotational_added_inertia(displaced_mass, a2, b2, alpha0, beta0))
    # uniform inertia about the CM, moved to the CB (vehicle.inertia_about_cb), r = (0, 0, r_cm)
    r2 = 0.0 * 0.0 + 0.0 * 0.0 + r_cm * r_cm
    jxx = mass * (b * b + c * c) / 5.0 + mass * (r2 * 1.0 - 0.0 * 0.0)
    jyy = mass * (a * a + c * c) / 5.0 + mass * (r2 * 1.0 - 0.0 * 0.0)
    jzz = mass * (a * a + b * b) / 5.0 + mass * (r2 * 1.0 - r_cm * r_cm)
    # M_b = [[m I, -m hat(r)], [m hat(r), J]]; hat(r) has -r_cm at (0, 1), r_cm at (1, 0)
    rigid = work[108:144]
    for i in range(36):
        rigid[i] = 0.0
    for i in range(3):
        rigid[7 * i] = mass
    rigid[6 * 0 + 4] = -mass * -r_cm     # -m hat(r)[0, 1]
    rigid[6 * 1 + 3] = -mass * r_cm      # -m hat(r)[1, 0]
    rigid[6 * 3 + 1] = mass * -r_cm      # m hat(r)[0, 1]
    rigid[6 * 4 + 0] = mass * r_cm       # m hat(r)[1, 0]
    rigid[21], rigid[28], rigid[35] = jxx, jyy, jzz
    body_mass = mass          # the paper's Mbar holds m (neutral buoyancy)
    for i in range(36):
        packed[_FLUID + i] = 0.0
        packed[_BODY + i] = rigid[i]
    for i in range(6):
        packed[_FLUID + 7 * i] = added[i] + (body_mass if i < 3 else 0.0)
        packed[_BODY + 7 * i] = rigid[7 * i] - (body_mass if i < 3 else 0.0)
    total = work[0:36]
    for i in range(36):
        total[i] = rigid[i]
    for i in range(6):
        total[7 * i] = rigid[7 * i] + added[i]
    if not invert(total, packed[_INVERSE:_INVERSE + 36], work[36:108]):
        return False
    packed[_SEMI_AXES], packed[_SEMI_AXES + 1], packed[_SEMI_AXES + 2] = a, b, c
    packed[_HULL_REACH] = max(a, b, c)
    packed[_DRAG] = 0.5 * rho * (math.pi * b * c)
    packed[_DRAG + 1] = parameters[_P_CD0]
    # the reference's operations, kept for its bits: the coefficients per radian
    # (a factor 1 in radians), weight minus buoyancy (neutrally buoyant)
    packed[_DRAG + 2] = parameters[_P_CD1] * 1.0 ** 2
    packed[_DRAG + 3] = parameters[_P_CL_ALPHA] * 1.0
    packed[_NET_WEIGHT] = (mass - mass) * g
    packed[_DAMPING] = parameters[_P_ROLL_DAMPING]
    packed[_DAMPING + 1] = parameters[_P_PITCH_DAMPING]
    packed[_DAMPING + 2] = parameters[_P_YAW_DAMPING]
    packed[_LIMIT] = parameters[_P_FIN_MOMENT_LIMIT]
    packed[_ARM] = parameters[_P_R_SP]
    packed[_WEIGHT_ARM], packed[_WEIGHT_ARM + 1] = body_mass * g * 0.0, body_mass * g * 0.0
    packed[_WEIGHT_ARM + 2] = body_mass * g * r_cm
    packed[_HEAVE_SIGN] = 1.0
    # the fin model's constants (the fin input, its first field, is the plant's choice)
    packed[_FINS + 1] = 0.5 * rho * parameters[_P_FIN_AREA] * parameters[_P_FIN_LIFT_SLOPE]
    packed[_FINS + 2] = parameters[_P_FIN_POSITION]
    packed[_FINS + 3] = parameters[_P_FIN_STALL_ANGLE]
    packed[_N_DISCS], packed[_N_SECTIONS] = 0.0, 0.0
    if n_sections > 0:
        _strip(packed, a, b, c, n_sections, added, body_mass, work[144:])
    return True
