"""The FMUs in FMI hosts no one here wrote, and on the unhappy path.

Plain ``fmpy.simulate_fmu`` in fresh processes, the Modelica Association's
reference simulator fmusim and OpenModelica's OMSimulator (prebuilt in
``../shared/hosts/``, see its README; ``$UVWAVES_TEST_HOSTS`` moves it): a
refused step ends a run cleanly with every row before it, a bad parameter is
refused at initialization with its name, quickly and in little memory, and
the hosts' results equal ours.
"""

import csv
import json
import os
import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from fmpy import fmi2, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from uvwaves_orchestrator.toolchain import build
from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import ScenarioError, load_scenario, parse_scenario
from uvwaves_orchestrator.cosim.ssp import export_ssp, load_ssp
from machines import run_without_python
from test_native import CLEAN_ENVIRONMENT, unzip

ROOT = pathlib.Path(__file__).resolve().parents[1]
HOSTS = pathlib.Path(os.environ.get("UVWAVES_TEST_HOSTS", ROOT.parent / "shared" / "hosts"))


def host(relative, executable=True):
    path = HOSTS / relative
    if not os.access(path, os.X_OK if executable else os.R_OK):
        pytest.skip(f"{path} is missing: the prebuilt FMI hosts are not on this machine")
    return path


def fresh_python(code, *arguments, timeout=300):
    """``code`` in a new interpreter (nothing of this process's set-up)."""
    run = subprocess.run([sys.executable, "-c", textwrap.dedent(code), *map(str, arguments)],
                         capture_output=True, text=True, timeout=timeout)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------
# plain fmpy after a refused step

_NAN_THRUST = """
    import json, sys
    import numpy as np
    from fmpy import simulate_fmu
    signal = np.array([(0.0, 50.0), (1.995, 50.0), (2.0, np.nan), (5.0, np.nan)],
                      dtype=[("time", float), ("thrust", float)])
    messages = []
    result = simulate_fmu(sys.argv[1], stop_time=5.0, output_interval=0.01, input=signal,
                          logger=lambda *a: messages.append((a[2], a[-1].decode())))
    print(json.dumps({"time": result["time"].tolist(), "z": result["z"].tolist(),
                      "messages": messages}))
"""


def test_plain_fmpy_stops_at_a_refused_step_with_every_row_before_it(fmus):
    """The thrust turns NaN at t = 2 s: fmpy asks fmi2GetBooleanStatus(fmi2Terminated),
    which answers true, records the last successful time and terminates cleanly."""
    outcome = fresh_python(_NAN_THRUST, fmus["UnderwaterVehicle"])
    time = np.array(outcome["time"])
    # 0, 0.01, ..., 2.0, then the last successful time recorded once more
    assert len(time) == 202 and time[-2] == pytest.approx(2.0) and time[-1] == time[-2]
    assert np.all(np.isfinite(outcome["z"]))
    statuses = [status for status, _ in outcome["messages"]]
    assert statuses == [2], outcome["messages"]   # one Discard, no Error
    assert "'thrust' = nan is not finite" in outcome["messages"][0][1]


_BAD_PARAMETERS = """
    import json, resource, sys, time
    from fmpy.fmi1 import FMICallException
    from fmpy import simulate_fmu
    cases = json.loads(sys.argv[2])
    found = []
    simulate_fmu(sys.argv[1], stop_time=0.01)   # the first instance's start-up, not measured
    for name, value in cases:
        messages = []
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        start = time.perf_counter()
        try:
            simulate_fmu(sys.argv[1], stop_time=1.0, start_values={name: value},
                         logger=lambda *a: messages.append((a[2], a[-1].decode())))
            status = 0
        except FMICallException as error:
            status = error.status
        found.append({"name": name, "status": status, "messages": messages,
                      "seconds": time.perf_counter() - start,
                      "grown_kB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before})
    print(json.dumps(found))
"""


def test_bad_parameters_are_refused_at_initialization_quickly(fmus):
    """Values that once hung the host, killed it out of memory or ran without
    precision: each an Error of exitInitializationMode naming it, within a
    second, the process's peak memory flat."""
    cases = [("water_depth", 1.0), ("n_waves", 2**31 - 1), ("n_waves", 10**7),
             ("max_step", 1e-12), ("y0", 1e300), ("x0", -2e6)]
    found = fresh_python(_BAD_PARAMETERS, fmus["UnderwaterVehicle"], json.dumps(cases))
    for case in found:
        assert case["status"] == 3, case
        assert [status for status, _ in case["messages"]] == [3], case
        message = case["messages"][0][1]
        assert f"'{case['name']}'" in message and "not allowed" in message, case
        assert case["seconds"] < 1.0 and case["grown_kB"] < 20_000, case
    depth = next(case for case in found if case["name"] == "water_depth")["messages"][0][1]
    assert "lowest point 12.15 m deep" in depth   # z0 = 12 m plus the half draft, 0.15 m


def _slave(path, directory):
    """An instance in this process with a logger of its own (kept with the slave)."""
    unzip(path, directory)
    description = read_model_description(directory)
    slave = FMU2Slave(guid=description.guid, unzipDirectory=str(directory),
                      modelIdentifier=description.coSimulation.modelIdentifier,
                      instanceName="instance")
    messages = []
    logger = fmi2.fmi2CallbackLoggerTYPE(
        lambda environment, name, status, category, message:
        messages.append((status, message.decode())))
    slave.instantiate(callbacks=fmi2.fmi2CallbackFunctions(
        logger=logger, allocateMemory=fmi2.fmi2CallbackAllocateMemoryTYPE(),
        freeMemory=fmi2.fmi2CallbackFreeMemoryTYPE()))
    return slave, {v.name: v.valueReference for v in description.modelVariables}, messages


def _statuses(slave):
    from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated
    return slave.getBooleanStatus(fmi2Terminated), slave.getRealStatus(fmi2LastSuccessfulTime)


def test_a_step_into_the_sea_bottom_is_refused_for_good(fmus, tmp_path):
    """Sinking at 1 m/s from 19.5 m in 20 m of water: the hull (0.15 m below
    its CB) reaches the bottom after about 0.35 s."""
    messages = []
    result = simulate_fmu(fmus["UnderwaterVehicle"], stop_time=3.0, output_interval=0.01,
                          start_values={"water_depth": 20.0, "z0": 19.5, "w0": 1.0},
                          logger=lambda *a: messages.append((a[2], a[-1].decode())))
    assert [status for status, _ in messages] == [2]
    assert "hit the sea bottom" in messages[0][1] and "water_depth = 20.0 m" in messages[0][1]
    assert 0.3 < result["time"][-1] < 0.4
    assert result["z"][-1] + 0.15 < 20.0 < result["z"][-1] + 0.15 + 0.02


def test_which_refusals_end_the_run(fmus, tmp_path):
    """A step of size 0 is refused with fmi2Terminated false (nothing happened; a
    proper step then works); one that would need more than a million substeps
    of max_step, or a non-finite input, ends the run (true), so that a master
    retrying the same step, as fmpy does, cannot loop."""
    from fmpy.fmi1 import FMICallException
    for refusal in ("substeps", "input"):
        slave, names, messages = _slave(fmus["UnderwaterVehicle"], tmp_path / refusal)
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([names["max_step"]], [1e-5])
        slave.exitInitializationMode()
        with pytest.raises(FMICallException) as refused:
            slave.doStep(0.0, 0.0)
        assert refused.value.status == 2 and _statuses(slave) == (False, 0.0)
        slave.doStep(0.0, 0.01)
        assert _statuses(slave) == (False, pytest.approx(0.01))
        if refusal == "input":
            slave.setReal([names["thrust"]], [float("inf")])
        with pytest.raises(FMICallException) as refused:
            slave.doStep(0.01, 20.0 if refusal == "substeps" else 0.01)   # 2e6 substeps
        assert refused.value.status == 2
        assert _statuses(slave) == (True, pytest.approx(0.01))
        assert [status for status, _ in messages] == [2, 2]
        assert "step size 0.0 must be > 0" in messages[0][1]
        assert ("2000000 substeps of max_step = 1e-05 s" if refusal == "substeps"
                else "'thrust' = inf is not finite") in messages[1][1]
        slave.terminate()
        slave.freeInstance()


def test_fmi3_do_step_says_when_the_simulation_must_end(fmus3, tmp_path):
    """FMI 3.0 has no status functions: doStep's terminateSimulation and
    lastSuccessfulTime carry it (fmpy's own wrapper raises on Discard, so the
    function is called as a C host calls it)."""
    import ctypes
    from fmpy.fmi3 import FMU3Slave
    directory = unzip(fmus3["UnderwaterVehicle"], tmp_path / "plant3")
    description = read_model_description(directory)
    names = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU3Slave(guid=description.guid, unzipDirectory=str(directory),
                      modelIdentifier=description.coSimulation.modelIdentifier,
                      instanceName="plant3")
    slave.instantiate()
    slave.enterInitializationMode(startTime=0.0)
    slave.exitInitializationMode()
    do_step = slave.dll.fmi3DoStep
    do_step.restype = ctypes.c_int
    flags = [ctypes.c_bool() for _ in range(3)]
    last = ctypes.c_double()

    def step(time, size):
        return do_step(ctypes.c_void_p(slave.component), ctypes.c_double(time),
                       ctypes.c_double(size), ctypes.c_bool(True),
                       *[ctypes.byref(flag) for flag in flags], ctypes.byref(last))

    assert step(0.0, 0.01) == 0 and not flags[1].value and last.value == pytest.approx(0.01)
    assert step(0.01, 0.0) == 2 and not flags[1].value   # a retry can mend it
    slave.setFloat64([names["thrust"]], [float("nan")])
    assert step(0.01, 0.01) == 2 and flags[1].value and last.value == pytest.approx(0.01)
    slave.terminate()
    slave.freeInstance()


# --------------------------------------------------------------------------
# fmusim, the Modelica Association's reference simulator

def fmusim(fmu, directory, *options, interface="cs"):
    """Run fmusim under ``env -i`` (``interface`` "cs" or "me"); returns (exit
    status, its CSV rows, the FMI call log)."""
    output, calls = directory / "fmusim.csv", directory / "calls.log"
    run = subprocess.run([str(host("fmusim")), "--interface-type", interface, *map(str, options),
                          "--output-file", str(output), "--log-fmi-calls", "--fmi-log-file",
                          str(calls), str(fmu)], capture_output=True, text=True,
                         env=CLEAN_ENVIRONMENT, cwd=directory, timeout=300)
    rows = list(csv.reader(output.open())) if output.exists() else []
    return run.returncode, rows, calls.read_text() if calls.exists() else ""


def test_fmusim_runs_the_plant_as_fmpy_does(fmus, tmp_path):
    status, rows, calls = fmusim(fmus["UnderwaterVehicle"], tmp_path, "--stop-time", "10",
                                 "--output-interval", "0.01", "--start-value", "thrust", "50")
    assert status == 0, calls[-2000:]
    header = rows[0]
    ours = simulate_fmu(fmus["UnderwaterVehicle"], stop_time=10.0, output_interval=0.01,
                        start_values={"thrust": 50.0})
    assert float(rows[-1][0]) == pytest.approx(10.0) and len(rows) - 1 == len(ours)
    for name in ("x", "z", "theta", "w"):
        theirs = np.array([float(row[header.index(name)]) for row in rows[1:]])
        assert np.max(np.abs(theirs - ours[name])) < 1e-9, name
    assert "-> Error" not in calls and "-> Fatal" not in calls


def _fmusim_device(fmus, tmp_path, name, device, inputs, stop, start_values):
    """A device FMU in the Reference FMUs' host, its inputs held at
    ``inputs`` (and ``start_values`` set): fmusim's outputs against the
    ``device`` (a fastpath class, set up as the FMU) at the same points (1e-12);
    returns the device's outputs."""
    arguments = [item for key, value in {**inputs, **start_values}.items()
                 for item in ("--start-value", key, repr(value))]
    status, rows, calls = fmusim(fmus[name], tmp_path, "--stop-time", repr(stop),
                                 "--output-interval", "0.01", *arguments)
    assert status == 0, calls[-2000:]
    assert "-> Error" not in calls and "-> Fatal" not in calls
    header = rows[0]
    expected = device.run(np.tile([inputs.get(key, 0.0) for key in device.INPUTS],
                                  (len(rows) - 1, 1)), 0.01)
    for column, output in enumerate(device.OUTPUTS):
        theirs = np.array([float(row[header.index(output)]) for row in rows[1:]])
        np.testing.assert_allclose(theirs, expected[:, column], rtol=0, atol=1e-12,
                                   err_msg=output)
    return expected


def test_fmusim_runs_the_sensors_as_fast_sensors_do(fmus, tmp_path):
    """The Sensors FMU in fmusim, its inputs held: FastSensors' measurements
    (no quantization, whose steps a last-bit difference in time could flip)."""
    from uvwaves.fastpath import FastSensors
    from uvwaves.sensors import SensorSettings
    _fmusim_device(fmus, tmp_path, "Sensors", FastSensors(SensorSettings(depth_resolution=0.0)),
                   {"z": 10.0, "theta": 0.05, "u": 1.5, "q": 0.01}, 5.0,
                   {"depth_resolution": 0.0})


def test_fmusim_runs_the_actuators_as_fast_actuators_do(fmus, tmp_path):
    """The Actuators FMU in fmusim, a step command and a moment held: the
    servo's ramp and lag and the propeller's lag of FastActuators."""
    from uvwaves.actuators import ActuatorSettings
    from uvwaves.fastpath import FastActuators
    expected = _fmusim_device(fmus, tmp_path, "Actuators", FastActuators(ActuatorSettings()),
                              {"stern_plane_command": 0.2, "fin_yaw_moment": 10.0,
                               "thrust": 50.0, "u": 2.0}, 3.0, {})
    assert expected[-1, 0] == pytest.approx(0.2, abs=1e-9)   # the ramp and the lag reached it


@pytest.mark.parametrize("name", ["UnderwaterVehicle", "DepthHeadingPD", "DepthHeadingPDC",
                                  "DepthHeadingLQR", "Sensors", "Actuators"])
def test_the_cross_check_files_are_what_fmusim_gets(fmus, tmp_path, name):
    """The FMI cross-check files (uvwaves cross-check: fmpy's reference result
    of the FMU with its _in.csv) against another importer: fmusim run on the
    same FMU with the same input file and options gives the _ref.csv to
    1e-12 (the same points, the inputs sampled on them)."""
    from uvwaves_orchestrator.studies.crosscheck import MAX_OUTPUTS, OPTIONS, write_cross_check
    folder = write_cross_check(fmus[name], tmp_path / name)
    reference = list(csv.reader((folder / f"{name}_ref.csv").open()))
    assert 2 <= len(reference[0]) <= MAX_OUTPUTS + 1
    options = (folder / f"{name}_ref.opt").read_text().splitlines()
    assert [line.split(",")[0] for line in options] == list(OPTIONS)
    status, rows, calls = fmusim(folder / f"{name}.fmu", tmp_path, "--stop-time",
                                 repr(OPTIONS["StopTime"]), "--output-interval",
                                 repr(OPTIONS["StepSize"]), "--input-file",
                                 str(folder / f"{name}_in.csv"))
    assert status == 0, calls[-2000:]
    assert "-> Error" not in calls and "-> Fatal" not in calls
    header = rows[0]
    assert len(rows) == len(reference)
    for column, variable in enumerate(reference[0][1:], start=1):
        ours = np.array([float(row[column]) for row in reference[1:]])
        theirs = np.array([float(row[header.index(variable)]) for row in rows[1:]])
        np.testing.assert_allclose(theirs, ours, rtol=0, atol=1e-12, err_msg=variable)


def test_the_surfacing_missions_plant_runs_in_fmusim_with_no_python(fmus, unzipped, tmp_path):
    """scenarios/surfacing.toml's plant (up from 10 m through the surface,
    60 s awash in the paper's sea, the dive at 90 s) in fmusim in a mount
    namespace where no interpreter can be found, given the scenario's plant
    parameters and, at each communication point, the thrust and fin moments
    the master gave the plant for that step (recorded from the
    co-simulation): it runs the 150 s with no error, Discard or Fatal, and
    up to the event its z, pitch and wetted fraction are the
    co-simulation's within 1e-6 (measured 5e-8 m at 90 s: the
    no-Python backend and the master's Python slave start 5e-15 m apart
    after the first step, and a hull awash in the waves lets that grow).
    The dive after it is the commands replayed open loop on a vehicle
    unstable in pitch without feedback, so it drifts from the closed loop's
    (by centimetres within 10 s): not compared. fmusim has no events; the
    plant has none (the mission's are the controller's)."""
    inputs = ("thrust", "fin_pitch_moment", "fin_yaw_moment")
    compared = ("z", "theta", "wetted_fraction")
    scenario = load_scenario(ROOT / "scenarios" / "surfacing.toml")
    data = scenario.to_dict()
    data["record"] = {"variables": [f"plant.{name}" for name in inputs + compared], "every": 1}
    outcome = run_scenario(parse_scenario(data, "surfacing.toml", ROOT / "scenarios"),
                           tmp_path / "mission", pathlib.Path(fmus["UnderwaterVehicle"]).parent,
                           plot=False)
    assert outcome.ok, outcome.message
    columns, _ = outcome.results()
    time = columns["time"]
    assert np.any(columns["plant.wetted_fraction"] < 1.0) and time[-1] == scenario.stop
    # an input read back after a step is the one that step used: due at its start
    with (tmp_path / "inputs.csv").open("w", newline="") as handle:
        writer = csv.writer(handle, quoting=csv.QUOTE_NONNUMERIC)
        writer.writerow(["time", *inputs])
        for k in range(len(time) - 1):
            writer.writerow([float(time[k])] + [float(columns[f"plant.{name}"][k + 1])
                                                for name in inputs])
    start_values = [item for name, value in data["instances"]["plant"]["parameters"].items()
                    for item in ("--start-value", name, repr(value))]
    output, calls = tmp_path / "fmusim.csv", tmp_path / "calls.log"
    run = run_without_python(
        [str(host("fmusim")), "--interface-type", "cs", "--stop-time", repr(scenario.stop),
         "--output-interval", repr(scenario.step), *start_values, "--input-file",
         str(tmp_path / "inputs.csv"), "--output-file", str(output), "--log-fmi-calls",
         "--fmi-log-file", str(calls), str(fmus["UnderwaterVehicle"])],
        unzipped["UnderwaterVehicle"])
    log = calls.read_text() if calls.exists() else ""
    assert run.returncode == 0, (run.stdout + run.stderr)[-2000:] + log[-2000:]
    assert "-> Error" not in log and "-> Fatal" not in log and "-> Discard" not in log
    rows = list(csv.reader(output.open()))
    header = rows[0]
    assert len(rows) - 1 == len(time)
    closed_loop = time <= scenario.events[0].time
    for name in compared:
        theirs = np.array([float(row[header.index(name)]) for row in rows[1:]])
        np.testing.assert_allclose(theirs[closed_loop], columns[f"plant.{name}"][closed_loop],
                                   rtol=0, atol=1e-6, err_msg=name)


def test_fmusim_stops_cleanly_at_a_refused_step(fmus, tmp_path):
    (tmp_path / "inputs.csv").write_text('"time","thrust"\n0,50\n1.995,50\n2,nan\n5,nan\n')
    status, rows, calls = fmusim(fmus["UnderwaterVehicle"], tmp_path, "--stop-time", "5",
                                 "--output-interval", "0.01", "--input-file", "inputs.csv")
    assert status == 0, calls[-2000:]
    assert "fmi2DoStep" in calls and "-> Discard" in calls
    assert "-> Error" not in calls and "-> Fatal" not in calls
    assert "fmi2GetBooleanStatus" in calls
    assert 1.9 < float(rows[-1][0]) <= 2.0


# --------------------------------------------------------------------------
# OMSimulator, OpenModelica's SSP engine

@pytest.mark.parametrize("name", ["natural_seaway", "natural_seaway_sensors",
                                  "natural_seaway_actuators_retuned"])
def test_omsimulator_runs_the_exported_ssp_unmodified(fmus, tmp_path, name):
    """OpenModelica's master gives our master's depth; through the sensors
    too (three FMUs, the sensors' and the controller's direct feedthrough
    resolved at each communication point as ours does); through the actuators
    (the plant's fin angles, its thrust by an explicit connection) to 5e-5 m:
    the actuators have no direct feedthrough, and which communication point's
    angles and speed each FMU reads is the master's choice (our orderings of
    Gauss-Seidel and Jacobi spread over 1.5e-4 m at 60 s, first order in the
    step; OMSimulator's lies 1.6e-5 m from ours)."""
    executable = host("omsimulator/bin/OMSimulator")
    fmu_dir = fmus["UnderwaterVehicle"].parent
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    system = export_ssp(scenario, tmp_path / f"{name}.ssp", fmu_dir)
    # the step comes from the file (OMSimulator's annotation), not the command line; the
    # stop time OMSimulator takes from its command line only (1 s otherwise)
    run = subprocess.run([str(executable), str(system), "--stopTime=60", "--resultFile=oms.csv"],
                         cwd=tmp_path,
                         capture_output=True, text=True, env=CLEAN_ENVIRONMENT, timeout=600)
    log = run.stdout + run.stderr
    assert run.returncode == 0, log[-3000:]
    assert "0 errors" in log and "Alg. loop" not in log   # every output declares its inputs
    rows = list(csv.reader((tmp_path / "oms.csv").open(), skipinitialspace=True))
    header, last = rows[0], rows[-1]
    assert float(last[0]) == pytest.approx(60.0) and float(rows[2][0]) == pytest.approx(0.01)
    depth = float(last[header.index(f"{name}.system.plant.z")])
    ours = run_scenario(scenario, tmp_path / "ours", fmu_dir, plot=False)
    assert ours.ok
    tolerance = 5e-5 if "actuators" in scenario.instances else 1e-6
    assert depth == pytest.approx(float(ours.results()[0]["plant.z"][-1]), abs=tolerance)


def test_omsimulator_integrates_the_plant_as_model_exchange(fmus, tmp_path):
    """The plant in a system of its own with OMSimulator's CVODE (relative
    tolerance 1e-6), the PD as co-simulation: OMSimulator's master takes that
    system's step from the values at t_k, as our Jacobi does, so its z(60)
    lies within 1e-4 m of our Jacobi run (measured: 5.4e-5) and within 1e-3 m
    of ``uvwaves run`` (Gauss-Seidel; measured: 1.0e-4)."""
    executable = host("omsimulator/bin/OMSimulator")
    fmu_dir = fmus["UnderwaterVehicle"].parent
    scenario = load_scenario(ROOT / "scenarios" / "natural_seaway.toml")
    system = export_ssp(scenario, tmp_path / "natural_seaway.ssp", fmu_dir,
                        model_exchange=("plant",))
    run = subprocess.run([str(executable), str(system), "--stopTime=60", "--resultFile=oms.csv"],
                         cwd=tmp_path, capture_output=True, text=True, env=CLEAN_ENVIRONMENT,
                         timeout=600)
    log = run.stdout + run.stderr
    assert run.returncode == 0 and "0 errors" in log, log[-3000:]
    assert "NumRhsEvals" in log   # CVODE integrated it
    rows = list(csv.reader((tmp_path / "oms.csv").open(), skipinitialspace=True))
    header, last = rows[0], rows[-1]
    assert float(last[0]) == pytest.approx(60.0)
    depth = float(last[header.index("natural_seaway.system.plant_me.plant.z")])
    ours = {algorithm: float(run_scenario(scenario.with_overrides(
        experiment={"algorithm": algorithm}), tmp_path / algorithm, fmu_dir,
        plot=False).results()[0]["plant.z"][-1]) for algorithm in ("gauss-seidel", "jacobi")}
    assert depth == pytest.approx(ours["jacobi"], abs=1e-4)
    assert depth == pytest.approx(ours["gauss-seidel"], abs=1e-3)
    assert depth != ours["gauss-seidel"]   # not the co-simulation interface


def test_an_ssp_for_model_exchange_is_refused_where_it_cannot_be(fmus, tmp_path):
    """Only an FMU with a Model Exchange interface goes into such a system,
    and uvwaves does not run the archive back, saying why."""
    fmu_dir = fmus["UnderwaterVehicle"].parent
    scenario = load_scenario(ROOT / "scenarios" / "natural_seaway.toml")
    with pytest.raises(ScenarioError, match="'controller' is not an instance with a Model "
                                            r"Exchange interface \(those with one: plant\)"):
        export_ssp(scenario, tmp_path / "x.ssp", fmu_dir, model_exchange=("controller",))
    system = export_ssp(scenario, tmp_path / "me.ssp", fmu_dir, model_exchange=("plant",))
    with pytest.raises(ScenarioError, match="System 'plant_me'.*export the scenario without "
                                            "--model-exchange"):
        load_ssp(system)


_OMSIMULATOR_PYTHON = """
    import csv, json, sys
    from OMSimulator import SSP
    model = SSP(sys.argv[1]).instantiate()
    model.setResultFile("python.csv")
    model.setStopTime(60.0)
    model.setFixedStepSize(0.01)   # its Python API does not read the step annotation
    model.initialize()
    model.simulate()
    model.terminate()
    model.delete()
    rows = list(csv.reader(open("python.csv"), skipinitialspace=True))
    print(json.dumps({"time": float(rows[-1][0]),
                      "z": float(rows[-1][rows[0].index("system.plant.z")])}))
"""


def test_omsimulator_python_api_loads_the_exported_ssp(fmus, tmp_path):
    """OMSimulator's own Python SSP reader, in a Python with numpy: the FMUs run on
    that interpreter."""
    library = host("omsimulator/lib/x86_64-linux-gnu/libOMSimulator.so", executable=False).parent
    fmu_dir = fmus["UnderwaterVehicle"].parent
    scenario = load_scenario(ROOT / "scenarios" / "natural_seaway.toml")
    system = export_ssp(scenario, tmp_path / "natural_seaway.ssp", fmu_dir)
    run = subprocess.run([sys.executable, "-c", textwrap.dedent(_OMSIMULATOR_PYTHON),
                          str(system)], capture_output=True, text=True, cwd=tmp_path,
                         timeout=600, env={**os.environ, "PYTHONPATH": str(library),
                                           "LD_LIBRARY_PATH": str(library)})
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    found = json.loads(run.stdout.strip().splitlines()[-1])
    ours = run_scenario(scenario, tmp_path / "ours", fmu_dir, plot=False)
    assert found["time"] == pytest.approx(60.0)
    assert found["z"] == pytest.approx(float(ours.results()[0]["plant.z"][-1]), abs=1e-6)


_EXTREMES = """
    import json, math, resource, sys, time
    from fmpy import read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
    directory, steps = sys.argv[1], int(sys.argv[2])
    description = read_model_description(directory)
    outputs = [v.valueReference for v in description.modelVariables if v.causality == "output"]
    messages = []
    callbacks = fmi2CallbackFunctions(
        logger=fmi2CallbackLoggerTYPE(lambda e, n, s, c, m: messages.append((s, m.decode()))),
        allocateMemory=fmi2CallbackAllocateMemoryTYPE(), freeMemory=fmi2CallbackFreeMemoryTYPE())
    reals = [0.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, math.nan, math.inf, -math.inf, 1e-9, 1e9]
    integers = [0, -1, 1, 3, 64, 65, 2**31 - 1, -2**31]
    found = []
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for variable in description.modelVariables:
        if variable.causality not in ("parameter", "input"):
            continue
        for value in integers if variable.type == "Integer" else reals:
            messages.clear()
            slave = FMU2Slave(guid=description.guid, unzipDirectory=directory,
                              modelIdentifier=description.coSimulation.modelIdentifier,
                              instanceName="extremes")
            slave.instantiate(callbacks=callbacks)
            start = time.perf_counter()
            case = {"name": variable.name, "value": repr(value), "init": 0, "steps": 0,
                    "refused": 0, "largest_output": 0.0}
            try:
                slave.setupExperiment(startTime=0.0)
                slave.enterInitializationMode()
                setter = slave.setInteger if variable.type == "Integer" else slave.setReal
                setter([variable.valueReference], [value])
                slave.exitInitializationMode()
            except FMICallException as error:
                case["init"] = error.status
            for k in range(steps if case["init"] == 0 else 0):
                try:
                    slave.doStep(k * 0.05, 0.05)
                except FMICallException as error:
                    case["refused"] = error.status
                    break
                case["steps"] += 1
                for output in slave.getReal(outputs):   # NaN counts as infinitely large
                    case["largest_output"] = max(case["largest_output"], abs(output)
                                                 if output == output else math.inf)
            if case["init"] == 0:
                slave.terminate()
            slave.freeInstance()
            case["seconds"] = time.perf_counter() - start
            case["messages"] = [m for m in messages if m[0] > 0]
            found.append(case)
    print(json.dumps({"cases": found,
                      "grown_kB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before}))
"""
#: Steps each fuzzed run takes (0.05 s each), and the largest output it may
#: give [SI units]: beyond it a value is absurd for any vehicle, sensor or servo.
FUZZ_STEPS, ABSURD = 200, 1e6


@pytest.fixture(scope="module")
def every_fmu(fmus, build_fmu, tmp_path_factory):
    """{name: FMI 2.0 FMU} of everything the build makes: the plant, the
    controllers, the devices, the C controller and the benchmark fixtures."""
    folder = tmp_path_factory.mktemp("fixtures")
    return {**fmus, **{name: build_fmu.build_one(name, folder, 2)
                       for name in build_fmu.BENCHMARK_FMUS}}


@pytest.mark.parametrize("name", [*build.FMUS, *build.C_FMUS, *build.BENCHMARK_FMUS])
def test_extreme_values_of_every_parameter_and_input_end_in_a_message(every_fmu, name,
                                                                      tmp_path):
    """Every parameter and input of every FMU set in turn to zero, -1, the
    extremes of a double (tiny, huge, NaN, infinite), 1e+-9 or an Int32's
    extremes: each run is refused (Error at initialization, Discard in a
    step) with one message naming the variable (a rule across parameters
    names it with the other), or takes its 200 steps with
    every output finite and below ABSURD in SI units; none takes over a
    second, and memory stays flat."""
    directory = unzip(every_fmu[name], tmp_path / name)
    outcome = fresh_python(_EXTREMES, directory, FUZZ_STEPS, timeout=900)
    cases = outcome["cases"]
    assert cases and outcome["grown_kB"] < 100_000
    failed = []
    for case in cases:
        statuses = [status for status, _ in case["messages"]]
        if case["init"] == 3:
            text = case["messages"][0][1] if statuses == [3] else ""
            ok = f"'{case['name']}'" in text or f" {case['name']} = " in text
        elif case["refused"]:
            ok = case["refused"] == 2 and statuses == [2] and "refused" in case["messages"][0][1]
        else:
            ok = (case["init"] == 0 and statuses == [] and case["steps"] == FUZZ_STEPS
                  and case["largest_output"] < ABSURD)
        if not ok or case["seconds"] >= 1.0:
            failed.append(case)
    assert failed == [], f"{len(failed)} of {len(cases)} cases: {failed[:6]}"
