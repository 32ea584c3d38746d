"""Running a scenario: FMUs, master, result files, plot.

:func:`run_scenario` is what ``uvwaves run`` does and what the figures,
controller comparison and sweeps build on: it resolves (and if needed
builds) the FMUs, checks the scenario against them, co-simulates, writes
``results.csv`` as the run goes, then ``run.json`` and ``plot.png``.
"""

import dataclasses
import json
import math
import pathlib
import shutil
import sys
import time

from .binding import prepare
from .libcosim_engine import cosimulate_libcosim
from .master import Pacer, cosimulate
from .progress import StepProgress
from .results import CsvRecorder, package_versions, read_csv, write_run_record
from .scenario import ScenarioError
from .systems import load_system

__all__ = ["run_command", "RunOutcome", "run_scenario", "controller_setpoints"]


@dataclasses.dataclass
class RunOutcome:
    """What a run produced: its status and message, and where its files are."""

    status: str
    message: str
    out: pathlib.Path
    record: dict

    @property
    def ok(self):
        return self.status == "ok"

    def results(self):
        """The recorded time series: ({column: array}, {column: unit})."""
        return read_csv(self.out / "results.csv")


class Checkpoints:
    """A run's checkpoints: every FMU's serialized state, the step count and
    the rows recorded, in one folder; a checkpoint is complete or absent."""

    def __init__(self, folder, scenario, descriptions):
        self.folder, self.scenario, self.descriptions = folder, scenario, descriptions

    def _identity(self):
        # a checkpoint resumes only the run it came from: the same scenario and FMUs
        return {"scenario": self.scenario.to_dict(),
                "guids": {name: d.guid for name, d in self.descriptions.items()}}

    def saver(self, recorder):
        def save(steps, time_now, states):
            recorder.flush()
            partial = self.folder.with_name(self.folder.name + ".partial")
            shutil.rmtree(partial, ignore_errors=True)
            partial.mkdir(parents=True)
            for name, data in states.items():
                (partial / f"{name}.fmustate").write_bytes(data)
            (partial / "checkpoint.json").write_text(json.dumps(
                {"steps": steps, "time": time_now, "rows": recorder.rows, **self._identity()}))
            shutil.rmtree(self.folder, ignore_errors=True)
            partial.rename(self.folder)
        return save

    def load(self):
        """The last checkpoint: {"steps", "rows", "states"}; a ScenarioError
        when there is none or it belongs to another run."""
        try:
            record = json.loads((self.folder / "checkpoint.json").read_text())
        except (OSError, ValueError):
            raise ScenarioError(self.folder, "checkpoint", "no checkpoint to resume from (a run "
                                "with experiment.checkpoint_every writes one)") from None
        if {key: record.get(key) for key in ("scenario", "guids")} != json.loads(
                json.dumps(self._identity())):
            raise ScenarioError(self.folder, "checkpoint", "this checkpoint belongs to another "
                                "scenario or other FMUs; it cannot resume this run")
        record["states"] = {name: (self.folder / f"{name}.fmustate").read_bytes()
                            for name in self.scenario.instances}
        return record


def _unit(description, name):
    variable = next(v for v in description.modelVariables if v.name == name)
    unit = variable.unit or (variable.declaredType.unit if variable.declaredType else None)
    return unit or ""


def controller_setpoints(scenario, descriptions):
    """Depth and heading set-points and guidance constants of the controller
    instance (the one with a ``depth_setpoint`` parameter), at the start, and
    the scenario's events that change them (``events``: [time, name, value]
    in time order), or None."""
    keys = ("depth_setpoint", "heading_setpoint", "look_ahead", "vehicle_length")
    for name, description in descriptions.items():
        variables = {v.name: v for v in description.modelVariables}
        if "depth_setpoint" not in variables:
            continue
        values = {}
        for key in keys:
            if key in variables:
                values[key] = float(scenario.instances[name].parameters.get(
                    key, variables[key].start))
        values["instance"] = name
        values["events"] = [[event.time, event.parameter, float(event.value)]
                            for event in scenario.events
                            if event.instance == name and event.parameter in keys]
        return values
    return None


ENGINES = ("fmpy", "libcosim")


def run_scenario(scenario, out, fmu_directory=None, progress=None, plot=True, engine="fmpy",
                 resume=False, step_loop="auto", real_time=None):
    """Co-simulate a scenario (a path or a loaded Scenario) into ``out``.

    ``engine`` is ``"fmpy"`` (the master of :mod:`uvwaves_orchestrator.cosim.master`) or
    ``"libcosim"`` (Open Simulation Platform's libcosim; Jacobi only).
    Returns a :class:`RunOutcome`. Results are written as the run goes; a
    failed or interrupted run still writes ``results.csv`` up to its last
    good point and ``run.json`` with the status and the FMU's message.
    With ``experiment.checkpoint_every`` the FMUs' states are saved in
    ``out/checkpoint/`` as the run goes; ``resume=True`` continues the run
    from the last checkpoint there (the same numbers as a run never stopped).
    ``step_loop`` chooses who runs the fmpy master's steps
    (:func:`~uvwaves_orchestrator.cosim.master.cosimulate`); ``real_time``
    (or the scenario's ``experiment.real_time``) paces them to the wall
    clock at that factor.
    """
    if engine not in ENGINES:
        raise ValueError(f"parameter 'engine' = {engine!r} is not allowed: must be one of "
                         f"{', '.join(ENGINES)}")
    if not hasattr(scenario, "instances"):
        scenario = load_system(scenario)
    if real_time is None:
        real_time = scenario.real_time
    if real_time is not None and engine != "fmpy":
        raise ScenarioError(scenario.source, "experiment.real_time",
                            f"{real_time!r}: pacing is the fmpy master's; engine {engine!r} "
                            "does not pace")
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths, descriptions, connections, record = prepare(scenario, fmu_directory)
    units = [_unit(descriptions[q.partition(".")[0]], q.partition(".")[2]) for q in record]
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    checkpoints = Checkpoints(out / "checkpoint", scenario, descriptions)
    restart = checkpoints.load() if resume else None
    try:
        recorder = CsvRecorder(out / "results.csv", record, units,
                               keep_rows=None if restart is None else restart["rows"])
    except ValueError as error:
        raise ScenarioError(out / "results.csv", "file", str(error)) from None
    with recorder:
        if engine == "libcosim":
            result = cosimulate_libcosim(scenario, paths, descriptions, connections, record,
                                         recorder, progress)
        else:
            result = cosimulate(
                scenario, paths, connections, record, recorder, progress, descriptions,
                checkpoint=checkpoints.saver(recorder) if scenario.checkpoint_every else None,
                resume=None if restart is None else (restart["steps"], restart["states"]),
                step_loop=step_loop, real_time=real_time)
    seeds = {f"{name}.seed": value for name, instance in scenario.instances.items()
             for key, value in instance.parameters.items() if key == "seed"}
    for name, description in descriptions.items():
        variables = {v.name: v for v in description.modelVariables}
        if "seed" in variables and f"{name}.seed" not in seeds:
            seeds[f"{name}.seed"] = int(variables["seed"].start)
    run_record = {
        "scenario": scenario.to_dict(), "scenario_file": scenario.source, "started": started,
        "engine": engine, "step_loop": result.step_loop if engine == "fmpy" else None,
        "algorithm": "jacobi" if engine == "libcosim" else scenario.algorithm,
        "fmus": {name: {"path": str(paths[name]), "guid": descriptions[name].guid,
                        "model": descriptions[name].coSimulation.modelIdentifier,
                        "version": descriptions[name].version}
                 for name in paths},
        "connections": [{"from": c.source, "to": c.target} for c in connections],
        "seeds": seeds, "setpoints": controller_setpoints(scenario, descriptions),
        "status": result.status, "message": result.message, "end_time_s": result.time,
        "steps": result.steps, "wall_time_s": result.wall_time,
        "real_time_factor": (result.time - scenario.start) / result.wall_time
        if result.wall_time > 0 else math.inf,
        "stepping_wall_time_s": result.stepping_time,
        **({} if result.step_timing is None else {"step_timing": result.step_timing}),
        **({} if real_time is None else {
            "real_time": {"asked": real_time, "achieved": (result.time - scenario.start)
                          / result.stepping_time if result.stepping_time > 0 else math.inf,
                          "late_steps": result.late_steps,
                          "late_after_s": Pacer.LATE_AFTER,
                          "worst_lateness_s": result.worst_lateness}}),
        "versions": package_versions(),
    }
    write_run_record(out / "run.json", run_record)
    if plot:
        from .plots import plot_run   # matplotlib's import only for a plot
        plot_run(out / "results.csv", out / "plot.png", run_record)
    return RunOutcome(result.status, result.message, out, run_record)


def run_command(scenario, out=None, fmu_dir=None, engine="fmpy", quiet=False, resume=False,
                step_loop="auto", real_time=None, no_plot=False):
    """``uvwaves run``: co-simulate a scenario with a progress bar and report
    in one line (``no_plot``: the results and run.json only); returns the
    exit status (1: the run stopped early)."""
    scenario_path = pathlib.Path(scenario)
    out = pathlib.Path(out or pathlib.Path("results") / scenario_path.stem)
    system = load_system(scenario_path)
    with StepProgress(scenario_path.stem, quiet, step=system.step) as progress:
        outcome = run_scenario(system, out, fmu_dir, progress, plot=not no_plot,
                               engine=engine, resume=resume, step_loop=step_loop,
                               real_time=real_time)
    record = outcome.record
    if record["algorithm"] != record["scenario"]["experiment"]["algorithm"]:
        print(f"uvwaves: note: {engine} runs {record['algorithm']}; the scenario asks "
              f"for {record['scenario']['experiment']['algorithm']}", file=sys.stderr)
    if not outcome.ok:
        print(f"uvwaves: run stopped ({outcome.status}): {outcome.message}; partial results in "
              f"{out}/", file=sys.stderr)
        return 1
    paced = record.get("real_time")
    pacing = "" if paced is None else (
        f", paced at {paced['asked']:g}x: {paced['achieved']:.4g}x from the first step, "
        f"{paced['late_steps']} steps late by over {1e3 * paced['late_after_s']:g} ms, the "
        f"worst by {1e3 * paced['worst_lateness_s']:.2f} ms")
    print(f"{scenario_path.stem}: {record['end_time_s']:.1f} s simulated in "
          f"{record['wall_time_s']:.1f} s ({record['real_time_factor']:.0f}x real time{pacing}); "
          f"results in {out}/")
    return 0
