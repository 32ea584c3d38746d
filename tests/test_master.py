"""The fmpy master: convergence to the monolithic model, algorithms, failures, clean-up."""

import json
import pathlib

import numpy as np
import pytest

import uvwaves
from uvwaves_orchestrator.cosim import master
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario, parse_scenario
from fmu_instance import GROUNDING

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
NATURAL = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)


@pytest.fixture(scope="module")
def fmu_dir(fmus):
    return next(iter(fmus.values())).parent


def run(fmu_dir, tmp_path, name="natural_seaway", experiment=None, parameters=None, fmus=None,
        progress=None, tag="run", step_loop="auto"):
    scenario = load_scenario(SCENARIOS / f"{name}.toml")
    scenario = scenario.with_overrides(experiment=experiment, parameters=parameters, fmus=fmus)
    outcome = run_scenario(scenario, tmp_path / tag, fmu_dir, progress, plot=False,
                           step_loop=step_loop)
    columns, _ = outcome.results()
    return outcome, columns


def test_master_reproduces_sampled_monolithic_run_exactly(fmu_dir, tmp_path):
    outcome, columns = run(fmu_dir, tmp_path, experiment={"stop": 20.0, "step": 0.02})
    assert outcome.ok
    sampled = uvwaves.simulate(seaway=NATURAL, duration=20.0, step=0.01, control_period=0.02,
                               record_every=2)
    np.testing.assert_allclose(columns["time"], sampled.time, rtol=0, atol=1e-12)
    assert np.max(np.abs(columns["plant.z"] - sampled.z)) < 1e-12


def test_master_converges_to_continuous_control_and_algorithms_agree(fmu_dir, tmp_path):
    reference = uvwaves.simulate(seaway=NATURAL, duration=30.0, step=0.01)
    gauss_seidel, jacobi, between = {}, {}, {}
    for step in (0.04, 0.02, 0.01):
        stride = round(step / 0.01)
        runs = {}
        for algorithm in ("gauss-seidel", "jacobi"):
            _, columns = run(fmu_dir, tmp_path, experiment={"stop": 30.0, "step": step,
                                                            "algorithm": algorithm},
                             tag=f"{algorithm}{step}")
            runs[algorithm] = columns["plant.z"]
        gauss_seidel[step] = np.max(np.abs(runs["gauss-seidel"] - reference.z[::stride]))
        jacobi[step] = np.max(np.abs(runs["jacobi"] - reference.z[::stride]))
        between[step] = np.max(np.abs(runs["gauss-seidel"] - runs["jacobi"]))
    # First order in h (the inputs are held over each step). Measured: Gauss-Seidel
    # 6.1e-4, 3.1e-4, 1.6e-4 m; Jacobi 2.7e-3, 1.0e-3, 5.0e-4 m (its extra step of
    # delay through the controller is pre-asymptotic at 0.04 s).
    for errors in (gauss_seidel, jacobi, between):
        assert errors[0.04] > errors[0.02] > errors[0.01] > 0
        assert errors[0.02] / errors[0.01] == pytest.approx(2.0, rel=0.25)
        assert 1.5 < errors[0.04] / errors[0.02] < 3.5
    assert gauss_seidel[0.04] / gauss_seidel[0.02] == pytest.approx(2.0, rel=0.25)
    assert gauss_seidel[0.01] < 1e-3 and jacobi[0.01] < 2e-3   # metres


def test_regular_wave_means(fmu_dir, tmp_path):
    """Figure 7: mean depth within 0.3 m of 10 m, mean heading within 0.5 deg of 10 deg."""
    outcome, columns = run(fmu_dir, tmp_path, "regular_wave")
    assert outcome.ok
    window = (columns["time"] >= 30.0) & (columns["time"] <= 60.0)
    assert abs(np.mean(columns["plant.z"][window]) - 10.0) < 0.3
    assert abs(np.degrees(np.mean(columns["plant.psi"][window])) - 10.0) < 0.5
    assert np.ptp(columns["plant.z"][window]) > 0.5       # the steady oscillation is there


def test_natural_seaway_runs_to_the_end(fmu_dir, tmp_path):
    outcome, columns = run(fmu_dir, tmp_path)
    assert outcome.ok and outcome.record["end_time_s"] == 60.0
    assert len(columns["time"]) == 6001 and columns["time"][-1] == 60.0
    assert outcome.record["steps"] == 6000 and outcome.record["seeds"] == {"plant.seed": 0}


def test_integer_step_counting(fmu_dir, tmp_path):
    _, columns = run(fmu_dir, tmp_path, experiment={"start": 0.1, "stop": 3.1, "step": 0.1})
    expected = [0.1 + k * 0.1 for k in range(31)]
    assert columns["time"].tolist() == expected   # t_k = t0 + k h, no accumulated drift


def test_failure_mid_run_keeps_partial_results(fmu_dir, tmp_path):
    """A set-point below the sea bottom: the hull hits it, the plant returns
    Discard, the run stops."""
    outcome, columns = run(fmu_dir, tmp_path, "regular_wave", parameters=GROUNDING)
    assert outcome.status == "discard"
    assert "plant returned discard" in outcome.message and "sea bottom" in outcome.message
    record = json.loads((outcome.out / "run.json").read_text())
    assert record["status"] == "discard" and "sea bottom" in record["message"]
    assert 1.0 < record["end_time_s"] < 60.0
    assert columns["time"][-1] == pytest.approx(record["end_time_s"], abs=1e-9)
    assert len(columns["time"]) == record["steps"] + 1
    assert np.all(np.isfinite(columns["plant.z"]))


def test_invalid_parameter_stops_before_the_first_step(fmu_dir, tmp_path):
    outcome, columns = run(fmu_dir, tmp_path, parameters={"plant.n_waves": 0})
    assert outcome.status == "error"
    assert "'n_waves' = 0" in outcome.message and "allowed" in outcome.message
    assert len(columns["time"]) == 0


@pytest.mark.parametrize("step_loop", ["python", "compiled"])
@pytest.mark.parametrize("ending", ["ok", "discard", "interrupt"])
def test_every_instance_is_freed(fmu_dir, tmp_path, monkeypatch, ending, step_loop):
    """On every ending, both loops: a Ctrl-C (here raised by the progress
    callback once 50 steps are done) ends the run at the last step done,
    recorded: the Python loop's after step 50, the compiled loop's at the end
    of the chunk it was in (its first: 100 steps)."""
    closed = []
    original = master.FMUInstance.close

    def close(self):
        closed.append(self.name)
        original(self)

    monkeypatch.setattr(master.FMUInstance, "close", close)
    parameters = GROUNDING if ending == "discard" else None

    def progress(done, total):
        if ending == "interrupt" and done >= 50:
            raise KeyboardInterrupt

    outcome, columns = run(fmu_dir, tmp_path, "regular_wave", experiment={"stop": 20.0},
                           parameters=parameters, progress=progress, step_loop=step_loop)
    assert outcome.status == {"ok": "ok", "discard": "discard", "interrupt": "interrupted"}[ending]
    assert outcome.record["step_loop"] == step_loop
    assert sorted(closed) == ["controller", "plant"]
    if ending == "interrupt":
        stopped = {"python": 0.5, "compiled": 1.0}[step_loop]
        assert outcome.record["end_time_s"] == pytest.approx(stopped)
        assert columns["time"][-1] == pytest.approx(stopped)


def test_one_get_and_one_set_per_fmu_and_step(fmu_dir, tmp_path, monkeypatch):
    counts = {"fmi2GetReal": 0, "fmi2SetReal": 0}
    original = master.FMUInstance._raw_real

    def counting(self, name, vrs):
        function, *rest = original(self, name, vrs)

        def counted(*args):
            counts[name] += 1
            return function(*args)
        return (counted, *rest)

    monkeypatch.setattr(master.FMUInstance, "_raw_real", counting)
    outcome, _ = run(fmu_dir, tmp_path, experiment={"stop": 2.0}, step_loop="python")
    assert outcome.ok
    steps = 200
    # per step: one get per FMU; one set per FMU with inputs; plus initialization
    assert 2 * steps <= counts["fmi2GetReal"] <= 2 * steps + 10
    assert 2 * steps <= counts["fmi2SetReal"] <= 2 * steps + 10


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_an_event_changes_the_law_between_steps(fmu_dir, tmp_path, algorithm):
    """[[events]]: the controller's depth set-point from 10 m to 8 m at t = 10
    s. The co-simulation is the monolithic run in two parts, the law changed
    at 10 s (within 1e-12 m); the recorded set-point changes at that point."""
    scenario = load_scenario(SCENARIOS / "natural_seaway.toml").to_dict()
    scenario["experiment"].update(stop=20.0, step=0.02, algorithm=algorithm)
    scenario["events"] = [{"time": 10.0, "instance": "controller",
                           "parameter": "depth_setpoint", "value": 8.0}]
    scenario["record"]["variables"] += ["controller.depth_setpoint"]
    outcome = run_scenario(parse_scenario(scenario, "events.toml", SCENARIOS), tmp_path / "run",
                           fmu_dir, plot=False)
    assert outcome.ok, outcome.message
    columns, _ = outcome.results()
    first = uvwaves.simulate(seaway=NATURAL, duration=10.0, step=0.01, control_period=0.02,
                             record_every=2)
    second = uvwaves.simulate(seaway=NATURAL, controller=uvwaves.DepthHeadingPD(depth_setpoint=8.0),
                              duration=10.0, step=0.01, control_period=0.02, record_every=2,
                              state0=first.state[-1], start_time=10.0)
    expected = np.concatenate((first.z, second.z[1:]))
    if algorithm == "gauss-seidel":
        assert np.max(np.abs(columns["plant.z"] - expected)) < 1e-12
    setpoint = columns["controller.depth_setpoint"]
    # recorded at a point before the event there is applied (after it: from 10.02 s on)
    np.testing.assert_array_equal(setpoint, np.where(columns["time"] <= 10.0 + 1e-9, 10.0, 8.0))
    assert abs(columns["plant.z"][-1] - 8.0) < abs(columns["plant.z"][-1] - 10.0)


#: every shipped scenario, and the cases they leave out: Jacobi, FMI 3.0, a Discard
LOOP_CASES = {**{path.stem: (path.stem, {}) for path in sorted(SCENARIOS.glob("*.toml"))},
              "jacobi": ("natural_seaway", {"experiment": {"algorithm": "jacobi"}}),
              "fmi3": ("natural_seaway", {"fmi3": True}),
              "discard": ("regular_wave", {"parameters": GROUNDING})}


@pytest.mark.parametrize("case", LOOP_CASES)
def test_the_compiled_loop_is_the_python_loop_bit_for_bit(fmu_dir, fmus3, tmp_path, case):
    """The same results.csv, byte for byte, the same status, message, steps and
    end time from the compiled loop as from the Python loop, for every
    shipped scenario (its first 20 s; the surfacing mission, whose events
    come later, whole), with Jacobi, with the FMI 3.0 FMUs and through a
    Discard; and the compiled loop is the one ``auto`` takes here."""
    name, overrides = LOOP_CASES[case]
    scenario, fmus = load_scenario(SCENARIOS / f"{name}.toml"), None
    if overrides.get("fmi3"):
        fmus = {instance: str(fmus3[pathlib.Path(spec.fmu).stem])
                for instance, spec in scenario.instances.items()}
    # 20 s of each (for the suite's time), the whole of one with events
    experiment = {**({} if scenario.events else {"stop": min(scenario.stop, 20.0)}),
                  **overrides.get("experiment", {})}
    outcomes = {}
    for step_loop in ("python", "auto"):
        outcomes[step_loop] = run(fmu_dir, tmp_path, name, experiment,
                                  overrides.get("parameters"), fmus, tag=step_loop,
                                  step_loop=step_loop)[0]
    python, compiled = outcomes["python"], outcomes["auto"]
    assert (python.record["step_loop"], compiled.record["step_loop"]) == ("python", "compiled")
    for key in ("status", "message", "steps", "end_time_s"):
        assert python.record[key] == compiled.record[key], key
    assert (python.out / "results.csv").read_bytes() == (compiled.out / "results.csv").read_bytes()
    assert python.status == ("discard" if case == "discard" else "ok")


@pytest.mark.parametrize("step_loop", ["python", "compiled"])
def test_a_paced_run_keeps_to_the_wall_clock_and_its_results(fmu_dir, tmp_path, step_loop):
    """Paced at 10x (``real_time``, a scenario key and ``uvwaves run
    --real-time``), 3 s of the natural seaway take at least 0.3 s of wall
    time from the first step (absolute deadlines: never less) and give the
    unpaced run's results.csv byte for byte; run.json gives the factor asked
    for and achieved, the late steps and the worst lateness, and a master's
    share of the stepping time without the sleeps. (How close to
    0.3 s it ends is the bench's ``paced_10x_error_ms``: a timing, not a
    test.)"""
    paced = run(fmu_dir, tmp_path, experiment={"stop": 3.0, "real_time": 10.0},
                step_loop=step_loop, tag="paced")[0]
    unpaced = run(fmu_dir, tmp_path, experiment={"stop": 3.0}, step_loop=step_loop,
                  tag="unpaced")[0]
    assert paced.ok and unpaced.ok
    assert (paced.out / "results.csv").read_bytes() == (unpaced.out / "results.csv").read_bytes()
    pacing = paced.record["real_time"]
    assert pacing["asked"] == 10.0 and paced.record["step_loop"] == step_loop
    assert paced.record["stepping_wall_time_s"] >= 0.3
    assert pacing["achieved"] == pytest.approx(3.0 / paced.record["stepping_wall_time_s"])
    assert pacing["late_steps"] >= 0 and pacing["worst_lateness_s"] >= 0.0
    assert "real_time" not in unpaced.record
    # the sleeps (over 90 % of the stepping time) are not the master's work
    assert 0.0 <= paced.record["step_timing"]["master_share"] < 0.9


@pytest.mark.parametrize("factor", [0.0, -1.0, float("nan"), float("inf"), "fast"])
def test_a_real_time_factor_must_be_positive_and_finite(tmp_path, factor):
    scenario = load_scenario(SCENARIOS / "natural_seaway.toml").to_dict()
    scenario["experiment"]["real_time"] = factor
    with pytest.raises(Exception) as error:
        parse_scenario(scenario, "paced.toml", SCENARIOS)
    assert "experiment.real_time" in str(error.value)
    if isinstance(factor, float):
        with pytest.raises(ValueError, match="'real_time'"):
            master.Pacer(factor, 0.0)


@pytest.mark.parametrize("step_loop", ["python", "compiled"])
def test_each_instance_s_step_is_timed(fmu_dir, tmp_path, step_loop):
    """run.json's ``step_timing``: every instance's doStep sampled on one
    step in 16 from the start (2 s at 0.01 s: steps 0, 16, ..., 192, 13
    samples), its median at most its 99th percentile, both positive and
    under the step's wall time; the master's own share between 0 and 1."""
    outcome, _ = run(fmu_dir, tmp_path, experiment={"stop": 2.0}, step_loop=step_loop)
    timing = outcome.record["step_timing"]
    per_step = outcome.record["stepping_wall_time_s"] / 200 * 1e6
    for name in ("controller", "plant"):
        figures = timing[name]
        assert figures["samples"] == 13
        assert 0.0 < figures["median_us"] <= figures["p99_us"]
        assert figures["median_us"] < per_step
    assert 0.0 < timing["master_share"] < 1.0


def test_the_progress_bar_shows_the_real_time_factor():
    """``StepProgress`` given the communication step: its bar's postfix is
    the rate in steps per second times the step (here some 1000 steps/s at
    0.01 s: about 10x real time, judged loosely, the sleep's timing is the
    machine's)."""
    import time
    from uvwaves_orchestrator.cosim.progress import StepProgress
    with StepProgress("paced", step=0.01, keep=True) as progress:
        for done in range(0, 1001, 100):
            progress(done, 1000)
            time.sleep(0.1)
        postfix = progress.bar.postfix
    assert postfix.endswith("x real time")
    assert 1.0 < float(postfix.split("x")[0]) < 20.0


def test_without_its_compiled_loop_the_master_warns_and_runs_the_python_one(
        fmu_dir, tmp_path, monkeypatch):
    """The step loop cannot be built here (the compiler refuses, the cache
    is empty): ``auto`` runs the Python loop with one warning saying why,
    ``compiled`` is refused in one line."""
    from uvwaves_orchestrator.cosim import compiled_loop
    from uvwaves_orchestrator.toolchain import native

    def refuse(*args, **kwargs):
        raise RuntimeError("compiling the master's step loop failed: no room")
    monkeypatch.setattr(compiled_loop, "_library", None)
    monkeypatch.setattr(native, "precompiled_folder", lambda: tmp_path / "empty")
    monkeypatch.setattr(native, "compile_library", refuse)
    with pytest.warns(RuntimeWarning, match="no room"):
        outcome, _ = run(fmu_dir, tmp_path, experiment={"stop": 1.0})
    assert outcome.ok and outcome.record["step_loop"] == "python"
    with pytest.raises(ValueError, match="step_loop 'compiled' is not possible"):
        run(fmu_dir, tmp_path, experiment={"stop": 1.0}, step_loop="compiled", tag="compiled")
