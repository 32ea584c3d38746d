"""The controller FMU written in C (no Python), and what the master does with FMUs
that lack FMU state and variable step sizes."""

import pathlib
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from uvwaves_orchestrator.cosim.run import run_scenario
from uvwaves_orchestrator.cosim.scenario import ScenarioError, load_scenario

ROOT = pathlib.Path(__file__).resolve().parents[1]
NATURAL = ROOT / "scenarios" / "natural_seaway.toml"


@pytest.fixture(scope="module")
def fmu_dir(fmus):
    if "DepthHeadingPDC" not in fmus:
        pytest.skip("no C compiler: DepthHeadingPDC was not built")
    return next(iter(fmus.values())).parent


def run(fmu_dir, out, controller=None, experiment=None, **options):
    scenario = load_scenario(NATURAL).with_overrides(
        experiment=experiment, fmus={"controller": controller} if controller else None)
    outcome = run_scenario(scenario, out, fmu_dir, plot=False, **options)
    return outcome, outcome.results()[0]


def test_the_c_fmu_validates_and_has_the_python_fmus_interface(fmu_dir, fmus):
    path = fmus["DepthHeadingPDC"]
    assert validate_fmu(str(path)) == []
    c, python = (fmpy.read_model_description(fmus[name])
                 for name in ("DepthHeadingPDC", "DepthHeadingPD"))
    describe = lambda d: [(v.name, v.valueReference, v.causality, v.unit, v.start)  # noqa: E731
                          for v in d.modelVariables]
    assert describe(c) == describe(python)
    capabilities = c.coSimulation
    assert not capabilities.canGetAndSetFMUstate and not capabilities.canSerializeFMUstate
    assert not capabilities.canHandleVariableCommunicationStepSize
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        assert not any(name.startswith("resources/") for name in names)   # no Python inside
        library = archive.read("binaries/linux64/DepthHeadingPDC.so")
    assert b"Py_Initialize" not in library and b"libpython" not in library


def test_the_c_controller_gives_the_python_controllers_results(fmu_dir, tmp_path):
    """The natural-seaway scenario with the controller swapped by one path: every
    recorded column within 1e-12 (measured: identical)."""
    _, python = run(fmu_dir, tmp_path / "python")
    outcome, c = run(fmu_dir, tmp_path / "c", "DepthHeadingPDC.fmu")
    assert outcome.ok
    for name in python:
        assert np.max(np.abs(c[name] - python[name])) <= 1e-12, name


def test_the_c_controller_runs_in_libcosim(fmu_dir, tmp_path):
    pytest.importorskip("libcosimpy")
    jacobi = {"algorithm": "jacobi", "stop": 20.0}
    _, fmpy_run = run(fmu_dir, tmp_path / "fmpy", "DepthHeadingPDC.fmu", jacobi)
    outcome, libcosim_run = run(fmu_dir, tmp_path / "libcosim", "DepthHeadingPDC.fmu", jacobi,
                                engine="libcosim")
    assert outcome.ok
    assert np.max(np.abs(libcosim_run["plant.z"] - fmpy_run["plant.z"])) < 1e-9


def test_what_the_master_needs_of_an_fmu_fails_in_one_line(fmu_dir, tmp_path):
    for experiment, key in (({"stop": 10.005}, "experiment.stop"),
                            ({"stop": 10.0, "checkpoint_every": 5.0},
                             "experiment.checkpoint_every")):
        with pytest.raises(ScenarioError) as error:
            run(fmu_dir, tmp_path / key, "DepthHeadingPDC.fmu", experiment)
        assert error.value.key == key and "DepthHeadingPDC" in str(error.value)
        assert "\n" not in str(error.value)
    # the FMUs that can: a shorter last step, ending at stop
    outcome, columns = run(fmu_dir, tmp_path / "uneven", experiment={"stop": 10.005})
    assert outcome.ok and columns["time"][-1] == 10.005 and columns["time"][-2] == 10.0


def test_a_run_resumed_from_its_checkpoint_is_the_uninterrupted_run(fmu_dir, tmp_path):
    experiment = {"stop": 20.0, "checkpoint_every": 5.0}
    _, whole = run(fmu_dir, tmp_path / "whole", experiment=experiment)

    def interrupt(done, total):
        if done >= 1234:   # (the compiled loop reports once a chunk of steps)
            raise KeyboardInterrupt
    scenario = load_scenario(NATURAL).with_overrides(experiment=experiment)
    stopped = run_scenario(scenario, tmp_path / "cut", fmu_dir, interrupt, plot=False)
    assert stopped.status == "interrupted"
    resumed = run_scenario(scenario, tmp_path / "cut", fmu_dir, plot=False, resume=True)
    assert resumed.ok
    columns = resumed.results()[0]
    for name in whole:
        assert np.array_equal(columns[name], whole[name]), name
    other = scenario.with_overrides(parameters={"plant.seed": 3})
    with pytest.raises(ScenarioError, match="another scenario"):
        run_scenario(other, tmp_path / "cut", fmu_dir, plot=False, resume=True)


def test_the_c_fmu_refuses_what_it_cannot_do(fmu_dir, fmus, tmp_path):
    """A bad parameter fails initialization with its name; a second step size and
    FMU state calls return Error, each with a logged reason; the instance is freed."""
    path = str(fmus["DepthHeadingPDC"])
    description = fmpy.read_model_description(path)
    references = {v.name: v.valueReference for v in description.modelVariables}
    messages = []
    logger = fmpy.fmi2.fmi2CallbackLoggerTYPE(
        lambda env, name, status, category, message: messages.append(message.decode()))
    slave = fmpy.fmi2.FMU2Slave(guid=description.guid, unzipDirectory=fmpy.extract(path, str(tmp_path / "c")),
                                modelIdentifier="DepthHeadingPDC", instanceName="c")
    slave.instantiate(callbacks=fmpy.fmi2.fmi2CallbackFunctions(
        logger=logger, allocateMemory=fmpy.fmi2.fmi2CallbackAllocateMemoryTYPE(),
        freeMemory=fmpy.fmi2.fmi2CallbackFreeMemoryTYPE()))
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([references["vehicle_length"]], [0.0])
        with pytest.raises(Exception):
            slave.exitInitializationMode()
        assert "'vehicle_length' = 0 is not allowed: must be > 0" in messages[-1]
        # the instance is in the Error state: only a reset takes it back
        with pytest.raises(Exception):
            slave.setReal([references["vehicle_length"]], [2.0])
        assert "fmi2SetReal is not allowed in state Error" in messages[-1]
        slave.reset()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.setReal([references["vehicle_length"]], [2.0])
        slave.exitInitializationMode()
        slave.doStep(0.0, 0.01)
        with pytest.raises(Exception):
            slave.doStep(0.01, 0.02)
        assert "variable communication step size" in messages[-1]
        with pytest.raises(Exception):
            slave.getFMUstate()
        assert "fmi2GetFMUstate: not supported" in messages[-1]
        assert not any("%" in message for message in messages)
    finally:
        slave.freeInstance()
