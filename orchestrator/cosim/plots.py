"""Figures: depth, pitch and heading against time, as in the paper's Figs. 7-8."""

import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed or assumed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uvwaves.control import depth_guidance  # noqa: E402

from .results import read_columns, read_header  # noqa: E402
from .scenario import ScenarioError  # noqa: E402

__all__ = ["plot_command", "plot_depth_pitch_heading", "plot_run", "plot_operability",
           "operability_record", "format_operability", "operability_axis", "AGAINST"]


def _narrow_heading_axis(axis, time, heading, heading_setpoint):
    """Zoom the heading panel on the settled half, as the paper's Fig. 7 does,
    so that the small wave-induced yaw is visible; the turn from the start
    heading then runs off the axis, which the panel says."""
    centre = float(np.degrees(np.mean(heading_setpoint)))
    settled = np.degrees(heading[time >= time[0] + 0.5 * np.ptp(time)])
    if settled.size == 0:
        return
    spread = max(0.25, 1.5 * float(np.max(np.abs(settled - centre))))
    if np.min(np.degrees(heading)) < centre - spread or np.max(np.degrees(heading)) > centre + spread:
        axis.set_ylim(centre - spread, centre + spread)
        axis.text(0.01, 0.04, "axis narrowed around the set-point", transform=axis.transAxes,
                  fontsize="x-small", color="0.4")


def plot_depth_pitch_heading(path, time, depth, pitch, heading, depth_setpoint=None,
                             pitch_setpoint=None, heading_setpoint=None, title=None,
                             measured=(None, None, None), fins=None, surface=None):
    """Three stacked panels: depth [m], pitch [deg] and heading [deg] (and one
    of the fin angles [deg], one of the hull at the surface, when given).

    Parameters
    ----------
    path : str or Path
        PNG file to write.
    time : array_like
        Time [s].
    depth, pitch, heading : array_like
        ``z`` [m] (down), ``theta`` and ``psi`` [rad].
    depth_setpoint, pitch_setpoint, heading_setpoint : float or array_like, optional
        Set-points ``z_d`` [m], ``theta_d`` and ``psi_d`` [rad], drawn dashed.
    title : str, optional
        Figure title.
    measured : three array_like or None, optional
        What sensors measured of ``z``, ``theta``, ``psi`` (None: not drawn),
        drawn thin under the truth.
    fins : two array_like, optional
        The stern-plane and rudder angles reached [rad] (the Actuators FMU's).
    surface : two array_like, optional
        The antenna's clearance above the water [m] (the plant's) and the
        GPS's fix (1: a fix; the Sensors FMU's, or None).
    """
    time = np.asarray(time, dtype=float)
    extra = [panel for panel, given in (("fins", fins), ("surface", surface))
             if given is not None]
    # Fixed margins and Unicode symbols instead of constrained layout and
    # mathtext: the same figure in a third of the time.
    figure, axes = plt.subplots(3 + len(extra), 1, figsize=(8.0, 7.5 + 2.0 * len(extra)),
                                sharex=True)
    lines = title.count("\n") + 1 if title else 0
    figure.subplots_adjust(left=0.1, right=0.97, bottom=0.07, top=0.975 - 0.025 * lines,
                           hspace=0.08)
    panels = (
        (axes[0], np.asarray(depth, dtype=float), depth_setpoint, 1.0, "depth z [m]", "z set-point"),
        (axes[1], np.asarray(pitch, dtype=float), pitch_setpoint, 180.0 / np.pi,
         "pitch \u03b8 [deg]", "\u03b8 set-point (guidance)"),
        (axes[2], np.asarray(heading, dtype=float), heading_setpoint, 180.0 / np.pi,
         "heading \u03c8 [deg]", "\u03c8 set-point"),
    )
    for (axis, values, setpoint, scale, label, setpoint_label), sensed in zip(panels, measured):
        if sensed is not None:
            axis.plot(time, np.asarray(sensed, dtype=float) * scale, color="0.6", linewidth=0.6,
                      label="measured")
        axis.plot(time, values * scale, color="tab:blue", linewidth=1.2, label="vehicle")
        if setpoint is not None:
            setpoint = np.broadcast_to(np.asarray(setpoint, dtype=float), time.shape)
            axis.plot(time, setpoint * scale, color="tab:red", linestyle="--", linewidth=1.0,
                      label=setpoint_label)
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize="small")
    axes[0].invert_yaxis()  # depth grows downwards, as the vehicle sees it
    if heading_setpoint is not None:
        _narrow_heading_axis(axes[2], time, np.asarray(heading, dtype=float), heading_setpoint)
    if fins is not None:
        axis = axes[3 + extra.index("fins")]
        for values, label, color in zip(fins, ("stern planes δs", "rudder δr"),
                                        ("tab:green", "tab:orange")):
            axis.plot(time, np.degrees(np.asarray(values, dtype=float)), color=color,
                      linewidth=1.0, label=label)
        axis.set_ylabel("fin angle [deg]")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize="small")
    if surface is not None:
        axis = axes[3 + extra.index("surface")]
        clearance, fix = surface
        clearance = np.asarray(clearance, dtype=float)
        axis.plot(time, clearance, color="tab:purple", linewidth=1.0, label="antenna clearance")
        axis.axhline(0.0, color="0.4", linewidth=0.8)
        if fix is not None:
            axis.fill_between(time, 0.0, 1.0, where=np.asarray(fix) > 0.5, color="tab:green",
                              alpha=0.3, transform=axis.get_xaxis_transform(), label="GPS fix")
        axis.set_ylim(max(-2.0, float(np.min(clearance)) - 0.1),
                      max(0.5, float(np.max(clearance)) + 0.1))
        axis.set_ylabel("above the water [m]")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("time t [s]")
    if title:
        axes[0].set_title(title, fontsize="medium")
    figure.savefig(path, dpi=120)
    plt.close(figure)


def _vehicle_prefix(columns):
    for name in columns:
        if name.endswith(".z"):
            prefix = name[:-2]
            if f"{prefix}.theta" in columns and f"{prefix}.psi" in columns:
                return prefix
    return None


def plot_run(csv_path, png_path, record=None):
    """Plot a results CSV (as written by ``uvwaves run``) as depth/pitch/heading.

    The vehicle is the instance with ``z``, ``theta`` and ``psi`` columns;
    set-points come from the run record (``run.json``) when given: the
    pitch set-point drawn is the look-ahead guidance ``theta_d(z)``. Recorded
    measurements of depth and pitch (``INSTANCE.measured_z``, ``measured_theta``
    of the Sensors FMU) are drawn under the truth.
    Recorded fin angles (``INSTANCE.stern_plane_angle``, ``rudder_angle`` of
    the Actuators FMU) get a fourth panel.
    Returns False (and writes nothing) when there is nothing to plot. A long
    run is thinned to about 20 000 points as it is read (memory stays flat).
    """
    names, _ = read_header(csv_path)
    prefix = _vehicle_prefix(names)
    if prefix is None:
        raise ValueError(f"{csv_path}: no INSTANCE.z, INSTANCE.theta and INSTANCE.psi columns "
                         "to plot")
    # the heading's measurement noise would hide the vehicle's small yaw on its narrowed axis
    sensed = [next((name for name in names if name.endswith(f".measured_{signal}")), None)
              for signal in ("z", "theta")] + [None]
    fins = [next((name for name in names if name.endswith(f".{angle}")), None)
            for angle in ("stern_plane_angle", "rudder_angle")]
    fins = fins if all(fins) else []
    clearance = f"{prefix}.antenna_clearance" if f"{prefix}.antenna_clearance" in names else None
    fix = next((name for name in names if name.endswith(".gps_fix")), None)
    columns, _ = read_columns(csv_path, ["time", f"{prefix}.z", f"{prefix}.theta",
                                         f"{prefix}.psi", *filter(None, sensed), *fins,
                                         *filter(None, (clearance, fix))])
    if len(columns["time"]) < 2:
        return False
    setpoints = (record or {}).get("setpoints") or {}
    depth, time = columns[f"{prefix}.z"], columns["time"]
    schedule = {key: _scheduled(setpoints, key, time) for key in setpoints
                if key not in ("instance", "events")}
    pitch_setpoint = None
    if {"depth_setpoint", "look_ahead", "vehicle_length"} <= set(schedule):
        pitch_setpoint = np.array([depth_guidance(z, *values) for z, *values in zip(
            depth, schedule["depth_setpoint"], schedule["look_ahead"],
            schedule["vehicle_length"])])
    title = (record or {}).get("scenario", {}).get("title")
    status = (record or {}).get("status", "ok")
    if status != "ok":
        title = f"{title or ''}\nstopped early ({status}) at t = {columns['time'][-1]:.6g} s"
    plot_depth_pitch_heading(png_path, columns["time"], depth, columns[f"{prefix}.theta"],
                             columns[f"{prefix}.psi"], schedule.get("depth_setpoint"),
                             pitch_setpoint, schedule.get("heading_setpoint"), title=title,
                             measured=[columns.get(name) for name in sensed],
                             fins=[columns[name] for name in fins] or None,
                             # the surface's panel where the antenna came near the water
                             surface=(columns[clearance], columns.get(fix))
                             if clearance and np.max(columns[clearance]) > -1.0 else None)
    return True


def _scheduled(setpoints, key, time):
    """A set-point over the recorded ``time``: its start value, changed from
    each of the run's events on it (``run.controller_setpoints``) on."""
    values = np.full(len(time), float(setpoints[key]))
    for at, name, value in setpoints.get("events", ()):
        if name == key:
            values[time >= at - 1e-9 * max(1.0, abs(at))] = value
    return values


#: What an operability plot can be drawn against: a plant parameter a sweep
#: varies -> (its axis label, its column in the printed table).
AGAINST = {"plant.wind_speed": ("wind speed U at 19.5 m [m/s]", "U [m/s]"),
           "plant.current_speed": ("current speed [m/s]", "Uc [m/s]"),
           "plant.significant_wave_height": ("significant wave height Hs [m]", "Hs [m]"),
           "sensors.depth_noise": ("depth sensor's noise \u03c3z [m]", "sigma_z [m]")}


def operability_axis(rows):
    """The varied quantity an operability plot is drawn against: the first of
    :data:`AGAINST` that takes more than one value in the sweep's ``rows``, else
    the first there at all."""
    present = [key for key in AGAINST if rows and key in rows[0]]
    varied = [key for key in present if len({row[key] for row in rows}) > 1]
    if not present:
        raise ValueError(f"the sweep varied none of {', '.join(AGAINST)}: nothing to plot against")
    return (varied or present)[0]


def plot_operability(rows, path, against=None, controller_key="controller.fmu"):
    """Operability of a sweep: RMS depth error against the varied quantity
    (``against``, default :func:`operability_axis`: the wind speed, the current
    speed, the depth sensor's noise, ...), one curve per controller (median and 10-90 % band over the
    other varied values, runs that finished), and the fraction of the time the
    hull had broken the surface (the mean over the runs that finished of their
    ``time_broached``).

    Returns ``(against, {controller: {value: (median, p10, p90, time broached, runs)}})``.
    """
    against = against or operability_axis(rows)
    if not rows or against not in rows[0]:
        raise ValueError(f"the sweep did not vary '{against}': nothing to plot against")
    table = {}
    for row in rows:
        label = str(row.get(controller_key, "controller")).removesuffix(".fmu")
        table.setdefault(label, {}).setdefault(float(row[against]), []).append(row)
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8.0, 7.0), sharex=True,
                                         constrained_layout=True,
                                         gridspec_kw={"height_ratios": (2, 1)})
    summary = {}
    for label, by_value in sorted(table.items()):
        values = sorted(by_value)
        medians, lows, highs, broached = [], [], [], []
        summary[label] = {}
        for value in values:
            runs = by_value[value]
            finished = [r for r in runs if r.get("status") == "ok"]
            errors = [r["rms_depth_error"] for r in finished if r.get("rms_depth_error") is not None]
            fraction = (float(np.mean([r["time_broached"] for r in finished])) if finished
                        else np.nan)
            median, low, high = (np.percentile(errors, (50, 10, 90)) if errors
                                 else (np.nan, np.nan, np.nan))
            medians.append(median)
            lows.append(low)
            highs.append(high)
            broached.append(fraction)
            summary[label][value] = (float(median), float(low), float(high), fraction, len(runs))
        line, = top.plot(values, medians, marker="o", label=label)
        top.fill_between(values, lows, highs, color=line.get_color(), alpha=0.2)
        bottom.plot(values, broached, marker="s", color=line.get_color(), label=label)
    top.set_ylabel("RMS depth error [m]\n(median, 10–90 % over seeds)")
    top.grid(True, alpha=0.3)
    top.legend()
    top.set_title("Operability: depth keeping against the "
                  + AGAINST.get(against, (against,))[0].split(" [")[0])
    bottom.set_ylabel("fraction of the time\nbroached")
    bottom.set_xlabel(AGAINST.get(against, (against,))[0])
    bottom.set_ylim(-0.05, 1.05)
    bottom.grid(True, alpha=0.3)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return against, summary


def operability_record(summary):
    """:func:`plot_operability`'s summary as JSON-ready dicts."""
    return {label: {str(value): dict(zip(("median", "p10", "p90", "broached", "runs"), values))
                    for value, values in rows.items()} for label, rows in summary.items()}


def format_operability(summary, against="plant.wind_speed"):
    """:func:`plot_operability`'s summary as text, a row per controller and value."""
    column = AGAINST.get(against, (None, against))[1]
    lines = [f"{'controller':<26}{column:>9}{'median':>9}{'p10':>8}{'p90':>8}{'broached':>10}"
             f"{'runs':>6}"]
    lines += [f"{label:<26}{value:>9.2f}{median:>9.3f}{low:>8.3f}{high:>8.3f}{broached:>10.2f}"
              f"{count:>6d}" for label, rows in summary.items()
              for value, (median, low, high, broached, count) in rows.items()]
    return "\n".join(lines)


def plot_command(results, out=None):
    """``uvwaves plot``: redraw a run's plot from its results.csv (set-points
    from the run.json beside it); returns 1 when it has too few rows."""
    results = pathlib.Path(results)
    if not results.is_file():
        raise ScenarioError(results, "file", "not found")
    record_path = results.parent / "run.json"
    record = json.loads(record_path.read_text()) if record_path.is_file() else None
    out = pathlib.Path(out or results.with_name("plot.png"))
    if not plot_run(results, out, record):
        print(f"uvwaves: {results} has fewer than two rows: nothing to plot", file=sys.stderr)
        return 1
    print(out)
    return 0
