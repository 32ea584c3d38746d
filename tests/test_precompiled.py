"""The precompiled kernel library (uvwaves_orchestrator.toolchain.native.compile_kernels,
uvwaves_fmi.kernels): the same numbers as numba's kernel bit for bit, FMUs
that start without numba or scipy, and the x86-64 levels chosen by CPUID or
UVWAVES_CPU."""

import importlib.util
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import uvwaves
from uvwaves_orchestrator.toolchain import native as native_code
from uvwaves import fastpath
from uvwaves.control import DepthHeadingFeedforward, DepthHeadingLQR, DepthHeadingPD
from uvwaves.kernel import abi

ROOT = pathlib.Path(__file__).resolve().parents[1]
# the FMU's loader module on its own, as the FMU has it (not a package module)
_spec = importlib.util.spec_from_file_location("kernels_loader",
                                               ROOT / "fmu_src" / "uvwaves_fmi" / "kernels.py")
loader = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(loader)
PrecompiledKernels, precompiled = loader.PrecompiledKernels, loader.precompiled

pytestmark = pytest.mark.skipif(not fastpath.NUMBA, reason="numba is not installed")


@pytest.fixture(scope="module")
def library():
    path = native_code.compile_kernels().get("linux")
    if path is None:
        pytest.skip("no precompiled kernel on this machine (needs Linux x86_64, a C compiler)")
    return path


@pytest.fixture(scope="module")
def kernels(library):
    return PrecompiledKernels(library)


def _model(vehicle, forcing):
    if vehicle is None:
        return uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters(), forcing)
    from uvwaves.vehicle_file import load_vehicle
    return uvwaves.VehicleModel.from_vehicle(load_vehicle(vehicle), forcing)


@pytest.mark.parametrize("vehicle, forcing, substeps", [
    (None, "point", 1), (None, "point", 3), (None, "strip", 2),
    ("vehicles/remus100.toml", "point", 2)])
def test_step_and_outputs_equal_numba_bit_for_bit(kernels, vehicle, forcing, substeps):
    model = _model(None if vehicle is None else ROOT / vehicle, forcing)
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=4)
    runs = []
    for chosen in (None, kernels):
        plant = fastpath.FastPlant(model, seaway, kernels=chosen)
        state = uvwaves.initial_state()
        values = np.zeros(abi.STEP_REFERENCES)
        values[:3] = (50.0, 3.0, -2.0)
        first = plant.outputs(0.0, state)
        outcomes = [plant.step(0.04 * k, 0.04 * (k + 1), state, 0.04 / substeps, substeps,
                               values, np.arange(abi.STEP_REFERENCES)) for k in range(150)]
        runs.append((first, outcomes, state.copy(), values.copy(), plant.scratch.copy()))
    (first_a, outcomes_a, state_a, values_a, scratch_a), (first_b, outcomes_b, state_b,
                                                          values_b, scratch_b) = runs
    assert outcomes_a == outcomes_b == [fastpath.STEP_OK] * 150
    np.testing.assert_array_equal(first_a, first_b)
    np.testing.assert_array_equal(state_a, state_b)
    np.testing.assert_array_equal(values_a, values_b)
    assert not np.array_equal(state_a, uvwaves.initial_state())   # it moved


@pytest.mark.parametrize("vehicle, forcing", [(None, "point"), (None, "strip"),
                                             ("vehicles/remus100.toml", "point")])
def test_the_model_exchange_derivative_is_eq_3_and_pulls_the_quaternion_to_the_sphere(
        kernels, vehicle, forcing):
    """The "derivative" entry (a Model Exchange host's right-hand side), on
    random states through the surface: the precompiled library's equals
    numba's bit for bit; with a unit quaternion it is the plant's eq. (3)
    derivative (FastPlant.derivative; 1e-13, the quaternion's rounding
    normalized away); off the sphere (|q| =
    0.98, 1.02) the other rates are those of the normalized state (1e-13
    relative) and d|q|^2/dt = 2 QUATERNION_PULL (1 - |q|^2) |q|^2 (1e-12); a
    NaN input and a zero quaternion are refused."""
    model = _model(None if vehicle is None else ROOT / vehicle, forcing)
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=4)
    plants = [fastpath.FastPlant(model, seaway, kernels=chosen) for chosen in (None, kernels)]
    rng = np.random.default_rng(7)
    values, references = np.zeros(abi.STEP_REFERENCES), np.arange(abi.STEP_REFERENCES)
    others = [0, 1, 2, *range(7, 13)]
    for _ in range(40):
        state = uvwaves.initial_state(
            position=(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-0.3, 12.0)),
            euler=tuple(rng.uniform(-0.4, 0.4, 3)),
            velocity=(*rng.uniform(-0.5, 2.5, 1), *rng.uniform(-0.4, 0.4, 5)))
        values[:3] = (rng.uniform(0, 80), rng.uniform(-20, 20), rng.uniform(-20, 20))
        t = rng.uniform(0.0, 100.0)
        (outcome, numba_rate), (precompiled_outcome, library_rate) = (
            plant.continuous_derivative(t, state, values, references) for plant in plants)
        assert outcome == precompiled_outcome == fastpath.STEP_OK
        np.testing.assert_array_equal(library_rate, numba_rate)
        np.testing.assert_allclose(numba_rate, plants[0].derivative(t, state, values[:3]),
                                   rtol=1e-13, atol=1e-13)
        for norm in (0.98, 1.02):
            scaled = state.copy()
            scaled[3:7] *= norm
            outcome, rate = plants[1].continuous_derivative(t, scaled, values, references)
            assert outcome == fastpath.STEP_OK
            np.testing.assert_allclose(rate[others], numba_rate[others], rtol=1e-13, atol=1e-13)
            growth = 2.0 * scaled[3:7] @ rate[3:7]
            expected = 2.0 * abi.QUATERNION_PULL * (1.0 - norm ** 2) * norm ** 2
            assert growth == pytest.approx(expected, rel=1e-12, abs=1e-15)
    values[1] = np.nan
    assert plants[1].continuous_derivative(0.0, state, values, references)[0] == \
        fastpath.STEP_BAD_INPUT
    values[1] = 0.0
    state[3:7] = 0.0
    assert plants[1].continuous_derivative(0.0, state, values, references)[0] == \
        fastpath.STEP_NOT_FINITE


def test_observe_gives_the_outputs_and_the_outcome_a_step_would(kernels):
    """The "observe" entry (a Model Exchange host's outputs): precompiled
    equals numba bit for bit; at a state with |q| = 1.03 the outputs are
    FastPlant.outputs at the normalized state (1e-12); on the bottom and out
    of the water it names the outcome a step ending there has, and still
    gives finite outputs; a zero quaternion is STEP_NOT_FINITE."""
    model = _model(None, "point")
    references = np.arange(abi.STEP_REFERENCES)
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=4, water_depth=30.0)
    plants = [fastpath.FastPlant(model, seaway, kernels=chosen) for chosen in (None, kernels)]
    state = uvwaves.initial_state((3.0, -2.0, 8.0), (0.1, 0.2, -0.3), (1.2, 0.1, 0.0, 0, 0, 0))
    off = state.copy()
    off[3:7] *= 1.03
    found = []
    for plant in plants:
        values = np.zeros(abi.STEP_REFERENCES)
        assert plant.observe(7.5, off, values, references) == fastpath.STEP_OK
        found.append(values[abi.STEP_INPUTS:].copy())
    np.testing.assert_array_equal(found[0], found[1])
    np.testing.assert_allclose(found[1], plants[1].outputs(7.5, state)[:abi.N_OUTPUTS],
                               rtol=1e-12, atol=1e-12)
    grounded = uvwaves.initial_state((0.0, 0.0, 29.99))
    dry = uvwaves.initial_state((0.0, 0.0, -5.0))
    for plant in plants:
        for where, outcome in ((grounded, fastpath.STEP_GROUNDED), (dry, fastpath.STEP_OUT_OF_WATER)):
            values = np.zeros(abi.STEP_REFERENCES)
            assert plant.observe(0.0, where, values, references) == outcome
            assert np.all(np.isfinite(values)) and values[abi.STEP_INPUTS + 2] == where[2]
        zero = state.copy()
        zero[3:7] = 0.0
        assert plant.observe(0.0, zero, np.zeros(abi.STEP_REFERENCES), references) == \
            fastpath.STEP_NOT_FINITE


def test_refused_steps_give_the_same_outcomes(kernels):
    model = _model(None, "point")
    seaway = uvwaves.Seaway.calm()
    for chosen in (None, kernels):
        plant = fastpath.FastPlant(model, seaway, kernels=chosen)
        state = uvwaves.initial_state(position=(0.0, 0.0, 10.0))
        values = np.zeros(abi.STEP_REFERENCES)
        values[0] = np.nan
        assert plant.step(0.0, 0.01, state, 0.01, 1, values, np.arange(abi.STEP_REFERENCES)) == \
            fastpath.STEP_BAD_INPUT
        # c = 0.15 m: rising at 20 m/s from 0.1 m, all of it is dry 0.02 s on
        launched = uvwaves.initial_state(position=(0.0, 0.0, 0.1),
                                         velocity=(0.0, 0.0, -20.0, 0.0, 0.0, 0.0))
        values[0] = 50.0
        assert plant.step(0.0, 0.01, launched.copy(), 0.01, 1, values, np.arange(abi.STEP_REFERENCES)) == \
            fastpath.STEP_OK
        assert plant.step(0.0, 0.02, launched, 0.01, 2, values, np.arange(abi.STEP_REFERENCES)) == \
            fastpath.STEP_OUT_OF_WATER


@pytest.mark.parametrize("pitch", [0.0, 0.4])
def test_the_sea_bottom_and_the_range_are_checked_alike(kernels, pitch):
    """A step that takes the hull's lowest point (VehicleModel.hull_bottom)
    below the sea bottom is refused by the reference, numba and the precompiled
    kernel alike, and so is one that leaves POSITION_RANGE; 1 mm either side."""
    from uvwaves.waves import POSITION_RANGE
    model = _model(None, "point")
    start = uvwaves.initial_state((0.0, 0.0, 10.0), (0.0, pitch, 0.0))
    plants = [fastpath.FastPlant(model, uvwaves.Seaway.calm(), reference=True)]
    plants[0].step(0.0, 1e-3, start.copy(), 1e-3, 1, np.zeros(abi.STEP_REFERENCES), np.arange(abi.STEP_REFERENCES))
    bottom = model.hull_bottom(plants[0].scratch[:13])   # where the hull is after the step
    for depth, expected in ((bottom + 1e-3, fastpath.STEP_OK),
                            (bottom - 1e-3, fastpath.STEP_GROUNDED)):
        seaway = uvwaves.Seaway.calm(water_depth=depth)
        for plant in (fastpath.FastPlant(model, seaway, reference=True),
                      fastpath.FastPlant(model, seaway),
                      fastpath.FastPlant(model, seaway, kernels=kernels)):
            assert plant.step(0.0, 1e-3, start.copy(), 1e-3, 1, np.zeros(abi.STEP_REFERENCES),
                              np.arange(abi.STEP_REFERENCES)) == expected, (depth, plant.compiled, plant.kernels)
    edge = uvwaves.initial_state((POSITION_RANGE - 1e-3, 0.0, 10.0), velocity=(2.0, 0, 0, 0, 0, 0))
    for plant in (fastpath.FastPlant(model, uvwaves.Seaway.calm(), reference=True),
                  fastpath.FastPlant(model, uvwaves.Seaway.calm()),
                  fastpath.FastPlant(model, uvwaves.Seaway.calm(), kernels=kernels)):
        assert plant.step(0.0, 0.01, edge.copy(), 0.01, 1, np.zeros(abi.STEP_REFERENCES), np.arange(abi.STEP_REFERENCES)) == \
            fastpath.STEP_OUT_OF_RANGE


@pytest.mark.parametrize("law", [DepthHeadingPD(), DepthHeadingFeedforward(), DepthHeadingLQR()])
def test_control_laws_equal_numba_bit_for_bit(kernels, law):
    rng = np.random.default_rng(7)
    n = len(law.inputs)
    for _ in range(50):
        values = np.concatenate((rng.normal(size=n) * (5.0, *np.ones(n - 1) * 0.3), np.zeros(3)))
        results = []
        for chosen in (None, kernels):
            copy = values.copy()
            assert fastpath.FastLaw(law, np.arange(n + 3), chosen).update(copy)
            results.append(copy[n:])
        np.testing.assert_array_equal(*results)
        np.testing.assert_array_equal(results[0], law(*values[:n]))
    values[0] = np.inf
    assert not fastpath.FastLaw(law, np.arange(n + 3), kernels).update(values)


def _trajectory(model, seaway, kernels, steps=300):
    plant = fastpath.FastPlant(model, seaway, kernels=kernels)
    state = uvwaves.initial_state()
    values, references = np.zeros(abi.STEP_REFERENCES), np.arange(abi.STEP_REFERENCES)
    values[0] = 50.0
    plant.outputs(0.0, state)
    for k in range(steps):
        assert plant.step(k * 0.01, (k + 1) * 0.01, state, 0.01, 1, values,
                          references) == fastpath.STEP_OK
    return state


def test_each_cpu_level_forced_in_turn_agrees_and_a_missing_one_is_refused(library):
    """Every level this CPU runs, forced by UVWAVES_CPU's value, gives the
    trajectory of numba's kernel (which targets the best level) to 1e-12, the
    best one bit for bit; a level the CPU lacks and a name that is no level
    are refused with messages naming UVWAVES_CPU. (The level is the
    library's, one per process: each construction selects anew.)"""
    from uvwaves.kernel.abi import CPU_LEVELS
    model = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters())
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=4)
    jit = _trajectory(model, seaway, None)
    best = PrecompiledKernels(library).level
    assert best in CPU_LEVELS
    ran = []
    for level in CPU_LEVELS:
        try:
            kernels = PrecompiledKernels(library, level)
        except ValueError as refused:
            assert list(CPU_LEVELS).index(level) > list(CPU_LEVELS).index(best)
            assert str(refused) == (f"UVWAVES_CPU = '{level}' is not allowed on this machine: its "
                                    "CPU lacks instructions of that level; the best it runs is "
                                    f"{best}")
            continue
        assert kernels.level == level
        state = _trajectory(model, seaway, kernels)
        np.testing.assert_allclose(state, jit, rtol=1e-12, atol=1e-12)
        if level == best:
            np.testing.assert_array_equal(state, jit)
        ran.append(level)
    assert ran == list(CPU_LEVELS)[:list(CPU_LEVELS).index(best) + 1]
    with pytest.raises(ValueError, match="UVWAVES_CPU = 'x86-64-v9' is not allowed: must be one "
                                         "of x86-64-v2, x86-64-v3, x86-64-v4"):
        PrecompiledKernels(library, "x86-64-v9")
    PrecompiledKernels(library)   # back to the best, for the tests after


def test_the_fmus_loader_takes_the_library_or_says_why_not(library, tmp_path, monkeypatch):
    (tmp_path / "uvwaves_kernels.so").write_bytes(library.read_bytes())
    loader._loaded.clear()
    try:
        assert isinstance(precompiled(tmp_path), PrecompiledKernels)
        assert loader.choice(precompiled(tmp_path)).startswith(
            "kernel: precompiled for x86-64-v")
        loader._loaded.clear()
        assert precompiled(tmp_path / "missing") is None
        assert loader.choice(None).startswith("kernel: numba's")
        loader._loaded.clear()
        monkeypatch.setenv("UVWAVES_PRECOMPILED", "0")
        assert precompiled(tmp_path) is None
        loader._loaded.clear()
        monkeypatch.delenv("UVWAVES_PRECOMPILED")
        monkeypatch.setenv("UVWAVES_CPU", "bogus")
        for _ in range(2):   # refused in every instance of the process
            with pytest.raises(ValueError, match="UVWAVES_CPU = 'bogus' is not allowed"):
                precompiled(tmp_path)
    finally:
        loader._loaded.clear()
        PrecompiledKernels(library)


_FRESH = """
import json, sys
import fmpy
log = []
try:
    result = fmpy.simulate_fmu(sys.argv[1], stop_time=2.0, output_interval=0.01,
                               start_values={"thrust": 50.0, "wave_model": 2},
                               output=["z", "theta"], debug_logging=True,
                               logger=lambda *entry: log.append(entry[-1].decode()))
except Exception as error:
    print(json.dumps({"error": str(error), "log": log}))
    sys.exit(3)
print(json.dumps({"z": float(result["z"][-1]), "numba": "numba" in sys.modules,
                  "scipy": "scipy" in sys.modules, "log": log}))
"""


def _fresh_run(fmu, **environment):
    run = subprocess.run([sys.executable, "-c", _FRESH, str(fmu)], capture_output=True,
                         text=True, timeout=300, env={**os.environ, **environment})
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.strip().splitlines()[-1])


_CONTROLLER = """
import json, sys
import fmpy
result = fmpy.simulate_fmu(sys.argv[1], stop_time=0.1, output_interval=0.01,
                           start_values={"z": 10.4, "theta": 0.05, "psi": 0.3, "q": 0.01},
                           output=["fin_pitch_moment", "fin_yaw_moment"])
print(json.dumps({"commands": [float(result[name][-1]) for name in ("fin_pitch_moment",
                                                                    "fin_yaw_moment")],
                  "numba": "numba" in sys.modules}))
"""


def test_the_fmus_run_without_numba_or_scipy_and_fall_back_to_it(fmus, library):
    fresh = _fresh_run(fmus["UnderwaterVehicle"])
    assert not fresh["numba"] and not fresh["scipy"]
    assert fresh["z"] != 12.0   # it moved
    # a controller with its library switched off: numba's kernel (compiled in the
    # FMU's process), the same commands bit for bit
    runs = []
    for environment in ({}, {"UVWAVES_PRECOMPILED": "0"}):
        run = subprocess.run([sys.executable, "-c", _CONTROLLER, str(fmus["DepthHeadingPD"])],
                             capture_output=True, text=True, timeout=300,
                             env={**os.environ, **environment})
        assert run.returncode == 0, run.stderr[-2000:]
        runs.append(json.loads(run.stdout.strip().splitlines()[-1]))
    assert [run["numba"] for run in runs] == [False, True]
    assert runs[0]["commands"] == runs[1]["commands"] and runs[0]["commands"][0] != 0.0


def test_the_fmu_logs_its_kernel_and_refuses_a_level_the_cpu_lacks(fmus, library):
    """Which kernel runs is logged once at instantiation (with the host's
    logging on); a UVWAVES_CPU that is no level fails the instantiation with
    its message, never a crash."""
    forced = _fresh_run(fmus["UnderwaterVehicle"], UVWAVES_CPU="x86-64-v2")
    assert [line for line in forced["log"] if "kernel:" in line] == [
        "kernel: precompiled for x86-64-v2 (forced by UVWAVES_CPU), without Python"]
    assert abs(forced["z"] - _fresh_run(fmus["UnderwaterVehicle"])["z"]) < 1e-12
    run = subprocess.run([sys.executable, "-c", _FRESH, str(fmus["UnderwaterVehicle"])],
                         capture_output=True, text=True, timeout=300,
                         env={**os.environ, "UVWAVES_CPU": "x86-64-v9"})
    assert run.returncode == 3, run.stderr[-2000:]   # fmpy's "Failed to instantiate model"
    refused = json.loads(run.stdout.strip().splitlines()[-1])
    assert "instantiate" in refused["error"].lower()
    assert any("UVWAVES_CPU = 'x86-64-v9' is not allowed: must be one of x86-64-v2" in line
               for line in refused["log"]), refused["log"]


def test_importing_the_package_imports_neither_numba_nor_scipy():
    code = "import sys, uvwaves; print('numba' in sys.modules, 'scipy' in sys.modules)"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert run.stdout.split() == ["False", "False"], run.stderr


def test_a_kernel_that_does_not_link_leaves_numba_with_one_note(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(native_code, "compiler", lambda target="linux": "false")   # it fails
    # what numba emits does not matter to the linker that fails (and emitting takes a
    # minute), for the x86-64 levels and the portable one alike: tests/stub_emitter.py
    monkeypatch.setattr(native_code, "_EMITTER", "stub_emitter")
    monkeypatch.setenv("PYTHONPATH", str(pathlib.Path(__file__).resolve().parent))
    assert native_code.compile_kernels(tmp_path) == {}
    assert native_code.compile_kernels(tmp_path) == {}   # not tried again in this process
    notes = capsys.readouterr().err.strip().splitlines()
    assert len(notes) == 1 and notes[0].startswith("no precompiled kernel") and "linking" in notes[0]
    assert "linux" in notes[0] and "numba at run time" in notes[0]
    assert not list(tmp_path.glob("*.so"))


def test_builds_at_once_emit_the_kernel_once(tmp_path, monkeypatch):
    """Processes or threads building FMUs at the same time (test workers, a
    sweep's) wait for the one emitting the kernel library and take its file."""
    import threading
    import time
    emitted = []

    def emit_and_link(libraries, levels):
        emitted.append(libraries)
        time.sleep(0.5)            # the others arrive meanwhile
        for library in libraries.values():
            library.write_bytes(b"library")
    monkeypatch.setattr(native_code, "_emit_and_link", emit_and_link)
    results = []
    threads = [threading.Thread(target=lambda: results.append(native_code.compile_kernels(tmp_path)))
               for _ in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert len(emitted) == 1 and all(result == results[0] for result in results)
    assert results[0]["linux"].read_bytes() == b"library"
