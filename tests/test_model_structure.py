"""Every FMU's ModelStructure: which inputs each output depends on.

FMI reads a missing ``dependencies`` attribute as "depends on every input";
hosts that honour it (OMSimulator) then solve an algebraic loop at every
step. The plant has no direct feedthrough; a controller's moments follow its
inputs at once and its thrust is a parameter. The declared dependencies are
held to the FMUs' behaviour: changing an input no output declares leaves
every output as it was.
"""

import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy import read_model_description

from test_hosts import _slave
from uvwaves.kernel.abi import DERIVATIVE_VARIABLES, STATE_VARIABLES


def structure(path):
    """{output name: [names of the inputs it depends on]} of the outputs, and
    {name: [...]} of the InitialUnknowns, read from the modelDescription."""
    with zipfile.ZipFile(path) as archive:
        root = ElementTree.fromstring(archive.read("modelDescription.xml"))
    variables = list(root.find("ModelVariables"))
    fmi3 = root.get("fmiVersion", "").startswith("3")
    by_key = ({v.get("valueReference"): v.get("name") for v in variables} if fmi3 else
              {str(i + 1): v.get("name") for i, v in enumerate(variables)})
    key = "valueReference" if fmi3 else "index"
    model = root.find("ModelStructure")
    tags = (("Output", "InitialUnknown") if fmi3 else ("Outputs/Unknown", "InitialUnknowns/Unknown"))
    found = []
    for tag in tags:
        entries = {}
        for unknown in model.findall(tag):
            assert unknown.get("dependencies") is not None, (path, tag, unknown.attrib)
            entries[by_key[unknown.get(key)]] = [by_key[k]
                                                 for k in unknown.get("dependencies").split()]
        found.append(entries)
    return found


def test_every_output_of_every_fmu_declares_its_dependencies(built_fmus):
    for (name, version), path in built_fmus.items():
        description = read_model_description(str(path))
        causality = {v.name: v.causality for v in description.modelVariables}
        inputs = [v.name for v in description.modelVariables if v.causality == "input"]
        parameters = {v.name for v in description.modelVariables if v.causality == "parameter"}
        outputs, initial = structure(path)
        assert set(outputs) == {n for n, c in causality.items() if c == "output"}, name
        exchange = set(initial) - set(outputs)
        if name in ("UnderwaterVehicle", "REMUS100"):
            # the Model Exchange interface's: the quaternion, after the
            # parameters, and every state's derivative, after the inputs too
            assert exchange == set(STATE_VARIABLES[3:7]) | set(DERIVATIVE_VARIABLES), name
            for unknown in exchange:
                expected = parameters | (set(inputs) if unknown.startswith("der(") else set())
                assert set(initial[unknown]) == expected, (name, unknown)
        else:
            assert not exchange, (name, version)
        for output, dependencies in outputs.items():
            assert all(causality[d] == "input" for d in dependencies), (name, output)
            # at initialization: the same inputs and every parameter
            assert set(initial[output]) == set(dependencies) | parameters, (name, output)
        if name in ("UnderwaterVehicle", "REMUS100", "Actuators"):   # the state's alone
            assert all(d == [] for d in outputs.values()), name
        elif name == "Sensors":
            # each measurement its signal's; the DVL's dropout the depth's; the
            # depth port's wetting the elevation's; the GPS's fix the antenna's
            special = {"dvl_valid": {"z"}, "measured_z": {"z", "wave_elevation"},
                       "measured_x": {"x", "antenna_clearance"},
                       "measured_y": {"y", "antenna_clearance"},
                       "gps_fix": {"antenna_clearance"}}
            for output, dependencies in outputs.items():
                signal = output.removeprefix("measured_")
                assert set(dependencies) == special.get(
                    output, {signal, "z"} if signal in "uvw" else {signal}), output
        else:
            assert outputs["thrust"] == [], name
            assert outputs["fin_pitch_moment"] == outputs["fin_yaw_moment"] == inputs, name


@pytest.mark.parametrize("name", ["DepthHeadingPD", "DepthHeadingFeedforward",
                                  "DepthHeadingLQR", "DepthHeadingPDC"])
def test_declared_dependencies_hold(fmus, tmp_path, name):
    """Each input moved in turn: an output that changes declares that input."""
    slave, references, _ = _slave(fmus[name], tmp_path / name)
    description = read_model_description(tmp_path / name)
    outputs, _ = structure(fmus[name])
    starts = {v.name: float(v.start) for v in description.modelVariables
              if v.causality == "input"}
    parameters = {v.name: float(v.start) for v in description.modelVariables
                  if v.causality == "parameter"}
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    names = sorted(outputs)
    # a state just off the set-points and the trim, so that no law saturates or sits at zero
    state = {**starts, "z": parameters["depth_setpoint"] + 0.02,
             "theta": parameters.get("trim_theta", 0.0) + 0.01,
             "psi": parameters["heading_setpoint"] + 0.01, "q": 0.001, "r": -0.002, "phi": 0.003,
             "u": parameters.get("trim_u", 2.0), "w": parameters.get("trim_w", 0.0) + 0.01,
             "flow_w": 0.01}
    state = {k: v for k, v in state.items() if k in starts}
    slave.setReal([references[k] for k in state], list(state.values()))
    base = np.array(slave.getReal([references[n] for n in names]))
    moved = set()
    for input_name, value in state.items():
        slave.setReal([references[input_name]], [value + 0.01])
        now = np.array(slave.getReal([references[n] for n in names]))
        slave.setReal([references[input_name]], [value])
        moved |= {(names[i], input_name) for i in np.flatnonzero(now != base)}
    declared = {(output, i) for output, inputs in outputs.items() for i in inputs}
    assert moved and moved <= declared
    # and the moments do follow their inputs at once (the feedthrough is real)
    assert {output for output, _ in moved} == {"fin_pitch_moment", "fin_yaw_moment"}
    slave.terminate()
    slave.freeInstance()
