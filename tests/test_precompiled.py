"""The precompiled kernel library (build_fmu.compile_kernels, uvwaves_fmi.kernels):
the same numbers as numba's kernel bit for bit, FMUs that start without numba
or scipy, and the CPU check that falls back to numba."""

import importlib.util
import json
import pathlib
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import uvwaves
from uvwaves import fastpath
from uvwaves.control import DepthHeadingFeedforward, DepthHeadingLQR, DepthHeadingPD

ROOT = pathlib.Path(__file__).resolve().parents[1]
# the FMU's loader module on its own (it imports nothing of the package)
_spec = importlib.util.spec_from_file_location("kernels_loader",
                                               ROOT / "fmu_src" / "uvwaves_fmi" / "kernels.py")
loader = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(loader)
PrecompiledKernels, precompiled = loader.PrecompiledKernels, loader.precompiled

pytestmark = pytest.mark.skipif(not fastpath.COMPILED, reason="numba is not installed")


@pytest.fixture(scope="module")
def library(build_fmu):
    path = build_fmu.compile_kernels()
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
        values = np.zeros(22)
        values[:3] = (50.0, 3.0, -2.0)
        first = plant.outputs(0.0, state)
        outcomes = [plant.step(0.04 * k, 0.04 * (k + 1), state, 0.04 / substeps, substeps,
                               values, np.arange(22)) for k in range(150)]
        runs.append((first, outcomes, state.copy(), values.copy(), plant.scratch.copy()))
    (first_a, outcomes_a, state_a, values_a, scratch_a), (first_b, outcomes_b, state_b,
                                                          values_b, scratch_b) = runs
    assert outcomes_a == outcomes_b == [fastpath.STEP_OK] * 150
    np.testing.assert_array_equal(first_a, first_b)
    np.testing.assert_array_equal(state_a, state_b)
    np.testing.assert_array_equal(values_a, values_b)
    assert not np.array_equal(state_a, uvwaves.initial_state())   # it moved


def test_refused_steps_give_the_same_outcomes(kernels):
    model = _model(None, "point")
    seaway = uvwaves.Seaway.calm()
    for chosen in (None, kernels):
        plant = fastpath.FastPlant(model, seaway, kernels=chosen)
        state = uvwaves.initial_state(position=(0.0, 0.0, 10.0))
        values = np.zeros(22)
        values[0] = np.nan
        assert plant.step(0.0, 0.01, state, 0.01, 1, values, np.arange(22)) == \
            fastpath.STEP_BAD_INPUT
        shallow = uvwaves.initial_state(position=(0.0, 0.0, 0.1))   # c = 0.15 m
        values[0] = 50.0
        assert plant.step(0.0, 0.01, shallow, 0.01, 1, values, np.arange(22)) == \
            fastpath.STEP_BROACHED


@pytest.mark.parametrize("pitch", [0.0, 0.4])
def test_the_sea_bottom_and_the_range_are_checked_alike(kernels, pitch):
    """A step that takes the hull's lowest point (VehicleModel.hull_bottom)
    below the sea bottom is refused by the reference, numba and the precompiled
    kernel alike, and so is one that leaves POSITION_RANGE; 1 mm either side."""
    from uvwaves.waves import POSITION_RANGE
    model = _model(None, "point")
    start = uvwaves.initial_state((0.0, 0.0, 10.0), (0.0, pitch, 0.0))
    plants = [fastpath.FastPlant(model, uvwaves.Seaway.calm(), compiled=False)]
    plants[0].step(0.0, 1e-3, start.copy(), 1e-3, 1, np.zeros(22), np.arange(22))
    bottom = model.hull_bottom(plants[0].scratch[:13])   # where the hull is after the step
    for depth, expected in ((bottom + 1e-3, fastpath.STEP_OK),
                            (bottom - 1e-3, fastpath.STEP_GROUNDED)):
        seaway = uvwaves.Seaway.calm(water_depth=depth)
        for plant in (fastpath.FastPlant(model, seaway, compiled=False),
                      fastpath.FastPlant(model, seaway),
                      fastpath.FastPlant(model, seaway, kernels=kernels)):
            assert plant.step(0.0, 1e-3, start.copy(), 1e-3, 1, np.zeros(22),
                              np.arange(22)) == expected, (depth, plant.compiled, plant.kernels)
    edge = uvwaves.initial_state((POSITION_RANGE - 1e-3, 0.0, 10.0), velocity=(2.0, 0, 0, 0, 0, 0))
    for plant in (fastpath.FastPlant(model, uvwaves.Seaway.calm(), compiled=False),
                  fastpath.FastPlant(model, uvwaves.Seaway.calm()),
                  fastpath.FastPlant(model, uvwaves.Seaway.calm(), kernels=kernels)):
        assert plant.step(0.0, 0.01, edge.copy(), 0.01, 1, np.zeros(22), np.arange(22)) == \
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


def test_a_cpu_without_the_flags_falls_back_to_numba(library, tmp_path, monkeypatch):
    (tmp_path / "uvwaves_kernels.so").write_bytes(library.read_bytes())
    (tmp_path / "uvwaves_kernels.cpu").write_text("fpu sse2 flag_no_cpu_has\n")
    loader._loaded.clear()
    try:
        assert precompiled(tmp_path) is None
        loader._loaded.clear()
        (tmp_path / "uvwaves_kernels.cpu").write_text("fpu sse2\n")
        assert isinstance(precompiled(tmp_path), PrecompiledKernels)
        loader._loaded.clear()
        assert precompiled(tmp_path / "missing") is None
        loader._loaded.clear()
        monkeypatch.setenv("UVWAVES_PRECOMPILED", "0")
        assert precompiled(tmp_path) is None
    finally:
        loader._loaded.clear()


_FRESH = """
import json, sys
import fmpy
result = fmpy.simulate_fmu(sys.argv[1], stop_time=2.0, output_interval=0.01,
                           start_values={"thrust": 50.0, "wave_model": 2}, output=["z", "theta"])
print(json.dumps({"z": float(result["z"][-1]), "numba": "numba" in sys.modules,
                  "scipy": "scipy" in sys.modules}))
"""


def _fresh_run(fmu):
    run = subprocess.run([sys.executable, "-c", _FRESH, str(fmu)], capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_the_plant_fmu_runs_without_numba_or_scipy(fmus, library, tmp_path):
    fresh = _fresh_run(fmus["UnderwaterVehicle"])
    assert not fresh["numba"] and not fresh["scipy"]
    # the same FMU told its CPU lacks a flag: numba's kernel, the same number bit for bit
    other = tmp_path / "UnderwaterVehicle.fmu"
    with zipfile.ZipFile(fmus["UnderwaterVehicle"]) as source, \
            zipfile.ZipFile(other, "w", zipfile.ZIP_DEFLATED) as target:
        for entry in source.infolist():
            data = source.read(entry)
            if entry.filename == "resources/uvwaves_kernels.cpu":
                data = b"flag_no_cpu_has\n"
            target.writestr(entry, data)
    with_numba = _fresh_run(other)
    assert with_numba["numba"]
    assert with_numba["z"] == fresh["z"]
    assert fresh["z"] != 12.0   # it moved


def test_importing_the_package_imports_neither_numba_nor_scipy():
    code = "import sys, uvwaves; print('numba' in sys.modules, 'scipy' in sys.modules)"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert run.stdout.split() == ["False", "False"], run.stderr


def test_a_kernel_that_does_not_link_leaves_numba_with_one_note(build_fmu, tmp_path, monkeypatch,
                                                                capsys):
    monkeypatch.setattr(build_fmu, "_compiler", lambda: "false")   # a "compiler" that fails
    # what numba emits does not matter to the linker that fails (and emitting takes ~20 s)
    monkeypatch.setattr(build_fmu, "_EMIT_KERNELS", "import sys; sys.stdout.write('object')")
    assert build_fmu.compile_kernels(tmp_path) is None
    assert build_fmu.compile_kernels(tmp_path) is None   # not tried again in this process
    notes = capsys.readouterr().err.strip().splitlines()
    assert len(notes) == 1 and notes[0].startswith("no precompiled kernel") and "linking" in notes[0]
    assert not list(tmp_path.glob("*.so"))
