"""``uvwaves bench``: what a step costs, measured in one run on this machine.

Every figure is the median over repeated runs after a warm-up, so that
ratios come from one run of a shared, noisy machine:

* ``rhs_us`` - one evaluation of the plant's right-hand side (eq. 3) with
  the paper's 15-component seaway, as the plant FMU evaluates it (the
  compiled kernel of ``uvwaves.fastpath`` when numba is installed) [us];
  ``rhs_reference_us`` - the same with the reference implementation;
* ``monolithic_rtf`` - real-time factor of ``uvwaves.simulate`` for the
  natural-seaway case, 60 s at 0.01 s (its compiled path);
* ``cosim_rtf``, ``cosim_step_us`` - the same case co-simulated through the
  UnderwaterVehicle and DepthHeadingPD FMUs by the fmpy master at h = 0.01 s
  with max_step = 0.01 s (no recording), per step in steady state: timed
  from the tenth of the run to its end (start-up is its own figure), in
  the master's compiled loop; ``cosim_over_monolithic`` their ratio to
  ``monolithic_rtf``; ``cosim_step_us_python`` the step in the master's
  Python loop;
* ``cosim_rtf_strip`` - the same with the strip model of the wave forcing
  (16 sections);
* ``plant_step_us``, ``plant_step_p99_us``, ``controller_step_us``,
  ``master_share`` - the natural seaway's per-instance doStep times (median,
  99th percentile of the steps the master samples, one in 16;
  ``master.StepTiming``) and the master's own share of the stepping time;
  ``timing_cost`` the step with that sampling over without (the median of
  ratios of runs made in turn);
* ``sweep_wall_s``, ``sweep_speedup`` - the operability sweep (168 runs) on
  an embedded two-worker cluster, its start included, with the compiled
  loop, and its wall time with the Python loop over that;
* ``paced_10x_error_ms``, ``paced_10x_late_steps``, ``paced_10x_worst_late_ms``
  - 20 s of the co-simulation paced at 10x real time (``real_time``): its
  wall time from the first step less 2 s, its steps more than
  ``Pacer.LATE_AFTER`` behind their deadlines and the worst lateness;
* ``empty_step_us`` - the same master loop over two FMUs with the same
  variables whose step does nothing (EmptyPlant, EmptyController);
  ``empty_step_us_python`` the same in the Python loop;
* ``waves_1000_over_15`` - the co-simulation's step cost with 1000 wave
  components over that with 15 (the median ratio of runs of each in turn);
* ``startup_process_s`` - instantiating and initializing the plant FMU in a
  fresh process (once a first process has filled the kernel cache);
  ``startup_next_s`` - the same again in a process that has done it;
* ``startup_native_ms`` - the plant FMU in a native C host with no Python
  in its process (``orchestrator/toolchain/plant_host.c``): from fmi2Instantiate to
  the end of the first doStep (the kernel library loaded, the vehicle and
  the 15-component seaway made), the first instance of a fresh process;
* ``run_command_s`` - wall time of the README's main command
  (``uvwaves run scenarios/natural_seaway.toml``, FMUs built);
* ``long_run_rss_ratio`` - peak resident memory of a 3600 s ``uvwaves run``
  over that of a 60 s one;
* ``peak_rss_mb`` - peak resident memory of this process.
"""

import dataclasses
import json
import os
import pathlib
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import uvwaves
from uvwaves.fastpath import FastPlant
from uvwaves.kernel.abi import STEP_REFERENCES
from uvwaves.vehicle_file import load_vehicle

from ..toolchain import native
from ..toolchain.fmus import builder, ensure_fmus, fmu_directory
from ..project import SCENARIOS, SWEEPS, VEHICLES
from ..cosim.master import FMUInstance, cosimulate
from ..cosim.binding import prepare
from ..cosim.scenario import load_scenario
from .sweep import load_sweep, run_sweep

__all__ = ["bench_command", "run_benchmark", "FIGURES", "HOST_FIGURES"]

#: name -> (unit, description), in the order printed.
FIGURES = {
    "rhs_us": ("us", "one right-hand-side evaluation, 15 waves, as the plant FMU does it"),
    "rhs_reference_us": ("us", "the same, reference implementation (numpy)"),
    "rhs_surface_ratio": ("x", "the right-hand side with the hull through the surface (its "
                               "wetted part's buoyancy) over one under water"),
    "step_surface_ratio": ("x", "a plant step (0.01 s, one RK4 step, the outputs) with the "
                                "paper's hull through the surface over one under water"),
    "step_surface_ratio_strip": ("x", "the same with the strip model (16 sections)"),
    "step_surface_ratio_discs": ("x", "the same for REMUS 100's hull of 48 discs"),
    "monolithic_rtf": ("x", "uvwaves.simulate real-time factor, natural seaway, 0.01 s"),
    "cosim_rtf": ("x", "co-simulation real-time factor, plant + DepthHeadingPD FMUs, h = 0.01 s"),
    "cosim_step_us": ("us", "co-simulation wall time per communication step"),
    "cosim_over_monolithic": ("x", "cosim_rtf over monolithic_rtf"),
    "cosim_step_us_python": ("us", "the same step in the master's Python loop (the reference)"),
    "cosim_rtf_strip": ("x", "co-simulation real-time factor with the strip model (16 sections)"),
    "empty_step_us": ("us", "the same master loop over two do-nothing FMUs"),
    "plant_step_us": ("us", "the plant's doStep in it, median of the sampled steps "
                            "(one in 16)"),
    "plant_step_p99_us": ("us", "its 99th percentile"),
    "controller_step_us": ("us", "the controller's doStep, median"),
    "master_share": ("", "the master's own share of the stepping time (not the FMUs' doSteps; "
                         "1 - sampled doStep time / loop time, so noise can take a short run's "
                         "below 0)"),
    "timing_cost": ("x", "the co-simulation's step with its per-instance timing over without"),
    "sweep_wall_s": ("s", "sweeps/operability.toml (168 runs) on an embedded two-worker cluster, "
                          "its start included, the compiled loop"),
    "sweep_speedup": ("x", "the same sweep's wall time with the Python loop over the compiled"),
    "paced_10x_error_ms": ("ms", "20 s of it paced at 10x: its wall time from the first step "
                                 "less 2 s"),
    "paced_10x_late_steps": ("", "its steps more than 1 ms behind their deadlines"),
    "paced_10x_worst_late_ms": ("ms", "its worst lateness"),
    "empty_step_us_python": ("us", "the same in the master's Python loop"),
    "waves_1000_over_15": ("x", "co-simulation step cost, 1000 waves over 15"),
    "startup_process_s": ("s", "plant FMU instantiation + initialization in a fresh process"),
    "startup_next_s": ("s", "later plant FMU instantiation + initialization"),
    "startup_native_ms": ("ms", "plant FMU instantiate to first step done, C host, no Python"),
    "run_command_s": ("s", "wall time of 'uvwaves run scenarios/natural_seaway.toml'"),
    "long_run_rss_ratio": ("x", "peak memory of a 3600 s 'uvwaves run' over a 60 s one"),
    "peak_rss_mb": ("MB", "peak resident memory of the benchmark process"),
}


def _median_time(function, repeats):
    function()   # warm-up
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)

#: the figures measured beside another host, where it is found (``--omsimulator``)
HOST_FIGURES = {
    "run_over_omsimulator": ("x", "the main command (uvwaves run natural_seaway, its plot) over "
                                  "OMSimulator on the SSP uvwaves export-ssp writes, whole "
                                  "processes in turn, medians"),
    "run_no_plot_over_omsimulator": ("x", "the same with --no-plot"),
    "omsimulator_s": ("s", "OMSimulator's wall time on that SSP"),
}


def _step_timer(scenario, fmu_dir, step_loop="auto", timing=True):
    """A function that co-simulates ``scenario`` once (by ``step_loop``,
    see ``cosimulate``) and returns its steady-state wall time per
    communication step: the time from the tenth of the run (or the first
    report after it, or the compiled loop's first chunk of steps) to its end
    over the steps in between (start-up excluded). Its first run, a warm-up,
    is made here."""
    paths, _, connections, _ = prepare(scenario, fmu_dir)
    first = max(1, scenario.n_steps // 10)

    def one_run():
        stamps = []

        def progress(done, total):
            if done == total or not stamps or stamps[-1][0] < first:
                stamps.append((done, time.perf_counter()))
        result = cosimulate(scenario, paths, connections, [], None, progress,
                            step_loop=step_loop, timing=timing)
        if result.status != "ok":
            raise RuntimeError(f"benchmark run stopped: {result.message}")
        (start, began), (end, ended) = stamps[-2], stamps[-1]
        return (ended - began) / (end - start)
    one_run()
    return one_run


def _step_seconds(scenario, fmu_dir, repeats, step_loop="auto"):
    """Median over ``repeats`` runs of :func:`_step_timer`'s figure."""
    one_run = _step_timer(scenario, fmu_dir, step_loop)
    return statistics.median(one_run() for _ in range(repeats))


def _step_ratio(scenario, baseline, fmu_dir, repeats):
    """Step cost of ``scenario`` over that of ``baseline``: the median of the
    ratios of ``repeats`` pairs of runs, one of each in turn, so that the
    machine's drift between runs falls on both."""
    timers = _step_timer(scenario, fmu_dir), _step_timer(baseline, fmu_dir)
    return statistics.median(timers[0]() / timers[1]() for _ in range(repeats))


_RUN = """
import resource, sys, time
from uvwaves_orchestrator.cli import main
status = main(sys.argv[1:])
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, flush=True)
sys.exit(status)
"""


def _as_installed(folder):
    """The environment of a ``uvwaves`` process as an installed package runs:
    its modules' bytecode cached (pip compiles it at install) under
    ``folder``, so that the source tree stays clean, whatever
    PYTHONDONTWRITEBYTECODE says in this process."""
    environment = {name: value for name, value in os.environ.items()
                   if name != "PYTHONDONTWRITEBYTECODE"}
    return {**environment, "PYTHONPYCACHEPREFIX": str(pathlib.Path(folder) / "bytecode")}


def _run_command(scenario_path, out, stop=None):
    """``uvwaves run`` in a fresh process (:func:`_as_installed`, the bytecode
    cached beside ``out``): (wall time [s], peak RSS [kB])."""
    path = pathlib.Path(scenario_path)
    if stop is not None:
        text = path.read_text()
        changed = re.sub(r"(?m)^stop\s*=\s*[0-9.eE+-]+", f"stop = {stop!r}", text, count=1)
        path = pathlib.Path(out) / f"stop{stop}.toml"
        path.parent.mkdir(parents=True, exist_ok=True)
        # fmu names resolve in the build folder, so the copy may live elsewhere
        path.write_text(changed)
    started = time.perf_counter()
    run = subprocess.run([sys.executable, "-c", _RUN, "run", str(path), "--out", str(out),
                          "--quiet"], capture_output=True, text=True,
                         env=_as_installed(pathlib.Path(out).parent))
    elapsed = time.perf_counter() - started
    if run.returncode != 0:
        raise RuntimeError(f"'uvwaves run {path}' failed: {run.stderr.strip()[-500:]}")
    return elapsed, int(run.stdout.strip().splitlines()[-1])


_STARTUP = """
import json, sys, time
from uvwaves_orchestrator.cosim.master import FMUInstance
started = time.perf_counter()
instance = FMUInstance(sys.argv[1], "startup")
instance.initialize(0.0, None, {})
print(json.dumps(time.perf_counter() - started), flush=True)
instance.close()
"""


def _fresh_process_startup(path):
    """Seconds to instantiate and initialize an FMU in a new interpreter (the
    first instance pays for unzipping it and importing its bundled packages)."""
    output = subprocess.run([sys.executable, "-c", _STARTUP, str(path)], capture_output=True,
                            text=True)
    if output.returncode != 0:
        raise RuntimeError(f"start-up measurement failed: {output.stderr.strip()[-500:]}")
    return json.loads(output.stdout.strip().splitlines()[-1])


def _native_startup_ms(plant_path, repeats):
    """The median over fresh processes of the C host of the plant's start in
    the first instance (``startup_native_ms``)."""
    from fmpy import extract, read_model_description
    with tempfile.TemporaryDirectory(prefix="uvwaves_bench_") as folder:
        host = native.compile_host(folder)
        if host is None:
            return float("nan")
        plant = extract(str(plant_path), str(pathlib.Path(folder) / "plant"))
        description = read_model_description(plant)
        references = {v.name: str(v.valueReference) for v in description.modelVariables}
        arguments = [str(host), plant, "UnderwaterVehicle", description.guid, "1",
                     references["thrust"], references["z"]]
        times = []
        for _ in range(repeats + 1):   # the first fills the system's file cache
            run = subprocess.run(arguments, capture_output=True, text=True, env={}, timeout=120)
            starts = [float(line.split()[1]) for line in run.stdout.splitlines()
                      if line.startswith("startup_ms ")]
            if run.returncode != 0 or not starts:
                raise RuntimeError(f"the C host failed: {run.stdout[-500:]}")
            times.append(starts[0])
    return statistics.median(times[1:])


def _steps(model, seaway, state, calls):
    """``calls`` plant steps of 0.01 s (one RK4 step) from ``state``, as the
    plant FMU takes them (each from the same start)."""
    plant = FastPlant(model, seaway)
    values = np.zeros(STEP_REFERENCES)
    values[:3] = (50.0, 10.0, -5.0)
    references = np.arange(STEP_REFERENCES)

    def run():
        for _ in range(calls):
            plant.step(1.0, 1.01, state.copy(), 0.01, 1, values, references)
    return run


def run_benchmark(repeats=3, duration=60.0, progress=print, long_run=3600.0, sweep_runs=None,
                  omsimulator=None):
    """Measure every figure of :data:`FIGURES` (and, given the
    ``omsimulator`` program, of :data:`HOST_FIGURES`); returns {name:
    value}. ``sweep_runs`` keeps the first that many values of each of the
    sweep's varied keys (None: the whole sweep)."""
    fmu_dir = fmu_directory()
    ensure_fmus(fmu_dir)
    figures = {}

    progress("right-hand side ...")
    model = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters())
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)
    state = uvwaves.initial_state(velocity=(2.3, 0.05, 0.1, 0.01, 0.02, 0.03))
    calls = 2000

    plant = FastPlant(model, seaway)
    control = np.array((50.0, 10.0, -5.0))

    def rhs():
        for _ in range(calls):
            plant.derivative(1.0, state, control)

    def rhs_reference():
        for _ in range(calls):
            model.derivative(1.0, state, seaway, (50.0, 10.0, -5.0))
    crossing = state.copy()
    # the CB 5 cm under the surface over it: the hull's top 10 cm out of the water
    crossing[2] = 0.05 - float(seaway.elevation(crossing[0], crossing[1], 1.0))

    def rhs_crossing():
        for _ in range(calls):
            plant.derivative(1.0, crossing, control)
    figures["rhs_us"] = _median_time(rhs, 5 * repeats) / calls * 1e6
    figures["rhs_reference_us"] = _median_time(rhs_reference, 5 * repeats) / calls * 1e6
    figures["rhs_surface_ratio"] = (_median_time(rhs_crossing, 5 * repeats)
                                    / _median_time(rhs, 5 * repeats))

    progress("a plant step through the surface ...")
    remus = uvwaves.VehicleModel.from_vehicle(load_vehicle(VEHICLES / "remus100.toml"))
    for name, hull in (("step_surface_ratio", model),
                       ("step_surface_ratio_strip", uvwaves.VehicleModel.from_parameters(
                           uvwaves.VehicleParameters(), wave_forcing="strip")),
                       ("step_surface_ratio_discs", remus)):
        figures[name] = (_median_time(_steps(hull, seaway, crossing, calls), 5 * repeats)
                         / _median_time(_steps(hull, seaway, state, calls), 5 * repeats))

    progress("monolithic simulation ...")
    figures["monolithic_rtf"] = duration / _median_time(
        lambda: uvwaves.simulate(seaway=seaway, duration=duration, step=0.01,
                                 record_every=10**9), repeats)

    progress("co-simulation ...")
    natural = load_scenario(SCENARIOS / "natural_seaway.toml").with_overrides(
        experiment={"stop": duration, "step": 0.01}, parameters={"plant.max_step": 0.01})
    step_seconds = _step_seconds(natural, fmu_dir, repeats)
    figures["cosim_rtf"] = 0.01 / step_seconds
    figures["cosim_step_us"] = step_seconds * 1e6
    figures["cosim_over_monolithic"] = figures["cosim_rtf"] / figures["monolithic_rtf"]
    figures["cosim_step_us_python"] = _step_seconds(natural, fmu_dir, repeats, "python") * 1e6
    strip = natural.with_overrides(parameters={"plant.wave_forcing": 1})
    figures["cosim_rtf_strip"] = 0.01 / _step_seconds(strip, fmu_dir, repeats)

    progress("per-instance timing ...")
    paths, _, connections, _ = prepare(natural, fmu_dir)
    timing = cosimulate(natural, paths, connections, []).step_timing
    figures["plant_step_us"] = timing["plant"]["median_us"]
    figures["plant_step_p99_us"] = timing["plant"]["p99_us"]
    figures["controller_step_us"] = timing["controller"]["median_us"]
    figures["master_share"] = timing["master_share"]
    untimed, timed = (_step_timer(natural, fmu_dir, timing=False), _step_timer(natural, fmu_dir))
    figures["timing_cost"] = statistics.median(timed() / untimed() for _ in range(2 * repeats + 1))

    progress("the operability sweep, compiled and Python loops ...")
    operability = load_sweep(SWEEPS / "operability.toml")
    if sweep_runs is not None:
        operability = dataclasses.replace(operability, values={
            name: values[:sweep_runs] for name, values in operability.values.items()})
    walls = {}
    with tempfile.TemporaryDirectory(prefix="uvwaves_bench_") as folder:
        for step_loop in ("python", "compiled"):
            summary = run_sweep(operability, pathlib.Path(folder) / step_loop, workers=2,
                                fmu_directory=fmu_dir, step_loop=step_loop)
            if summary["failed"]:
                raise RuntimeError(f"the benchmark's sweep had {summary['failed']} failed runs")
            walls[step_loop] = summary["wall_time"]
    figures["sweep_wall_s"] = walls["compiled"]
    figures["sweep_speedup"] = walls["python"] / walls["compiled"]

    if omsimulator is not None:
        progress("the main command beside OMSimulator ...")
        with tempfile.TemporaryDirectory(prefix="uvwaves_bench_") as folder:
            (figures["run_over_omsimulator"], figures["run_no_plot_over_omsimulator"],
             figures["omsimulator_s"]) = _side_by_side(omsimulator, fmu_dir, folder,
                                                       2 * repeats - 1)

    progress("paced co-simulation ...")
    paced = natural.with_overrides(experiment={"stop": 20.0})
    paths, _, connections, _ = prepare(paced, fmu_dir)
    result = cosimulate(paced, paths, connections, [], real_time=10.0)
    figures["paced_10x_error_ms"] = (result.stepping_time - 2.0) * 1e3
    figures["paced_10x_late_steps"] = result.late_steps
    figures["paced_10x_worst_late_ms"] = result.worst_lateness * 1e3

    progress("empty co-simulation ...")
    with tempfile.TemporaryDirectory(prefix="uvwaves_bench_") as folder:
        build = builder()
        empty = {"plant": build.build_one("EmptyPlant", folder),
                 "controller": build.build_one("EmptyController", folder)}
        empty_scenario = natural.with_overrides(fmus=empty)
        figures["empty_step_us"] = _step_seconds(empty_scenario, folder, repeats) * 1e6
        figures["empty_step_us_python"] = _step_seconds(empty_scenario, folder, repeats,
                                                        "python") * 1e6

    progress("1000 waves ...")
    many = natural.with_overrides(parameters={"plant.n_waves": 1000})
    figures["waves_1000_over_15"] = _step_ratio(many, natural, fmu_dir, 2 * repeats + 1)

    progress("start-up ...")
    plant_path = builder().fmu_path("UnderwaterVehicle", fmu_dir)
    _fresh_process_startup(plant_path)   # fills the kernel cache for this build
    figures["startup_process_s"] = statistics.median(
        _fresh_process_startup(plant_path) for _ in range(repeats))
    startups = []
    for k in range(repeats):
        started = time.perf_counter()
        instance = FMUInstance(plant_path, f"startup{k}")
        instance.initialize(0.0, None, {})
        startups.append(time.perf_counter() - started)
        instance.close()
    figures["startup_next_s"] = statistics.median(startups)
    figures["startup_native_ms"] = _native_startup_ms(plant_path, 2 * repeats + 1)

    progress("the run command, a long run ...")
    scenario_path = SCENARIOS / "natural_seaway.toml"
    with tempfile.TemporaryDirectory(prefix="uvwaves_bench_") as folder:
        _run_command(scenario_path, pathlib.Path(folder) / "warm")
        # the scenario's own 60 s: the one-minute run of the memory ratio too
        walls, short_rss = zip(*(_run_command(scenario_path, pathlib.Path(folder) / f"run{k}")
                                 for k in range(repeats)))
        figures["run_command_s"] = statistics.median(walls)
        _, long_rss = _run_command(scenario_path, pathlib.Path(folder) / "long", long_run)
        figures["long_run_rss_ratio"] = long_rss / statistics.median(short_rss)
    figures["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return figures


def _side_by_side(omsimulator, fmu_dir, folder, repeats):
    """The natural seaway as whole processes, in turn: OMSimulator on the SSP
    ``uvwaves export-ssp`` writes (60 s, h = 0.01 s), ``uvwaves run`` with its
    plot and with ``--no-plot`` (:func:`_as_installed`); the medians of
    ``repeats`` rounds after one not counted (each program's files read once):
    (with the plot over OMSimulator, without over OMSimulator, OMSimulator's [s])."""
    from ..cosim.ssp import export_ssp
    folder = pathlib.Path(folder)
    scenario = SCENARIOS / "natural_seaway.toml"
    ssp = export_ssp(load_scenario(scenario), folder / "natural_seaway.ssp", fmu_dir)
    commands = {"omsimulator": [str(omsimulator), str(ssp), "--stopTime=60", "--stepSize=0.01",
                                f"--resultFile={folder / 'oms.csv'}"],
                "plot": [sys.executable, "-m", "uvwaves_orchestrator.cli", "run", str(scenario),
                         "--out", str(folder / "plot"), "--quiet", "--fmu-dir", str(fmu_dir)],
                "no_plot": [sys.executable, "-m", "uvwaves_orchestrator.cli", "run",
                            str(scenario), "--out", str(folder / "bare"), "--quiet",
                            "--no-plot", "--fmu-dir", str(fmu_dir)]}
    walls = {name: [] for name in commands}
    environment = _as_installed(folder)
    for _ in range(repeats + 1):
        for name, command in commands.items():
            started = time.perf_counter()
            run = subprocess.run(command, capture_output=True, text=True, cwd=folder,
                                 env=environment)
            walls[name].append(time.perf_counter() - started)
            if run.returncode != 0:
                raise RuntimeError(f"{' '.join(command)} failed: {run.stderr.strip()[-500:]}")
    medians = {name: statistics.median(values[1:]) for name, values in walls.items()}
    return (medians["plot"] / medians["omsimulator"], medians["no_plot"] / medians["omsimulator"],
            medians["omsimulator"])


def format_figures(figures):
    """:func:`run_benchmark`'s figures as text, one line each with its unit."""
    return "\n".join(f"{name:<20}{figures[name]:>12.4g} {unit:<3} {description}"
                     for name, (unit, description) in {**FIGURES, **HOST_FIGURES}.items()
                     if name in figures)


def bench_command(repeats=3, json_output=False, omsimulator=None):
    """``uvwaves bench``: the figures as a table (progress on stderr) or JSON;
    the side-by-side with OMSimulator where it is found (``omsimulator``, or
    on the PATH), a note on stderr where it is not."""
    import shutil
    host = omsimulator or shutil.which("OMSimulator")
    if host is None:
        print("uvwaves bench: OMSimulator is not on the PATH (--omsimulator PROGRAM): the "
              f"side-by-side figures ({', '.join(HOST_FIGURES)}) are left out", file=sys.stderr)
    figures = run_benchmark(repeats, progress=(lambda message: None) if json_output
                            else (lambda message: print(message, file=sys.stderr)),
                            omsimulator=host)
    print(json.dumps(figures) if json_output else format_figures(figures))
    return 0
