"""The paper's cases run in process with :func:`uvwaves.simulate` (no FMI):
``uvwaves simulate CASE`` writes the same files as a co-simulation
(``results.csv``, ``run.json``, ``plot.png``)."""

import pathlib
import sys
import time

import numpy as np

from ..cosim.progress import StepProgress
from ..cosim.results import package_versions, write_csv, write_run_record

__all__ = ["simulate_command", "PAPER_CASES", "paper_seaway", "simulate_case"]

#: The paper's three cases (Section IV and docs/theory.rst §3.1, §7.4).
PAPER_CASES = {
    "calm_water": "still water",
    "regular_wave": "one plane progressive wave, A = 0.7396 m, omega = 0.8603 rad/s (Fig. 7)",
    "natural_seaway": "Pierson-Moskowitz, U = 10 m/s, 15 waves on [0.6, 2] rad/s (Fig. 8)",
}

_STATE_UNITS = (("x", "m"), ("y", "m"), ("z", "m"), ("u", "m/s"), ("v", "m/s"), ("w", "m/s"),
                ("p", "rad/s"), ("q", "rad/s"), ("r", "rad/s"))


def paper_seaway(case, seed):
    """The seaway of a paper case."""
    import uvwaves   # the physics only where a command needs it: start-up of the others
    if case == "calm_water":
        return uvwaves.Seaway.calm()
    if case == "regular_wave":
        return uvwaves.Seaway.regular(0.7396, 0.8603)
    return uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, omega_min=0.6, omega_max=2.0,
                                            seed=seed)


def _columns(result):
    columns = {"time": (result.time, "s")}
    euler = result.euler
    for name, unit in _STATE_UNITS[:3]:
        columns[name] = (getattr(result, name), unit)
    for index, name in enumerate(("phi", "theta", "psi")):
        columns[name] = (euler[:, index], "rad")
    for name, unit in _STATE_UNITS[3:]:
        columns[name] = (getattr(result, name), unit)
    for index, (name, unit) in enumerate((("thrust", "N"), ("fin_pitch_moment", "N.m"),
                                          ("fin_yaw_moment", "N.m"))):
        columns[name] = (result.control[:, index], unit)
    return columns


def simulate_case(case, out, seed=0, duration=60.0, step=0.01, progress=None):
    """Run the paper case ``case`` with the paper's PD controller into the
    folder ``out``; returns ``(result, wall time [s])`` (a stopped run's
    partial result, its status not "ok")."""
    import uvwaves
    from uvwaves.control import depth_guidance

    from ..cosim.plots import plot_depth_pitch_heading
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    controller = uvwaves.DepthHeadingPD()
    seaway = paper_seaway(case, seed)
    started = time.perf_counter()
    try:
        result = uvwaves.simulate(seaway=seaway, controller=controller, duration=duration,
                                  step=step, progress=progress)
    except uvwaves.SimulationError as error:
        result = error.result
    wall_time = time.perf_counter() - started
    write_csv(out / "results.csv", _columns(result))
    write_run_record(out / "run.json", {
        "case": case, "description": PAPER_CASES[case],
        "engine": "uvwaves.simulate (monolithic, continuous control)",
        "seed": seed, "duration_s": duration, "step_s": step,
        "significant_wave_height_m": seaway.significant_wave_height,
        "status": result.status, "wall_time_s": wall_time,
        "versions": package_versions(),
    })
    pitch_setpoint = np.array([depth_guidance(z, controller.depth_setpoint, controller.look_ahead,
                                              controller.vehicle_length) for z in result.z])
    plot_depth_pitch_heading(out / "plot.png", result.time, result.z, result.theta, result.psi,
                             controller.depth_setpoint, pitch_setpoint,
                             controller.heading_setpoint,
                             title=f"{case.replace('_', ' ')}: {PAPER_CASES[case]}")
    return result, wall_time


def simulate_command(case, out=None, seed=0, duration=60.0, step=0.01, quiet=False):
    """``uvwaves simulate``: a paper case in process with a progress bar;
    returns the exit status (1: the run stopped early)."""
    out = pathlib.Path(out or pathlib.Path("results") / f"{case}_monolithic")
    with StepProgress(case, quiet, keep=True) as progress:
        result, wall_time = simulate_case(case, out, seed, duration, step, progress)
    if result.status != "ok":
        print(f"uvwaves: run stopped: {result.status}; partial results in {out}", file=sys.stderr)
        return 1
    half = result.time[-1] / 2
    settled = result.z[result.time >= half]
    print(f"{case}: {result.time[-1]:.1f} s simulated in {wall_time:.1f} s; "
          f"depth after {half:.0f} s in [{settled.min():.3f}, {settled.max():.3f}] m; "
          f"results in {out}/")
    return 0
