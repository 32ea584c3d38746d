"""The plant's initialization in the kernel (uvwaves.kernel.initialization):
from the plant FMU's parameters, the arrays, initial state and outputs the
Python plant makes of them, to the last bit; and its refusals, with the
numbers their messages name. The same for a vehicle file's plant: the
table its build packs (``fastpath.pack_table``), tuned by its parameters in
the kernel, against the Python plant's ``Vehicle.plant_tuned``."""

import dataclasses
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
from uvwaves.fins import FIN_INPUTS
from uvwaves.kernel.seaway import WAVE_ROWS, WEIGHT_ROWS
from uvwaves.vehicle_file import load_vehicle
from uvwaves.waves import SeawayParameters

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "fmu_src"))
try:   # the FMUs' adapter package is bundled into them, not installed
    from uvwaves_fmi.interfaces import PLANT_VARIABLES, plant_variables
finally:
    sys.path.pop(0)

DEFAULTS = {v.name: v.start for v in PLANT_VARIABLES if v.causality == "parameter"}
VEHICLE_NAMES = [name for name, _, _ in abi.VEHICLE.fields]


VEHICLES = pathlib.Path(__file__).resolve().parents[1] / "vehicles"


def by_kernel(values, t=0.0, table=np.zeros(0)):
    """The kernel's initialization; a vehicle file's plant (a ``table``) has
    no ellipsoid dimensions, so they are NaN."""
    parameters = np.array([float(values.get(name, math.nan)) for name, _, _ in abi.PLANT.fields])
    n = int(initialization.n_components(parameters))
    plant = PlantArrays(np.zeros(abi.MODEL.size), np.zeros((WAVE_ROWS, n)),
                        np.zeros((WEIGHT_ROWS, n)), np.zeros(abi.FLOW.size), np.zeros((4, n)),
                        np.zeros((4, n)))
    state, outputs = np.zeros(13), np.full(abi.STEP_REFERENCES, np.nan)
    report = np.zeros(abi.INITIALIZED.size)
    outcome = initialization.initialize(
        t, parameters, table, state, outputs, np.arange(abi.STEP_REFERENCES), plant,
        np.zeros(abi.initialize_work(n)),
        np.zeros(random.GENERATOR_WORDS, dtype=np.uint64), report)
    return outcome, plant, state, outputs[3:], report


def by_python(values, t=0.0, vehicle=None):
    """The Python plant's arrays: the paper's vehicle, or ``vehicle`` (a
    vehicle file's) as the parameters tune it."""
    forcing, fins = WAVE_FORCINGS[values["wave_forcing"]], FIN_INPUTS[values["fin_input"]]
    if vehicle is None:
        parameters = uvwaves.VehicleParameters(**{name: values[name] for name in VEHICLE_NAMES})
        model = uvwaves.VehicleModel.from_parameters(parameters, forcing, values["n_sections"],
                                                     fins)
    else:
        model = uvwaves.VehicleModel.from_vehicle(
            vehicle.plant_tuned({name: values[name] for name in uvwaves.vehicle.PLANT_VEHICLE_FIELDS}),
            forcing, values["n_sections"], fins)
    seaway = SeawayParameters(**{name: values[name] for name, _, _ in abi.SEAWAY.fields
                                 if name != "g"}).seaway(values["g"])
    plant = fastpath.FastPlant(model, seaway)
    state = uvwaves.initial_state(
        [values[name] for name in ("x0", "y0", "z0")],
        [values[name] for name in ("phi0", "theta0", "psi0")],
        [values[name] for name in ("u0", "v0", "w0", "p0", "q0", "r0")])
    return plant, state, plant.outputs(t, state)


def assert_as_python(changes, t=0.0, vehicle=None):
    if vehicle is None:
        values, table = {**DEFAULTS, **changes}, np.zeros(0)
    else:
        values = {**{v.name: v.start for v in plant_variables(vehicle)
                     if v.causality == "parameter"}, **changes}
        table = fastpath.pack_table(vehicle)
    outcome, arrays, state, outputs, _ = by_kernel(values, t, table)
    plant, reference_state, reference_outputs = by_python(values, t, vehicle)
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
    ({"z0": -0.2, "wave_model": 0}, abi.INIT_ABOVE_SURFACE, "height", 0.2 - 0.15),
    ({"water_depth": 12.1}, abi.INIT_BELOW_BOTTOM, "bottom", 12.15),
])
def test_refusals_name_their_numbers(changes, outcome, field, expected):
    got, _, _, _, report = by_kernel({**DEFAULTS, **changes})
    assert got == outcome
    if field is not None:
        assert math.isclose(report[getattr(abi.INITIALIZED, field)], expected, rel_tol=1e-12,
                            abs_tol=1e-12)


@pytest.fixture(scope="module")
def remus():
    return load_vehicle(VEHICLES / "remus100.toml")


@pytest.mark.parametrize("changes", [
    {}, {"wave_forcing": 1}, {"wave_forcing": 1, "n_sections": 1},
    {"wave_forcing": 1, "n_sections": abi.MAX_SECTIONS, "fin_input": 1},
    {"fin_input": 1, "r_cm": 0.005, "roll_damping": 0.5},
    {"mass": 33.0, "rho": 1000.0, "g": 9.7, "wave_forcing": 1, "n_sections": 9},
    {"cd0": 0.3, "cl_alpha": 1.0, "fin_area": 0.02, "fin_position": -0.5, "r_sp": 0.5},
    {"wave_model": 3, "spreading_exponent": 2.0, "water_depth": 40.0, "z0": 8.0},
], ids=lambda changes: ",".join(f"{k}={v}" for k, v in changes.items()) or "defaults")
def test_a_vehicle_files_plant_is_pythons(remus, changes):
    """REMUS 100 (Myring hull, BEM added mass, Mbar = rho V, finless damping):
    every array to the last bit, whichever parameters the host changes."""
    assert_as_python(changes, t=2.5, vehicle=remus)


@settings(max_examples=20, deadline=None)
@given(mass=st.floats(20.0, 40.0), rho=st.floats(990.0, 1040.0), r_cm=st.floats(-0.05, 0.05),
       forcing=st.integers(0, 1), sections=st.integers(1, abi.MAX_SECTIONS),
       fins=st.integers(0, 1), rule=st.sampled_from(["neutral", "displaced", "mass"]))
def test_any_tuning_of_a_vehicle_file_is_pythons(remus, mass, rho, r_cm, forcing, sections, fins,
                                                 rule):
    """Any mass, density and CM, either buoyancy, an Mbar that holds m, rho V
    or neither (each follows the tuning differently: Vehicle.tuned)."""
    vehicle = remus
    if rule == "displaced":
        vehicle = dataclasses.replace(remus, neutral_buoyancy=False)
    elif rule == "mass":
        vehicle = dataclasses.replace(remus, displaced_mass=remus.mass)
    assert_as_python({"mass": mass, "rho": rho, "r_cm": r_cm, "wave_forcing": forcing,
                      "n_sections": sections, "fin_input": fins, "z0": 30.0}, vehicle=vehicle)


def test_the_paper_vehicle_file_packs_as_the_paper_vehicle():
    """The paper's vehicle, from its vehicle file's table, gives the arrays the
    paper's plant makes from its parameters: two ways to the same bits (at
    the file's mass: another scales the file's inertia, where the paper's
    plant computes it anew, a rounding apart)."""
    vehicle = load_vehicle(VEHICLES / "paper_ellipsoid.toml")
    for changes in ({}, {"wave_forcing": 1, "n_sections": 12}, {"fin_input": 1, "r_sp": 0.7}):
        from_parameters = by_kernel({**DEFAULTS, **changes})
        from_table = by_kernel({**DEFAULTS, **changes}, table=fastpath.pack_table(vehicle))
        assert from_parameters[0] == from_table[0] == abi.INIT_OK
        np.testing.assert_array_equal(from_table[1].model, from_parameters[1].model)


def test_a_mesh_hull_refuses_the_strip_model_as_python_does(remus):
    """A hull known by its tabulated properties has no cross-sections: the
    strip model is refused with the Python plant's message."""
    hull = uvwaves.hull.TabulatedHull(remus.hull.volume, remus.hull.length,
                                      remus.hull.frontal_area, remus.hull.planform_area,
                                      np.eye(3), remus.hull.clearance_discs())
    vehicle = dataclasses.replace(remus, hull=hull)
    values = {**{v.name: v.start for v in plant_variables(vehicle) if v.causality == "parameter"},
              "wave_forcing": 1}
    outcome, *_ = by_kernel(values, table=fastpath.pack_table(vehicle))
    assert outcome == abi.INIT_NO_SECTIONS
    with pytest.raises(ValueError) as refused:
        by_python(values, vehicle=vehicle)
    assert str(refused.value) == abi.INIT_MESSAGES[abi.INIT_NO_SECTIONS]


#: What a parameter needs of the others to matter at initialization.
_CONTEXT = {"n_sections": {"wave_forcing": 1}, "current_direction": {"current_speed": 0.5}}
#: Parameters the initialization does not read (the step does).
_STEP_ONLY = {"max_step"}


def _moved(allowed, default):
    """A value other than ``default`` that ``allowed`` admits: the next choice
    or whole number, else 5 % more (1 % of the range where ``default`` is 0)."""
    if allowed.kind == "choice":
        return next(choice for choice in allowed.choices if choice != default)
    if allowed.kind == "integer":
        return default + 1 if default + 1 <= allowed.high else default - 1
    return default * 1.05 if default != 0.0 else 0.01 * (allowed.high - allowed.low)


def _arrays(values, vehicle):
    table = np.zeros(0) if vehicle is None else fastpath.pack_table(vehicle)
    outcome, arrays, state, outputs, _ = by_kernel(values, 2.5, table)
    assert outcome == abi.INIT_OK
    return [*arrays[:5], state, outputs]


@pytest.mark.parametrize("vehicle_file", [None, "remus100.toml"])
def test_every_plant_parameter_moves_the_kernel_as_it_moves_python(vehicle_file):
    """Each plant parameter of the descriptions (uvwaves.plant), moved from its
    default in turn: the kernel's initialization gives Python's arrays, state
    and outputs to the bit, and they differ from the defaults' - so a
    parameter the kernel forgets, or that nothing reads, fails here."""
    from uvwaves.plant import plant_fields
    vehicle = None if vehicle_file is None else load_vehicle(VEHICLES / vehicle_file)
    starts = DEFAULTS if vehicle is None else {
        v.name: v.start for v in plant_variables(vehicle) if v.causality == "parameter"}
    for field in plant_fields():
        if field.name not in starts or field.name in _STEP_ONLY:
            continue
        allowed = field.metadata["allowed"]
        context = dict(_CONTEXT.get(field.name, {}))
        if allowed.when is not None:
            context[allowed.when[0]] = allowed.when[1][-1]
        before = {**starts, **context}
        changes = {**context, field.name: _moved(allowed, starts[field.name])}
        assert_as_python(changes, t=2.5, vehicle=vehicle)
        moved = _arrays({**starts, **changes}, vehicle)
        unmoved = _arrays(before, vehicle)
        assert any(a.shape != b.shape or not np.array_equal(a, b)
                   for a, b in zip(moved, unmoved)), f"{field.name} changes nothing"

