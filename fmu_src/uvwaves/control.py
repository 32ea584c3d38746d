"""Depth and heading control: look-ahead guidance, the PD law, the fin mapping.

Paper eqs. (8) and (9), Table II, and PHYSICS.md §7. All functions are pure;
angles in radians, moments in N m, forces in N.
"""

import dataclasses
import math

from .attitude import euler_rates
from .validation import require_finite, require_nonnegative, require_positive

__all__ = ["wrap_angle", "depth_guidance", "saturate", "stern_plane_wrench",
           "DepthHeadingPD"]


def wrap_angle(angle):
    """Wrap an angle [rad] into ``(-pi, pi]``."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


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
    prints ``-1`` (PHYSICS.md §7.2).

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

    def __call__(self, z, phi, theta, psi, q, r):
        """Commands ``(thrust, tau_theta, tau_psi)`` from the measured state.

        Parameters are depth [m], Euler angles [rad] and the body rates
        ``q``, ``r`` [rad/s]; ``theta_dot`` and ``psi_dot`` come from the
        ZYX kinematics (the roll rate ``p`` does not enter them).
        """
        _, theta_rate, psi_rate = euler_rates(phi, theta, 0.0, q, r)
        theta_d = depth_guidance(z, self.depth_setpoint, self.look_ahead,
                                 self.vehicle_length)
        tau_theta = self.kp_pitch * (theta_d - theta) - self.kd_pitch * theta_rate
        tau_psi = (self.kp_yaw * wrap_angle(self.heading_setpoint - psi)
                   - self.kd_yaw * psi_rate)
        return (self.thrust_command, saturate(tau_theta, self.moment_limit),
                saturate(tau_psi, self.moment_limit))
