"""The uvwaves command line, end to end in a temporary folder."""

import json
import subprocess
import sys

import numpy as np
import pytest

from orchestrator.cli import main
from orchestrator.results import read_csv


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
    from orchestrator.results import write_csv
    values = np.random.default_rng(0).normal(size=50)
    write_csv(tmp_path / "a.csv", {"time": (np.arange(50.0), "s"), "z": (values, "m")})
    columns, units = read_csv(tmp_path / "a.csv")
    assert np.array_equal(columns["z"], values) and units == {"time": "s", "z": "m"}


@pytest.mark.parametrize("args,message", [
    (["simulate", "rough_sea"], "invalid choice"),
    (["simulate", "calm_water", "--step", "-0.01"], "must be a finite number > 0"),
    (["simulate", "calm_water", "--seed", "-3"], "must be a whole number >= 0"),
])
def test_bad_arguments_give_one_clear_error(args, message):
    process = subprocess.run([sys.executable, "-m", "orchestrator.cli", *args],
                             capture_output=True, text=True)
    assert process.returncode == 2
    assert message in process.stderr
    assert "Traceback" not in process.stderr


def test_verify_prints_every_figure_within_its_requirement(capsys):
    assert main(["verify", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    drifts = [value for name, value in figures.items() if "drift" in name]
    assert len(drifts) == 8 and max(drifts) < 1e-9
    assert figures["neutral body vs fluid particle after 40 s [m]"] < 1e-6
    assert figures["cylinder (paper case): first-harmonic relative difference"] < 1e-6
    low, high = json.loads(figures["natural_seaway: depth range for t >= 15 s [m]"])
    assert 9.0 < low < 10.0 < high < 11.0
