"""The seaway synthesized in the kernel (uvwaves.kernel.synthesis): the wave
arrays of a plant from its parameters, the same as FastPlant makes of the
Python Seaway, to the last bit."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import uvwaves
from uvwaves import fastpath
from uvwaves.kernel import abi, random, synthesis

MODEL = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters())
#: The plant FMU's defaults (the paper's natural seaway).
DEFAULTS = dict(wave_model=2, wave_amplitude=0.7396, wave_frequency=0.8603, wave_phase=0.0,
                wave_heading=0.0, wind_speed=10.0, n_waves=15, omega_min=0.6, omega_max=2.0,
                seed=0, significant_wave_height=2.0, peak_period=9.0, jonswap_gamma=3.3,
                spreading_exponent=0.0, water_depth=0.0, g=9.81, current_speed=0.0,
                current_direction=0.0, current_bottom_speed=0.0, current_shear_depth=0.0)
#: The seaway's fields of the packed model.
SEAWAY_FIELDS = [abi.MODEL.slope, abi.MODEL.k_max, abi.MODEL.omega_max, abi.MODEL.water_depth,
                 *range(abi.MODEL.current, abi.MODEL.current + 5)]


def python_seaway(values):
    """The reference Seaway of these parameters (the seaway's, then the gravity)."""
    seaway = {name: value for name, value in values.items() if name != "g"}
    return uvwaves.waves.SeawayParameters(**seaway).seaway(values["g"])


def synthesized(values):
    parameters = np.zeros(abi.SEAWAY.size)
    for name, value in values.items():
        parameters[getattr(abi.SEAWAY, name)] = value
    n = synthesis.n_components(parameters[abi.SEAWAY.wave_model], parameters[abi.SEAWAY.n_waves])
    waves, coefficients = np.zeros((7, n)), np.zeros((11, n))
    packed = np.zeros(abi.MODEL.size)
    outcome = synthesis.synthesize(parameters, waves, coefficients, packed,
                                   np.zeros(n + 2 * synthesis.SPREADING_GRID),
                                   np.zeros(random.GENERATOR_WORDS, dtype=np.uint64))
    return outcome, waves, coefficients, packed


def assert_as_python(values):
    outcome, waves, coefficients, packed = synthesized(values)
    plant = fastpath.FastPlant(MODEL, python_seaway(values))
    assert outcome == 0
    np.testing.assert_array_equal(waves, plant.waves)
    np.testing.assert_array_equal(coefficients, plant.coefficients)
    np.testing.assert_array_equal(packed[SEAWAY_FIELDS], plant.model[SEAWAY_FIELDS])


@pytest.mark.parametrize("changes", [
    {}, {"seed": 7, "wave_heading": 0.3}, {"wave_model": 0}, {"wave_model": 1},
    {"wave_model": 1, "water_depth": 20.0}, {"wave_model": 3}, {"wave_model": 3, "jonswap_gamma": 1.0},
    {"spreading_exponent": 3.0, "seed": 2}, {"spreading_exponent": 1.0},
    {"spreading_exponent": 0.5}, {"water_depth": 30.0, "n_waves": 40}, {"n_waves": 1},
    {"n_waves": 200, "seed": 5}, {"wind_speed": 0.0},
    {"n_waves": 1000, "wave_model": 3, "spreading_exponent": 2.0, "water_depth": 50.0},
    {"current_speed": 0.5, "current_direction": 1.2}, {"wave_model": 0, "current_speed": 0.7},
    {"wave_model": 1, "current_speed": 2.0, "current_direction": math.pi},
    {"current_speed": 1.5, "current_direction": -2.0, "spreading_exponent": 4.0,
     "water_depth": 25.0},
    {"current_speed": 1.0, "current_direction": 0.4, "current_bottom_speed": 0.2,
     "current_shear_depth": 30.0}],
    ids=repr)
def test_the_arrays_are_pythons_bit_for_bit(changes):
    assert_as_python({**DEFAULTS, **changes})


@settings(max_examples=40, deadline=None)
@given(model=st.sampled_from([2, 3]), n_waves=st.integers(1, 300),
       seed=st.integers(0, 2**31 - 1), heading=st.floats(-4.0, 4.0),
       spreading=st.sampled_from([0.0, 0.25, 1.0, 2.5, 8.0]),
       depth=st.sampled_from([0.0, 8.0, 40.0, 300.0]), wind=st.floats(2.0, 25.0),
       omega_min=st.floats(0.2, 1.0), span=st.floats(0.1, 3.0),
       current=st.floats(0.0, 2.0), direction=st.floats(-4.0, 4.0),
       bottom=st.floats(0.0, 2.0), shear_depth=st.sampled_from([0.0, 5.0, 50.0]))
def test_any_spectral_seaway_is_pythons_bit_for_bit(model, n_waves, seed, heading, spreading,
                                                    depth, wind, omega_min, span, current,
                                                    direction, bottom, shear_depth):
    assert_as_python({**DEFAULTS, "wave_model": model, "n_waves": n_waves, "seed": seed,
                      "wave_heading": heading, "spreading_exponent": spreading,
                      "water_depth": depth, "wind_speed": wind, "omega_min": omega_min,
                      "omega_max": omega_min + span, "current_speed": current,
                      "current_direction": direction, "current_bottom_speed": bottom,
                      "current_shear_depth": shear_depth})


def test_an_overflowing_spectrum_is_refused():
    """Seaway refuses omega_min where the spectrum is not finite; so does the kernel."""
    values = {**DEFAULTS, "omega_min": 1e-80, "omega_max": 2.0}
    with pytest.raises(ValueError, match="omega_min"):
        python_seaway(values)
    assert synthesized(values)[0] == 1


def test_log_gamma_is_cpythons():
    """CPython's math.lgamma is its own Lanczos sum, not libm's (numba's)."""
    xs = np.concatenate((np.random.default_rng(0).uniform(1.0, 60.0, 2000),
                         [1.0, 1.5, 2.0, 2.5, 3.0, 4.999999, 5.0, 5.000001, 17.0]))
    assert [synthesis.log_gamma(x) for x in xs] == [math.lgamma(x) for x in xs]


def test_pairwise_sum_is_numpys():
    rng = np.random.default_rng(2)
    for n in [0, 1, 7, 8, 9, 127, 128, 129, 300, 1000, 4099, 20000]:
        values = rng.normal(size=n) * 10.0 ** rng.uniform(-6, 6, n)
        assert synthesis.pairwise_sum(values, 0, n) == np.sum(values)
