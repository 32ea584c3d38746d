"""The sensors (docs/theory.rst §14): their statistics, their timing, their
generator in the FMU state, and the loop through them."""

import dataclasses
import math

import numpy as np
import pytest

from fmu_instance import Instance, check_refusals, run_inputs, save_and_restore
from uvwaves_orchestrator.studies.compare import CASES, rms_depth_error
from uvwaves_orchestrator.studies.figures import SCENARIOS
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario
from uvwaves import verification
from uvwaves.fastpath import FastSensors
from uvwaves.sensors import IDEAL, MEASURED, ONE_FOR_ONE, SENSED, SensorSettings, allan_deviation

N_SAMPLES = 100_000
STEP = 0.01
#: SENSED: 10 m deep, turning slightly, 1.5 m/s; 120 m North, 40 m East, a
#: crest 0.3 m high over it, the antenna 9.9 m under the water
TRUE = np.array([10.0, 0.02, -0.01, 0.5, 1.5, 0.1, -0.05, 0.0, 0.0, 0.0,
                 120.0, 40.0, 0.3, -9.9])
#: the one-for-one measurements' columns
ONE = len(ONE_FOR_ONE)


@pytest.fixture(scope="module")
def statistics():
    return verification.sensor_statistics(n=N_SAMPLES, step=STEP)


def _run(settings, n, true=TRUE, step=STEP):
    return FastSensors(settings).run(np.tile(true, (n, 1)), step)


def _only(**changes):
    """Ideal sensors but for ``changes``."""
    return dataclasses.replace(IDEAL, **changes)


def test_depth_noise_has_its_mean_and_deviation(statistics):
    """10^5 samples of white noise sigma = 5 mm on a 2 cm bias: the sample mean
    within 3 sigma / sqrt(n) of the bias, the sample deviation within 3 sigma /
    sqrt(2 n) of sigma (their sampling errors); consecutive samples
    uncorrelated (|r| within 3 / sqrt(n))."""
    assert statistics["depth_mean_sigmas"] <= 3.0
    assert statistics["depth_std_sigmas"] <= 3.0
    assert abs(statistics["lag_one"]) <= 3 / math.sqrt(N_SAMPLES)


def test_the_other_noises_have_their_deviations():
    settings = _only(attitude_noise=1e-3, heading_noise=4e-3, rate_noise=2e-3, dvl_noise=0.01)
    error = _run(settings, N_SAMPLES)[:, :ONE] - TRUE[:ONE]
    expected = [0, 1e-3, 1e-3, 4e-3, 0.01, 0.01, 0.01, 2e-3, 2e-3, 2e-3]
    for column, sigma in enumerate(expected):
        deviation = error[:, column].std(ddof=1)
        assert abs(deviation - sigma) <= 3 * sigma / math.sqrt(2 * N_SAMPLES) + 1e-15, column
        assert abs(error[:, column].mean()) <= 3 * sigma / math.sqrt(N_SAMPLES) + 1e-15, column


def test_the_rate_bias_walk_turns_the_allan_slope_from_minus_to_plus_one_half(statistics):
    """A gyro at rest, 10^5 samples at 100 Hz: white noise (slope -1/2) at
    short averaging times, the bias's random walk (+1/2) at long ones; the
    deviation within 15 % of sqrt(s^2 dt / tau + K^2 tau / 3) in between."""
    assert abs(statistics["allan_slope_short"] + 0.5) <= 0.05
    assert abs(statistics["allan_slope_long"] - 0.5) <= 0.15
    assert statistics["allan_error"] <= 0.15


def test_the_attitude_noise_is_white_at_every_averaging_time():
    angle = _run(_only(attitude_noise=1e-3), N_SAMPLES, np.zeros(len(SENSED)))[:, 1]
    sizes = np.unique(np.logspace(0, math.log10(N_SAMPLES // 8), 30).astype(int))
    tau, deviation = allan_deviation(angle, STEP, sizes)
    assert abs(np.polyfit(np.log(tau), np.log(deviation), 1)[0] + 0.5) <= 0.05


def test_allan_deviation_refuses_a_cluster_too_long():
    with pytest.raises(ValueError, match="cluster size 6 is not allowed"):
        allan_deviation(np.zeros(10), 1.0, [6])


def test_quantization_steps_are_exact():
    """Every depth is a whole number of steps q, bit for bit; on a slow ramp
    with no noise the output moves one step at a time and stays within q/2."""
    for q in (0.002, 0.005, 0.01):
        noisy = _run(_only(depth_noise=0.003, depth_resolution=q), 10_000)[:, 0]
        steps = np.floor(noisy / q + 0.5)
        np.testing.assert_array_equal(noisy, q * steps)
        assert len(np.unique(steps)) >= 2
    ramp = np.tile(TRUE, (5000, 1))
    ramp[:, 0] = 10.0 + np.linspace(0.0, 0.2, 5000)
    depth = FastSensors(_only(depth_resolution=q)).run(ramp, STEP)[:, 0]
    assert set(np.round(np.diff(depth) / q)) == {0.0, 1.0}
    assert np.max(np.abs(depth - ramp[:, 0])) <= q / 2 + 1e-12


def test_the_lag_is_the_first_order_step_response():
    """A 1 m step in depth through a 0.5 s lag: 1 - exp(-t / tau) at every
    communication point (1e-12), t from the point before the one the new
    depth is first set at (the sensor takes a signal set at a point as held
    over the interval that ends there)."""
    true = np.tile(TRUE, (300, 1))
    true[100:, 0] += 1.0
    depth = FastSensors(_only(depth_time_constant=0.5)).run(true, STEP)[:, 0]
    t = STEP * np.arange(1, 201)
    np.testing.assert_allclose(depth[100:] - TRUE[0], 1.0 - np.exp(-t / 0.5), atol=1e-12)
    np.testing.assert_array_equal(depth[:100], TRUE[0])


def test_each_sensor_samples_at_its_rate_and_holds():
    """At 100 Hz communication: the depth changes every 10th point (10 Hz),
    the DVL every 20th (5 Hz), the IMU at every point (100 Hz)."""
    true = np.tile(TRUE, (1001, 1))
    true[:, 0] += np.arange(1001) * 1e-3
    true[:, 4] += np.arange(1001) * 1e-3
    true[:, 7] += np.arange(1001) * 1e-3
    out = FastSensors(_only(depth_rate=10.0, dvl_rate=5.0, imu_rate=100.0)).run(true, STEP)
    for column, every in ((0, 10), (4, 20), (7, 1)):
        changes = np.flatnonzero(np.diff(out[:, column])) + 1
        np.testing.assert_array_equal(changes, np.arange(every, 1001, every))
        np.testing.assert_array_equal(out[changes, column], true[changes, column])


@pytest.mark.parametrize("depth, water_depth, valid", [
    (0.5, 0.0, False),      # above dvl_min_depth = 1 m
    (20.0, 0.0, True),      # deep water: the bottom taken as in range
    (20.0, 50.0, True),     # 30 m altitude
    (49.5, 50.0, False),    # 0.5 m altitude < 0.7 m
    (5.0, 100.0, False),    # 95 m altitude > 90 m
])
def test_the_dvl_drops_out_near_the_surface_and_the_bottom(depth, water_depth, valid):
    """A dropout holds the last valid velocity and says so in dvl_valid."""
    model = FastSensors(SensorSettings(water_depth=water_depth, dvl_noise=0.0, dvl_rate=0.0))
    first = model.measure(TRUE)   # valid at 10 m (altitudes 40 m, 90 m: in range)
    assert first[10] == 1.0
    np.testing.assert_array_equal(first[4:7], TRUE[4:7])
    moved = TRUE.copy()
    moved[0], moved[4:7] = depth, (2.0, 0.3, 0.2)
    model.step(0.0, STEP)
    out = model.measure(moved)
    assert out[10] == (1.0 if valid else 0.0)
    np.testing.assert_array_equal(out[4:7], moved[4:7] if valid else TRUE[4:7])


def test_the_depth_port_out_of_the_water_reads_zero():
    """The port (at the CB) above the surface over it reads 0 m, plus the
    sensor's bias; below, the depth as before, wherever the surface is (1 cm
    under a trough 0.5 m deep, 0.2 m over the mean level under a crest)."""
    model = FastSensors(_only(depth_bias=0.01))
    reading = MEASURED.index("measured_z")
    for depth, elevation in ((-0.49, -0.5), (-0.51, -0.5), (-0.2, 0.3), (0.3, -0.29),
                             (0.3, -0.31)):
        true = TRUE.copy()
        true[0], true[SENSED.index("wave_elevation")] = depth, elevation
        out = model.measure(true)
        wet = depth + elevation >= 0.0
        assert out[reading] == pytest.approx((depth if wet else 0.0) + 0.01, abs=1e-15), \
            (depth, elevation)
        model.step(0.0, STEP)


def test_the_gps_fixes_with_its_noise_only_with_the_antenna_clear():
    """10^4 points with the antenna 0.2 m up: a fix at every 1 Hz sample, the
    position's error of deviation gps_noise = 1.5 m per axis (within 3 sigma /
    sqrt(2 n)) and mean 0; the antenna 4 cm up (under gps_min_clearance = 5
    cm) or under water: no fix, the last fix held."""
    settings = SensorSettings(gps_rate=0.0)
    true = np.tile(TRUE, (10_000, 1))
    true[:, SENSED.index("antenna_clearance")] = 0.2
    out = FastSensors(settings).run(true, STEP)
    columns = [MEASURED.index("measured_x"), MEASURED.index("measured_y")]
    np.testing.assert_array_equal(out[:, MEASURED.index("gps_fix")], 1.0)
    error = out[:, columns] - true[:, 10:12]
    for axis in range(2):
        assert abs(error[:, axis].std(ddof=1) - 1.5) <= 3 * 1.5 / math.sqrt(2 * 10_000)
        assert abs(error[:, axis].mean()) <= 3 * 1.5 / math.sqrt(10_000)
    for clearance in (0.04, -0.3):
        model = FastSensors(settings)
        fixed = model.measure(true[0])
        model.step(0.0, STEP)
        moved = true[0].copy()
        moved[10:12] += 50.0
        moved[SENSED.index("antenna_clearance")] = clearance
        held = model.measure(moved)
        assert fixed[MEASURED.index("gps_fix")] == 1.0 and held[MEASURED.index("gps_fix")] == 0.0
        np.testing.assert_array_equal(held[columns], fixed[columns])


def test_the_same_seed_gives_the_same_samples():
    first = _run(SensorSettings(seed=7), 2000)
    np.testing.assert_array_equal(first, _run(SensorSettings(seed=7), 2000))
    other = _run(SensorSettings(seed=8), 2000)
    assert np.all(first[:, 1] != other[:, 1])


def test_ideal_sensors_pass_the_signals_through():
    true = np.random.default_rng(3).normal(size=(500, len(SENSED)))
    true[:, 0] += 10.0   # below the surface: no dropout
    true[:, 1:4] = np.clip(true[:, 1:4], -3.0, 3.0)   # angles as the plant gives them
    true[:, SENSED.index("antenna_clearance")] = np.where(np.arange(500) % 2, 0.5, -0.5)
    out = FastSensors(IDEAL).run(true, STEP)
    np.testing.assert_array_equal(out[:, :ONE], true[:, :ONE])
    np.testing.assert_array_equal(out[:, MEASURED.index("dvl_valid")], 1.0)
    # the GPS: a fix at the odd points (the antenna 0.5 m up), held at the even ones
    fix = out[:, MEASURED.index("gps_fix")]
    np.testing.assert_array_equal(fix, np.arange(500) % 2)
    position = out[:, [MEASURED.index("measured_x"), MEASURED.index("measured_y")]]
    np.testing.assert_array_equal(position[1::2], true[1::2, 10:12])
    np.testing.assert_array_equal(position[2::2], true[1:-1:2, 10:12])


def test_readings_saturate_at_the_ranges_and_angles_wrap():
    """Beyond its range a sensor reads its range (depth, body rates, DVL
    velocities, either way); an angle beyond pi reads as the same angle in
    (-pi, pi], exactly for an angle in range, to rounding for one of 1e9 rad."""
    settings = dataclasses.replace(IDEAL, depth_range=50.0, rate_range=2.0,
                                   dvl_velocity_range=3.0)
    true = np.array([[80.0, 3.5, -7.0, 1e9, 4.0, -5.0, 1.0, 2.5, -9.0, 1.5],
                     [20.0, math.pi, -math.pi, 0.25, -2.0, 2.0, 3.0, -2.0, 2.0, 0.0],
                     [-60.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    # deep under a flat sea: the depth port wet even at -60 m (the elevation 70 m)
    true = np.column_stack((true, np.zeros((3, 2)), (0.0, 0.0, 70.0), np.full(3, -5.0)))
    out = FastSensors(settings).run(true, STEP)
    assert out[2, 0] == -50.0
    np.testing.assert_array_equal(out[0, [0, 4, 5, 6, 7, 8, 9]], [50.0, 3.0, -3.0, 1.0, 2.0, -2.0,
                                                                 1.5])
    np.testing.assert_allclose(out[0, 1:4], [3.5 - 2 * math.pi, -7.0 + 2 * math.pi,
                                             math.remainder(1e9, 2 * math.pi)], atol=1e-6)
    np.testing.assert_array_equal(out[1, :10], [20.0, math.pi, math.pi, 0.25, -2.0, 2.0, 3.0,
                                                -2.0, 2.0, 0.0])


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="parameter 'depth_noise' = -1.0 is not allowed: must "
                                         "be from 0 to 10 m"):
        SensorSettings(depth_noise=-1.0)
    with pytest.raises(ValueError, match="parameter 'imu_rate' = nan is not allowed"):
        SensorSettings(imu_rate=math.nan)


# --------------------------------------------------------------------------
# the FMU, both backends


def _true_at(k):
    return dict(zip(SENSED, TRUE + 0.01 * math.sin(0.05 * k)))


def _fmu_run(path, n, monkeypatch, python_slave):
    """The Sensors FMU's outputs over n points of a moving input."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    sensors = Instance(path, "sensors")
    try:
        assert sensors.initialization == "ok"
        return run_inputs(sensors, _true_at, MEASURED, 0, n, STEP)[0]
    finally:
        sensors.close()


@pytest.mark.parametrize("python_slave", [False, True], ids=["compiled", "python"])
def test_the_fmu_state_restores_the_generator(fmus, monkeypatch, python_slave):
    """The FMU state saved half way (serialized), restored in a fresh
    instance: the rest of the run bit for bit; and the FMU is FastSensors."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    rows, again = save_and_restore(fmus["Sensors"], _true_at, MEASURED, 400, STEP)
    np.testing.assert_array_equal(again, rows[200:])
    model = FastSensors(SensorSettings())
    expected = model.run(np.array([[_true_at(k)[name] for name in SENSED] for k in range(400)]),
                         STEP)
    np.testing.assert_array_equal(rows, expected)


def test_fmi3_gives_the_fmi2_numbers(fmus, fmus3, monkeypatch):
    two = _fmu_run(fmus["Sensors"], 300, monkeypatch, False)
    three = _fmu_run(fmus3["Sensors"], 300, monkeypatch, False)
    np.testing.assert_array_equal(three, two)


@pytest.mark.parametrize("python_slave", [False, True], ids=["compiled", "python"])
def test_the_fmu_refuses_a_bad_parameter_and_a_nan_input(fmus, monkeypatch, python_slave):
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    check_refusals(fmus["Sensors"], {"dvl_noise": -0.1},
                   "parameter 'dvl_noise' = -0.1 is not allowed: must be from 0 to 1 m/s", "q", STEP)


# --------------------------------------------------------------------------
# the loop through the sensors

_IDEAL_PARAMETERS = {f"sensors.{name}": getattr(IDEAL, name) for name in IDEAL.__dataclass_fields__}


@pytest.mark.parametrize("controller", ["DepthHeadingPD", "DepthHeadingLQR"])
def test_ideal_sensors_change_nothing(fmus, tmp_path, controller):
    """The paper's case through ideal sensors is the run without them
    (1e-12), for the PD law and the LQR (which reads every sensed signal)."""
    short = {"stop": 10.0}
    file, overrides = CASES["natural_seaway_sensors"][controller]
    through = load_scenario(SCENARIOS / file).with_overrides(
        experiment=short, fmus=overrides.get("fmus"),
        parameters={**overrides.get("parameters", {}), **_IDEAL_PARAMETERS})
    direct_file, direct_overrides = CASES["natural_seaway"][controller]
    direct = load_scenario(SCENARIOS / direct_file).with_overrides(experiment=short,
                                                                   **direct_overrides)
    folder = fmus["Sensors"].parent
    with_sensors = run_scenario(through, tmp_path / "through", folder, plot=False)
    without = run_scenario(direct, tmp_path / "direct", folder, plot=False)
    assert with_sensors.ok and without.ok
    a, _ = with_sensors.results()
    b, _ = without.results()
    for name in ("plant.z", "plant.theta", "plant.psi", "plant.u", "plant.q"):
        np.testing.assert_allclose(a[name], b[name], rtol=0, atol=1e-12, err_msg=name)


def test_the_sensors_scenario_runs(fmus, tmp_path):
    """The paper's case through the datasheet-class sensors: the vehicle holds
    its depth within a few centimetres of the noise-free run's RMS error."""
    folder = fmus["Sensors"].parent
    outcome = run_scenario(SCENARIOS / "natural_seaway_sensors.toml", tmp_path / "s", folder,
                           plot=False)
    assert outcome.ok
    columns, _ = outcome.results()
    assert set(np.unique(columns["sensors.dvl_valid"])) == {1.0}
    measured = columns["sensors.measured_z"] - columns["plant.z"]
    assert 0.0 < np.std(measured[100:]) < 0.05
    assert abs(rms_depth_error(outcome) - 0.2016) < 0.05


def test_the_declared_dependencies_hold(fmus):
    """Each true signal moved in turn: the measurements that change are those
    the modelDescription says depend on it: the DVL's on the depth too (moved
    across dvl_min_depth it drops out), the depth's on the elevation (its port
    just under a trough), the GPS's on the antenna's clearance (just above
    gps_min_clearance)."""
    from test_model_structure import structure
    declared, _ = structure(fmus["Sensors"])
    sensors = Instance(fmus["Sensors"], "dependencies")
    try:
        base = _true_at(0)
        base["z"] = 1.005   # just below dvl_min_depth = 1 m
        base["wave_elevation"] = -1.0   # the port 5 mm under the trough
        base["antenna_clearance"] = 0.055   # 5 mm above gps_min_clearance
        sensors.set(base)
        before = sensors.get(list(MEASURED))
        for name in SENSED:
            sensors.set({**base, name: base[name] - 0.01})
            now = sensors.get(list(MEASURED))
            changed = {output for output, a, b in zip(MEASURED, before, now) if a != b}
            assert changed == {output for output in MEASURED if name in declared[output]}, name
            sensors.set(base)
    finally:
        sensors.close()
