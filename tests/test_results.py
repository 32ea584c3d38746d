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


def test_the_recorder_writes_what_the_csv_module_writes_and_keeps_each_flushed_row(tmp_path):
    """Every row, flushed every 3 rows, is the text ``csv.writer`` gives
    the rows' reprs (numpy and Python floats, -0, NaN, infinities, the
    extremes), and reads back to the same floats; the file holds every
    flushed row while the recorder is still open."""
    import csv
    import io
    values = [[0.1, -0.0, np.float64(1e-310)], [float("nan"), np.inf, -np.inf],
              [1.7976931348623157e308, np.float32(0.5), 2.0 ** -1074],
              [123456789012345678.0, -1.5, 0.0]] * 2
    path = tmp_path / "results.csv"
    recorder = CsvRecorder(path, ["a", "b", "c"], ["m", "m", "m"], flush_every=3)
    with recorder:
        for k, row in enumerate(values):
            recorder(0.01 * k, row)
            if k == 4:   # one flush of 3 rows so far
                assert path.read_text().count("\n") == 1 + 3
    expected = io.StringIO(newline="")
    writer = csv.writer(expected)
    writer.writerow(["time [s]", "a [m]", "b [m]", "c [m]"])
    for k, row in enumerate(values):
        writer.writerow([repr(float(0.01 * k))] + [repr(float(value)) for value in row])
    assert path.read_bytes() == expected.getvalue().encode()
    columns, _ = read_csv(path)
    np.testing.assert_array_equal(columns["b"], [float(row[1]) for row in values])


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
