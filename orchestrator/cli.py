"""The ``uvwaves`` command line.

``uvwaves simulate CASE`` runs one of the paper's cases in process with
:func:`uvwaves.simulate` (no FMI) and writes ``results.csv``, ``run.json``
and ``plot.png``.
"""

import argparse
import json
import math
import pathlib
import sys
import time

import numpy as np
from tqdm import tqdm

import uvwaves
from uvwaves.control import depth_guidance

from .plots import plot_depth_pitch_heading
from .results import package_versions, write_csv, write_run_record

#: The paper's three cases (Section IV and PHYSICS.md §3.1, §7.4).
PAPER_CASES = {
    "calm_water": "still water",
    "regular_wave": "one plane progressive wave, A = 0.7396 m, omega = 0.8603 rad/s (Fig. 7)",
    "natural_seaway": "Pierson-Moskowitz, U = 10 m/s, 15 waves on [0.6, 2] rad/s (Fig. 8)",
}

STATE_UNITS = (("x", "m"), ("y", "m"), ("z", "m"), ("u", "m/s"), ("v", "m/s"), ("w", "m/s"),
               ("p", "rad/s"), ("q", "rad/s"), ("r", "rad/s"))


def paper_seaway(case, seed):
    """The seaway of a paper case."""
    if case == "calm_water":
        return uvwaves.Seaway.calm()
    if case == "regular_wave":
        return uvwaves.Seaway.regular(0.7396, 0.8603)
    return uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, omega_min=0.6, omega_max=2.0,
                                            seed=seed)


def _columns(result):
    columns = {"time": (result.time, "s")}
    euler = result.euler
    for name, unit in STATE_UNITS[:3]:
        columns[name] = (getattr(result, name), unit)
    for index, name in enumerate(("phi", "theta", "psi")):
        columns[name] = (euler[:, index], "rad")
    for name, unit in STATE_UNITS[3:]:
        columns[name] = (getattr(result, name), unit)
    for index, (name, unit) in enumerate((("thrust", "N"), ("fin_pitch_moment", "N.m"),
                                          ("fin_yaw_moment", "N.m"))):
        columns[name] = (result.control[:, index], unit)
    return columns


def command_simulate(arguments):
    """Run a paper case monolithically; returns the process exit code."""
    out = pathlib.Path(arguments.out)
    out.mkdir(parents=True, exist_ok=True)
    controller = uvwaves.DepthHeadingPD()
    seaway = paper_seaway(arguments.case, arguments.seed)
    n_steps = max(1, round(arguments.duration / arguments.step))
    started = time.perf_counter()
    with tqdm(total=n_steps, unit="step", desc=arguments.case, disable=arguments.quiet,
              mininterval=0.5) as bar:
        def progress(done, total):
            if done % 100 == 0 or done == total:
                bar.update(done - bar.n)
        try:
            result = uvwaves.simulate(seaway=seaway, controller=controller,
                                      duration=arguments.duration, step=arguments.step,
                                      progress=progress)
        except uvwaves.SimulationError as error:
            result = error.result
    wall_time = time.perf_counter() - started

    write_csv(out / "results.csv", _columns(result))
    write_run_record(out / "run.json", {
        "case": arguments.case, "description": PAPER_CASES[arguments.case],
        "engine": "uvwaves.simulate (monolithic, continuous control)",
        "seed": arguments.seed, "duration_s": arguments.duration, "step_s": arguments.step,
        "significant_wave_height_m": seaway.significant_wave_height,
        "status": result.status, "wall_time_s": wall_time,
        "versions": package_versions(),
    })
    pitch_setpoint = np.array([depth_guidance(z, controller.depth_setpoint, controller.look_ahead,
                                              controller.vehicle_length) for z in result.z])
    plot_depth_pitch_heading(out / "plot.png", result.time, result.z, result.theta, result.psi,
                             controller.depth_setpoint, pitch_setpoint,
                             controller.heading_setpoint,
                             title=f"{arguments.case.replace('_', ' ')}: {PAPER_CASES[arguments.case]}")
    if result.status != "ok":
        print(f"uvwaves: run stopped: {result.status}; partial results in {out}", file=sys.stderr)
        return 1
    half = result.time[-1] / 2
    settled = result.z[result.time >= half]
    print(f"{arguments.case}: {result.time[-1]:.1f} s simulated in {wall_time:.1f} s; "
          f"depth after {half:.0f} s in [{settled.min():.3f}, {settled.max():.3f}] m; "
          f"results in {out}/")
    return 0


def verification_figures():
    """The headline checks of the physics, as (name, measured, requirement) rows."""
    from uvwaves import verification

    rows = []
    for name, drift in verification.kirchhoff_drifts().items():
        rows.append((f"Kirchhoff limit, 100 s: relative drift of {name}", drift, "< 1e-9"))
    restoring = verification.restoring_drifts()
    rows.append(("restoring only, 100 s: relative drift of E + U",
                 restoring["energy_plus_potential"], "< 1e-9"))
    for heading in (0.0, 0.7):
        rows.append((f"single wave (heading {heading} rad), 60 s: Jacobi integral drift",
                     verification.jacobi_drift(heading)[0], "< 1e-9"))
    rows.append(("neutral body vs fluid particle after 40 s [m]",
                 verification.fluid_following_error()[0], "< 1e-6"))
    orders = verification.rk4_orders()[1]
    rows.append(("RK4 observed orders (h = 0.04/0.02, 0.02/0.01)",
                 ", ".join(f"{order:.3f}" for order in orders), "4 +- 0.3"))
    cylinder = verification.cylinder_agreement()
    rows.append(("cylinder (paper case): first-harmonic relative difference",
                 cylinder["first_harmonic_rel"], "< 1e-6"))
    rows.append(("cylinder: mean-force ratio model/exact vs ka/I1(2ka)",
                 f"{cylinder['mean_ratio']:.9f} vs {cylinder['mean_ratio_theory']:.9f}",
                 "equal to 1e-6"))
    controller = uvwaves.DepthHeadingPD()
    for case in PAPER_CASES:
        result = uvwaves.simulate(seaway=paper_seaway(case, 0), controller=controller,
                                  duration=60.0, step=0.01)
        depth = result.z[result.time >= 15.0]
        heading = np.degrees(result.psi[result.time >= 30.0])
        rows.append((f"{case}: depth range for t >= 15 s [m]",
                     f"[{depth.min():.4f}, {depth.max():.4f}]", "bounded about 10"))
        rows.append((f"{case}: heading range for t >= 30 s [deg]",
                     f"[{heading.min():.4f}, {heading.max():.4f}]", "within 0.5 of 10"))
    return rows


def command_verify(arguments):
    """Print the verification figures; returns the process exit code."""
    rows = verification_figures()
    if arguments.json:
        print(json.dumps({name: measured for name, measured, _ in rows}, indent=2))
        return 0
    width = max(len(name) for name, _, _ in rows)
    for name, measured, requirement in rows:
        shown = f"{measured:.3g}" if isinstance(measured, float) else measured
        print(f"{name:<{width}}  {shown:>28}  ({requirement})")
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
        prog="uvwaves", description="An underwater vehicle in ocean waves (Battista & Woolsey).")
    parser.add_argument("--version", action="version", version=f"uvwaves {uvwaves.__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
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
    if getattr(arguments, "out", "") is None:
        arguments.out = str(pathlib.Path("results") / arguments.case)
    try:
        return arguments.handler(arguments)
    except KeyboardInterrupt:
        print("uvwaves: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
