"""Sea-state sweeps on dask.distributed: parallel equals serial, failures, resume, scheduler."""

import json
import pathlib

import pytest

distributed = pytest.importorskip("dask.distributed")

from uvwaves_orchestrator.cli import main  # noqa: E402
from uvwaves_orchestrator.cosim.scenario import ScenarioError  # noqa: E402
from uvwaves_orchestrator.studies.sweep import load_sweep, read_runs, run_one, run_sweep  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def fmu_dir(fmus):
    return next(iter(fmus.values())).parent


def sweep_file(tmp_path, vary, stop=8.0, name="small.toml", scenario="natural_seaway.toml"):
    lines = [f'scenario = "{ROOT / "scenarios" / scenario}"',
             "[experiment]", f"stop = {stop}", "[vary]"]
    lines += [f'"{key}" = {json.dumps(values)}' for key, values in vary.items()]
    lines += ["[metrics]", "settling_time = 4.0"]
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


SMALL = {"plant.wind_speed": [6.0, 12.0], "plant.seed": [0, 1],
         "controller.fmu": ["DepthHeadingPD.fmu", "DepthHeadingFeedforward.fmu"]}


def by_run(rows):
    return {str(row["run"]): row for row in rows}


def serial_rows(sweep, fmu_dir):
    from uvwaves_orchestrator.studies.sweep import _fmu_blobs

    blobs, _ = _fmu_blobs(sweep, fmu_dir)
    return [run_one(identifier, values, sweep.scenario.to_dict(), sweep.scenario.base_directory,
                    blobs, sweep.settling_time) for identifier, values in sweep.runs()]


def test_two_workers_give_the_serial_metrics(tmp_path, fmu_dir):
    sweep = load_sweep(sweep_file(tmp_path, SMALL))
    summary = run_sweep(sweep, tmp_path / "out", workers=2, fmu_directory=fmu_dir)
    assert summary == {**summary, "runs": 8, "ran": 8, "failed": 0, "skipped": 0}
    parallel = by_run(read_runs(tmp_path / "out" / "runs.csv"))
    serial = by_run(serial_rows(sweep, fmu_dir))
    assert set(parallel) == set(serial)
    for identifier, row in serial.items():
        for metric in ("rms_depth_error", "max_depth_error", "max_pitch", "rms_heading_error",
                       "min_depth"):
            assert parallel[identifier][metric] == row[metric], metric   # bit for bit
        assert parallel[identifier]["status"] == "ok"


def test_a_failing_run_is_a_row_and_the_rest_complete(tmp_path, fmu_dir):
    """Three set-points: 10 m (the hull never reaches the surface), 0.1 m (it
    rides through the surface for part of the time and the run goes on), 30 m
    in 14 m of water (the hull hits the sea bottom: Discard, a row with the
    plant's message)."""
    vary = {"controller.depth_setpoint": [10.0, 0.1, 30.0], "plant.water_depth": [14.0]}
    sweep = load_sweep(sweep_file(tmp_path, vary, stop=30.0))
    summary = run_sweep(sweep, tmp_path / "out", workers=2, fmu_directory=fmu_dir)
    assert summary["ran"] == 3 and summary["failed"] == 1
    rows = {row["controller.depth_setpoint"]: row for row in read_runs(tmp_path / "out" / "runs.csv")}
    assert rows[10.0]["status"] == "ok" and rows[10.0]["time_broached"] == 0.0
    assert rows[0.1]["status"] == "ok" and 0.05 < rows[0.1]["time_broached"] < 1.0
    assert rows[30.0]["status"] == "discard" and "sea bottom" in rows[30.0]["message"]
    assert rows[30.0]["min_depth"] > 10.0


def test_resume_runs_only_the_missing_runs(tmp_path, fmu_dir):
    partial = load_sweep(sweep_file(tmp_path, {"plant.seed": [0, 1]}))
    run_sweep(partial, tmp_path / "out", workers=1, fmu_directory=fmu_dir)
    full = load_sweep(sweep_file(tmp_path, {"plant.seed": [0, 1, 2]}, name="full.toml"))
    summary = run_sweep(full, tmp_path / "out", workers=1, resume=True, fmu_directory=fmu_dir)
    assert summary["skipped"] == 2 and summary["ran"] == 1
    rows = read_runs(tmp_path / "out" / "runs.csv")
    assert sorted(row["plant.seed"] for row in rows) == [0, 1, 2]
    assert len({row["run"] for row in rows}) == 3


def test_connects_to_a_running_scheduler(tmp_path, fmu_dir, capsys):
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:
        path = sweep_file(tmp_path, {"plant.seed": [0, 1]})
        assert main(["sweep", str(path), "--scheduler", cluster.scheduler_address,
                     "--out", str(tmp_path / "out"), "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    assert "2 runs (0 already done, 2 run, 0 not ok)" in capsys.readouterr().out
    rows = read_runs(tmp_path / "out" / "runs.csv")
    assert [row["status"] for row in rows] == ["ok", "ok"]


def test_operability_plot(tmp_path, fmu_dir, capsys):
    path = sweep_file(tmp_path, SMALL)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "2",
                 "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    runs = tmp_path / "out" / "runs.csv"
    assert main(["operability", str(runs), "--json"]) == 0
    table = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(table) == {"DepthHeadingPD", "DepthHeadingFeedforward"}
    assert set(table["DepthHeadingPD"]) == {"6.0", "12.0"}
    assert all(entry["runs"] == 2 for entry in table["DepthHeadingPD"].values())
    png = (tmp_path / "out" / "operability.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 20_000


def sweep_and_plot(tmp_path, fmu_dir, capsys, vary, scenario="natural_seaway.toml"):
    """A small sweep on two workers, then ``uvwaves operability`` on it: its
    printed table and the runs' rows."""
    path = sweep_file(tmp_path, vary, scenario=scenario)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "2",
                 "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["operability", str(tmp_path / "out" / "runs.csv")]) == 0
    return capsys.readouterr().out, read_runs(tmp_path / "out" / "runs.csv")


def test_operability_against_the_current(tmp_path, fmu_dir, capsys):
    """A sweep over the current's speed is plotted against it (the wind speed,
    given once, is not what varies)."""
    text, rows = sweep_and_plot(tmp_path, fmu_dir, capsys, {
        "plant.current_speed": [0.0, 0.75], "plant.wind_speed": [10.0],
        "plant.current_direction": [1.745]})
    assert "Uc [m/s]" in text and "0.75" in text, text
    assert sorted(row["plant.current_speed"] for row in rows) == [0.0, 0.75]
    assert all(row["status"] == "ok" for row in rows)


def test_operability_against_the_depth_sensor_noise(tmp_path, fmu_dir, capsys):
    """A sweep of the sensors scenario over the depth noise is plotted against it."""
    text, rows = sweep_and_plot(tmp_path, fmu_dir, capsys, {
        "sensors.depth_noise": [0.0, 0.05], "sensors.seed": [0, 1]}, "natural_seaway_sensors.toml")
    assert "sigma_z [m]" in text and "0.05" in text, text
    assert all(row["status"] == "ok" for row in rows)
    # each noise level and seed gives its own run
    assert len({row["rms_depth_error"] for row in rows}) == 4


def test_run_ids_stay_text(tmp_path):
    """A run id of hex digits that reads as a number ("27e4...") stays text."""
    path = tmp_path / "runs.csv"
    path.write_text("run,plant.seed,status,message\n27e400000001,1,ok,\n")
    assert read_runs(path) == [{"run": "27e400000001", "plant.seed": 1, "status": "ok",
                                "message": ""}]


def test_the_sensors_sweep_loads(fmu_dir):
    sweep = load_sweep(ROOT / "sweeps" / "sensors.toml")
    assert len(list(sweep.runs())) == 5 * 4 * 2
    sweep.check(fmu_dir)


def test_parquet_holds_the_same_rows(tmp_path, fmu_dir, capsys):
    pytest.importorskip("pyarrow")
    path = sweep_file(tmp_path, {"plant.seed": [0, 1], "plant.wind_speed": [8.0]})
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1",
                 "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    from_csv = by_run(read_runs(tmp_path / "out" / "runs.csv"))
    from_parquet = by_run(read_runs(tmp_path / "out" / "runs.parquet"))
    assert from_csv == from_parquet
    capsys.readouterr()
    assert main(["operability", str(tmp_path / "out" / "runs.parquet"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["controller"]["8.0"]["runs"] == 2


@pytest.mark.parametrize("text,key", [
    ('scenario = "x.toml"\n', "file"),
    ('[vary]\n"plant.seed" = [1]\n', "scenario"),
    ('scenario = "SCENARIO"\n[vary]\n"boat.seed" = [1]\n', "vary.boat.seed"),
    ('scenario = "SCENARIO"\n[vary]\n"plant.seed" = []\n', "vary.plant.seed"),
    ('scenario = "SCENARIO"\n[vary]\n"plant.seed" = {start = 3, stop = 1, step = 1}\n',
     "vary.plant.seed"),
    ('scenario = "SCENARIO"\n[vary]\n"plant.seed" = [1]\n[extra]\n', "extra"),
    ('scenario = "SCENARIO"\n[vary]\n"plant.wind_speed" = ["fast"]\n',
     "instances.plant.parameters.wind_speed"),
])
def test_bad_sweep_files(tmp_path, fmu_dir, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text.replace("SCENARIO", str(ROOT / "scenarios" / "natural_seaway.toml")))
    with pytest.raises(ScenarioError) as error:
        load_sweep(path).check(fmu_dir)
    assert error.value.key == key or key == "file"


def test_shipped_sweep_loads():
    sweep = load_sweep(ROOT / "sweeps" / "operability.toml")
    runs = list(sweep.runs())
    assert len(runs) == 7 * 8 * 3
    assert sweep.values["plant.wind_speed"] == [5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0]


def test_the_current_sweep_loads(fmu_dir):
    sweep = load_sweep(ROOT / "sweeps" / "current.toml")
    assert len(list(sweep.runs())) == 5 * 4 * 2
    assert sweep.values["plant.current_speed"] == [0.0, 0.25, 0.5, 0.75, 1.0]
    sweep.check(fmu_dir)   # every run binds to the built FMUs
