"""Result files of long runs: thinned reading, decimated recording, flat memory."""

import pathlib

import numpy as np
import pytest

from uvwaves_orchestrator.cosim.results import CsvRecorder, read_columns, read_csv, read_header
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario

SCENARIOS = pathlib.Path(__file__).resolve().parents[1] / "scenarios"


def write_table(path, rows):
    with CsvRecorder(path, ["plant.z", "plant.theta"], ["m", "rad"]) as recorder:
        for k in range(rows):
            recorder(0.01 * k, [10.0 + np.sin(0.01 * k), 1e-3 * k])


@pytest.mark.parametrize("rows,max_rows", [(1, 5), (10, 20), (12345, 1000), (50_001, 333)])
def test_read_columns_thins_every_nth_row_and_keeps_the_last(tmp_path, rows, max_rows):
    path = tmp_path / "results.csv"
    write_table(path, rows)
    full, units = read_csv(path)
    thin, thin_units = read_columns(path, ["time", "plant.theta"], max_rows=max_rows, chunk=777)
    stride = max(1, -(-rows // max_rows))
    expected = sorted(set(range(0, rows, stride)) | {rows - 1})
    assert np.array_equal(thin["time"], full["time"][expected])
    assert np.array_equal(thin["plant.theta"], full["plant.theta"][expected])
    assert len(thin["time"]) <= max_rows + 1
    assert thin_units == {"time": "s", "plant.theta": "rad"} and units["plant.z"] == "m"


def test_read_columns_names_a_missing_column(tmp_path):
    path = tmp_path / "results.csv"
    write_table(path, 3)
    assert read_header(path)[0] == ["time", "plant.z", "plant.theta"]
    with pytest.raises(ValueError, match="no column 'plant.psi'"):
        read_columns(path, ["plant.psi"])


def test_decimated_recording_keeps_every_nth_point(fmus, tmp_path):
    fmu_dir = fmus["UnderwaterVehicle"].parent
    scenario = load_scenario(SCENARIOS / "natural_seaway.toml").with_overrides(
        experiment={"stop": 5.0})
    full = run_scenario(scenario, tmp_path / "full", fmu_dir, plot=False).results()[0]
    scenario.record_every = 7
    thin = run_scenario(scenario, tmp_path / "thin", fmu_dir, plot=False).results()[0]
    # every 7th step, and the last one
    expected = sorted(set(range(0, 501, 7)) | {500})
    assert np.array_equal(thin["time"], full["time"][expected])
    assert np.array_equal(thin["plant.z"], full["plant.z"][expected])
