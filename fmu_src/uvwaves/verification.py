"""Checks of the model against theory, returning the measured figures.

Each function runs one check from docs/theory.rst and returns what it measured
(relative drifts, errors, ratios), so that the test suite can assert
tolerances and ``uvwaves verify`` can print the numbers a user may quote.

* :func:`kirchhoff_drifts` - no flow, no forces: energy, impulses, Casimirs;
* :func:`restoring_drifts` - gravity and buoyancy only: E + U and impulses;
* :func:`jacobi_drift` - one plane wave: the wave-frame Jacobi integral;
* :func:`fluid_following_error` - a neutral body released with the flow;
* :func:`rk4_orders` - observed convergence order of the fixed-step RK4;
* :func:`cylinder_agreement` - the Figure 3 comparison;
* :func:`sensor_statistics` - the sensors' noise, bias and random walk;
* :func:`servo_response` - the fin servo's step through its lag and its rate limit;
* :func:`fin_lift_errors` - the fins' lift against its formula and a wave by hand.
"""

import dataclasses
import math

import numpy as np
from scipy.integrate import solve_ivp

from .attitude import quaternion_from_euler, rotation_matrix
from .cylinder import CylinderInWave
from .dynamics import VehicleModel, initial_state, rk4_step
from .actuators import ActuatorSettings
from .fastpath import FastActuators, FastSensors
from .fins import fin_flow_angles
from .sensors import IDEAL, SENSED, allan_deviation
from .simulate import simulate
from .vehicle import VehicleParameters
from .waves import Seaway

__all__ = ["IDEAL_VEHICLE", "kinetic_energy", "impulses", "restoring_potential",
           "jacobi_integral", "kirchhoff_drifts", "restoring_drifts", "jacobi_drift",
           "fluid_following_error", "rk4_orders", "cylinder_agreement", "sensor_statistics",
           "servo_response", "fin_lift_errors"]

#: Table I vehicle without lift, drag or damping: only eq. (3) and gravity.
IDEAL_VEHICLE = VehicleParameters(cd0=0.0, cd1=0.0, cl_alpha=0.0, roll_damping=0.0,
                                  pitch_damping=0.0, yaw_damping=0.0)
#: A tumbling start used by the invariant checks.
TUMBLING_START = initial_state((1.0, -2.0, 15.0), (0.2, -0.3, 0.5),
                               (1.2, 0.3, -0.2, 0.4, -0.3, 0.25))
_TIGHT = dict(method="DOP853", rtol=1e-12, atol=1e-12)


def kinetic_energy(model, state):
    """``E = 1/2 nu^T (M_b + M_f) nu`` [J]."""
    nu = state[7:13]
    return 0.5 * nu @ model.mass_matrix @ nu


def impulses(model, state):
    """Inertial linear and angular impulse ``(R P, X x R P + R Pi)``, and ``(P, Pi)``."""
    momentum = model.mass_matrix @ state[7:13]
    rotation = rotation_matrix(state[3:7])
    linear = rotation @ momentum[:3]
    angular = np.cross(state[:3], linear) + rotation @ momentum[3:]
    return linear, angular, momentum[:3], momentum[3:]


def restoring_potential(parameters, state):
    """``U = -m g i3 . (R r_cm)`` of a neutrally buoyant vehicle [J]."""
    r_cm = np.array((0.0, 0.0, parameters.r_cm))
    return -parameters.mass * parameters.g * (rotation_matrix(state[3:7]) @ r_cm)[2]


def jacobi_integral(parameters, model, seaway, state, t):
    """Wave-frame Jacobi integral of a single plane wave (docs/theory.rst §1.7) [J]."""
    heading = seaway.heading[0]
    celerity = seaway.frequency[0] / seaway.wavenumber[0] * np.array(
        (math.cos(heading), math.sin(heading), 0.0))
    rotation = rotation_matrix(state[3:7])
    nu_moving = state[7:13] - np.concatenate((rotation.T @ celerity, np.zeros(3)))
    flow_moving = np.concatenate((rotation.T @ (seaway.velocity(state[:3], t) - celerity),
                                  np.zeros(3)))
    return (0.5 * nu_moving @ model.mass_matrix @ nu_moving
            - 0.5 * flow_moving @ model.fluid_mass @ flow_moving
            + restoring_potential(parameters, state))


def _tight_trajectory(model, seaway, state0, duration, samples):
    solution = solve_ivp(lambda t, s: model.derivative(t, s, seaway), (0.0, duration), state0,
                         t_eval=np.linspace(0.0, duration, samples), **_TIGHT)
    if not solution.success:
        raise RuntimeError(f"reference integration failed: {solution.message}")
    return solution.t, solution.y.T


def _drift(series):
    """Largest deviation from the start over the largest magnitude."""
    series = np.asarray(series, dtype=float)
    return float(np.max(np.abs(series - series[0])) / np.max(np.abs(series)))


def kirchhoff_drifts(duration=100.0, samples=201):
    """Relative drifts of the Kirchhoff invariants (DOP853, rtol 1e-12).

    No flow, no viscous or control forces, and none of gravity and buoyancy
    (neutral, the CM at the CB): the energy, the inertial linear and angular
    impulse and the Casimirs ``|P|^2`` and ``P . Pi`` are constants of the
    motion.
    """
    model = VehicleModel.from_parameters(IDEAL_VEHICLE.replace(r_cm=0.0))
    _, states = _tight_trajectory(model, Seaway.calm(), TUMBLING_START, duration, samples)
    values = [impulses(model, s) for s in states]
    return {
        "energy": _drift([kinetic_energy(model, s) for s in states]),
        "linear_impulse": _drift([v[0] for v in values]),
        "angular_impulse": _drift([v[1] for v in values]),
        "casimir_P2": _drift([v[2] @ v[2] for v in values]),
        "casimir_P_Pi": _drift([v[2] @ v[3] for v in values]),
    }


def restoring_drifts(duration=100.0, samples=201):
    """Relative drifts with gravity and buoyancy only (neutral, bottom-heavy).

    ``E + U``, the inertial linear impulse and its vertical angular impulse
    are conserved; the kinetic energy alone is not (returned for contrast).
    """
    model = VehicleModel.from_parameters(IDEAL_VEHICLE)
    _, states = _tight_trajectory(model, Seaway.calm(), TUMBLING_START, duration, samples)
    values = [impulses(model, s) for s in states]
    return {
        "energy_plus_potential": _drift([kinetic_energy(model, s)
                                         + restoring_potential(IDEAL_VEHICLE, s) for s in states]),
        "linear_impulse": _drift([v[0] for v in values]),
        "vertical_angular_impulse": _drift([v[1][2] for v in values]),
        "kinetic_energy_alone": _drift([kinetic_energy(model, s) for s in states]),
    }


def jacobi_drift(heading=0.0, duration=60.0, samples=121):
    """Relative drift of the Jacobi integral in the paper's single wave.

    Returns ``(jacobi_drift, kinetic_energy_drift)``; the second shows that
    the wave does drive the body.
    """
    model = VehicleModel.from_parameters(IDEAL_VEHICLE)
    seaway = Seaway.regular(0.7396, 0.8603, phase=0.4, heading=heading)
    times, states = _tight_trajectory(model, seaway, TUMBLING_START, duration, samples)
    jacobi = [jacobi_integral(IDEAL_VEHICLE, model, seaway, s, t) for t, s in zip(times, states)]
    return _drift(jacobi), _drift([kinetic_energy(model, s) for s in states])


def fluid_following_error(duration=40.0, step=0.01, seed=4):
    """Distance [m] between a neutral, r_cm = 0 body released with the flow
    (integrated by the product's RK4) and the fluid particle it started on
    (DOP853), in a 15-component Pierson-Moskowitz sea. Also returns how far
    the particle moved."""
    model = VehicleModel.from_parameters(VehicleParameters(r_cm=0.0))
    seaway = Seaway.pierson_moskowitz(10.0, n_waves=15, seed=seed)
    position = np.array((0.0, 0.0, 3.0))
    state = np.concatenate((position, quaternion_from_euler(0.0, 0.1, 0.3), np.zeros(6)))
    state[7:10] = rotation_matrix(state[3:7]).T @ seaway.velocity(position, 0.0)
    for k in range(round(duration / step)):
        state = rk4_step(lambda t, s: model.derivative(t, s, seaway), k * step, state, step)
    particle = solve_ivp(lambda t, X: seaway.velocity(X, t), (0.0, duration), position, **_TIGHT)
    end = particle.y[:, -1]
    return float(np.linalg.norm(state[:3] - end)), float(np.linalg.norm(end - position))


def rk4_orders(steps=(0.04, 0.02, 0.01), duration=4.0):
    """Observed order of the closed-loop RK4 in the paper's sea.

    The start keeps the stern planes unsaturated and the angle of attack
    small, where the right-hand side is smooth. Returns the errors [-] of
    the final state against a step of 1/32 of the largest and the orders
    ``log2(e(2h)/e(h))``.
    """
    seaway = Seaway.pierson_moskowitz(10.0, seed=1)
    state0 = initial_state((1.0, -2.0, 10.3), (0.05, 0.0, 0.16), (2.2, 0.1, 0.05, 0.1, 0.05, 0.03))

    def final_state(step):
        return simulate(seaway=seaway, duration=duration, step=step, state0=state0,
                        record_every=10**6).state[-1]

    reference = final_state(steps[0] / 32)
    errors = np.array([np.linalg.norm(final_state(step) - reference) for step in steps])
    return errors, np.log2(errors[:-1] / errors[1:])


def cylinder_agreement(case=None):
    """Figure 3: relative first-harmonic difference and mean-force ratios.

    Returns a dict with ``first_harmonic_rel`` (model vs exact, complex
    amplitude), ``mean_ratio`` (model/exact mean vertical force) and
    ``mean_ratio_theory`` (``ka / I1(2ka)``).
    """
    case = CylinderInWave() if case is None else case
    harmonics = case.harmonics()
    exact_mean, exact_first = harmonics["exact"]
    model_mean, model_first = harmonics["model"]
    return {
        "ka": case.wavenumber * case.radius,
        "first_harmonic_amplitude": float(np.max(np.abs(exact_first))),
        "first_harmonic_rel": float(np.max(np.abs(model_first - exact_first))
                                    / np.max(np.abs(exact_first))),
        "exact_mean_vertical": float(exact_mean[1]),
        "model_mean_vertical": float(model_mean[1]),
        "mean_ratio": float(model_mean[1] / exact_mean[1]),
        "mean_ratio_theory": case.mean_force_ratio(),
    }


def _sensor_samples(n, step, column, **changes):
    """n samples of one measured signal of sensors ideal but for ``changes``,
    the true signals constant (a depth of 10 m, the antenna 10 m under, the
    rest 0)."""
    settings = dataclasses.replace(IDEAL, **changes)
    true = np.zeros((n, len(SENSED)))
    true[:, SENSED.index("z")] = 10.0
    true[:, SENSED.index("antenna_clearance")] = -10.0
    return FastSensors(settings).run(true, step)[:, column] - true[:, column]


def sensor_statistics(n=100_000, step=0.01, depth_noise=0.005, depth_bias=0.02, rate_noise=1e-3,
                      rate_bias_walk=1e-4):
    """The sensors' noise measured on n samples ``step`` apart (docs/theory.rst §14).

    Returns
    -------
    dict
        ``depth_mean``, ``depth_std``: the depth error's sample mean and
        deviation [m], and ``depth_mean_sigmas``, ``depth_std_sigmas``: their
        distances from ``depth_bias`` and ``depth_noise`` in units of their
        sampling errors (sigma / sqrt(n), sigma / sqrt(2 n)); ``lag_one``: the
        noise's lag-one autocorrelation; for a gyro at rest with white noise
        ``rate_noise`` per sample and a bias walk ``rate_bias_walk``:
        ``allan_slope_short`` (tau <= 0.1 s) and ``allan_slope_long`` (tau >=
        50 s), the log-log slopes of its Allan deviation (-1/2 and +1/2 in
        theory), and ``allan_error``, the largest relative difference from
        sqrt(s^2 dt / tau + K^2 tau / 3) in between; ``allan_tau``,
        ``allan_deviation``: the curve.
    """
    error = _sensor_samples(n, step, 0, depth_noise=depth_noise, depth_bias=depth_bias)
    mean, deviation = float(error.mean()), float(error.std(ddof=1))
    centred = error - mean
    rate = _sensor_samples(n, step, 7, rate_noise=rate_noise, rate_bias_walk=rate_bias_walk)
    sizes = np.unique(np.logspace(0, math.log10(n // 8), 40).astype(int))
    tau, allan = allan_deviation(rate, step, sizes)
    short, long_, middle = tau <= 0.1, tau >= 50.0, (tau > 0.1) & (tau < 50.0)
    expected = np.sqrt(rate_noise ** 2 * step / tau + rate_bias_walk ** 2 * tau / 3)

    def slope(where):
        return float(np.polyfit(np.log(tau[where]), np.log(allan[where]), 1)[0])
    return {"depth_mean": mean, "depth_std": deviation,
            "depth_mean_sigmas": abs(mean - depth_bias) / (depth_noise / math.sqrt(n)),
            "depth_std_sigmas": abs(deviation - depth_noise) / (depth_noise / math.sqrt(2 * n)),
            "lag_one": float(np.dot(centred[1:], centred[:-1]) / np.dot(centred, centred)),
            "allan_slope_short": slope(short), "allan_slope_long": slope(long_),
            "allan_error": float(np.max(np.abs(allan[middle] / expected[middle] - 1.0))),
            "allan_tau": tau, "allan_deviation": allan}


def servo_response(angle=math.radians(20.0), step=0.01, n=200):
    """A step of ``angle`` [rad] through the Actuators FMU's servo (docs/theory.rst §15).

    Returns
    -------
    dict
        ``lag_error``: the largest difference [rad] from angle (1 - exp(-t / T))
        with the rate limit out of reach (T = 0.1 s); ``ramp_slope``: the
        slope [rad/s] of the rate-limited ramp (30 deg/s) and ``ramp_error``,
        the largest difference of the whole response from the ramp-then-lag
        solution [rad]; ``time``, ``lagged``, ``limited``: the curves.
    """
    t = np.arange(n) * step
    commands = np.tile((angle, 0.0, 0.0, 0.0, 0.0, 2.0), (n, 1))
    settings = ActuatorSettings()
    lagged = FastActuators(dataclasses.replace(settings, fin_rate_limit=1e6)).run(commands,
                                                                                step)[:, 0]
    limited = FastActuators(settings).run(commands, step)[:, 0]
    rate, tau = settings.fin_rate_limit, settings.fin_time_constant
    ramp_end = (angle - rate * tau) / rate
    expected = np.where(t <= ramp_end, rate * t,
                        angle - rate * tau * np.exp(-(t - ramp_end) / tau))
    ramping = t < ramp_end
    return {"lag_error": float(np.max(np.abs(lagged - angle * (1 - np.exp(-t / tau))))),
            "ramp_slope": float(np.polyfit(t[ramping], limited[ramping], 1)[0]),
            "ramp_error": float(np.max(np.abs(limited - expected))),
            "time": t, "lagged": lagged, "limited": limited}


def fin_lift_errors():
    """The fins' lift against its formula and the angle of attack in a
    regular wave against eq. (5) by hand (docs/theory.rst §15).

    Returns
    -------
    dict
        ``lift_error``: the largest relative difference of the planes' force
        from 1/2 rho S C_La delta u^2 at three speeds and angles below stall,
        in calm water; ``wave_angle_error``: the difference [rad] of the fins'
        flow angle in a regular wave (A = 0.74 m, omega = 0.86 rad/s, at 5 m,
        pitched 0.1 rad, t = 3.7 s) from the orbital velocity at the fins'
        position written out by hand; ``wave_angle``: that angle [rad].
    """
    parameters = VehicleParameters()
    model = VehicleModel.from_parameters(parameters, fin_input="angles")
    k = 0.5 * parameters.rho * parameters.fin_area * parameters.fin_lift_slope
    calm = Seaway.calm()
    errors = []
    for u, delta in ((2.34, 0.1), (1.0, -0.3), (3.0, 0.05)):
        state = initial_state(velocity=(u, 0, 0, 0, 0, 0))
        force, _ = model.fin_forcing(0.0, state, np.eye(3), calm, (0.0, delta, 0.0))
        errors.append(abs(force[2] / -(k * delta * u * u) - 1.0))
    amplitude, omega, phase, t, theta = 0.7396, 0.8603, 0.4, 3.7, 0.1
    u, w, q = 2.0, 0.05, 0.02
    seaway = Seaway.regular(amplitude, omega, phase)
    wavenumber = omega ** 2 / seaway.gravity
    state = initial_state((1.5, 0.0, 5.0), (0.0, theta, 0.0), (u, 0.0, w, 0.0, q, 0.0))
    x_f = parameters.fin_position
    north, down = 1.5 + x_f * math.cos(theta), 5.0 - x_f * math.sin(theta)
    wave_phase = wavenumber * north - omega * t + phase
    decay = amplitude * omega * math.exp(-wavenumber * down)
    flow_north, flow_down = decay * math.cos(wave_phase), -decay * math.sin(wave_phase)
    expected = math.atan2(w - q * x_f - (math.sin(theta) * flow_north
                                          + math.cos(theta) * flow_down),
                          u - (math.cos(theta) * flow_north - math.sin(theta) * flow_down))
    alpha, _, _, _ = fin_flow_angles(model.fin_velocity(
        t, state, rotation_matrix(state[3:7]), seaway))
    return {"lift_error": float(max(errors)), "wave_angle_error": float(abs(alpha - expected)),
            "wave_angle": float(alpha)}
