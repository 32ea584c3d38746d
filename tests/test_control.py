"""Attitude kinematics, guidance, the PD law and the stern-plane mapping."""

import math

import numpy as np
import pytest

from uvwaves.attitude import (euler_from_quaternion, euler_from_rotation, euler_rates,
                              quaternion_derivative, quaternion_from_euler, rotation_matrix)
from uvwaves.control import (DepthHeadingPD, depth_guidance, saturate,
                             stern_plane_wrench, wrap_angle)


def zyx_matrix(phi, theta, psi):
    """docs/theory.rst §0, written out."""
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta),
                              math.sin(theta), math.cos(psi), math.sin(psi))
    return np.array([[cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                     [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                     [-st, ct * sf, ct * cf]])


ANGLES = [(0.0, 0.0, 0.0), (0.3, -0.2, 1.1), (-2.5, 1.2, -3.0), (1.0, -1.4, 2.9)]


@pytest.mark.parametrize("angles", ANGLES)
def test_quaternion_matches_zyx_matrix_and_round_trips(angles):
    quaternion = quaternion_from_euler(*angles)
    assert np.linalg.norm(quaternion) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(rotation_matrix(quaternion), zyx_matrix(*angles), atol=1e-15)
    np.testing.assert_allclose(euler_from_quaternion(quaternion), angles, atol=1e-12)
    # an unnormalised quaternion gives the same rotation
    np.testing.assert_allclose(rotation_matrix(3.0 * quaternion), zyx_matrix(*angles), atol=1e-14)


def test_gravity_direction_in_body_axes():
    phi, theta = 0.3, -0.4
    rotation = rotation_matrix(quaternion_from_euler(phi, theta, 0.8))
    np.testing.assert_allclose(rotation.T @ np.array((0, 0, 1.0)),
                               (-math.sin(theta), math.cos(theta) * math.sin(phi),
                                math.cos(theta) * math.cos(phi)), atol=1e-15)


def test_quaternion_derivative_gives_r_dot_equals_r_omega_hat():
    quaternion = quaternion_from_euler(0.2, 0.5, -1.0)
    omega = np.array((0.3, -0.7, 0.4))
    dt = 1e-6
    r_dot = (rotation_matrix(quaternion + dt * quaternion_derivative(quaternion, omega))
             - rotation_matrix(quaternion - dt * quaternion_derivative(quaternion, omega))) / (2 * dt)
    omega_hat = np.array([[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]], [-omega[1], omega[0], 0]])
    np.testing.assert_allclose(r_dot, rotation_matrix(quaternion) @ omega_hat, atol=1e-8)


@pytest.mark.parametrize("angles", ANGLES[1:3])
def test_euler_rates_match_finite_differences(angles):
    omega = np.array((0.2, -0.3, 0.5))
    quaternion = quaternion_from_euler(*angles)
    dt = 1e-6
    ahead = euler_from_quaternion(quaternion + dt * quaternion_derivative(quaternion, omega))
    behind = euler_from_quaternion(quaternion - dt * quaternion_derivative(quaternion, omega))
    fd = [wrap_angle(a - b) / (2 * dt) for a, b in zip(ahead, behind)]
    np.testing.assert_allclose(euler_rates(angles[0], angles[1], *omega), fd, rtol=1e-6, atol=1e-8)


def test_euler_from_rotation_at_gimbal_edge_stays_finite():
    rotation = zyx_matrix(0.0, math.pi / 2, 0.0)
    assert all(math.isfinite(a) for a in euler_from_rotation(rotation))


@pytest.mark.parametrize("angle,expected", [(0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi),
                                            (3 * math.pi / 2, -math.pi / 2), (7.0, 7.0 - 2 * math.pi),
                                            (-0.3, -0.3)])
def test_wrap_angle(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-15)


def test_depth_guidance_signs_and_initial_value():
    assert math.degrees(depth_guidance(12.0, 10.0, 3.0, 2.0)) == pytest.approx(18.43, abs=5e-3)
    assert depth_guidance(8.0, 10.0, 3.0, 2.0) < 0.0   # too shallow: nose down
    assert depth_guidance(10.0, 10.0, 3.0, 2.0) == 0.0


def test_pd_law_by_hand():
    controller = DepthHeadingPD()
    z, phi, theta, psi, q, r = 10.5, 0.02, 0.05, 0.1, 0.01, -0.02
    theta_rate = q * math.cos(phi) - r * math.sin(phi)
    psi_rate = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)
    theta_d = math.atan(0.5 / 6.0)
    tau_theta = 800 * (theta_d - theta) - 500 * theta_rate
    tau_psi = 800 * (math.radians(10) - psi) - 500 * psi_rate
    thrust, pitch, yaw = controller(z, phi, theta, psi, q, r)
    assert thrust == 50.0
    assert pitch == pytest.approx(tau_theta, rel=1e-14)
    assert yaw == pytest.approx(tau_psi, rel=1e-14)


def test_pd_law_saturates_and_wraps_heading():
    controller = DepthHeadingPD(heading_setpoint=math.radians(179))
    _, pitch, yaw = controller(30.0, 0.0, -0.5, math.radians(-179), 0.0, 0.0)
    assert pitch == 69.6
    assert yaw == pytest.approx(800 * math.radians(-2))  # the short way round
    assert saturate(-100.0, 69.6) == -69.6


def test_stern_plane_wrench_is_a_force_at_the_stern():
    """tau_c = r x f_c for a force applied at (-r_sp, 0, 0) with the consistent heave sign."""
    r_sp = 0.8
    force, moment = stern_plane_wrench(50.0, 30.0, -20.0, r_sp, 69.6)
    fin_force = np.array((0.0, force[1], force[2]))
    np.testing.assert_allclose(np.cross((-r_sp, 0.0, 0.0), fin_force), moment, atol=1e-14)
    assert force[0] == 50.0
    printed, _ = stern_plane_wrench(50.0, 30.0, -20.0, r_sp, 69.6, heave_sign=-1)
    assert printed[2] == -force[2] and printed[1] == force[1]
    saturated, moment = stern_plane_wrench(0.0, 500.0, -500.0, r_sp, 69.6)
    assert moment == (0.0, 69.6, -69.6)
    assert saturated[2] == pytest.approx(69.6 / r_sp)


@pytest.mark.parametrize("field,value", [("look_ahead", 0.0), ("vehicle_length", -2.0),
                                         ("kp_pitch", -1.0), ("moment_limit", float("nan")),
                                         ("depth_setpoint", float("inf"))])
def test_bad_controller_parameters(field, value):
    with pytest.raises(ValueError, match=f"'{field}'"):
        DepthHeadingPD(**{field: value})
