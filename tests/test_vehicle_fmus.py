"""Plant FMUs built for vehicle files: validation, the shipped controllers, results."""

import pathlib

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

import uvwaves
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario
from uvwaves.vehicle_file import load_vehicle, read_vehicle_file

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def vehicle_fmus(build_fmu, tmp_path_factory):
    folder = tmp_path_factory.mktemp("vehicle_fmus")
    return {name: build_fmu.build_one(None, folder, 2, vehicle=ROOT / "vehicles" / f"{name}.toml")
            for name in ("paper_ellipsoid", "remus100")}


def test_vehicle_fmus_validate_and_keep_the_plant_interface(vehicle_fmus, fmus):
    plant = fmpy.read_model_description(fmus["UnderwaterVehicle"])
    signals = {(v.name, v.causality) for v in plant.modelVariables
               if v.causality in ("input", "output")}
    for name, path in vehicle_fmus.items():
        assert validate_fmu(str(path)) == [], name
        description = fmpy.read_model_description(path)
        assert description.coSimulation.modelIdentifier == path.stem
        assert {(v.name, v.causality) for v in description.modelVariables
                if v.causality in ("input", "output")} == signals
    remus = {v.name: v for v in fmpy.read_model_description(vehicle_fmus["remus100"]).modelVariables}
    assert float(remus["mass"].start) == 30.48 and float(remus["r_sp"].start) == 0.6827
    assert "length" not in remus     # the hull is the vehicle file's


def test_the_paper_vehicle_fmu_equals_the_default_plant_bit_for_bit(vehicle_fmus, fmus):
    runs = [fmpy.simulate_fmu(str(path), stop_time=10.0, step_size=0.01,
                              start_values={"thrust": 50.0, "fin_pitch_moment": 3.0})
            for path in (vehicle_fmus["paper_ellipsoid"], fmus["UnderwaterVehicle"])]
    for name in runs[1].dtype.names:
        assert np.array_equal(runs[0][name], runs[1][name]), name


def test_the_remus_scenario_runs_with_the_shipped_controllers(fmus, tmp_path):
    """Through the master (the plant FMU built from the scenario's vehicle file): the
    same numbers as uvwaves.simulate sampling the controller at h (Gauss-Seidel)."""
    fmu_dir = next(iter(fmus.values())).parent
    scenario = load_scenario(ROOT / "scenarios" / "remus100_natural_seaway.toml")
    scenario = scenario.with_overrides(experiment={"stop": 30.0})
    outcome = run_scenario(scenario, tmp_path / "pd", fmu_dir, plot=False)
    assert outcome.ok
    columns, _ = outcome.results()
    parameters = read_vehicle_file(ROOT / "scenarios" / "remus100_natural_seaway.toml")
    controller = uvwaves.DepthHeadingPD(**parameters["instances"]["controller"]["parameters"])
    sampled = uvwaves.simulate(vehicle=load_vehicle(ROOT / "vehicles" / "remus100.toml"),
                               seaway=uvwaves.Seaway.pierson_moskowitz(10.0, seed=0),
                               controller=controller, duration=30.0, control_period=0.01)
    assert np.max(np.abs(columns["plant.z"] - sampled.z)) < 1e-9
    feedforward = scenario.with_overrides(
        fmus={"controller": "DepthHeadingFeedforward.fmu"},
        parameters={"controller.cruise_speed": 1.5, "controller.feedforward_lead": 0.3})
    assert run_scenario(feedforward, tmp_path / "ff", fmu_dir, plot=False).ok
