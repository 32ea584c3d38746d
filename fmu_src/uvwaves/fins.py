"""The stern planes and rudder as lifting surfaces: their force from their angle.

In the paper the controller's pitch and yaw moments reach the hull as they
are (eq. 9). A real vehicle sets fin angles instead, and what a fin gives
depends on the water flowing past it. With ``fin_input`` "angles" the plant
takes the stern-plane angle ``delta_s`` and the rudder angle ``delta_r`` and
this module gives their force (docs/theory.rst §15):

* the fins sit on the hull's axis at ``x_f = fin_position`` (< 0, aft of the
  CB); a pair of planes moves through the water at ``v + omega x (x_f, 0,
  0) - R^T V(p_f)``: the body's velocity there, less the background flow
  (waves and current) at the fins' own position ``p_f``;
* its flow angles are ``alpha_f = atan2(w_f, u_f)`` (the stern planes) and
  ``beta_f = atan2(v_f, u_f)`` (the rudder); the effective angles
  ``alpha_f + delta_s`` and ``beta_f - delta_r``, each clipped at
  ``fin_stall_angle`` (the lift holds its largest value past stall);
* the lift of each pair, normal to its plane in body axes, is
  ``-k U^2 alpha_eff`` with ``k = rho S C_L_alpha / 2`` (``S`` the pair's
  area) and ``U^2`` the squared speed in the fin's plane; its moment about
  the CB is ``(0, -x_f Z, x_f Y)``.

The signs are Prestero's (2001) for REMUS (``Z_uu_delta_s``,
``M_uu_delta_s``, ``N_uu_delta_r`` < 0, ``Y_uu_delta_r`` > 0): a positive
stern-plane angle lifts the stern and pitches the nose down, a positive
rudder angle pushes the stern to starboard and turns the nose to port. The
body's own motion at the fins (heave and pitch rate, sway and yaw rate)
enters their angles of attack: the fins damp the hull's pitch and yaw as
real stern fins do. Left out: the fins' drag, the hull's wake and downwash
at the fins, the lift's lag (no Wagner or Theodorsen function).
"""

import math

__all__ = ["FIN_INPUTS", "fin_flow_angles", "fin_wrench", "allocate"]

#: What the plant's fin inputs are: the paper's moments (eq. 9), or angles.
FIN_INPUTS = ("moments", "angles")


def _clip(value, limit):
    return min(limit, max(-limit, value))


def fin_flow_angles(relative):
    """The fins' flow angles [rad] and squared speeds [m^2/s^2] in their planes.

    Parameters
    ----------
    relative : sequence of 3 floats
        The fins' velocity through the water ``(u_f, v_f, w_f)`` [m/s],
        body axes.

    Returns
    -------
    alpha, beta, speed_sq_planes, speed_sq_rudder : float
        ``atan2(w_f, u_f)``, ``atan2(v_f, u_f)``, ``u_f^2 + w_f^2``,
        ``u_f^2 + v_f^2``.
    """
    u_f, v_f, w_f = relative
    return (math.atan2(w_f, u_f), math.atan2(v_f, u_f), u_f * u_f + w_f * w_f,
            u_f * u_f + v_f * v_f)


def fin_wrench(stern_plane_angle, rudder_angle, relative, lift_scale, position, stall_angle):
    """The fins' force and moment about the CB, body axes.

    Parameters
    ----------
    stern_plane_angle, rudder_angle : float
        ``delta_s``, ``delta_r`` [rad].
    relative : sequence of 3 floats
        The fins' velocity through the water [m/s] (see :func:`fin_flow_angles`).
    lift_scale : float
        ``k = rho S C_L_alpha / 2`` of one pair [kg/m].
    position : float
        ``x_f``, the fins' position on the axis [m] (< 0: aft).
    stall_angle : float
        Largest effective angle [rad]; the lift holds there beyond it.

    Returns
    -------
    force, moment : tuple of 3 floats
        [N] and [N m].
    """
    alpha, beta, speed_sq_planes, speed_sq_rudder = fin_flow_angles(relative)
    heave = -lift_scale * speed_sq_planes * _clip(alpha + stern_plane_angle, stall_angle)
    sway = -lift_scale * speed_sq_rudder * _clip(beta - rudder_angle, stall_angle)
    return (0.0, sway, heave), (0.0, -position * heave, position * sway)


def allocate(pitch_moment, yaw_moment, speed_sq_planes, speed_sq_rudder, lift_scale, position,
             flow_alpha=0.0, flow_beta=0.0):
    """The fin angles that give commanded moments (below stall).

    Inverts :func:`fin_wrench`: ``delta_s = tau_theta / (x_f k U^2) -
    alpha_f`` and ``delta_r = tau_psi / (x_f k U^2) + beta_f``. Fed the flow
    at the fins (its angles and speeds) it is exact below stall; the
    Actuators FMU feeds it the measured surge speed alone (no flow angles),
    as a vehicle that knows its speed through the water does.

    Parameters
    ----------
    pitch_moment, yaw_moment : float
        ``tau_theta``, ``tau_psi`` [N m].
    speed_sq_planes, speed_sq_rudder : float
        Squared speeds in the planes' and the rudder's planes [m^2/s^2], > 0.
    lift_scale, position : float
        As for :func:`fin_wrench`.
    flow_alpha, flow_beta : float
        The flow angles at the fins [rad].

    Returns
    -------
    stern_plane_angle, rudder_angle : float
        [rad].
    """
    return (pitch_moment / (position * lift_scale * speed_sq_planes) - flow_alpha,
            yaw_moment / (position * lift_scale * speed_sq_rudder) + flow_beta)
