"""The ``uvwaves`` command line: it parses and dispatches; each command's
work is in the module of its topic (named in the table).

===============================  ==========================================================
``build``                        the FMUs into the build folder (``--vehicle FILE``: a plant
                                 for it; ``fmus``)
``vehicle compute FILE``         hull coefficients of a vehicle file by BEM (``bem``)
``vehicle excitation FILE``      BEM wave excitation on the fixed hull (``bem``)
``linearize``                    the trim and named open-loop modes (``design``)
``design-lqr SCENARIO``          an LQR controller written into a scenario (``design``)
``run SCENARIO``                 co-simulate a scenario or SSP file (``run``)
``export-ssp SCENARIO``          the scenario as an SSP 1.0 archive (``ssp``)
``plot RESULTS.csv``             redraw the plot of a run (``plots``)
``figures``                      the paper's figures and the near-surface one (``figures``)
``compare-controllers``          RMS depth error of every controller in each case (``compare``)
``simulate CASE``                a paper case in process, no FMI (``monolithic``)
``sweep SWEEP``                  a sea-state sweep on dask.distributed (``sweep``)
``operability RUNS``             a sweep's RMS depth error against wind speed (``plots``)
``bench``                        what a step costs (``bench``)
``verify``                       the physics checks with their figures (``verify``)
===============================  ==========================================================

Errors in what the user gave (a scenario, an argument) end with one line on
stderr and exit status 2; a run that stops early exits with status 1.
"""

import argparse
import json
import math
import pathlib
import sys

from tqdm import tqdm

from .monolithic import PAPER_CASES
from .results import package_versions
from .scenario import ScenarioError

def command_simulate(arguments):
    """Run a paper case monolithically; returns the process exit code."""
    from .monolithic import simulate_case

    out = pathlib.Path(arguments.out or pathlib.Path("results") / f"{arguments.case}_monolithic")
    n_steps = max(1, round(arguments.duration / arguments.step))
    with tqdm(total=n_steps, unit="step", desc=arguments.case, disable=arguments.quiet,
              mininterval=0.5) as bar:
        def progress(done, total):
            if done % 100 == 0 or done == total:
                bar.update(done - bar.n)
        result, wall_time = simulate_case(arguments.case, out, arguments.seed,
                                          arguments.duration, arguments.step, progress)
    if result.status != "ok":
        print(f"uvwaves: run stopped: {result.status}; partial results in {out}", file=sys.stderr)
        return 1
    half = result.time[-1] / 2
    settled = result.z[result.time >= half]
    print(f"{arguments.case}: {result.time[-1]:.1f} s simulated in {wall_time:.1f} s; "
          f"depth after {half:.0f} s in [{settled.min():.3f}, {settled.max():.3f}] m; "
          f"results in {out}/")
    return 0


def command_verify(arguments):
    """Print the verification figures; returns the process exit code."""
    from .verify import format_figures, verification_figures

    rows = verification_figures()
    print(json.dumps({name: measured for name, measured, _ in rows}, indent=2) if arguments.json
          else format_figures(rows))
    return 0


class _Progress:
    """A tqdm bar fed by the master's progress callback."""

    def __init__(self, label, quiet):
        self.label, self.quiet, self.bar = label, quiet, None

    def __call__(self, done, total):
        if self.bar is None:
            self.bar = tqdm(total=total, unit="step", desc=self.label, disable=self.quiet,
                            mininterval=0.5, leave=False)
        if done % 100 == 0 or done == total:
            self.bar.update(done - self.bar.n)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _run(scenario, out, arguments, label):
    from .run import run_scenario

    progress = _Progress(label, getattr(arguments, "quiet", False))
    try:
        return run_scenario(scenario, out, getattr(arguments, "fmu_dir", None), progress,
                            engine=getattr(arguments, "engine", "fmpy"),
                            resume=getattr(arguments, "resume", False))
    finally:
        progress.close()


def _vehicle_file_errors(command):
    """A vehicle command: a bad vehicle file (or no capytaine) ends in one line, status 2."""
    def run(arguments):
        from uvwaves.vehicle_file import VehicleFileError
        try:
            return command(arguments)
        except (VehicleFileError, ImportError) as error:
            print(f"uvwaves: {error}", file=sys.stderr)
            return 2
    return run


def command_build(arguments):
    from .fmus import build_fmus

    for (name, version), path in build_fmus(arguments.dest, arguments.fmi,
                                            arguments.vehicle).items():
        print(f"{name} (FMI {version}.0): {path} ({path.stat().st_size / 1024:.0f} kB)")
    return 0


def command_vehicle(arguments):
    from .bem import compute_coefficients

    compute_coefficients(arguments.file, report=print)
    return 0


def command_linearize(arguments):
    from .design import format_summary, linearization_summary

    summary = linearization_summary(arguments.vehicle, arguments.thrust)
    print(json.dumps(summary) if arguments.json else format_summary(summary))
    return 0


def command_design_lqr(arguments):
    from .design import lqr_scenario

    base = pathlib.Path(arguments.scenario)
    out = pathlib.Path(arguments.out or base.with_name(f"{base.stem}_lqr.toml"))
    law, closed_loop = lqr_scenario(base, out)
    print(f"LQR for {base}: closed-loop eigenvalues (real parts) from "
          f"{closed_loop.real.min():.3f} to {closed_loop.real.max():.3f} 1/s; wrote {out}")
    return 0


def command_vehicle_excitation(arguments):
    from .bem import excitation_table

    table = excitation_table(arguments.file, report=lambda line: print(line, file=sys.stderr))
    pathlib.Path(arguments.out).write_text(json.dumps(table, indent=1) + "\n")
    print(f"wrote {arguments.out}")
    return 0


def command_run(arguments):
    scenario_path = pathlib.Path(arguments.scenario)
    out = pathlib.Path(arguments.out or pathlib.Path("results") / scenario_path.stem)
    outcome = _run(scenario_path, out, arguments, scenario_path.stem)
    record = outcome.record
    if record["algorithm"] != record["scenario"]["experiment"]["algorithm"]:
        print(f"uvwaves: note: {arguments.engine} runs {record['algorithm']}; the scenario asks "
              f"for {record['scenario']['experiment']['algorithm']}", file=sys.stderr)
    if not outcome.ok:
        print(f"uvwaves: run stopped ({outcome.status}): {outcome.message}; partial results in "
              f"{out}/", file=sys.stderr)
        return 1
    print(f"{scenario_path.stem}: {record['end_time_s']:.1f} s simulated in "
          f"{record['wall_time_s']:.1f} s ({record['real_time_factor']:.0f}x real time); "
          f"results in {out}/")
    return 0


def command_export_ssp(arguments):
    from .ssp import export_ssp
    from .systems import load_system

    path = export_ssp(load_system(arguments.scenario), arguments.output, arguments.fmu_dir)
    print(f"{path} ({path.stat().st_size / 1024:.0f} kB)")
    return 0


def command_plot(arguments):
    from .plots import plot_run
    results = pathlib.Path(arguments.results)
    if not results.is_file():
        raise ScenarioError(results, "file", "not found")
    record_path = results.parent / "run.json"
    record = json.loads(record_path.read_text()) if record_path.is_file() else None
    out = pathlib.Path(arguments.out or results.with_name("plot.png"))
    if not plot_run(results, out, record):
        print(f"uvwaves: {results} has fewer than two rows: nothing to plot", file=sys.stderr)
        return 1
    print(out)
    return 0


def command_figures(arguments):
    from .figures import write_figures

    progress = _Progress("figures", arguments.quiet)
    try:
        paths = write_figures(arguments.out, progress, arguments.fmu_dir)
    finally:
        progress.close()
    for number, path in paths.items():
        print(f"figure {number}: {path}")
    return 0


def command_compare_controllers(arguments):
    from .compare import compare_controllers, format_table

    try:
        table = compare_controllers(
            lambda scenario, out, label: _run(scenario, out, arguments, label),
            pathlib.Path(arguments.out))
    except RuntimeError as error:
        print(f"uvwaves: {error}", file=sys.stderr)
        return 1
    print(json.dumps(table) if arguments.json else format_table(table))
    return 0


def command_bench(arguments):
    from .bench import format_figures, run_benchmark

    figures = run_benchmark(arguments.repeats, progress=(lambda message: None) if arguments.json
                            else (lambda message: print(message, file=sys.stderr)))
    print(json.dumps(figures) if arguments.json else format_figures(figures))
    return 0


def command_sweep(arguments):
    from .sweep import load_sweep, run_sweep

    sweep = load_sweep(arguments.sweep)
    out = pathlib.Path(arguments.out or pathlib.Path("results") / pathlib.Path(arguments.sweep).stem)
    total = sum(1 for _ in sweep.runs())
    bar = tqdm(total=total, unit="run", desc=pathlib.Path(arguments.sweep).stem,
               disable=arguments.quiet)

    def progress(row, summary):
        if bar.n == 0 and summary["skipped"]:
            bar.update(summary["skipped"])
        bar.update(1)
        bar.set_postfix(done=summary["ran"] + summary["skipped"], failed=summary["failed"],
                        remaining=summary["runs"] - summary["ran"] - summary["skipped"])

    try:
        summary = run_sweep(sweep, out, arguments.scheduler, arguments.workers, arguments.resume,
                            progress, arguments.fmu_dir)
    except KeyboardInterrupt:
        bar.close()
        print(f"uvwaves: sweep interrupted; finished runs are in {out / 'runs.csv'} "
              "(uvwaves sweep --resume runs the rest)", file=sys.stderr)
        return 130
    bar.close()
    print(f"{summary['runs']} runs ({summary['skipped']} already done, {summary['ran']} run, "
          f"{summary['failed']} not ok) in {summary['wall_time']:.1f} s; results in {out}/")
    return 0


def command_operability(arguments):
    from .plots import format_operability, operability_record, plot_operability
    from .sweep import read_runs

    runs = pathlib.Path(arguments.runs)
    if not runs.is_file():
        raise ScenarioError(runs, "file", "not found")
    out = pathlib.Path(arguments.out or runs.with_name("operability.png"))
    summary = plot_operability(read_runs(runs), out)
    print(json.dumps(operability_record(summary)) if arguments.json
          else f"{format_operability(summary)}\n{out}")
    return 0


def _positive(text):
    value = float(text)
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be a finite number > 0")
    return value


def _seed(text):
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be a whole number >= 0")
    return value


def build_parser():
    parser = argparse.ArgumentParser(
        prog="uvwaves", description="An underwater vehicle in ocean waves (Battista & Woolsey), "
                                    "as FMI co-simulation components.")
    parser.add_argument("--version", action="version", version=f"uvwaves {package_versions(('uvwaves',))['uvwaves']}")
    commands = parser.add_subparsers(dest="command", required=True)

    build = commands.add_parser("build", help="build the FMUs",
                                description="Build the plant, the controller FMUs and the C "
                                            "controller (FMI 2.0 co-simulation; 3.0 too with "
                                            "--fmi 3).")
    build.add_argument("--dest", default=None, help="output folder (default: the FMU build "
                                                     "folder, build/fmus or $UVWAVES_FMU_DIR)")
    build.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                       help="2: FMI 2.0 (default); 3: FMI 3.0 as well, into DEST/fmi3/")
    build.add_argument("--vehicle", default=None,
                       help="build only a plant FMU, for this vehicle file (named after it)")
    build.set_defaults(handler=_vehicle_file_errors(command_build))

    vehicle = commands.add_parser("vehicle", help="vehicle files: compute hull coefficients",
                                  description="Vehicle files (vehicles/*.toml).")
    vehicle_commands = vehicle.add_subparsers(dest="vehicle_command", required=True)
    compute = vehicle_commands.add_parser(
        "compute", help="hull coefficients by BEM",
        description="Mesh the hull, compute its displaced volume and unbounded-fluid added mass "
                    "with capytaine at two mesh sizes (printed side by side, extrapolated), and "
                    "write them to the coefficients file the vehicle file names.")
    compute.add_argument("file", help="vehicle file, e.g. vehicles/remus100.toml")
    compute.set_defaults(handler=_vehicle_file_errors(command_vehicle))
    excitation = vehicle_commands.add_parser(
        "excitation", help="BEM wave excitation on the fixed hull (minutes), as JSON",
        description="capytaine's Froude-Krylov + diffraction force on the fixed hull at 10 m and "
                    "2 m depth, headings 0, 45, 90 deg, omega 0.6-2 rad/s, per metre of wave "
                    "amplitude: the data the strip model's tests compare with.")
    excitation.add_argument("file", help="vehicle file")
    excitation.add_argument("--out", required=True, help="JSON file to write")
    excitation.set_defaults(handler=_vehicle_file_errors(command_vehicle_excitation))

    linear = commands.add_parser(
        "linearize", help="trim and open-loop modes of the linearized plant",
        description="Find the steady level trim at a thrust, linearize the plant about it (central "
                    "differences of the compiled kernel) and print the trim and the open-loop "
                    "eigenvalues, each with its mode and cause.")
    linear.add_argument("--vehicle", default=None, help="vehicle file (default: the paper's)")
    linear.add_argument("--thrust", type=_positive, default=50.0, help="thrust in N (default 50)")
    linear.add_argument("--json", action="store_true", help="print JSON")
    linear.set_defaults(handler=_vehicle_file_errors(command_linearize))

    lqr = commands.add_parser(
        "design-lqr", help="an LQR controller for a scenario, written into a scenario",
        description="Design an LQR depth and heading controller with python-control for the "
                    "scenario's vehicle (its plant's vehicle file, else the paper's), thrust, fin "
                    "limit and set-points, and write the scenario with DepthHeadingLQR and the "
                    "gains as its controller.")
    lqr.add_argument("scenario", help="base scenario, e.g. scenarios/natural_seaway.toml")
    lqr.add_argument("--out", default=None, help="scenario to write (default SCENARIO_lqr.toml)")
    lqr.set_defaults(handler=_vehicle_file_errors(command_design_lqr))

    run = commands.add_parser("run", help="co-simulate a scenario file",
                              description="Co-simulate a TOML scenario (building the FMUs when "
                                          "missing or older than their sources) and write "
                                          "results.csv, run.json and plot.png.")
    run.add_argument("scenario", help="scenario file, e.g. scenarios/natural_seaway.toml")
    run.add_argument("--out", default=None, help="output folder (default results/SCENARIO)")
    run.add_argument("--fmu-dir", default=None, help="FMU build folder (default build/fmus)")
    run.add_argument("--engine", choices=("fmpy", "libcosim"), default="fmpy",
                     help="co-simulation engine: the uvwaves master on fmpy (default) or Open "
                          "Simulation Platform's libcosim (Jacobi)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--resume", action="store_true",
                     help="continue from the last checkpoint in the output folder (a scenario "
                          "with experiment.checkpoint_every writes them)")
    run.set_defaults(handler=command_run)

    export = commands.add_parser(
        "export-ssp", help="write a scenario as an SSP 1.0 archive",
        description="Write SystemStructure.ssd (components, connectors, connections, parameter "
                    "values) and the FMUs into one .ssp file that uvwaves, libcosim, ecos and "
                    "OMSimulator run.")
    export.add_argument("scenario", help="scenario file")
    export.add_argument("-o", "--output", required=True, help="the .ssp file to write")
    export.add_argument("--fmu-dir", default=None, help="FMU build folder")
    export.set_defaults(handler=command_export_ssp)

    plot = commands.add_parser("plot", help="redraw the plot of a run",
                               description="Plot depth, pitch and heading of a results.csv "
                                           "(set-points from the run.json beside it).")
    plot.add_argument("results", help="results.csv of a run")
    plot.add_argument("--out", default=None, help="PNG file (default plot.png beside the CSV)")
    plot.set_defaults(handler=command_plot)

    figures = commands.add_parser("figures", help="the paper's Figures 3, 4, 5, 7 and 8",
                                  description="Write figure3.png ... figure8.png.")
    figures.add_argument("--out", default="figures", help="output folder (default figures/)")
    figures.add_argument("--fmu-dir", default=None, help="FMU build folder")
    figures.add_argument("--quiet", action="store_true", help="no progress bar")
    figures.set_defaults(handler=command_figures)

    compare = commands.add_parser(
        "compare-controllers", help="RMS depth error of every controller in each case",
        description="Run the regular-wave and natural-seaway scenarios (and the REMUS-class "
                    "vehicle's) with each of the project's controllers; print the RMS depth "
                    "error over t in [20, 60] s.")
    compare.add_argument("--json", action="store_true", help="print one JSON object (metres)")
    compare.add_argument("--out", default="results/compare-controllers",
                         help="folder for the four runs")
    compare.add_argument("--fmu-dir", default=None, help="FMU build folder")
    compare.add_argument("--quiet", action="store_true", help="no progress bars")
    compare.set_defaults(handler=command_compare_controllers)

    simulate = commands.add_parser(
        "simulate", help="run a paper case in process (no FMI)",
        description="Run one of the paper's cases with uvwaves.simulate and write "
                    "results.csv, run.json and plot.png.")
    simulate.add_argument("case", choices=sorted(PAPER_CASES),
                          help="; ".join(f"{k}: {v}" for k, v in PAPER_CASES.items()))
    simulate.add_argument("--out", default=None, help="output folder (default results/CASE)")
    simulate.add_argument("--seed", type=_seed, default=0,
                          help="seed of the random wave phases (default 0)")
    simulate.add_argument("--duration", type=_positive, default=60.0,
                          help="simulated time in s (default 60)")
    simulate.add_argument("--step", type=_positive, default=0.01,
                          help="RK4 step in s (default 0.01)")
    simulate.add_argument("--quiet", action="store_true", help="no progress bar")
    simulate.set_defaults(handler=command_simulate)
    sweep = commands.add_parser(
        "sweep", help="run a sea-state sweep on dask.distributed",
        description="Run every combination of the values a sweep file varies (co-simulations "
                    "of its base scenario) on an embedded LocalCluster or a Dask scheduler; "
                    "write runs.csv (and runs.parquet) with one row of metrics per run.")
    sweep.add_argument("sweep", help="sweep file, e.g. sweeps/operability.toml")
    sweep.add_argument("--scheduler", default=None,
                       help="address of a running Dask scheduler (default: embedded cluster)")
    sweep.add_argument("--workers", type=int, default=None,
                       help="worker processes of the embedded cluster (default: one per core)")
    sweep.add_argument("--out", default=None, help="output folder (default results/SWEEP)")
    sweep.add_argument("--resume", action="store_true", help="run only the runs not yet in runs.csv")
    sweep.add_argument("--fmu-dir", default=None, help="FMU build folder")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.set_defaults(handler=command_sweep)

    operability = commands.add_parser(
        "operability", help="plot RMS depth error and broaching against wind speed",
        description="Plot a sweep's RMS depth error (median and 10-90 %% band over seeds) "
                    "against wind speed, one curve per controller, and the fraction of runs "
                    "that broached.")
    operability.add_argument("runs", help="runs.parquet or runs.csv of a sweep")
    operability.add_argument("--out", default=None, help="PNG file (default operability.png)")
    operability.add_argument("--json", action="store_true", help="print the figures as JSON")
    operability.set_defaults(handler=command_operability)

    bench = commands.add_parser(
        "bench", help="measure what a step costs (right-hand side, co-simulation, memory)",
        description="Measure, in one run, the right-hand-side cost, real-time factors of the "
                    "monolithic and co-simulated natural seaway, the master's floor, the cost "
                    "of 1000 waves, start-up and peak memory (medians after a warm-up).")
    bench.add_argument("--json", action="store_true", help="print one JSON object")
    bench.add_argument("--repeats", type=int, default=3, help="runs per figure (default 3)")
    bench.set_defaults(handler=command_bench)

    verify = commands.add_parser(
        "verify", help="print the physics checks with their measured figures",
        description="Run the model against theory (invariants, limits, convergence, the "
                    "cylinder check, the paper scenario) and print what was measured.")
    verify.add_argument("--json", action="store_true", help="one JSON object instead of a table")
    verify.set_defaults(handler=command_verify)
    return parser


def main(argv=None):
    """Entry point of the ``uvwaves`` console script."""
    arguments = build_parser().parse_args(argv)
    try:
        return arguments.handler(arguments)
    except ScenarioError as error:
        print(f"uvwaves: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("uvwaves: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
