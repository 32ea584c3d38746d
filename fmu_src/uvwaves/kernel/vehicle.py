"""The paper's ellipsoid vehicle packed in the kernel from its parameters.

What :meth:`uvwaves.vehicle.VehicleParameters.vehicle`,
:meth:`uvwaves.dynamics.VehicleModel.from_vehicle` and
:func:`uvwaves.fastpath.pack_model` compute in Python for the plant FMU's
default vehicle (the ellipsoid of Table I with the point model of the wave
forcing; docs/theory.rst §4-§5), in the same operations and order: the
volume, Lamb's integrals (Carlson's R_D, ``ellipsoid.carlson_rd_unchecked``,
the same function), the uniform inertia moved to the CB, the rigid-body and
fluid mass matrices, the drag scale, the weight's moment arm. Every field is
Python's to the last bit but the inverse mass matrix, which the reference
takes from LAPACK (numpy.linalg.inv); here it is Gauss-Jordan elimination
with partial pivoting, equal to 1e-15 of the matrix's scale.

The parameters come checked (``VehicleParameters``' checks are the
reference), laid out by ``abi.VEHICLE``.
"""

import math

from ..ellipsoid import carlson_rd_unchecked, rotational_added_inertia
from . import compiled
from .abi import MODEL, VEHICLE

__all__ = ["pack_ellipsoid", "invert"]

_FLUID, _BODY, _INVERSE = MODEL.fluid, MODEL.body, MODEL.inverse
_SEMI_AXES, _HULL_REACH = MODEL.semi_axes, MODEL.hull_reach
_DRAG, _NET_WEIGHT, _DAMPING, _LIMIT = MODEL.drag, MODEL.net_weight, MODEL.damping, MODEL.limit
_ARM, _WEIGHT_ARM, _HEAVE_SIGN = MODEL.arm, MODEL.weight_arm, MODEL.heave_sign
_N_DISCS, _N_SECTIONS = MODEL.n_discs, MODEL.n_sections
# the parameters' offsets, as numbers numba takes as constants
_P_BEAM = VEHICLE.beam
_P_CD0 = VEHICLE.cd0
_P_CD1 = VEHICLE.cd1
_P_CL_ALPHA = VEHICLE.cl_alpha
_P_DRAFT = VEHICLE.draft
_P_FIN_MOMENT_LIMIT = VEHICLE.fin_moment_limit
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
def invert(matrix, inverse, work):
    """``inverse`` = the inverse of the 6 x 6 row-major ``matrix`` (flat, 36)
    by Gauss-Jordan elimination with partial pivoting; ``work`` (72) is
    scratch. Returns False for a singular matrix."""
    for i in range(6):
        for j in range(6):
            work[12 * i + j] = matrix[6 * i + j]
            work[12 * i + 6 + j] = 1.0 if i == j else 0.0
    for column in range(6):
        pivot = column
        for row in range(column + 1, 6):
            if abs(work[12 * row + column]) > abs(work[12 * pivot + column]):
                pivot = row
        if work[12 * pivot + column] == 0.0:
            return False
        if pivot != column:
            for j in range(12):
                work[12 * pivot + j], work[12 * column + j] = (work[12 * column + j],
                                                               work[12 * pivot + j])
        scale = 1.0 / work[12 * column + column]
        for j in range(12):
            work[12 * column + j] *= scale
        for row in range(6):
            if row != column:
                factor = work[12 * row + column]
                if factor != 0.0:
                    for j in range(12):
                        work[12 * row + j] -= factor * work[12 * column + j]
    for i in range(6):
        for j in range(6):
            inverse[6 * i + j] = work[12 * i + 6 + j]
    return True


@compiled
def pack_ellipsoid(parameters, packed, work):
    """The vehicle's fields of ``packed`` (``abi.MODEL``; the seaway's are
    left as they are) for the ellipsoid ``parameters`` (``abi.VEHICLE``),
    neutrally buoyant, inertia uniform about the CM, the point model.
    ``work`` is scratch of 144. Returns False for a singular mass matrix."""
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
    packed[_N_DISCS], packed[_N_SECTIONS] = 0.0, 0.0
    return True
