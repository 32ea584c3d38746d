"""The paper's closed-loop scenario (Section IV) with uvwaves.simulate."""

import math

import numpy as np
import pytest

import uvwaves
import uvwaves.attitude
import uvwaves.fastpath
from uvwaves import DepthHeadingPD, Seaway, SimulationError, VehicleParameters, simulate
from uvwaves.dynamics import initial_state

REGULAR = Seaway.regular(0.7396, 0.8603)        # docs/theory.rst §3.1 single wave
NATURAL = Seaway.pierson_moskowitz(10.0, seed=0)


@pytest.fixture(scope="module")
def runs():
    return {name: simulate(seaway=seaway, duration=60.0, step=0.01)
            for name, seaway in (("calm", Seaway.calm()), ("regular", REGULAR),
                                 ("natural", NATURAL))}


def test_still_water_reaches_depth_and_heading(runs):
    result = runs["calm"]
    after15, after30 = result.time >= 15.0, result.time >= 30.0
    assert np.max(np.abs(result.z[after15] - 10.0)) < 0.5
    assert np.max(np.abs(np.degrees(result.psi[after30]) - 10.0)) < 0.5
    # neutral buoyancy: no steady depth error, and the cruise speed of docs/theory.rst §6.2
    assert result.z[-1] == pytest.approx(10.0, abs=1e-3)
    assert result.u[-1] == pytest.approx(2.340, abs=0.005)


@pytest.mark.parametrize("name,bound", [("regular", 0.6), ("natural", 0.6)])
def test_waves_give_bounded_oscillation_about_the_setpoint(runs, name, bound):
    """Measured (seed 0, dt = 0.01 s): regular [9.49, 10.51] m, natural [9.55, 10.48] m."""
    result = runs[name]
    settled = result.time >= 30.0
    error = result.z[settled] - 10.0
    assert np.max(np.abs(error)) < bound
    assert abs(np.mean(error)) < 0.1
    assert np.ptp(result.z[settled]) > 0.3        # the waves do move it: not still water
    assert np.max(np.abs(np.degrees(result.psi[settled]) - 10.0)) < 0.5


def test_regular_wave_oscillation_is_steady(runs):
    """Figure 7: after the transient the depth oscillates at the wave's encounter period."""
    result = runs["regular"]
    first = (result.time >= 30) & (result.time < 45)
    second = result.time >= 45
    assert np.ptp(result.z[first]) == pytest.approx(np.ptp(result.z[second]), rel=0.05)


def test_published_sanity_runs_with_literal_buoyancy():
    """docs/theory.rst §7.2, run with rho = 1025 and the 17.3 N net weight left in:
    still water z = 10.12 m, theta = 1.95 deg, tau_theta = -11.71 N m, u = 2.327 m/s;
    the single wave keeps z in [9.61, 10.62] m after 30 s."""
    literal = VehicleParameters(neutral_buoyancy=False)
    calm = simulate(literal, duration=80.0, step=0.01)
    assert calm.z[-1] == pytest.approx(10.12, abs=0.005)
    assert math.degrees(calm.theta[-1]) == pytest.approx(1.95, abs=0.005)
    assert calm.control[-1, 1] == pytest.approx(-11.71, abs=0.01)
    assert calm.u[-1] == pytest.approx(2.327, abs=0.001)
    wave = simulate(literal, seaway=REGULAR, duration=60.0, step=0.01)
    settled = wave.z[wave.time > 30.0]
    assert settled.min() == pytest.approx(9.61, abs=0.01)
    assert settled.max() == pytest.approx(10.62, abs=0.01)


def test_printed_heave_sign_loses_control():
    """docs/theory.rst §7.2: with -tau_theta/r_sp the pitch runs away (up to 73 deg)."""
    result = simulate(VehicleParameters(heave_fin_sign=-1), duration=60.0, step=0.01,
                      check_surface=False)
    assert np.max(np.abs(np.degrees(result.theta))) > 60.0


def test_open_loop_pitch_instability():
    """docs/theory.rst §6.2: the Munk moment (379 N m/rad at cruise) beats the restoring
    moment (34.8 N m/rad), so with thrust and no fins the paper's start tips over
    (docs/theory.rst reports -78 deg within 20 s; here -78 deg is passed at t = 5 s)."""
    result = simulate(inputs=(50.0, 0.0, 0.0), duration=20.0, step=0.01, check_surface=False)
    pitch = np.degrees(result.theta)
    assert pitch.min() < -60.0
    assert np.max(np.abs(pitch[result.time < 1.5])) < 5.0   # it starts level and diverges


def test_reproducible_bit_for_bit():
    a = simulate(seaway=Seaway.pierson_moskowitz(10.0, seed=3), duration=5.0)
    b = simulate(seaway=Seaway.pierson_moskowitz(10.0, seed=3), duration=5.0)
    c = simulate(seaway=Seaway.pierson_moskowitz(10.0, seed=4), duration=5.0)
    assert np.array_equal(a.state, b.state)
    assert not np.array_equal(a.state, c.state)


def test_sampled_control_converges_to_continuous():
    """Holding the controller over a period h: depth error shrinks as h does (first order)."""
    continuous = simulate(seaway=NATURAL, duration=30.0, step=0.01)
    errors = []
    for period in (0.04, 0.02, 0.01):
        held = simulate(seaway=NATURAL, duration=30.0, step=0.01, control_period=period)
        errors.append(np.max(np.abs(held.z - continuous.z)))
    assert errors[0] > errors[1] > errors[2] > 0
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.3)


def test_recording_and_duration():
    result = simulate(duration=1.0, step=0.01, record_every=10)
    assert len(result.time) == 11
    np.testing.assert_allclose(result.time, np.linspace(0, 1, 11), atol=1e-12)
    assert result.time[-1] == 1.0


def test_a_vehicle_thrown_clear_of_the_water_keeps_computed_results():
    """Launched up at 20 m/s from the surface, all of the hull is out of the
    water within 0.05 s (0.2 m up, the hull 0.15 m deep below its CB): the run
    stops there with the samples computed so far, the last one dry."""
    launched = initial_state((0.0, 0.0, 0.0), velocity=(0.0, 0.0, -20.0, 0.0, 0.0, 0.0))
    with pytest.raises(SimulationError, match="left the water") as error:
        simulate(seaway=Seaway.calm(), inputs=(0.0, 0.0, 0.0), duration=1.0, step=0.001,
                 state0=launched)
    partial = error.value.result
    assert partial.status.startswith("vehicle left the water")
    assert 0.005 < partial.time[-1] < 0.05 and len(partial.time) > 5
    assert -0.16 < partial.z[-1] < -0.15 and np.all(np.isfinite(partial.state))


def test_a_vehicle_driven_to_the_surface_runs_on():
    """The paper's PD asked for 0.2 m from 3 m in the paper's sea: the hull
    breaks the surface (the CB above the mean level, so part of the hull in
    the air) and the run goes on to its end instead of stopping there."""
    shallow = DepthHeadingPD(depth_setpoint=0.2)
    result = simulate(controller=shallow, seaway=Seaway.pierson_moskowitz(10.0, seed=0),
                      duration=60.0, state0=initial_state((0.0, 0.0, 3.0)))
    assert result.status == "ok" and result.time[-1] == 60.0
    assert np.min(result.z) < -0.1 and np.all(np.isfinite(result.state))


@pytest.mark.parametrize("kwargs,name", [
    (dict(duration=-1.0), "duration"), (dict(step=0.0), "step"),
    (dict(record_every=0), "record_every"), (dict(control_period=0.015), "control_period"),
    (dict(state0=np.full(13, np.nan)), "state0"),
    (dict(inputs=(1.0, 0, 0), controller=DepthHeadingPD()), "inputs")])
def test_bad_arguments(kwargs, name):
    with pytest.raises(ValueError, match=f"'{name}'"):
        simulate(**kwargs)


@pytest.mark.skipif(not uvwaves.fastpath.NUMBA, reason="numba is not installed")
@pytest.mark.parametrize("law", [uvwaves.DepthHeadingPD(), uvwaves.DepthHeadingFeedforward()])
@pytest.mark.parametrize("control_period", [None, 0.05])
def test_compiled_run_follows_the_reference(law, control_period):
    """30 s of the natural seaway (the dive to the set-point and four peak
    periods): the compiled kernel and the reference implementation of eq.
    (3) agree to 1e-9 (measured 1e-13 in the state over 60 s)."""
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)
    kwargs = dict(seaway=seaway, controller=law, duration=30.0, step=0.01,
                  control_period=control_period, record_every=5)
    compiled = uvwaves.simulate(**kwargs)
    reference = uvwaves.simulate(**kwargs, reference=True)
    assert np.array_equal(compiled.time, reference.time)
    assert np.max(np.abs(compiled.state - reference.state)) < 1e-9
    assert np.max(np.abs(compiled.control - reference.control)) < 1e-9


def test_other_controllers_take_the_reference_path():
    """A controller the kernel does not know (here a subclass overriding the
    law) runs in Python, with its own commands."""
    class Stiffer(uvwaves.DepthHeadingPD):
        def __call__(self, z, phi, theta, psi, q, r):
            thrust, pitch, yaw = super().__call__(z, phi, theta, psi, q, r)
            return thrust, 0.5 * pitch, yaw
    assert not uvwaves.fastpath.FastLaw.supports(Stiffer())
    base = uvwaves.simulate(duration=5.0, step=0.01)
    other = uvwaves.simulate(controller=Stiffer(), duration=5.0, step=0.01)
    assert np.max(np.abs(other.control[1:, 1] - 0.5 * np.array(
        [uvwaves.DepthHeadingPD()(s[2], *uvwaves.attitude.euler_from_quaternion(s[3:7]),
                                  s[11], s[12])[1] for s in other.state[1:]]))) < 1e-12
    assert np.max(np.abs(other.z - base.z)) > 1e-4


@pytest.mark.skipif(not uvwaves.fastpath.NUMBA, reason="numba is not installed")
@pytest.mark.parametrize("forcing", [dict(), dict(wave_forcing="strip", n_sections=12)])
def test_a_plant_of_parameters_runs_the_arrays_its_fmu_makes(monkeypatch, forcing):
    """The vehicle and the seaway given by parameters (SeawayParameters, or the
    seaway they make under the vehicle's g), simulate's compiled plant is
    made by the kernel's initialization, the plant FMU's producer; a Seaway of
    the constructors, or one made under another g, by the reference's
    builder. Both producers give the same run to the bit (a sea state away
    from the paper's: 14 m/s, seed 7, a 0.3 m/s current, a 5.2 kg vehicle)."""
    from uvwaves.waves import SeawayParameters
    uvwaves.fastpath.ensure_compiled("simulate")   # its warm-up makes plants of its own
    made = []
    by_parameters = uvwaves.fastpath.FastPlant.from_parameters
    monkeypatch.setattr(uvwaves.fastpath.FastPlant, "from_parameters", classmethod(
        lambda cls, *args, **kwargs: made.append("parameters") or by_parameters(*args, **kwargs)))
    by_objects = uvwaves.fastpath.FastPlant.__init__
    monkeypatch.setattr(uvwaves.fastpath.FastPlant, "__init__", lambda self, *args, **kwargs:
                        made.append("objects") or by_objects(self, *args, **kwargs))
    sea = SeawayParameters(wind_speed=14.0, seed=7, current_speed=0.3)
    vehicle = VehicleParameters(mass=5.2)
    kwargs = dict(parameters=vehicle, duration=20.0, **forcing)
    runs = {"parameters": simulate(seaway=sea, **kwargs),
            "their seaway": simulate(seaway=sea.seaway(vehicle.g), **kwargs)}
    assert made == ["parameters", "parameters"]
    objects = Seaway.pierson_moskowitz(14.0, seed=7).with_current(0.3, sea.current_direction)
    runs["objects"] = simulate(seaway=objects, **kwargs)
    runs["another g"] = simulate(seaway=sea.seaway(9.8), **kwargs)
    # a Python-only choice the FMU's parameters do not hold: the objects
    simulate(seaway=sea, parameters=VehicleParameters(neutral_buoyancy=False), duration=0.1)
    assert made[2:] == ["objects", "objects", "objects"]
    assert np.array_equal(runs["parameters"].state, runs["their seaway"].state)
    assert np.array_equal(runs["parameters"].state, runs["objects"].state)
    assert not np.array_equal(runs["parameters"].state, runs["another g"].state)
    assert abs(runs["parameters"].z[-1] - 12.0) > 1e-3   # the sea did move it
