"""The paper's ellipsoid vehicle packed in the kernel (uvwaves.kernel.vehicle):
the packed constants Python makes of the same parameters, to the last bit
(the inverse too: both take uvwaves.matrices.invert), for the point model and
the strip model."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import uvwaves
from uvwaves import fastpath, matrices
from uvwaves.kernel import abi, vehicle


def packed_by_kernel(parameters, n_sections=0):
    values = np.zeros(abi.VEHICLE.size)
    for name, _, _ in abi.VEHICLE.fields:
        values[getattr(abi.VEHICLE, name)] = getattr(parameters, name)
    packed = np.zeros(abi.MODEL.size)
    assert vehicle.pack_ellipsoid(values, packed, np.zeros(abi.VEHICLE_WORK), n_sections)
    return packed


def assert_as_python(parameters, n_sections=0):
    packed = packed_by_kernel(parameters, n_sections)
    forcing = "strip" if n_sections else "point"
    reference = fastpath.pack_model(uvwaves.VehicleModel.from_parameters(parameters, forcing,
                                                                         n_sections or 16))
    np.testing.assert_array_equal(packed, reference)


def test_the_paper_vehicle_is_pythons():
    assert_as_python(uvwaves.VehicleParameters())


@pytest.mark.parametrize("n_sections", [1, 2, 7, 16, abi.MAX_SECTIONS])
def test_the_strip_model_is_pythons(n_sections):
    assert_as_python(uvwaves.VehicleParameters(), n_sections)
    assert_as_python(uvwaves.VehicleParameters(length=3.1, beam=0.4, draft=0.35), n_sections)


@settings(max_examples=40, deadline=None)
@given(mass=st.floats(5.0, 500.0), length=st.floats(0.5, 6.0), beam=st.floats(0.1, 1.0),
       draft=st.floats(0.1, 1.0), share=st.floats(-0.9, 0.9), rho=st.floats(990.0, 1030.0),
       g=st.floats(9.7, 9.9), r_sp=st.floats(0.2, 2.0), damping=st.floats(0.0, 50.0),
       n_sections=st.integers(0, abi.MAX_SECTIONS))
def test_any_ellipsoid_is_pythons(mass, length, beam, draft, share, rho, g, r_sp, damping,
                                  n_sections):
    assume(length > beam and length > draft)
    assert_as_python(uvwaves.VehicleParameters(
        mass=mass, length=length, beam=beam, draft=draft, r_cm=share * 0.5 * draft, rho=rho, g=g,
        r_sp=r_sp, pitch_damping=damping, cd0=0.3, cd1=0.01, cl_alpha=0.2), n_sections)


def test_the_inverse_inverts():
    rng = np.random.default_rng(5)
    for _ in range(20):
        matrix = rng.normal(size=(6, 6)) + 6.0 * np.eye(6)
        inverse = np.zeros(36)
        assert matrices.invert(matrix.ravel(), inverse, np.zeros(72))
        np.testing.assert_allclose(inverse.reshape(6, 6) @ matrix, np.eye(6), atol=1e-14)
        np.testing.assert_allclose(inverse.reshape(6, 6), np.linalg.inv(matrix), rtol=0,
                                   atol=1e-15 * np.max(np.abs(np.linalg.inv(matrix))))
    assert not matrices.invert(np.zeros(36), np.zeros(36), np.zeros(72))
