"""Other FMI tools: Open Simulation Platform's libcosim, and SSP 1.0 archives."""

import json
import pathlib
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd

from uvwaves_orchestrator.cli import main
from uvwaves_orchestrator.cosim.results import read_csv
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import ScenarioError, load_scenario
from uvwaves_orchestrator.cosim.ssp import export_ssp
from uvwaves_orchestrator.cosim.systems import load_system
from fmu_instance import GROUNDING

libcosim = pytest.importorskip("libcosimpy")

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="module")
def fmu_dir(fmus):
    return next(iter(fmus.values())).parent


def results(outcome):
    return outcome.results()[0]


def max_difference(a, b):
    assert list(a) == list(b) and len(a["time"]) == len(b["time"])
    return max(float(np.max(np.abs(a[k] - b[k]))) for k in a)


@pytest.mark.parametrize("name", ["natural_seaway", "regular_wave_feedforward"])
def test_libcosim_reproduces_the_master(fmu_dir, tmp_path, name):
    """libcosim's fixed-step algorithm is Jacobi: same results to 1e-9 (measured ~1e-12)."""
    scenario = load_scenario(SCENARIOS / f"{name}.toml").with_overrides(
        experiment={"stop": 20.0, "algorithm": "jacobi"})
    ours = run_scenario(scenario, tmp_path / "fmpy", fmu_dir, plot=False)
    theirs = run_scenario(scenario, tmp_path / "libcosim", fmu_dir, plot=False, engine="libcosim")
    assert ours.ok and theirs.ok
    assert max_difference(results(ours), results(theirs)) < 1e-9
    assert theirs.record["engine"] == "libcosim" and theirs.record["algorithm"] == "jacobi"


def test_libcosim_engine_from_the_cli(fmu_dir, tmp_path, capsys):
    out = tmp_path / "run"
    scenario = SCENARIOS / "calm_water.toml"
    assert main(["run", str(scenario), "--engine", "libcosim", "--out", str(out),
                 "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    assert "libcosim runs jacobi" in capsys.readouterr().err
    columns, units = read_csv(out / "results.csv")
    assert columns["time"][-1] == 60.0 and units["plant.z"] == "m"
    assert json.loads((out / "run.json").read_text())["engine"] == "libcosim"
    assert (out / "plot.png").stat().st_size > 20_000


def test_libcosim_reports_a_failing_step(fmu_dir, tmp_path):
    scenario = load_scenario(SCENARIOS / "regular_wave.toml").with_overrides(
        parameters=GROUNDING)
    outcome = run_scenario(scenario, tmp_path, fmu_dir, plot=False, engine="libcosim")
    assert outcome.status == "error" and "plant" in outcome.message
    assert 1.0 < results(outcome)["time"][-1] < 60.0


def test_ssp_export_validates_and_carries_everything(fmu_dir, tmp_path):
    path = export_ssp(load_scenario(SCENARIOS / "natural_seaway_feedforward.toml"),
                      tmp_path / "system.ssp", fmu_dir)
    ssd = read_ssd(str(path), validate=True)   # the SSP 1.0 schema, shipped with fmpy
    components = {c.name: c for c in ssd.system.elements}
    assert set(components) == {"plant", "controller"}
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
    for component in components.values():
        assert component.source in names
    plant = components["plant"]
    values = {p.name: p.value for s in plant.parameterBindings[0].parameterValues
              for p in s.parameters}
    assert values["wind_speed"] == "10.0" and values["wave_model"] == "2"
    assert len(ssd.system.connections) == 15     # 12 measurements and flows, 3 commands
    kinds = {c.name: c.kind for c in plant.connectors}
    assert kinds["z"] == "output" and kinds["thrust"] == "input" and kinds["seed"] == "parameter"
    assert {unit.name for unit in ssd.units} >= {"m", "rad", "N"}


def test_scenario_to_ssp_to_run_round_trip(fmu_dir, tmp_path):
    scenario = load_scenario(SCENARIOS / "regular_wave.toml").with_overrides(
        experiment={"stop": 20.0})
    direct = run_scenario(scenario, tmp_path / "direct", fmu_dir, plot=False)
    path = export_ssp(scenario, tmp_path / "system.ssp", fmu_dir)
    via_ssp = run_scenario(path, tmp_path / "ssp", fmu_dir, plot=False)
    assert via_ssp.ok and max_difference(results(direct), results(via_ssp)) == 0.0
    # and from the command line
    assert main(["run", str(path), "--out", str(tmp_path / "cli"), "--quiet"]) == 0
    assert max_difference(results(direct), read_csv(tmp_path / "cli" / "results.csv")[0]) == 0.0


def test_libcosim_runs_the_ssp_directly(fmu_dir, tmp_path):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    scenario = load_scenario(SCENARIOS / "regular_wave.toml").with_overrides(
        experiment={"stop": 10.0, "algorithm": "jacobi"})
    path = export_ssp(scenario, tmp_path / "system.ssp", fmu_dir)
    execution = CosimExecution.from_ssp_file(str(path), step_size=10_000_000)
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    plant = read_model_description(fmu_dir / "UnderwaterVehicle.fmu")
    z = next(v.valueReference for v in plant.modelVariables if v.name == "z")
    depths = []
    for _ in range(1000):
        assert execution.step()
        depths.append(observer.last_real_values(index["plant"], [z])[0])
    ours = results(run_scenario(scenario, tmp_path / "fmpy", fmu_dir, plot=False))
    assert np.max(np.abs(np.array(depths) - ours["plant.z"][1:])) < 1e-9
    assert np.ptp(depths) > 0.5     # the regular wave's parameters were applied


def test_a_broken_ssp_is_reported(tmp_path):
    path = tmp_path / "broken.ssp"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("SystemStructure.ssd", "<nonsense/>")
    with pytest.raises(ScenarioError, match="not a valid SSP 1.0 archive"):
        load_system(path)
