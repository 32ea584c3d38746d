"""``uvwaves cross-check``: the FMI Cross-Check files of every FMU the project builds.

What the Modelica Association's FMI cross-check asks of an exporting tool,
per FMU: the FMU, its inputs over time (``<Model>_in.csv``), its reference
result (``<Model>_ref.csv``, at most 10 outputs) and the run's options
(``<Model>_ref.opt``: start, stop, step, tolerance), in the cross-check's
layout ``fmus/2.0/cs/<platform>/uvwaves/<version>/<Model>/``. The reference
results are fmpy's co-simulation of the FMU with those inputs, sampled at
each communication point; every FMU gets the same kind of input: each input
at its start value plus a sine of the input's unit's scale (``INPUT_SCALES``),
so that every input moves. The importers the files are checked in, with their
versions, are listed in the guide ("The FMUs in other tools").
"""

import pathlib
import shutil

import numpy as np
from fmpy import read_model_description, simulate_fmu

from ..toolchain.fmus import ensure_fmus, fmu_directory
from ..cosim.results import package_versions

__all__ = ["OPTIONS", "INPUT_SCALES", "MAX_OUTPUTS", "input_signals", "write_cross_check",
           "cross_check_command"]

#: The reference run: start, stop, communication step [s], relative tolerance
#: (unused by a co-simulation FMU; the cross-check's file asks for one).
OPTIONS = {"StartTime": 0.0, "StopTime": 10.0, "StepSize": 0.01, "RelTol": 1e-4}
#: The amplitude of each input's sine, by the input's unit.
INPUT_SCALES = {"m": 0.5, "rad": 0.05, "m/s": 0.1, "rad/s": 0.02, "N": 10.0, "N.m": 20.0}
#: At most this many outputs in a reference result (the cross-check's rule).
MAX_OUTPUTS = 10
_PLATFORM = "linux64"


def input_signals(description, options=OPTIONS):
    """The inputs of an FMU (its modelDescription) at each communication point:
    a structured array with ``time`` and each input, input k at its start value
    plus ``scale sin(0.5 (k + 1) t)`` (the scale by its unit)."""
    inputs = [v for v in description.modelVariables if v.causality == "input"]
    n = round((options["StopTime"] - options["StartTime"]) / options["StepSize"])
    time = options["StartTime"] + options["StepSize"] * np.arange(n + 1)
    signals = np.zeros(n + 1, dtype=[("time", float)] + [(v.name, float) for v in inputs])
    signals["time"] = time
    for k, variable in enumerate(inputs):
        unit = variable.unit or getattr(variable.declaredType, "unit", None)
        scale = INPUT_SCALES.get(unit, 0.1)
        start = float(variable.start or 0.0)
        signals[variable.name] = start + scale * np.sin(0.5 * (k + 1) * time)
    return signals


def _write_csv(path, array):
    names = array.dtype.names
    lines = [",".join(f'"{name}"' for name in names)]
    lines += [",".join(repr(float(row[name])) for name in names) for row in array]
    path.write_text("\n".join(lines) + "\n")


def write_cross_check(fmu, out, options=OPTIONS):
    """The cross-check files of one FMU into ``out`` (its model folder): the
    FMU, ``_in.csv`` (if it has inputs), ``_ref.csv`` and ``_ref.opt``.
    Returns the model folder."""
    fmu = pathlib.Path(fmu)
    description = read_model_description(str(fmu))
    model = description.coSimulation.modelIdentifier
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(fmu, out / f"{model}.fmu")
    signals = input_signals(description, options)
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    outputs = outputs[:MAX_OUTPUTS]
    result = simulate_fmu(str(fmu), fmi_type="CoSimulation", start_time=options["StartTime"],
                          stop_time=options["StopTime"], step_size=options["StepSize"],
                          output_interval=options["StepSize"],
                          input=signals if len(signals.dtype.names) > 1 else None,
                          output=outputs)
    if len(signals.dtype.names) > 1:
        _write_csv(out / f"{model}_in.csv", signals)
    _write_csv(out / f"{model}_ref.csv", result[["time", *outputs]])
    (out / f"{model}_ref.opt").write_text("".join(f"{key}, {value!r}\n"
                                                  for key, value in options.items()))
    return out


def cross_check_command(out="cross-check", fmu_dir=None):
    """``uvwaves cross-check``: the files of every FMU the project builds, in
    the cross-check's layout under ``out``; returns 0."""
    from ..toolchain.build import C_FMUS, FMUS
    directory = pathlib.Path(fmu_dir or fmu_directory())
    names = [*FMUS, *C_FMUS]
    ensure_fmus(directory, names)
    version = package_versions(("uvwaves",))["uvwaves"]
    root = pathlib.Path(out) / "fmus" / "2.0" / "cs" / _PLATFORM / "uvwaves" / version
    for name in names:
        folder = write_cross_check(directory / f"{name}.fmu", root / name)
        print(f"{name}: {folder}")
    return 0

