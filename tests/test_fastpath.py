"""The compiled hot path against the reference implementation of eq. (3)."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import uvwaves
from uvwaves import fastpath
from uvwaves.kernel import PlantArrays
from uvwaves.kernel import seaway as kernel_seaway
from uvwaves.kernel import abi
from uvwaves.dynamics import OUTPUT_NAMES, rk4_step
from uvwaves.vehicle_file import load_vehicle

ROOT = Path(__file__).resolve().parent.parent

MODEL = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters())
SEAWAYS = {
    "paper": uvwaves.Seaway.pierson_moskowitz(10.0, seed=0),
    "spread_finite_depth": uvwaves.Seaway.jonswap(3.0, 9.0, n_waves=40, seed=2,
                                                  spreading_exponent=3.0, water_depth=30.0),
    "calm": uvwaves.Seaway.calm(),
    # a uniform current across the waves (docs/theory.rst §13)
    "current": uvwaves.Seaway.pierson_moskowitz(10.0, seed=0).with_current(0.8, 1.2),
    "calm_current": uvwaves.Seaway.calm().with_current(0.5, -0.4),
    "current_against_spread": uvwaves.Seaway.jonswap(
        3.0, 9.0, n_waves=40, seed=2, spreading_exponent=3.0, water_depth=30.0).with_current(
        1.5, math.pi),
    # a current sheared over the states' depths (rotational: a gradient not symmetric)
    "sheared_current": uvwaves.Seaway.pierson_moskowitz(10.0, seed=0).with_current(
        1.0, 0.7, bottom_speed=0.1, shear_depth=8.0),
}


def random_states(count, seed=1):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        state = np.concatenate((rng.normal(size=3) * 5 + (0, 0, 15), rng.normal(size=4),
                                rng.normal(size=6)))
        state[3:7] /= np.linalg.norm(state[3:7])
        yield state, rng.normal(size=3) * 40


requires_numba = pytest.mark.skipif(not fastpath.NUMBA, reason="numba is not installed")


@requires_numba
@pytest.mark.parametrize("name", SEAWAYS)
def test_compiled_derivative_matches_the_reference(name):
    """1e-12 relative (to the largest entry) on random states; measured ~1e-14."""
    seaway = SEAWAYS[name]
    plant = fastpath.FastPlant(MODEL, seaway)
    for state, control in random_states(200):
        reference = MODEL.derivative(1.3, state, seaway, tuple(control))
        fast = plant.derivative(1.3, state, control)
        assert np.max(np.abs(fast - reference)) <= 1e-12 * np.max(np.abs(reference))


def surface_model(hull, forcing="point"):
    """The paper's vehicle (an ellipsoid) or REMUS 100 (a hull of discs) with
    1 % reserve buoyancy."""
    if hull == "ellipsoid":
        return uvwaves.VehicleModel.from_parameters(
            uvwaves.VehicleParameters(reserve_buoyancy=0.01), wave_forcing=forcing)
    remus = dataclasses.replace(load_vehicle(ROOT / "vehicles" / "remus100.toml"),
                                reserve_buoyancy=0.01)
    return uvwaves.VehicleModel.from_vehicle(remus, wave_forcing=forcing)


def crossing_states(count, seed):
    """Random states with the CB within 0.3 m of the mean level, any attitude."""
    for state, control in random_states(count, seed=seed):
        state[2] = 0.3 * math.tanh(state[2] - 15.0)
        yield state, control


@requires_numba
@pytest.mark.parametrize("name", ["paper", "spread_finite_depth", "calm", "current"])
@pytest.mark.parametrize("hull, forcing", [("ellipsoid", "point"), ("ellipsoid", "strip"),
                                           ("discs", "point"), ("discs", "strip")])
def test_compiled_derivative_matches_the_reference_through_the_surface(name, hull, forcing):
    """States whose hull crosses the surface of a vehicle with 1 % reserve
    buoyancy: the kernel's hydrostatics (the wetted ellipsoid, or the discs'
    segments, under the tangent plane) agree with the reference's to 1e-12
    relative, on states partly wet, dry and under."""
    seaway = SEAWAYS[name]
    model = surface_model(hull, forcing)
    plant = fastpath.FastPlant(model, seaway)
    fractions = []
    for state, control in crossing_states(300, seed=4):
        rotation = uvwaves.attitude.rotation_matrix(state[3:7])
        wetted = model.wetted(state, rotation, seaway, 1.3)
        fractions.append(1.0 if wetted is None else wetted[0])
        reference = model.derivative(1.3, state, seaway, tuple(control))
        fast = plant.derivative(1.3, state, control)
        assert np.max(np.abs(fast - reference)) <= 1e-12 * np.max(np.abs(reference))
    fractions = np.array(fractions)
    assert np.sum((fractions > 0.0) & (fractions < 1.0)) > 100
    assert np.any(fractions == 0.0) and np.any(fractions == 1.0)


@requires_numba
@pytest.mark.parametrize("name", ["paper", "spread_finite_depth"])
@pytest.mark.parametrize("hull, forcing", [("ellipsoid", "point"), ("ellipsoid", "strip"),
                                           ("discs", "point")])
def test_compiled_outputs_match_the_reference(name, hull, forcing):
    """The outputs to 1e-12 (the wetted fraction and the antenna's clearance
    among them), and the immersion's sign, with its value where the hull may
    be out of the water (the kernel gives the CB's depth, a lower bound,
    where the hull is surely submerged), on deep and crossing states."""
    seaway = SEAWAYS[name]
    model = surface_model(hull, forcing)
    plant = fastpath.FastPlant(model, seaway)
    signs, fractions = [], []
    for state, _ in [*random_states(50, seed=3), *crossing_states(100, seed=5)]:
        reference = model.outputs(state, seaway, 2.0)
        fast = plant.outputs(2.0, state)
        expected = np.array([reference[key] for key in OUTPUT_NAMES])
        np.testing.assert_allclose(fast[:abi.N_OUTPUTS], expected, rtol=1e-12, atol=1e-12)
        immersion, fast_immersion = model.immersion(state, seaway, 2.0), fast[abi.IMMERSION]
        assert (fast_immersion > 0) == (immersion > 0) and fast_immersion <= immersion + 1e-12
        if reference["wetted_fraction"] < 1.0:
            assert fast_immersion == pytest.approx(immersion, abs=1e-12)
        signs.append(immersion > 0)
        fractions.append(reference["wetted_fraction"])
    assert 0 < sum(signs) < len(signs)
    assert 0.0 < np.mean(np.array(fractions) < 1.0) < 1.0


@requires_numba
def test_compiled_steps_follow_the_reference_trajectory():
    """Ten seconds in two substeps per call, as the FMU steps: the same RK4 steps as
    the reference, apart by rounding only (measured ~1e-13)."""
    seaway = SEAWAYS["paper"]
    plant = fastpath.FastPlant(MODEL, seaway)
    control = (50.0, 10.0, -5.0)
    state = reference = uvwaves.initial_state(velocity=(2.3, 0.05, 0.1, 0.01, 0.02, 0.03))
    for k in range(1000):
        plant.outputs(k * 0.01, state)        # as the FMU does: outputs, then the next step
        state = plant.advance(k * 0.01, state, 0.005, 2, control)
        for j in range(2):
            reference = rk4_step(lambda t, s: MODEL.derivative(t, s, seaway, control),
                                 k * 0.01 + j * 0.005, reference, 0.005)
    assert np.max(np.abs(state - reference)) < 1e-10


@requires_numba
@pytest.mark.parametrize("name", ["paper", "spread_finite_depth"])
def test_shifted_flow_at_the_edge_of_its_range_is_the_exact_flow(name):
    """Phases rotated from an origin as far as the series go (_reach 1: a
    phase change of MAX_SHIFT or a k dz of MAX_DECAY) give the flow of
    phases evaluated afresh to 2e-15 of each sum's scale (the sum of its
    terms' weights; measured up to 3.3e-16; one series term fewer would miss
    by ~6e-15). Near t = 0 and x = 0, so that the phases themselves round by
    less than that."""
    plant = fastpath.FastPlant(MODEL, SEAWAYS[name])
    weights = np.abs(plant.coefficients).sum(axis=1)
    # the sums' order: vx, vy, vz, ax, ay, az, gxx, gxy, gyy, gzz, gxz, gyz, elevation
    scale = np.concatenate((weights[[0, 1, 2, 3, 4, 8, 5, 6, 7]], [weights[5] + weights[7]],
                            weights[9:], [np.sum(plant.waves[6])]))
    origin = np.array([0.3, -0.2, 12.0, 0.4])
    flow = np.full(abi.FLOW.size, np.nan)
    base = np.zeros_like(plant._phases)
    kernel_seaway.renew(*origin, PlantArrays(plant.model, plant.waves, plant.coefficients, flow,
                                             base, np.zeros_like(base)))
    k_max, omega_max = plant.model[abi.MODEL.k_max], plant.model[abi.MODEL.omega_max]
    rng = np.random.default_rng(4)
    for _ in range(50):
        direction = rng.normal(size=3)
        share = rng.uniform(size=2)
        shift = np.concatenate((direction[:2] / np.abs(direction[:2]).sum() * share[0]
                                * kernel_seaway.MAX_SHIFT / k_max,
                                [np.sign(direction[2]) * kernel_seaway.MAX_DECAY / k_max],
                                [np.sign(share[1] - 0.5) * (1 - share[0]) * kernel_seaway.MAX_SHIFT
                                 / omega_max]))
        point = origin + shift
        assert kernel_seaway.reach(*point, flow, abi.FLOW.origin, plant.model) == pytest.approx(1.0)
        shifted = np.array(kernel_seaway.with_current(kernel_seaway.shifted_sums(
            *shift, plant.waves, plant.coefficients, base), point[2], plant.model))
        exact = np.array(kernel_seaway.flow_at(*point, plant.waves, plant.coefficients,
                                               np.zeros_like(base), plant.model))
        assert np.all(np.abs(shifted - exact) <= 2e-15 * scale)


@requires_numba
def test_steps_keep_their_origin_while_the_shifts_allow():
    """At h = 0.01 s in the paper's sea a step moves the phases by ~0.03 rad:
    several steps go by before the phases are evaluated afresh, and the
    outputs still follow the reference's (1e-12)."""
    seaway = SEAWAYS["paper"]
    plant = fastpath.FastPlant(MODEL, seaway)
    state = uvwaves.initial_state(velocity=(2.3, 0.0, 0.1, 0.0, 0.0, 0.0))
    values, references = np.zeros(abi.STEP_REFERENCES), np.arange(abi.STEP_REFERENCES)
    values[0] = 50.0
    plant.outputs(0.0, state)
    origins = set()
    for k in range(40):
        assert plant.step(k * 0.01, (k + 1) * 0.01, state, 0.01, 1, values,
                          references) == fastpath.STEP_OK
        origins.add(tuple(plant._flow[abi.FLOW["origin"]]))
        reference = MODEL.outputs(state, seaway, (k + 1) * 0.01)
        np.testing.assert_allclose(values[3:], [reference[key] for key in OUTPUT_NAMES],
                                   rtol=1e-12, atol=1e-12)
    assert 2 <= len(origins) <= 10


def test_the_fallback_is_the_reference():
    seaway = SEAWAYS["spread_finite_depth"]
    plant = fastpath.FastPlant(MODEL, seaway, reference=True)
    for state, control in random_states(20):
        assert np.array_equal(plant.derivative(0.7, state, control),
                              MODEL.derivative(0.7, state, seaway, tuple(control)))
    state = uvwaves.initial_state()
    expected = rk4_step(lambda t, s: MODEL.derivative(t, s, seaway, (50.0, 0, 0)), 0.0, state,
                        0.01)
    assert np.array_equal(plant.advance(0.0, state, 0.01, 1, (50.0, 0.0, 0.0)), expected)


try:
    from hypothesis import assume, given, settings, strategies
except ImportError:  # pragma: no cover - hypothesis is in the test extra
    given = None

if given is not None:
    _unit = strategies.floats(-1.0, 1.0, allow_nan=False)
    _speed = strategies.floats(-3.0, 3.0, allow_nan=False)

    @requires_numba
    @settings(max_examples=300, deadline=None)
    @given(position=strategies.tuples(strategies.floats(-50, 50), strategies.floats(-50, 50),
                                      strategies.floats(0.5, 60.0)),
           quaternion=strategies.tuples(_unit, _unit, _unit, _unit),
           velocity=strategies.tuples(*[_speed] * 6),
           control=strategies.tuples(*[strategies.floats(-100.0, 100.0)] * 3),
           t=strategies.floats(0.0, 600.0))
    def test_compiled_derivative_property(position, quaternion, velocity, control, t):
        """Any state: the compiled right-hand side equals the reference to 1e-12."""
        norm = np.linalg.norm(quaternion)
        assume(norm > 1e-3)
        state = np.concatenate((position, np.array(quaternion) / norm, velocity))
        seaway = SEAWAYS["spread_finite_depth"]
        reference = MODEL.derivative(t, state, seaway, control)
        fast = fastpath.FastPlant(MODEL, seaway).derivative(t, state, control)
        assert np.max(np.abs(fast - reference)) <= 1e-12 * max(1.0, np.max(np.abs(reference)))


_PLAIN_PLANT = """
import json, sys
import numpy as np
from uvwaves import fastpath
from uvwaves.plant import plant_fields
values = {field.name: field.default for field in plant_fields()}
values.update(json.loads(sys.argv[1]))
plant, state, outcome, _ = fastpath.FastPlant.from_parameters(values)
from uvwaves.kernel import abi
step_values = np.zeros(abi.STEP_REFERENCES)
step_values[0] = 50.0
references = np.arange(abi.STEP_REFERENCES, dtype=np.int64)
for k in range(20):
    assert plant.step(0.05 * k, 0.05 * (k + 1), state, 0.01, 5, step_values, references) == 0
print(json.dumps({"numba": fastpath.NUMBA, "outcome": outcome, "model": plant.model.tolist(),
                  "waves": plant.waves.tolist(), "state": state.tolist()}))
"""


@requires_numba
@pytest.mark.parametrize("changes", [{}, {"wave_model": 3, "spreading_exponent": 2.0,
                                          "wave_forcing": 1, "water_depth": 40.0}])
def test_a_plant_of_parameters_without_numba_runs_the_same_kernel(changes):
    """Without numba (NUMBA_DISABLE_JIT) the kernel runs as plain Python: a
    plant made from its parameters gets the arrays numba's initialization
    makes, to the bit, and a second of steps within 1e-12 of numba's."""
    import json
    import os
    import subprocess
    import sys
    run = subprocess.run([sys.executable, "-c", _PLAIN_PLANT, json.dumps(changes)],
                         capture_output=True, text=True, timeout=300,
                         env={**os.environ, "NUMBA_DISABLE_JIT": "1"})
    assert run.returncode == 0, run.stderr[-2000:]
    plain = json.loads(run.stdout)
    assert plain["numba"] is False and plain["outcome"] == abi.INIT_OK
    from uvwaves.plant import plant_fields
    values = {**{field.name: field.default for field in plant_fields()}, **changes}
    plant, state, outcome, _ = fastpath.FastPlant.from_parameters(values)
    np.testing.assert_array_equal(plain["model"], plant.model)
    np.testing.assert_array_equal(plain["waves"], plant.waves)
    step_values = np.zeros(abi.STEP_REFERENCES)
    step_values[0] = 50.0
    references = np.arange(abi.STEP_REFERENCES, dtype=np.int64)
    for k in range(20):
        assert plant.step(0.05 * k, 0.05 * (k + 1), state, 0.01, 5, step_values,
                          references) == abi.STEP_OK
    np.testing.assert_allclose(plain["state"], state, rtol=1e-12, atol=1e-12)
