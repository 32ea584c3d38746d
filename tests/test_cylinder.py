"""The paper's Figure 3 check: model force against the exact potential flow."""

import math

import numpy as np
import pytest
from scipy.special import iv

from uvwaves import verification
from uvwaves.cylinder import CylinderInWave

PAPER_CASE = CylinderInWave()  # a = 0.1 m, h = 2 m, A = 0.5 m, omega = 1 rad/s


def test_exact_solution_satisfies_the_body_boundary_condition():
    """The circle-theorem flow has no normal velocity on the cylinder."""
    case = PAPER_CASE
    a, k, omega = case.radius, case.wavenumber, case.frequency
    angle = np.linspace(0, 2 * math.pi, 97)
    offset = a * np.exp(1j * angle)
    slope = case.amplitude * omega * np.exp(1j * (k * (1j * case.depth + offset) - omega * 0.7))
    velocity = np.conj(slope - (a * a / offset**2) * np.conj(slope))  # u + i w
    normal = (velocity * np.conj(np.exp(1j * angle))).real
    assert np.max(np.abs(normal)) < 1e-12 * case.amplitude * omega


def test_paper_case_first_harmonic_and_mean():
    """docs/theory.rst §8.3: 26.26 N/m first harmonic in x and z, mean F_z = -1.092 N/m."""
    case = PAPER_CASE
    harmonics = case.harmonics()
    exact_mean, exact_first = harmonics["exact"]
    model_mean, model_first = harmonics["model"]
    amplitude = 2 * case.rho * math.pi * case.radius**2 * case.amplitude * case.frequency**2 \
        * math.exp(-case.wavenumber * case.depth)
    assert amplitude == pytest.approx(26.26, abs=5e-3)
    np.testing.assert_allclose(np.abs(exact_first), amplitude, rtol=1e-9)
    # model against exact, complex first harmonic (amplitude and phase), 1e-6 relative
    assert np.max(np.abs(model_first - exact_first)) < 1e-6 * amplitude
    assert exact_mean[1] == pytest.approx(-1.092, abs=5e-4)
    assert exact_mean[1] == pytest.approx(case.exact_mean_vertical_force(), rel=1e-9)
    assert model_mean[1] == pytest.approx(-1.092, abs=5e-4)
    assert abs(exact_mean[0]) < 1e-9 and abs(model_mean[0]) < 1e-9
    assert model_mean[1] / exact_mean[1] == pytest.approx(1 - 5.2e-5, abs=2e-6)


def test_time_series_agree_pointwise():
    """|F(t)| of the two agrees to 5.7e-5 N/m (docs/theory.rst §8.3): the mean-force gap."""
    times, exact, model = PAPER_CASE.time_series(n_periods=2, n_samples=101)
    gap = np.max(np.abs(np.linalg.norm(exact, axis=1) - np.linalg.norm(model, axis=1)))
    assert gap == pytest.approx(5.7e-5, rel=0.05)
    assert np.ptp(exact[:, 0]) > 50.0   # a real oscillation, twice 26 N/m


@pytest.mark.parametrize("ka", [0.001, 0.01, 0.03, 0.1, 0.3, 0.5, 1.0])
def test_sweep_over_ka(ka):
    """First harmonic equal for every ka; mean force ratio follows ka / I1(2 ka)."""
    radius = ka * 9.81
    case = CylinderInWave(radius=radius, depth=max(2.0, 3 * radius), amplitude=0.5 * radius)
    agreement = verification.cylinder_agreement(case)
    assert agreement["ka"] == pytest.approx(ka, rel=1e-12)
    assert agreement["first_harmonic_rel"] < 1e-6
    assert agreement["mean_ratio_theory"] == pytest.approx(ka / iv(1, 2 * ka), rel=1e-14)
    assert agreement["mean_ratio"] == pytest.approx(agreement["mean_ratio_theory"], rel=1e-6)


def test_published_mean_force_ratios():
    """The docs/theory.rst §8.4 table."""
    table = {0.001: 0.9999995, 0.01: 0.99995, 0.03: 0.9996, 0.1: 0.9950, 0.3: 0.9563,
             0.5: 0.8847, 1.0: 0.6287}
    for ka, ratio in table.items():
        radius = ka * 9.81
        assert CylinderInWave(radius=radius, depth=3 * radius).mean_force_ratio() == \
            pytest.approx(ratio, abs=1.5e-4)


def test_bad_geometry():
    with pytest.raises(ValueError, match="'depth'"):
        CylinderInWave(radius=1.0, depth=0.5)
    with pytest.raises(ValueError, match="'radius'"):
        CylinderInWave(radius=-1.0)
