"""Scenario files: structure checks, binding to FMUs, and the error messages."""

import pathlib
import subprocess
import sys
import types

import pytest
from fmpy import read_model_description

from uvwaves_orchestrator.cosim.scenario import ScenarioError, load_scenario, parse_scenario

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "scenarios").glob("*.toml"))

#: an event: the controller's depth set-point to 5 m half way
EVENT = ('[[events]]\ntime = 0.5\ninstance = "controller"\nparameter = "depth_setpoint"\n'
         'value = 5.0\n')
BASE = """
[experiment]
start = 0.0
stop = 1.0
step = 0.01
[instances.plant]
fmu = "UnderwaterVehicle.fmu"
[instances.controller]
fmu = "DepthHeadingPD.fmu"
"""


def write(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def error_of(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as error:
        load_scenario(path)
    message = str(error.value)
    assert message.startswith(str(path)) and "\n" not in message
    return error.value


@pytest.mark.parametrize("text,key,fragment", [
    (BASE + "[extras]\nx = 1\n", "extras", "allowed keys are"),
    (BASE.replace("step = 0.01", "step = 0.01\nstep_size = 2"), "experiment.step_size", "allowed"),
    (BASE.replace("step = 0.01", "step = 0.0"), "experiment.step", "must be > 0"),
    (BASE.replace("step = 0.01", "step = -0.01"), "experiment.step", "must be > 0"),
    (BASE.replace("stop = 1.0", "stop = 0.0"), "experiment.stop", "must be > experiment.start"),
    (BASE.replace("stop = 1.0", "stop = -5.0"), "experiment.stop", "must be > experiment.start"),
    (BASE.replace("step = 0.01", "step = 0.01\ncheckpoint_every = 0.015"),
     "experiment.checkpoint_every", "whole number of steps"),
    (BASE.replace("stop = 1.0", "stop = \"late\""), "experiment.stop", "finite number"),
    (BASE.replace("stop = 1.0\n", ""), "experiment.stop", "missing"),
    (BASE + "", None, None),
    (BASE.replace("start = 0.0", "start = 0.0\nalgorithm = \"newton\""), "experiment.algorithm",
     "gauss-seidel, jacobi"),
    (BASE.replace("start = 0.0", "start = 0.0\norder = [\"plant\"]"), "experiment.order",
     "each instance once"),
    (BASE.replace('fmu = "DepthHeadingPD.fmu"', 'path = "x.fmu"'), "instances.controller.path",
     "allowed keys are fmu, parameters"),
    (BASE + "[[connections]]\nfrom = \"plant\"\nto = \"controller.z\"\n", "connections[0].from",
     "instance.variable"),
    (BASE + "[[connections]]\nfrom = \"plant.z\"\nto = \"controller.z\"\nvia = 2\n",
     "connections[0].via", "allowed keys are from, to"),
    (BASE + "[record]\nevery = 0\n", "record.every", "whole number >= 1"),
    (BASE + "[record]\nvariables = [\"z\"]\n", "record.variables", "instance.variable"),
    ("[experiment\nstop = 1", "file", "not valid TOML"),
    (BASE + EVENT.replace("time = 0.5", "time = 1.0"), "events[0].time",
     "before experiment.stop"),
    (BASE + EVENT.replace("time = 0.5", "time = -1.0"), "events[0].time", "from experiment.start"),
    (BASE + EVENT.replace('"controller"', '"boat"'), "events[0].instance", "names no instance"),
    (BASE + EVENT.replace("value = 5.0", "value = \"deep\""), "events[0].value",
     "must be a number"),
    (BASE + EVENT.replace("value = 5.0\n", ""), "events[0].value", "missing"),
    (BASE + EVENT + "at = 2\n", "events[0].at", "allowed keys are time, instance"),
])
def test_structure_errors_name_file_key_and_what_is_allowed(tmp_path, text, key, fragment):
    if key is None:  # the base scenario itself is fine
        assert load_scenario(write(tmp_path, text)).n_steps == 100
        return
    error = error_of(tmp_path, text)
    assert error.key == key
    assert fragment in error.problem


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "nope.toml")


@pytest.fixture(scope="module")
def descriptions(fmus):
    return {"plant": read_model_description(fmus["UnderwaterVehicle"]),
            "controller": read_model_description(fmus["DepthHeadingPD"]),
            "feedforward": read_model_description(fmus["DepthHeadingFeedforward"]),
            "lqr": read_model_description(fmus["DepthHeadingLQR"]),
            "sensors": read_model_description(fmus["Sensors"]),
            "actuators": read_model_description(fmus["Actuators"])}


def bind(tmp_path, text, descriptions, names=("plant", "controller")):
    scenario = load_scenario(write(tmp_path, text))
    return scenario.bind({name: descriptions[name] for name in names})


@pytest.mark.parametrize("extra,key,fragment", [
    ("[instances.plant.parameters]\nwave_hieght = 2.0\n", "instances.plant.parameters.wave_hieght",
     "has no variable 'wave_hieght'"),
    ("[instances.plant.parameters]\nz = 2.0\n", "instances.plant.parameters.z",
     "causality 'output'"),
    ("[instances.plant.parameters]\nwave_model = 1.5\n", "instances.plant.parameters.wave_model",
     "is Integer"),
    ("[instances.plant.parameters]\nwind_speed = \"fast\"\n",
     "instances.plant.parameters.wind_speed", "is Real"),
    ("[[connections]]\nfrom = \"plant.depth\"\nto = \"controller.z\"\n", "connections[0].from",
     "has no variable 'depth'"),
    ("[[connections]]\nfrom = \"boat.z\"\nto = \"controller.z\"\n", "connections[0].from",
     "names no instance"),
    ("[[connections]]\nfrom = \"plant.z\"\nto = \"controller.thrust\"\n", "connections[0].to",
     "must end at an input"),
    ("[[connections]]\nfrom = \"controller.z\"\nto = \"plant.thrust\"\n", "connections[0].from",
     "must start at an output"),
    ("[[connections]]\nfrom = \"plant.z\"\nto = \"controller.z\"\n"
     "[[connections]]\nfrom = \"plant.x\"\nto = \"controller.z\"\n", "connections[1].to",
     "already fed"),
    ("[record]\nvariables = [\"plant.depth\"]\n", "record.variables[0]", "no variable 'depth'"),
    (EVENT.replace('"controller"', '"plant"').replace("depth_setpoint", "wind_speed"),
     "events[0].parameter", "not a tunable parameter"),
    (EVENT.replace("depth_setpoint", "depth_goal"), "events[0].parameter",
     "has no variable 'depth_goal'"),
    (EVENT.replace("depth_setpoint", "z"), "events[0].parameter", "not a tunable parameter"),
])
def test_binding_errors(tmp_path, descriptions, extra, key, fragment):
    with pytest.raises(ScenarioError) as error:
        bind(tmp_path, BASE + extra, descriptions)
    assert error.value.key == key and fragment in error.value.problem


def test_type_mismatch_in_a_connection(tmp_path):
    def variable(name, causality, kind):
        return types.SimpleNamespace(name=name, causality=causality, type=kind, start=None)
    fakes = {"a": types.SimpleNamespace(modelVariables=[variable("n", "output", "Integer")]),
             "b": types.SimpleNamespace(modelVariables=[variable("x", "input", "Real")])}
    scenario = parse_scenario({"experiment": {"stop": 1.0, "step": 0.1},
                               "instances": {"a": {"fmu": "a.fmu"}, "b": {"fmu": "b.fmu"}},
                               "connections": [{"from": "a.n", "to": "b.x"}]}, "fake.toml")
    with pytest.raises(ScenarioError, match="types must match") as error:
        scenario.bind(fakes)
    assert error.value.key == "connections[0]"


def test_implicit_connections_by_name(tmp_path, descriptions):
    connections, record = bind(tmp_path, BASE, descriptions)
    pairs = {(c.source, c.target) for c in connections}
    assert ("plant.z", "controller.z") in pairs and ("controller.thrust", "plant.thrust") in pairs
    assert len(connections) == 9
    assert "plant.z" in record and "controller.fin_pitch_moment" in record
    text = BASE.replace("DepthHeadingPD.fmu", "DepthHeadingFeedforward.fmu")
    connections, _ = bind(tmp_path, text.replace("instances.controller", "instances.feedforward"),
                          descriptions, ("plant", "feedforward"))
    assert ("plant.flow_dw", "feedforward.flow_dw") in {(c.source, c.target) for c in connections}
    assert len(connections) == 15


def test_ambiguous_implicit_connection(tmp_path, descriptions):
    text = BASE + "[instances.plant2]\nfmu = \"UnderwaterVehicle.fmu\"\n"
    scenario = load_scenario(write(tmp_path, text))
    with pytest.raises(ScenarioError, match="give \\[\\[connections\\]\\] explicitly"):
        scenario.bind({"plant": descriptions["plant"], "plant2": descriptions["plant"],
                       "controller": descriptions["controller"]})


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenarios_bind(path, descriptions):
    scenario = load_scenario(path)
    devices = {"sensors", "actuators"}
    assert set(scenario.instances) - devices == {"plant", "controller"}
    controller = next((kind for kind in ("feedforward", "lqr") if kind in path.stem), "controller")
    connections, record = scenario.bind({"plant": descriptions["plant"],
                                         "controller": descriptions[controller],
                                         **{device: descriptions[device]
                                            for device in devices & set(scenario.instances)}})
    # the paper's 60 s at 0.01 s, but the surfacing mission's 150 s
    assert scenario.n_steps == (15000 if path.stem == "surfacing" else 6000)
    assert "plant.z" in record


SENSORS = BASE + """[instances.sensors]
fmu = "Sensors.fmu"
[[connections]]
from = "sensors.measured_*"
to = "controller.*"
"""


@pytest.mark.parametrize("controller", ["controller", "feedforward", "lqr"])
def test_a_pattern_feeds_the_controller_from_the_sensors(tmp_path, descriptions, controller):
    """Each controller input the sensors measure comes from them; every other
    input (the flow, the plant's commands, the sensors' true signals) by name."""
    names = ("plant", "controller", "sensors")
    pairs = {(c.source, c.target) for c in bind(tmp_path, SENSORS, {
        **descriptions, "controller": descriptions[controller]}, names)[0]}
    inputs = [v.name for v in descriptions[controller].modelVariables if v.causality == "input"]
    measured = {"z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"}
    sensed = measured | {"x", "y", "wave_elevation", "antenna_clearance"}
    assert {target for _, target in pairs} == (
        {f"controller.{name}" for name in inputs}
        | {"plant.thrust", "plant.fin_pitch_moment", "plant.fin_yaw_moment"}
        | {f"sensors.{name}" for name in sensed})
    for name in inputs:
        source = f"sensors.measured_{name}" if name in measured else f"plant.{name}"
        assert (source, f"controller.{name}") in pairs
    assert {("plant." + name, "sensors." + name) for name in sensed} <= pairs


@pytest.mark.parametrize("connection,key,fragment", [
    ('from = "sensors.measured_*"\nto = "controller.z"', "connections[0].from", "one '*'"),
    ('from = "sensors.*_*"\nto = "controller.*"', "connections[0].from", "one '*'"),
    ('from = "*.z"\nto = "controller.*"', "connections[0].from", "one '*'"),
])
def test_a_bad_pattern_is_refused(tmp_path, connection, key, fragment):
    error = error_of(tmp_path, BASE + "[instances.sensors]\nfmu = \"Sensors.fmu\"\n"
                     "[[connections]]\n" + connection + "\n")
    assert error.key == key and fragment in str(error)


def test_a_pattern_that_matches_nothing_is_refused(tmp_path, descriptions):
    text = SENSORS.replace("sensors.measured_*", "sensors.measured*_typo")
    with pytest.raises(ScenarioError, match="matches no output and input pair") as error:
        bind(tmp_path, text, descriptions, ("plant", "controller", "sensors"))
    assert error.value.key == "connections[0]"


def test_overrides_are_checked_again(tmp_path):
    scenario = load_scenario(write(tmp_path, BASE))
    changed = scenario.with_overrides(experiment={"stop": 2.0},
                                      parameters={"plant.wind_speed": 15.0})
    assert changed.n_steps == 200 and changed.instances["plant"].parameters["wind_speed"] == 15.0
    with pytest.raises(ScenarioError, match="experiment.step"):
        scenario.with_overrides(experiment={"step": -1.0})
    with pytest.raises(ScenarioError, match="no instance 'boat'"):
        scenario.with_overrides(parameters={"boat.seed": 1})


def test_cli_reports_a_bad_scenario_in_one_line(tmp_path):
    path = write(tmp_path, BASE.replace("step = 0.01", "step = 0.0"))
    process = subprocess.run([sys.executable, "-m", "uvwaves_orchestrator.cli", "run", str(path)],
                             capture_output=True, text=True, cwd=tmp_path)
    assert process.returncode == 2
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and "experiment.step" in lines[0] and str(path) in lines[0]


def test_a_stop_off_the_step_grid_makes_a_shorter_last_step(tmp_path):
    scenario = load_scenario(write(tmp_path, BASE.replace("step = 0.01", "step = 0.3")))
    assert scenario.n_steps == 4 and scenario.uneven
    assert scenario.last_step == pytest.approx(0.1, abs=1e-12)


def test_fin_angles_that_nothing_feeds_are_refused(tmp_path, descriptions):
    """fin_input = 1 with no Actuators FMU: the plant would read its fins at
    their start angle and ignore the controller's moments; the reader says so
    and what to do. Angles given as values (an open-loop run) are allowed."""
    text = BASE + "[instances.plant.parameters]\nfin_input = 1\n"
    with pytest.raises(ScenarioError, match=r"instances.plant.parameters.fin_input: = 1: the "
                                            r"plant reads its fins' angles .* put the Actuators "
                                            r"FMU between controller and plant"):
        bind(tmp_path, text, descriptions)
    held = text + "stern_plane_angle = -0.05\nrudder_angle = 0.0\n"
    connections, _ = bind(tmp_path, held, descriptions)
    assert ("controller.fin_pitch_moment", "plant.fin_pitch_moment") in [
        (c.source, c.target) for c in connections]
