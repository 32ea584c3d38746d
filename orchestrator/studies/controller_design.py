"""``uvwaves linearize`` and ``uvwaves design-lqr``: the plant's linear model and
an LQR controller written into a scenario.

``design-lqr`` takes a scenario whose controller is one of the PD-type FMUs
and writes a copy whose controller is DepthHeadingLQR, with the gains that
:func:`uvwaves.design.design_lqr` computes for the scenario's vehicle (a
vehicle file as the plant's ``fmu``, else the paper's), its thrust, fin
moment limit and set-points, and, for a scenario with an ``actuators``
instance, its actuators (the fins as angles, the servos' states). ``linearize``
prints the modes with the fins as angles and the servos' states on request.
"""

import dataclasses
import json
import math
import pathlib

from uvwaves.actuators import ActuatorSettings
from uvwaves.linearize import linearize, name_modes, with_actuators

from ..cosim.results import write_toml
from ..cosim.scenario import ScenarioError, load_scenario, read_toml

__all__ = ["linearize_command", "design_lqr_command", "linearization_summary", "format_summary", "lqr_scenario"]

LQR_FMU = "DepthHeadingLQR.fmu"


def linearization_summary(vehicle=None, thrust=50.0, fins="moments"):
    """The trim and the named open-loop modes, as JSON-ready data; ``fins``
    "moments" (the paper's), "angles" (the fins' lift in the model) or
    "actuators" (the angles behind the Actuators FMU's default servos: their
    states too)."""
    if fins == "actuators":
        linear = with_actuators(linearize(vehicle, thrust=thrust, fin_input="angles"),
                                ActuatorSettings())
    else:
        linear = linearize(vehicle, thrust=thrust, fin_input=fins)
    return {"trim": linear.trim.as_dict(),
            "modes": [{**mode, "eigenvalue": [mode["eigenvalue"].real, mode["eigenvalue"].imag]}
                      for mode in name_modes(linear)]}


def format_summary(summary):
    """The summary as lines for a terminal."""
    trim = summary["trim"]
    fin = (f"stern-plane angle = {math.degrees(trim['stern_plane_angle']):.4f} deg"
           if "stern_plane_angle" in trim else
           f"fin pitch moment = {trim['fin_pitch_moment']:.4f} N m")
    lines = [f"trim: u = {trim['u']:.4f} m/s, w = {trim['w']:.4f} m/s, "
             f"theta = {math.degrees(trim['theta']):.3f} deg, thrust = {trim['thrust']:g} N, "
             f"{fin}",
             "open-loop eigenvalues [1/s]:"]
    for mode in summary["modes"]:
        real, imaginary = mode["eigenvalue"]
        value = f"{real:9.4f}" + (f" {imaginary:+.4f}j" if imaginary else " " * 10)
        lines.append(f"  {value}  {mode['stability']:9}{mode['mode']}: {mode['cause']}")
    return "\n".join(lines)


def lqr_scenario(base, out, deviations=None):
    """Write to ``out`` the scenario ``base`` with an LQR controller designed for
    its vehicle, thrust and set-points; returns (law, closed-loop eigenvalues)."""
    from uvwaves.design import design_lqr

    base = pathlib.Path(base)
    load_scenario(base)   # a scenario that loads
    data = read_toml(base)
    try:
        plant, controller = data["instances"]["plant"], data["instances"]["controller"]
    except KeyError as error:
        raise ScenarioError(base, f"instances.{error.args[0]}", "missing: design-lqr needs a "
                            "plant and a controller instance") from None
    settings = controller.get("parameters", {})
    vehicle = (base.parent / plant["fmu"]) if str(plant.get("fmu", "")).endswith(".toml") \
        else None
    actuators = data["instances"].get("actuators")
    if actuators is not None:
        actuators = ActuatorSettings(**actuators.get("parameters", {}))
    law, closed_loop, _ = design_lqr(
        vehicle, thrust=settings.get("thrust_command", 50.0),
        depth_setpoint=settings.get("depth_setpoint", 10.0),
        heading_setpoint=settings.get("heading_setpoint", math.radians(10.0)),
        moment_limit=settings.get("moment_limit", 69.6), deviations=deviations,
        actuators=actuators)
    controller["fmu"] = LQR_FMU
    controller["parameters"] = {field.name: float(getattr(law, field.name))
                                for field in dataclasses.fields(law)}
    title = data.get("title", base.stem)
    for controller_words in (", the paper's PD controller", ", PD re-tuned"):
        title = title.replace(controller_words, "")
    data["title"] = f"{title}, LQR controller"
    data["description"] = (
        f"The scenario of {base.name} with its controller replaced by DepthHeadingLQR, designed by "
        "`uvwaves design-lqr` (python-control's lqr on the plant linearized about its trim at "
        "this thrust; " + (
            "Bryson weights uvwaves.design.LARGEST_DEVIATIONS" if actuators is None else
            "the fins as angles behind this scenario's actuators, the servos' states in the "
            "model, Bryson weights uvwaves.design.ACTUATED_DEVIATIONS") +
        "; the depth error clipped at depth_error_limit).")
    eigenvalues = ", ".join(f"{value.real:.3f}{value.imag:+.3f}j" for value in closed_loop)
    header = (f"# Written by `uvwaves design-lqr {base.name}`: {data['title']}.\n"
              f"# The gains of uvwaves.design.design_lqr for this scenario's vehicle, thrust,\n"
              f"# fin limit and set-points; linear closed-loop eigenvalues [1/s]:\n"
              f"# {eigenvalues}\n\n")
    write_toml(out, data, header)
    return law, closed_loop


def linearize_command(vehicle=None, thrust=50.0, fins="moments", json_output=False):
    """``uvwaves linearize``: the trim and modes, as a table or JSON; returns 0."""
    summary = linearization_summary(vehicle, thrust, fins)
    print(json.dumps(summary) if json_output else format_summary(summary))
    return 0


def design_lqr_command(scenario, out=None):
    """``uvwaves design-lqr``: :func:`lqr_scenario` into ``out`` (default
    SCENARIO_lqr.toml beside it), with the closed loop's eigenvalue range; returns 0."""
    base = pathlib.Path(scenario)
    out = pathlib.Path(out or base.with_name(f"{base.stem}_lqr.toml"))
    _, closed_loop = lqr_scenario(base, out)
    print(f"LQR for {base}: closed-loop eigenvalues (real parts) from "
          f"{closed_loop.real.min():.3f} to {closed_loop.real.max():.3f} 1/s; wrote {out}")
    return 0
