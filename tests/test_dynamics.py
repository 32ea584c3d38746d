"""Eq. (3) against invariants, exact limits and RK4's convergence order;
and ``uvwaves verify``, which prints the same checks' figures."""

import functools
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from uvwaves import verification
from uvwaves.attitude import rotation_matrix
from uvwaves.dynamics import VehicleModel, initial_state
from uvwaves.vehicle import VehicleParameters
from uvwaves.waves import Seaway

STATE0 = verification.TUMBLING_START
#: The reference integrations of these checks (DOP853 on the Python model, about
#: 50 s of one core in all), each computed once in this module: its tests and the
#: verify command's test below read the same figures.
FIGURES = {name: functools.cache(getattr(verification, name)) for name in (
    "kirchhoff_drifts", "restoring_drifts", "jacobi_drift", "fluid_following_error")}


def test_kirchhoff_limit_invariants():
    """No flow, no forces: E, R P, X x R P + R Pi, |P|^2 and P.Pi over 100 s.

    Tolerance 1e-9 relative, as required; DOP853 at rtol 1e-12 gives ~1e-11.
    """
    drifts = FIGURES["kirchhoff_drifts"]()
    for name, drift in drifts.items():
        assert drift < 1e-9, name


def test_restoring_only_invariants():
    """Neutral, bottom-heavy, no flow: E + U, R P and the vertical angular impulse."""
    drifts = FIGURES["restoring_drifts"]()
    assert drifts["energy_plus_potential"] < 1e-9
    assert drifts["linear_impulse"] < 1e-9
    assert drifts["vertical_angular_impulse"] < 1e-9
    assert drifts["kinetic_energy_alone"] > 1e-3  # gravity does work: E alone is not conserved


@pytest.mark.parametrize("heading", [0.0, 0.7])
def test_single_wave_jacobi_integral(heading):
    """docs/theory.rst §1.7: in the frame moving with the phase speed, E' is conserved."""
    jacobi, energy = FIGURES["jacobi_drift"](heading)
    assert jacobi < 1e-9
    assert energy > 1e-3  # the wave really drives the body


def test_invariants_detect_a_wrong_sign():
    """The checks can fail: flipping the sign of Phi in eq. (3) breaks the Jacobi integral."""
    model = VehicleModel.from_parameters(verification.IDEAL_VEHICLE)
    original = model.flow_in_body

    def flipped(*args):
        flow, phi, rate = original(*args)
        return flow, -phi, rate

    model.flow_in_body = flipped
    seaway = Seaway.regular(0.7396, 0.8603, phase=0.4)
    solution = solve_ivp(lambda t, s: model.derivative(t, s, seaway), (0, 30), STATE0,
                         t_eval=[0.0, 30.0], method="DOP853", rtol=1e-10, atol=1e-10)
    values = [verification.jacobi_integral(verification.IDEAL_VEHICLE, model, seaway, s, t)
              for t, s in zip(solution.t, solution.y.T)]
    assert abs(values[1] - values[0]) / abs(values[0]) > 1e-6


def test_neutral_body_follows_the_fluid_particle():
    """r_cm = 0, released with the local flow velocity: it moves with the fluid (< 1e-6 m, 40 s)."""
    error, travelled = FIGURES["fluid_following_error"]()
    assert error < 1e-6
    assert travelled > 0.1  # the particle did move


def test_verify_prints_every_figure_within_its_requirement(capsys, monkeypatch):
    """``uvwaves verify --json``: every check's figure, within what it must meet."""
    from uvwaves_orchestrator.cli import main
    for name, cached in FIGURES.items():
        monkeypatch.setattr(verification, name, cached)
    assert main(["verify", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    drifts = [value for name, value in figures.items() if "drift" in name]
    assert len(drifts) == 8 and max(drifts) < 1e-9
    assert figures["neutral body vs fluid particle after 40 s [m]"] < 1e-6
    assert figures["cylinder (paper case): first-harmonic relative difference"] < 1e-6
    low, high = json.loads(figures["natural_seaway: depth range for t >= 15 s [m]"])
    assert 9.0 < low < 10.0 < high < 11.0


def test_fixed_sphere_feels_froude_krylov_plus_added_mass():
    """Taylor's result: a sphere held in a non-uniform unsteady flow feels
    (m + rho V/2) DV/Dt with m = rho V (docs/theory.rst §1.6), here from eq. (3)."""
    radius, rho = 0.3, 1025.0
    displaced = rho * 4 / 3 * math.pi * radius**3
    params = VehicleParameters(mass=displaced, length=2 * radius, beam=2 * radius,
                               draft=2 * radius, rho=rho, r_cm=0.0, cd0=0.0, cd1=0.0,
                               cl_alpha=0.0)
    model = VehicleModel.from_parameters(params)
    seaway = Seaway.pierson_moskowitz(10.0, seed=2, spreading_exponent=2.0)
    state = initial_state((2.0, 1.0, 6.0), (0.1, -0.2, 0.7))
    velocity, gradient, acceleration = seaway.kinematics(state[:3], 3.0)
    generalized = model.mass_matrix @ model.derivative(3.0, state, seaway)[7:13]
    force = rotation_matrix(state[3:7]) @ generalized[:3]
    np.testing.assert_allclose(force, 1.5 * displaced * (acceleration + gradient @ velocity),
                               rtol=1e-12)
    np.testing.assert_allclose(generalized[3:], 0.0, atol=1e-12)


def test_rk4_converges_at_fourth_order():
    """The full closed-loop model in a 15-wave sea: errors fall 16-fold per halving."""
    errors, orders = verification.rk4_orders()
    np.testing.assert_allclose(orders, 4.0, atol=0.3)
    assert errors[-1] < 1e-5


def test_inertial_form_matches_eq3_for_the_relative_velocity():
    """nu_dot_r from the paper's eq. (3) as printed equals nu_dot - (vf_dot; 0)."""
    model = VehicleModel.from_parameters(VehicleParameters())
    seaway = Seaway.pierson_moskowitz(15.0, seed=9, spreading_exponent=3.0)
    state, t = STATE0.copy(), 2.0
    rotation = rotation_matrix(state[3:7])
    v, w = state[7:10], state[10:13]
    flow_velocity, gradient, acceleration = seaway.kinematics(state[:3], t)
    vf = rotation.T @ flow_velocity
    phi = rotation.T @ gradient.T @ rotation
    vf_dot = np.cross(vf, w) + rotation.T @ acceleration + phi.T @ v
    vr = v - vf

    def hat(a):
        return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])

    def block(top_left, bottom_left, bottom_right):
        return np.block([[top_left, np.zeros((3, 3))], [bottom_left, bottom_right]])

    mbar = np.diag([model.mass] * 3 + [0.0] * 3)
    nu, nu_r = state[7:13], np.concatenate((vr, w))
    external = model.mass_matrix @ model.derivative(t, state, seaway, (50.0, 10.0, 5.0))[7:13]
    # Remove the inertial terms to recover (f; tau), then assemble eq. (3) literally.
    inertial = ((model.added_mass + mbar)[:, :3] @ vf_dot
                - block(hat(w) + phi, hat(vr), hat(w)) @ (model.added_mass + mbar) @ nu_r
                - block(hat(w), hat(v), hat(w)) @ (model.rigid_body_mass - mbar) @ nu)
    forces = external - inertial
    printed_rhs = (-block(hat(w) + phi, hat(vr), hat(w)) @ (model.added_mass + mbar) @ nu_r
                   + (mbar - model.rigid_body_mass)[:, :3] @ vf_dot
                   - block(hat(w), hat(v), hat(w)) @ (model.rigid_body_mass - mbar) @ nu + forces)
    nu_r_dot = np.linalg.solve(model.mass_matrix, printed_rhs)
    nu_dot = model.derivative(t, state, seaway, (50.0, 10.0, 5.0))[7:13]
    np.testing.assert_allclose(nu_r_dot + np.concatenate((vf_dot, np.zeros(3))), nu_dot,
                               rtol=1e-12, atol=1e-14)


def test_lift_and_drag_on_relative_velocity():
    params = VehicleParameters()
    model = VehicleModel.from_parameters(params)
    area = math.pi * 0.135 * 0.15
    # pure surge at 2 m/s: drag only, q S C_D0
    force = model.lift_drag(np.array((2.0, 0.0, 0.0)))
    np.testing.assert_allclose(force, (-0.5 * 1025 * 4 * area * 0.28, 0, 0), rtol=1e-14)
    # lift is perpendicular to the flow, drag opposes it
    relative = np.array((2.0, 0.3, 0.4))
    force = model.lift_drag(relative)
    speed = np.linalg.norm(relative)
    alpha = math.atan2(0.4, 2.0)
    beta = math.asin(0.3 / speed)
    qs = 0.5 * 1025 * speed**2 * area
    drag = qs * (0.28 + 0.0056 * (alpha**2 + beta**2))
    assert -force @ relative / speed == pytest.approx(drag, rel=1e-12)
    assert model.lift_drag(np.zeros(3)).tolist() == [0.0, 0.0, 0.0]
    # steady surge speed under 50 N thrust, docs/theory.rst §6.2: 2.340 m/s on frontal area
    assert math.sqrt(2 * 50 / (1025 * params.lift_drag_area * 0.28)) == pytest.approx(2.340, abs=5e-4)


def test_immersion():
    """The depth of the ellipsoid's lowest point below the plane tangent to the
    surface over the CB: c below the CB level, hypot(a sin(theta), c
    cos(theta)) pitched, the crest's height added under a crest, and across
    a sloping surface sqrt((a s)^2 + c^2) below the CB's depth (the support
    of the hull along (s, 0, 1)); negative when all of the hull is above."""
    model = VehicleModel.from_parameters(VehicleParameters())   # a, b, c = 1, 0.15, 0.15 m
    calm = Seaway.calm()
    assert model.immersion(initial_state((0, 0, 2.0)), calm, 0.0) == pytest.approx(2.15)
    pitched = initial_state((0, 0, 2.0), (0.0, 0.5, 0.0))
    low = math.hypot(1.0 * math.sin(0.5), 0.15 * math.cos(0.5))
    assert model.immersion(pitched, calm, 0.0) == pytest.approx(2.0 + low, rel=1e-12)
    crest = Seaway.regular(1.0, 0.8)   # crest over x = 0 at t = 0: the surface is 1 m higher
    assert model.immersion(initial_state((0, 0, 2.0)), crest, 0.0) == pytest.approx(3.15)
    # a quarter period on, x = 0 is a node with the surface sloping at A k
    slope = 1.0 * 0.8 ** 2 / 9.81
    node = model.immersion(initial_state((0, 0, 0.5)), crest, 0.25 * 2 * math.pi / 0.8)
    assert node == pytest.approx(0.5 + math.hypot(1.0 * slope, 0.15), rel=1e-9)
    assert model.immersion(initial_state((0, 0, -0.1)), calm, 0.0) == pytest.approx(0.05)
    assert model.immersion(initial_state((0, 0, -0.2)), calm, 0.0) == pytest.approx(-0.05)


def test_hull_bottom():
    """The ellipsoid's lowest point: c below the CB level, the support point
    hypot(a sin(theta), c cos(theta)) pitched, and a roll turns b in."""
    model = VehicleModel.from_parameters(VehicleParameters())   # a, b, c = 1, 0.15, 0.15 m
    assert model.hull_bottom(initial_state((0, 0, 12.0))) == pytest.approx(12.15, abs=1e-12)
    for pitch in (0.3, -0.5, 1.2):
        pitched = initial_state((0, 0, 12.0), (0.0, pitch, 0.0))
        low = math.hypot(1.0 * math.sin(pitch), 0.15 * math.cos(pitch))
        assert model.hull_bottom(pitched) == pytest.approx(12.0 + low, rel=1e-12)
    # the hull's reach bounds every point
    assert model.hull_reach == 1.0


@pytest.mark.parametrize("field,value", [("mass", -1.0), ("length", 0.0), ("beam", -0.2),
                                         ("draft", float("nan")), ("rho", 0.0), ("r_sp", 0.0),
                                         ("cd0", -0.1), ("r_cm", 0.2), ("heave_fin_sign", 0),
                                         ("coefficient_angle_unit", "grad"),
                                         ("inertia_reference", "cg")])
def test_bad_vehicle_parameters(field, value):
    with pytest.raises(ValueError, match=f"'{field}'"):
        VehicleParameters(**{field: value})


def test_degree_coefficients_are_converted():
    per_degree = VehicleParameters(coefficient_angle_unit="deg")
    model = VehicleModel.from_parameters(per_degree)
    assert model.cd1 == pytest.approx(0.0056 * (180 / math.pi)**2)  # 18.38 per rad^2
    assert model.cd1 == pytest.approx(18.38, abs=0.01)
    assert model.cl_alpha == pytest.approx(0.15 * 180 / math.pi)


def test_buoyancy_choice():
    neutral = VehicleModel.from_parameters(VehicleParameters())
    literal = VehicleModel.from_parameters(VehicleParameters(neutral_buoyancy=False))
    assert neutral.net_weight == 0.0
    # docs/theory.rst §1.4: (88.7 kg - rho V) g, "17.3 N" there
    assert literal.net_weight == pytest.approx((88.7 - 1025 * 0.0848230) * 9.81, rel=1e-5)
    assert literal.net_weight == pytest.approx(17.3, abs=0.1)
