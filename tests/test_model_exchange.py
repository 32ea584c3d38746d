"""The plant's Model Exchange interface (FMI 2.0): the host integrates the
13 states with its own solver.

The right-hand side is the kernel's (``kernel.body.continuous_derivative``,
docs/theory.rst §12), so a variable-step solver at a tight tolerance must
land where the co-simulation's RK4 with a small step lands, and where an
independent integration of the reference implementation of eq. (3) does
(scipy's DOP853 on ``VehicleModel.derivative``): the bound is 1e-6 in z, θ
and u after 10 s at 50 N. A fixed-step explicit Euler loop in plain fmpy
converges at first order. A state the co-simulation refuses (the hull on the
bottom) stops the integration with the same reason; the Python slave, which
has no Model Exchange interface, is refused at instantiation.
"""

import shutil
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

import uvwaves
from uvwaves.attitude import euler_from_quaternion
from uvwaves.fastpath import FastPlant
from uvwaves.kernel.abi import (DERIVATIVE_VARIABLES, STATE_NOMINALS, STATE_VARIABLES,
                                STEP_REFERENCES, STEP_VARIABLES)
from fmu_instance import Exchanged
from test_hosts import fmusim
from test_native import unzip

NATURAL = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)
THRUST = 50.0
#: z, θ and u: how close Model Exchange lands to the co-simulation and the reference
BOUND = 1e-6


@pytest.fixture(scope="module")
def cosimulation(fmus):
    """The co-simulation plant at 50 N for 10 s, RK4 at 0.001 s: z, θ, u at 10 s."""
    result = simulate_fmu(fmus["UnderwaterVehicle"], stop_time=10.0, output_interval=0.01,
                          start_values={"thrust": THRUST, "max_step": 0.001},
                          output=["z", "theta", "u"])
    return np.array([result[name][-1] for name in ("z", "theta", "u")])


@pytest.fixture(scope="module")
def reference():
    """The reference implementation of eq. (3), integrated by scipy's DOP853
    (relative and absolute tolerance 1e-12): z, θ, u at 10 s."""
    model = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters(), "point")
    run = solve_ivp(lambda t, s: model.derivative(t, s, NATURAL, (THRUST, 0.0, 0.0)),
                    (0.0, 10.0), uvwaves.initial_state(), method="DOP853", rtol=1e-12,
                    atol=1e-12)
    assert run.success
    final = run.y[:, -1]
    quaternion = final[3:7] / np.linalg.norm(final[3:7])
    return np.array([final[2], euler_from_quaternion(quaternion)[1], final[7]])


def test_the_plant_declares_its_states_derivatives_and_nominals(fmus):
    """Both interfaces in one FMU; the 13 states in the kernel's order, each
    derivative's variable naming its state, their nominals, no event
    indicators; fmpy's validation passes."""
    path = fmus["UnderwaterVehicle"]
    assert validate_fmu(str(path)) == []
    description = read_model_description(str(path))
    assert description.modelExchange.modelIdentifier == \
        description.coSimulation.modelIdentifier == "UnderwaterVehicle"
    assert description.numberOfEventIndicators == 0
    derivatives = description.derivatives
    assert [d.variable.name for d in derivatives] == list(DERIVATIVE_VARIABLES)
    assert [d.variable.derivative.name for d in derivatives] == list(STATE_VARIABLES)
    assert [float(d.variable.derivative.nominal or 1.0) for d in derivatives] == \
        list(STATE_NOMINALS)
    inputs = {v.name for v in description.modelVariables if v.causality == "input"}
    for derivative in derivatives:   # the states and the inputs, nothing else
        assert {v.name for v in derivative.dependencies} == set(STATE_VARIABLES) | inputs


def test_the_fmi3_plant_declares_them_too(fmus3):
    """FMI 3.0: the states' derivatives as ContinuousStateDerivative in the
    kernel's order, each naming its state by value reference, with the
    nominals; fmpy's validation passes."""
    path = fmus3["UnderwaterVehicle"]
    assert validate_fmu(str(path)) == []
    description = read_model_description(str(path))
    assert description.modelExchange.modelIdentifier == "UnderwaterVehicle"
    derivatives = description.derivatives
    assert [d.variable.name for d in derivatives] == list(DERIVATIVE_VARIABLES)
    assert [d.variable.derivative.name for d in derivatives] == list(STATE_VARIABLES)
    assert [float(d.variable.derivative.nominal) for d in derivatives] == list(STATE_NOMINALS)


def test_the_fmu_manipulation_toolbox_finds_every_fmu_conforming(built_fmus):
    """The FMU Manipulation Toolbox's checks (the standard's schemas and its
    semantic checks) on every FMU, both versions."""
    fmutool = shutil.which("fmutool")
    if fmutool is None:
        pytest.skip("the FMU Manipulation Toolbox (fmutool) is not installed: the test extra has it")
    for (name, version), path in built_fmus.items():
        run = subprocess.run([fmutool, "-input", str(path), "-check"], capture_output=True,
                             text=True, timeout=300)
        report = run.stdout + run.stderr
        assert run.returncode == 0, report
        assert f"This FMU seems to be compliant with FMI-{version}.0." in report, (name, report)
        assert f"No semantic error against the FMI-{version} standard." in report, (name, report)


@pytest.mark.parametrize("version", [2, 3])
def test_fmpy_model_exchange_lands_where_cosimulation_and_the_reference_do(
        fmus, fmus3, cosimulation, reference, version):
    """FMI 2.0 and 3.0 alike (the FMI 3.0 plant's co-simulation is the FMI 2.0
    one's to the last bit)."""
    plant = (fmus if version == 2 else fmus3)["UnderwaterVehicle"]
    result = simulate_fmu(plant, fmi_type="ModelExchange", solver="CVode",
                          relative_tolerance=1e-10, stop_time=10.0, output_interval=0.1,
                          start_values={"thrust": THRUST}, output=["z", "theta", "u"])
    assert result["time"][-1] == pytest.approx(10.0)
    exchanged = np.array([result[name][-1] for name in ("z", "theta", "u")])
    np.testing.assert_allclose(exchanged, cosimulation, rtol=0, atol=BOUND)
    np.testing.assert_allclose(exchanged, reference, rtol=0, atol=BOUND)
    np.testing.assert_allclose(cosimulation, reference, rtol=0, atol=BOUND)


@pytest.mark.parametrize("version", [2, 3])
def test_fmusim_model_exchange_with_cvode_lands_there_too(fmus, fmus3, tmp_path, cosimulation,
                                                         reference, version):
    plant = (fmus if version == 2 else fmus3)["UnderwaterVehicle"]
    status, rows, calls = fmusim(plant, tmp_path, "--solver", "cvode",
                                 "--tolerance", "1e-10", "--stop-time", "10",
                                 "--output-interval", "0.1", "--start-value", "thrust", "50",
                                 interface="me")
    assert status == 0, calls[-2000:]
    assert "-> Error" not in calls and "-> Fatal" not in calls and "-> Discard" not in calls
    header, last = rows[0], rows[-1]
    assert float(last[0]) == pytest.approx(10.0)
    exchanged = np.array([float(last[header.index(name)]) for name in ("z", "theta", "u")])
    np.testing.assert_allclose(exchanged, cosimulation, rtol=0, atol=BOUND)
    np.testing.assert_allclose(exchanged, reference, rtol=0, atol=BOUND)
    # fmusim integrates the FMU's states with the nominals the FMU gives
    assert f"fmi{version}GetNominalsOfContinuousStates(" in calls
    assert "{10, 10, 10, 1, 1, 1, 1, 1, 1, 1, 0.1, 0.1, 0.1}" in calls


def test_explicit_euler_in_plain_fmpy_converges_at_first_order(fmus, tmp_path):
    """z, θ and u at 2 s for h = 4, 2 and 1 ms against a Euler run at h_f =
    0.125 ms: at first order the differences are C (h - h_f), so the ratio
    of h's to h/2's is (h - h_f) / (h/2 - h_f), 2.07 and 2.14 here (to 5 %;
    second order would give about 4)."""
    fine_step, steps = 0.000125, (0.004, 0.002, 0.001)
    finals = {}
    for step in (*steps, fine_step):
        plant = Exchanged(fmus["UnderwaterVehicle"], tmp_path / str(step), {"thrust": THRUST})
        assert plant.euler(step, 2.0)
        finals[step] = np.array(plant.get("z", "theta", "u"))
        plant.close()
        assert all(status == 0 for status, _ in plant.messages), plant.messages
    differences = {step: np.abs(finals[step] - finals[fine_step]) for step in steps}
    for coarse, fine in zip(steps, steps[1:]):
        expected = (coarse - fine_step) / (fine - fine_step)
        np.testing.assert_allclose(differences[coarse] / differences[fine], expected, rtol=0.05)


def test_the_states_outputs_and_locals_agree(fmus, tmp_path):
    """The outputs x, y, z, u ... r are the states; the quaternion variables
    are the state's and give the Euler angles out; each der(·) variable is
    what getDerivatives returns."""
    plant = Exchanged(fmus["UnderwaterVehicle"], tmp_path / "plant", {"thrust": THRUST})
    assert plant.euler(0.01, 3.0)
    names = ("x", "y", "z", "u", "v", "w", "p", "q", "r")
    np.testing.assert_array_equal(plant.get(*names), plant.x[[0, 1, 2, 7, 8, 9, 10, 11, 12]])
    quaternion = np.array(plant.get(*STATE_VARIABLES[3:7]))
    np.testing.assert_array_equal(quaternion, plant.x[3:7])
    angles = euler_from_quaternion(quaternion / np.linalg.norm(quaternion))
    np.testing.assert_allclose(plant.get("phi", "theta", "psi"), angles, rtol=0, atol=1e-12)
    plant.fmu.getDerivatives(plant._dx, 13)
    np.testing.assert_array_equal(plant.get(*DERIVATIVE_VARIABLES), plant.dx)
    plant.close()


def test_the_fmu_state_continues_bit_for_bit(fmus, tmp_path):
    """getFMUstate at 1 s, on to 2 s; the state set back (and a serialized
    copy of it) gives the same states at 2 s to the bit."""
    plant = Exchanged(fmus["UnderwaterVehicle"], tmp_path / "plant", {"thrust": THRUST})
    assert plant.euler(0.01, 1.0)
    saved, x_saved = plant.fmu.getFMUstate(), plant.x.copy()
    serialized = plant.fmu.serializeFMUstate(saved)
    plant.euler(0.01, 1.0)
    first = plant.x.copy()
    for state in (saved, plant.fmu.deSerializeFMUstate(serialized)):
        plant.fmu.setFMUstate(state)
        plant.fmu.getContinuousStates(plant._x, 13)
        np.testing.assert_array_equal(plant.x, x_saved)
        plant.euler(0.01, 1.0)
        np.testing.assert_array_equal(plant.x, first)
    plant.close()


def test_the_bottom_stops_the_integration_as_it_refuses_a_step(fmus, tmp_path):
    """In 14 m of water the diving plant reaches the bottom: Model Exchange
    stops there with a Warning giving the co-simulation's reason, where the
    co-simulation refuses its step (within a step of 0.01 s)."""
    values = {"thrust": THRUST, "water_depth": 14.0}
    plant = Exchanged(fmus["UnderwaterVehicle"], tmp_path / "plant", values)
    assert not plant.euler(0.001, 10.0)
    status, message = plant.messages[-1]
    assert status == 1 and "completedIntegratorStep: the integration stops at t = " in message
    assert "the hull hit the sea bottom" in message and "water_depth = 14.0 m" in message
    plant.close()
    messages = []
    result = simulate_fmu(fmus["UnderwaterVehicle"], stop_time=10.0, output_interval=0.01,
                          start_values={**values, "max_step": 0.001}, output=["z"],
                          logger=lambda *args: messages.append(args[-1].decode()))
    assert any("the hull hit the sea bottom" in text for text in messages)
    last_good = result["time"][-1]   # the step after it was refused
    assert last_good + 0.001 <= plant.time <= last_good + 0.01 + 1e-9


def test_the_python_slave_has_no_model_exchange(fmus, tmp_path, monkeypatch):
    """Asked to run through Python, the plant refuses a Model Exchange
    instance, saying why, and still makes a co-simulation one."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1")
    path = fmus["UnderwaterVehicle"]
    description = read_model_description(str(path))
    messages = []
    logger = fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, message: messages.append(message.decode()))
    fmu = FMU2Model(guid=description.guid, unzipDirectory=str(unzip(path, tmp_path / "plant")),
                    modelIdentifier="UnderwaterVehicle", instanceName="plant")
    with pytest.raises(Exception):
        fmu.instantiate(callbacks=fmi2CallbackFunctions(logger=logger))
    assert messages[-1] == ("uvwaves: this FMU's Model Exchange interface needs its compiled "
                            "kernel, which cannot run here (UVWAVES_PYTHON_SLAVE=1 asks for "
                            "it); its co-simulation interface can")
    result = simulate_fmu(path, stop_time=0.1, output_interval=0.01)
    assert result["time"][-1] == pytest.approx(0.1)


@pytest.mark.parametrize("python_slave", ["0", "1"], ids=["compiled", "python"])
def test_a_cosimulation_host_reads_the_derivatives_too(fmus, tmp_path, monkeypatch,
                                                       python_slave):
    """The der(·) and quaternion variables of a co-simulation instance, on either
    backend: after a step, what a Model Exchange instance's getDerivatives
    gives at the same state (1e-12); with an input not finite, NaN read with an
    OK status (the step, not a read, refuses the input)."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", python_slave)
    path = fmus["UnderwaterVehicle"]
    description = read_model_description(str(path))
    references = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU2Slave(guid=description.guid, unzipDirectory=str(unzip(path, tmp_path / "cs")),
                      modelIdentifier="UnderwaterVehicle", instanceName="cs")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    slave.setReal([references["thrust"]], [THRUST])
    slave.doStep(0.0, 0.5)
    read = slave.getReal([references[name] for name in (*STATE_VARIABLES, *DERIVATIVE_VARIABLES)])
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "0")
    exchanged = Exchanged(path, tmp_path / "me", {"thrust": THRUST})
    exchanged.x[:] = read[:13]
    exchanged.fmu.setTime(0.5)
    exchanged.fmu.setContinuousStates(exchanged._x, 13)
    exchanged.fmu.getDerivatives(exchanged._dx, 13)
    np.testing.assert_allclose(read[13:], exchanged.dx, rtol=1e-12, atol=1e-12)
    exchanged.close()
    slave.setReal([references["thrust"]], [float("nan")])
    assert np.all(np.isnan(slave.getReal([references[name] for name in DERIVATIVE_VARIABLES])))
    slave.terminate()
    slave.freeInstance()


def test_the_directional_derivative_is_the_jacobian_along_the_seed(fmus, tmp_path):
    """fmi2GetDirectionalDerivative of the derivatives and two outputs over
    the 13 states and the three inputs, along a random seed, at a state
    mid-run: a central difference of the kernel's derivative and outputs
    (FastPlant, step 1e-6) to 1e-5 relative (measured: 4.7e-6 at worst, the
    FMU's being a forward difference); the state and the inputs are as they
    were after it."""
    plant = Exchanged(fmus["UnderwaterVehicle"], tmp_path / "plant", {"thrust": THRUST})
    assert plant.euler(0.01, 2.0)
    inputs = ("thrust", "fin_pitch_moment", "fin_yaw_moment")
    knowns = [plant.references[name] for name in (*STATE_VARIABLES, *inputs)]
    unknowns = [plant.references[name]
                for name in (*DERIVATIVE_VARIABLES, "theta", "wave_elevation")]
    seed = np.random.default_rng(3).normal(size=len(knowns))
    sensitivity = np.array(plant.fmu.getDirectionalDerivative(unknowns, knowns, seed.tolist()))
    x, t = plant.x.copy(), plant.time
    fast = FastPlant(uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters(), "point"),
                     NATURAL)
    references = np.arange(STEP_REFERENCES)

    def evaluate(epsilon):
        state = x + epsilon * seed[:13]
        values = np.zeros(STEP_REFERENCES)
        values[:3] = np.array([THRUST, 0.0, 0.0]) + epsilon * seed[13:]
        outcome, rate = fast.continuous_derivative(t, state, values, references)
        assert outcome == 0 and fast.observe(t, state, values, references) == 0
        outputs = dict(zip(STEP_VARIABLES, values))
        return np.concatenate((rate, [outputs["theta"], outputs["wave_elevation"]]))
    central = (evaluate(1e-6) - evaluate(-1e-6)) / 2e-6
    np.testing.assert_allclose(sensitivity, central, rtol=1e-5,
                               atol=1e-6 * np.abs(central).max())
    plant.fmu.getContinuousStates(plant._x, 13)
    np.testing.assert_array_equal(plant.x, x)
    assert plant.get("thrust") == [THRUST]
    plant.close()
