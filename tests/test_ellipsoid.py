"""Ellipsoid mass properties against Lamb's closed forms and docs/theory.rst §4-5."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import integrate, special

from uvwaves.dynamics import VehicleModel
from uvwaves.ellipsoid import (added_mass, carlson_rd, lamb_coefficients, rigid_body_mass,
                               uniform_inertia, volume)
from uvwaves.vehicle import VehicleParameters

RHO = 1025.0
A, B, C = 1.0, 0.135, 0.150


def test_volume_of_paper_vehicle():
    assert volume(A, B, C) == pytest.approx(0.08482, rel=5e-5)
    assert VehicleParameters().volume == pytest.approx(0.08482, rel=5e-5)


def test_carlson_rd_published_values():
    # Carlson (1995), Numer. Algorithms 10, sect. 3: test values of R_D
    assert carlson_rd(0.0, 2.0, 1.0) == pytest.approx(1.7972103521034, rel=1e-13)
    assert carlson_rd(2.0, 3.0, 4.0) == pytest.approx(0.16510527294261, rel=1e-13)
    # R_D(x, x, x) = x^(-3/2)
    assert carlson_rd(4.0, 4.0, 4.0) == pytest.approx(0.125, rel=1e-15)


@pytest.mark.parametrize("arguments, named", [((-1.0, 1.0, 1.0), "'x' = -1.0"),
                                              ((1.0, 1.0, 0.0), "'z' = 0.0"),
                                              ((1.0, math.nan, 1.0), "'y' = nan"),
                                              ((0.0, 0.0, 1.0), "'x' = 0.0")])
def test_carlson_rd_refuses_arguments_outside_its_domain(arguments, named):
    with pytest.raises(ValueError, match=named):
        carlson_rd(*arguments)


_positive = st.floats(1e-6, 1e4)


@settings(max_examples=400, deadline=None)
@given(_positive, _positive, _positive, st.booleans())
def test_carlson_rd_equals_scipy(x, y, z, zero_x):
    x = 0.0 if zero_x else x
    assert carlson_rd(x, y, z) == pytest.approx(float(special.elliprd(x, y, z)), rel=2e-15)


@pytest.mark.parametrize("axes", [(A, B, C), (2.0, 1.0, 0.5), (0.3, 0.7, 0.9)])
def test_lamb_integrals_match_direct_quadrature(axes):
    a, b, c = axes

    def lamb(first):
        def integrand(lam):
            delta = math.sqrt((a * a + lam) * (b * b + lam) * (c * c + lam))
            return 1.0 / ((first**2 + lam) * delta)
        return a * b * c * integrate.quad(integrand, 0, np.inf, epsabs=0, epsrel=1e-13, limit=200)[0]

    expected = (lamb(a), lamb(b), lamb(c))
    np.testing.assert_allclose(lamb_coefficients(a, b, c), expected, rtol=1e-10)
    assert sum(lamb_coefficients(a, b, c)) == pytest.approx(2.0, rel=1e-13)


def test_sphere_limit():
    radius = 0.4
    displaced = RHO * 4 / 3 * math.pi * radius**3
    matrix = added_mass(radius, radius, radius, RHO)
    np.testing.assert_allclose(np.diag(matrix)[:3], displaced / 2, rtol=1e-13)
    np.testing.assert_array_equal(np.diag(matrix)[3:], 0.0)
    # approaching the sphere the rotational terms vanish continuously, as the
    # square of the eccentricity: shrinking it tenfold divides them by ~100
    def rotational(eps):
        return np.diag(added_mass(radius, radius * (1 + eps), radius * (1 - eps), RHO))[3:]
    ratio = rotational(1e-2) / rotational(1e-3)
    np.testing.assert_allclose(ratio, 100.0, rtol=0.05)
    assert np.max(rotational(1e-3)) < 1e-5 * displaced * radius**2


@pytest.mark.parametrize("ratio", [1.5, 2.0, 5.0, 9.97])
def test_prolate_spheroid_closed_form(ratio):
    a, b = 1.0, 1.0 / ratio
    e = math.sqrt(1 - b * b / (a * a))
    log = math.log((1 + e) / (1 - e))
    alpha0 = 2 * (1 - e * e) / e**3 * (0.5 * log - e)
    beta0 = 1 / e**2 - (1 - e * e) / (2 * e**3) * log
    k1, k2 = alpha0 / (2 - alpha0), beta0 / (2 - beta0)
    k_rot = e**4 * (beta0 - alpha0) / ((2 - e * e) * (2 * e * e - (2 - e * e) * (beta0 - alpha0)))
    displaced = RHO * 4 / 3 * math.pi * a * b * b
    diagonal = np.diag(added_mass(a, b, b, RHO))
    np.testing.assert_allclose(diagonal[:3], displaced * np.array((k1, k2, k2)), rtol=1e-11)
    assert diagonal[3] == 0.0
    fluid_inertia = displaced / 5 * (a * a + b * b)
    np.testing.assert_allclose(diagonal[4:], k_rot * fluid_inertia, rtol=1e-9)


@pytest.mark.parametrize("ratio,computed,table", [
    (2.0, (0.2100, 0.7042, 0.2394), (0.209, 0.702, 0.240)),
    (9.97, (0.0208, 0.9601, 0.8830), (0.021, 0.960, 0.883))])
def test_prolate_spheroid_against_lambs_1918_table(ratio, computed, table):
    """docs/theory.rst §4.3: k1, k2, k' to four figures, and Lamb's printed table to its three."""
    a, b = 1.0, 1.0 / ratio
    displaced = RHO * 4 / 3 * math.pi * a * b * b
    diagonal = np.diag(added_mass(a, b, b, RHO))
    coefficients = (diagonal[0] / displaced, diagonal[1] / displaced,
                    diagonal[5] / (displaced / 5 * (a * a + b * b)))
    np.testing.assert_allclose(coefficients, computed, rtol=2.5e-3)
    np.testing.assert_allclose(coefficients, table, atol=2.5e-3)


@pytest.mark.parametrize("rho,expected", [
    (1025.0, (3.096, 90.09, 73.10, 0.007702, 12.86, 15.95)),
    (1045.7, (3.159, 91.91, 74.57, 0.007858, 13.12, 16.27))])
def test_paper_vehicle_added_mass(rho, expected):
    """docs/theory.rst §4.2, four significant figures."""
    matrix = added_mass(A, B, C, rho)
    np.testing.assert_allclose(np.diag(matrix), expected, rtol=6e-4)
    assert np.count_nonzero(matrix - np.diag(np.diag(matrix))) == 0
    np.testing.assert_allclose(lamb_coefficients(A, B, C), (0.06878, 1.018, 0.9135), rtol=5e-4)


def test_paper_vehicle_rigid_body_mass():
    """docs/theory.rst §5: J_cm, J_CB and the CM coupling terms of M_b."""
    params = VehicleParameters()
    np.testing.assert_allclose(np.diag(uniform_inertia(88.7, A, B, C)), (0.7225, 18.14, 18.06), rtol=5e-4)
    model = VehicleModel.from_parameters(params)
    mb = model.rigid_body_mass
    np.testing.assert_allclose(np.diag(mb)[3:], (0.8644, 18.28, 18.06), rtol=5e-4)
    assert mb[0, 4] == pytest.approx(3.548) and mb[4, 0] == pytest.approx(3.548)
    assert mb[1, 3] == pytest.approx(-3.548) and mb[3, 1] == pytest.approx(-3.548)
    np.testing.assert_allclose(mb, mb.T)
    assert np.all(np.linalg.eigvalsh(mb) > 0)
    # the alternative choice: uniform values about the CB
    mb_cb = VehicleModel.from_parameters(params.replace(inertia_reference="cb")).rigid_body_mass
    np.testing.assert_allclose(np.diag(mb_cb)[3:], (0.7225, 18.14, 18.06), rtol=5e-4)


def test_rigid_body_mass_gives_momentum_about_the_cb():
    mass, r_cm = 3.0, np.array((0.1, -0.2, 0.3))
    inertia = np.diag((1.0, 2.0, 3.0))
    matrix = rigid_body_mass(mass, inertia, r_cm)
    v, w = np.array((0.4, 0.1, -0.3)), np.array((0.2, -0.5, 0.7))
    momentum = matrix @ np.concatenate((v, w))
    np.testing.assert_allclose(momentum[:3], mass * (v + np.cross(w, r_cm)))


@pytest.mark.parametrize("args,name", [((-1.0, B, C, RHO), "a"), ((A, 0.0, C, RHO), "b"),
                                        ((A, B, float("nan"), RHO), "c"), ((A, B, C, -3.0), "rho")])
def test_bad_parameters(args, name):
    with pytest.raises(ValueError, match=f"'{name}'"):
        added_mass(*args)
