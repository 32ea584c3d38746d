"""numpy's default random generator written out for the kernel: PCG64 seeded
by a SeedSequence.

``uvwaves.Seaway`` draws its wave phases (and spread headings) from
``numpy.random.default_rng(seed)``; a seaway synthesized in compiled code
(without Python) must draw the same numbers. These functions reproduce
numpy's algorithms draw for draw: SeedSequence's entropy pool and state
words (numpy's ``bit_generator.pyx``), PCG64's 128-bit linear congruential
step with its XSL-RR output (O'Neill's PCG; numpy's ``pcg64.h``), and the
doubles of ``Generator.random`` and ``Generator.uniform`` (the top 53 bits
of a 64-bit draw). A test holds them to numpy bit for bit.

A generator is a ``uint64`` array of 4: the state's high and low words, then
the increment's; it lives in the caller's memory (an FMU's state). All
arithmetic is on ``uint64`` with no overflow (products of 32-bit halves),
so numba and plain Python compute the same words.
"""

import numpy as np

from . import compiled, compiled_inline
from .abi import GENERATOR_WORDS

__all__ = ["GENERATOR_WORDS", "seed", "next_uint64", "next_double", "uniform"]


_U = np.uint64
_M32 = _U(0xFFFFFFFF)
_S32, _S11, _S58, _S63, _S16, _S1, _S64 = _U(32), _U(11), _U(58), _U(63), _U(16), _U(1), _U(64)
_ZERO, _ONE = _U(0), _U(1)
# PCG64's multiplier (PCG_DEFAULT_MULTIPLIER_128), high and low words
_MULT_HIGH, _MULT_LOW = _U(2549297995355413924), _U(4865540595714422341)
# SeedSequence's hash constants and its pool of 4 words
_INIT_A, _MULT_A = _U(0x43B0D7E5), _U(0x931E8875)
_INIT_B, _MULT_B = _U(0x8B51F9DD), _U(0x58F38DED)
_MIX_MULT_L, _MIX_MULT_R = _U(0xCA01F9DD), _U(0x4973F715)
_POOL = 4
_TWO_TO_MINUS_53 = 1.0 / 9007199254740992.0


@compiled_inline
def _multiply(a, b):
    """The 128-bit product of two uint64 words: (high, low)."""
    a0, a1, b0, b1 = a & _M32, a >> _S32, b & _M32, b >> _S32
    p00, p01, p10, p11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
    middle = (p00 >> _S32) + (p01 & _M32) + (p10 & _M32)
    return (p11 + (p01 >> _S32) + (p10 >> _S32) + (middle >> _S32),
            ((middle & _M32) << _S32) | (p00 & _M32))


@compiled_inline
def _add(a, b):
    """a + b of uint64 words: (carry, sum mod 2^64)."""
    low = (a & _M32) + (b & _M32)
    high = (a >> _S32) + (b >> _S32) + (low >> _S32)
    return high >> _S32, ((high & _M32) << _S32) | (low & _M32)


@compiled_inline
def _step(generator):
    """state = state * multiplier + increment (mod 2^128)."""
    high, low = generator[0], generator[1]
    product_high, product_low = _multiply(low, _MULT_LOW)
    _, cross = _add(_multiply(high, _MULT_LOW)[1], _multiply(low, _MULT_HIGH)[1])
    _, product_high = _add(product_high, cross)
    carry, new_low = _add(product_low, generator[3])
    _, new_high = _add(product_high, generator[2])
    _, new_high = _add(new_high, carry)
    generator[0], generator[1] = new_high, new_low


@compiled
def next_uint64(generator):
    """The next 64-bit draw (numpy's ``PCG64.random_raw``)."""
    _step(generator)
    high, low = generator[0], generator[1]
    value, rotation = high ^ low, high >> _S58
    return (value >> rotation) | (value << ((_S64 - rotation) & _S63))


@compiled
def next_double(generator):
    """The next double in [0, 1) (numpy's ``Generator.random``)."""
    return float(next_uint64(generator) >> _S11) * _TWO_TO_MINUS_53


@compiled
def uniform(generator, low, high, out):
    """``out`` filled as numpy's ``Generator.uniform(low, high, len(out))``."""
    span = high - low
    for i in range(len(out)):
        out[i] = low + span * next_double(generator)


@compiled_inline
def _hash(value, constant):
    """SeedSequence's hashmix: (the hashed word, the next hash constant)."""
    value = (value ^ constant) & _M32
    constant = (constant * _MULT_A) & _M32
    value = (value * constant) & _M32
    return value ^ (value >> _S16), constant


@compiled_inline
def _mix(x, y):
    """SeedSequence's mix: L x - R y (mod 2^32), written without a negative."""
    result = (((_MIX_MULT_L * x) & _M32) + (_M32 + _ONE - ((_MIX_MULT_R * y) & _M32))) & _M32
    return result ^ (result >> _S16)


@compiled
def seed(generator, entropy):
    """Seed ``generator`` as ``numpy.random.default_rng(entropy)`` does, for
    a whole number 0 <= entropy < 2^64 (one or two 32-bit entropy words; from
    Python, a ``numpy.uint64`` above 2^63). Allocates nothing: the entropy
    pool lives in ``generator`` until the state replaces it."""
    entropy = _U(entropy)
    low_word, high_word = entropy & _M32, entropy >> _S32
    n_words = 2 if high_word != _ZERO else 1
    pool = generator   # SeedSequence's pool of 4 words
    constant = _INIT_A
    for i in range(_POOL):
        word = _ZERO
        if i < n_words:
            word = low_word if i == 0 else high_word
        pool[i], constant = _hash(word, constant)
    for source in range(_POOL):
        for target in range(_POOL):
            if source != target:
                hashed, constant = _hash(pool[source], constant)
                pool[target] = _mix(pool[target], hashed)
    # generate_state(4, uint64): 8 words from the pool in turn, paired
    # little-endian into the initial state (high, low) and the sequence
    halves = (_ZERO, _ZERO, _ZERO, _ZERO)
    constant = _INIT_B
    for i in range(8):
        value = (pool[i % _POOL] ^ constant) & _M32
        constant = (constant * _MULT_B) & _M32
        value = (value * constant) & _M32
        value = value ^ (value >> _S16)
        if i % 2 == 1:
            value = value << _S32
        half = i // 2
        halves = (halves[0] | value if half == 0 else halves[0],
                  halves[1] | value if half == 1 else halves[1],
                  halves[2] | value if half == 2 else halves[2],
                  halves[3] | value if half == 3 else halves[3])
    initial_high, initial_low, sequence_high, sequence_low = halves
    # pcg64_set_seed: increment = (sequence << 1) | 1, one step, state += initial, one step
    generator[2] = (sequence_high << _S1) | (sequence_low >> _S63)
    generator[3] = (sequence_low << _S1) | _ONE
    generator[0], generator[1] = _ZERO, _ZERO
    _step(generator)
    carry, generator[1] = _add(generator[1], initial_low)
    _, high = _add(generator[0], initial_high)
    _, generator[0] = _add(high, carry)
    _step(generator)
