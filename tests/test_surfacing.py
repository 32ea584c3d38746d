"""Through the surface in co-simulation: the plant FMU against uvwaves.simulate
across the crossing, and the surfacing mission (scenarios/surfacing.toml)."""

import math
import pathlib

import numpy as np
import pytest
from scipy import optimize

import uvwaves
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario, parse_scenario

from fmu_instance import run_plain_fmpy

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="module")
def fmu_dir(fmus):
    return next(iter(fmus.values())).parent


def test_the_plant_fmu_is_simulate_through_the_surface(fmu_dir, tmp_path):
    """The paper's PD asked for 0.2 m from 3 m in the paper's sea (the hull
    through the surface from about 8 s on): the co-simulation at 0.02 s is
    the monolithic run sampled alike, within 1e-9 m over 30 s, and the
    recorded wetted fraction is the reference model's."""
    data = load_scenario(SCENARIOS / "natural_seaway.toml").with_overrides(
        experiment={"stop": 30.0, "step": 0.02},
        parameters={"controller.depth_setpoint": 0.2, "plant.z0": 3.0}).to_dict()
    data["record"]["variables"] = ["plant.z", "plant.theta", "plant.wetted_fraction"]
    outcome = run_scenario(parse_scenario(data, "crossing.toml", SCENARIOS), tmp_path / "run",
                           fmu_dir, plot=False)
    assert outcome.ok, outcome.message
    columns, _ = outcome.results()
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)
    reference = uvwaves.simulate(seaway=seaway, controller=uvwaves.DepthHeadingPD(depth_setpoint=0.2),
                                 duration=30.0, step=0.01, control_period=0.02, record_every=2,
                                 state0=uvwaves.initial_state((0.0, 0.0, 3.0)))
    assert np.max(np.abs(columns["plant.z"] - reference.z)) < 1e-9
    model = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters())
    fractions = np.array([model.outputs(state, seaway, t)["wetted_fraction"]
                          for t, state in zip(reference.time, reference.state)])
    np.testing.assert_allclose(columns["plant.wetted_fraction"], fractions, rtol=0, atol=1e-9)
    assert 0.05 < np.mean(fractions < 1.0) < 0.9


def test_the_surfacing_mission_rises_floats_and_dives(fmu_dir, tmp_path):
    """scenarios/surfacing.toml: on its 1 % reserve, thrust cut, the vehicle
    breaks the surface within 25 s; awash in the paper's sea until the event
    at 90 s it has broken the surface some of the time and its GPS a fix
    now and then (each fix within 5 sigma = 7.5 m of the truth, the last one
    held in between);
    after the event it dives, within 1.5 m of 5 m from 110 s on."""
    outcome = run_scenario(SCENARIOS / "surfacing.toml", tmp_path / "mission", fmu_dir,
                           plot=False)
    assert outcome.ok, outcome.message
    columns, _ = outcome.results()
    time = columns["time"]
    broken = columns["plant.wetted_fraction"] < 1.0
    assert np.any(broken[time < 25.0])
    afloat = (time > 25.0) & (time < 90.0)
    assert 0.02 < np.mean(broken[afloat]) < 0.6
    fix = columns["sensors.gps_fix"] == 1.0
    assert 0 < np.sum(fix[afloat]) < np.sum(afloat)
    assert np.all(np.abs(columns["sensors.measured_x"][fix] - columns["plant.x"][fix]) < 7.5)
    # a fix at a 1 Hz sample is the antenna 5 cm or more above the water then
    # (the sensors, a feedthrough instance, recorded one step on: their values
    # at a point are those they gave for the point before, held since the sample)
    sampled = np.flatnonzero(np.abs(time - np.round(time)) < 1e-6)
    np.testing.assert_array_equal(fix[sampled[1:]],
                                  columns["plant.antenna_clearance"][sampled[:-1]] >= 0.05)
    assert np.all(columns["controller.thrust"][time < 90.0 - 1e-9] == 0.0)
    assert np.all(columns["controller.thrust"][time > 90.0 + 1e-9] == 50.0)
    assert np.max(np.abs(columns["plant.z"][time >= 110.0] - 5.0)) < 1.5


def test_a_buoyant_vehicle_released_at_5_m_comes_to_rest_afloat(fmus, tmp_path):
    """The plant FMU alone in a plain fmpy process (fmpy.simulate_fmu; uvwaves,
    numba and pythonfmu not importable): the paper's vehicle with 1 % reserve
    buoyancy released at rest at 5 m in calm water, no thrust, rises, breaks
    the surface and comes to rest where the level hull displaces V / 1.01:
    after 6000 s its CB within 1 mm of that depth and its pitch within 0.01
    deg (measured: 0.1 mm, 0.004 deg). It takes that long because little
    damps it there: its pitch (1.54 rad/s) makes almost no waves, so the
    paper's linear damping (0.1 N m s) alone decays it, by e in about 800 s;
    its heave's wave damping nearly vanishes at its natural frequency
    (docs/theory.rst §17)."""
    code = f"""
        from fmpy import simulate_fmu
        result = simulate_fmu({str(fmus["UnderwaterVehicle"])!r}, stop_time=6000.0,
                              output_interval=1.0, output=["z", "theta", "wetted_fraction"],
                              start_values={{"reserve_buoyancy": 0.01, "z0": 5.0,
                                             "wave_model": 0, "max_step": 0.02}})
        print(repr(float(result["z"][-1])), repr(float(result["theta"][-1])),
              repr(float(result["wetted_fraction"][-1])), repr(float(result["z"][60])))
    """
    process = run_plain_fmpy(tmp_path / "site", code, timeout=300)
    assert process.returncode == 0, process.stderr
    depth, pitch, fraction, at_a_minute = (float(value) for value in process.stdout.split())
    a, b, c = uvwaves.VehicleParameters().semi_axes
    wet = lambda d: math.pi * a * b * ((c + d) - (c ** 3 + d ** 3) / (3 * c ** 2))  # noqa: E731
    rest = optimize.brentq(lambda d: wet(d) * 1.01 / (4 / 3 * math.pi * a * b * c) - 1.0,
                           -c, c, xtol=1e-15)
    assert at_a_minute < 1.0                      # it has risen from 5 m
    assert abs(depth - rest) < 1e-3
    assert abs(math.degrees(pitch)) < 0.01
    assert fraction == pytest.approx(1.0 / 1.01, abs=1e-4)
