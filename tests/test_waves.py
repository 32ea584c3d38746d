"""Wave kinematics and spectra against analytic properties and closed forms."""

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from uvwaves.waves import (GRAVITY, PM_ALPHA, PM_BETA, Seaway, jonswap,
                           pierson_moskowitz, pierson_moskowitz_peak_frequency,
                           pierson_moskowitz_significant_wave_height,
                           spreading_density, wavenumber)

G = GRAVITY

SEAWAYS = {
    "regular": Seaway.regular(0.7396, 0.8603, phase=0.3, heading=0.4),
    "pm_directional": Seaway.pierson_moskowitz(10.0, n_waves=15, seed=3,
                                               heading=0.2, spreading_exponent=4.0),
    "jonswap_finite_depth": Seaway.jonswap(2.0, 8.0, gamma=3.3, n_waves=12, seed=5,
                                           spreading_exponent=2.0, water_depth=25.0),
}
POINTS = [np.array((3.0, -2.0, 4.0)), np.array((-20.0, 7.0, 10.0)), np.array((0.5, 0.5, 0.2))]


def numerical_jacobian(function, point, step=1e-5):
    columns = []
    for j in range(3):
        offset = np.zeros(3)
        offset[j] = step
        columns.append((function(point + offset) - function(point - offset)) / (2 * step))
    return np.array(columns).T


@pytest.mark.parametrize("name", SEAWAYS)
@pytest.mark.parametrize("point", POINTS, ids=["p0", "p1", "p2"])
def test_gradient_matches_finite_differences_and_is_potential_flow(name, point):
    seaway, t = SEAWAYS[name], 1.7
    fd = numerical_jacobian(lambda X: seaway.velocity(X, t), point)
    analytic = seaway.velocity_gradient(point, t)
    scale = np.max(np.abs(analytic))
    # central differences with step 1e-5 m: truncation ~ k^2 h^2 |G|, round-off ~1e-11/h
    np.testing.assert_allclose(analytic, fd, atol=1e-8 * scale + 1e-12)
    # divergence-free and irrotational, from the finite-difference Jacobian itself
    assert abs(np.trace(fd)) < 1e-8 * scale + 1e-12
    np.testing.assert_allclose(fd, fd.T, atol=1e-8 * scale + 1e-12)
    # velocity is the gradient of the potential
    grad_phi = numerical_jacobian(lambda X: np.array([seaway.potential(X, t)] * 3), point)[0]
    np.testing.assert_allclose(grad_phi, seaway.velocity(point, t), rtol=1e-7, atol=1e-10)


@pytest.mark.parametrize("name", SEAWAYS)
def test_local_acceleration_matches_time_derivative(name):
    seaway, point, t, dt = SEAWAYS[name], POINTS[0], 4.2, 1e-5
    fd = (seaway.velocity(point, t + dt) - seaway.velocity(point, t - dt)) / (2 * dt)
    np.testing.assert_allclose(seaway.acceleration(point, t), fd, rtol=1e-7, atol=1e-10)


@pytest.mark.parametrize("name", SEAWAYS)
def test_linear_free_surface_conditions(name):
    """Kinematic d(eta)/dt = -V_z and dynamic eta = -phi_t / g at z = 0 (z down)."""
    seaway, dt = SEAWAYS[name], 1e-5
    for x, y, t in ((0.0, 0.0, 0.0), (12.0, -3.0, 5.5), (-40.0, 9.0, 31.0)):
        surface = np.array((x, y, 0.0))
        eta_rate = (seaway.elevation(x, y, t + dt) - seaway.elevation(x, y, t - dt)) / (2 * dt)
        assert eta_rate == pytest.approx(-seaway.velocity(surface, t)[2], abs=1e-8)
        phi_rate = (seaway.potential(surface, t + dt) - seaway.potential(surface, t - dt)) / (2 * dt)
        assert seaway.elevation(x, y, t) == pytest.approx(-phi_rate / G, abs=1e-8)


def test_finite_depth_bottom_condition_and_dispersion():
    seaway = SEAWAYS["jonswap_finite_depth"]
    h = seaway.water_depth
    k, omega = seaway.wavenumber, seaway.frequency
    np.testing.assert_allclose(omega**2, G * k * np.tanh(k * h), rtol=1e-14)
    for x, y, t in ((0.0, 0.0, 0.0), (7.0, 3.0, 2.0)):
        bottom_velocity = seaway.velocity(np.array((x, y, h)), t)
        assert abs(bottom_velocity[2]) < 1e-14
        assert np.max(np.abs(bottom_velocity[:2])) > 1e-3  # the bottom still sees flow


def test_finite_depth_tends_to_deep_water():
    deep = Seaway.regular(1.0, 1.2, heading=0.3)
    finite = Seaway(deep.amplitude, deep.frequency, deep.phase, deep.heading, water_depth=500.0)
    point = np.array((2.0, 1.0, 5.0))
    for a, b in zip(deep.kinematics(point, 1.0), finite.kinematics(point, 1.0)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15)


def test_plane_wave_matches_paper_eq5():
    amplitude, omega, eps = 0.7, 0.9, 0.25
    seaway = Seaway.regular(amplitude, omega, eps)
    k = omega**2 / G
    x, z, t = 13.0, 9.0, 2.5
    arg = k * x - omega * t + eps
    expected = amplitude * omega * math.exp(-k * z) * np.array((math.cos(arg), 0.0, -math.sin(arg)))
    np.testing.assert_allclose(seaway.velocity(np.array((x, 4.0, z)), t), expected, rtol=1e-14)
    assert seaway.elevation(x, 4.0, t) == pytest.approx(amplitude * math.cos(arg), rel=1e-14)


def test_paper_single_wave_magnitudes():
    """docs/theory.rst §3.1: |V_f| = 0.2992 m/s, |dV/dt| = 0.2574 m/s^2 at 10 m."""
    seaway = Seaway.regular(0.7396, 0.8603)
    point = np.array((0.0, 0.0, 10.0))
    assert np.linalg.norm(seaway.velocity(point, 0.3)) == pytest.approx(0.2992, rel=5e-4)
    assert np.linalg.norm(seaway.acceleration(point, 0.3)) == pytest.approx(0.2574, rel=5e-4)


def test_elevation_broadcasts_over_grids():
    seaway = SEAWAYS["pm_directional"]
    x, y = np.meshgrid(np.linspace(0, 50, 7), np.linspace(0, 20, 5))
    grid = seaway.elevation(x, y, 3.0)
    assert grid.shape == (5, 7)
    assert grid[2, 3] == pytest.approx(seaway.elevation(x[2, 3], y[2, 3], 3.0), abs=1e-15)


def test_many_components_are_vectorised():
    seaway = Seaway.pierson_moskowitz(12.0, n_waves=1000, omega_min=0.3, omega_max=3.0, seed=1)
    velocity, gradient, acceleration = seaway.kinematics(np.array((1.0, 2.0, 10.0)), 5.0)
    assert velocity.shape == (3,) and gradient.shape == (3, 3) and acceleration.shape == (3,)
    assert abs(np.trace(gradient)) < 1e-14


def test_calm_water_has_no_flow():
    seaway = Seaway.calm()
    velocity, gradient, acceleration = seaway.kinematics(np.array((1.0, 2.0, 3.0)), 1.0)
    assert not velocity.any() and not gradient.any() and not acceleration.any()
    assert seaway.significant_wave_height == 0.0


# --------------------------------------------------------------------------
# spectra

@pytest.mark.parametrize("wind_speed", [5.0, 10.0, 15.0, 20.0])
def test_pierson_moskowitz_moments_against_closed_forms(wind_speed):
    m0, _ = integrate.quad(lambda w: pierson_moskowitz(w, wind_speed), 0.01, np.inf,
                           limit=400, epsabs=0, epsrel=1e-12)
    m0_closed = PM_ALPHA * wind_speed**4 / (4 * PM_BETA * G**2)
    assert m0 == pytest.approx(m0_closed, rel=1e-8)
    assert 4 * math.sqrt(m0) == pytest.approx(
        pierson_moskowitz_significant_wave_height(wind_speed), rel=1e-8)
    peak = optimize.minimize_scalar(lambda w: -pierson_moskowitz(w, wind_speed),
                                    bounds=(0.1, 5.0), method="bounded",
                                    options={"xatol": 1e-10})
    assert peak.x == pytest.approx(pierson_moskowitz_peak_frequency(wind_speed), rel=1e-6)


@pytest.mark.parametrize("wind_speed,m0,hs,omega_p", [
    (5.0, 0.01777, 0.5332, 1.721), (10.0, 0.2843, 2.133, 0.8605),
    (15.0, 1.440, 4.799, 0.5737), (20.0, 4.550, 8.532, 0.4302)])
def test_pierson_moskowitz_published_table(wind_speed, m0, hs, omega_p):
    """docs/theory.rst §3 table (4 significant figures) and Stewart's 0.21 U^2/g."""
    assert PM_ALPHA * wind_speed**4 / (4 * PM_BETA * G**2) == pytest.approx(m0, rel=5e-4)
    assert pierson_moskowitz_significant_wave_height(wind_speed) == pytest.approx(hs, rel=5e-4)
    assert pierson_moskowitz_peak_frequency(wind_speed) == pytest.approx(omega_p, rel=1e-3)
    assert pierson_moskowitz_significant_wave_height(wind_speed) == pytest.approx(
        0.21 * wind_speed**2 / G, rel=0.01)


@pytest.mark.parametrize("wind_speed", [5.0, 10.0, 20.0])
def test_jonswap_with_gamma_one_is_pierson_moskowitz(wind_speed):
    omega = np.linspace(0.2, 4.0, 300)
    hs = pierson_moskowitz_significant_wave_height(wind_speed)
    tp = 2 * math.pi / pierson_moskowitz_peak_frequency(wind_speed)
    np.testing.assert_allclose(jonswap(omega, hs, tp, gamma=1.0),
                               pierson_moskowitz(omega, wind_speed), rtol=1e-12, atol=1e-300)


def test_jonswap_peak_enhancement_keeps_the_variance():
    """The DNV normalisation 1 - 0.287 ln(gamma) keeps m0 within 1 % of Hs^2/16 for gamma = 3.3."""
    m0, _ = integrate.quad(lambda w: jonswap(w, 3.0, 9.0, 3.3), 0.05, 30.0, limit=400, points=[2 * math.pi / 9.0])
    assert m0 == pytest.approx(3.0**2 / 16, rel=0.01)
    # at the peak the enhancement is exactly gamma times the normalisation
    peak = 2 * math.pi / 9.0
    assert jonswap(peak, 3.0, 9.0, 3.3) / jonswap(peak, 3.0, 9.0, 1.0) == pytest.approx(
        3.3 * (1 - 0.287 * math.log(3.3)), rel=1e-13)


def test_paper_discretisation():
    """docs/theory.rst §3.1: 15 components on [0.6, 2] at 10 m/s give Hs = 2.092 m."""
    seaway = Seaway.pierson_moskowitz(10.0)
    np.testing.assert_allclose(seaway.frequency, np.linspace(0.6, 2.0, 15))
    expected = [0.1006, 0.2311, 0.2988, 0.3048, 0.2803, 0.2462, 0.2122, 0.1817, 0.1557,
                0.1339, 0.1157, 0.1006, 0.08792, 0.07729, 0.06832]
    np.testing.assert_allclose(seaway.amplitude, expected, rtol=6e-4)
    assert seaway.significant_wave_height == pytest.approx(2.092, abs=5e-4)
    assert np.sum(seaway.amplitude**2) / 2 == pytest.approx(0.2735, rel=5e-4)
    # 171.2 m to 15.41 m wavelengths
    wavelengths = 2 * math.pi / seaway.wavenumber
    assert wavelengths[0] == pytest.approx(171.2, rel=1e-3)
    assert wavelengths[-1] == pytest.approx(15.41, rel=1e-3)


def test_seed_reproducibility():
    a = Seaway.pierson_moskowitz(10.0, seed=7, spreading_exponent=3.0)
    b = Seaway.pierson_moskowitz(10.0, seed=7, spreading_exponent=3.0)
    c = Seaway.pierson_moskowitz(10.0, seed=8, spreading_exponent=3.0)
    assert np.array_equal(a.phase, b.phase) and np.array_equal(a.heading, b.heading)
    assert not np.array_equal(a.phase, c.phase)
    assert np.all((a.phase >= 0) & (a.phase < 2 * math.pi))
    # spreading draws after the phases, so it does not change them
    unidirectional = Seaway.pierson_moskowitz(10.0, seed=7)
    assert np.array_equal(unidirectional.phase, a.phase)
    assert np.all(unidirectional.heading == 0.0)


@pytest.mark.parametrize("s", [1.0, 4.0, 15.0])
def test_directional_spreading_distribution(s):
    """Sampled headings: the cos-2s first circular moment is s/(s+1); D integrates to 1."""
    total, _ = integrate.quad(lambda a: spreading_density(a, s), -math.pi, math.pi)
    assert total == pytest.approx(1.0, rel=1e-10)
    n = 20000
    seaway = Seaway.pierson_moskowitz(10.0, n_waves=n, seed=11, heading=0.5, spreading_exponent=s)
    relative = seaway.heading - 0.5
    assert np.mean(np.cos(relative)) == pytest.approx(s / (s + 1), abs=4 / math.sqrt(n))
    assert abs(np.mean(np.sin(relative))) < 4 / math.sqrt(n)
    assert np.all(np.abs(relative) <= math.pi)


def test_spreading_keeps_significant_wave_height():
    narrow = Seaway.pierson_moskowitz(10.0, seed=2)
    spread = Seaway.pierson_moskowitz(10.0, seed=2, spreading_exponent=2.0)
    assert spread.significant_wave_height == narrow.significant_wave_height


def test_wavenumber_limits():
    omega = np.array([0.3, 1.0, 3.0])
    np.testing.assert_allclose(wavenumber(omega), omega**2 / G, rtol=1e-15)
    shallow = wavenumber(np.array([0.05]), water_depth=2.0)
    assert shallow[0] == pytest.approx(0.05 / math.sqrt(G * 2.0), rel=1e-3)


# --------------------------------------------------------------------------
# bad input

@pytest.mark.parametrize("call,name", [
    (lambda: Seaway.pierson_moskowitz(10.0, n_waves=0), "n_waves"),
    (lambda: Seaway.pierson_moskowitz(10.0, n_waves=2.5), "n_waves"),
    (lambda: Seaway.pierson_moskowitz(10.0, omega_min=2.0, omega_max=2.0), "omega_min"),
    (lambda: Seaway.pierson_moskowitz(10.0, omega_min=3.0, omega_max=2.0), "omega_min"),
    (lambda: Seaway.pierson_moskowitz(10.0, omega_min=-1.0), "omega_min"),
    (lambda: Seaway.pierson_moskowitz(-1.0), "wind_speed"),
    (lambda: Seaway.pierson_moskowitz(float("nan")), "wind_speed"),
    (lambda: Seaway.pierson_moskowitz(10.0, seed=-1), "seed"),
    (lambda: Seaway.pierson_moskowitz(10.0, spreading_exponent=-2.0), "spreading_exponent"),
    (lambda: Seaway.pierson_moskowitz(10.0, water_depth=-5.0), "water_depth"),
    (lambda: Seaway.regular(-0.5, 1.0), "wave_amplitude"),
    (lambda: Seaway.regular(0.5, 0.0), "wave_frequency"),
    (lambda: Seaway.jonswap(2.0, 0.0), "peak_period"),
    (lambda: Seaway.jonswap(2.0, 8.0, gamma=0.5), "jonswap_gamma"),
    (lambda: Seaway([1.0], [1.0, 2.0], [0.0], [0.0]), "frequency"),
])
def test_bad_parameters_name_the_parameter(call, name):
    with pytest.raises(ValueError, match=f"'{name}'") as error:
        call()
    assert "allowed" in str(error.value) or "must" in str(error.value)
