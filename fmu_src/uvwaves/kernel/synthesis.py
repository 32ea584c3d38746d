"""The seaway synthesized in the kernel: a plant's wave arrays from its parameters.

This is what makes every plant FMU's wave arrays, in the native library's
compiled backend and in the Python slave alike
(``fastpath.FastPlant.from_parameters``). It computes what
:class:`uvwaves.waves.Seaway` (its constructors ``calm``, ``regular``,
``pierson_moskowitz``, ``jonswap``, ``from_spectrum``) and
:class:`uvwaves.fastpath.FastPlant` compute in Python, written out in
scalar form for compiled code, so that an FMU can build its seaway without
an interpreter (docs/theory.rst §2-§3): the spectrum sampled on the
frequency grid, the amplitudes, the phases (and spread headings) drawn from
the seed by numpy's generator (:mod:`uvwaves.kernel.random`), the
wavenumbers from the dispersion relation, and the per-component weights.
Each operation is numpy's, in numpy's order (its pairwise sums, its
``linspace``, its ``interp``, libm's ``pow`` where numpy calls it), so the
arrays are the Python ones to the last bit where numpy's element functions
are libm's; the tests hold them to that reference.

The parameters come checked (``waves.SeawayParameters``' ranges), as one
array laid out by ``abi.SEAWAY``.
"""

import math

import numpy as np

from .. import jit
from ..waves import CALM, MAX_WAVES, PIERSON_MOSKOWITZ, PM_ALPHA, PM_BETA, REGULAR
from . import compiled, compiled_inline
from .abi import MODEL, SEAWAY, SPREADING_GRID
from .random import seed, uniform

__all__ = ["SPREADING_GRID", "n_components",
           "synthesize", "pairwise_sum", "log_gamma"]

if MAX_WAVES > 128 * 2**9:
    raise ValueError("pairwise_sum's chain is too short for MAX_WAVES components")

_MODEL_KIND, _AMPLITUDE, _FREQUENCY = SEAWAY.wave_model, SEAWAY.wave_amplitude, SEAWAY.wave_frequency
_PHASE, _HEADING, _WIND = SEAWAY.wave_phase, SEAWAY.wave_heading, SEAWAY.wind_speed
_N_WAVES, _OMEGA_MIN, _OMEGA_MAX = SEAWAY.n_waves, SEAWAY.omega_min, SEAWAY.omega_max
_SEED, _HS, _TP, _GAMMA = (SEAWAY.seed, SEAWAY.significant_wave_height, SEAWAY.peak_period,
                           SEAWAY.jonswap_gamma)
_SPREADING, _DEPTH, _G = SEAWAY.spreading_exponent, SEAWAY.water_depth, SEAWAY.g
_CURRENT_SPEED, _CURRENT_DIRECTION = SEAWAY.current_speed, SEAWAY.current_direction
_CURRENT_BOTTOM, _SHEAR_DEPTH = SEAWAY.current_bottom_speed, SEAWAY.current_shear_depth
_CURRENT = MODEL.current
_SLOPE, _K_MAX, _W_MAX, _WATER_DEPTH = MODEL.slope, MODEL.k_max, MODEL.omega_max, MODEL.water_depth
_CREST = MODEL.crest


@compiled
def n_components(wave_model, n_waves):
    """How many wave components a seaway of ``wave_model`` (``waves.CALM`` ...)
    with the parameter ``n_waves`` makes."""
    kind = int(wave_model)
    if kind == CALM:
        return 0
    return 1 if kind == REGULAR else int(n_waves)


@jit.jitable
def _block_sum(values, start, n):
    """numpy's pairwise sum of up to 128 values: 8 partial sums."""
    if n < 8:
        total = 0.0
        for i in range(start, start + n):
            total += values[i]
        return total
    r0, r1, r2, r3 = values[start], values[start + 1], values[start + 2], values[start + 3]
    r4, r5, r6, r7 = values[start + 4], values[start + 5], values[start + 6], values[start + 7]
    i = 8
    while i < n - n % 8:
        j = start + i
        r0 += values[j]
        r1 += values[j + 1]
        r2 += values[j + 2]
        r3 += values[j + 3]
        r4 += values[j + 4]
        r5 += values[j + 5]
        r6 += values[j + 6]
        r7 += values[j + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        total += values[start + i]
        i += 1
    return total


def _pairwise(levels):
    """numpy's pairwise sum of ``values[start:start + n]`` for n up to 128 2^levels:
    halves (the first a multiple of 8) summed apart, down to blocks of 128.
    Written as a chain of functions, not a recursion: numba's cache cannot
    load a recursive function."""
    if levels == 0:
        return _block_sum
    smaller = _pairwise(levels - 1)

    def pairwise(values, start, n):
        if n <= 128:
            return _block_sum(values, start, n)
        half = n // 2
        half -= half % 8
        return smaller(values, start, half) + smaller(values, start + half, n - half)
    return jit.jitable(pairwise)


#: numpy's sum (pairwise) of ``values[start:start + n]``, n up to 65536 (MAX_WAVES is less).
pairwise_sum = _pairwise(9)


@compiled_inline
def _pierson_moskowitz(omega, wind_speed, g):
    """waves.pierson_moskowitz at one frequency, in numpy's order."""
    if wind_speed == 0.0:
        return 0.0
    if math.pow(omega, 5.0) == 0.0:   # what numba's IEEE division gives; Python would raise
        return math.inf
    return (PM_ALPHA * math.pow(g, 2.0) / math.pow(omega, 5.0)
            * math.exp(-PM_BETA * math.pow(g / (wind_speed * omega), 4.0)))


@compiled_inline
def _jonswap(omega, significant_wave_height, peak_period, gamma):
    """waves.jonswap at one frequency, in numpy's order."""
    omega_p = 2.0 * math.pi / peak_period
    if math.pow(omega, 5.0) == 0.0:   # as in _pierson_moskowitz
        return math.inf
    sigma = 0.07 if omega <= omega_p else 0.09
    offset = omega - omega_p
    peak = math.pow(gamma, math.exp(-(offset * offset)
                                    / (2.0 * (sigma * sigma) * math.pow(omega_p, 2.0))))
    return ((1.0 - 0.287 * math.log(gamma)) * 5.0 / 16.0 * math.pow(significant_wave_height, 2.0)
            * math.pow(omega_p, 4.0) / math.pow(omega, 5.0)
            * math.exp(-1.25 * math.pow(omega_p / omega, 4.0)) * peak)


# CPython's math.lgamma is its own, not libm's (which numba's calls): Lanczos'
# approximation with these coefficients (CPython's Modules/mathmodule.c).
_LANCZOS_G = 6.024680040776729583740234375
_LANCZOS_NUMERATOR = (
    23531376880.410759688572007674451636754734846804940,
    42919803642.649098768957899047001988850926355848959,
    35711959237.355668049440185451547166705960488635843,
    17921034426.037209699919755754458931112671403265390,
    6039542586.3520280050642916443072979210699388420708,
    1439720407.3117216736632230727949123939715485786772,
    248874557.86205415651146038641322942321632125127801,
    31426415.585400194380614231628318205362874684987640,
    2876370.6289353724412254090516208496135991145378768,
    186056.26539522349504029498971604569928220784236328,
    8071.6720023658162106380029022722506138218516325024,
    210.82427775157934587250973392071336271166969580291,
    2.5066282746310002701649081771338373386264310793408)
_LANCZOS_DENOMINATOR = (0.0, 39916800.0, 120543840.0, 150917976.0, 105258076.0, 45995730.0,
                        13339535.0, 2637558.0, 357423.0, 32670.0, 1925.0, 66.0, 1.0)


@compiled_inline
def log_gamma(x):
    """``math.lgamma(x)`` as CPython computes it, for x >= 1 (the spreading's
    normalization takes it at s + 1 and 2 s + 1)."""
    if x == math.floor(x) and x <= 2.0:
        return 0.0
    numerator = denominator = 0.0
    if x < 5.0:
        for i in range(12, -1, -1):
            numerator = numerator * x + _LANCZOS_NUMERATOR[i]
            denominator = denominator * x + _LANCZOS_DENOMINATOR[i]
    else:
        for i in range(13):
            numerator = numerator / x + _LANCZOS_NUMERATOR[i]
            denominator = denominator / x + _LANCZOS_DENOMINATOR[i]
    result = math.log(numerator / denominator) - _LANCZOS_G
    return result + (x - 0.5) * (math.log(x + _LANCZOS_G - 0.5) - 1.0)


@compiled
def _spread(uniforms, s, grid, cdf):
    """waves._sample_spreading: ``uniforms`` replaced by headings relative to
    the mean, drawn from the cos-2s density by its tabulated inverse CDF."""
    n_grid = len(grid)
    step = (math.pi - -math.pi) / (n_grid - 1)
    for i in range(n_grid):
        grid[i] = i * step + -math.pi
    grid[n_grid - 1] = math.pi
    scale = math.exp((2.0 * s - 1.0) * math.log(2.0) + 2.0 * log_gamma(s + 1.0)
                     - math.log(math.pi) - log_gamma(2.0 * s + 1.0))
    previous = scale * math.pow(abs(math.cos(0.5 * grid[0])), 2.0 * s)
    cdf[0] = 0.0
    for i in range(1, n_grid):
        density = scale * math.pow(abs(math.cos(0.5 * grid[i])), 2.0 * s)
        cdf[i] = cdf[i - 1] + 0.5 * (density + previous) * (grid[i] - grid[i - 1])
        previous = density
    last = cdf[n_grid - 1]
    for i in range(n_grid):
        cdf[i] = cdf[i] / last
    for i in range(len(uniforms)):
        uniforms[i] = _interpolate(uniforms[i], cdf, grid)


@compiled_inline
def _interpolate(x, xp, fp):
    """numpy.interp at one point (xp increasing, x within [xp[0], xp[-1]])."""
    n = len(xp)
    if x >= xp[n - 1]:
        return fp[n - 1]
    if x <= xp[0] and not x == xp[0]:
        return fp[0]
    low, high = 0, n - 1          # the last j with xp[j] <= x
    while high - low > 1:
        middle = (low + high) // 2
        if xp[middle] <= x:
            low = middle
        else:
            high = middle
    if xp[low] == x:
        return fp[low]
    slope = (fp[low + 1] - fp[low]) / (xp[low + 1] - xp[low])
    value = slope * (x - xp[low]) + fp[low]
    if math.isnan(value):
        value = slope * (x - xp[low + 1]) + fp[low + 1]
        if math.isnan(value) and fp[low] == fp[low + 1]:
            value = fp[low]
    return value


@compiled
def _wavenumbers(omega, k, depth, g, kh0):
    """waves.wavenumber: the dispersion relation solved for every component,
    Newton's iterations in lockstep as numpy takes them; ``kh0`` is scratch
    (one value per component)."""
    n = len(omega)
    for i in range(n):
        k[i] = omega[i] * omega[i] / g
    if math.isinf(depth):
        return
    for i in range(n):
        kh0[i] = k[i] * depth
        k[i] = kh0[i] / math.pow(math.tanh(math.pow(kh0[i], 0.75)), 2.0 / 3.0)
    for _ in range(50):
        converged = True
        for i in range(n):
            kh = k[i]
            tanh = math.tanh(kh)
            residual = kh * tanh - kh0[i]
            step = residual / (tanh + kh * (1.0 - tanh * tanh))
            k[i] = kh - step
            if not abs(step) <= 1e-15 * k[i]:
                converged = False
        if converged:
            break
    for i in range(n):
        k[i] = k[i] / depth


@compiled
def synthesize(parameters, waves, coefficients, packed, work, generator):
    """A plant's wave arrays from its seaway ``parameters`` (``abi.SEAWAY``):
    ``waves`` (seaway.WAVE_ROWS x n) and ``coefficients`` (seaway.WEIGHT_ROWS
    x n) as FastPlant makes them of the Seaway those parameters give, and the
    seaway's fields of ``packed`` (``abi.MODEL``: slope, k_max, omega_max,
    water_depth, current); n is :func:`n_components`. ``work`` is scratch of at least
    n + 2 SPREADING_GRID values, ``generator`` of random.GENERATOR_WORDS
    uint64 words. Returns 0, or 1 + the index of the first component whose
    amplitude is not finite (the spectrum overflows: Seaway refuses
    omega_min then)."""
    n = waves.shape[1]
    kind = int(parameters[_MODEL_KIND])
    g = parameters[_G]
    depth = parameters[_DEPTH]
    if depth == 0.0:
        depth = math.inf
    for row in range(waves.shape[0]):
        for i in range(n):
            waves[row, i] = 0.0
    omega, phase, k, amplitude = waves[2], waves[3], waves[4], waves[6]
    heading = work[:n]
    mean_heading = parameters[_HEADING]
    if kind == REGULAR and n == 1:
        amplitude[0], omega[0] = parameters[_AMPLITUDE], parameters[_FREQUENCY]
        phase[0], heading[0] = parameters[_PHASE], mean_heading
    elif n > 0:
        omega_min, omega_max = parameters[_OMEGA_MIN], parameters[_OMEGA_MAX]
        if n == 1:
            omega[0] = 0.5 * (omega_min + omega_max)
            width = omega_max - omega_min
        else:
            width = (omega_max - omega_min) / (n - 1)
            for i in range(n):
                omega[i] = i * width + omega_min
            omega[n - 1] = omega_max
        for i in range(n):
            if kind == PIERSON_MOSKOWITZ:
                density = _pierson_moskowitz(omega[i], parameters[_WIND], g)
            else:
                density = _jonswap(omega[i], parameters[_HS], parameters[_TP], parameters[_GAMMA])
            amplitude[i] = math.sqrt(2.0 * density * width)
            if not math.isfinite(amplitude[i]):
                return i + 1
        seed(generator, np.uint64(parameters[_SEED]))
        uniform(generator, 0.0, 2.0 * math.pi, phase)
        spreading = parameters[_SPREADING]
        if spreading > 0.0:
            uniform(generator, 0.0, 1.0, heading)
            _spread(heading, spreading, work[n:n + SPREADING_GRID],
                    work[n + SPREADING_GRID:n + 2 * SPREADING_GRID])
            for i in range(n):
                heading[i] = mean_heading + heading[i]
        else:
            for i in range(n):
                heading[i] = mean_heading
    _wavenumbers(omega, k, depth, g, waves[5])   # row 5 (the reflections) is set below
    finite = not math.isinf(depth)
    speed, direction = parameters[_CURRENT_SPEED], parameters[_CURRENT_DIRECTION]
    cosine, sine = math.cos(direction), math.sin(direction)
    ux, uy = speed * cosine, speed * sine
    change = parameters[_CURRENT_BOTTOM] - speed
    packed[_CURRENT], packed[_CURRENT + 1] = ux, uy
    packed[_CURRENT + 2], packed[_CURRENT + 3] = change * cosine, change * sine
    packed[_CURRENT + 4] = parameters[_SHEAR_DEPTH]
    for i in range(n):
        cb, sb = math.cos(heading[i]), math.sin(heading[i])
        waves[0, i], waves[1, i] = k[i] * cb, k[i] * sb
        # Seaway._precompute: the velocity as the intrinsic frequency, its rate
        # at a fixed point as the absolute one (omega + k . U), which row 2 keeps
        absolute = omega[i] + waves[0, i] * ux + waves[1, i] * uy
        a_omega = amplitude[i] * omega[i]
        a_omega2 = a_omega * absolute
        a_omega_k = a_omega * k[i]
        omega[i] = absolute
        norm = 1.0
        if finite:
            waves[5, i] = math.exp(-2.0 * k[i] * depth)
            norm = 1.0 / (1.0 - waves[5, i])
        weights = (a_omega * cb, a_omega * sb, -a_omega, a_omega2 * cb, a_omega2 * sb,
                   -a_omega_k * cb * cb, -a_omega_k * cb * sb, -a_omega_k * sb * sb, a_omega2,
                   -a_omega_k * cb, -a_omega_k * sb)
        for row in range(11):
            coefficients[row, i] = weights[row] * norm if finite else weights[row]
    for i in range(n):
        work[i] = amplitude[i] * k[i]
    packed[_SLOPE] = pairwise_sum(work, 0, n)
    for i in range(n):
        work[i] = amplitude[i]
    packed[_CREST] = pairwise_sum(work, 0, n)
    packed[_WATER_DEPTH] = depth
    packed[_K_MAX], packed[_W_MAX] = 0.0, 0.0
    if n > 0:
        k_max, omega_top = k[0], abs(omega[0])
        for i in range(1, n):
            k_max, omega_top = max(k_max, k[i]), max(omega_top, abs(omega[i]))
        packed[_K_MAX], packed[_W_MAX] = k_max, omega_top
    return 0
