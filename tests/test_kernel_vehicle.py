"""The paper's ellipsoid vehicle packed in the kernel (uvwaves.kernel.vehicle):
the packed constants Python makes of the same parameters, to the last bit but
the inverse mass matrix (LAPACK's there), which agrees to 1e-15."""

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import uvwaves
from uvwaves import fastpath
from uvwaves.kernel import abi, vehicle

INVERSE = abi.MODEL["inverse"]


def packed_by_kernel(parameters):
    values = np.zeros(abi.VEHICLE.size)
    for name, _, _ in abi.VEHICLE.fields:
        values[getattr(abi.VEHICLE, name)] = getattr(parameters, name)
    packed = np.zeros(abi.MODEL.size)
    assert vehicle.pack_ellipsoid(values, packed, np.zeros(144))
    return packed


def assert_as_python(parameters):
    packed = packed_by_kernel(parameters)
    reference = fastpath.pack_model(uvwaves.VehicleModel.from_parameters(parameters))
    others = np.ones(abi.MODEL.size, dtype=bool)
    others[INVERSE] = False
    np.testing.assert_array_equal(packed[others], reference[others])
    scale = np.max(np.abs(reference[INVERSE]))
    np.testing.assert_allclose(packed[INVERSE], reference[INVERSE], rtol=0, atol=1e-15 * scale)


def test_the_paper_vehicle_is_pythons():
    assert_as_python(uvwaves.VehicleParameters())


@settings(max_examples=40, deadline=None)
@given(mass=st.floats(5.0, 500.0), length=st.floats(0.5, 6.0), beam=st.floats(0.1, 1.0),
       draft=st.floats(0.1, 1.0), share=st.floats(-0.9, 0.9), rho=st.floats(990.0, 1030.0),
       g=st.floats(9.7, 9.9), r_sp=st.floats(0.2, 2.0), damping=st.floats(0.0, 50.0))
def test_any_ellipsoid_is_pythons(mass, length, beam, draft, share, rho, g, r_sp, damping):
    assume(length > beam and length > draft)
    assert_as_python(uvwaves.VehicleParameters(
        mass=mass, length=length, beam=beam, draft=draft, r_cm=share * 0.5 * draft, rho=rho, g=g,
        r_sp=r_sp, pitch_damping=damping, cd0=0.3, cd1=0.01, cl_alpha=0.2))


def test_the_inverse_inverts():
    rng = np.random.default_rng(5)
    for _ in range(20):
        matrix = rng.normal(size=(6, 6)) + 6.0 * np.eye(6)
        inverse = np.zeros(36)
        assert vehicle.invert(matrix.ravel(), inverse, np.zeros(72))
        np.testing.assert_allclose(inverse.reshape(6, 6) @ matrix, np.eye(6), atol=1e-14)
    assert not vehicle.invert(np.zeros(36), np.zeros(36), np.zeros(72))
