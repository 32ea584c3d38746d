"""The plant FMU runs where it lands: a native host on a machine with no
Python at all (a mount namespace hiding every interpreter), the compiled
backend's messages and FMU state, and the same FMU on Windows under Wine;
so does a plant built for a vehicle file (REMUS 100), point and strip models.

The host is ``orchestrator/toolchain/plant_host.c``, a C program that drives the FMU
as a C tool does (no Python in its process); the references are fmpy runs of
the same FMU outside.
"""

import math
import pathlib
import shutil
import subprocess
import tempfile

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from fmu_instance import Exchanged, Instance
from machines import run_without_python, windows_host, wine, wine_environment
from uvwaves_orchestrator.toolchain import native as native_code
from uvwaves.sensors import SENSED
from uvwaves.vehicle import MASSES

STEPS = 300


def references(directory, *names):
    variables = {v.name: v.valueReference for v in read_model_description(directory).modelVariables}
    return [str(variables[name]) for name in names]


def plant_arguments(directory, steps=STEPS):
    description = read_model_description(directory)
    return [str(directory), "UnderwaterVehicle", description.guid, str(steps),
            *references(directory, "thrust", "z")]


#: The controller in the loop: the plant outputs it reads, its commands to the plant.
LOOP_INPUTS = ("z", "phi", "theta", "psi", "q", "r")
LOOP_OUTPUTS = ("thrust", "fin_pitch_moment", "fin_yaw_moment")


def _pairs(names):
    """(source, target) pairs of names: a name alone is both."""
    return [(name, name) if isinstance(name, str) else name for name in names]


def controller_arguments(plant, controller, inputs=LOOP_INPUTS, outputs=LOOP_OUTPUTS):
    """The host's --controller block: ``controller`` reads the plant's
    ``inputs`` (names alike on both) and feeds it ``outputs`` (names alike,
    or (controller output, plant input) pairs)."""
    description = read_model_description(controller)
    arguments = ["--controller", str(controller), description.coSimulation.modelIdentifier,
                 description.guid, str(len(inputs))]
    for name in inputs:
        arguments += [*references(plant, name), *references(controller, name)]
    arguments.append(str(len(outputs)))
    for source, target in _pairs(outputs):
        arguments += [*references(controller, source), *references(plant, target)]
    return arguments


def sensors_arguments(plant, sensors):
    """The Sensors FMU fed by the plant, its measured depth printed."""
    return [*controller_arguments(plant, sensors, SENSED, ()), "--controller-output",
            *references(sensors, "measured_z")]


def parse(output):
    lines = output.splitlines()
    return {"z": [float(line.split()[1]) for line in lines if line.startswith("z ")],
            "output": [float(line.split()[1]) for line in lines if line.startswith("output ")],
            "state_output": [tuple(map(float, line.split()[1:])) for line in lines
                             if line.startswith("state_output ")],
            "log": [line[4:] for line in lines if line.startswith("log ")],
            "startup_ms": [float(line.split()[1]) for line in lines
                           if line.startswith("startup_ms ")],
            "state": [tuple(map(float, line.split()[1:])) for line in lines
                      if line.startswith("state ")],
            "lines": lines}


def fmpy_plant_z(path, parameters=None):
    result = simulate_fmu(str(path), stop_time=STEPS * 0.01, output_interval=0.01,
                          start_values={"thrust": 50.0, **(parameters or {})}, output=["z"])
    return float(result["z"][-1])


def fmpy_loop(plant_path, controller_path, inputs=LOOP_INPUTS, outputs=LOOP_OUTPUTS,
              read="thrust", plant_values=None, controller_values=None):
    """The host's loop in fmpy: the plant's outputs to the controller, its
    commands to the plant, both step; the plant's z and the controller's
    output ``read`` at the end. ``plant_values`` and ``controller_values``
    ({name: value}, Integer or Real) are set in initialization mode;
    ``outputs`` are names alike on both or (controller output, plant input)
    pairs."""
    with tempfile.TemporaryDirectory(prefix="uvwaves_loop_") as folder:
        fmus = {}
        for name, path, values in (("plant", plant_path, plant_values),
                                   ("controller", controller_path, controller_values)):
            description = read_model_description(str(path))
            fmu = FMU2Slave(guid=description.guid,
                            unzipDirectory=extract(str(path), f"{folder}/{name}"),
                            modelIdentifier=description.coSimulation.modelIdentifier,
                            instanceName=name)
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            variables = {v.name: v for v in description.modelVariables}
            for key, value in (values or {}).items():
                setter = fmu.setInteger if variables[key].type == "Integer" else fmu.setReal
                setter([variables[key].valueReference], [value])
            fmu.exitInitializationMode()
            vrs = {v.name: v.valueReference for v in description.modelVariables}
            fmus[name] = (fmu, vrs)
        (plant, p), (controller, c) = fmus["plant"], fmus["controller"]
        plant.setReal([p["thrust"]], [50.0])
        pairs = _pairs(outputs)
        for k in range(STEPS):
            controller.setReal([c[n] for n in inputs], plant.getReal([p[n] for n in inputs]))
            if pairs:
                plant.setReal([p[target] for _, target in pairs],
                              controller.getReal([c[source] for source, _ in pairs]))
            controller.doStep(k * 0.01, 0.01)
            plant.doStep(k * 0.01, 0.01)
        z, output = plant.getReal([p["z"]])[0], controller.getReal([c[read]])[0]
        for fmu in (plant, controller):
            fmu.terminate()
            fmu.freeInstance()
    return z, output


def fmpy_euler_z(path, directory, steps=STEPS):
    """z after ``steps`` explicit Euler steps of 0.01 s at 50 N of the plant as a
    Model Exchange FMU in fmpy (the C host's --model-exchange run)."""
    plant = Exchanged(path, directory, {"thrust": 50.0})
    assert plant.euler(0.01, steps * 0.01)
    z = plant.get("z")[0]
    plant.close()
    return z


# --------------------------------------------------------------------------
# a machine with no Python

def test_the_plant_runs_as_model_exchange_with_no_python(native_host, unzipped, fmus, tmp_path):
    """The plant as a Model Exchange FMU, explicit Euler over its derivatives
    in a C host with no interpreter anywhere: fmpy's Euler loop's z to the
    last bit, twice."""
    run = run_without_python([str(native_host), *plant_arguments(unzipped["UnderwaterVehicle"]),
                              "--model-exchange"], unzipped["UnderwaterVehicle"])
    assert run.returncode == 0 and run.stderr == "", (run.stdout, run.stderr)
    result = parse(run.stdout)
    reference = fmpy_euler_z(fmus["UnderwaterVehicle"], tmp_path / "plant")
    assert result["z"] == [reference, reference] and result["log"] == [], result["lines"]
    assert reference != 12.0


def test_the_plant_runs_with_no_python_on_the_machine(native_host, unzipped, fmus):
    """300 steps at 50 N in a C host with no interpreter anywhere: the z fmpy
    gets outside, twice (FreeLibrary, load again), and a clean exit."""
    run = run_without_python([str(native_host), *plant_arguments(unzipped["UnderwaterVehicle"])],
                             unzipped["UnderwaterVehicle"])
    assert run.returncode == 0 and run.stderr == "", (run.stdout, run.stderr)
    result = parse(run.stdout)
    reference = fmpy_plant_z(fmus["UnderwaterVehicle"])
    assert len(result["z"]) == 2 and result["z"][0] == result["z"][1]
    assert abs(result["z"][0] - reference) <= 1e-9, (result["z"], reference)
    assert result["z"][0] != 12.0 and result["log"] == []   # it moved; nothing to report


def test_a_controller_in_the_loop_runs_with_no_python(native_host, unzipped, fmus):
    plant, controller = unzipped["UnderwaterVehicle"], unzipped["DepthHeadingPD"]
    run = run_without_python([str(native_host), *plant_arguments(plant),
                              *controller_arguments(plant, controller)], unzipped["UnderwaterVehicle"])
    assert run.returncode == 0 and run.stderr == "", (run.stdout, run.stderr)
    z = parse(run.stdout)["z"]
    reference, _ = fmpy_loop(fmus["UnderwaterVehicle"], fmus["DepthHeadingPD"])
    assert len(z) == 2 and z[0] == z[1] and abs(z[0] - reference) <= 1e-9, (z, reference)
    assert abs(reference - fmpy_plant_z(fmus["UnderwaterVehicle"])) > 1e-3   # the law acted


def check_sensors_run(run, fmus):
    """The plant and the Sensors FMU in the host, both FMU states saved half
    way and restored: the measured depth fmpy's loop gets, bit for bit (the
    same compiled code), in both rounds and after the restore."""
    assert run.returncode == 0, (run.stdout, run.stderr[-2000:])
    result = parse(run.stdout)
    z, measured = fmpy_loop(fmus["UnderwaterVehicle"], fmus["Sensors"], SENSED, (), "measured_z")
    (first, restored), _ = result["state_output"]
    assert result["output"] == [measured, measured], result["lines"]
    assert first == restored == measured and result["z"] == [z, z], result["lines"]
    assert measured != z and abs(measured - z) < 0.1   # noisy, biased, lagged: near the depth
    assert result["log"] == [], result["lines"]


#: The Actuators FMU in the loop: it reads the plant's speed, moves the fins
#: of a plant taking angles and drives its thrust (a constant angle command
#: and the thrust command set on it).
ACTUATOR_INPUTS = ("u",)
ACTUATOR_OUTPUTS = ("stern_plane_angle", "rudder_angle", ("propeller_thrust", "thrust"))
ACTUATOR_COMMANDS = {"thrust": 50.0, "stern_plane_command": -0.05, "rudder_command": 0.02}


def actuators_arguments(plant, actuators):
    """The host's blocks for the Actuators FMU in the loop with a plant of fin
    angles (fin_input = 1), its stern-plane angle printed."""
    arguments = controller_arguments(plant, actuators, ACTUATOR_INPUTS, ACTUATOR_OUTPUTS)
    for name, value in ACTUATOR_COMMANDS.items():
        arguments += ["--controller-set", *references(actuators, name), repr(value)]
    return arguments + ["--set-integer", *references(plant, "fin_input"), "1",
                        "--controller-output", *references(actuators, "stern_plane_angle")]


def check_actuators_run(run, fmus):
    """The plant of fin angles and the Actuators FMU in the host, both FMU
    states saved half way and restored: fmpy's depth and fin angle bit for
    bit, in both rounds and after the restore."""
    assert run.returncode == 0, (run.stdout, run.stderr[-2000:])
    result = parse(run.stdout)
    z, angle = fmpy_loop(fmus["UnderwaterVehicle"], fmus["Actuators"], ACTUATOR_INPUTS,
                         ACTUATOR_OUTPUTS, "stern_plane_angle", {"fin_input": 1},
                         ACTUATOR_COMMANDS)
    (first, restored), _ = result["state_output"]
    assert result["output"] == [angle, angle] and first == restored == angle, result["lines"]
    assert result["z"] == [z, z], result["lines"]
    assert angle == pytest.approx(-0.05, abs=1e-9)   # the servo reached its command
    assert abs(z - fmpy_plant_z(fmus["UnderwaterVehicle"])) > 1e-3   # the fins acted
    assert result["log"] == [], result["lines"]


#: A device in the loop with the plant: its FMU -> (its host arguments, the check of its run).
DEVICES = {"Sensors": (sensors_arguments, check_sensors_run),
           "Actuators": (actuators_arguments, check_actuators_run)}


@pytest.mark.parametrize("device", list(DEVICES))
def test_a_device_runs_with_no_python(native_host, unzipped, fmus, device):
    plant = unzipped["UnderwaterVehicle"]
    arguments, check = DEVICES[device]
    run = run_without_python([str(native_host), *plant_arguments(plant),
                              *arguments(plant, unzipped[device]), "--state"], unzipped["UnderwaterVehicle"])
    assert run.stderr == "", run.stderr
    check(run, fmus)


def test_a_bad_parameter_gives_its_message_with_no_python(native_host, unzipped):
    plant = unzipped["UnderwaterVehicle"]
    run = run_without_python([str(native_host), *plant_arguments(plant), "--set",
                              *references(plant, "mass"), "-1"], unzipped["UnderwaterVehicle"])
    assert run.returncode == 1 and run.stderr == "", (run.stdout, run.stderr)
    result = parse(run.stdout)
    assert result["log"] == ["3 initialization failed: parameter 'mass' = -1.0 is not allowed: "
                             + MASSES.text], result["lines"]
    assert "failed exit 3" in result["lines"]


def test_a_bad_controller_parameter_gives_its_message_with_no_python(native_host, unzipped):
    plant, controller = unzipped["UnderwaterVehicle"], unzipped["DepthHeadingPD"]
    run = run_without_python([str(native_host), *plant_arguments(plant),
                              *controller_arguments(plant, controller), "--controller-set",
                              *references(controller, "look_ahead"), "0"], unzipped["UnderwaterVehicle"])
    assert run.returncode == 1 and run.stderr == "", (run.stdout, run.stderr)
    result = parse(run.stdout)
    assert result["log"] == ["3 initialization failed: parameter 'look_ahead' = 0.0 is not "
                             "allowed: must be > 0 and at most 100"], result["lines"]


def test_the_fmu_state_continues_bit_for_bit_with_no_python(native_host, unzipped):
    """Saved half way, serialized, deserialized, run on; restored and run again:
    the same z to the last bit, and that of the run never saved."""
    plant = unzipped["UnderwaterVehicle"]
    arguments = [str(native_host), *plant_arguments(plant), "--set",
                 *references(plant, "spreading_exponent"), "3", "--state"]
    run = run_without_python(arguments, unzipped["UnderwaterVehicle"])
    assert run.returncode == 0 and run.stderr == "", (run.stdout, run.stderr)
    result = parse(run.stdout)
    (first, restored), _ = result["state"]
    straight = parse(subprocess.run([str(native_host), *plant_arguments(plant), "--set",
                                     *references(plant, "spreading_exponent"), "3"],
                                    capture_output=True, text=True, timeout=300).stdout)["z"]
    assert first == restored == straight[0]


# --------------------------------------------------------------------------
# the compiled backend's messages are the Python slave's

_BAD_PARAMETERS = [
    {"mass": -1.0}, {"mass": math.nan}, {"length": 5000.0}, {"wave_model": 7},
    {"n_waves": 0}, {"n_waves": 0, "wave_model": 1},   # not checked for a regular wave
    {"omega_min": 2.5}, {"omega_min": 1e-80}, {"seed": -3}, {"jonswap_gamma": 9.0, "wave_model": 3},
    {"r_cm": 0.2}, {"z0": -0.2, "wave_model": 0}, {"water_depth": 12.1}, {"max_step": 1e-9},
    {"x0": 2e6}, {"n_sections": 65}, {"wave_forcing": 2}, {"theta0": math.inf},
    {"current_speed": -0.5}, {"current_direction": math.nan}, {"current_shear_depth": -1.0},
]


def _initialize(path, parameters, python_slave, monkeypatch):
    """(the initialization's status, its messages of Discard and above) with
    the compiled backend or (python_slave) the Python one."""
    monkeypatch.setenv("UVWAVES_PYTHON_SLAVE", "1" if python_slave else "0")
    plant = Instance(path, "plant", parameters=parameters)
    try:
        return plant.initialization, [message for status, message in plant.messages
                                      if status in ("discard", "error", "fatal")]
    finally:
        plant.close()


@pytest.mark.parametrize("parameters", _BAD_PARAMETERS,
                         ids=lambda p: ",".join(f"{k}={v}" for k, v in p.items()))
def test_a_refused_parameter_reads_as_in_python(fmus, parameters, monkeypatch):
    compiled = _initialize(fmus["UnderwaterVehicle"], parameters, False, monkeypatch)
    python = _initialize(fmus["UnderwaterVehicle"], parameters, True, monkeypatch)
    assert compiled == python
    accepted = parameters == {"n_waves": 0, "wave_model": 1}
    assert compiled[0] == ("ok" if accepted else "error"), compiled
    assert len(compiled[1]) == (0 if accepted else 1), compiled


# --------------------------------------------------------------------------
# Windows x86-64, under Wine

@pytest.fixture(scope="module")
def windows(tmp_path_factory, unzipped):
    """(run, the plant's Windows folder): ``run(arguments)`` runs the
    mingw-w64 build of plant_host.c under Wine in a fresh prefix."""
    run = windows_host(tmp_path_factory.mktemp("windows"))
    if not (unzipped["UnderwaterVehicle"] / "binaries" / "win64" / "UnderwaterVehicle.dll").exists():
        pytest.fail("the plant FMU has no Windows binary although mingw-w64 is here")
    return run, "Z:" + str(unzipped["UnderwaterVehicle"])


def test_the_plant_runs_on_windows_under_wine(windows, unzipped, fmus):
    """The FMU's own win64 binary and kernel DLL, loaded by a Windows C host:
    the Linux run's z to 1e-9, twice (FreeLibrary, LoadLibrary again)."""
    run, plant = windows
    result = run([plant, *plant_arguments(unzipped["UnderwaterVehicle"])[1:]])
    assert result.returncode == 0, (result.stdout, result.stderr[-2000:])
    parsed = parse(result.stdout)
    reference = fmpy_plant_z(fmus["UnderwaterVehicle"])
    assert len(parsed["z"]) == 2 and parsed["z"][0] == parsed["z"][1], parsed["lines"]
    assert abs(parsed["z"][0] - reference) <= 1e-9, (parsed["z"], reference)


def test_the_plant_runs_as_model_exchange_on_windows_under_wine(windows, unzipped, fmus,
                                                               tmp_path):
    """The win64 binary's Model Exchange interface in the Windows C host:
    fmpy's Euler loop on Linux to 1e-12, twice."""
    run, plant = windows
    result = run([plant, *plant_arguments(unzipped["UnderwaterVehicle"])[1:], "--model-exchange"])
    assert result.returncode == 0, (result.stdout, result.stderr[-2000:])
    parsed = parse(result.stdout)
    reference = fmpy_euler_z(fmus["UnderwaterVehicle"], tmp_path / "plant")
    assert len(parsed["z"]) == 2 and parsed["z"][0] == parsed["z"][1], parsed["lines"]
    assert abs(parsed["z"][0] - reference) <= 1e-12, (parsed["z"], reference)


def test_a_bad_parameter_gives_its_message_on_windows(windows, unzipped):
    run, plant = windows
    arguments = [plant, *plant_arguments(unzipped["UnderwaterVehicle"])[1:], "--set",
                 *references(unzipped["UnderwaterVehicle"], "omega_min"), "2.5"]
    parsed = parse(run(arguments).stdout)
    assert parsed["log"] == ["3 initialization failed: parameter 'omega_min' = 2.5 is not "
                             "allowed: must be < omega_max = 2.0"], parsed["lines"]


@pytest.mark.parametrize("device", list(DEVICES))
def test_a_device_runs_on_windows(windows, unzipped, fmus, device):
    run, plant = windows
    arguments, check = DEVICES[device]
    host_arguments = [plant, *plant_arguments(unzipped["UnderwaterVehicle"])[1:],
                      *arguments(unzipped["UnderwaterVehicle"], unzipped[device]), "--state"]
    host_arguments[host_arguments.index(str(unzipped[device]))] = "Z:" + str(unzipped[device])
    check(run(host_arguments), fmus)


#: Where the aarch64 C library is for qemu-user (Debian's gcc-aarch64-linux-gnu puts it there).
AARCH64_ROOT = pathlib.Path("/usr/aarch64-linux-gnu")


@pytest.fixture(scope="module")
def fmi3_host(tmp_path_factory):
    """``run(target, plant, *options)``: tests/plant_host3.c, compiled for
    ``target`` ("linux"; "windows" under Wine; "linux-aarch64" under
    qemu-aarch64), on it, running the unzipped FMI 3.0 plant ``plant`` for
    STEPS steps at 50 N (``--model-exchange``: as Model Exchange, explicit
    Euler); its z. Skips where the target's tools are missing."""
    folder = tmp_path_factory.mktemp("fmi3_host")
    runners = {"linux": [], "windows": [wine()],
               "linux-aarch64": [shutil.which("qemu-aarch64"), "-L", str(AARCH64_ROOT)]}

    def run(target, plant, *options):
        runner = runners[target]
        if native_code.compiler(target) is None or None in runner:
            pytest.skip(f"the tools for {target} are missing (mingw-w64 and Wine; "
                        "gcc-aarch64-linux-gnu and qemu-user); .ci/run installs them")
        host = folder / f"plant_host3-{target}{'.exe' if target == 'windows' else ''}"
        if not host.exists():
            native_code.compile_library(
                (pathlib.Path(__file__).parent / "plant_host3.c",), host,
                (native_code._fmi_headers(),), ("-Werror",),
                () if target == "windows" else ("-ldl",), "the FMI 3.0 C host", target,
                shared=False)
        description = read_model_description(plant)
        variables = {v.name: v.valueReference for v in description.modelVariables}
        arguments = [description.coSimulation.modelIdentifier, description.instantiationToken,
                     str(STEPS), str(variables["thrust"]), str(variables["z"])]
        where = "Z:" + str(plant) if target == "windows" else str(plant)
        result = subprocess.run([*runner, str(host), where, *arguments, *options],
                                capture_output=True,
                                text=True, env=wine_environment(), timeout=600)
        assert result.returncode == 0, (target, result.stdout, result.stderr[-2000:])
        return parse(result.stdout)["z"]
    return run


@pytest.fixture(scope="module")
def fmi3_plants(fmus3, build_fmu, tmp_path_factory):
    """{name: unzipped FMI 3.0 plant}: the paper's, and REMUS 100's (a vehicle file's)."""
    folder = tmp_path_factory.mktemp("fmi3_plants")
    remus = build_fmu.build_one(None, folder, 3,
                                vehicle=pathlib.Path(__file__).parents[1] / "vehicles" / "remus100.toml")
    return {name: pathlib.Path(extract(str(path), str(folder / name)))
            for name, path in (("UnderwaterVehicle", fmus3["UnderwaterVehicle"]),
                               ("REMUS100", remus))}


@pytest.fixture(scope="module")
def fmi3_linux_z(fmi3_host, fmi3_plants, fmus, remus):
    """z(3 s) of each FMI 3.0 plant's x86_64-linux binary in the C host,
    checked against fmpy's run of the FMI 2.0 plant (the REMUS one by its
    Python slave) to 1e-12 (its step sizes come from its own time grid, a
    few ulps apart)."""
    references = {"UnderwaterVehicle": fmpy_plant_z(fmus["UnderwaterVehicle"]),
                  "REMUS100": python_slave_z(remus[0], {})}
    found = {}
    for name, plant in fmi3_plants.items():
        z = fmi3_host("linux", plant)
        assert len(z) == 1 and abs(z[0] - references[name]) <= 1e-12, (name, z, references)
        found[name] = z[0]
    return found


@pytest.mark.parametrize("plant", ["UnderwaterVehicle", "REMUS100"])
@pytest.mark.parametrize("target, folder", [("windows", "x86_64-windows"),
                                            ("linux-aarch64", "aarch64-linux")])
def test_the_fmi3_plant_runs_on_other_platforms(fmi3_host, fmi3_plants, fmi3_linux_z, target,
                                                folder, plant):
    """The FMI 3.0 plants' own binaries for Windows (under Wine) and aarch64
    Linux (under qemu-aarch64; its kernel numba's IR emitted for the ARMv8-A
    baseline), in the same C host: x86-64 Linux's z(3 s) to 1e-12 (the
    paper's plant: measured to the last bit on both; REMUS 100's, whose
    vehicle the build packed, one ulp apart: the same model through another
    libm, another instruction set)."""
    path = fmi3_plants[plant]
    if native_code.compiler(target) is not None and not (path / "binaries" / folder).exists():
        pytest.fail(f"the FMI 3.0 plant {plant} has no {folder} binary although its compiler "
                    "is here")
    z = fmi3_host(target, path)
    assert len(z) == 1 and abs(z[0] - fmi3_linux_z[plant]) <= 1e-12, (z, fmi3_linux_z)


@pytest.mark.parametrize("target", ["linux", "windows", "linux-aarch64"])
def test_the_fmi3_plant_runs_as_model_exchange_on_every_platform(fmi3_host, fmi3_plants, fmus,
                                                                 tmp_path, target):
    """The FMI 3.0 paper plant as Model Exchange, explicit Euler in the C host
    on x86-64 Linux, Windows (Wine) and aarch64 (qemu): the FMI 2.0 plant's
    Euler loop in fmpy to 1e-12 (x86-64 Linux: to the last bit)."""
    reference = fmpy_euler_z(fmus["UnderwaterVehicle"], tmp_path / "plant")
    z = fmi3_host(target, fmi3_plants["UnderwaterVehicle"], "--model-exchange")
    assert len(z) == 1 and abs(z[0] - reference) <= 1e-12, (z, reference)
    assert target != "linux" or z[0] == reference


def test_the_fmu_state_continues_bit_for_bit_on_windows(windows, unzipped):
    run, plant = windows
    parsed = parse(run([plant, *plant_arguments(unzipped["UnderwaterVehicle"])[1:],
                        "--state"]).stdout)
    (first, restored), _ = parsed["state"]
    assert first == restored == parsed["z"][0], parsed["lines"]


# --------------------------------------------------------------------------
# a plant built for a vehicle file: its vehicle packed by the build, no Python

#: The REMUS 100 plant's runs: the point model, the strip model in 12
#: sections with the fins taking angles (the stern planes held at 0.05 rad),
#: and the hull of discs through the surface (1 % reserve, the CB 5 cm deep).
VEHICLE_RUNS = {"point": {},
                "strip": {"wave_forcing": 1, "n_sections": 12, "fin_input": 1,
                          "stern_plane_angle": 0.05},
                "surface": {"z0": 0.05, "reserve_buoyancy": 0.01}}


@pytest.fixture(scope="module")
def remus(build_fmu, tmp_path_factory):
    """(the REMUS 100 plant FMU (FMI 2.0), its unzipped folder)."""
    folder = tmp_path_factory.mktemp("remus")
    path = build_fmu.build_one(None, folder, 2,
                               vehicle=pathlib.Path(__file__).parents[1] / "vehicles" / "remus100.toml")
    return path, pathlib.Path(extract(str(path), str(folder / "unzipped")))


def vehicle_plant_arguments(directory, values):
    """The host's arguments for the REMUS 100 plant with ``values`` set."""
    description = read_model_description(directory)
    variables = {v.name: v for v in description.modelVariables}
    arguments = [str(directory), description.coSimulation.modelIdentifier, description.guid,
                 str(STEPS), *references(directory, "thrust", "z")]
    for name, value in values.items():
        flag = "--set-integer" if variables[name].type == "Integer" else "--set"
        arguments += [flag, str(variables[name].valueReference), repr(value)]
    return arguments


def python_slave_z(path, values):
    """z after the host's run, from fmpy with the FMU's Python slave: its
    vehicle made by uvwaves in Python (``Vehicle.plant_tuned``), the reference."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("UVWAVES_PYTHON_SLAVE", "1")
        return fmpy_plant_z(path, values)


@pytest.mark.parametrize("run_name", list(VEHICLE_RUNS))
def test_a_vehicle_files_plant_runs_with_no_python(native_host, unzipped, remus, run_name):
    """The REMUS 100 plant (Myring hull, BEM added mass), point and strip
    models, in the C host with no interpreter anywhere: initialized from the
    table its build packed, the Python slave's z to 1e-12, twice, nothing
    logged."""
    path, folder = remus
    values = VEHICLE_RUNS[run_name]
    run = run_without_python([str(native_host), *vehicle_plant_arguments(folder, values)],
                             unzipped["UnderwaterVehicle"])
    assert run.returncode == 0 and run.stderr == "", (run.stdout, run.stderr)
    result = parse(run.stdout)
    reference = python_slave_z(path, values)
    assert len(result["z"]) == 2 and result["z"][0] == result["z"][1], result["lines"]
    assert abs(result["z"][0] - reference) <= 1e-12, (result["z"], reference)
    assert result["log"] == [], result["lines"]


@pytest.mark.parametrize("forcing", [0, 1], ids=["point", "strip"])
def test_the_plant_crosses_the_surface_with_no_python(native_host, unzipped, fmus, forcing):
    """The paper's plant with 1 % reserve started with its CB 5 cm deep in the
    paper's sea (the hull through the surface: the wetted ellipsoid, or the
    strip sections under their own surfaces), 3 s at 50 N in the C host with
    no interpreter anywhere: the Python slave's z to 1e-12, nothing logged."""
    values = {"z0": 0.05, "reserve_buoyancy": 0.01, "wave_forcing": forcing}
    folder = unzipped["UnderwaterVehicle"]
    run = run_without_python([str(native_host), *vehicle_plant_arguments(folder, values)],
                             folder)
    assert run.returncode == 0 and run.stderr == "", (run.stdout, run.stderr)
    result = parse(run.stdout)
    reference = python_slave_z(fmus["UnderwaterVehicle"], values)
    assert abs(result["z"][0] - reference) <= 1e-12, (result["z"], reference)
    assert result["z"][0] != 0.05 and result["log"] == [], result["lines"]


def test_the_vehicle_files_models_differ(remus):
    """The strip run is another model (not a parameter lost on the way)."""
    path, _ = remus
    point, strip = (python_slave_z(path, VEHICLE_RUNS[name]) for name in ("point", "strip"))
    assert abs(point - strip) > 1e-3, (point, strip)


@pytest.mark.parametrize("run_name", list(VEHICLE_RUNS))
def test_a_vehicle_files_plant_runs_on_windows(windows, remus, run_name):
    """The same REMUS 100 plant's own win64 binary and kernel DLL under Wine:
    the Python slave's z (Linux) to 1e-12."""
    run, _ = windows
    path, folder = remus
    arguments = vehicle_plant_arguments(folder, VEHICLE_RUNS[run_name])
    result = run(["Z:" + arguments[0], *arguments[1:]])
    assert result.returncode == 0, (result.stdout, result.stderr[-2000:])
    z = parse(result.stdout)["z"]
    reference = python_slave_z(path, VEHICLE_RUNS[run_name])
    assert len(z) == 2 and abs(z[0] - reference) <= 1e-12, (z, reference)


@pytest.mark.parametrize("parameters", [
    {"mass": -1.0}, {"z0": -0.1, "wave_model": 0}, {"water_depth": 12.05}, {"n_sections": 65},
    {"fin_position": 0.5}, {"omega_min": 2.5},
], ids=lambda p: ",".join(f"{k}={v}" for k, v in p.items()))
def test_a_vehicle_files_plant_refuses_as_python_does(remus, parameters, monkeypatch):
    """A refused parameter of the REMUS 100 plant reads the same from the
    compiled initialization as from the Python slave."""
    path, _ = remus
    compiled = _initialize(path, parameters, False, monkeypatch)
    python = _initialize(path, parameters, True, monkeypatch)
    assert compiled == python and compiled[0] == "error" and len(compiled[1]) == 1, \
        (compiled, python)
