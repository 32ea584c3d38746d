"""The added mass and wave damping near the surface (uvwaves.radiation,
docs/theory.rst §17): the shipped table against capytaine, the rule that
carries it to other hulls, its interpolation, and the floating vehicle's
motion with it."""

import dataclasses
import math

import numpy as np
import pytest

from uvwaves import Seaway, VehicleModel, VehicleParameters, ellipsoid_surface_table
from uvwaves.dynamics import initial_state
from uvwaves.ellipsoid import added_mass as lamb_added_mass
from uvwaves.ellipsoid import surface_radiation
from uvwaves.hull import EllipsoidHull
from uvwaves.radiation import SurfaceRadiation, scaled_table

SEMI_AXES = ellipsoid_surface_table.SEMI_AXES


def bem_study():
    pytest.importorskip("capytaine", reason="the BEM checks need capytaine (pip install -e '.[bem]')")
    from uvwaves_orchestrator.studies import bem
    return bem


def dimensionless(bem, hull, depth, omegas, mesh, rho=1025.0, g=9.81):
    """capytaine's added-mass change and damping of ``hull`` at CB ``depth``,
    dimensionless as the shipped table (radiation.scaled_table)."""
    unbounded = bem.added_mass(bem.hull_body(hull, mesh), rho)
    added, damping = bem.radiation(bem.hull_body(hull, mesh, depth=depth).immersed_part(),
                                   omegas, rho, g)
    deep = np.diag(lamb_added_mass(*hull.semi_axes, rho))
    scale = np.sqrt(np.outer(deep, deep))
    return (added - unbounded) / scale, damping / (scale * math.sqrt(g / hull.semi_axes[2]))


def test_the_shipped_table_is_capytaines():
    """The table's row at the floating depth (0.88 half heights), recomputed on
    its two meshes, extrapolated and made dimensionless as ``uvwaves vehicle
    surface`` does (the roll's negative added mass there cut to 0): every
    entry within 1e-6 of the largest of its matrix."""
    bem = bem_study()
    k = ellipsoid_surface_table.DEPTHS.index(0.88)
    vehicle = VehicleParameters().vehicle()
    depth = 0.88 * SEMI_AXES[2]
    computed = []
    for mesh in ellipsoid_surface_table.MESHES:
        unbounded = bem.added_mass(bem.hull_body(vehicle.hull, mesh), vehicle.rho)
        added, damping = bem.radiation(
            bem.hull_body(vehicle.hull, mesh, depth=depth).immersed_part(),
            ellipsoid_surface_table.FREQUENCIES, vehicle.rho, vehicle.g)
        computed.append((added - unbounded, damping))
    ratio = ellipsoid_surface_table.MESHES[1][0] / ellipsoid_surface_table.MESHES[0][0]
    (coarse_a, coarse_b), (fine_a, fine_b) = computed
    row = {"submergences": [0.88], "half_height": SEMI_AXES[2],
           "added_mass_change": [fine_a + (fine_a - coarse_a) / (ratio ** 2 - 1.0)],
           "damping": [fine_b + (fine_b - coarse_b) / (ratio ** 2 - 1.0)]}
    expected = bem.dimensionless_table(row, vehicle, report=lambda line: None)
    for name, shipped in (("added_mass_change", ellipsoid_surface_table.ADDED_MASS),
                          ("damping", ellipsoid_surface_table.DAMPING)):
        got = np.array(shipped[36 * k:36 * k + 36])
        assert np.max(np.abs(got - expected[name])) <= 1e-6 * np.max(np.abs(got)), name


def test_the_table_is_dimensionless_under_froude_scaling():
    """The rule that carries the table to other dimensions is exact for a hull
    scaled alike in all directions with the frequencies as sqrt(g / c):
    capytaine's coefficients of the hull twice as large, twice as deep, at
    1/sqrt(2) the frequencies, made dimensionless, are the hull's (1e-6 of
    the largest; one coarse mesh)."""
    bem = bem_study()
    omegas = ellipsoid_surface_table.FREQUENCIES
    small = dimensionless(bem, EllipsoidHull(*SEMI_AXES), 0.2, omegas, (20, 8))
    large = dimensionless(bem, EllipsoidHull(*(2.0 * np.array(SEMI_AXES))), 0.4,
                          tuple(omega / math.sqrt(2.0) for omega in omegas), (20, 8))
    for one, other in zip(small, large):
        assert np.max(np.abs(one - other)) <= 1e-6 * np.max(np.abs(one))


def test_the_table_goes_to_the_deep_model_continuously():
    """Interpolated between its depths, the table's matrices move by at most
    their largest slope times a depth change of 1e-9 m across every depth of
    the table; from the last one on the model is the deep one, the matrices
    there the deep ones to the bit."""
    model = VehicleModel.from_parameters(VehicleParameters(reserve_buoyancy=0.01))
    table = model.surface_radiation
    calm = Seaway.calm()
    slopes = [np.max(np.abs(np.diff(values, axis=0)), axis=(1, 2)) / np.diff(table.depths)
              for values in (model.surface_fluid, model.surface_mass, model.surface_damping)]
    epsilon = 1e-9
    for depth in table.depths[:-1]:
        above, below = (model.near_surface(initial_state((0.0, 0.0, depth + offset)), calm, 0.0)
                        for offset in (-epsilon, epsilon))
        for i, slope in enumerate(slopes):
            change = np.max(np.abs(below[i] - above[i]))
            assert change <= 2 * epsilon * np.max(slope) + 1e-15 * np.max(np.abs(above[i]))
    np.testing.assert_array_equal(model.surface_fluid[-1], model.fluid_mass)
    np.testing.assert_array_equal(model.surface_mass[-1], model.mass_matrix)
    assert not np.any(model.surface_damping[-1])
    assert model.near_surface(initial_state((0.0, 0.0, table.deepest)), calm, 0.0) is None
    assert model.near_surface(initial_state((0.0, 0.0, table.deepest - 1e-9)), calm, 0.0)


def test_a_new_density_scales_the_table():
    parameters = VehicleParameters(rho=1000.0)
    table, paper = parameters.vehicle().surface_radiation, VehicleParameters().vehicle().surface_radiation
    np.testing.assert_allclose(table.added_mass, paper.added_mass * (1000.0 / 1025.0), rtol=1e-14)
    np.testing.assert_allclose(table.damping, paper.damping * (1000.0 / 1025.0), rtol=1e-14)
    np.testing.assert_array_equal(table.depths, paper.depths)


def test_bad_tables_are_refused_by_name():
    depths = (0.0, 0.1, 0.5)
    zeros = np.zeros((3, 6, 6))
    with pytest.raises(ValueError, match="'surface_radiation.depths'.*increasing"):
        SurfaceRadiation((0.0, 0.5, 0.1), zeros, zeros)
    with pytest.raises(ValueError, match="'surface_radiation.damping'.*3 finite 6 x 6"):
        SurfaceRadiation(depths, zeros, np.zeros((2, 6, 6)))
    ones = np.ones((3, 6, 6))
    with pytest.raises(ValueError, match="'surface_radiation.added_mass'.*zero at the last"):
        SurfaceRadiation(depths, ones, zeros)
    assert dataclasses.replace(scaled_table(depths, zeros.ravel(), zeros.ravel(), 0.15,
                                            np.ones(6), 9.81)).deepest == pytest.approx(0.075)
    assert surface_radiation(1.0, 0.135, 0.15, 1025.0, 9.81).deepest == pytest.approx(
        ellipsoid_surface_table.DEPTHS[-1] * 0.15)
