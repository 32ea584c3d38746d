"""A uniform ocean current (docs/theory.rst §13): the water moving under the
waves, in the reference, the compiled kernel, ``uvwaves.simulate`` and the
plant FMU alike."""

import math

import numpy as np
import pytest

import uvwaves
from fmu_instance import Instance
from test_fastpath import random_states

STATE_OUTPUTS = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]


@pytest.mark.parametrize("reference", [True, False], ids=["reference", "kernel"])
def test_a_neutral_vehicle_drifts_with_the_water(reference):
    """Zero thrust and fin moments in calm water, moving with a 0.5 m/s current
    (its velocity over ground the water's): no force acts, x(60) = x0 + 30 m."""
    seaway = uvwaves.Seaway.calm().with_current(0.5, 0.0)
    start = uvwaves.initial_state(position=(3.0, -2.0, 12.0), velocity=(0.5, 0, 0, 0, 0, 0))
    result = uvwaves.simulate(seaway=seaway, inputs=(0.0, 0.0, 0.0), state0=start, duration=60.0,
                              reference=reference, record_every=100)
    final = result.state[-1]
    assert abs(final[0] - (3.0 + 30.0)) <= 1e-6
    assert abs(final[1] + 2.0) <= 1e-9 and abs(final[2] - 12.0) <= 1e-9
    np.testing.assert_allclose(final[3:7], (1.0, 0.0, 0.0, 0.0), atol=1e-12)
    np.testing.assert_allclose(final[7:], (0.5, 0, 0, 0, 0, 0), atol=1e-12)


def test_the_plant_fmu_drifts_with_the_water(fmus):
    plant = Instance(fmus["UnderwaterVehicle"], "drift", parameters={
        "wave_model": 0, "current_speed": 0.5, "current_direction": math.pi / 2, "u0": 0.0,
        "v0": 0.5, "x0": 1.0, "y0": 4.0})
    try:
        for k in range(600):
            assert plant.step(k * 0.1, 0.1) == "ok"
        x, y, z, phi, theta, psi, u, v, w, p, q, r = plant.get(STATE_OUTPUTS)
    finally:
        plant.close()
    assert abs(x - 1.0) <= 1e-9 and abs(y - (4.0 + 30.0)) <= 1e-6 and abs(z - 12.0) <= 1e-9
    assert max(abs(phi), abs(theta), abs(psi), abs(u), abs(w), abs(p), abs(q), abs(r)) <= 1e-12
    assert abs(v - 0.5) <= 1e-12


def test_the_speed_over_ground_is_the_waters_plus_the_vehicles():
    """Under way at 50 N holding depth and heading 0, in still water and in a
    0.5 m/s current along the heading: once steady, the surge over ground
    differs by the current's speed (1e-9)."""
    law = uvwaves.DepthHeadingPD(heading_setpoint=0.0)
    speeds = []
    for current in (0.0, 0.5):
        seaway = uvwaves.Seaway.calm().with_current(current, 0.0)
        result = uvwaves.simulate(seaway=seaway, controller=law, duration=200.0, record_every=100)
        speeds.append(result.state[-1, 7])
    assert speeds[0] > 2.0
    assert abs(speeds[1] - speeds[0] - 0.5) <= 1e-9, speeds


def test_the_waves_are_seen_doppler_shifted():
    """In a current U the components keep their wavenumbers and intrinsic
    frequencies; at a fixed point the elevation turns at omega + k . U."""
    still = uvwaves.Seaway.regular(0.5, 0.9)
    moving = still.with_current(1.0, 0.0)
    k = still.wavenumber[0]
    assert moving.wavenumber[0] == k
    assert moving.absolute_frequency[0] == pytest.approx(0.9 + k * 1.0, rel=1e-15)
    period = 2.0 * math.pi / moving.absolute_frequency[0]
    assert moving.elevation(0.0, 0.0, 0.3) == pytest.approx(moving.elevation(0.0, 0.0, 0.3 + period),
                                                            abs=1e-12)
    # in the current's frame (x = U t) the wave is the still one
    for t in (0.4, 1.7, 5.0):
        assert moving.elevation(1.0 * t, 0.0, t) == pytest.approx(still.elevation(0.0, 0.0, t),
                                                                  abs=1e-12)
        np.testing.assert_allclose(moving.velocity((1.0 * t, 0.0, 3.0), t),
                                   still.velocity((0.0, 0.0, 3.0), t) + (1.0, 0.0, 0.0),
                                   atol=1e-12)


@pytest.mark.parametrize("bottom, shear_depth", [(0.6, 0.0), (0.1, 15.0)],
                         ids=["uniform", "sheared"])
def test_the_fmu_equals_simulate_with_a_current(fmus, bottom, shear_depth):
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0).with_current(0.6, 1.0, bottom,
                                                                         shear_depth)
    inputs = (50.0, 6.0, -3.0)
    plant = Instance(fmus["UnderwaterVehicle"], "current", parameters={
        "current_speed": 0.6, "current_direction": 1.0, "current_bottom_speed": bottom,
        "current_shear_depth": shear_depth, "max_step": 0.01})
    try:
        plant.set(dict(zip(("thrust", "fin_pitch_moment", "fin_yaw_moment"), inputs)))
        history = []
        for k in range(500):
            assert plant.step(k * 0.04, 0.04) == "ok"
            history.append(plant.get(STATE_OUTPUTS))
    finally:
        plant.close()
    reference = uvwaves.simulate(seaway=seaway, inputs=inputs, duration=20.0, step=0.01,
                                 record_every=4)
    history = np.array(history)
    np.testing.assert_allclose(history[:, :3], reference.state[1:, :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(history[:, 6:], reference.state[1:, 7:], rtol=0, atol=1e-9)


def test_a_bad_current_is_refused():
    with pytest.raises(ValueError, match="'current_speed' = -1.0 is not allowed"):
        uvwaves.Seaway.calm().with_current(-1.0, 0.0)
    with pytest.raises(ValueError, match="'current_direction' = nan"):
        uvwaves.Seaway.calm().with_current(0.5, math.nan)


def test_a_sheared_current_changes_linearly_with_depth():
    """Linear from 1 m/s at the surface to 0 at 10 m, uniform below: the velocity
    and its gradient (dV_x/dz = -0.1 /s, dV_z/dx = 0: rotational) as finite
    differences of the velocity give them."""
    seaway = uvwaves.Seaway.calm().with_current(1.0, 0.0, bottom_speed=0.0, shear_depth=10.0)
    velocity, gradient, acceleration = seaway.kinematics((0.0, 0.0, 5.0), 0.0)
    np.testing.assert_allclose(velocity, (0.5, 0.0, 0.0), atol=1e-15)
    assert gradient[0, 2] == pytest.approx(-0.1, rel=1e-15) and gradient[2, 0] == 0.0
    step = 1e-6
    difference = (seaway.velocity((0.0, 0.0, 5.0 + step), 0.0)
                  - seaway.velocity((0.0, 0.0, 5.0 - step), 0.0)) / (2 * step)
    np.testing.assert_allclose(difference, gradient[:, 2], atol=1e-9)
    np.testing.assert_allclose(seaway.velocity((0.0, 0.0, 20.0), 0.0), 0.0, atol=1e-15)
    np.testing.assert_allclose(seaway.velocity((0.0, 0.0, -1.0), 0.0), (1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="no potential"):
        seaway.potential((0.0, 0.0, 5.0), 0.0)


@pytest.mark.parametrize("forcing", ["point", "strip"])
def test_the_kernel_is_the_reference_in_a_sheared_current(forcing):
    """The compiled kernel against the reference on random states in a sheared
    current under the waves (1e-12 relative), the strip model's sections each at
    their own depth."""
    from uvwaves import fastpath
    model = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters(), forcing)
    seaway = uvwaves.Seaway.jonswap(2.5, 8.0, n_waves=30, seed=3, water_depth=40.0).with_current(
        0.8, 2.0, bottom_speed=0.3, shear_depth=16.0)
    plant = fastpath.FastPlant(model, seaway)
    for state, control in random_states(100, seed=11):   # depths 15 +- 5 m: across the shear's end
        reference = model.derivative(0.7, state, seaway, tuple(control))
        assert np.max(np.abs(plant.derivative(0.7, state, control) - reference)) \
            <= 1e-12 * np.max(np.abs(reference))
