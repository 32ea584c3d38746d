"""The FMUs in hosts that are not our master: fresh fmpy processes, a native
C host, OSP's ecos, another Python, threads, and valgrind.

Nothing here prepares the host process: each FMU must load, run and exit
cleanly on its own (the project's native FMI library, ``fmu_src/native/``).
"""

import concurrent.futures
import csv
import os
import pathlib
import re
import shutil
import subprocess
import sys
import textwrap
import threading
import zipfile

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import load_scenario
from uvwaves_orchestrator.cosim.ssp import export_ssp

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: What a native host started from a clean environment has.
CLEAN_ENVIRONMENT = {"PATH": "/usr/bin:/bin"}
#: The same, asking for the FMU's Python slave (where the compiled backend would run it).
PYTHON_SLAVE = {"UVWAVES_PYTHON_SLAVE": "1"}


def compiler():
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


def unzip(fmu, directory):
    directory.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(directory)
    return directory


def references(description, *names):
    variables = {v.name: v.valueReference for v in description.modelVariables}
    return [str(variables[name]) for name in names]


# --------------------------------------------------------------------------
# fresh fmpy processes

_PLAIN_FMPY = """
import sys
from fmpy import simulate_fmu
result = simulate_fmu(sys.argv[1], stop_time=0.5, output_interval=0.01,
                      start_values={sys.argv[2]: float(sys.argv[3])})
assert result[sys.argv[4]][-1] == result[sys.argv[4]][-1]   # not NaN
"""


def _fresh_runs(path, count, start, output):
    commands = [[sys.executable, "-c", _PLAIN_FMPY, str(path), *start, output]] * count
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(lambda c: subprocess.run(c, capture_output=True, text=True,
                                                      timeout=300), commands))
    return [(run.returncode, run.stderr[-300:]) for run in runs if run.returncode != 0]


@pytest.mark.parametrize("name,count,start,output", [
    ("UnderwaterVehicle", 30, ("thrust", "50"), "z"),
    ("DepthHeadingPD", 8, ("z", "11"), "fin_pitch_moment"),
    ("DepthHeadingFeedforward", 8, ("z", "11"), "fin_pitch_moment"),
])
def test_fresh_fmpy_processes_exit_cleanly(fmus, name, count, start, output):
    """pythonfmu's binary aborted at exit in about half of such runs."""
    assert _fresh_runs(fmus[name], count, start, output) == []


def test_fresh_fmpy_processes_exit_cleanly_fmi3(fmus3):
    assert _fresh_runs(fmus3["UnderwaterVehicle"], 8, ("thrust", "50"), "z") == []


# --------------------------------------------------------------------------
# a native C host

def build_host(name, folder):
    """The C host ``tests/<name>.c`` compiled into ``folder`` (warnings are errors);
    skips without a C compiler."""
    cc = compiler()
    if cc is None:
        pytest.skip(f"no C compiler (cc or gcc) to build the test host {name}")
    import fmpy
    executable = folder / name
    subprocess.run([cc, "-std=c11", "-g", "-Wall", "-Wextra", "-Werror", "-I",
                    str(pathlib.Path(fmpy.__file__).parent / "c-code"),
                    str(ROOT / "tests" / f"{name}.c"), "-o", str(executable), "-ldl", "-lm"],
                   check=True)
    return executable


def host_arguments(unzipped, steps=300, controller=True):
    """The C host's arguments: the plant at 50 N, or a PD controller in the
    loop reading its depth and commanding its pitch moment."""
    plant = read_model_description(unzipped["UnderwaterVehicle"])
    arguments = [str(unzipped["UnderwaterVehicle"]), "UnderwaterVehicle", plant.guid, str(steps),
                 *references(plant, "thrust", "z")]
    if controller:
        pd = read_model_description(unzipped["DepthHeadingPD"])
        arguments += ["--controller", str(unzipped["DepthHeadingPD"]), "DepthHeadingPD", pd.guid,
                      "1", *references(plant, "z"), *references(pd, "z"),
                      "1", *references(pd, "fin_pitch_moment"),
                      *references(plant, "fin_pitch_moment")]
    return arguments


def run_host(native_host, arguments, environment=CLEAN_ENVIRONMENT):
    run = subprocess.run([str(native_host), *arguments], capture_output=True, text=True,
                         env=environment, timeout=300)
    lines = run.stdout.splitlines()
    return run.returncode, lines, [line for line in lines if line.startswith("log ")]


@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_native_host_runs_the_plant_without_setup(native_host, unzipped, fmus, backend):
    """env -i: the compiled backend needs nothing; the Python one finds the
    interpreter recorded at build time. The same z either way, and fmpy's."""
    environment = {**CLEAN_ENVIRONMENT, **(PYTHON_SLAVE if backend == "python" else {})}
    status, lines, _ = run_host(native_host, host_arguments(unzipped, controller=False),
                                environment)
    assert status == 0, lines
    depths = [float(line.split()[1]) for line in lines if line.startswith("z ")]
    reference = simulate_fmu(fmus["UnderwaterVehicle"], stop_time=3.0, output_interval=0.01,
                             start_values={"thrust": 50.0})
    # two instances, the second after fmi2FreeInstance, dlclose and dlopen
    assert len(depths) == 2 and depths[0] == depths[1]
    assert depths[0] == pytest.approx(reference["z"][-1], abs=1e-9)


def test_two_fmus_in_one_native_process(native_host, unzipped):
    """A controller's library beside the plant's: on the Python backend they
    share the interpreter; either backend gives the same loop, which differs
    from the plant's alone."""
    runs = {}
    for backend, extra in (("compiled", {}), ("python", PYTHON_SLAVE)):
        status, lines, _ = run_host(native_host, host_arguments(unzipped, 100),
                                    {**CLEAN_ENVIRONMENT, **extra})
        assert status == 0, lines
        runs[backend] = [float(line.split()[1]) for line in lines if line.startswith("z ")]
    alone = run_host(native_host, host_arguments(unzipped, 100, controller=False))[1]
    assert len(runs["compiled"]) == 2 and runs["compiled"] == runs["python"]
    assert runs["compiled"][0] != float(next(l for l in alone if l.startswith("z ")).split()[1])


def test_native_host_with_a_missing_interpreter(native_host, unzipped):
    """UVWAVES_PYTHON names nothing: the recorded interpreter is taken, with one
    Warning saying what was passed over."""
    arguments = host_arguments(unzipped, 10, controller=False)
    status, lines, logged = run_host(native_host, arguments, {
        **CLEAN_ENVIRONMENT, **PYTHON_SLAVE, "UVWAVES_PYTHON": "/nonexistent/bin/python3"})
    assert status == 0 and sum(line.startswith("z ") for line in lines) == 2, lines
    assert len(logged) == 1 and logged[0].startswith("log 1 "), logged
    assert "UVWAVES_PYTHON='/nonexistent/bin/python3': not an executable file" in logged[0]
    assert "using the recorded interpreter" in logged[0]


def bare_python(folder):
    """A Python with no numpy (a venv without packages)."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(folder)], check=True)
    return folder / "bin" / "python"


def broken_copy(unzipped, folder):
    """The plant FMU, unzipped, with the recorded interpreter's library gone."""
    shutil.copytree(unzipped["UnderwaterVehicle"], folder)
    config = folder / "resources" / "uvwaves_python.cfg"
    config.write_text(re.sub(r"(?m)^library=.*$", "library=/gone/libpython3.so",
                             config.read_text()))
    return folder


def test_native_host_finds_an_interpreter_with_numpy(native_host, unzipped, tmp_path):
    """UVWAVES_PYTHON without numpy, the recorded interpreter gone: python3 on
    PATH (here this venv's) is taken, with one Warning naming the other two."""
    plant = broken_copy(unzipped, tmp_path / "plant")
    arguments = [str(plant), *host_arguments(unzipped, 10, controller=False)[1:]]
    status, lines, logged = run_host(native_host, arguments, {
        "PATH": f"{pathlib.Path(sys.executable).parent}:/usr/bin:/bin", **PYTHON_SLAVE,
        "UVWAVES_PYTHON": str(bare_python(tmp_path / "bare"))})
    assert status == 0 and sum(line.startswith("z ") for line in lines) == 2, lines
    assert len(logged) == 1 and logged[0].startswith("log 1 "), logged
    assert "using python3 on PATH" in logged[0] and "no numpy" in logged[0]
    assert "its libpython is gone" in logged[0]


def test_native_host_with_no_usable_interpreter(native_host, unzipped, tmp_path):
    """Nothing usable: instantiate returns NULL after one line listing each try."""
    plant = broken_copy(unzipped, tmp_path / "plant")
    empty = tmp_path / "empty"
    empty.mkdir()
    arguments = [str(plant), *host_arguments(unzipped, controller=False)[1:]]
    status, lines, logged = run_host(native_host, arguments, {
        "PATH": str(empty), **PYTHON_SLAVE, "UVWAVES_PYTHON": str(bare_python(tmp_path / "bare"))})
    assert status == 0 and "instantiate NULL" in lines
    assert len(logged) == 1 and logged[0].startswith("log 3 "), logged
    for try_ in ("bare/bin/python': no numpy", "the recorded interpreter", "its libpython is gone",
                 "python3 on PATH: none"):
        assert try_ in logged[0], logged[0]


def test_native_host_with_another_interpreter(native_host, unzipped):
    """UVWAVES_PYTHON names the interpreter (here the one running the tests)."""
    status, lines, _ = run_host(native_host, host_arguments(unzipped, 10, controller=False), {
        **CLEAN_ENVIRONMENT, **PYTHON_SLAVE, "UVWAVES_PYTHON": sys.executable})
    assert status == 0 and sum(line.startswith("z ") for line in lines) == 2, lines


# --------------------------------------------------------------------------
# a Python host of another minor version (the stable ABI)

_CTYPES_HOST = """
import ctypes, sys
library = ctypes.CDLL(sys.argv[1])
LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                          ctypes.c_char_p, ctypes.c_char_p)
messages = []
logger = LOGGER(lambda env, name, status, category, message: messages.append(message.decode()))
class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocate", ctypes.c_void_p), ("free", ctypes.c_void_p),
                ("step_finished", ctypes.c_void_p), ("environment", ctypes.c_void_p)]
callbacks = Callbacks(logger, None, None, None, None)
library.fmi2Instantiate.restype = ctypes.c_void_p
instance = library.fmi2Instantiate(b"other", 1, sys.argv[2].encode(), sys.argv[3].encode(),
                                   ctypes.byref(callbacks), 0, 0)
print(instance is None, len(messages), messages[-1] if messages else "")
"""


def other_pythons():
    """Working interpreters of other minor versions (on PATH, or pyenv's)."""
    found = {}
    pyenv = pathlib.Path(os.environ.get("PYENV_ROOT", pathlib.Path.home() / ".pyenv"))
    for minor in (10, 11, 12, 13, 14):
        if minor == sys.version_info[1]:
            continue
        candidates = [shutil.which(f"python3.{minor}")] + sorted(
            str(p) for p in pyenv.glob(f"versions/3.{minor}.*/bin/python3.{minor}"))
        for candidate in filter(None, candidates):
            probe = subprocess.run([candidate, "-c", "import sys; print(sys.version_info[1])"],
                                   capture_output=True, text=True)
            if probe.returncode == 0 and probe.stdout.strip() == str(minor):
                found[minor] = candidate
                break
    return list(found.values())


@pytest.mark.parametrize("python", other_pythons() or [None])
@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_python_host_of_another_minor_version(python, backend, unzipped):
    """The library loads in any Python 3 host. The compiled backend needs no
    Python: the instance is made. The Python one (UVWAVES_PYTHON_SLAVE=1) uses
    the host's own interpreter, which here has no numpy, so instantiation is
    refused in one logged line instead of crashing the host."""
    if python is None:
        pytest.skip("no Python of another minor version on this machine")
    directory = unzipped["UnderwaterVehicle"]
    description = read_model_description(directory)
    library = directory / "binaries" / "linux64" / "UnderwaterVehicle.so"
    environment = {**os.environ, **(PYTHON_SLAVE if backend == "python" else {})}
    environment.pop("PYTHONPATH", None)
    run = subprocess.run([python, "-I", "-c", _CTYPES_HOST, str(library), description.guid,
                          (directory / "resources").as_uri()], capture_output=True, text=True,
                         timeout=120, env=environment)
    assert run.returncode == 0, run.stderr
    refused, count, message = (run.stdout.strip() + " ").split(" ", 2)
    if backend == "compiled":
        assert (refused, count) == ("False", "0"), run.stdout
    elif refused == "True":
        assert count == "1" and "No module named 'numpy'" in message
    else:   # that Python has numpy and scipy: the instance is there
        assert count == "0"


# --------------------------------------------------------------------------
# OSP's ecos, a native co-simulation engine

@pytest.fixture(scope="module")
def ecos(tmp_path_factory):
    try:
        import ecospy
    except Exception as error:   # without Debian's libtbb12 its import raises OSError
        pytest.skip(f"ecospy cannot be imported here ({type(error).__name__}: {error}); "
                    "it needs Debian's libtbb12")
    binaries = tmp_path_factory.mktemp("ecos") / "binaries"
    shutil.copytree(pathlib.Path(ecospy.__file__).parent / "binaries", binaries)
    executable = binaries / "ecos"
    executable.chmod(0o755)   # the wheel does not keep the executable bit
    probe = subprocess.run([str(executable), "--version"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"ecos cannot start here (Debian's libtbb12 missing?): {probe.stderr[-200:]}")
    return executable


def test_ecos_runs_the_natural_seaway(ecos, fmus, tmp_path):
    fmu_dir = fmus["UnderwaterVehicle"].parent
    scenario = load_scenario(ROOT / "scenarios" / "natural_seaway.toml").with_overrides(
        experiment={"algorithm": "jacobi"})
    system = export_ssp(scenario, tmp_path / "natural_seaway.ssp", fmu_dir)
    run = subprocess.run([str(ecos), "simulate", "--path", str(system), "--stepSize", "0.01",
                          "--stopTime", "60", "--noParallel"], cwd=tmp_path, capture_output=True,
                         # ecos unpacks the archive in $TMPDIR and leaves it there
                         text=True, env={**CLEAN_ENVIRONMENT, "TMPDIR": str(tmp_path)},
                         timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    with open(tmp_path / "natural_seaway.csv") as table:
        rows = list(csv.reader(table, skipinitialspace=True))
    header, last = rows[0], rows[-1]
    assert float(last[header.index("time")]) == pytest.approx(60.0)
    depth = float(last[header.index("plant::z[REAL]")])
    ours = run_scenario(scenario, tmp_path / "fmpy", fmu_dir, plot=False)
    assert ours.ok
    assert depth == pytest.approx(float(ours.results()[0]["plant.z"][-1]), abs=1.5e-6)


# --------------------------------------------------------------------------
# statuses, reloading and threads in one fmpy process

def _slave(path, directory, name="instance", logger=None):
    description = read_model_description(path)
    slave = FMU2Slave(guid=description.guid, unzipDirectory=str(directory),
                      modelIdentifier=description.coSimulation.modelIdentifier,
                      instanceName=name)
    slave.instantiate(loggingOn=False, callbacks=None)
    return slave, {v.name: v.valueReference for v in description.modelVariables}


def test_invalid_parameter_is_fmi2Error_in_fmpy(fmus, tmp_path):
    messages = []
    result = None
    try:
        result = simulate_fmu(fmus["UnderwaterVehicle"], stop_time=1.0,
                              start_values={"mass": -1.0},
                              logger=lambda *args: messages.append(args[-1].decode()))
    except FMICallException as error:
        assert error.status == 3 and "ExitInitializationMode" in str(error)
    assert result is None
    assert any("'mass'" in message and "allowed" in message for message in messages), messages


def _run(slave, names, steps, thrust=50.0):
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([names["thrust"]], [thrust])
    slave.exitInitializationMode()
    for k in range(steps):
        slave.doStep(k * 0.01, 0.01)
    return slave.getReal([names["z"], names["theta"]])


def test_library_unloads_and_loads_again(fmus, tmp_path):
    directory = unzip(fmus["UnderwaterVehicle"], tmp_path / "plant")
    depths = []
    for _ in range(3):
        slave, names = _slave(fmus["UnderwaterVehicle"], directory)
        depths.append(_run(slave, names, 50))
        slave.terminate()
        slave.freeInstance()
        slave.freeLibrary()   # dlclose
    assert depths[0] == depths[1] == depths[2]


def test_instances_in_threads(fmus, tmp_path):
    """libcosim steps FMUs from worker threads; each call takes the GIL."""
    directory = unzip(fmus["UnderwaterVehicle"], tmp_path / "plant")
    serial = []
    for thrust in (30.0, 60.0):
        slave, names = _slave(fmus["UnderwaterVehicle"], directory)
        serial.append(_run(slave, names, 100, thrust))
        slave.freeInstance()
    threaded = [None, None]

    def work(index, thrust):
        slave, names = _slave(fmus["UnderwaterVehicle"], directory, f"thread{index}")
        threaded[index] = _run(slave, names, 100, thrust)
        slave.freeInstance()

    workers = [threading.Thread(target=work, args=(i, t)) for i, t in enumerate((30.0, 60.0))]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    assert threaded == serial and serial[0] != serial[1]


# --------------------------------------------------------------------------
# valgrind

def test_valgrind_finds_no_invalid_access_in_the_fmu_library(fmus, tmp_path):
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        pytest.skip("valgrind is not installed (Debian package valgrind)")
    code = textwrap.dedent(f"""
        from fmpy import simulate_fmu
        simulate_fmu({str(fmus["UnderwaterVehicle"])!r}, stop_time=0.1, output_interval=0.01,
                     start_values={{"thrust": 50.0}})
    """)
    # valgrind's CPU has no AVX-512: the kernel library picks its x86-64-v3
    # level by CPUID there, and runs under valgrind too (numba's JIT is off in
    # case it did not: then the reference path runs)
    environment = {**os.environ, "PYTHONMALLOC": "malloc", "NUMBA_DISABLE_JIT": "1"}
    log = tmp_path / "valgrind.log"
    run = subprocess.run([valgrind, f"--log-file={log}", "--num-callers=30", sys.executable,
                          "-c", code], env=environment, capture_output=True, text=True,
                         timeout=900)
    assert run.returncode == 0, run.stderr[-2000:]
    report = log.read_text()
    assert "ERROR SUMMARY" in report
    records = re.split(r"^==\d+== $", report, flags=re.MULTILINE)
    invalid = [record for record in records
               if re.search(r"== (Invalid (read|write|free)|Mismatched free)", record)]
    assert [record for record in invalid
            if "UnderwaterVehicle.so" in record or "uvwaves_kernels.so" in record] == []
