"""FMI 3.0 builds of the same FMUs: validation, units, and results equal to FMI 2.0."""

import pathlib

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
NAMES = ["UnderwaterVehicle", "DepthHeadingPD", "DepthHeadingFeedforward", "Sensors"]


@pytest.mark.parametrize("name", NAMES)
def test_fmi3_fmus_validate_with_units(fmus, fmus3, name):
    assert validate_fmu(str(fmus3[name])) == []
    three = read_model_description(fmus3[name])
    two = read_model_description(fmus[name])
    assert three.fmiVersion == "3.0" and three.coSimulation.canGetAndSetFMUstate
    variables3 = {v.name: v for v in three.modelVariables}
    assert variables3.pop("time").causality == "independent"
    # one definition of each variable: same names, causalities, units, starts, descriptions
    for variable in two.modelVariables:
        other = variables3[variable.name]
        assert other.causality == variable.causality and other.description == variable.description
        assert {"Real": "Float64", "Integer": "Int32"}[variable.type] == other.type
        assert other.unit == variable.unit and other.displayUnit == variable.displayUnit
        assert other.start == variable.start
    assert {u.name for u in three.unitDefinitions} == {u.name for u in two.unitDefinitions}
    assert three.guid != two.guid and three.version != two.version


def run(tmp_path, name, fmus_by_instance, tag):
    scenario = load_scenario(SCENARIOS / f"{name}.toml").with_overrides(
        experiment={"stop": 20.0}, fmus=fmus_by_instance)
    outcome = run_scenario(scenario, tmp_path / tag, plot=False)
    assert outcome.ok, outcome.message
    return outcome.results()[0]


@pytest.mark.parametrize("name,controller", [("natural_seaway", "DepthHeadingPD"),
                                             ("regular_wave_feedforward",
                                              "DepthHeadingFeedforward")])
def test_fmi3_and_mixed_systems_equal_fmi2(fmus, fmus3, tmp_path, name, controller):
    combinations = {
        "fmi2": {"plant": fmus["UnderwaterVehicle"], "controller": fmus[controller]},
        "fmi3": {"plant": fmus3["UnderwaterVehicle"], "controller": fmus3[controller]},
        "plant3": {"plant": fmus3["UnderwaterVehicle"], "controller": fmus[controller]},
        "controller3": {"plant": fmus["UnderwaterVehicle"], "controller": fmus3[controller]},
    }
    results = {tag: run(tmp_path, name, paths, tag) for tag, paths in combinations.items()}
    reference = results.pop("fmi2")
    for tag, columns in results.items():
        assert list(columns) == list(reference)
        for key in reference:
            assert np.array_equal(columns[key], reference[key]), (tag, key)


def test_fmi3_by_name_in_a_scenario(fmus3, tmp_path, monkeypatch):
    monkeypatch.setenv("UVWAVES_FMU_DIR", str(fmus3["UnderwaterVehicle"].parent.parent))
    scenario = load_scenario(SCENARIOS / "calm_water.toml").with_overrides(
        experiment={"stop": 5.0}, fmus={"plant": "fmi3/UnderwaterVehicle.fmu"})
    outcome = run_scenario(scenario, tmp_path, plot=False)
    assert outcome.ok and outcome.record["fmus"]["plant"]["path"].endswith(
        "fmi3/UnderwaterVehicle.fmu")


def test_build_command_builds_both_versions(tmp_path, capsys):
    from uvwaves_orchestrator.cli import main

    assert main(["build", "--fmi", "3", "--dest", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    for name in NAMES:
        assert (tmp_path / f"{name}.fmu").is_file() and (tmp_path / "fmi3" / f"{name}.fmu").is_file()
        assert f"{name} (FMI 3.0)" in printed and f"{name} (FMI 2.0)" in printed
        assert read_model_description(tmp_path / "fmi3" / f"{name}.fmu").fmiVersion == "3.0"
