"""``uvwaves bench``: what a step costs, measured in one run on this machine.

Every figure is the median over repeated runs after a warm-up, so that
ratios come from one run of a shared, noisy machine:

* ``rhs_us`` - one evaluation of the plant's right-hand side (eq. 3) with
  the paper's 15-component seaway, as the plant FMU evaluates it (the
  compiled kernel of ``uvwaves.fastpath`` when numba is installed) [us];
  ``rhs_reference_us`` - the same with the reference implementation;
* ``monolithic_rtf`` - real-time factor of ``uvwaves.simulate`` for the
  natural-seaway case, 60 s at 0.01 s;
* ``cosim_rtf``, ``cosim_step_us`` - the same case co-simulated through the
  UnderwaterVehicle and DepthHeadingPD FMUs by the fmpy master at h = 0.01 s
  with max_step = 0.01 s (no recording);
* ``empty_step_us`` - the same master loop over two FMUs with the same
  variables whose step does nothing (EmptyPlant, EmptyController);
* ``waves_1000_over_15`` - co-simulation wall time with 1000 wave
  components over that with 15;
* ``startup_first_s``, ``startup_next_s`` - instantiating and initializing
  the plant FMU, the first time in the process and after;
* ``peak_rss_mb`` - peak resident memory of this process.
"""

import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import uvwaves
from uvwaves.fastpath import FastPlant

from .fmus import ROOT, builder, ensure_fmus, fmu_directory
from .master import FMUInstance, cosimulate
from .run import prepare
from .scenario import load_scenario

__all__ = ["run_benchmark", "FIGURES"]

#: name -> (unit, description), in the order printed.
FIGURES = {
    "rhs_us": ("us", "one right-hand-side evaluation, 15 waves, as the plant FMU does it"),
    "rhs_reference_us": ("us", "the same, reference implementation (numpy)"),
    "monolithic_rtf": ("x", "uvwaves.simulate real-time factor, natural seaway, 0.01 s"),
    "cosim_rtf": ("x", "co-simulation real-time factor, plant + DepthHeadingPD FMUs, h = 0.01 s"),
    "cosim_step_us": ("us", "co-simulation wall time per communication step"),
    "empty_step_us": ("us", "the same master loop over two do-nothing FMUs"),
    "waves_1000_over_15": ("x", "co-simulation wall time, 1000 waves over 15"),
    "startup_first_s": ("s", "plant FMU instantiation + initialization in a fresh process"),
    "startup_next_s": ("s", "later plant FMU instantiation + initialization"),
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


def _cosim_seconds(scenario, fmu_dir):
    paths, _, connections, record = prepare(scenario, fmu_dir)

    def run():
        result = cosimulate(scenario, paths, connections, [], None, None)
        if result.status != "ok":
            raise RuntimeError(f"benchmark run stopped: {result.message}")
    return run


_STARTUP = """
import json, sys, time
from orchestrator.master import FMUInstance
started = time.perf_counter()
instance = FMUInstance(sys.argv[1], "startup")
instance.initialize(0.0, None, {})
print(json.dumps(time.perf_counter() - started), flush=True)
instance.close()
"""


def _fresh_process_startup(path):
    """Seconds to instantiate and initialize an FMU in a new interpreter (the
    first instance pays for importing numpy and scipy into the host)."""
    output = subprocess.run([sys.executable, "-c", _STARTUP, str(path)], capture_output=True,
                            text=True, cwd=ROOT)
    if output.returncode != 0:
        raise RuntimeError(f"start-up measurement failed: {output.stderr.strip()[-500:]}")
    return json.loads(output.stdout.strip().splitlines()[-1])


def run_benchmark(repeats=3, duration=60.0, progress=print):
    """Measure every figure of :data:`FIGURES`; returns {name: value}."""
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
    figures["rhs_us"] = _median_time(rhs, 5 * repeats) / calls * 1e6
    figures["rhs_reference_us"] = _median_time(rhs_reference, 5 * repeats) / calls * 1e6

    progress("monolithic simulation ...")
    figures["monolithic_rtf"] = duration / _median_time(
        lambda: uvwaves.simulate(seaway=seaway, duration=duration, step=0.01,
                                 record_every=10**9), repeats)

    progress("co-simulation ...")
    natural = load_scenario(ROOT / "scenarios" / "natural_seaway.toml").with_overrides(
        experiment={"stop": duration, "step": 0.01}, parameters={"plant.max_step": 0.01})
    seconds = _median_time(_cosim_seconds(natural, fmu_dir), repeats)
    figures["cosim_rtf"] = duration / seconds
    figures["cosim_step_us"] = seconds / natural.n_steps * 1e6

    progress("empty co-simulation ...")
    with tempfile.TemporaryDirectory(prefix="uvwaves_bench_") as folder:
        build = builder()
        empty = {"plant": build.build_one("EmptyPlant", folder),
                 "controller": build.build_one("EmptyController", folder)}
        empty_scenario = natural.with_overrides(fmus=empty)
        figures["empty_step_us"] = _median_time(_cosim_seconds(empty_scenario, folder),
                                                repeats) / natural.n_steps * 1e6

    progress("1000 waves ...")
    many = natural.with_overrides(parameters={"plant.n_waves": 1000})
    figures["waves_1000_over_15"] = _median_time(_cosim_seconds(many, fmu_dir), repeats) / seconds

    progress("start-up ...")
    plant_path = builder().fmu_path("UnderwaterVehicle", fmu_dir)
    figures["startup_first_s"] = statistics.median(
        _fresh_process_startup(plant_path) for _ in range(repeats))
    startups = []
    for k in range(repeats):
        started = time.perf_counter()
        instance = FMUInstance(plant_path, f"startup{k}")
        instance.initialize(0.0, None, {})
        startups.append(time.perf_counter() - started)
        instance.close()
    figures["startup_next_s"] = statistics.median(startups)
    figures["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return figures
