"""The ``uvwaves`` command line: it parses and dispatches; each command's
work is a function in the module of its topic, named in :data:`COMMANDS`
(``module:function``), called with the command's options as keywords.

===============================  ==========================================================
``build``                        the FMUs into the build folder (``--vehicle FILE``: a plant
                                 for it; ``fmus``)
``scenarios``                    the shipped scenarios, sweeps and vehicles (``project``)
``vehicle compute FILE``         hull coefficients of a vehicle file by BEM (``bem``)
``vehicle surface FILE``         added mass and wave damping near the surface (``bem``)
``vehicle excitation FILE``      BEM wave excitation on the fixed hull (``bem``)
``linearize``                    the trim and named open-loop modes (``design``)
``design-lqr SCENARIO``          an LQR controller written into a scenario (``design``)
``run SCENARIO``                 co-simulate a scenario or SSP file (``run``)
``export-ssp SCENARIO``          the scenario as an SSP 1.0 archive (``systems``)
``plot RESULTS.csv``             redraw the plot of a run (``plots``)
``figures``                      the paper's figures and the near-surface one (``figures``)
``cross-check``                  the FMI cross-check files of every FMU (``crosscheck``)
``compare-controllers``          RMS depth error of every controller in each case (``compare``)
``simulate CASE``                a paper case in process, no FMI (``monolithic``)
``sweep SWEEP``                  a sea-state sweep on dask.distributed (``sweep``)
``operability RUNS``             a sweep's RMS depth error against what it varies (``sweep``)
``bench``                        what a step costs (``bench``)
``verify``                       the physics checks with their figures (``verify``)
===============================  ==========================================================

Errors in what the user gave (a scenario, an argument) end with one line on
stderr and exit status 2; a run that stops early exits with status 1.
"""

import argparse
import importlib
import math
import pathlib
import sys
from typing import NamedTuple

from uvwaves.kernel.levels import CpuLevelError

from .studies.monolithic import PAPER_CASES
from .project import shipped
from .cosim.results import package_versions
from .cosim.scenario import ScenarioError

__all__ = ["COMMANDS", "build_parser", "main"]


def _positive(text):
    value = float(text)
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be a finite number > 0")
    return value


def _shipped(kind):
    """An argument type: a file, or the name of a shipped ``kind`` file
    (``natural_seaway`` for scenarios/natural_seaway.toml) where no file has
    that name."""
    def file_or_name(text):
        path = pathlib.Path(text)
        found = None if path.exists() else shipped(kind, text)
        return str(found or path)
    file_or_name.__name__ = f"{kind} file or shipped name"
    return file_or_name


def _seed(text):
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be a whole number >= 0")
    return value


def _comparison_case(text):
    from .studies.compare import CASES   # on use: the studies load scenario files
    if text not in CASES:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: must be one of "
                                         f"{', '.join(CASES)}")
    return text


def option(*flags, **settings):
    """An argument of a command: ``add_argument``'s flags and settings."""
    return flags, settings


class Command(NamedTuple):
    """A command: its handler (``module:function`` of this package), its
    one-line help, its description and its options; ``vehicle_file`` when a
    bad vehicle file (or a missing capytaine) is the user's error."""

    handler: str
    help: str
    description: str
    options: tuple = ()
    vehicle_file: bool = False


FMU_DIR = option("--fmu-dir", default=None, help="FMU build folder (default build/fmus)")
QUIET = option("--quiet", action="store_true", help="no progress bar")


def _json(text):
    return option("--json", dest="json_output", action="store_true", help=text)


#: Every command: name -> Command (or, for ``vehicle``, its subcommands).
COMMANDS = {
    "build": Command(
        "toolchain.fmus:build_command", "build the FMUs",
        "Build the plant, the controller FMUs and the C controller (FMI 2.0 co-simulation; 3.0 "
        "too with --fmi 3).", (
            option("--dest", default=None, help="output folder (default: the FMU build folder, "
                                                "build/fmus or $UVWAVES_FMU_DIR)"),
            option("--fmi", type=int, choices=(2, 3), default=2,
                   help="2: FMI 2.0 (default); 3: FMI 3.0 as well, into DEST/fmi3/"),
            option("--vehicle", default=None, type=_shipped("vehicle"),
                   help="build only a plant FMU, for this vehicle file (named after it) or "
                        "shipped vehicle (remus100)")),
        vehicle_file=True),
    "scenarios": Command(
        "project:shipped_command", "list the shipped scenarios, sweeps and vehicles",
        "List the scenario, sweep and vehicle files that come with uvwaves, by the names "
        "run, sweep and build --vehicle take, with their titles.", ()),
    "vehicle": ("vehicle files: compute hull coefficients", "Vehicle files (the TOML files in vehicles/).", {
        "compute": Command(
            "studies.bem:compute_command", "hull coefficients by BEM",
            "Mesh the hull, compute its displaced volume and unbounded-fluid added mass with "
            "capytaine at two mesh sizes (printed side by side, extrapolated), and write them "
            "to the coefficients file the vehicle file names.",
            (option("file", help="vehicle file, e.g. vehicles/remus100.toml"),),
            vehicle_file=True),
        "excitation": Command(
            "studies.bem:excitation_command", "BEM wave excitation on the fixed hull (minutes), as JSON",
            "capytaine's Froude-Krylov + diffraction force on the fixed hull at 10 m and 2 m "
            "depth, headings 0, 45, 90 deg, omega 0.6-2 rad/s, per metre of wave amplitude: "
            "the data the strip model's tests compare with.",
            (option("file", help="vehicle file"),
             option("--out", required=True, help="JSON file to write")), vehicle_file=True),
        "surface": Command(
            "studies.bem:surface_command", "added mass and wave damping near the surface (minutes)",
            "capytaine's added mass and radiation damping of the level hull at 18 CB "
            "submergences from half out of the water to 17 half heights down, each mode at the "
            "floating hull's natural frequency (1 % reserve), on two meshes extrapolated; written "
            "dimensionless: for an ellipsoid as the module uvwaves.ellipsoid_surface_table, which "
            "every ellipsoid takes, for a Myring hull into its hull-coefficients file.",
            (option("file", help="vehicle file, e.g. vehicles/paper_ellipsoid.toml"),
             option("--out", default=None, help="module file to write (default: the package's)")),
            vehicle_file=True),
        "rao": Command(
            "studies.seakeeping:rao_command", "the floating vehicle's heave and pitch in waves against BEM (minutes)",
            "Float the vehicle with 1 % reserve buoyancy (its mass set so that its buoyancy is "
            "rho g times its wetted volume) at zero speed in regular head waves of 3 mm, and "
            "print its heave and pitch per metre of wave from the plant's time domain against "
            "capytaine's frequency-domain response of its wetted hull (docs/theory.rst §17).",
            (option("file", help="vehicle file, e.g. vehicles/paper_ellipsoid.toml"),
             option("--omega", dest="frequencies", type=_positive, action="append",
                    help="wave frequency in rad/s (repeatable; default 0.5, 1, 1.9, 2.8, 3)"),
             option("--forcing", dest="wave_forcing", choices=("point", "strip"),
                    default="strip", help="the wave forcing model (default strip)"),
             _json("print JSON")),
            vehicle_file=True)}),
    "linearize": Command(
        "studies.controller_design:linearize_command", "trim and open-loop modes of the linearized plant",
        "Find the steady level trim at a thrust, linearize the plant about it (central "
        "differences of the compiled kernel) and print the trim and the open-loop eigenvalues, "
        "each with its mode and cause.", (
            option("--vehicle", default=None, help="vehicle file (default: the paper's)"),
            option("--thrust", type=_positive, default=50.0, help="thrust in N (default 50)"),
            option("--fins", choices=("moments", "angles", "actuators"), default="moments",
                   help="what the fins take: the paper's moments (default), angles (their lift "
                        "in the model), or angles behind the Actuators FMU's default servos "
                        "(their states in the model)"),
            _json("print JSON")), vehicle_file=True),
    "design-lqr": Command(
        "studies.controller_design:design_lqr_command", "an LQR controller for a scenario, written into a scenario",
        "Design an LQR depth and heading controller with python-control for the scenario's "
        "vehicle (its plant's vehicle file, else the paper's), thrust, fin limit, set-points "
        "and actuators (an actuators instance: the servos' states in the model), and write the scenario with DepthHeadingLQR and the gains as its "
        "controller.", (
            option("scenario", type=_shipped("scenario"),
                   help="base scenario, e.g. scenarios/natural_seaway.toml, or a shipped name"),
            option("--out", default=None, help="scenario to write (default SCENARIO_lqr.toml)")),
        vehicle_file=True),
    "run": Command(
        "cosim.run:run_command", "co-simulate a scenario file",
        "Co-simulate a TOML scenario or an SSP file (building the FMUs when missing or older "
        "than their sources) and write results.csv, run.json and plot.png.", (
            option("scenario", type=_shipped("scenario"),
                   help="scenario file, e.g. scenarios/natural_seaway.toml, or a shipped "
                        "scenario's name (natural_seaway; uvwaves scenarios lists them)"),
            option("--out", default=None, help="output folder (default results/SCENARIO)"),
            FMU_DIR,
            option("--engine", choices=("fmpy", "libcosim"), default="fmpy",
                   help="co-simulation engine: the uvwaves master on fmpy (default) or Open "
                        "Simulation Platform's libcosim (Jacobi)"),
            option("--step-loop", choices=("auto", "compiled", "python"), default="auto",
                   help="who runs the fmpy master's steps: compiled (C, the same results bit "
                        "for bit), python (the reference), or auto (compiled where it can: a C "
                        "compiler here, Real connections)"),
            option("--real-time", type=_positive, default=None, metavar="FACTOR",
                   help="pace the steps to the wall clock at this real-time factor (1: real "
                        "time, 10: ten times faster), from the first step; run.json reports "
                        "the late steps (default: the scenario's experiment.real_time, else "
                        "as fast as it goes)"),
            option("--no-plot", action="store_true",
                   help="write results.csv and run.json only: no plot.png, and no import of "
                        "matplotlib"),
            QUIET,
            option("--resume", action="store_true",
                   help="continue from the last checkpoint in the output folder (a scenario "
                        "with experiment.checkpoint_every writes them)"))),
    "export-ssp": Command(
        "cosim.systems:export_command", "write a scenario as an SSP 1.0 archive",
        "Write SystemStructure.ssd (components, connectors, connections, parameter values) and "
        "the FMUs into one .ssp file that uvwaves, libcosim, ecos and OMSimulator run.", (
            option("scenario", help="scenario file"),
            option("-o", "--output", required=True, help="the .ssp file to write"), FMU_DIR,
            option("--model-exchange", action="append", metavar="INSTANCE",
                   help="integrate this instance (the plant) as Model Exchange in OMSimulator: "
                        "it goes into a system of its own with OMSimulator's variable-step "
                        "solver (repeatable); such an archive is for OMSimulator, not for "
                        "uvwaves run"))),
    "plot": Command(
        "cosim.plots:plot_command", "redraw the plot of a run",
        "Plot depth, pitch and heading of a results.csv (set-points from the run.json beside "
        "it).", (option("results", help="results.csv of a run"),
                 option("--out", default=None, help="PNG file (default plot.png beside the CSV)"))),
    "figures": Command(
        "studies.figures:figures_command", "the paper's Figures 3, 4, 5, 7 and 8 and the near-surface one",
        "Write figure3.png ... figure8.png and near_surface.png.", (
            option("--out", default="figures", help="output folder (default figures/)"),
            FMU_DIR, QUIET)),
    "cross-check": Command(
        "studies.crosscheck:cross_check_command", "the FMI cross-check files of every FMU",
        "Write, for every FMU the project builds, the FMI Cross-Check files: the FMU, its "
        "inputs (_in.csv), fmpy's reference result (_ref.csv, at most 10 outputs) and the run's "
        "options (_ref.opt), in the cross-check's layout fmus/2.0/cs/linux64/uvwaves/VERSION/.", (
            option("--out", default="cross-check", help="output folder (default cross-check/)"),
            FMU_DIR)),
    "compare-controllers": Command(
        "studies.compare:compare_command", "RMS depth error of every controller in each case",
        "Run the regular-wave, natural-seaway, REMUS-class and near-surface scenarios with each "
        "of the project's controllers (near the surface with the point and the strip model); "
        "print the RMS depth error over t in [20, 60] s.", (
            _json("print one JSON object (metres)"),
            option("--case", dest="cases", action="append", type=_comparison_case,
                   metavar="CASE", help="run only this case (repeatable; default every case)"),
            option("--out", default="results/compare-controllers",
                   help="folder for the runs (their results.csv and run.json, no plots: "
                        "`uvwaves plot` draws one)"),
            FMU_DIR, option("--quiet", action="store_true", help="no progress bars"))),
    "simulate": Command(
        "studies.monolithic:simulate_command", "run a paper case in process (no FMI)",
        "Run one of the paper's cases with uvwaves.simulate and write results.csv, run.json "
        "and plot.png.", (
            option("case", choices=sorted(PAPER_CASES),
                   help="; ".join(f"{k}: {v}" for k, v in PAPER_CASES.items())),
            option("--out", default=None, help="output folder (default results/CASE_monolithic)"),
            option("--seed", type=_seed, default=0,
                   help="seed of the random wave phases (default 0)"),
            option("--duration", type=_positive, default=60.0,
                   help="simulated time in s (default 60)"),
            option("--step", type=_positive, default=0.01, help="RK4 step in s (default 0.01)"),
            QUIET)),
    "sweep": Command(
        "studies.sweep:sweep_command", "run a sea-state sweep on dask.distributed",
        "Run every combination of the values a sweep file varies (co-simulations of its base "
        "scenario) on an embedded LocalCluster or a Dask scheduler; write runs.csv (and "
        "runs.parquet) with one row of metrics per run.", (
            option("sweep", type=_shipped("sweep"),
                   help="sweep file, e.g. sweeps/operability.toml, or a shipped name"),
            option("--scheduler", default=None,
                   help="address of a running Dask scheduler (default: embedded cluster)"),
            option("--workers", type=int, default=None,
                   help="worker processes of the embedded cluster (default: one per core)"),
            option("--out", default=None, help="output folder (default results/SWEEP)"),
            option("--resume", action="store_true", help="run only the runs not yet in runs.csv"),
            FMU_DIR, QUIET)),
    "operability": Command(
        "studies.sweep:operability_command",
        "plot RMS depth error and the time broached against what a sweep varies (wind or current speed, "
        "Hs, depth sensor noise)",
        "Plot a sweep's RMS depth error (median and 10-90 % band over seeds) against the "
        "quantity it varies, one curve per controller, and the fraction of the time the hull "
        "broke the surface.", (
            option("runs", help="runs.parquet or runs.csv of a sweep"),
            option("--out", default=None, help="PNG file (default operability.png)"),
            _json("print the figures as JSON"))),
    "bench": Command(
        "studies.bench:bench_command", "measure what a step costs (right-hand side, co-simulation, memory)",
        "Measure, in one run, the right-hand-side cost, real-time factors of the monolithic and "
        "co-simulated natural seaway, the master's floor, the cost of 1000 waves, start-up and "
        "peak memory (medians after a warm-up).", (
            _json("print one JSON object"),
            option("--repeats", type=int, default=3, help="runs per figure (default 3)"),
            option("--omsimulator", default=None, metavar="PROGRAM",
                   help="OMSimulator, to time the main command beside it (default: "
                        "OMSimulator on the PATH; without it those figures are left out)"))),
    "verify": Command(
        "studies.verify:verify_command", "print the physics checks with their measured figures",
        "Run the model against theory (invariants, limits, convergence, the cylinder check, the "
        "paper scenario) and print what was measured.",
        (_json("one JSON object instead of a table"),)),
}


def _add(commands, name, command):
    if isinstance(command, Command):
        parser = commands.add_parser(name, help=command.help, description=command.description)
        for flags, settings in command.options:
            parser.add_argument(*flags, **settings)
        parser.set_defaults(command_spec=command)
        return
    help_text, description, subcommands = command
    parser = commands.add_parser(name, help=help_text, description=description)
    nested = parser.add_subparsers(dest=f"{name}_command", required=True)
    for subname, subcommand in subcommands.items():
        _add(nested, subname, subcommand)


def build_parser():
    """The argument parser of every command in :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(
        prog="uvwaves", description="An underwater vehicle in ocean waves (Battista & Woolsey), "
                                    "as FMI co-simulation components.")
    parser.add_argument("--version", action="version",
                        version=f"uvwaves {package_versions(('uvwaves',))['uvwaves']}")
    commands = parser.add_subparsers(dest="command", required=True)
    for name, command in COMMANDS.items():
        _add(commands, name, command)
    return parser


def _dispatch(arguments):
    """Call the command's handler with its options as keywords."""
    command = arguments.command_spec
    module, function = command.handler.split(":")
    handler = getattr(importlib.import_module(f".{module}", __package__), function)
    options = {name: value for name, value in vars(arguments).items()
               if name != "command_spec" and not name.endswith("command")}
    if not command.vehicle_file:
        return handler(**options)
    from uvwaves.vehicle_file import VehicleFileError
    try:
        return handler(**options)
    except (VehicleFileError, ImportError) as error:
        print(f"uvwaves: {error}", file=sys.stderr)
        return 2


def main(argv=None):
    """Entry point of the ``uvwaves`` console script."""
    arguments = build_parser().parse_args(argv)
    try:
        return _dispatch(arguments)
    except (ScenarioError, CpuLevelError) as error:   # the user's file, or environment
        print(f"uvwaves: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("uvwaves: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
