"""The plant's initialization in the kernel (uvwaves.kernel.initialization):
from the plant FMU's parameters, the arrays, initial state and outputs the
Python plant makes of them, to the last bit; and its refusals, with the
numbers their messages name."""

import math
import pathlib
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import uvwaves
from uvwaves import fastpath
from uvwaves.dynamics import OUTPUT_NAMES, WAVE_FORCINGS
from uvwaves.kernel import PlantArrays, abi, initialization, random
from uvwaves.kernel.seaway import WAVE_ROWS, WEIGHT_ROWS
from uvwaves.waves import seaway_from_parameters

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "fmu_src"))
try:   # the FMUs' adapter package is bundled into them, not installed
    from uvwaves_fmi.interfaces import PLANT_VARIABLES
finally:
    sys.path.pop(0)

DEFAULTS = {v.name: v.start for v in PLANT_VARIABLES if v.causality == "parameter"}
VEHICLE_NAMES = [name for name, _, _ in abi.VEHICLE.fields]


def by_kernel(values, t=0.0):
    parameters = np.array([float(values[name]) for name, _, _ in abi.PLANT.fields])
    n = int(initialization.n_components(parameters))
    plant = PlantArrays(np.zeros(abi.MODEL.size), np.zeros((WAVE_ROWS, n)),
                        np.zeros((WEIGHT_ROWS, n)), np.zeros(abi.FLOW.size), np.zeros((4, n)),
                        np.zeros((4, n)))
    state, outputs = np.zeros(13), np.full(22, np.nan)
    report = np.zeros(abi.INITIALIZED.size)
    outcome = initialization.initialize(
        t, parameters, state, outputs, np.arange(22), plant, np.zeros(abi.initialize_work(n)),
        np.zeros(random.GENERATOR_WORDS, dtype=np.uint64), report)
    return outcome, plant, state, outputs[3:], report


def by_python(values, t=0.0):
    vehicle = uvwaves.VehicleParameters(**{name: values[name] for name in VEHICLE_NAMES})
    model = uvwaves.VehicleModel.from_parameters(vehicle, WAVE_FORCINGS[values["wave_forcing"]],
                                                 values["n_sections"])
    seaway = seaway_from_parameters(**{name: values[name] for name, _, _ in abi.SEAWAY.fields})
    plant = fastpath.FastPlant(model, seaway)
    state = uvwaves.initial_state(
        [values[name] for name in ("x0", "y0", "z0")],
        [values[name] for name in ("phi0", "theta0", "psi0")],
        [values[name] for name in ("u0", "v0", "w0", "p0", "q0", "r0")])
    return plant, state, plant.outputs(t, state)


def assert_as_python(changes, t=0.0):
    values = {**DEFAULTS, **changes}
    outcome, arrays, state, outputs, _ = by_kernel(values, t)
    plant, reference_state, reference_outputs = by_python(values, t)
    assert outcome == abi.INIT_OK
    for name in ("model", "waves", "coefficients", "flow", "base"):
        np.testing.assert_array_equal(getattr(arrays, name), getattr(plant.arrays, name), name)
    np.testing.assert_array_equal(state, reference_state)
    np.testing.assert_array_equal(outputs, reference_outputs[:len(OUTPUT_NAMES)])


@pytest.mark.parametrize("changes", [
    {}, {"wave_model": 0}, {"wave_model": 1}, {"wave_model": 3, "n_waves": 40},
    {"spreading_exponent": 4.0, "seed": 7}, {"water_depth": 30.0, "z0": 20.0},
    {"wave_forcing": 1}, {"wave_forcing": 1, "n_sections": 5, "wave_model": 3},
    {"phi0": 0.1, "theta0": -0.2, "psi0": 2.0, "u0": 1.5, "q0": 0.01, "x0": 30.0},
    {"current_speed": 0.7, "current_direction": 2.0},
    {"wave_model": 0, "current_speed": 0.5, "wave_forcing": 1},
], ids=lambda changes: ",".join(f"{k}={v}" for k, v in changes.items()) or "defaults")
def test_the_plant_is_pythons(changes):
    assert_as_python(changes, t=2.5)


@settings(max_examples=25, deadline=None)
@given(kind=st.sampled_from([1, 2, 3]), n_waves=st.integers(1, 60), seed=st.integers(0, 2**31 - 1),
       spreading=st.sampled_from([0.0, 1.0, 7.5]), depth=st.sampled_from([0.0, 25.0, 300.0]),
       heading=st.floats(-3.0, 3.0), z0=st.floats(5.0, 15.0), theta0=st.floats(-0.3, 0.3),
       forcing=st.integers(0, 1), mass=st.floats(60.0, 120.0))
def test_any_plant_is_pythons(kind, n_waves, seed, spreading, depth, heading, z0, theta0,
                              forcing, mass):
    assert_as_python({"wave_model": kind, "n_waves": n_waves, "seed": seed,
                      "spreading_exponent": spreading, "water_depth": depth,
                      "wave_heading": heading, "z0": z0, "theta0": theta0, "wave_forcing": forcing,
                      "mass": mass})


@pytest.mark.parametrize("changes, outcome, field, expected", [
    ({"r_cm": 0.2}, abi.INIT_MASS_OUTSIDE, "half_draft", 0.15),
    ({"omega_min": 2.0, "omega_max": 1.0}, abi.INIT_BAND, None, None),
    ({"omega_min": 1e-80}, abi.INIT_SPECTRUM, "omega", 1e-80),
    ({"z0": 0.1, "wave_model": 0}, abi.INIT_ABOVE_SURFACE, "height", 0.15 - 0.1),
    ({"water_depth": 12.1}, abi.INIT_BELOW_BOTTOM, "bottom", 12.15),
])
def test_refusals_name_their_numbers(changes, outcome, field, expected):
    got, _, _, _, report = by_kernel({**DEFAULTS, **changes})
    assert got == outcome
    if field is not None:
        assert math.isclose(report[getattr(abi.INITIALIZED, field)], expected, rel_tol=1e-12,
                            abs_tol=1e-12)
