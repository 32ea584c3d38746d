"""The UnderwaterVehicle and DepthHeadingPD FMUs, driven through fmpy."""

import json
import math
import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

import uvwaves
from fmu_instance import Instance, check_refusals, run_plain_fmpy

MEASUREMENTS = ["z", "phi", "theta", "psi", "q", "r"]
COMMANDS = ["thrust", "fin_pitch_moment", "fin_yaw_moment"]
STATE_OUTPUTS = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
NATURAL = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)


@pytest.fixture
def instances():
    """Instances created in a test; all are closed afterwards."""
    created = []

    def make(path, name="instance", **kwargs):
        instance = Instance(path, name=name, **kwargs)
        created.append(instance)
        return instance

    yield make
    for instance in created:
        instance.close()


def cosimulate(plant, controller, duration, step, record=("z",)):
    """Gauss-Seidel, controller first: t_k = k h, inputs held over each step."""
    n_steps = round(duration / step)
    measured = [v.name for v in controller.description.modelVariables if v.causality == "input"]
    history = [plant.get(list(record))]
    for k in range(n_steps):
        time = k * step
        controller.set(dict(zip(measured, plant.get(measured))))
        plant.set(dict(zip(COMMANDS, controller.get(COMMANDS))))
        assert controller.step(time, step) == "ok"
        assert plant.step(time, step) == "ok"
        history.append(plant.get(list(record)))
    return np.array(history)


def run_plant(plant, duration, step, start=0.0):
    history = []
    for k in range(round(duration / step)):
        assert plant.step(start + k * step, step) == "ok"
        history.append(plant.get(STATE_OUTPUTS))
    return np.array(history)


# --------------------------------------------------------------------------
# model description

@pytest.mark.parametrize("name", ["UnderwaterVehicle", "DepthHeadingPD", "DepthHeadingFeedforward",
                                  "Sensors", "Actuators"])
def test_fmus_validate(fmus, name):
    assert validate_fmu(str(fmus[name])) == []


def test_plant_interface(fmus):
    description = read_model_description(fmus["UnderwaterVehicle"])
    variables = {v.name: v for v in description.modelVariables}
    assert description.coSimulation.canGetAndSetFMUstate
    assert description.coSimulation.canSerializeFMUstate
    for name, unit in (("thrust", "N"), ("fin_pitch_moment", "N.m"), ("fin_yaw_moment", "N.m")):
        assert variables[name].causality == "input" and variables[name].unit == unit
    outputs = STATE_OUTPUTS + ["wave_elevation", "flow_u", "flow_v", "flow_w", "flow_du",
                               "flow_dv", "flow_dw"]
    for name in outputs:
        assert variables[name].causality == "output"
    for name in ("phi", "theta", "psi", "wave_phase", "wave_heading", "psi0"):
        assert variables[name].unit == "rad" and variables[name].displayUnit == "deg"
    assert variables["flow_du"].unit == "m/s2" and variables["z"].unit == "m"
    expected_starts = {"wave_model": 2, "wind_speed": 10.0, "n_waves": 15, "omega_min": 0.6,
                       "omega_max": 2.0, "seed": 0, "z0": 12.0, "mass": 88.7, "length": 2.0,
                       "beam": 0.27, "draft": 0.30, "r_cm": 0.04, "r_sp": 0.8, "cd0": 0.28,
                       "cd1": 0.0056, "cl_alpha": 0.15, "fin_moment_limit": 69.6,
                       "water_depth": 0.0, "spreading_exponent": 0.0, "max_step": 0.01,
                       "wave_amplitude": 0.7396, "wave_frequency": 0.8603}
    for name, start in expected_starts.items():
        assert variables[name].causality == "parameter", name
        assert float(variables[name].start) == pytest.approx(start), name
    for name in ("wave_model", "n_waves", "seed"):
        assert variables[name].type == "Integer"
    for variable in description.modelVariables:
        assert variable.description, variable.name
        if variable.type == "Real":
            assert variable.unit, variable.name
    units = {unit.name for unit in description.unitDefinitions}
    assert {"m", "rad", "m/s", "rad/s", "m/s2", "N", "N.m", "kg", "kg/m3"} <= units


def test_controller_interface(fmus):
    description = read_model_description(fmus["DepthHeadingPD"])
    variables = {v.name: v for v in description.modelVariables}
    for name in MEASUREMENTS:
        assert variables[name].causality == "input"
    for name in COMMANDS:
        assert variables[name].causality == "output"
    starts = {"depth_setpoint": 10.0, "heading_setpoint": math.radians(10.0), "kp_pitch": 800.0,
              "kd_pitch": 500.0, "kp_yaw": 800.0, "kd_yaw": 500.0, "look_ahead": 3.0,
              "vehicle_length": 2.0, "thrust_command": 50.0, "moment_limit": 69.6}
    for name, start in starts.items():
        assert float(variables[name].start) == pytest.approx(start, rel=1e-15), name
    assert variables["heading_setpoint"].displayUnit == "deg"
    assert variables["kd_pitch"].unit == "N.m.s/rad"


# --------------------------------------------------------------------------
# behaviour

def test_outputs_are_correct_after_initialization(fmus, instances):
    plant = instances(fmus["UnderwaterVehicle"], parameters={"z0": 15.0, "psi0": 0.3, "u0": 1.0,
                                                             "seed": 5})
    z, psi, u = plant.get(["z", "psi", "u"])
    assert (z, u) == (15.0, 1.0) and psi == pytest.approx(0.3, abs=1e-15)
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=5)
    position = np.array((0.0, 0.0, 15.0))
    rotation = uvwaves.dynamics.rotation_matrix(uvwaves.initial_state(position, (0, 0, 0.3))[3:7])
    np.testing.assert_allclose(plant.get(["flow_u", "flow_v", "flow_w"]),
                               rotation.T @ seaway.velocity(position, 0.0), rtol=1e-14)
    assert plant.get(["wave_elevation"])[0] == pytest.approx(seaway.elevation(0, 0, 0), rel=1e-14)
    controller = instances(fmus["DepthHeadingPD"], parameters={})
    expected = uvwaves.DepthHeadingPD()(12.0, 0, 0, 0, 0, 0)
    assert controller.get(COMMANDS) == list(expected)


def test_flow_rate_output_is_the_derivative_of_the_flow_output(fmus, instances):
    plant = instances(fmus["UnderwaterVehicle"], parameters={"u0": 2.0, "q0": 0.05})
    plant.set({"thrust": 50.0, "fin_pitch_moment": 5.0})
    step, flows, rates = 0.001, [], []
    for k in range(3):
        flows.append(plant.get(["flow_u", "flow_v", "flow_w"]))
        rates.append(plant.get(["flow_du", "flow_dv", "flow_dw"]))
        plant.step(k * step, step)
    central = (np.array(flows[2]) - np.array(flows[0])) / (2 * step)
    np.testing.assert_allclose(central, rates[1], rtol=1e-4, atol=1e-7)


def test_cosimulation_reproduces_sampled_monolithic_run_exactly(fmus, instances):
    """Controller-first Gauss-Seidel at h is uvwaves.simulate with the control held over h."""
    plant = instances(fmus["UnderwaterVehicle"], "plant", parameters={})
    controller = instances(fmus["DepthHeadingPD"], "controller", parameters={})
    depth = cosimulate(plant, controller, 20.0, 0.02)[:, 0]
    sampled = uvwaves.simulate(seaway=NATURAL, duration=20.0, step=0.01, control_period=0.02,
                               record_every=2)
    assert np.max(np.abs(depth - sampled.z)) < 1e-12


def test_feedforward_controller_cosimulation(fmus, instances):
    """The feedforward FMU reads the flow outputs too and matches its uvwaves law exactly."""
    description = read_model_description(fmus["DepthHeadingFeedforward"])
    inputs = [v.name for v in description.modelVariables if v.causality == "input"]
    assert inputs == MEASUREMENTS + ["flow_u", "flow_v", "flow_w", "flow_du", "flow_dv", "flow_dw"]
    regular = {"wave_model": 1}
    plant = instances(fmus["UnderwaterVehicle"], "plant", parameters=regular)
    controller = instances(fmus["DepthHeadingFeedforward"], "controller", parameters={})
    depth = cosimulate(plant, controller, 20.0, 0.01)[:, 0]
    sampled = uvwaves.simulate(seaway=uvwaves.Seaway.regular(0.7396, 0.8603),
                               controller=uvwaves.DepthHeadingFeedforward(), duration=20.0,
                               step=0.01, control_period=0.01)
    assert np.max(np.abs(depth - sampled.z)) < 1e-12


def test_cosimulation_converges_to_continuous_control(fmus, instances):
    """Depth difference to the continuous-control run shrinks with h, at first order."""
    reference = uvwaves.simulate(seaway=NATURAL, duration=30.0, step=0.01)
    errors = {}
    for step in (0.04, 0.02, 0.01):
        plant = instances(fmus["UnderwaterVehicle"], f"plant{step}", parameters={})
        controller = instances(fmus["DepthHeadingPD"], f"controller{step}", parameters={})
        depth = cosimulate(plant, controller, 30.0, step)[:, 0]
        stride = round(step / 0.01)
        errors[step] = np.max(np.abs(depth - reference.z[::stride]))
    assert errors[0.04] > errors[0.02] > errors[0.01] > 0.0
    assert errors[0.04] / errors[0.02] == pytest.approx(2.0, rel=0.3)
    assert errors[0.02] / errors[0.01] == pytest.approx(2.0, rel=0.3)
    assert errors[0.01] < 0.02  # metres


def test_plant_alone_matches_simulate_with_fixed_inputs(fmus, instances):
    inputs = (50.0, 8.0, -4.0)
    plant = instances(fmus["UnderwaterVehicle"], parameters={"max_step": 0.01})
    plant.set(dict(zip(COMMANDS, inputs)))
    history = run_plant(plant, 20.0, 0.04)
    reference = uvwaves.simulate(seaway=NATURAL, inputs=inputs, duration=20.0, step=0.01,
                                 record_every=4)
    np.testing.assert_allclose(history[:, :3], reference.state[1:, :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(history[:, 6:], reference.state[1:, 7:], rtol=0, atol=1e-9)


@pytest.mark.parametrize("python_slave", [False, True], ids=["compiled", "python"])
def test_the_plant_of_fin_angles_matches_simulate(fmus, instances, monkeypatch, python_slave):
    """fin_input = 1 with the fins held at angles: the FMU (compiled backend
    and Python slave) and uvwaves.simulate's reference path of the fin model
    agree to 1e-9 over 20 s in the natural seaway; the moment inputs are read
    no more."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    angles = (50.0, -0.04, 0.02)
    plant = instances(fmus["UnderwaterVehicle"], parameters={"max_step": 0.01, "fin_input": 1})
    plant.set({"thrust": 50.0, "stern_plane_angle": angles[1], "rudder_angle": angles[2],
               "fin_pitch_moment": 60.0, "fin_yaw_moment": -60.0})
    history = run_plant(plant, 20.0, 0.04)
    reference = uvwaves.simulate(seaway=NATURAL, inputs=angles, duration=20.0, step=0.01,
                                 record_every=4, fin_input="angles", reference=True)
    np.testing.assert_allclose(history[:, :3], reference.state[1:, :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(history[:, 6:], reference.state[1:, 7:], rtol=0, atol=1e-9)
    assert abs(reference.z[-1] - uvwaves.simulate(seaway=NATURAL, inputs=(50.0, 0, 0),
                                                  duration=20.0, step=0.01).z[-1]) > 0.1


def test_simulate_refuses_a_moment_law_for_fin_angles():
    with pytest.raises(ValueError, match="parameter 'fin_input' = 'angles' is not allowed with "
                                         "the controller DepthHeadingPD"):
        uvwaves.simulate(controller=uvwaves.DepthHeadingPD(), fin_input="angles")


def test_substeps_split_the_communication_step(fmus, instances):
    """h = 0.05 with max_step = 0.02 gives three RK4 substeps of h/3."""
    plant = instances(fmus["UnderwaterVehicle"], parameters={"max_step": 0.02})
    plant.set({"thrust": 50.0})
    history = run_plant(plant, 2.0, 0.05)
    reference = uvwaves.simulate(seaway=NATURAL, inputs=(50.0, 0, 0), duration=2.0,
                                 step=0.05 / 3, record_every=3)
    np.testing.assert_allclose(history[:, 2], reference.z[1:], rtol=0, atol=1e-9)


@pytest.mark.parametrize("step", [0.05, 0.01])
def test_state_restore_and_serialization_are_bit_exact(fmus, instances, step):
    """At h = 0.01 s the state is saved while the seaway's phases come from an
    earlier origin (fastpath: several steps share one), which the state keeps."""
    parameters = {"wave_model": 3, "spreading_exponent": 4.0, "seed": 9, "water_depth": 40.0}
    plant = instances(fmus["UnderwaterVehicle"], "plant", parameters=parameters)
    plant.set({"thrust": 50.0, "fin_pitch_moment": 5.0})
    run_plant(plant, 3.0 + step, step)
    saved = plant.fmu.getFMUstate()
    plant.set({"fin_yaw_moment": 3.0})
    first = run_plant(plant, 3.0, step, start=3.0 + step)
    plant.fmu.setFMUstate(saved)
    plant.set({"fin_yaw_moment": 3.0})
    again = run_plant(plant, 3.0, step, start=3.0 + step)
    assert np.array_equal(first, again)

    data = plant.fmu.serializeFMUstate(saved)
    plant.fmu.freeFMUstate(saved)
    fresh = instances(fmus["UnderwaterVehicle"], "fresh", parameters={"seed": 1, "z0": 30.0})
    restored = fresh.fmu.deSerializeFMUstate(data)
    fresh.fmu.setFMUstate(restored)
    fresh.fmu.freeFMUstate(restored)
    fresh.set({"fin_yaw_moment": 3.0})
    assert np.array_equal(run_plant(fresh, 3.0, step, start=3.0 + step), first)


def test_controller_state_round_trip(fmus, instances):
    controller = instances(fmus["DepthHeadingPD"], parameters={"depth_setpoint": 20.0})
    controller.set({"z": 18.0, "psi": 0.5})
    data = controller.fmu.serializeFMUstate(controller.fmu.getFMUstate())
    before = controller.get(COMMANDS)
    fresh = instances(fmus["DepthHeadingPD"], parameters={})
    fresh.fmu.setFMUstate(fresh.fmu.deSerializeFMUstate(data))
    assert fresh.get(COMMANDS) == before
    fresh.set({"z": 22.0})
    assert fresh.get(COMMANDS)[1] == pytest.approx(
        uvwaves.DepthHeadingPD(depth_setpoint=20.0)(22.0, 0, 0, 0.5, 0, 0)[1])


def test_reset_returns_to_start_values(fmus, instances):
    plant = instances(fmus["UnderwaterVehicle"], parameters={"z0": 30.0, "seed": 4})
    plant.set({"thrust": 50.0})
    run_plant(plant, 1.0, 0.05)
    plant.fmu.reset()
    plant.initialize({})
    assert plant.get(["z"]) == [12.0]
    plant.set({"thrust": 50.0})
    history = run_plant(plant, 1.0, 0.05)
    reference = uvwaves.simulate(seaway=NATURAL, inputs=(50.0, 0, 0), duration=1.0, step=0.01,
                                 record_every=5)
    np.testing.assert_allclose(history[:, 2], reference.z[1:], rtol=0, atol=1e-9)


def test_two_plants_in_one_process_stay_independent(fmus, instances):
    """Two plants with different seas, interleaved, beside the imported uvwaves package."""
    assert "uvwaves" in sys.modules
    a = instances(fmus["UnderwaterVehicle"], "a", parameters={"seed": 1, "z0": 12.0})
    b = instances(fmus["UnderwaterVehicle"], "b", parameters={"wave_model": 1, "z0": 20.0,
                                                              "mass": 90.0})
    for plant in (a, b):
        plant.set({"thrust": 50.0})
    history_a, history_b = [], []
    for k in range(40):
        assert a.step(k * 0.05, 0.05) == "ok" and b.step(k * 0.05, 0.05) == "ok"
        history_a.append(a.get(["z"])[0])
        history_b.append(b.get(["z"])[0])
    ref_a = uvwaves.simulate(seaway=uvwaves.Seaway.pierson_moskowitz(10.0, seed=1),
                             inputs=(50.0, 0, 0), duration=2.0, step=0.01, record_every=5)
    ref_b = uvwaves.simulate(uvwaves.VehicleParameters(mass=90.0),
                             seaway=uvwaves.Seaway.regular(0.7396, 0.8603),
                             state0=uvwaves.initial_state((0, 0, 20.0)), inputs=(50.0, 0, 0),
                             duration=2.0, step=0.01, record_every=5)
    np.testing.assert_allclose(history_a, ref_a.z[1:], rtol=0, atol=1e-9)
    np.testing.assert_allclose(history_b, ref_b.z[1:], rtol=0, atol=1e-9)


def test_same_seed_same_outputs_different_seed_different_sea(fmus, instances):
    runs = []
    for name, seed in (("first", 3), ("second", 3), ("third", 4)):
        plant = instances(fmus["UnderwaterVehicle"], name, parameters={"seed": seed})
        plant.set({"thrust": 50.0})
        runs.append(run_plant(plant, 2.0, 0.05))
    assert np.array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_fmus_run_with_only_fmpy_numpy_and_scipy(fmus, tmp_path):
    """A subprocess without site-packages: only fmpy, numpy, scipy (and fmpy's own
    dependencies) are reachable; neither uvwaves nor pythonfmu is, nor numba: the
    plant then steps with the reference implementation and gives the same numbers."""
    code = f"""
        from fmpy import simulate_fmu
        plant = simulate_fmu({str(fmus["UnderwaterVehicle"])!r}, stop_time=2.0,
                             output_interval=0.05, start_values={{"thrust": 50.0}})
        controller = simulate_fmu({str(fmus["DepthHeadingPD"])!r}, stop_time=1.0,
                                  output_interval=0.05, start_values={{"z": 11.0}})
        assert "uvwaves" not in sys.modules
        print(repr(float(plant["z"][-1])), repr(float(controller["fin_pitch_moment"][-1])))
    """
    process = run_plain_fmpy(tmp_path / "site", code)
    assert process.returncode == 0, process.stderr
    final_depth, pitch_command = (float(value) for value in process.stdout.split())
    reference = uvwaves.simulate(seaway=NATURAL, inputs=(50.0, 0, 0), duration=2.0, step=0.01)
    assert final_depth == pytest.approx(reference.z[-1], abs=1e-9)
    assert pitch_command == pytest.approx(uvwaves.DepthHeadingPD()(11.0, 0, 0, 0, 0, 0)[1])


@pytest.mark.parametrize("name", ["UnderwaterVehicle", "DepthHeadingPD"])
def test_an_fmus_python_code_stays_in_its_bundle(fmus, tmp_path, name):
    """A plain fmpy process that has uvwaves and pythonfmu imported runs an FMU's
    Python slave: the FMU's code is its own copy (its bundle), the host's
    modules are the same objects afterwards, every module loaded from the
    FMU's files is named inside its bundle (or is its script module), and a
    package the bundle does not hold (numpy) is the host's."""
    code = textwrap.dedent(f"""
        import json, os, sys
        import numpy, pythonfmu, uvwaves, uvwaves.waves
        from fmpy import extract, simulate_fmu
        os.environ["UVWAVES_PYTHON_SLAVE"] = "1"
        host = dict(sys.modules)
        folder = str(extract({str(fmus[name])!r}, {str(tmp_path / "unzipped")!r}))
        simulate_fmu(folder, stop_time=0.5, output_interval=0.1)
        entry = open(os.path.join(folder, "resources", "slavemodule.txt")).read().strip()
        bundle = sys.modules[entry].Model.__module__.split(".")[0]
        loaded = {{n: getattr(m, "__file__", None) for n, m in sys.modules.items() if n not in host}}
        print(json.dumps({{
            "bundle": bundle, "entry": entry,
            "outside": sorted(n for n, f in loaded.items() if f and f.startswith(folder)
                              and n.split(".")[0] not in (entry, bundle)),
            "copies": sorted(n for n in loaded if n.startswith(bundle + ".uvwaves.")),
            "host_kept": all(sys.modules[n] is m for n, m in host.items() if n in sys.modules),
            "numpy": sys.modules[bundle + ".uvwaves.waves"].np is numpy,
            "waves": sys.modules[bundle + ".uvwaves.waves"].__file__.startswith(folder)}}))
    """)
    process = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=120)
    assert process.returncode == 0, process.stderr
    found = json.loads(process.stdout.strip().splitlines()[-1])
    assert found["bundle"].startswith("uvwaves_bundle_")
    assert found["outside"] == []
    assert f"{found['bundle']}.uvwaves.validation" in found["copies"]
    assert found["host_kept"] and found["numpy"] and found["waves"]


# --------------------------------------------------------------------------
# bad input

@pytest.mark.parametrize("parameters,name", [
    ({"n_waves": 0}, "n_waves"), ({"omega_min": 2.5}, "omega_min"),
    ({"omega_min": 2.0}, "omega_min"), ({"mass": -1.0}, "mass"), ({"length": 0.0}, "length"),
    ({"beam": -0.3}, "beam"), ({"draft": 0.0}, "draft"), ({"rho": 0.0}, "rho"),
    ({"max_step": 0.0}, "max_step"), ({"z0": -3.0}, "z0"),
    ({"z0": -0.2, "wave_model": 0}, "z0"), ({"wave_model": 7}, "wave_model"), ({"wind_speed": -2.0}, "wind_speed"),
    ({"water_depth": -10.0}, "water_depth"), ({"seed": -1}, "seed"),
    ({"wave_model": 3, "peak_period": 0.0}, "peak_period"),
])
def test_invalid_parameter_fails_initialization_without_fatal(fmus, instances, parameters, name):
    plant = instances(fmus["UnderwaterVehicle"], parameters=parameters)
    assert plant.initialization == "error"   # fmi2ExitInitializationMode returned fmi2Error
    errors = [message for status, message in plant.messages if status == "error"]
    assert len(errors) == 1, plant.messages
    assert f"'{name}'" in errors[0] and "allowed" in errors[0]
    # the instance is in FMI's Error state: a step is refused, naming why
    assert plant.step(0.0, 0.01) == "error"
    assert "fmi2DoStep is not allowed in state Error" in plant.messages[-1][1]
    assert f"'{name}'" in plant.messages[-1][1]
    plant.get(["z"])  # the instance is still alive and answers


def test_invalid_controller_parameter(fmus, instances):
    controller = instances(fmus["DepthHeadingPD"], parameters={"look_ahead": 0.0})
    assert controller.initialization == "error"
    assert any(status == "error" and "'look_ahead'" in message
               for status, message in controller.messages)
    assert controller.step(0.0, 0.01) == "error"


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_nonfinite_input_discards_and_keeps_last_outputs(fmus, instances, value):
    plant = instances(fmus["UnderwaterVehicle"], parameters={})
    plant.set({"thrust": 50.0})
    run_plant(plant, 1.0, 0.05)
    last = plant.get(STATE_OUTPUTS)
    plant.set({"fin_pitch_moment": value})
    assert plant.step(1.0, 0.05) == "discard"
    status, message = plant.messages[-1]
    assert status == "discard" and "'fin_pitch_moment'" in message and "t = 1.0 s" in message
    assert plant.get(STATE_OUTPUTS) == last
    controller = instances(fmus["DepthHeadingPD"], parameters={})
    good = controller.get(COMMANDS)
    controller.set({"z": value})
    assert controller.get(COMMANDS) == good
    assert controller.step(0.0, 0.05) == "discard"
    assert "'z'" in controller.messages[-1][1]


def test_leaving_the_water_discards_with_time_and_keeps_last_outputs(fmus, instances):
    """Launched up at 6 m/s from 0.5 m, the hull crosses the surface and then
    leaves the water within some steps of 0.02 s: that step Discards, naming
    its time, and the outputs stay those of the last step taken."""
    plant = instances(fmus["UnderwaterVehicle"], parameters={"z0": 0.5, "w0": -6.0,
                                                              "wave_model": 1})
    last, status, time, steps = None, "ok", 0.0, 0
    while status == "ok" and time < 1.0:
        last = plant.get(STATE_OUTPUTS)
        status = plant.step(time, 0.02)
        time += 0.02
        steps += 1
    assert status == "discard" and steps > 3
    message = plant.messages[-1][1]
    assert "left the water" in message and "t = " in message and "lowest point" in message
    assert plant.get(STATE_OUTPUTS) == last
    assert all(math.isfinite(value) for value in last)


def test_log_messages_escape_percent(fmus):
    """A '%' in a message would be read as a printf directive by the host's logger."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "fmu_src"))
    try:
        from uvwaves_fmi.core import escape as _escape
    finally:
        sys.path.pop(0)
    assert _escape("100% of %s and %d") == "100%% of %%s and %%d"


def test_many_instances_in_one_process(fmus):
    """pythonfmu 0.7.0's loader drops a reference to the script's namespace at every
    instantiation; the adapter makes up for it. A sweep instantiates hundreds of times."""
    for k in range(40):
        for name in ("DepthHeadingPD", "UnderwaterVehicle"):
            instance = Instance(fmus[name], name=f"{name}{k}", parameters={})
            assert instance.step(0.0, 0.01) == "ok"
            instance.close()


def test_outputs_can_be_read_in_initialization_mode(fmus, instances):
    """FMI 2.0 lets a master read calculated outputs before exitInitializationMode
    (libcosim does): they follow the values set so far."""
    plant = instances(fmus["UnderwaterVehicle"], initialize=False)
    plant.fmu.setupExperiment(startTime=0.0)
    plant.fmu.enterInitializationMode()
    plant.set({"z0": 15.0})
    assert plant.get(["z"]) == [15.0]
    plant.fmu.exitInitializationMode()
    controller = instances(fmus["DepthHeadingPD"], initialize=False)
    controller.fmu.setupExperiment(startTime=0.0)
    controller.fmu.enterInitializationMode()
    controller.set({"z": 11.0})
    assert controller.get(["fin_pitch_moment"]) == [69.6]
    controller.set({"z": 10.0})
    assert controller.get(["fin_pitch_moment"]) == [
        pytest.approx(uvwaves.DepthHeadingPD()(10.0, 0, 0, 0, 0, 0)[1])]
    controller.fmu.exitInitializationMode()


# --------------------------------------------------------------------------
# tunable parameters: a law's set-points between steps

_PD_INPUTS = {"z": 10.2, "theta": 0.02, "psi": 0.17, "q": 0.01, "r": -0.02, "w": 0.1, "u": 2.0}


@pytest.mark.parametrize("python_slave", [False, True], ids=["compiled", "python"])
def test_a_law_takes_a_new_set_point_between_steps(fmus, monkeypatch, python_slave):
    """A controller's parameters are tunable: its depth set-point set between
    steps gives at once the commands of a controller started with it; one
    out of range is refused (Error, its message naming it) and the one before
    kept; the plant's parameters stay fixed after initialization."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    path = fmus["DepthHeadingPD"]
    description = read_model_description(str(path))
    variability = {v.name: v.variability for v in description.modelVariables}
    assert variability["depth_setpoint"] == "tunable" and variability["kp_pitch"] == "tunable"
    inputs = {name: value for name, value in _PD_INPUTS.items() if name in variability}
    commands = ["thrust", "fin_pitch_moment", "fin_yaw_moment"]
    moving = Instance(path, "moving")
    fresh = Instance(path, "fresh", parameters={"depth_setpoint": 10.3})
    try:
        for instance in (moving, fresh):
            instance.set(inputs)
            assert instance.step(0.0, 0.1) == "ok"
        before = moving.get(commands)
        moving.set({"depth_setpoint": 10.3})
        after = moving.get(commands)
        assert after == fresh.get(commands) and after != before
        with pytest.raises(Exception):
            moving.set({"depth_setpoint": 1e6})
        assert "depth_setpoint" in moving.messages[-1][1] and "1000000.0" in moving.messages[-1][1]
        assert moving.get(["depth_setpoint"]) == [10.3] and moving.get(commands) == after
        assert moving.step(0.1, 0.1) == "ok"
    finally:
        moving.close()
        fresh.close()
    plant = Instance(fmus["UnderwaterVehicle"], "plant")
    try:
        with pytest.raises(Exception):
            plant.set({"wind_speed": 5.0})
        assert "fixed after initialization" in plant.messages[-1][1]
    finally:
        plant.close()


@pytest.fixture(scope="module")
def empty_fmus(build_fmu, tmp_path_factory):
    """The benchmark's fixtures, EmptyPlant and EmptyController (FMI 2.0)."""
    folder = tmp_path_factory.mktemp("empty")
    return {name: build_fmu.build_one(name, folder) for name in build_fmu.BENCHMARK_FMUS}


@pytest.mark.parametrize("python_slave", [False, True], ids=["compiled", "python"])
@pytest.mark.parametrize("name, bad, message, nan_input", [
    ("EmptyPlant", {"n_waves": -1},
     "parameter 'n_waves' = -1 is not allowed: must be a whole number from 1 to 20000", "thrust"),
    ("EmptyController", {"vehicle_length": -1.0},
     "parameter 'vehicle_length' = -1.0 is not allowed: must be > 0 and at most 200 m", "z")],
    ids=["plant", "controller"])
def test_the_empty_fmus_run_compiled_keep_their_outputs_at_zero_and_refuse_alike(
        empty_fmus, monkeypatch, python_slave, name, bad, message, nan_input):
    """``uvwaves bench``'s floor (``empty_step_us``) is that of a compiled FMU,
    as the plant is: the native library runs the empty FMUs with no Python
    unless asked for its Python slave; in both, every output stays 0 through
    steps with inputs set, and a bad parameter and a NaN input are refused
    with the other FMUs' messages."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    instance = Instance(empty_fmus[name], "empty")
    try:
        assert instance.initialization == "ok"
        assert instance.messages[0][1].endswith("asks for it" if python_slave
                                                else "without Python")
        inputs = [v.name for v in instance.description.modelVariables if v.causality == "input"]
        outputs = [v.name for v in instance.description.modelVariables
                   if v.causality == "output"]
        for k in range(5):
            instance.set({input_name: 1.0 + k for input_name in inputs})
            assert instance.step(0.01 * k, 0.01) == "ok"
            assert instance.get(outputs) == [0.0] * len(outputs)
    finally:
        instance.close()
    check_refusals(empty_fmus[name], bad, message, nan_input)
