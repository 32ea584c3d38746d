"""Attitude kinematics: unit quaternions, rotation matrices, ZYX Euler angles.

``R`` rotates body components into inertial ones (``X_dot = R v``, eq. 1).
Quaternions are scalar-first ``(q0, q1, q2, q3)``. Euler angles are the
SNAME/Fossen ZYX set ``R = Rz(psi) Ry(theta) Rx(phi)``: roll ``phi``, pitch
``theta`` (positive nose up), yaw ``psi`` (from ``i1`` towards ``i2``), all
in radians (docs/theory.rst §0). The dynamics integrate the quaternion; Euler
angles are only for the controller and for output.
"""

import math

import numpy as np

from .jit import jitable   # lets the compiled kernel (uvwaves.kernel) inline the function

__all__ = ["rotation_matrix", "quaternion_from_euler", "euler_from_rotation",
           "euler_from_quaternion", "quaternion_derivative", "euler_rates"]


def rotation_matrix(quaternion):
    """Body-to-inertial rotation matrix of a quaternion.

    The quaternion need not have unit norm: it is normalised on the fly, so
    the intermediate stages of an integrator still see an orthogonal ``R``.
    """
    q0, q1, q2, q3 = quaternion
    s = 2.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return np.array((
        (1.0 - s * (q2 * q2 + q3 * q3), s * (q1 * q2 - q0 * q3), s * (q1 * q3 + q0 * q2)),
        (s * (q1 * q2 + q0 * q3), 1.0 - s * (q1 * q1 + q3 * q3), s * (q2 * q3 - q0 * q1)),
        (s * (q1 * q3 - q0 * q2), s * (q2 * q3 + q0 * q1), 1.0 - s * (q1 * q1 + q2 * q2)),
    ))


def quaternion_from_euler(phi, theta, psi):
    """Unit quaternion of the ZYX Euler angles ``(phi, theta, psi)`` [rad]."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return np.array((cr * cp * cy + sr * sp * sy,
                     sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy))


def euler_from_rotation(rotation):
    """ZYX Euler angles ``(phi, theta, psi)`` [rad] of a rotation matrix.

    ``theta`` lies in ``[-pi/2, pi/2]``, ``phi`` and ``psi`` in ``(-pi, pi]``.
    """
    phi = math.atan2(rotation[2, 1], rotation[2, 2])
    theta = -math.asin(min(1.0, max(-1.0, rotation[2, 0])))
    psi = math.atan2(rotation[1, 0], rotation[0, 0])
    return phi, theta, psi


def euler_from_quaternion(quaternion):
    """ZYX Euler angles ``(phi, theta, psi)`` [rad] of a quaternion."""
    return euler_from_rotation(rotation_matrix(quaternion))


def quaternion_derivative(quaternion, omega):
    """``q_dot = 1/2 q (x) (0, omega)`` for body angular velocity ``omega``."""
    q0, q1, q2, q3 = quaternion
    p, q, r = omega
    return 0.5 * np.array((-q1 * p - q2 * q - q3 * r,
                           q0 * p + q2 * r - q3 * q,
                           q0 * q + q3 * p - q1 * r,
                           q0 * r + q1 * q - q2 * p))


@jitable
def euler_rates(phi, theta, p, q, r):
    """ZYX Euler-angle rates from body rates (docs/theory.rst §0).

    Returns ``(phi_dot, theta_dot, psi_dot)`` [rad/s]; singular at
    ``theta = +-90 deg``.
    """
    sphi, cphi = math.sin(phi), math.cos(phi)
    ctheta = math.cos(theta)
    lateral = q * sphi + r * cphi
    return (p + lateral * math.tan(theta), q * cphi - r * sphi, lateral / ctheta)
