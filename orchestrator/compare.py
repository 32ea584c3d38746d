"""``uvwaves compare-controllers``: the controllers side by side in each seaway.

Each case runs its scenario once per controller and reports the RMS depth
error over [20, 60] s: the paper's PD, the feedforward and the LQR (its
scenarios written by ``uvwaves design-lqr``). The REMUS 100-class case's
feedforward swaps the controller FMU of its PD scenario (with the vehicle's
own cruise speed and lead); the near-surface case runs with the point and
the strip model of the wave forcing; the natural seaway is run again in a
0.5 m/s cross current (scenarios/natural_seaway_current.toml) and with each
controller reading the Sensors FMU (scenarios/natural_seaway_sensors.toml).
"""

import json
import pathlib
import sys

import numpy as np

from uvwaves.actuators import IDEAL_SERVOS

from .figures import SCENARIOS
from .scenario import load_scenario

__all__ = ["compare_command", "CASES", "CONTROLLERS", "rms_depth_error", "compare_controllers", "format_table"]

CONTROLLERS = ("DepthHeadingPD", "DepthHeadingFeedforward", "DepthHeadingLQR")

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
_IDEAL_SERVOS = {f"actuators.{name}": getattr(IDEAL_SERVOS, name)
                 for name in ("fin_time_constant", "fin_rate_limit", "fin_angle_limit",
                              "propeller_time_constant")}
CASES["natural_seaway_ideal_servos"] = {
    controller: (file, {"fmus": overrides.get("fmus", {}),
                        "parameters": {**overrides.get("parameters", {}), **_IDEAL_SERVOS}})
    for controller, (file, overrides) in CASES["natural_seaway_actuators"].items()}


def rms_depth_error(outcome, start=20.0, stop=60.0):
    """RMS of z - z_d over [start, stop] s of a run [m]."""
    columns, _ = outcome.results()
    depth_setpoint = outcome.record["setpoints"]["depth_setpoint"]
    window = (columns["time"] >= start - 1e-9) & (columns["time"] <= stop + 1e-9)
    return float(np.sqrt(np.mean((columns["plant.z"][window] - depth_setpoint) ** 2)))


def compare_controllers(run, out):
    """{case: {controller: RMS depth error [m]}}, each run by ``run(scenario,
    out_folder, label)`` (returning a RunOutcome) into ``out/<label>``; raises
    RuntimeError naming the run that stopped."""
    table = {}
    for case, controllers in CASES.items():
        table[case] = {}
        for controller, (file, overrides) in controllers.items():
            label = case + {"DepthHeadingPD": "", "DepthHeadingFeedforward": "_feedforward",
                            "DepthHeadingLQR": "_lqr"}[controller]
            scenario = load_scenario(SCENARIOS / file)
            if overrides:
                scenario = scenario.with_overrides(**overrides)
            outcome = run(scenario, out / label, label)
            if not outcome.ok:
                raise RuntimeError(f"{label} stopped ({outcome.status}): {outcome.message}")
            table[case][controller] = rms_depth_error(outcome)
    return table


def format_table(table):
    """:func:`compare_controllers`'s table as text, a row per case."""
    lines = ["RMS depth error over t in [20, 60] s [m]",
             f"{'case':<26}" + "".join(f"{name:>26}" for name in CONTROLLERS)]
    lines += [f"{case:<26}" + "".join(f"{values[name]:>26.4f}" for name in CONTROLLERS)
              for case, values in table.items()]
    return "\n".join(lines)


def compare_command(out="results/compare-controllers", fmu_dir=None, quiet=False,
                    json_output=False):
    """``uvwaves compare-controllers``: every case with every controller,
    printed as a table or JSON; returns 1 when a run stopped early."""
    from .progress import StepProgress
    from .run import run_scenario

    def run(scenario, case_out, label):
        with StepProgress(label, quiet) as progress:
            return run_scenario(scenario, case_out, fmu_dir, progress)
    try:
        table = compare_controllers(run, pathlib.Path(out))
    except RuntimeError as error:
        print(f"uvwaves: {error}", file=sys.stderr)
        return 1
    print(json.dumps(table) if json_output else format_table(table))
    return 0
