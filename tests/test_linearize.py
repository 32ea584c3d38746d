"""Trim, linearization and LQR design against the nonlinear plant."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import expm

import uvwaves
from uvwaves.attitude import euler_from_quaternion
from uvwaves.control import LQR_STATES
from uvwaves.dynamics import VehicleModel
from uvwaves.linearize import STATE_NAMES, find_trim, linearize, name_modes

PAPER = linearize()
REDUCED = [STATE_NAMES.index(name) for name in LQR_STATES]   # all but x, y


def as_state13(x):
    return np.concatenate((x[0:3], uvwaves.initial_state(euler=x[3:6])[3:7], x[6:12]))


def as_state12(s):
    return np.concatenate((s[0:3], euler_from_quaternion(s[3:7]), s[7:13]))


def test_the_trim_is_the_published_one():
    """Neutral: level at 2.3403 m/s; literal buoyancy: docs/theory.rst §7.2 (theta = 1.949 deg,
    tau_theta = -11.71 N m, u = 2.3266 m/s)."""
    assert PAPER.trim.state[6] == pytest.approx(2.3403, abs=1e-4)
    assert PAPER.trim.state[4] == pytest.approx(0.0, abs=1e-12)
    assert PAPER.trim.inputs[1] == pytest.approx(0.0, abs=1e-9)
    heavy = find_trim(uvwaves.VehicleParameters(neutral_buoyancy=False))
    assert math.degrees(heavy.state[4]) == pytest.approx(1.949, abs=1e-3)
    assert heavy.inputs[1] == pytest.approx(-11.71, abs=5e-3)
    assert heavy.state[6] == pytest.approx(2.3266, abs=1e-4)


def test_the_linear_model_predicts_small_perturbations_of_the_nonlinear_plant():
    """From the trim perturbed by delta (every state, scaled), one second of the
    nonlinear plant (RK4, 1 ms) against expm(A t): the misfit is second order in
    delta (measured 2.9e-4 relative at delta = 1e-3, 2.9e-5 at delta = 1e-4)."""
    direction = np.array((0, 0, 1.0, 0.02, 0.03, -0.02, 0.2, 0.05, -0.04, 0.02, 0.03, -0.02))
    misfits = []
    for delta in (1e-3, 1e-4):
        start = PAPER.trim.state + delta * direction
        run = uvwaves.simulate(inputs=tuple(PAPER.trim.inputs), state0=as_state13(start),
                               duration=1.0, step=0.001, check_surface=False)
        moved = as_state12(run.state[-1]) - PAPER.trim.state
        moved[0] -= PAPER.trim.state[6] * 1.0          # the trim itself moves north
        predicted = expm(PAPER.A * 1.0) @ (delta * direction)
        misfits.append(np.max(np.abs(moved - predicted)) / np.max(np.abs(predicted)))
    assert misfits[0] < 1e-3
    assert 5.0 < misfits[0] / misfits[1] < 20.0


def test_the_difference_step_is_converged():
    quarter = linearize(step=np.finfo(float).eps ** (1 / 3) / 4)
    scale = np.max(np.abs(PAPER.A))
    assert np.max(np.abs(quarter.A - PAPER.A)) < 1e-7 * scale
    assert np.max(np.abs(quarter.B - PAPER.B)) < 1e-7 * np.max(np.abs(PAPER.B))


def test_the_flow_acceleration_input_is_the_long_wave_force():
    """At the level trim a downward flow acceleration a moves the body velocities by
    (M_b + M_f)^-1 (M_f + Mbar) e_3 a (eq. 3), to the difference accuracy."""
    model = VehicleModel.from_parameters(uvwaves.VehicleParameters())
    expected = model.inverse_mass @ model.fluid_mass[:, 2]
    np.testing.assert_allclose(PAPER.E[6:12, 3], expected, atol=1e-7 * np.max(np.abs(expected)))


def test_open_loop_modes_are_named_with_their_causes():
    modes = name_modes(PAPER)
    unstable = [m["mode"] for m in modes if m["stability"] == "unstable"]
    assert unstable == ["yaw-sway divergence", "pitch-heave divergence", "slow pitch divergence"]
    assert sorted(m["mode"] for m in modes if m["stability"] == "marginal") == \
        ["psi", "x", "y", "z"]
    roll = [m for m in modes if m["mode"] == "roll pendulum"]
    assert len(roll) == 2 and all(m["stability"] == "stable" for m in roll)
    # without bottom-heaviness the slow divergence goes, with more it grows
    slow = {r_cm: next(m["eigenvalue"].real for m in name_modes(
                linearize(uvwaves.VehicleParameters(r_cm=r_cm)), tolerance=1e-6)
                if m["mode"] == "slow pitch divergence")
            for r_cm in (0.04, 0.08)}
    assert 0.0 < slow[0.04] < slow[0.08]
    no_ballast = np.linalg.eigvals(linearize(uvwaves.VehicleParameters(r_cm=0.0)).A).real
    assert np.sum(no_ballast > 1e-6) == 2


def law_jacobian(law, trim, step=1e-6):
    """d(fin moments)/d(state) of a law at the trim, over the 12 states."""
    columns = []
    for j in range(12):
        moments = []
        for sign in (1.0, -1.0):
            x = trim.state.copy()
            x[j] += sign * step
            values = dict(zip(STATE_NAMES, x))
            moments.append(np.array(law(**{name: values[name] for name in law.inputs}))[1:3])
        columns.append((moments[0] - moments[1]) / (2 * step))
    return np.array(columns).T


@pytest.mark.parametrize("law", [uvwaves.DepthHeadingPD(heading_setpoint=0.0, depth_setpoint=10.0),
                                 uvwaves.DepthHeadingLQR(heading_setpoint=0.0)],
                         ids=["PD", "LQR"])
def test_closed_loop_eigenvalues_are_in_the_left_half_plane(law):
    closed = PAPER.A + PAPER.B[:, 1:3] @ law_jacobian(law, PAPER.trim)
    values = np.linalg.eigvals(closed[np.ix_(REDUCED, REDUCED)])
    assert np.max(values.real) < -0.1


def test_the_lqr_design_is_the_default_law_and_stabilizes():
    pytest.importorskip("control", reason="the LQR design needs python-control")
    from uvwaves.design import design_lqr
    law, closed_loop, _ = design_lqr()
    np.testing.assert_allclose(law.gains, uvwaves.DepthHeadingLQR().gains, rtol=1e-6, atol=1e-9)
    assert np.max(closed_loop.real) < -0.1


def test_the_lqr_designed_through_actuators_stabilizes_with_its_servos():
    """The design on the plant of fin angles with the servos' states: the loop
    with the gains the law keeps (no fin-angle feedback) is stable, servos
    included (12 closed-loop eigenvalues)."""
    pytest.importorskip("control", reason="the LQR design needs python-control")
    from uvwaves.actuators import ActuatorSettings
    from uvwaves.design import design_lqr
    law, closed_loop, linear = design_lqr(actuators=ActuatorSettings())
    assert linear.state_names[-2:] == ("stern_plane_angle", "rudder_angle")
    assert len(closed_loop) == len(LQR_STATES) + 2 and np.max(closed_loop.real) < -0.1
    assert law.moment_limit == 69.6


def rms_depth_error(result, start=20.0):
    late = result.time >= start
    return float(np.sqrt(np.mean((result.z[late] - 10.0) ** 2)))


def test_lqr_holds_depth_and_beats_pd_in_the_regular_wave():
    """Calm water: within 0.5 m of 10 m from t = 20 s (measured 2e-8 m); regular wave:
    RMS 0.0865 m against PD's 0.364 m."""
    lqr, pd = uvwaves.DepthHeadingLQR(), uvwaves.DepthHeadingPD()
    calm = uvwaves.simulate(controller=lqr, duration=60.0, control_period=0.01)
    assert np.max(np.abs(calm.z[calm.time >= 20.0] - 10.0)) < 0.5
    wave = uvwaves.Seaway.regular(0.7396, 0.8603, 0.0, 0.0)
    errors = {name: rms_depth_error(uvwaves.simulate(controller=law, seaway=wave, duration=60.0,
                                                     control_period=0.01))
              for name, law in (("lqr", lqr), ("pd", pd))}
    assert errors["lqr"] < 0.5 * errors["pd"]


def test_the_linear_model_as_a_python_control_state_space():
    control = pytest.importorskip("control", reason="python-control is the control extra")
    system = PAPER.statespace(with_disturbances=True)
    assert isinstance(system, control.StateSpace)
    assert system.ninputs == 7 and system.noutputs == 12 and system.nstates == 12
    np.testing.assert_allclose(np.sort_complex(system.poles()), np.sort_complex(
        PAPER.eigenvalues()), atol=1e-9)
    assert system.input_labels[3:] == ["flow_north", "flow_down", "flow_north_rate",
                                       "flow_down_rate"]


def test_the_fins_as_angles_damp_the_munk_divergences():
    """With the fins' lift in the model (fin_input "angles") the open-loop
    pitch-heave divergence of +2.31 1/s becomes an oscillation growing at
    0.13 1/s and the yaw-sway divergence falls from +2.57 to +0.73 1/s: the
    fins' lift and damping against the Munk moments."""
    moments = linearize().eigenvalues()
    angles = linearize(fin_input="angles").eigenvalues()
    assert moments.real.max() == pytest.approx(2.574, abs=1e-3)
    assert angles.real.max() == pytest.approx(0.733, abs=1e-3)
    growing = angles[(angles.real > 0.01) & (np.abs(angles.imag) > 0.1)]
    assert len(growing) == 2 and growing.real[0] == pytest.approx(0.125, abs=1e-3)


def test_the_servos_add_their_lag_and_pass_the_moments_through_the_allocation():
    """The actuated model: the servos' eigenvalues -1/T exactly (the servo
    block is triangular), the plant's unchanged, and at steady state a moment
    command gives the plant the allocated angle (B_moment = B_angle / (x_f k u0^2))."""
    from uvwaves.actuators import ActuatorSettings
    from uvwaves.linearize import SERVO_STATE_NAMES, with_actuators
    settings = ActuatorSettings()
    angles = linearize(fin_input="angles")
    actuated = with_actuators(angles, settings)
    assert actuated.state_names[-2:] == SERVO_STATE_NAMES
    values = actuated.eigenvalues()
    assert np.sum(np.isclose(values, -1.0 / settings.fin_time_constant, atol=1e-12)) == 2
    np.testing.assert_allclose(np.sort_complex(values[~np.isclose(values, -10.0)]),
                               np.sort_complex(angles.eigenvalues()), atol=1e-9)
    k = 0.5 * settings.rho * settings.fin_area * settings.fin_lift_slope
    per_moment = 1.0 / (settings.fin_position * k * angles.trim.state[6] ** 2)
    steady = -np.linalg.solve(actuated.A[12:, 12:], actuated.B[12:, 1:3])   # servo gain at DC
    np.testing.assert_allclose(steady, np.eye(2) * per_moment, rtol=1e-12)
    instant = with_actuators(angles, dataclasses.replace(settings, fin_time_constant=0.0))
    np.testing.assert_allclose(instant.B[:, 1:3], angles.B[:, 1:3] * per_moment, rtol=1e-12)
