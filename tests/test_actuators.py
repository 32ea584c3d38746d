"""The actuators (docs/theory.rst §15): the servo's exact step response, its
rate and angle limits, the propeller's lag, the FMU state, the refusals, and
the loop through them."""

import math

import numpy as np
import pytest

from fmu_instance import GROUNDING, Instance, check_refusals, run_inputs, save_and_restore
from uvwaves_orchestrator.studies.compare import CASES, rms_depth_error
from uvwaves_orchestrator.studies.figures import SCENARIOS
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario
from uvwaves.actuators import ACTUATED, ACTUATOR_OUTPUTS, IDEAL_SERVOS, ActuatorSettings
from uvwaves.fastpath import FastActuators
from uvwaves.kernel.actuators import servo

STEP = 0.01
#: servos that only lag (a rate they never reach)
LAG_ONLY = ActuatorSettings(fin_time_constant=0.2, fin_rate_limit=1e6)


def _commands(n, stern=0.0, rudder=0.0, pitch=0.0, yaw=0.0, thrust=0.0, u=2.0):
    return np.tile((stern, rudder, pitch, yaw, thrust, u), (n, 1))


def test_a_step_through_the_lag_is_exact():
    """theta (1 - exp(-t / T)) at every communication point (1e-12): the lag
    is solved exactly over each step, so the step size does not matter."""
    for step in (0.01, 0.07):
        n = 200
        out = FastActuators(LAG_ONLY).run(_commands(n, stern=0.1, rudder=-0.05), step)
        t = np.arange(n) * step
        np.testing.assert_allclose(out[:, 0], 0.1 * (1 - np.exp(-t / 0.2)), rtol=0, atol=1e-12)
        np.testing.assert_allclose(out[:, 1], -0.05 * (1 - np.exp(-t / 0.2)), rtol=0, atol=1e-12)


def test_the_rate_limit_ramps_at_its_slope_then_the_lag_takes_over():
    """30 deg/s and T = 0.1 s: a 20 deg step ramps at exactly 30 deg/s until the
    gap is rate * T, then decays as the lag from there (1e-12)."""
    settings = ActuatorSettings()
    rate, tau, target = settings.fin_rate_limit, settings.fin_time_constant, math.radians(20)
    n = 150
    out = FastActuators(settings).run(_commands(n, stern=target), STEP)[:, 0]
    t = np.arange(n) * STEP
    ramp_end = (target - rate * tau) / rate
    ramping = t <= ramp_end
    np.testing.assert_allclose(out[ramping], rate * t[ramping], rtol=0, atol=1e-12)
    expected = target - rate * tau * np.exp(-(t[~ramping] - ramp_end) / tau)
    np.testing.assert_allclose(out[~ramping], expected, rtol=0, atol=1e-12)
    assert np.max(np.diff(out) / STEP) <= rate * (1 + 1e-12)


def test_servo_is_the_ode_it_solves():
    """The exact step against RK4 on d delta/dt = sat((c - delta) / T, R) in
    10^4 substeps (1e-9)."""
    for angle, command, tau, rate, h in ((0.0, 0.3, 0.1, 0.5, 0.4), (0.2, -0.1, 0.05, 2.0, 0.3),
                                         (0.0, 0.01, 0.1, 0.5, 0.2)):
        def slope(x):
            return min(rate, max(-rate, (command - x) / tau))
        x, dt = angle, h / 10_000
        for _ in range(10_000):
            k1 = slope(x)
            k2 = slope(x + 0.5 * dt * k1)
            k3 = slope(x + 0.5 * dt * k2)
            k4 = slope(x + dt * k3)
            x += dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6
        assert servo(angle, command, tau, rate, h) == pytest.approx(x, abs=1e-9)


def test_the_angle_limit_holds_and_the_propeller_lags():
    settings = ActuatorSettings(propeller_time_constant=0.5)
    out = FastActuators(settings).run(_commands(300, stern=1.0, rudder=-1.0, thrust=50.0), STEP)
    limit = settings.fin_angle_limit
    # the lag's approach: the gap 2.2 s after the ramp is rate T exp(-22), 1.5e-11 rad
    assert np.max(out[:, 0]) == pytest.approx(limit, abs=1e-10)
    assert np.min(out[:, 1]) == pytest.approx(-limit, abs=1e-10)
    assert np.all(np.abs(out[:, :2]) <= limit * (1 + 1e-15))
    t = np.arange(300) * STEP
    np.testing.assert_allclose(out[:, 2], 50.0 * (1 - np.exp(-t / 0.5)), rtol=0, atol=1e-11)


def test_the_allocation_gives_the_moment_at_the_measured_speed():
    """Ideal servos: a commanded pitch moment becomes the angle tau / (x_f k u^2),
    the speed floored at allocation_min_speed."""
    settings = IDEAL_SERVOS
    k = 0.5 * settings.rho * settings.fin_area * settings.fin_lift_slope
    for u, speed in ((2.0, 2.0), (0.1, settings.allocation_min_speed), (-1.5, 1.5)):
        out = FastActuators(settings).run(_commands(2, pitch=3.0, yaw=-2.0, u=u), STEP)
        assert out[1, 0] == pytest.approx(3.0 / (settings.fin_position * k * speed ** 2),
                                          rel=1e-12)
        assert out[1, 1] == pytest.approx(-2.0 / (settings.fin_position * k * speed ** 2),
                                          rel=1e-12)


def test_bad_settings_are_refused_by_name():
    with pytest.raises(ValueError, match="parameter 'fin_time_constant' = -0.1 is not allowed: "
                                         "must be from 0 to 100 s"):
        ActuatorSettings(fin_time_constant=-0.1)
    with pytest.raises(ValueError, match="parameter 'fin_rate_limit' = 0.0 is not allowed: "
                                         "must be > 0 and at most 1e[+]06 rad/s"):
        ActuatorSettings(fin_rate_limit=0.0)
    with pytest.raises(ValueError, match="parameter 'thrust_limit' = 1000000.0 is not allowed: "
                                         "must be > 0 and at most 100000 N"):
        ActuatorSettings(thrust_limit=1e6)
    with pytest.raises(ValueError, match="parameter 'fin_angle_limit' = 2.0 is not allowed"):
        ActuatorSettings(fin_angle_limit=2.0)


# --------------------------------------------------------------------------
# the FMU, both backends

def _inputs_at(k):
    """Commands that move: a slow sine of angle and moment, a thrust step."""
    return dict(zip(ACTUATED, (0.2 * math.sin(0.03 * k), -0.1, 20.0 * math.cos(0.02 * k), 5.0,
                               50.0, 2.0)))


def _continue(actuators, first, n, save_at=None):
    return run_inputs(actuators, _inputs_at, ACTUATOR_OUTPUTS, first, n, STEP, save_at)


@pytest.mark.parametrize("python_slave", [False, True], ids=["compiled", "python"])
def test_the_fmu_is_the_model_and_its_state_restores(fmus, monkeypatch, python_slave):
    """In plain fmpy: the Actuators FMU gives FastActuators' numbers bit for
    bit; its state saved half way (serialized) and restored in a fresh instance
    continues the run bit for bit."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    rows, again = save_and_restore(fmus["Actuators"], _inputs_at, ACTUATOR_OUTPUTS, 400, STEP)
    np.testing.assert_array_equal(again, rows[200:])
    expected = FastActuators(ActuatorSettings()).run(
        np.array([[_inputs_at(k)[name] for name in ACTUATED] for k in range(400)]), STEP)
    np.testing.assert_array_equal(rows, expected)


def test_a_step_in_plain_fmpy_follows_the_lag_and_the_ramp(fmus):
    """fmpy.simulate_fmu on the Actuators FMU alone, in a plain process: a
    0.1 rad step command follows 0.1 (1 - exp(-t / T)) at every output point
    (1e-9) with the rate limit out of reach, and ramps at exactly 30 deg/s
    with it; a 1 rad command stops at the 25 deg angle limit."""
    from fmpy import simulate_fmu
    path = str(fmus["Actuators"])
    lag = simulate_fmu(path, stop_time=1.0, output_interval=STEP,
                       start_values={"stern_plane_command": 0.1, "fin_rate_limit": 1e6},
                       output=["stern_plane_angle"])
    np.testing.assert_allclose(lag["stern_plane_angle"], 0.1 * (1 - np.exp(-lag["time"] / 0.1)),
                               rtol=0, atol=1e-9)
    ramp = simulate_fmu(path, stop_time=2.0, output_interval=STEP,
                        start_values={"stern_plane_command": 1.0}, output=["stern_plane_angle"])
    angle, t = ramp["stern_plane_angle"], ramp["time"]
    ramping = t <= (math.radians(25.0) - math.radians(30.0) * 0.1) / math.radians(30.0)
    np.testing.assert_allclose(angle[ramping], math.radians(30.0) * t[ramping], rtol=0, atol=1e-9)
    assert np.max(angle) == pytest.approx(math.radians(25.0), abs=1e-6)
    assert np.all(angle <= math.radians(25.0) + 1e-12)


def test_fmi3_gives_the_fmi2_numbers(fmus, fmus3, monkeypatch):
    runs = []
    for path in (fmus["Actuators"], fmus3["Actuators"]):
        actuators = Instance(path, "actuators")
        try:
            runs.append(_continue(actuators, 0, 300)[0])
        finally:
            actuators.close()
    np.testing.assert_array_equal(runs[1], runs[0])


@pytest.mark.parametrize("python_slave", [False, True], ids=["compiled", "python"])
def test_the_fmu_refuses_a_bad_parameter_and_a_nan_input(fmus, monkeypatch, python_slave):
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    check_refusals(fmus["Actuators"], {"fin_rate_limit": -1.0},
                   "parameter 'fin_rate_limit' = -1.0 is not allowed: must be > 0 and at most "
                   "1e+06 rad/s", "fin_pitch_moment", STEP)


# --------------------------------------------------------------------------
# the loop through the actuators

def _run_case(case, controller, fmus, tmp_path, **experiment):
    file, overrides = CASES[case][controller]
    scenario = load_scenario(SCENARIOS / file).with_overrides(experiment=experiment or None,
                                                              **overrides)
    return run_scenario(scenario, tmp_path / case / controller, fmus["Actuators"].parent,
                        plot=False)


def test_ideal_servos_give_the_paper_result_within_the_fin_model(fmus, tmp_path):
    """The paper's PD through ideal servos and the fin model: its RMS depth
    error within 10 % of the moment-input run's (0.202 m): what the fin lift
    in the flow at the fins changes, the actuators aside."""
    ideal = _run_case("natural_seaway_ideal_servos", "DepthHeadingPD", fmus, tmp_path)
    moments = _run_case("natural_seaway", "DepthHeadingPD", fmus, tmp_path)
    assert ideal.ok and moments.ok
    assert rms_depth_error(ideal) == pytest.approx(rms_depth_error(moments), rel=0.1)


@pytest.mark.parametrize("designed", ["DepthHeadingPDRetuned", "DepthHeadingLQRActuated"])
def test_controllers_designed_for_the_actuators_hold_the_depth(fmus, tmp_path, designed):
    """Servos of 0.1 s, 30 deg/s, +-25 deg and a 0.5 s propeller lag: the
    paper's PD gains no longer hold the depth (RMS > 1 m; the yaw loop turns
    the vehicle in circles); the PD retuned for the servos and the LQR
    designed with their states hold it to <= 0.30 m over their whole 60 s
    run, less than half of the paper's PD, and the fins never turn faster
    than the servos' rate."""
    paper = _run_case("natural_seaway_actuators", "DepthHeadingPD", fmus, tmp_path)
    controller = _run_case("natural_seaway_actuators", designed, fmus, tmp_path)
    assert paper.ok and controller.ok
    assert rms_depth_error(paper) > 1.0
    assert rms_depth_error(controller) <= 0.30
    assert rms_depth_error(controller) <= 0.5 * rms_depth_error(paper)
    columns, _ = controller.results()
    assert columns["time"][-1] == pytest.approx(60.0)
    rates = np.diff(columns["actuators.stern_plane_angle"]) / np.diff(columns["time"])
    assert np.max(np.abs(rates)) <= math.radians(30.0) * (1 + 1e-9)



def test_a_run_the_plant_ends_is_a_result(fmus, tmp_path, monkeypatch):
    """The retuned PD through the actuators asked for 30 m in 14 m of water:
    the hull hits the sea bottom some seconds in and the plant Discards.
    compare-controllers reports the run (its status, the RMS over what ran:
    none of [20, 60] s, so NaN; 'stopped' in the table) instead of failing,
    and the run's rows are kept up to the refused step."""
    from uvwaves_orchestrator.studies import compare
    file, _ = CASES["natural_seaway_actuators"]["DepthHeadingPDRetuned"]
    overrides = {"parameters": GROUNDING}
    monkeypatch.setitem(compare.CASES, "grounding", {"DepthHeadingPD": (file, overrides)})
    outcomes = []

    def run(scenario, out, label):
        outcomes.append(run_scenario(scenario, out, fmus["Actuators"].parent, plot=False))
        return outcomes[-1]
    table = compare.compare_controllers(run, tmp_path, cases=["grounding"])
    result = table["grounding"]["DepthHeadingPD"]
    assert result["status"].startswith("discard: plant returned discard")
    assert "the hull hit the sea bottom" in result["status"]
    assert math.isnan(result["rms"]) and "nan" in compare.format_table(table)
    assert "stopped" in compare.format_table(table)
    rows, _ = outcomes[0].results()
    assert 2.0 < rows["time"][-1] < 20.0 and len(rows["time"]) == round(rows["time"][-1] / STEP) + 1
    assert compare.rms_depth_error(outcomes[0], start=2.0) > 0.0
