"""A plant's vehicle packed in the kernel: the paper's ellipsoid from its
parameters, or a vehicle file's from the table its build packed. This is
what makes every plant FMU's vehicle constants, in the native library's
compiled backend and in the Python slave alike
(``fastpath.FastPlant.from_parameters``); the Python objects below are the
reference the tests hold it to.

:func:`pack_ellipsoid` computes what :meth:`uvwaves.vehicle.VehicleParameters.vehicle`,
:meth:`uvwaves.dynamics.VehicleModel.from_vehicle` and
:func:`uvwaves.fastpath.pack_model` compute in Python for the plant FMU's
default vehicle (the ellipsoid of Table I; docs/theory.rst §4-§5), in the
same operations and order: the volume, Lamb's integrals (Carlson's R_D,
``ellipsoid.carlson_rd_unchecked``, the same function), the uniform inertia
moved to the CB, the rigid-body and fluid mass matrices, their inverse
(``matrices.invert``, which the reference calls too), the drag scale, the
weight's moment arm, the strip model's sections (§10).

:func:`pack_tuned` starts from a vehicle file's vehicle as
``fastpath.pack_table`` packed it at build time (``abi.TABLE``: its matrices,
buoyancy rule, clearance discs and strip sections) and applies the plant's
parameters as :meth:`uvwaves.vehicle.Vehicle.plant_tuned` does, then
``from_vehicle`` and ``pack_model``'s operations.

Every field is the reference's to the last bit. The parameters come checked
(``Variable.allowed``), laid out by ``abi.VEHICLE``.
"""

import math

import numpy as np

from .. import ellipsoid_surface_table
from ..ellipsoid import carlson_rd_unchecked, rotational_added_inertia
from ..matrices import invert
from .synthesis import pairwise_sum
from . import compiled
from .abi import MAX_SECTIONS, MODEL, TABLE, VEHICLE, table_sections

__all__ = ["pack_ellipsoid", "pack_tuned"]

_FLUID, _BODY, _INVERSE = MODEL.fluid, MODEL.body, MODEL.inverse
_SEMI_AXES, _HULL_REACH = MODEL.semi_axes, MODEL.hull_reach
_DRAG, _NET_WEIGHT, _DAMPING, _LIMIT = MODEL.drag, MODEL.net_weight, MODEL.damping, MODEL.limit
_BUOYANCY = MODEL.buoyancy
_P_RESERVE = VEHICLE.reserve_buoyancy
_ANTENNA, _P_ANTENNA_X, _P_ANTENNA_Z = MODEL.antenna, VEHICLE.antenna_x, VEHICLE.antenna_z
_ARM, _WEIGHT_ARM, _HEAVE_SIGN = MODEL.arm, MODEL.weight_arm, MODEL.heave_sign
_DISCS = MODEL.discs
_FINS = MODEL.fins
_N_DISCS, _N_SECTIONS, _SECTIONS = MODEL.n_discs, MODEL.n_sections, MODEL.sections
_SECTION_ADDED, _SURFACE_SECTIONS = MODEL.section_added, MODEL.surface_sections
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
# the table's
_T_MASS, _T_RHO, _T_CENTER, _T_INERTIA = TABLE.mass, TABLE.rho, TABLE.center_of_mass, TABLE.inertia
_T_ADDED, _T_DISPLACED = TABLE.added_mass, TABLE.displaced_mass
_T_FOLLOWS_MASS, _T_FOLLOWS_DENSITY = TABLE.follows_mass, TABLE.follows_density
_T_VOLUME, _T_NEUTRAL, _T_AREA = TABLE.volume, TABLE.neutral, TABLE.reference_area
_T_HEAVE_SIGN, _T_HAS_FINLESS, _T_FINLESS = TABLE.heave_sign, TABLE.has_finless, TABLE.finless_damping
_T_SEMI_AXES, _T_HULL_REACH, _T_N_DISCS, _T_DISCS = (TABLE.semi_axes, TABLE.hull_reach,
                                                     TABLE.n_discs, TABLE.discs)
_T_SECTIONS, _T_HAS_SECTIONS, _T_LENGTH = TABLE.sections, TABLE.has_sections, TABLE.length
_SHAPES = MODEL.section_shapes
_DISC_VALUES = TABLE["discs"].stop - TABLE["discs"].start
_T_DISC_SHARES, _DISC_SHARES = TABLE.disc_shares, MODEL.disc_shares
_DISC_SHARE_VALUES = TABLE["disc_shares"].stop - TABLE["disc_shares"].start
# abi's offset of a strip model in the table, compiled
_table_sections = compiled(table_sections)
# the near-surface table (uvwaves.radiation): the model's, the table's, the ellipsoid's
_N_DEPTHS, _DEPTHS = MODEL.n_depths, MODEL.surface_depths
_S_FLUID, _S_MASS, _S_DAMPING = MODEL.surface_fluid, MODEL.surface_mass, MODEL.surface_damping
_T_N_DEPTHS, _T_DEPTHS = TABLE.n_depths, TABLE.surface_depths
_T_S_ADDED, _T_S_DAMPING = TABLE.surface_added, TABLE.surface_damping
# (as arrays, which numba compiles in as data: indexing a tuple this long by a
# variable compiles to a branch for every entry)
_E_DEPTHS = np.array(ellipsoid_surface_table.DEPTHS)
_E_ADDED = np.array(ellipsoid_surface_table.ADDED_MASS)
_E_DAMPING = np.array(ellipsoid_surface_table.DAMPING)
_E_COUNT = len(ellipsoid_surface_table.DEPTHS)


@compiled
def _surface_matrices(packed, total, k, change):
    """The near-surface table's ``M_f + Mbar`` and ``M_b + M_f`` at its depth
    ``k`` (VehicleModel.surface_fluid, surface_mass) from the deep ones
    (``packed``'s fluid; ``total``) and that depth's change of the added
    mass ``change`` (36)."""
    for i in range(36):
        packed[_S_FLUID + 36 * k + i] = packed[_FLUID + i] + change[i]
        packed[_S_MASS + 36 * k + i] = total[i] + change[i]


@compiled
def _sum16(values):
    """numpy's pairwise sum of 16 values (8 partial sums)."""
    r = (values[0] + values[8], values[1] + values[9], values[2] + values[10],
         values[3] + values[11], values[4] + values[12], values[5] + values[13],
         values[6] + values[14], values[7] + values[15])
    return ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))


@compiled
def _ellipsoid_sections(a, b, c, n, geometry, terms):
    """``EllipsoidHull.sections(n)`` in numpy's operations: the centroids,
    volumes, sway and heave integrals of the ellipsoid's ``n`` sections into
    ``geometry`` (n values each, in that order); ``terms`` is scratch of 64."""
    x, volume, sway, heave = geometry[0:n], geometry[n:2 * n], geometry[2 * n:3 * n], \
        geometry[3 * n:4 * n]
    step = (a - -a) / n                       # numpy.linspace(-a, a, n + 1)
    for i in range(n):
        low = i * step + -a
        high = a if i == n - 1 else (i + 1) * step + -a
        half = 0.5 * (high - low)
        middle = 0.5 * (low + high)
        for j in range(16):
            position = middle + half * _NODES[j]
            w = half * _WEIGHTS[j]
            ratio = position / a
            profile = math.sqrt(max(1.0 - ratio * ratio, 0.0))
            area = math.pi * b * c * (profile * profile)
            terms[j] = w * area
            terms[16 + j] = w * area * position
            across, upright = c * profile, b * profile
            terms[32 + j] = w * (math.pi * (across * across))
            terms[48 + j] = w * (math.pi * (upright * upright))
        volume[i] = _sum16(terms[0:16])
        x[i] = _sum16(terms[16:32]) / volume[i]
        sway[i], heave[i] = _sum16(terms[32:48]), _sum16(terms[48:64])


@compiled
def _strip(packed, geometry, n, added, displaced_mass, length):
    """The strip model's sections (``VehicleModel.strip_sections``, in numpy's
    operations) from the hull's ``n`` sections (``geometry``: their
    centroids, volumes, sway and heave integrals, n values each) of a hull
    ``length`` long: their centroids and masses, and their shapes
    (``hydrostatics.section_shapes``), into ``packed``. ``added`` holds the
    added masses along b1, b2, b3 at ``[0]``, ``[7]``, ``[14]`` (a 6 x 6
    row-major)."""
    x, volume, sway, heave = geometry[0:n], geometry[n:2 * n], geometry[2 * n:3 * n], \
        geometry[3 * n:4 * n]
    total_volume = pairwise_sum(volume, 0, n)
    total_sway, total_heave = pairwise_sum(sway, 0, n), pairwise_sum(heave, 0, n)
    surge, across, upright = added[0], added[7], added[14]
    fluid0, fluid1, fluid2 = (surge + displaced_mass, across + displaced_mass,
                              upright + displaced_mass)
    for i in range(n):
        share = volume[i] / total_volume
        packed[_SECTIONS + 4 * i] = x[i]
        packed[_SECTIONS + 4 * i + 1] = fluid0 * share
        packed[_SECTIONS + 4 * i + 2] = (fluid1 - across) * share + across * sway[i] / total_sway
        packed[_SECTIONS + 4 * i + 3] = ((fluid2 - upright) * share
                                         + upright * heave[i] / total_heave)
        packed[_SECTION_ADDED + 3 * i] = surge * share
        packed[_SECTION_ADDED + 3 * i + 1] = across * sway[i] / total_sway
        packed[_SECTION_ADDED + 3 * i + 2] = upright * heave[i] / total_heave
        packed[_SHAPES + 3 * i] = share
        packed[_SHAPES + 3 * i + 1] = math.sqrt(heave[i] / (math.pi * (length / n)))
        packed[_SHAPES + 3 * i + 2] = math.sqrt(sway[i] / (math.pi * (length / n)))
    packed[_N_SECTIONS] = n


@compiled
def _surface_sections(packed, n, added):
    """The strip sections' added-mass coefficients at each depth of the
    near-surface table (VehicleModel.surface_sections, in its operations)
    from the packed sections and tables; ``added`` the deep added mass (a
    6 x 6 row-major)."""
    for k in range(int(packed[_N_DEPTHS])):
        fluid = _S_FLUID + 36 * k
        coefficients = _SURFACE_SECTIONS + 6 * k
        for j in range(3):
            rotational = (-1, 5, 4)[j]
            growth = (packed[fluid + 7 * j] - packed[_FLUID + 7 * j]) / added[7 * j]
            packed[coefficients + 2 * j], packed[coefficients + 2 * j + 1] = growth, 0.0
            if rotational < 0:
                continue
            turning = ((packed[fluid + 7 * rotational] - packed[_FLUID + 7 * rotational])
                       / added[7 * rotational])
            s0 = s2 = s4 = 0.0
            for i in range(n):
                position, part = packed[_SECTIONS + 4 * i], packed[_SECTION_ADDED + 3 * i + j]
                square = position * position
                s0 += part
                s2 += square * part
                s4 += square * square * part
            determinant = s0 * s4 - s2 * s2
            if determinant > 1e-9 * s0 * s4:
                packed[coefficients + 2 * j] = ((growth * s0 * s4 - turning * s2 * s2)
                                                / determinant)
                packed[coefficients + 2 * j + 1] = s0 * s2 * (turning - growth) / determinant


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
    # near the surface: the paper's ellipsoid's table carried to these semi-axes
    # (ellipsoid.surface_radiation, radiation.scaled_table)
    packed[_N_DEPTHS] = _E_COUNT
    frequency = math.sqrt(g / c)
    change = work[108:144]        # (the rigid-body mass is packed)
    for k in range(_E_COUNT):
        packed[_DEPTHS + k] = _E_DEPTHS[k] * c
        for i in range(6):
            for j in range(6):
                scale = math.sqrt(added[i] * added[j])
                change[6 * i + j] = _E_ADDED[36 * k + 6 * i + j] * scale
                packed[_S_DAMPING + 36 * k + 6 * i + j] = (
                    _E_DAMPING[36 * k + 6 * i + j] * scale * frequency)
        _surface_matrices(packed, total, k, change)
    total_added = work[36:72]     # the added mass, 6 x 6 (the inversion's scratch is done)
    for i in range(36):
        total_added[i] = 0.0
    for i in range(6):
        total_added[7 * i] = added[i]
    packed[_SEMI_AXES], packed[_SEMI_AXES + 1], packed[_SEMI_AXES + 2] = a, b, c
    packed[_HULL_REACH] = max(a, b, c)
    packed[_DRAG] = 0.5 * rho * (math.pi * b * c)
    packed[_DRAG + 1] = parameters[_P_CD0]
    # the reference's operations, kept for its bits: the coefficients per radian
    # (a factor 1 in radians), weight minus buoyancy (neutrally buoyant, but
    # for the reserve)
    packed[_DRAG + 2] = parameters[_P_CD1] * 1.0 ** 2
    packed[_DRAG + 3] = parameters[_P_CL_ALPHA] * 1.0
    buoyancy = (1.0 + parameters[_P_RESERVE]) * mass
    packed[_NET_WEIGHT] = (mass - buoyancy) * g
    packed[_BUOYANCY] = buoyancy * g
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
    packed[_ANTENNA], packed[_ANTENNA + 1] = parameters[_P_ANTENNA_X], parameters[_P_ANTENNA_Z]
    packed[_N_DISCS], packed[_N_SECTIONS] = 0.0, 0.0
    if n_sections > 0:
        geometry = work[144:144 + 4 * n_sections]
        _ellipsoid_sections(a, b, c, n_sections, geometry, work[144 + 4 * MAX_SECTIONS:])
        _strip(packed, geometry, n_sections, total_added, body_mass, 2.0 * a)
        _surface_sections(packed, n_sections, total_added)
    return True


@compiled
def pack_tuned(table, parameters, packed, work, n_sections, angles):
    """The vehicle's fields of ``packed`` (``abi.MODEL``; the seaway's are
    left as they are) for a vehicle file's ``table`` (``abi.TABLE``) tuned
    by the plant's ``parameters`` (``abi.VEHICLE``; the ellipsoid's
    dimensions unread): ``Vehicle.tuned`` (a new mass scales the inertia and
    a Mbar that holds m, a new density the added mass and a Mbar that holds
    rho V), then ``VehicleModel.from_vehicle`` and ``fastpath.pack_model``,
    in their operations. ``angles``: the fins take angles (the file's
    finless damping, where it gives one, for the parameters' damping). The
    point model for ``n_sections`` 0, else the strip model in that many
    sections (none for a table without sections). ``work`` is scratch of
    ``abi.VEHICLE_WORK``. Returns False for a singular mass matrix."""
    mass, rho, g = parameters[_P_MASS], parameters[_P_RHO], parameters[_P_G]
    new_mass, new_density = mass != table[_T_MASS], rho != table[_T_RHO]
    inertia_scale, added_scale = mass / table[_T_MASS], rho / table[_T_RHO]
    displaced = table[_T_DISPLACED]
    if new_mass and table[_T_FOLLOWS_MASS] == 1.0:
        displaced = mass
    elif new_density and table[_T_FOLLOWS_DENSITY] == 1.0:
        displaced = rho * table[_T_VOLUME]
    center = (table[_T_CENTER], table[_T_CENTER + 1], parameters[_P_R_CM])
    # M_b = [[m I, -m hat(r)], [m hat(r), J]] (ellipsoid.rigid_body_mass)
    hat = (0.0, -center[2], center[1], center[2], 0.0, -center[0], -center[1], center[0], 0.0)
    rigid, added = work[108:144], work[144:180]
    for i in range(3):
        for j in range(3):
            inertia = table[_T_INERTIA + 3 * i + j]
            rigid[6 * i + j] = mass * (1.0 if i == j else 0.0)
            rigid[6 * i + 3 + j] = -mass * hat[3 * i + j]
            rigid[6 * (3 + i) + j] = mass * hat[3 * i + j]
            rigid[6 * (3 + i) + 3 + j] = inertia * inertia_scale if new_mass else inertia
    for i in range(36):
        added[i] = table[_T_ADDED + i] * added_scale if new_density else table[_T_ADDED + i]
    total = work[0:36]
    for i in range(36):
        bar = displaced if i % 7 == 0 and i < 21 else 0.0    # Mbar = diag(m_d I, 0)
        packed[_FLUID + i] = added[i] + bar
        packed[_BODY + i] = rigid[i] - bar
        total[i] = rigid[i] + added[i]
    if not invert(total, packed[_INVERSE:_INVERSE + 36], work[36:108]):
        return False
    # near the surface: the file's table, at the plant's density (Vehicle.tuned)
    n_depths = int(table[_T_N_DEPTHS])
    packed[_N_DEPTHS] = n_depths
    change = work[108:144]        # (the rigid-body mass is packed)
    for k in range(n_depths):
        packed[_DEPTHS + k] = table[_T_DEPTHS + k]
        for i in range(36):
            value, damping = table[_T_S_ADDED + 36 * k + i], table[_T_S_DAMPING + 36 * k + i]
            change[i] = value * added_scale if new_density else value
            packed[_S_DAMPING + 36 * k + i] = damping * added_scale if new_density else damping
        _surface_matrices(packed, total, k, change)
    for i in range(3):
        packed[_SEMI_AXES + i] = table[_T_SEMI_AXES + i]
    packed[_HULL_REACH] = table[_T_HULL_REACH]
    packed[_DRAG] = 0.5 * rho * table[_T_AREA]
    packed[_DRAG + 1] = parameters[_P_CD0]
    packed[_DRAG + 2] = parameters[_P_CD1]
    packed[_DRAG + 3] = parameters[_P_CL_ALPHA]
    buoyancy = (1.0 + parameters[_P_RESERVE]) * (mass if table[_T_NEUTRAL] == 1.0
                                                 else rho * table[_T_VOLUME])
    packed[_NET_WEIGHT] = (mass - buoyancy) * g
    packed[_BUOYANCY] = buoyancy * g
    finless = angles and table[_T_HAS_FINLESS] == 1.0
    for i in range(3):
        packed[_DAMPING + i] = (table[_T_FINLESS + i] if finless
                                else parameters[(_P_ROLL_DAMPING, _P_PITCH_DAMPING,
                                                 _P_YAW_DAMPING)[i]])
    packed[_LIMIT] = parameters[_P_FIN_MOMENT_LIMIT]
    packed[_ARM] = parameters[_P_R_SP]
    weight = mass * g
    for i in range(3):
        packed[_WEIGHT_ARM + i] = weight * center[i]
    packed[_HEAVE_SIGN] = table[_T_HEAVE_SIGN]
    packed[_FINS + 1] = 0.5 * rho * parameters[_P_FIN_AREA] * parameters[_P_FIN_LIFT_SLOPE]
    packed[_FINS + 2] = parameters[_P_FIN_POSITION]
    packed[_FINS + 3] = parameters[_P_FIN_STALL_ANGLE]
    packed[_ANTENNA], packed[_ANTENNA + 1] = parameters[_P_ANTENNA_X], parameters[_P_ANTENNA_Z]
    packed[_N_DISCS] = table[_T_N_DISCS]
    for i in range(_DISC_VALUES):
        packed[_DISCS + i] = table[_T_DISCS + i]
    for i in range(_DISC_SHARE_VALUES):
        packed[_DISC_SHARES + i] = table[_T_DISC_SHARES + i]
    packed[_N_SECTIONS] = 0.0
    if n_sections > 0 and table[_T_HAS_SECTIONS] == 1.0:
        start = _T_SECTIONS + _table_sections(n_sections)
        _strip(packed, table[start:start + 4 * n_sections], n_sections, added, displaced,
               table[_T_LENGTH])
        _surface_sections(packed, n_sections, added)
    return True
