"""Equations of motion: the paper's eq. (3) with its forces, and RK4.

The state vector is ``s = (X, q, nu)`` with 13 entries: inertial position
``X = (x, y, z)`` [m] (z down), the body-to-inertial unit quaternion
``q = (q0, q1, q2, q3)`` and the body velocity ``nu = (u, v, w, p, q, r)``
[m/s, rad/s] of the CB. The dynamics integrate ``nu`` in the inertial form
of eq. (3) (docs/theory.rst §1.3)::

    (M_f + M_b) nu_dot = (M_f + Mbar) (vf_dot; 0)
                         - [[hat(w) + Phi, 0], [hat(v_r), hat(w)]] (M_f + Mbar) nu_r
                         - [[hat(w), 0], [hat(v), hat(w)]] (M_b - Mbar) nu
                         + (f; tau)

with ``v_f = R^T V_f(X, t)``, ``v_r = v - v_f``, ``nu_r = (v_r; w)``, the
body-axes flow gradient ``Phi = R^T G^T R`` and the total flow derivative
``vf_dot = hat(v_f) w + R^T dV_f/dt + Phi^T v``. ``f`` and ``tau`` collect
gravity and buoyancy, lift and drag on the relative velocity, rotational
damping, thrust and the stern planes, all about the CB in body axes.
"""

import math

import numpy as np

from .attitude import (euler_from_rotation, quaternion_derivative, quaternion_from_euler,
                       rotation_matrix)
from .control import stern_plane_wrench
from .ellipsoid import rigid_body_mass
from .fins import FIN_INPUTS, fin_wrench
from .hydrostatics import (disc_shares, reach_along, section_shapes, wetted_discs,
                           wetted_ellipsoid, wetted_sections)
from .matrices import inverse
from .validation import require_choice, require_finite, require_positive

__all__ = ["STATE_SIZE", "OUTPUTS", "OUTPUT_NAMES", "KINEMATIC_OUTPUT_NAMES", "STATE_OUTPUT_NAMES", "WAVE_FORCINGS", "VehicleModel",
           "STATES",
           "initial_state", "rk4_step"]

#: The wave forcing models: the paper's point model, the strip model.
WAVE_FORCINGS = ("point", "strip")

#: Length of the state vector ``(X, q, nu)``.
STATE_SIZE = 13

#: The state's entries as a Model Exchange host sees them (docs/theory.rst
#: §12): name, unit, nominal magnitude (what a variable-step solver scales its
#: error by) and description. Position and velocity are the outputs of the same
#: names; the quaternion's four are variables of their own.
STATES = (
    ("x", "m", 10.0, None), ("y", "m", 10.0, None), ("z", "m", 10.0, None),
    ("quaternion_0", "1", 1.0, "Attitude quaternion q0, scalar part (body to NED)"),
    ("quaternion_1", "1", 1.0, "Attitude quaternion q1, first vector part (body to NED)"),
    ("quaternion_2", "1", 1.0, "Attitude quaternion q2, second vector part (body to NED)"),
    ("quaternion_3", "1", 1.0, "Attitude quaternion q3, third vector part (body to NED)"),
    ("u", "m/s", 1.0, None), ("v", "m/s", 1.0, None), ("w", "m/s", 1.0, None),
    ("p", "rad/s", 0.1, None), ("q", "rad/s", 0.1, None), ("r", "rad/s", 0.1, None))
assert len(STATES) == STATE_SIZE

#: What the plant reports (:meth:`VehicleModel.outputs`), as named in the plant
#: FMU: name, unit and description of each.
OUTPUTS = (
    ("x", "m", "North position of the centre of buoyancy (NED)"),
    ("y", "m", "East position of the centre of buoyancy (NED)"),
    ("z", "m", "Depth of the centre of buoyancy (NED, positive down)"),
    ("phi", "rad", "Roll angle (ZYX Euler)"),
    ("theta", "rad", "Pitch angle (ZYX Euler, positive nose up)"),
    ("psi", "rad", "Yaw angle (ZYX Euler, from North towards East)"),
    ("u", "m/s", "Surge velocity, body axes"),
    ("v", "m/s", "Sway velocity, body axes"),
    ("w", "m/s", "Heave velocity, body axes"),
    ("p", "rad/s", "Roll rate, body axes"),
    ("q", "rad/s", "Pitch rate, body axes"),
    ("r", "rad/s", "Yaw rate, body axes"),
    ("wave_elevation", "m", "Free-surface elevation above the vehicle (positive up)"),
    ("flow_u", "m/s", "Background flow at the CB, body x component"),
    ("flow_v", "m/s", "Background flow at the CB, body y component"),
    ("flow_w", "m/s", "Background flow at the CB, body z component"),
    ("flow_du", "m/s2", "Total time derivative of the body-axes flow along the motion, "
                        "x component"),
    ("flow_dv", "m/s2", "Total time derivative of the body-axes flow along the motion, "
                        "y component"),
    ("flow_dw", "m/s2", "Total time derivative of the body-axes flow along the motion, "
                        "z component"),
    ("wetted_fraction", "1", "Fraction of the hull's volume under the free surface (1: "
                             "submerged; below 1: the hull has broken the surface)"),
    ("antenna_clearance", "m", "Height of the GPS antenna (antenna_x, antenna_z) above the "
                               "free surface over it (> 0: out of the water)"),
)
OUTPUT_NAMES = tuple(name for name, _, _ in OUTPUTS)
#: The outputs of the motion and of the flow at the CB: what a law may read
#: (the others, of the hull at the surface, are reported only).
KINEMATIC_OUTPUT_NAMES = OUTPUT_NAMES[:OUTPUT_NAMES.index("flow_dw") + 1]
#: The outputs that come from the state alone (position, attitude, velocity).
STATE_OUTPUT_NAMES = OUTPUT_NAMES[:12]


def _cross(a, b):
    # Far cheaper than numpy.cross for one pair of 3-vectors.
    return np.array((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]))


def initial_state(position=(0.0, 0.0, 12.0), euler=(0.0, 0.0, 0.0),
                  velocity=(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)):
    """Build a state vector from position [m], ZYX Euler angles [rad] and
    body velocity ``(u, v, w, p, q, r)`` [m/s, rad/s].

    The default is the paper's start: at rest, level, 12 m deep.
    """
    position = [require_finite(name, value) for name, value in zip(("x0", "y0", "z0"), position)]
    euler = [require_finite(name, value) for name, value in zip(("phi0", "theta0", "psi0"), euler)]
    velocity = [require_finite(name, value)
                for name, value in zip(("u0", "v0", "w0", "p0", "q0", "r0"), velocity)]
    return np.concatenate((position, quaternion_from_euler(*euler), velocity))


def rk4_step(derivative, t, state, step):
    """One classical fourth-order Runge-Kutta step of ``state_dot = f(t, s)``.

    The quaternion part is renormalised afterwards; that projection keeps
    the attitude on the unit sphere without changing the order.
    """
    k1 = derivative(t, state)
    k2 = derivative(t + 0.5 * step, state + (0.5 * step) * k1)
    k3 = derivative(t + 0.5 * step, state + (0.5 * step) * k2)
    k4 = derivative(t + step, state + step * k3)
    new = state + (step / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
    new[3:7] /= math.sqrt(new[3] ** 2 + new[4] ** 2 + new[5] ** 2 + new[6] ** 2)
    return new


class VehicleModel:
    """Constant matrices and coefficients of eq. (3) for one vehicle.

    Parameters
    ----------
    mass : float
        ``m`` [kg], the mass in ``Mbar = diag(m, m, m, 0, 0, 0)`` (the
        displaced fluid's).
    rigid_body_mass : array_like, shape (6, 6)
        ``M_b`` about the CB.
    added_mass : array_like, shape (6, 6)
        ``M_f`` about the CB.
    center_of_mass : array_like, shape (3,)
        ``r_cm`` in body axes [m].
    gravity : float
        ``g`` [m/s^2]; its moment about the CB is ``m g r_cm x R^T i3``.
    net_weight : float
        Weight minus the whole hull's buoyancy [N], acting along ``i3`` (0
        when neutral).
    buoyancy : float
        The whole hull's buoyancy [N]: where the hull reaches the surface
        only its wetted part buoys it, at that part's centroid
        (:mod:`uvwaves.hydrostatics`).
    rho, reference_area, cd0, cd1, cl_alpha : float
        Density [kg/m^3], area [m^2] and per-radian coefficients of the
        quasi-steady lift and drag on the relative velocity (docs/theory.rst §6).
    damping : array_like, shape (3,)
        Linear rotational damping ``tau_d = -damping * omega`` [N m s].
    r_sp, fin_moment_limit, heave_fin_sign : float
        Stern-plane arm [m], moment saturation [N m] and heave sign (eq. 9).
    fin_input : {"moments", "angles"}
        What the control's last two entries are: the paper's moments
        (eq. 9), or the stern-plane and rudder angles [rad], whose force
        the fin model gives (:mod:`uvwaves.fins`).
    fin_lift_scale, fin_position, fin_stall_angle : float
        The fin model's ``rho S C_L_alpha / 2`` [kg/m], position ``x_f``
        [m] and stall angle [rad].
    semi_axes : array_like, shape (3,), optional
        Ellipsoid semi-axes [m], for the hydrostatics and the hull's extent.
    hull_discs : array_like, shape (n, 4), optional
        For any other hull: discs normal to ``b1`` (centre x, y, z, radius
        [m]) whose union holds the hull (``Hull.clearance_discs``).
    body_mass : float, optional
        The vehicle's own mass [kg] (its weight's moment arm); default ``mass``.
    antenna : array_like, shape (3,)
        The GPS antenna's point, body axes from the CB [m].
    surface_radiation : uvwaves.radiation.SurfaceRadiation, optional
        The change of ``M_f`` and the radiation damping near the surface
        (:meth:`near_surface`); none: the deep ``M_f`` everywhere.
    """

    def __init__(self, mass, rigid_body_mass, added_mass, center_of_mass=(0.0, 0.0, 0.0),
                 gravity=0.0, net_weight=0.0, buoyancy=0.0, rho=0.0, reference_area=0.0,
                 cd0=0.0, cd1=0.0, cl_alpha=0.0, damping=(0.0, 0.0, 0.0),
                 r_sp=1.0, fin_moment_limit=0.0, heave_fin_sign=1, semi_axes=None,
                 hull_discs=None, body_mass=None, fin_input="moments", fin_lift_scale=0.0,
                 fin_position=-1.0, fin_stall_angle=0.0, antenna=(0.0, 0.0, 0.0),
                 surface_radiation=None):
        self.mass = require_positive("mass", mass)
        body_mass = self.mass if body_mass is None else require_positive("body_mass", body_mass)
        self.rigid_body_mass = np.array(rigid_body_mass, dtype=float)
        self.added_mass = np.array(added_mass, dtype=float)
        self.center_of_mass = np.array(center_of_mass, dtype=float)
        self.gravity = float(gravity)
        self.net_weight = float(net_weight)
        self.buoyancy = float(buoyancy)
        self.drag_scale = 0.5 * rho * reference_area
        self.cd0, self.cd1, self.cl_alpha = float(cd0), float(cd1), float(cl_alpha)
        self.damping = np.array(damping, dtype=float)
        self.r_sp = float(r_sp)
        self.fin_moment_limit = float(fin_moment_limit)
        self.heave_fin_sign = heave_fin_sign
        self.fin_input = require_choice("fin_input", fin_input, FIN_INPUTS)
        self.fin_lift_scale = float(fin_lift_scale)
        self.fin_position = float(fin_position)
        self.fin_stall_angle = float(fin_stall_angle)
        self.antenna = np.array(antenna, dtype=float)
        self.semi_axes = None if semi_axes is None else np.array(semi_axes, dtype=float)
        self.hull_discs = None if hull_discs is None else np.array(hull_discs, dtype=float)
        #: each disc's share of the hull's volume, for the hydrostatics
        self.disc_shares = None if hull_discs is None else disc_shares(self.hull_discs)
        self.strip = None   # the strip model's sections: (x [m], masses [kg] (n, 3))
        #: the strip sections as slabs for the hydrostatics (hydrostatics.section_shapes)
        self.strip_shapes = None
        #: the strip sections' added masses near the surface (surface_sections)
        self.surface_strip = None
        #: no hull point is farther from the CB than this [m]
        if self.hull_discs is not None:
            self.hull_reach = float(np.max(np.linalg.norm(self.hull_discs[:, :3], axis=1)
                                           + self.hull_discs[:, 3]))
        else:
            self.hull_reach = 0.0 if self.semi_axes is None else float(np.max(self.semi_axes))

        mass_bar = np.diag((self.mass,) * 3 + (0.0,) * 3)
        self.mass_matrix = self.rigid_body_mass + self.added_mass
        self.fluid_mass = self.added_mass + mass_bar          # M_f + Mbar
        self.body_mass_excess = self.rigid_body_mass - mass_bar  # M_b - Mbar
        self.inverse_mass = inverse(self.mass_matrix)
        self.weight_moment_arm = body_mass * self.gravity * self.center_of_mass
        #: the added mass and wave damping near the surface (uvwaves.radiation)
        self.surface_radiation = surface_radiation
        if surface_radiation is not None:
            change = surface_radiation.added_mass
            #: M_f + Mbar, M_b + M_f and B at each of its depths
            self.surface_fluid = self.fluid_mass + change
            self.surface_mass = self.mass_matrix + change
            for depth, mass in zip(surface_radiation.depths, self.surface_mass):
                if np.min(np.linalg.eigvalsh(mass)) <= 0.0:
                    raise ValueError(f"parameter 'surface_radiation' is not allowed: its added "
                                     f"mass at depth {depth!r} m leaves a mass matrix that is "
                                     "not positive definite")
            self.surface_damping = surface_radiation.damping

    @classmethod
    def from_parameters(cls, parameters, wave_forcing="point", n_sections=16,
                        fin_input="moments"):
        """The model of a :class:`~uvwaves.vehicle.VehicleParameters`."""
        return cls.from_vehicle(parameters.vehicle(), wave_forcing, n_sections, fin_input)

    def strip_sections(self, hull, n_sections):
        """The strip model of the wave forcing: the hull cut into ``n_sections``.

        The paper's point model takes the flow at the CB only: the wave force
        is ``(M_f + Mbar)[:, :3] vf_dot(CB)``, exact for a flow uniform over
        the hull (a body small against the wavelength). The strip model lets
        each section feel the flow at its own centroid ``r_i = (x_i, 0, 0)``:
        a slender section of volume ``V_i`` in a flow accelerating at ``a``
        takes the Froude-Krylov force ``rho V_i a`` and the added-mass force
        ``m'_i a`` of its cross-section (2-D added mass: an ellipse of
        half-width p and half-height q has ``rho pi q^2`` across,
        ``rho pi p^2`` up and down; G. I. Taylor's long-wave inertia force,
        as in strip theory), ``a`` the flow's rate of change following the
        section (:meth:`flow_in_body` at ``r_i``, moving with ``v + omega x
        r_i``). Slender-body theory overestimates the 3-D added mass
        (no end effects); the end correction scales each direction's section
        masses so that their sums are the point model's ``Mbar + M_f``
        (Froude-Krylov part by volume, added part by the 2-D added mass),
        and the forcing is the point model's plus the sections' share of the
        flow's variation along the hull::

            F = K vf_dot(CB) + sum_i m_i (vf_dot(r_i) - vf_dot(CB)),
            M = K_M vf_dot(CB) + sum_i r_i x m_i (vf_dot(r_i) - vf_dot(CB))

        so that in a uniform flow both are the point model's exactly. The
        variation gives the pitch and yaw moments of a long hull in shorter
        waves that the point model lacks. Assumed: sections on the hull's
        axis, the section added masses the deep fluid's but near the surface
        (:meth:`surface_sections`), the relative-velocity terms (lift, drag,
        Munk) still at the CB.

        Returns
        -------
        (x, masses, added) : ndarray (n,), ndarray (n, 3), ndarray (n, 3)
            Section centroids [m], their masses along b1, b2, b3 [kg] and the
            added-mass part of those [kg].
        """
        x, volume, sway, heave = hull.sections(n_sections)
        share = volume / volume.sum()
        fluid = np.diag(self.fluid_mass)[:3]
        added = np.diag(self.added_mass)[:3]
        froude_krylov = fluid - added
        masses, parts = np.empty((len(x), 3)), np.empty((len(x), 3))
        parts[:, 0] = added[0] * share
        parts[:, 1] = added[1] * sway / sway.sum()
        parts[:, 2] = added[2] * heave / heave.sum()
        masses[:, 0] = fluid[0] * share
        masses[:, 1] = froude_krylov[1] * share + parts[:, 1]
        masses[:, 2] = froude_krylov[2] * share + parts[:, 2]
        return x, masses, parts

    def surface_sections(self):
        """The strip sections' added masses at each depth of the near-surface
        table (docs/theory.rst §17): section ``i``'s added-mass part along
        ``b_j`` becomes ``a_ij (1 + alpha_j + beta_j x_i^2)``, with ``alpha``
        and ``beta`` making the sections' sum grow as the table's translational
        added mass does, and their second moment ``sum x^2 a`` as its
        rotational one (b2: sway and yaw; b3: heave and pitch; b1: surge, its
        sum only). So the flow's variation along the hull forces and turns
        the hull at the surface by the table's added mass, not the deep one.

        Returns
        -------
        ndarray, shape (n_depths, 6)
            ``(alpha_1, beta_1, alpha_2, beta_2, alpha_3, beta_3)`` at each
            depth [-, 1/m^2]; 0 at the table's last (the deep fluid).
        """
        x, _, parts = self.strip
        coefficients = np.zeros((len(self.surface_radiation.depths), 6))
        for k, fluid in enumerate(self.surface_fluid):
            for j, rotational in ((0, None), (1, 5), (2, 4)):
                growth = ((fluid[j, j] - self.fluid_mass[j, j]) / self.added_mass[j, j])
                if rotational is None:
                    coefficients[k, 2 * j] = growth
                    continue
                turning = ((fluid[rotational, rotational] - self.fluid_mass[rotational, rotational])
                           / self.added_mass[rotational, rotational])
                s0 = s2 = s4 = 0.0
                for position, part in zip(x, parts[:, j]):
                    square = position * position
                    s0 += part
                    s2 += square * part
                    s4 += square * square * part
                determinant = s0 * s4 - s2 * s2
                if determinant <= 1e-9 * s0 * s4:
                    # (one or two sections: their second moment follows their sum)
                    coefficients[k, 2 * j] = growth
                    continue
                coefficients[k, 2 * j] = (growth * s0 * s4 - turning * s2 * s2) / determinant
                coefficients[k, 2 * j + 1] = s0 * s2 * (turning - growth) / determinant
        return coefficients

    @classmethod
    def from_vehicle(cls, vehicle, wave_forcing="point", n_sections=16, fin_input="moments"):
        """The model of a :class:`~uvwaves.vehicle.Vehicle`; ``wave_forcing``
        "point" (the paper's) or "strip" in ``n_sections`` (see
        :meth:`strip_sections`); ``fin_input`` "moments" (the paper's) or
        "angles" (the fin model, with the vehicle's finless damping)."""
        model = cls._from_vehicle(vehicle, require_choice("fin_input", fin_input, FIN_INPUTS))
        require_choice("wave_forcing", wave_forcing, WAVE_FORCINGS)
        if wave_forcing == "strip":
            model.strip = model.strip_sections(vehicle.hull, n_sections)
            model.strip_shapes = section_shapes(vehicle.hull, n_sections)
            if model.surface_radiation is not None:
                model.surface_strip = model.surface_sections()
        return model

    @classmethod
    def _from_vehicle(cls, vehicle, fin_input):
        v = vehicle
        angles = fin_input == "angles"
        damping = v.finless_damping if angles and v.finless_damping is not None else v.damping
        r_cm = np.array(v.center_of_mass, dtype=float)
        buoyancy = (1.0 + v.reserve_buoyancy) * (v.mass if v.neutral_buoyancy
                                                 else v.rho * v.hull.volume)
        discs = v.hull.clearance_discs()
        return cls(
            mass=v.displaced_mass,
            rigid_body_mass=rigid_body_mass(v.mass, v.inertia, r_cm),
            added_mass=v.added_mass, center_of_mass=r_cm, gravity=v.g,
            net_weight=(v.mass - buoyancy) * v.g, buoyancy=buoyancy * v.g, body_mass=v.mass,
            rho=v.rho, reference_area=v.reference_area, cd0=v.cd0, cd1=v.cd1,
            cl_alpha=v.cl_alpha, damping=damping, r_sp=v.r_sp,
            fin_moment_limit=v.fin_moment_limit, heave_fin_sign=v.heave_fin_sign,
            semi_axes=v.hull.semi_axes if discs is None else None, hull_discs=discs,
            fin_input=fin_input, fin_lift_scale=0.5 * v.rho * v.fin_area * v.fin_lift_slope,
            fin_position=v.fin_position, fin_stall_angle=v.fin_stall_angle,
            antenna=(v.antenna_x, 0.0, v.antenna_z), surface_radiation=v.surface_radiation)

    # ------------------------------------------------------------------
    def lift_drag(self, relative_velocity):
        """Quasi-steady lift, side force and drag [N] on ``v_r`` (docs/theory.rst §6.1)."""
        u_r, v_r, w_r = relative_velocity
        speed_sq = u_r * u_r + v_r * v_r + w_r * w_r
        if speed_sq == 0.0:
            return np.zeros(3)
        speed = math.sqrt(speed_sq)
        alpha = math.atan2(w_r, u_r)
        beta = math.asin(max(-1.0, min(1.0, v_r / speed)))
        pressure_area = self.drag_scale * speed_sq
        drag = pressure_area * (self.cd0 + self.cd1 * (alpha * alpha + beta * beta))
        lift = pressure_area * self.cl_alpha * alpha
        side = -pressure_area * self.cl_alpha * beta
        ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
        return np.array((-drag * ca * cb - side * ca * sb + lift * sa,
                         -drag * sb + side * cb,
                         -drag * sa * cb - side * sa * sb - lift * ca))

    def flow_in_body(self, rotation, velocity, omega, flow_velocity, flow_gradient,
                     flow_acceleration):
        """Body-axes flow ``v_f``, gradient ``Phi`` and total derivative ``vf_dot``."""
        rotation_t = rotation.T
        flow = rotation_t @ flow_velocity
        phi = rotation_t @ flow_gradient.T @ rotation
        flow_rate = _cross(flow, omega) + rotation_t @ flow_acceleration + phi.T @ velocity
        return flow, phi, flow_rate

    def derivative(self, t, state, seaway, control=(0.0, 0.0, 0.0)):
        """Time derivative of the 13-entry state at time ``t`` [s]: the
        kinematics, and ``nu_dot = M^-1 f`` of :meth:`generalized_force`.

        Parameters
        ----------
        t : float
            Time [s].
        state : ndarray, shape (13,)
            ``(X, q, nu)``.
        seaway : uvwaves.waves.Seaway
            The background flow.
        control : tuple of 3 floats
            ``(thrust [N], fin_pitch_moment [N m], fin_yaw_moment [N m])``;
            the moments are saturated and mapped to forces by eq. (9). With
            ``fin_input`` "angles": ``(thrust [N], stern_plane_angle [rad],
            rudder_angle [rad])`` (:meth:`fin_forcing`).
        """
        force, near = self._generalized_force(t, state, seaway, control)
        derivative = np.empty(STATE_SIZE)
        derivative[0:3] = rotation_matrix(state[3:7]) @ state[7:10]
        derivative[3:7] = quaternion_derivative(state[3:7], state[10:13])
        derivative[7:13] = self.inverse_mass @ force if near is None else np.linalg.solve(
            near[1], force)
        return derivative

    def generalized_force(self, t, state, seaway, control=(0.0, 0.0, 0.0)):
        """The generalized force ``f`` of eq. (3) [N; N m], body axes, with the
        flow's part ``(M_f + Mbar)[:, :3] vf_dot`` in it: ``M nu_dot = f``
        (arguments as :meth:`derivative`)."""
        return self._generalized_force(t, state, seaway, control)[0]

    def _generalized_force(self, t, state, seaway, control):
        position, quaternion = state[0:3], state[3:7]
        velocity, omega = state[7:10], state[10:13]
        rotation = rotation_matrix(quaternion)
        flow_velocity, flow_gradient, flow_acceleration = seaway.kinematics(position, t)
        flow, phi, flow_rate = self.flow_in_body(rotation, velocity, omega, flow_velocity,
                                                 flow_gradient, flow_acceleration)
        near = self.near_surface(state, seaway, t)
        fluid, strip = (self.fluid_mass, None) if near is None else (near[0], near[5])
        flow_force = self.flow_forcing(t, state, rotation, seaway, flow_rate, fluid, strip)
        wetted = self.wetted(state, rotation, seaway, t)
        if wetted is not None and wetted[0] < 1.0:
            # the flow acts on the wetted part only (docs/theory.rst §16)
            fraction = wetted[0]
            flow, phi, flow_force = fraction * flow, fraction * phi, fraction * flow_force
        relative = velocity - flow

        fluid_momentum = fluid @ np.concatenate((relative, omega))
        body_momentum = self.body_mass_excess @ state[7:13]
        fluid_linear, fluid_angular = fluid_momentum[:3], fluid_momentum[3:]
        body_linear, body_angular = body_momentum[:3], body_momentum[3:]

        down = rotation[2]  # R^T i3: gravity direction in body axes
        if self.fin_input == "angles":
            fin_force, fin_moment = self.fin_forcing(t, state, rotation, seaway, control)
            thrust_force = (control[0] + fin_force[0], fin_force[1], fin_force[2])
        else:
            thrust_force, fin_moment = stern_plane_wrench(
                control[0], control[1], control[2], self.r_sp, self.fin_moment_limit,
                self.heave_fin_sign)
        force = (self.net_weight * down + self.lift_drag(relative) + thrust_force
                 - _cross(omega, fluid_linear) - phi @ fluid_linear
                 - _cross(omega, body_linear))
        moment = (_cross(self.weight_moment_arm, down) - self.damping * omega
                  + fin_moment
                  - _cross(relative, fluid_linear) - _cross(omega, fluid_angular)
                  - _cross(velocity, body_linear) - _cross(omega, body_angular))
        if wetted is not None:
            # the buoyancy the dry part has lost, at the wetted part's centroid
            fraction, centroid = wetted
            force = force + self.buoyancy * (1.0 - fraction) * down
            moment = moment - self.buoyancy * fraction * _cross(centroid, down)
        generalized = np.concatenate((force, moment)) + flow_force
        if near is not None:
            # the radiation damping, and the rate of the added mass (docs/theory.rst §17):
            # T = 1/2 nu_r^T M_f(h) nu_r gives -dM_f/dh h_dot nu_r + 1/2 (nu_r^T dM_f/dh
            # nu_r) dh/dX, h = z + eta(x, y, t) the submergence, dh/dX = R^T (eta_x, eta_y, 1)
            _, _, damping, gradient, (slope_x, slope_y, rise), _ = near
            moving = np.concatenate((relative, omega))
            earth = rotation @ velocity
            h_rate = earth[2] + rise + slope_x * earth[0] + slope_y * earth[1]
            change = gradient @ moving
            generalized = generalized - damping @ moving - h_rate * change
            generalized[:3] += 0.5 * (moving @ change) * (rotation.T @ (slope_x, slope_y, 1.0))
        return generalized, near

    def near_surface(self, state, seaway, t):
        """``(M_f + Mbar, M_b + M_f, B, dM_f/dh, (eta_x, eta_y, eta_t), S)`` of
        the hull at its submergence ``h`` (the CB's depth below the surface
        over it), interpolated in the
        :class:`~uvwaves.radiation.SurfaceRadiation` table (the slope of its
        interval; 0 above its first depth), with the surface's slopes and
        rate of rise over the CB and the strip sections' added-mass
        coefficients ``S`` (:meth:`surface_sections`; None for the point
        model); or None from the table's last depth on (and without a
        table): the deep model."""
        table = self.surface_radiation
        if table is None or state[2] - seaway.highest_crest >= table.deepest:
            return None
        elevation, slope_x, slope_y, rise = seaway.surface_motion(state[0], state[1], t)
        depth = state[2] + elevation
        if depth >= table.deepest:
            return None
        k, w = table.interval(depth)
        gradient = np.zeros((6, 6)) if depth <= table.depths[0] else (
            (self.surface_fluid[k + 1] - self.surface_fluid[k])
            / (table.depths[k + 1] - table.depths[k]))
        strip = None if self.surface_strip is None else (
            (1.0 - w) * self.surface_strip[k] + w * self.surface_strip[k + 1])
        return (*((1.0 - w) * values[k] + w * values[k + 1] for values in (
            self.surface_fluid, self.surface_mass, self.surface_damping)), gradient,
            (slope_x, slope_y, rise), strip)

    def wetted(self, state, rotation, seaway, t):
        """The hull's wetted volume fraction and centroid (body axes, from the
        CB [m]) under the plane tangent to the surface over the CB
        (:func:`~uvwaves.hydrostatics.wetted_ellipsoid`, or
        :func:`~uvwaves.hydrostatics.wetted_discs` for a hull of discs; with
        the strip model, :func:`~uvwaves.hydrostatics.wetted_sections`, each
        section under the plane tangent to the surface over its own centroid;
        docs/theory.rst §16), or None where the hull is under water for sure
        (deeper than the highest crest and the hull's reach along the
        steepest slope)."""
        if state[2] - seaway.highest_crest > self.hull_reach * math.sqrt(
                1.0 + seaway.steepest_slope ** 2):
            return None
        if self.strip is not None:
            x = self.strip[0]
            centroids = state[0:3] + np.outer(x, rotation[:, 0])
            surface = np.array([seaway.surface(px, py, t) for px, py in centroids[:, :2]])
            return wetted_sections(x, self.strip_shapes, rotation,
                                   centroids[:, 2] + surface[:, 0], surface[:, 1:])
        elevation, slope_x, slope_y = seaway.surface(state[0], state[1], t)
        if self.hull_discs is None:
            return wetted_ellipsoid(self.semi_axes, rotation, state[2] + elevation,
                                    (slope_x, slope_y))
        return wetted_discs(self.hull_discs, self.disc_shares, rotation, state[2] + elevation,
                            (slope_x, slope_y))

    def fin_velocity(self, t, state, rotation, seaway):
        """The fins' velocity through the water [m/s], body axes: the body's
        at ``(x_f, 0, 0)`` less the background flow at the fins' position."""
        arm = np.array((self.fin_position, 0.0, 0.0))
        flow_velocity, _, _ = seaway.kinematics(state[0:3] + rotation @ arm, t)
        return state[7:10] + _cross(state[10:13], arm) - rotation.T @ flow_velocity

    def fin_forcing(self, t, state, rotation, seaway, control):
        """The fins' force and moment [N, N m] at the angles ``control[1:3]``
        (:func:`uvwaves.fins.fin_wrench`; docs/theory.rst §15)."""
        return fin_wrench(control[1], control[2], self.fin_velocity(t, state, rotation, seaway),
                          self.fin_lift_scale, self.fin_position, self.fin_stall_angle)

    def flow_forcing(self, t, state, rotation, seaway, flow_rate, fluid=None, strip=None):
        """The force and moment [6] of the flow's rate of change, ``flow_rate`` at
        the CB: ``(M_f + Mbar)[:, :3] vf_dot`` (the point model), plus the strip
        model's share of its variation along the hull (:meth:`strip_sections`).
        On a hull held still it is the whole linear wave force. ``fluid``: the
        ``M_f + Mbar`` in use where it is not the deep one, ``strip`` the
        sections' added-mass coefficients there (:meth:`near_surface`)."""
        total = (self.fluid_mass if fluid is None else fluid)[:, :3] @ flow_rate
        if self.strip is None:
            return total
        velocity, omega = state[7:10], state[10:13]
        for x, masses, parts in zip(*self.strip):
            if strip is not None:
                masses = masses + parts * (strip[0::2] + strip[1::2] * (x * x))
            arm = np.array((x, 0.0, 0.0))
            point = state[0:3] + rotation @ arm
            flow_velocity, flow_gradient, flow_acceleration = seaway.kinematics(point, t)
            _, _, rate = self.flow_in_body(rotation, velocity + _cross(omega, arm), omega,
                                           flow_velocity, flow_gradient, flow_acceleration)
            force = masses * (rate - flow_rate)
            total[:3] += force
            total[3:] += _cross(arm, force)
        return total

    def outputs(self, state, seaway, t, with_flow=True):
        """The plant's outputs at one instant, by :data:`OUTPUT_NAMES`.

        Position [m], ZYX Euler angles [rad], body velocity [m/s, rad/s], the
        free-surface elevation above the vehicle [m], the background flow at
        the CB in body axes [m/s] and its total time derivative along the
        motion [m/s^2], the hull's wetted fraction [-] (:meth:`wetted`) and
        the antenna's height above the surface over it [m]. With
        ``with_flow=False`` only the first twelve (:data:`STATE_OUTPUT_NAMES`),
        which need no seaway evaluation.
        """
        rotation = rotation_matrix(state[3:7])
        if not with_flow:
            values = tuple(state[0:3]) + euler_from_rotation(rotation) + tuple(state[7:13])
            return {name: float(value) for name, value in zip(STATE_OUTPUT_NAMES, values)}
        flow_velocity, flow_gradient, flow_acceleration = seaway.kinematics(state[0:3], t)
        flow, _, flow_rate = self.flow_in_body(rotation, state[7:10], state[10:13], flow_velocity,
                                               flow_gradient, flow_acceleration)
        wetted = self.wetted(state, rotation, seaway, t)
        antenna = state[0:3] + rotation @ self.antenna
        values = (tuple(state[0:3]) + euler_from_rotation(rotation) + tuple(state[7:13])
                  + (seaway.elevation(state[0], state[1], t),) + tuple(flow) + tuple(flow_rate)
                  + (1.0 if wetted is None else wetted[0],
                     -antenna[2] - seaway.elevation(antenna[0], antenna[1], t)))
        return {name: float(value) for name, value in zip(OUTPUT_NAMES, values)}

    def immersion(self, state, seaway, t):
        """Depth of the hull's lowest point below the plane tangent to the free
        surface over the CB [m] (the plane of :meth:`wetted`).

        Negative when all of the hull is out of the water, so that no part
        of it is wet: the plant refuses the step (nothing is modelled then
        but a body thrown clear of the sea).
        """
        rotation = rotation_matrix(state[3:7])
        elevation, slope_x, slope_y = seaway.surface(state[0], state[1], t)
        down = rotation.T @ np.array((slope_x, slope_y, 1.0))
        return float(state[2] + elevation) + reach_along(self.semi_axes, self.hull_discs, down)

    def hull_bottom(self, state):
        """Depth of the hull's lowest point [m] (NED z, positive down): the
        sea bottom must lie below it."""
        rotation = rotation_matrix(state[3:7])
        return float(state[2]) + reach_along(self.semi_axes, self.hull_discs, rotation[2])
