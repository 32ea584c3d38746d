"""The paper's figures: 3 (cylinder check), 4 (spectra), 5 (free surface), 7 and 8 (runs),
and the near-surface run with both models of the wave forcing.

Figures 7 and 8 and the near-surface figure are co-simulations of the
shipped scenarios, through the FMUs, exactly as ``uvwaves run`` does them.
"""

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uvwaves.cylinder import CylinderInWave  # noqa: E402
from uvwaves.waves import Seaway, pierson_moskowitz  # noqa: E402

from ..project import SCENARIOS  # noqa: E402
from ..cosim.run import run_scenario  # noqa: E402

__all__ = ["figures_command", "figure3", "figure4", "figure5", "near_surface_figure", "write_figures", "SCENARIOS"]


def figure3(path, case=None):
    """Force on a fixed cylinder in a wave: exact potential flow against the model.

    Forces are shown as coefficients ``F / (rho g A 2a)`` per unit length
    (the paper does not give its normalisation), in ``i1``, ``i3`` and
    magnitude, over two wave periods of the paper's case.
    """
    case = case or CylinderInWave()
    times, exact, model = case.time_series(n_periods=2.0, n_samples=240)
    scale = case.rho * case.gravity * case.amplitude * 2.0 * case.radius
    figure, axes = plt.subplots(3, 1, figsize=(8.0, 7.5), sharex=True, constrained_layout=True)
    series = ((exact[:, 0], model[:, 0], r"$C_{x}$ ($i_1$)"),
              (exact[:, 1], model[:, 1], r"$C_{z}$ ($i_3$, down)"),
              (np.linalg.norm(exact, axis=1), np.linalg.norm(model, axis=1), r"$|C|$"))
    for axis, (a, b, label) in zip(axes, series):
        axis.plot(times, a / scale, color="black", linewidth=2.2, label="exact potential flow")
        axis.plot(times, b / scale, color="tab:orange", linestyle="--", linewidth=1.4,
                  label="model, eq. (3)")
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize="small")
    axes[2].set_xlabel("time t [s]")
    axes[0].set_title(f"Fixed cylinder in a plane progressive wave, force coefficients "
                      f"F / (ρ g A 2a)\na = {case.radius} m, h = {case.depth} m, "
                      f"A = {case.amplitude} m, ω = {case.frequency} rad/s, "
                      f"ka = {case.wavenumber * case.radius:.4f}", fontsize="medium")
    figure.savefig(path, dpi=120)
    plt.close(figure)


def figure4(path, wind_speeds=(5.0, 10.0, 15.0, 20.0)):
    """The Pierson-Moskowitz spectrum (eq. 6) for several wind speeds."""
    omega = np.linspace(0.2, 3.0, 600)
    figure, axis = plt.subplots(figsize=(8.0, 4.8), constrained_layout=True)
    for speed in wind_speeds:
        axis.plot(omega, pierson_moskowitz(omega, speed), label=f"U = {speed:g} m/s")
    axis.set_xlabel("frequency ω [rad/s]")
    axis.set_ylabel("S(ω) [m² s]")
    axis.set_title("Pierson–Moskowitz spectrum, eq. (6)")
    axis.grid(True, alpha=0.3)
    axis.legend()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def figure5(path, seed=0):
    """The free surface of the paper's natural seaway (U = 10 m/s, 15 waves)."""
    seaway = Seaway.pierson_moskowitz(10.0, n_waves=15, omega_min=0.6, omega_max=2.0, seed=seed)
    x = np.linspace(0.0, 200.0, 401)
    t = np.linspace(0.0, 60.0, 301)
    elevation = np.array([seaway.elevation(x, 0.0, time) for time in t])
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8.0, 7.0), constrained_layout=True,
                                         gridspec_kw={"height_ratios": (1, 2)})
    top.plot(x, elevation[0], color="tab:blue")
    top.set_xlabel("x [m] (direction of travel)")
    top.set_ylabel("η [m]")
    top.set_title(f"Free surface, Pierson–Moskowitz U = 10 m/s, 15 waves on [0.6, 2] rad/s, "
                  f"seed {seed} (Hs = {seaway.significant_wave_height:.3f} m)", fontsize="medium")
    top.grid(True, alpha=0.3)
    image = bottom.pcolormesh(x, t, elevation, cmap="RdBu_r", shading="auto",
                              vmin=-np.max(np.abs(elevation)), vmax=np.max(np.abs(elevation)))
    bottom.set_xlabel("x [m]")
    bottom.set_ylabel("time t [s]")
    figure.colorbar(image, ax=bottom, label="elevation η [m] (positive up)")
    figure.savefig(path, dpi=120)
    plt.close(figure)


def near_surface_figure(path, out, fmu_directory=None, progress=None):
    """Depth and pitch of the near-surface scenario with the point and the strip
    model of the wave forcing, and their differences; returns the two runs'
    RMS depth and pitch differences over t >= 20 s [m, rad]."""
    from ..cosim.scenario import load_scenario
    runs = {}
    for forcing, label in ((0, "point"), (1, "strip")):
        scenario = load_scenario(SCENARIOS / "near_surface.toml").with_overrides(
            parameters={"plant.wave_forcing": forcing})
        outcome = run_scenario(scenario, out / f"near_surface_{label}", fmu_directory, progress,
                               plot=False)
        if not outcome.ok:
            raise RuntimeError(f"the near-surface run ({label} model) stopped: {outcome.message}")
        runs[label] = outcome.results()[0]
    time = runs["point"]["time"]
    late = time >= 20.0
    figure, axes = plt.subplots(4, 1, figsize=(8.0, 9.0), sharex=True)
    depth_difference = runs["strip"]["plant.z"] - runs["point"]["plant.z"]
    pitch_difference = np.degrees(runs["strip"]["plant.theta"] - runs["point"]["plant.theta"])
    for label, style in (("point", "-"), ("strip", "--")):
        axes[0].plot(time, runs[label]["plant.z"], style, label=f"{label} model")
        axes[1].plot(time, np.degrees(runs[label]["plant.theta"]), style, label=f"{label} model")
    axes[2].plot(time, depth_difference, color="tab:red")
    axes[3].plot(time, pitch_difference, color="tab:red")
    axes[0].invert_yaxis()
    for axis, label in zip(axes, ("depth z [m]", "pitch θ [deg]", "z strip − point [m]",
                                  "θ strip − point [deg]")):
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize="small")
    axes[1].legend(loc="upper right", fontsize="small")
    axes[3].set_xlabel("time t [s]")
    rms = (float(np.sqrt(np.mean(depth_difference[late] ** 2))),
           float(np.sqrt(np.mean(np.radians(pitch_difference[late]) ** 2))))
    axes[0].set_title(f"3 m depth in the paper's natural seaway, PD: the point and the strip model"
                      f"\nRMS difference from 20 s: depth {100 * rms[0]:.1f} cm, pitch "
                      f"{np.degrees(rms[1]):.2f} deg", fontsize="medium")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return rms


def write_figures(out, progress=None, fmu_directory=None):
    """Write figure3.png ... figure8.png and near_surface.png into ``out``;
    returns their paths."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for number, make in ((3, figure3), (4, figure4), (5, figure5)):
        paths[number] = out / f"figure{number}.png"
        make(paths[number])
    for number, name in ((7, "regular_wave"), (8, "natural_seaway")):
        outcome = run_scenario(SCENARIOS / f"{name}.toml", out / name, fmu_directory, progress)
        if not outcome.ok:
            raise RuntimeError(f"figure {number}: the {name} run stopped: {outcome.message}")
        paths[number] = out / f"figure{number}.png"
        (out / name / "plot.png").replace(paths[number])
    paths["near surface"] = out / "near_surface.png"
    near_surface_figure(paths["near surface"], out, fmu_directory, progress)
    return paths


def figures_command(out="figures", fmu_dir=None, quiet=False):
    """``uvwaves figures``: :func:`write_figures` with a progress bar; lists them."""
    from ..cosim.progress import StepProgress
    with StepProgress("figures", quiet) as progress:
        paths = write_figures(out, progress, fmu_dir)
    for number, path in paths.items():
        print(f"figure {number}: {path}")
    return 0
