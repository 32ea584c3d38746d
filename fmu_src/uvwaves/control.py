"""Depth and heading control: look-ahead guidance, the PD law, the fin mapping.

Paper eqs. (8) and (9), Table II, and docs/theory.rst §7. All functions are pure;
angles in radians, moments in N m, forces in N.
"""

import dataclasses
import enum
import math
from typing import ClassVar

from .attitude import euler_rates
from .jit import jitable
from .validation import require_finite, require_nonnegative, require_positive

__all__ = ["wrap_angle", "depth_guidance", "saturate", "stern_plane_wrench",
           "vertical_flow", "pd_law", "feedforward_law", "lqr_law", "DepthHeadingPD",
           "DepthHeadingFeedforward", "DepthHeadingLQR", "LQR_STATES", "LQR_GAIN_NAMES",
           "LawNumber"]

# The laws are plain scalar functions marked jitable: Python calls them as
# they are, and the compiled kernel (uvwaves.fastpath) inlines the same code.

_TWO_PI = 2.0 * math.pi


class LawNumber(enum.IntEnum):
    """How the compiled kernel (uvwaves.fastpath) tells the laws apart."""

    PD = 0
    FEEDFORWARD = 1
    LQR = 2


@jitable
def wrap_angle(angle):
    """Wrap an angle [rad] into ``(-pi, pi]``.

    ``angle - 2 pi n`` with ``n`` the nearest whole number of turns: exact
    (Sterbenz) for ``|angle| < 3 pi``, the differences of two wrapped angles.
    """
    wrapped = angle - _TWO_PI * round(angle / _TWO_PI)
    if wrapped <= -math.pi:
        return wrapped + _TWO_PI
    return wrapped - _TWO_PI if wrapped > math.pi else wrapped


@jitable
def depth_guidance(depth, depth_setpoint, look_ahead, vehicle_length):
    """Look-ahead pitch command ``theta_d = atan((z - z_d) / (k_x L))`` [rad].

    Parameters
    ----------
    depth : float
        Depth ``z`` [m], positive down.
    depth_setpoint : float
        Desired depth ``z_d`` [m].
    look_ahead : float
        ``k_x`` [-]; the look-ahead distance is ``k_x L``.
    vehicle_length : float
        ``L`` [m].

    Notes
    -----
    Too deep (``z > z_d``) gives ``theta_d > 0``, nose up, which with forward
    speed reduces the depth.
    """
    return math.atan((depth - depth_setpoint) / (look_ahead * vehicle_length))


@jitable
def saturate(value, limit):
    """Clip ``value`` to ``[-limit, limit]``."""
    return min(limit, max(-limit, value))


def stern_plane_wrench(thrust, pitch_moment, yaw_moment, r_sp, moment_limit,
                       heave_sign=1):
    """Body force and moment of the propeller and stern planes (eq. 9).

    The commanded moments are saturated at ``moment_limit`` first; the
    planes at ``x = -r_sp`` then produce the force
    ``f_c = (f_u, -tau_psi / r_sp, heave_sign * tau_theta / r_sp)`` together
    with the moment ``tau_c = (0, tau_theta, tau_psi)``. ``heave_sign = +1``
    is the sign consistent with ``tau = r x F`` for aft planes; the paper
    prints ``-1`` (docs/theory.rst §7.2).

    Returns
    -------
    force : tuple of 3 floats
        ``f_c`` [N], body axes.
    moment : tuple of 3 floats
        ``tau_c`` [N m] about the CB, body axes.
    """
    tau_theta = saturate(pitch_moment, moment_limit)
    tau_psi = saturate(yaw_moment, moment_limit)
    force = (thrust, -tau_psi / r_sp, heave_sign * tau_theta / r_sp)
    return force, (0.0, tau_theta, tau_psi)


@jitable
def pd_law(gains, z, phi, theta, psi, q, r, pitch_offset, pitch_offset_rate):
    """Eq. (8): ``(thrust, tau_theta, tau_psi)`` [N, N m, N m].

    ``gains`` is :attr:`DepthHeadingPD.gains`; the pitch target is
    ``theta_d + pitch_offset`` moving at ``pitch_offset_rate`` [rad/s]
    (both 0 for the paper's law).
    """
    _, theta_rate, psi_rate = euler_rates(phi, theta, 0.0, q, r)
    theta_target = depth_guidance(z, gains[0], gains[6], gains[7]) + pitch_offset
    tau_theta = gains[2] * (theta_target - theta) - gains[3] * (theta_rate - pitch_offset_rate)
    tau_psi = gains[4] * wrap_angle(gains[1] - psi) - gains[5] * psi_rate
    return gains[8], saturate(tau_theta, gains[9]), saturate(tau_psi, gains[9])


@dataclasses.dataclass(frozen=True)
class DepthHeadingPD:
    """The paper's PD depth-and-heading controller (eq. 8, Table II).

    Parameters
    ----------
    depth_setpoint : float
        ``z_d`` [m].
    heading_setpoint : float
        ``psi_d`` [rad], from ``i1`` towards ``i2``.
    kp_pitch, kd_pitch, kp_yaw, kd_yaw : float
        Gains [N m/rad] and [N m s/rad].
    look_ahead : float
        ``k_x`` [-].
    vehicle_length : float
        ``L`` [m].
    thrust_command : float
        Constant surge thrust ``f_u`` [N].
    moment_limit : float
        Saturation of ``tau_theta`` and ``tau_psi`` [N m].
    """

    depth_setpoint: float = 10.0
    heading_setpoint: float = math.radians(10.0)
    kp_pitch: float = 800.0
    kd_pitch: float = 500.0
    kp_yaw: float = 800.0
    kd_yaw: float = 500.0
    look_ahead: float = 3.0
    vehicle_length: float = 2.0
    thrust_command: float = 50.0
    moment_limit: float = 69.6

    def __post_init__(self):
        for name in ("depth_setpoint", "heading_setpoint", "thrust_command"):
            require_finite(name, getattr(self, name))
        for name in ("kp_pitch", "kd_pitch", "kp_yaw", "kd_yaw", "moment_limit"):
            require_nonnegative(name, getattr(self, name))
        require_positive("look_ahead", self.look_ahead)
        require_positive("vehicle_length", self.vehicle_length)

    #: Plant outputs the law reads, by name (see ``uvwaves.dynamics.OUTPUT_NAMES``).
    inputs: ClassVar[tuple] = ("z", "phi", "theta", "psi", "q", "r")

    #: The law's number in the compiled kernel.
    law_number: ClassVar[LawNumber] = LawNumber.PD

    @property
    def gains(self):
        """The parameters as the tuple :func:`pd_law` reads."""
        return (float(self.depth_setpoint), float(self.heading_setpoint), float(self.kp_pitch),
                float(self.kd_pitch), float(self.kp_yaw), float(self.kd_yaw),
                float(self.look_ahead), float(self.vehicle_length), float(self.thrust_command),
                float(self.moment_limit))

    def __call__(self, z, phi, theta, psi, q, r):
        """Commands ``(thrust, tau_theta, tau_psi)`` from the measured state.

        Parameters are depth [m], Euler angles [rad] and the body rates
        ``q``, ``r`` [rad/s]; ``theta_dot`` and ``psi_dot`` come from the
        ZYX kinematics (the roll rate ``p`` does not enter them).
        """
        return pd_law(self.gains, z, phi, theta, psi, q, r, 0.0, 0.0)


@jitable
def vertical_flow(phi, theta, q, r, flow, flow_rate):
    """Inertial vertical flow ``W`` [m/s] at the vehicle and its rate [m/s^2].

    From the body-axes flow ``v_f`` and its total derivative ``vf_dot``:
    ``W = i3 . R v_f`` and ``W_dot = i3 . R (vf_dot + omega x v_f)``, with
    the roll rate taken as zero (it is not measured by the controller).
    """
    row0, row1, row2 = (-math.sin(theta), math.cos(theta) * math.sin(phi),
                        math.cos(theta) * math.cos(phi))
    fu, fv, fw = flow
    vertical = row0 * fu + row1 * fv + row2 * fw
    # (0, q, r) x v_f = (q fw - r fv, r fu, -q fu)
    rate = (0.0 + row0 * (flow_rate[0] + (q * fw - r * fv)) + row1 * (flow_rate[1] + r * fu)
            + row2 * (flow_rate[2] + -q * fu))
    return vertical, rate


@jitable
def feedforward_law(gains, z, phi, theta, psi, q, r, flow_u, flow_v, flow_w, flow_du, flow_dv,
                    flow_dw):
    """:func:`pd_law` with the pitch offset ``atan((W + T W_dot) / U)``;
    ``gains`` is :attr:`DepthHeadingFeedforward.gains` (the PD gains, ``U``, ``T``)."""
    vertical, rate = vertical_flow(phi, theta, q, r, (flow_u, flow_v, flow_w),
                                   (flow_du, flow_dv, flow_dw))
    offset = math.atan((vertical + gains[11] * rate) / gains[10])
    return pd_law(gains, z, phi, theta, psi, q, r, offset, rate / gains[10])


@dataclasses.dataclass(frozen=True)
class DepthHeadingFeedforward(DepthHeadingPD):
    """The PD law plus feedforward rejection of the wave's vertical flow.

    The vehicle moves through the water at about ``cruise_speed`` ``U``, so
    its depth rate is ``W - U sin(theta)`` (``W`` the local vertical flow,
    positive down). Pitching by ``theta_ff = atan((W + T W_dot) / U)`` on top
    of the guidance cancels the flow's push, with the lead ``T`` making up
    for the lag of the pitch loop; ``W_dot / U`` feeds the derivative term.
    This is the feedforward the paper proposes as the cure for the steady
    oscillation (Section IV-C).

    Parameters
    ----------
    cruise_speed : float
        ``U``, the speed through the water [m/s] (2.34 at 50 N thrust).
    feedforward_lead : float
        ``T`` [s].
    """

    cruise_speed: float = 2.34
    feedforward_lead: float = 0.35

    inputs: ClassVar[tuple] = DepthHeadingPD.inputs + (
        "flow_u", "flow_v", "flow_w", "flow_du", "flow_dv", "flow_dw")

    def __post_init__(self):
        super().__post_init__()
        require_positive("cruise_speed", self.cruise_speed)
        require_nonnegative("feedforward_lead", self.feedforward_lead)

    law_number: ClassVar[LawNumber] = LawNumber.FEEDFORWARD

    @property
    def gains(self):
        """The parameters as the tuple :func:`feedforward_law` reads."""
        return super().gains + (float(self.cruise_speed), float(self.feedforward_lead))

    def __call__(self, z, phi, theta, psi, q, r, flow_u, flow_v, flow_w, flow_du, flow_dv,
                 flow_dw):
        return feedforward_law(self.gains, z, phi, theta, psi, q, r, flow_u, flow_v, flow_w,
                               flow_du, flow_dv, flow_dw)


#: The states the LQR law feeds back, in its gain matrix's column order.
LQR_STATES = ("z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
#: The LQR law's gain parameters: row "pitch" (tau_theta) and row "yaw" (tau_psi).
LQR_GAIN_NAMES = tuple(f"k_{axis}_{state}" for axis in ("pitch", "yaw") for state in LQR_STATES)
_LQR_TRIM = ("trim_theta", "trim_u", "trim_w", "trim_pitch_moment")


@jitable
def lqr_law(gains, z, phi, theta, psi, u, v, w, p, q, r):
    """State feedback about a trim: ``(thrust, tau_theta, tau_psi)`` [N, N m, N m].

    ``tau = tau_trim - K (x - x_ref)`` with ``x = (z, phi, theta, psi, u, v,
    w, p, q, r)`` and ``x_ref = (z_d, 0, theta_trim, psi_d, u_trim, 0, w_trim,
    0, 0, 0)``, the heading error wrapped and the depth error clipped at the
    depth error limit (so that a far set-point is approached at a bounded
    pitch, not at the full fin moment); ``gains`` is
    :attr:`DepthHeadingLQR.gains` (set-points, thrust, limit, trim, depth
    error limit, then ``K`` row by row).
    """
    error = (saturate(z - gains[0], gains[8]), phi, theta - gains[4], wrap_angle(psi - gains[1]),
             u - gains[5], v, w - gains[6], p, q, r)
    tau_theta = gains[7]
    tau_psi = 0.0
    for i in range(10):
        tau_theta -= gains[9 + i] * error[i]
        tau_psi -= gains[19 + i] * error[i]
    return gains[2], saturate(tau_theta, gains[3]), saturate(tau_psi, gains[3])


@dataclasses.dataclass(frozen=True)
class _LQRSettings:
    depth_setpoint: float = 10.0
    heading_setpoint: float = math.radians(10.0)
    thrust_command: float = 50.0
    moment_limit: float = 69.6
    trim_theta: float = 0.0
    trim_u: float = 2.340300
    trim_w: float = 0.0
    trim_pitch_moment: float = 0.0
    depth_error_limit: float = 0.2

    #: Plant outputs the law reads (see ``uvwaves.dynamics.OUTPUT_NAMES``).
    inputs: ClassVar[tuple] = LQR_STATES
    #: The law's number in the compiled kernel.
    law_number: ClassVar[LawNumber] = LawNumber.LQR

    def __post_init__(self):
        for name in ("depth_setpoint", "heading_setpoint", "thrust_command") + _LQR_TRIM + \
                LQR_GAIN_NAMES:
            require_finite(name, getattr(self, name))
        require_nonnegative("moment_limit", self.moment_limit)
        require_positive("depth_error_limit", self.depth_error_limit)

    @property
    def gain_matrix(self):
        """``K`` [N m per state unit], 2 x 10 (rows tau_theta, tau_psi)."""
        return [[float(getattr(self, f"k_{axis}_{state}")) for state in LQR_STATES]
                for axis in ("pitch", "yaw")]

    @property
    def gains(self):
        """The parameters as the tuple :func:`lqr_law` reads."""
        return ((float(self.depth_setpoint), float(self.heading_setpoint),
                 float(self.thrust_command), float(self.moment_limit))
                + tuple(float(getattr(self, name)) for name in _LQR_TRIM)
                + (float(self.depth_error_limit),)
                + tuple(value for row in self.gain_matrix for value in row))

    def __call__(self, z, phi, theta, psi, u, v, w, p, q, r):
        return lqr_law(self.gains, z, phi, theta, psi, u, v, w, p, q, r)


#: The default gains: ``uvwaves.design.design_lqr()`` for the paper's vehicle at
#: 50 N (a test holds them to it), rows tau_theta and tau_psi over LQR_STATES.
_PAPER_LQR_GAINS = (-1392.0, 0.0, 2198.262, 0.0, 4.590400, 0.0, -442.0638, 0.0, 454.1728, 0.0,
                    0.0, -14.25655, 0.0, 6960.0, 0.0, -221.7313, 0.0, 49.14825, 0.0, 802.5207)

DepthHeadingLQR = dataclasses.make_dataclass(
    "DepthHeadingLQR", [(name, float, dataclasses.field(default=value))
                        for name, value in zip(LQR_GAIN_NAMES, _PAPER_LQR_GAINS)],
    bases=(_LQRSettings,), frozen=True)
DepthHeadingLQR.__module__ = __name__
DepthHeadingLQR.__doc__ = """Linear-quadratic depth and heading control about a trim.

    The stern planes' moments by state feedback ``tau = tau_trim - K (x -
    x_ref)`` (:func:`lqr_law`), the thrust constant; ``K`` comes from an LQR
    design on the linearized plant (``uvwaves design-lqr``,
    :func:`uvwaves.design.design_lqr`). Parameters: ``depth_setpoint`` [m],
    ``heading_setpoint`` [rad], ``thrust_command`` [N], ``moment_limit``
    [N m], the trim (``trim_theta`` [rad], ``trim_u``, ``trim_w`` [m/s],
    ``trim_pitch_moment`` [N m]), ``depth_error_limit`` [m] and the gains ``k_pitch_<state>``,
    ``k_yaw_<state>`` of :data:`LQR_STATES` [N m per m, rad, m/s or rad/s].
    """
