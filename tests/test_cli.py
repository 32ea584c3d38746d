"""The uvwaves command line, end to end in a temporary folder."""

import json
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from uvwaves_orchestrator.cli import main
from uvwaves_orchestrator.cosim.results import read_csv


ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def fmu_dir(fmus):
    return str(next(iter(fmus.values())).parent)


def is_png(path, minimum=20_000):
    data = pathlib.Path(path).read_bytes()
    return data.startswith(b"\x89PNG") and len(data) > minimum


def test_run_plot_end_to_end(tmp_path, fmu_dir, capsys):
    out = tmp_path / "run"
    assert main(["run", str(ROOT / "scenarios" / "natural_seaway.toml"), "--out", str(out),
                 "--fmu-dir", fmu_dir, "--quiet"]) == 0
    assert "natural_seaway: 60.0 s simulated" in capsys.readouterr().out
    columns, units = read_csv(out / "results.csv")
    assert units["plant.z"] == "m" and units["controller.fin_pitch_moment"] == "N.m"
    assert columns["time"][-1] == 60.0
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "ok" and record["seeds"] == {"plant.seed": 0}
    assert set(record["fmus"]) == {"plant", "controller"}
    assert all(len(fmu["guid"]) == 36 for fmu in record["fmus"].values())
    assert record["versions"]["fmpy"] and record["wall_time_s"] > 0
    assert record["scenario"]["experiment"]["step"] == 0.01
    assert is_png(out / "plot.png")
    (out / "plot.png").unlink()
    assert main(["plot", str(out / "results.csv"), "--out", str(tmp_path / "again.png")]) == 0
    assert is_png(tmp_path / "again.png")
    bare = tmp_path / "bare"
    assert main(["run", str(ROOT / "scenarios" / "natural_seaway.toml"), "--out", str(bare),
                 "--fmu-dir", fmu_dir, "--quiet", "--no-plot"]) == 0
    assert not (bare / "plot.png").exists()
    assert (bare / "results.csv").read_bytes() == (out / "results.csv").read_bytes()


def test_failed_run_exits_nonzero_with_one_line(tmp_path, fmu_dir):
    scenario = (ROOT / "scenarios" / "regular_wave.toml").read_text().replace(
        "depth_setpoint = 10.0", "depth_setpoint = 30.0").replace(
        "z0 = 12.0", "water_depth = 14.0\nz0 = 12.0")
    path = tmp_path / "grounding.toml"
    path.write_text(scenario)
    process = subprocess.run([sys.executable, "-m", "uvwaves_orchestrator.cli", "run", str(path), "--out",
                              str(tmp_path / "out"), "--fmu-dir", fmu_dir, "--quiet"],
                             capture_output=True, text=True)
    assert process.returncode == 1
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and "discard" in lines[0] and "sea bottom" in lines[0]
    record = json.loads((tmp_path / "out" / "run.json").read_text())
    assert record["status"] == "discard"
    columns, _ = read_csv(tmp_path / "out" / "results.csv")
    assert 1.0 < columns["time"][-1] < 60.0
    assert is_png(tmp_path / "out" / "plot.png")


def test_figures(tmp_path, fmu_dir):
    assert main(["figures", "--out", str(tmp_path), "--fmu-dir", fmu_dir, "--quiet"]) == 0
    for number in (3, 4, 5, 7, 8):
        assert is_png(tmp_path / f"figure{number}.png"), number
    assert is_png(tmp_path / "near_surface.png")


def test_compare_controllers_json(tmp_path, fmu_dir, capsys):
    assert main(["compare-controllers", "--json", "--out", str(tmp_path), "--fmu-dir", fmu_dir,
                 "--quiet"]) == 0
    results = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(results) == {"regular_wave", "natural_seaway", "remus100_natural_seaway",
                            "near_surface", "near_surface_strip", "natural_seaway_current",
                            "natural_seaway_sensors", "natural_seaway_actuators",
                            "natural_seaway_ideal_servos"}
    assert all(result["status"] == "ok" for values in results.values()
               for result in values.values())
    table = {case: {law: result["rms"] for law, result in values.items()}
             for case, values in results.items()}
    for case, seaway in table.items():
        laws = {"DepthHeadingPD", "DepthHeadingFeedforward", "DepthHeadingLQR"}
        actuated = case in ("natural_seaway_actuators", "natural_seaway_ideal_servos")
        designed = {"DepthHeadingPDRetuned", "DepthHeadingLQRActuated"}
        assert set(seaway) == laws | (designed if actuated else set())
        if not actuated:
            assert seaway["DepthHeadingLQR"] < seaway["DepthHeadingPD"]
            assert results[case]["DepthHeadingPD"]["peak_fin_rate"] is None
    # the targets: at most half the PD error in the regular wave, lower in the natural sea
    assert table["regular_wave"]["DepthHeadingFeedforward"] <= 0.5 * table["regular_wave"]["DepthHeadingPD"]
    assert table["natural_seaway"]["DepthHeadingFeedforward"] < table["natural_seaway"]["DepthHeadingPD"]
    remus = table["remus100_natural_seaway"]
    assert remus["DepthHeadingFeedforward"] < 0.2 * remus["DepthHeadingPD"]   # 0.011 vs 0.160 m
    assert 0.2 < table["regular_wave"]["DepthHeadingPD"] < 0.6   # metres; 0.364 measured
    # through the sensors every law keeps its rank and loses a little (0.214, 0.020, 0.055 m)
    for law, clean in table["natural_seaway"].items():
        assert clean < table["natural_seaway_sensors"][law] < clean + 0.02, law
    # through real actuators the paper's gains lose the depth (2.40 m); the controllers
    # designed for the actuators hold it (0.203 m, 0.287 m)
    actuated = table["natural_seaway_actuators"]
    for law in ("DepthHeadingPDRetuned", "DepthHeadingLQRActuated"):
        assert actuated[law] <= min(0.30, 0.5 * actuated["DepthHeadingPD"]), law
        assert results["natural_seaway_actuators"][law]["lost_at"] is None, law
    assert results["natural_seaway_actuators"]["DepthHeadingPD"]["peak_fin_rate"] == (
        pytest.approx(math.radians(30.0), rel=1e-6))


def test_compare_controllers_refuses_a_case_it_does_not_have(capsys):
    with pytest.raises(SystemExit) as refused:
        main(["compare-controllers", "--case", "natural_seaway", "--case", "high_seas"])
    assert refused.value.code == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert "argument --case: 'high_seas' is not allowed: must be one of regular_wave, " \
           "natural_seaway," in message


def test_simulate_writes_results_record_and_plot(tmp_path):
    out = tmp_path / "run"
    assert main(["simulate", "regular_wave", "--duration", "20", "--out", str(out), "--quiet"]) == 0
    columns, units = read_csv(out / "results.csv")
    assert units["z"] == "m" and units["theta"] == "rad" and units["time"] == "s"
    assert columns["time"][-1] == pytest.approx(20.0)
    assert columns["z"][0] == 12.0
    assert np.all(np.isfinite(columns["psi"]))
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "ok" and record["case"] == "regular_wave"
    assert record["versions"]["numpy"] == np.__version__
    png = (out / "plot.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 20_000


def test_results_csv_round_trips_exactly(tmp_path):
    from uvwaves_orchestrator.cosim.results import write_csv
    values = np.random.default_rng(0).normal(size=50)
    write_csv(tmp_path / "a.csv", {"time": (np.arange(50.0), "s"), "z": (values, "m")})
    columns, units = read_csv(tmp_path / "a.csv")
    assert np.array_equal(columns["z"], values) and units == {"time": "s", "z": "m"}


@pytest.mark.parametrize("args,message", [
    (["simulate", "rough_sea"], "invalid choice"),
    (["simulate", "calm_water", "--step", "-0.01"], "must be a finite number > 0"),
    (["simulate", "calm_water", "--seed", "-3"], "must be a whole number >= 0"),
    (["run", "natural_seaway", "--real-time", "0"], "must be a finite number > 0"),
    (["run", "natural_seaway", "--real-time", "10", "--engine", "libcosim"],
     "pacing is the fmpy master's"),
])
def test_bad_arguments_give_one_clear_error(args, message):
    process = subprocess.run([sys.executable, "-m", "uvwaves_orchestrator.cli", *args],
                             capture_output=True, text=True)
    assert process.returncode == 2
    assert message in process.stderr
    assert "Traceback" not in process.stderr


def test_bench_json_prints_every_figure(monkeypatch, capsys, fmus):
    """The benchmark runs end to end (one short repeat); the figures are not judged here."""
    from uvwaves_orchestrator.studies import bench

    full = bench.run_benchmark
    monkeypatch.setenv("UVWAVES_FMU_DIR", str(next(iter(fmus.values())).parent))
    monkeypatch.setattr(bench, "run_benchmark",
                        lambda repeats, progress, omsimulator=None: full(
                            1, duration=2.0, progress=progress, long_run=120.0, sweep_runs=1,
                            omsimulator=omsimulator))
    assert main(["bench", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert set(figures) - set(bench.HOST_FIGURES) == set(bench.FIGURES)
    assert all(math.isfinite(value) for value in figures.values())
    # a paced run may end a little before or after its last deadline, with no step late; the
    # master's share is 1 - (sampled doStep time)/(loop time), a difference of two measurements
    # that in this 2-s run on a loaded machine can come out just below 0 (seen here under load)
    signed, counts = {"paced_10x_error_ms", "master_share"}, {"paced_10x_late_steps",
                                                             "paced_10x_worst_late_ms"}
    assert figures["master_share"] < 1.0
    assert all(figures[name] >= 0 for name in counts)
    assert [name for name, value in figures.items()
            if name not in signed | counts and not value > 0] == []


def test_linearize_json(capsys):
    assert main(["linearize", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["trim"]["u"] == pytest.approx(2.3403, abs=1e-4)
    unstable = [mode["mode"] for mode in summary["modes"] if mode["stability"] == "unstable"]
    assert "pitch-heave divergence" in unstable and "yaw-sway divergence" in unstable


def test_linearize_shows_the_fins_and_the_servos(capsys):
    """With the fins as angles the pitch divergence turns to a growing
    oscillation; behind the actuators the servos add two modes at -1/T."""
    assert main(["linearize", "--fins", "actuators", "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)["modes"]
    names = [mode["mode"] for mode in modes]
    assert names.count("fin servo") == 2 and "pitch-heave oscillation" in names
    assert "pitch-heave divergence" not in names
    servo = [mode["eigenvalue"] for mode in modes if mode["mode"] == "fin servo"]
    assert np.allclose(servo, [[-10.0, 0.0]] * 2)


@pytest.mark.parametrize("base", ["natural_seaway", "remus100_natural_seaway",
                                  "natural_seaway_actuators"])
def test_design_lqr_writes_the_shipped_scenario(tmp_path, base, capsys):
    """The shipped *_lqr.toml scenarios are what `uvwaves design-lqr` writes (gains
    to 1e-9: the same design on this machine)."""
    pytest.importorskip("control", reason="design-lqr needs python-control")
    import tomllib
    out = tmp_path / f"{base}_lqr.toml"
    assert main(["design-lqr", str(ROOT / "scenarios" / f"{base}.toml"), "--out", str(out)]) == 0
    written, shipped = (tomllib.loads(path.read_text())["instances"]["controller"]
                        for path in (out, ROOT / "scenarios" / f"{base}_lqr.toml"))
    assert written["fmu"] == shipped["fmu"] == "DepthHeadingLQR.fmu"
    assert written["parameters"].keys() == shipped["parameters"].keys()
    for name, value in shipped["parameters"].items():
        assert written["parameters"][name] == pytest.approx(value, rel=1e-9, abs=1e-9), name


def test_a_bad_uvwaves_cpu_ends_in_one_line(tmp_path):
    """UVWAVES_CPU is read when numba first loads (a fresh process): a value
    that is no level is the user's error, one line and status 2, and the
    kernel cache is left alone."""
    run = subprocess.run([sys.executable, "-m", "uvwaves_orchestrator.cli", "simulate", "calm_water",
                          "--duration", "0.1", "--quiet", "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=300,
                         env={**os.environ, "UVWAVES_CPU": "x86-64-v9",
                              "UVWAVES_CACHE_DIR": str(tmp_path / "cache")})
    assert run.returncode == 2, run.stderr[-2000:]
    assert run.stderr.strip().splitlines() == [
        "uvwaves: UVWAVES_CPU = 'x86-64-v9' is not allowed: must be one of x86-64-v2, x86-64-v3, "
        "x86-64-v4 (or unset: the best level this CPU runs)"]


def test_shipped_files_by_name(tmp_path, monkeypatch, capsys):
    """A shipped scenario, sweep or vehicle by its name where no file has it;
    a path, or a name no shipped file has, as it is; `uvwaves scenarios` lists them."""
    from uvwaves_orchestrator.cli import build_parser
    from uvwaves_orchestrator.project import SCENARIOS, SWEEPS, VEHICLES
    monkeypatch.chdir(tmp_path)
    parse = build_parser().parse_args
    assert parse(["run", "natural_seaway"]).scenario == str(SCENARIOS / "natural_seaway.toml")
    assert parse(["sweep", "operability"]).sweep == str(SWEEPS / "operability.toml")
    assert parse(["build", "--vehicle", "remus100"]).vehicle == str(VEHICLES / "remus100.toml")
    assert parse(["run", "no_such_scenario"]).scenario == "no_such_scenario"
    (tmp_path / "natural_seaway").write_text("")   # a file of that name is the user's
    assert parse(["run", "natural_seaway"]).scenario == "natural_seaway"
    assert main(["scenarios"]) == 0
    listing = capsys.readouterr().out
    assert "natural_seaway_actuators_lqr" in listing and "remus100.hull" not in listing
