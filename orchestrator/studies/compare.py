"""``uvwaves compare-controllers``: the controllers side by side in each seaway.

Each case runs its scenario once per controller and reports the RMS depth
error over [20, 60] s: the paper's PD, the feedforward and the LQR (its
scenarios written by ``uvwaves design-lqr``). The REMUS 100-class case's
feedforward swaps the controller FMU of its PD scenario (with the vehicle's
own cruise speed and lead); the near-surface case runs with the point and
the strip model of the wave forcing; the natural seaway is run again in a
0.5 m/s cross current (scenarios/natural_seaway_current.toml) and with each
controller reading the Sensors FMU (scenarios/natural_seaway_sensors.toml)
and through real actuators (fins as angles, servos, a propeller lag:
scenarios/natural_seaway_actuators.toml, with the PD retuned for them and
the LQR designed with the servos' states as two more columns) and through
ideal servos.
"""

import json
import math
import pathlib
import sys

import numpy as np

from uvwaves.actuators import IDEAL_SERVOS

from .figures import SCENARIOS
from ..cosim.scenario import load_scenario

__all__ = ["compare_command", "CASES", "CONTROLLERS", "COLUMNS", "RETUNED", "ACTUATED_LQR",
           "DEPTH_BAND",
           "rms_depth_error", "depth_band_exit", "peak_fin_rate", "compare_controllers",
           "format_table"]

CONTROLLERS = ("DepthHeadingPD", "DepthHeadingFeedforward", "DepthHeadingLQR")
#: the controllers designed for real actuators (the actuator cases alone have
#: them): the PD retuned (scenarios/natural_seaway_actuators_retuned.toml) and
#: the LQR designed with the servos' states (natural_seaway_actuators_lqr.toml)
RETUNED, ACTUATED_LQR = "DepthHeadingPDRetuned", "DepthHeadingLQRActuated"
COLUMNS = CONTROLLERS + (RETUNED, ACTUATED_LQR)
_LABELS = {"DepthHeadingPD": "", "DepthHeadingFeedforward": "_feedforward",
           "DepthHeadingLQR": "_lqr", RETUNED: "_retuned", ACTUATED_LQR: "_actuated_lqr"}
#: a run has lost the vehicle once its depth leaves the set-point by more than
#: this after the settling time of rms_depth_error [m]
DEPTH_BAND = 2.0

_REMUS_FEEDFORWARD = {
    "fmus": {"controller": "DepthHeadingFeedforward.fmu"},
    # U: the 1.5 m/s cruise; T: the best of 0 ... 1 s in this sea (0.3 s)
    "parameters": {"controller.cruise_speed": 1.5, "controller.feedforward_lead": 0.3},
}

_FEEDFORWARD = {"fmus": {"controller": "DepthHeadingFeedforward.fmu"}}


def _strip(overrides):
    """The same run with the strip model of the wave forcing."""
    fmus = overrides.get("fmus")
    return {**({"fmus": fmus} if fmus else {}), "parameters": {"plant.wave_forcing": 1}}


#: case -> controller -> (scenario file, overrides of Scenario.with_overrides)
CASES = {
    "regular_wave": {"DepthHeadingPD": ("regular_wave.toml", {}),
                     "DepthHeadingFeedforward": ("regular_wave_feedforward.toml", {}),
                     "DepthHeadingLQR": ("regular_wave_lqr.toml", {})},
    "natural_seaway": {"DepthHeadingPD": ("natural_seaway.toml", {}),
                       "DepthHeadingFeedforward": ("natural_seaway_feedforward.toml", {}),
                       "DepthHeadingLQR": ("natural_seaway_lqr.toml", {})},
    "remus100_natural_seaway": {
        "DepthHeadingPD": ("remus100_natural_seaway.toml", {}),
        "DepthHeadingFeedforward": ("remus100_natural_seaway.toml", _REMUS_FEEDFORWARD),
        "DepthHeadingLQR": ("remus100_natural_seaway_lqr.toml", {})},
    "near_surface": {"DepthHeadingPD": ("near_surface.toml", {}),
                     "DepthHeadingFeedforward": ("near_surface.toml", _FEEDFORWARD),
                     "DepthHeadingLQR": ("near_surface_lqr.toml", {})},
}
#: the near-surface case again with the strip model of the wave forcing
CASES["near_surface_strip"] = {controller: (file, _strip(overrides)) for controller, (
    file, overrides) in CASES["near_surface"].items()}
#: the natural seaway in a 0.5 m/s cross current (its PD scenario's current, for every law)
_CURRENT = {name: value for name, value in load_scenario(
    SCENARIOS / "natural_seaway_current.toml").instances["plant"].parameters.items()
    if name.startswith("current_")}
CASES["natural_seaway_current"] = {
    controller: ("natural_seaway_current.toml", {}) if controller == "DepthHeadingPD" else
    (file, {**overrides, "parameters": {f"plant.{name}": value for name, value in _CURRENT.items()}})
    for controller, (file, overrides) in CASES["natural_seaway"].items()}


def _controller_of(file):
    """Overrides putting the controller of the scenario ``file`` (its FMU and
    parameters) in another scenario."""
    instance = load_scenario(SCENARIOS / file).instances["controller"]
    return {"fmus": {"controller": instance.fmu},
            "parameters": {f"controller.{name}": value
                           for name, value in instance.parameters.items()}}


#: the paper's case through the Sensors FMU (its PD scenario's sensors and wiring, every law)
CASES["natural_seaway_sensors"] = {
    controller: ("natural_seaway_sensors.toml",
                 {} if controller == "DepthHeadingPD" else _controller_of(file))
    for controller, (file, _) in CASES["natural_seaway"].items()}


#: the paper's case through real actuators: fins as angles, servos, a propeller lag
#: (its PD scenario's actuators and wiring, every law), and through ideal servos
#: (the allocation alone: how much of the change is the fin model's, not the servos')
CASES["natural_seaway_actuators"] = {
    controller: ("natural_seaway_actuators.toml",
                 {} if controller == "DepthHeadingPD" else _controller_of(file))
    for controller, (file, _) in CASES["natural_seaway"].items()}
CASES["natural_seaway_actuators"][RETUNED] = ("natural_seaway_actuators_retuned.toml", {})
CASES["natural_seaway_actuators"][ACTUATED_LQR] = ("natural_seaway_actuators_lqr.toml", {})
_IDEAL_SERVOS = {f"actuators.{name}": getattr(IDEAL_SERVOS, name)
                 for name in ("fin_time_constant", "fin_rate_limit", "fin_angle_limit",
                              "propeller_time_constant")}
CASES["natural_seaway_ideal_servos"] = {
    controller: (file, {"fmus": overrides.get("fmus", {}),
                        "parameters": {**overrides.get("parameters", {}), **_IDEAL_SERVOS}})
    for controller, (file, overrides) in CASES["natural_seaway_actuators"].items()}


def rms_depth_error(outcome, start=20.0, stop=60.0):
    """RMS of z - z_d over [start, stop] s of a run [m] (over what ran of it,
    for a run that stopped early; NaN when none of it ran)."""
    columns, _ = outcome.results()
    depth_setpoint = outcome.record["setpoints"]["depth_setpoint"]
    window = (columns["time"] >= start - 1e-9) & (columns["time"] <= stop + 1e-9)
    if not np.any(window):
        return math.nan
    return float(np.sqrt(np.mean((columns["plant.z"][window] - depth_setpoint) ** 2)))


def depth_band_exit(outcome, band=DEPTH_BAND, start=20.0):
    """The first time [s] after ``start`` at which the depth is more than
    ``band`` from its set-point (the vehicle lost), or None."""
    columns, _ = outcome.results()
    depth_setpoint = outcome.record["setpoints"]["depth_setpoint"]
    outside = (columns["time"] >= start - 1e-9) & (
        np.abs(columns["plant.z"] - depth_setpoint) > band)
    return float(columns["time"][np.argmax(outside)]) if np.any(outside) else None


def peak_fin_rate(outcome):
    """The stern planes' largest rate [rad/s] in a run through the Actuators
    FMU (None without one)."""
    columns, _ = outcome.results()
    if "actuators.stern_plane_angle" not in columns:
        return None
    return float(np.max(np.abs(np.diff(columns["actuators.stern_plane_angle"])
                               / np.diff(columns["time"]))))


def compare_controllers(run, out, cases=None):
    """{case: {controller: result}}, each run by ``run(scenario, out_folder,
    label)`` (returning a RunOutcome) into ``out/<label>``, for ``cases``
    (default: all of CASES). A result holds ``rms`` (RMS depth error [m], over
    what ran for a run that stopped), ``status`` ("ok", or why the run
    stopped), ``lost_at`` (the time it left the depth band, or None) and
    ``peak_fin_rate`` [rad/s] (runs through the Actuators FMU; else None): a
    lost vehicle is a result, not a failure."""
    table = {}
    for case in cases or CASES:
        table[case] = {}
        for controller, (file, overrides) in CASES[case].items():
            label = case + _LABELS[controller]
            scenario = load_scenario(SCENARIOS / file)
            if overrides:
                scenario = scenario.with_overrides(**overrides)
            outcome = run(scenario, out / label, label)
            table[case][controller] = {
                "rms": rms_depth_error(outcome),
                "status": "ok" if outcome.ok else f"{outcome.status}: {outcome.message}",
                "lost_at": depth_band_exit(outcome), "peak_fin_rate": peak_fin_rate(outcome)}
    return table


def _cell(result):
    if result is None:
        return ""
    text = f"{result['rms']:.4f}"
    if result["peak_fin_rate"] is not None:
        text += f" {math.degrees(result['peak_fin_rate']):.0f}deg/s"
    if result["status"] != "ok":
        text += " stopped"
    elif result["lost_at"] is not None:
        text += f" lost@{result['lost_at']:.0f}s"
    return text


def format_table(table):
    """:func:`compare_controllers`'s table as text, a row per case: the RMS
    depth error, the peak fin rate through real actuators, and whether the
    vehicle was lost (left the depth band) or the run stopped."""
    width = 2 + max(len(text) for text in (*COLUMNS, *(_cell(result) for values in table.values()
                                                      for result in values.values())))
    lines = [f"RMS depth error over t in [20, 60] s [m] (peak stern-plane rate; 'lost': the "
             f"depth more than {DEPTH_BAND:g} m off after 20 s; 'stopped': the run ended early)",
             f"{'case':<28}" + "".join(f"{name:>{width}}" for name in COLUMNS)]
    lines += [f"{case:<28}" + "".join(f"{_cell(values.get(name)):>{width}}" for name in COLUMNS)
              for case, values in table.items()]
    return "\n".join(lines)


def compare_command(out="results/compare-controllers", fmu_dir=None, quiet=False,
                    json_output=False, cases=None):
    """``uvwaves compare-controllers``: every case of ``cases`` (default all of
    CASES) with every controller, printed as a table or JSON; returns 1 when a
    run stopped early."""
    from ..cosim.progress import StepProgress
    from ..cosim.run import run_scenario

    def run(scenario, case_out, label):
        # each run's results.csv and run.json, no plot: drawing one costs as much as
        # the run (0.7 s); `uvwaves plot` draws any of them
        with StepProgress(label, quiet) as progress:
            return run_scenario(scenario, case_out, fmu_dir, progress, plot=False)
    table = compare_controllers(run, pathlib.Path(out), cases)
    print(json.dumps(table) if json_output else format_table(table))
    stopped = [f"{case} {controller}: {result['status']}" for case, values in table.items()
               for controller, result in values.items() if result["status"] != "ok"]
    for line in stopped:
        print(f"uvwaves: {line}", file=sys.stderr)
    return 1 if stopped else 0
