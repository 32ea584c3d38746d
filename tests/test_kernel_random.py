"""numpy's default generator written out for the kernel (uvwaves.kernel.random):
the same draws as ``numpy.random.default_rng(seed)``, bit for bit."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uvwaves.kernel import random

SEEDS = (0, 1, 42, 2**31 - 1, 2**32, 12345678901, 2**64 - 1)


def seeded(entropy):
    generator = np.zeros(random.GENERATOR_WORDS, dtype=np.uint64)
    random.seed(generator, np.uint64(entropy))
    return generator


@pytest.mark.parametrize("entropy", SEEDS)
def test_the_seeded_state_is_numpys(entropy):
    generator = seeded(entropy)
    state = np.random.PCG64(entropy).state["state"]
    assert (int(generator[0]) << 64) | int(generator[1]) == state["state"]
    assert (int(generator[2]) << 64) | int(generator[3]) == state["inc"]


@pytest.mark.parametrize("entropy", SEEDS)
def test_a_seaways_draws_are_numpys_bit_for_bit(entropy):
    """The phases, then the spread headings' uniforms, as Seaway.from_spectrum draws them."""
    generator = seeded(entropy)
    reference = np.random.default_rng(entropy)
    for low, high, count in ((0.0, 2.0 * math.pi, 15), (0.0, 1.0, 15), (-3.0, 0.5, 1000)):
        drawn = np.empty(count)
        random.uniform(generator, low, high, drawn)
        np.testing.assert_array_equal(drawn, reference.uniform(low, high, count))
    raw = [random.next_uint64(generator) for _ in range(5)]
    assert raw == [int(value) for value in reference.bit_generator.random_raw(5)]


@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=0, max_value=2**64 - 1))
def test_any_seed_draws_numpys_doubles(entropy):
    drawn = np.empty(8)
    random.uniform(seeded(entropy), 0.0, 1.0, drawn)
    np.testing.assert_array_equal(drawn, np.random.default_rng(entropy).random(8))


def test_a_copied_generator_continues_bit_for_bit():
    """The generator is four words of the caller's memory: an FMU state copy
    restores it."""
    generator = seeded(7)
    first = np.empty(10)
    random.uniform(generator, 0.0, 1.0, first)
    saved = generator.copy()
    after, again = np.empty(10), np.empty(10)
    random.uniform(generator, 0.0, 1.0, after)
    random.uniform(saved, 0.0, 1.0, again)
    np.testing.assert_array_equal(after, again)
    assert not np.array_equal(first, after)
