"""The fins as lifting surfaces (uvwaves.fins; docs/theory.rst §15): their
lift against the formula, their angle of attack in a wave against a hand
computation, the allocation's inverse, the kernel against the reference."""

import math
import pathlib

import numpy as np
import pytest

import uvwaves
from uvwaves import fastpath, verification
from uvwaves.fins import allocate, fin_flow_angles, fin_wrench
from uvwaves.vehicle import PAPER_FIN_STALL_ANGLE
from uvwaves.vehicle_file import load_vehicle

from test_fastpath import SEAWAYS, random_states, requires_numba

ROOT = pathlib.Path(__file__).resolve().parents[1]

PARAMETERS = uvwaves.VehicleParameters()
ANGLES = uvwaves.VehicleModel.from_parameters(PARAMETERS, fin_input="angles")
STRIP_ANGLES = uvwaves.VehicleModel.from_parameters(PARAMETERS, "strip", 12, fin_input="angles")
REMUS = load_vehicle(ROOT / "vehicles" / "remus100.toml")
REMUS_ANGLES = uvwaves.VehicleModel.from_vehicle(REMUS, "strip", 12, fin_input="angles")
RHO, AREA, SLOPE = PARAMETERS.rho, PARAMETERS.fin_area, PARAMETERS.fin_lift_slope
X_F = PARAMETERS.fin_position


def test_steady_lift_is_the_formula():
    """Calm water, level, speed u along b1, no rates: the planes' heave force is
    1/2 rho S C_La delta u^2 (1e-12), the pitch moment that force times the arm."""
    calm = uvwaves.Seaway.calm()
    for u, delta in ((2.34, 0.1), (1.0, -0.3), (3.0, 0.05)):
        state = uvwaves.initial_state(velocity=(u, 0, 0, 0, 0, 0))
        force, moment = ANGLES.fin_forcing(0.0, state, np.eye(3), calm, (0.0, delta, -delta))
        lift = 0.5 * RHO * AREA * SLOPE * delta * u ** 2
        assert force[2] == pytest.approx(-lift, rel=1e-12)      # a positive angle lifts the stern
        assert force[1] == pytest.approx(-lift, rel=1e-12)      # the rudder's at -delta
        assert moment[1] == pytest.approx(-X_F * force[2], rel=1e-12)
        assert moment[2] == pytest.approx(X_F * force[1], rel=1e-12)


def test_the_paper_vehicle_fins_give_its_saturation_at_stall():
    """At the 50 N cruise speed and the stall angle, the planes' moment is the
    paper's 69.6 N m; beyond stall it holds."""
    drag = 0.5 * RHO * PARAMETERS.lift_drag_area * PARAMETERS.cd0
    speed = math.sqrt(50.0 / drag)
    for angle in (PAPER_FIN_STALL_ANGLE, 2.0 * PAPER_FIN_STALL_ANGLE):
        _, moment = fin_wrench(-angle, 0.0, (speed, 0.0, 0.0), ANGLES.fin_lift_scale, X_F,
                               ANGLES.fin_stall_angle)
        assert moment[1] == pytest.approx(69.6, rel=1e-12)


def test_the_angle_of_attack_in_a_regular_wave_is_the_orbital_velocity_at_the_fins():
    """A regular wave of A = 0.74 m, omega = 0.86 rad/s from the bow, the vehicle
    at 5 m pitched 0.1 rad, at t = 3.7 s: the fins' flow angle is eq. (5) written
    out by hand at the fins' own position (1e-12; verification.fin_lift_errors),
    and the wave changes it by more than 0.01 rad from the body's own motion."""
    figures = verification.fin_lift_errors()
    assert figures["wave_angle_error"] <= 1e-12
    assert figures["lift_error"] <= 1e-12
    w, q, u = 0.05, 0.02, 2.0
    assert abs(figures["wave_angle"] - math.atan2(w - q * X_F, u)) > 0.01


def test_the_servo_figures_of_uvwaves_verify():
    figures = verification.servo_response()
    assert figures["lag_error"] <= 1e-12 and figures["ramp_error"] <= 1e-12
    assert figures["ramp_slope"] == pytest.approx(math.radians(30.0), rel=1e-9)


def test_the_allocation_fed_the_flow_at_the_fins_is_transparent():
    """Below stall, the angles the allocation gives from the flow at the fins
    produce the commanded moments (1e-12): the moment input is the angle input's
    limit of ideal actuators."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        relative = (rng.uniform(0.5, 3.0), rng.normal(scale=0.1), rng.normal(scale=0.1))
        alpha, beta, planes, rudder = fin_flow_angles(relative)
        pitch, yaw = rng.uniform(-60.0, 60.0, size=2)
        delta_s, delta_r = allocate(pitch, yaw, planes, rudder, ANGLES.fin_lift_scale, X_F,
                                    alpha, beta)
        if max(abs(alpha + delta_s), abs(beta - delta_r)) >= ANGLES.fin_stall_angle:
            continue
        _, moment = fin_wrench(delta_s, delta_r, relative, ANGLES.fin_lift_scale, X_F,
                               ANGLES.fin_stall_angle)
        assert moment[1] == pytest.approx(pitch, rel=1e-12, abs=1e-12)
        assert moment[2] == pytest.approx(yaw, rel=1e-12, abs=1e-12)


def test_the_fins_damp_pitch():
    """The planes held at 0, a pitch rate q makes a moment against it: the
    linear damping k U x_f^2 of the fin lift (10 %: the angle's atan)."""
    state = uvwaves.initial_state(velocity=(2.34, 0, 0, 0, 0.05, 0))
    _, moment = ANGLES.fin_forcing(0.0, state, np.eye(3), uvwaves.Seaway.calm(), (0, 0, 0))
    expected = -ANGLES.fin_lift_scale * 2.34 * X_F ** 2 * 0.05
    assert moment[1] == pytest.approx(expected, rel=1e-2)


def test_moment_input_is_unchanged_by_the_fins():
    """fin_input "moments" ignores the fin data: the paper's model to the bit."""
    moments = uvwaves.VehicleModel.from_parameters(PARAMETERS)
    finless = uvwaves.VehicleModel.from_parameters(PARAMETERS.replace(fin_area=0.0))
    seaway = SEAWAYS["paper"]
    for state, control in random_states(20):
        assert np.array_equal(moments.derivative(1.0, state, seaway, tuple(control)),
                              finless.derivative(1.0, state, seaway, tuple(control)))


@requires_numba
@pytest.mark.parametrize("name", ["paper", "sheared_current", "spread_finite_depth"])
@pytest.mark.parametrize("model", [ANGLES, STRIP_ANGLES, REMUS_ANGLES],
                         ids=["point", "strip", "remus100"])
def test_compiled_fin_derivative_matches_the_reference(name, model):
    """1e-12 relative to the largest entry on random states, angles of +-0.5 rad."""
    seaway = SEAWAYS[name]
    plant = fastpath.FastPlant(model, seaway)
    for state, control in random_states(100, seed=7):
        control = (control[0], control[1] / 80.0, control[2] / 80.0)
        reference = model.derivative(1.3, state, seaway, control)
        fast = plant.derivative(1.3, state, np.array(control))
        assert np.max(np.abs(fast - reference)) <= 1e-12 * np.max(np.abs(reference))


def test_remus_keeps_its_finless_damping_with_fin_angles():
    """REMUS's damping holds the fins' share for the moment input; with fin
    angles the hull's own (Prestero's hull terms) is used and the fins give
    theirs: k U x_f^2 = 1/2 rho S C_La U x_f^2 at the 1.5 m/s cruise, 14.9 N m s
    for a pair of Prestero's fins."""
    moments = uvwaves.VehicleModel.from_vehicle(REMUS)
    angles = uvwaves.VehicleModel.from_vehicle(REMUS, fin_input="angles")
    assert tuple(moments.damping) == REMUS.damping
    assert tuple(angles.damping) == REMUS.finless_damping == (0.13, 2.16, 2.16)
    fin_damping = angles.fin_lift_scale * 1.5 * REMUS.fin_position ** 2
    assert fin_damping == pytest.approx(0.5 * 1030 * 0.0133 * 3.12 * 1.5 * 0.6827 ** 2, rel=1e-12)
    assert fin_damping == pytest.approx(14.9, abs=0.05)


def test_bad_fin_parameters_are_refused_by_name():
    with pytest.raises(ValueError, match="'fin_position' = 0.3 is not allowed"):
        PARAMETERS.replace(fin_position=0.3)
    with pytest.raises(ValueError, match="'fin_stall_angle' = 2.0 is not allowed"):
        PARAMETERS.replace(fin_stall_angle=2.0)
    with pytest.raises(ValueError, match="'fin_area' = -1.0 is not allowed"):
        PARAMETERS.replace(fin_area=-1.0)
    with pytest.raises(ValueError, match="'fin_input' = 'torques' is not allowed"):
        uvwaves.VehicleModel.from_parameters(PARAMETERS, fin_input="torques")
