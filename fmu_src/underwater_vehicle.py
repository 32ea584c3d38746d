"""UnderwaterVehicle: the wave-plus-vehicle plant as an FMI 2.0 co-simulation FMU.

A thin adapter from FMI variables to :mod:`uvwaves`: the parameters build a
:class:`uvwaves.VehicleParameters` and a :class:`uvwaves.Seaway`, and each
communication step integrates :class:`uvwaves.VehicleModel` with RK4 in
``ceil(h / max_step)`` equal substeps, the inputs held over the step.
"""

import math

import numpy as np

from uvwaves import Seaway, VehicleModel, VehicleParameters, initial_state
from uvwaves.attitude import euler_from_rotation, rotation_matrix
from uvwaves.dynamics import rk4_step
from uvwaves.validation import require_choice, require_nonnegative, require_positive
from uvwaves.waves import pierson_moskowitz_peak_frequency, pierson_moskowitz_significant_wave_height
# The FMU loader finds the slave class by the literal base-class name "Fmi2Slave".
from uvwaves_fmi import AdapterSlave as Fmi2Slave
from uvwaves_fmi import Variable

_PAPER = VehicleParameters()

#: wave_model values.
CALM, REGULAR, PIERSON_MOSKOWITZ, JONSWAP = 0, 1, 2, 3

_STATE_OUTPUTS = (
    ("x", "m", "North position of the centre of buoyancy (NED)"),
    ("y", "m", "East position of the centre of buoyancy (NED)"),
    ("z", "m", "Depth of the centre of buoyancy (NED, positive down)"),
    ("phi", "rad", "Roll angle (ZYX Euler)"),
    ("theta", "rad", "Pitch angle (ZYX Euler, positive nose up)"),
    ("psi", "rad", "Yaw angle (ZYX Euler, from North towards East)"),
    ("u", "m/s", "Surge velocity, body axes"),
    ("v", "m/s", "Sway velocity, body axes"),
    ("w", "m/s", "Heave velocity, body axes"),
    ("p", "rad/s", "Roll rate, body axes"),
    ("q", "rad/s", "Pitch rate, body axes"),
    ("r", "rad/s", "Yaw rate, body axes"),
)

VARIABLES = (
    Variable("thrust", "input", "N", "Propeller thrust along the body x axis", 0.0),
    Variable("fin_pitch_moment", "input", "N.m",
             "Commanded stern-plane pitch moment (saturated at fin_moment_limit)", 0.0),
    Variable("fin_yaw_moment", "input", "N.m",
             "Commanded stern-plane yaw moment (saturated at fin_moment_limit)", 0.0),
) + tuple(Variable(name, "output", unit, description) for name, unit, description in _STATE_OUTPUTS) + (
    Variable("wave_elevation", "output", "m", "Free-surface elevation above the vehicle (positive up)"),
    Variable("flow_u", "output", "m/s", "Background flow at the CB, body x component"),
    Variable("flow_v", "output", "m/s", "Background flow at the CB, body y component"),
    Variable("flow_w", "output", "m/s", "Background flow at the CB, body z component"),
    Variable("flow_du", "output", "m/s2",
             "Total time derivative of the body-axes flow along the motion, x component"),
    Variable("flow_dv", "output", "m/s2",
             "Total time derivative of the body-axes flow along the motion, y component"),
    Variable("flow_dw", "output", "m/s2",
             "Total time derivative of the body-axes flow along the motion, z component"),
    # seaway
    Variable("wave_model", "parameter", "1",
             "Seaway: 0 calm, 1 regular wave, 2 Pierson-Moskowitz, 3 JONSWAP", PIERSON_MOSKOWITZ,
             "Integer"),
    Variable("wave_amplitude", "parameter", "m", "Regular wave: amplitude A", 0.7396),
    Variable("wave_frequency", "parameter", "rad/s", "Regular wave: angular frequency omega", 0.8603),
    Variable("wave_phase", "parameter", "rad", "Regular wave: phase epsilon", 0.0),
    Variable("wave_heading", "parameter", "rad",
             "Propagation direction of the waves (mean direction for a spread sea), from North "
             "towards East", 0.0),
    Variable("wind_speed", "parameter", "m/s", "Pierson-Moskowitz: wind speed at 19.5 m", 10.0),
    Variable("n_waves", "parameter", "1", "Spectral seaways: number of wave components", 15,
             "Integer"),
    Variable("omega_min", "parameter", "rad/s", "Spectral seaways: lowest component frequency", 0.6),
    Variable("omega_max", "parameter", "rad/s", "Spectral seaways: highest component frequency", 2.0),
    Variable("seed", "parameter", "1", "Spectral seaways: seed of the random phases (and headings)",
             0, "Integer"),
    Variable("significant_wave_height", "parameter", "m", "JONSWAP: significant wave height Hs",
             pierson_moskowitz_significant_wave_height(10.0)),
    Variable("peak_period", "parameter", "s", "JONSWAP: peak period Tp",
             2.0 * math.pi / pierson_moskowitz_peak_frequency(10.0)),
    Variable("jonswap_gamma", "parameter", "1", "JONSWAP: peak enhancement factor gamma (1 = PM)", 3.3),
    Variable("spreading_exponent", "parameter", "1",
             "Spectral seaways: cos-2s spreading exponent s (0 = unidirectional)", 0.0),
    Variable("water_depth", "parameter", "m", "Water depth (0 = deep water)", 0.0),
    # vehicle (Table I)
    Variable("mass", "parameter", "kg", "Vehicle mass m", _PAPER.mass),
    Variable("length", "parameter", "m", "Hull length L (ellipsoid semi-axis L/2)", _PAPER.length),
    Variable("beam", "parameter", "m", "Hull beam B (semi-axis B/2)", _PAPER.beam),
    Variable("draft", "parameter", "m", "Hull draft D (semi-axis D/2)", _PAPER.draft),
    Variable("rho", "parameter", "kg/m3", "Water density", _PAPER.rho),
    Variable("g", "parameter", "m/s2", "Gravitational acceleration", _PAPER.g),
    Variable("r_cm", "parameter", "m", "Centre of mass below the centre of buoyancy", _PAPER.r_cm),
    Variable("r_sp", "parameter", "m", "Stern-plane moment arm behind the centre of buoyancy",
             _PAPER.r_sp),
    Variable("cd0", "parameter", "1", "Parasite drag coefficient C_D0 (frontal area)", _PAPER.cd0),
    Variable("cd1", "parameter", "1", "Induced drag coefficient C_D1, per rad^2", _PAPER.cd1),
    Variable("cl_alpha", "parameter", "1", "Lift-curve slope C_L_alpha, per rad", _PAPER.cl_alpha),
    Variable("roll_damping", "parameter", "N.m.s", "Linear roll damping", _PAPER.roll_damping),
    Variable("pitch_damping", "parameter", "N.m.s", "Linear pitch damping", _PAPER.pitch_damping),
    Variable("yaw_damping", "parameter", "N.m.s", "Linear yaw damping", _PAPER.yaw_damping),
    Variable("fin_moment_limit", "parameter", "N.m", "Saturation of the stern-plane moments",
             _PAPER.fin_moment_limit),
    # initial state
    Variable("x0", "parameter", "m", "Initial North position", 0.0),
    Variable("y0", "parameter", "m", "Initial East position", 0.0),
    Variable("z0", "parameter", "m", "Initial depth (> 0)", 12.0),
    Variable("phi0", "parameter", "rad", "Initial roll angle", 0.0),
    Variable("theta0", "parameter", "rad", "Initial pitch angle", 0.0),
    Variable("psi0", "parameter", "rad", "Initial yaw angle", 0.0),
    Variable("u0", "parameter", "m/s", "Initial surge velocity", 0.0),
    Variable("v0", "parameter", "m/s", "Initial sway velocity", 0.0),
    Variable("w0", "parameter", "m/s", "Initial heave velocity", 0.0),
    Variable("p0", "parameter", "rad/s", "Initial roll rate", 0.0),
    Variable("q0", "parameter", "rad/s", "Initial pitch rate", 0.0),
    Variable("r0", "parameter", "rad/s", "Initial yaw rate", 0.0),
    # numerics
    Variable("max_step", "parameter", "s",
             "Largest internal RK4 step; a communication step h is split into ceil(h/max_step) "
             "equal substeps", 0.01),
)

_VEHICLE_FIELDS = ("mass", "length", "beam", "draft", "rho", "g", "r_cm", "r_sp", "cd0", "cd1",
                   "cl_alpha", "roll_damping", "pitch_damping", "yaw_damping", "fin_moment_limit")


class UnderwaterVehicle(Fmi2Slave):
    """The Battista-Woolsey vehicle in a seaway (outputs in NED and body axes)."""

    VARIABLES = VARIABLES
    description = "Underwater vehicle in ocean waves (Battista & Woolsey), uvwaves plant"
    author = "uvwaves"
    start_time = 0.0

    def _make_seaway(self):
        model = require_choice("wave_model", int(self.wave_model), (CALM, REGULAR,
                                                                     PIERSON_MOSKOWITZ, JONSWAP))
        depth = require_nonnegative("water_depth", self.water_depth)
        depth = math.inf if depth == 0.0 else depth
        common = dict(water_depth=depth, gravity=self.g)
        if model == CALM:
            return Seaway.calm(**common)
        if model == REGULAR:
            return Seaway.regular(self.wave_amplitude, self.wave_frequency, self.wave_phase,
                                  self.wave_heading, **common)
        spectral = dict(n_waves=self.n_waves, omega_min=self.omega_min, omega_max=self.omega_max,
                        seed=self.seed, heading=self.wave_heading,
                        spreading_exponent=self.spreading_exponent, **common)
        if model == PIERSON_MOSKOWITZ:
            return Seaway.pierson_moskowitz(self.wind_speed, **spectral)
        return Seaway.jonswap(self.significant_wave_height, self.peak_period, self.jonswap_gamma,
                              **spectral)

    def _build(self, seaway):
        self.vehicle = VehicleParameters(**{name: float(getattr(self, name))
                                            for name in _VEHICLE_FIELDS})
        self.model = VehicleModel.from_parameters(self.vehicle)
        self.seaway = seaway
        self.max_step_value = require_positive("max_step", self.max_step)

    def initialize_model(self):
        self._build(self._make_seaway())
        require_positive("z0", self.z0)
        self.state = initial_state((self.x0, self.y0, self.z0), (self.phi0, self.theta0, self.psi0),
                                   (self.u0, self.v0, self.w0, self.p0, self.q0, self.r0))
        self.time = self.start_time
        clearance = self.model.hull_clearance(self.state, self.seaway, self.time)
        if clearance < 0.0:
            raise ValueError(f"parameter 'z0' = {self.z0!r} is not allowed: the hull starts "
                             f"{-clearance:.3g} m above the free surface")
        self._update_outputs()

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time)

    def _update_outputs(self):
        state = self.state
        rotation = rotation_matrix(state[3:7])
        self.x, self.y, self.z = (float(value) for value in state[0:3])
        self.phi, self.theta, self.psi = euler_from_rotation(rotation)
        self.u, self.v, self.w, self.p, self.q, self.r = (float(value) for value in state[7:13])
        flow_velocity, gradient, acceleration = self.seaway.kinematics(state[0:3], self.time)
        flow, _, flow_rate = self.model.flow_in_body(rotation, state[7:10], state[10:13],
                                                     flow_velocity, gradient, acceleration)
        self.flow_u, self.flow_v, self.flow_w = (float(value) for value in flow)
        self.flow_du, self.flow_dv, self.flow_dw = (float(value) for value in flow_rate)
        self.wave_elevation = float(self.seaway.elevation(self.x, self.y, self.time))

    def advance(self, time, step):
        bad = self.nonfinite_inputs()
        if bad:
            listing = ", ".join(f"'{name}' = {value!r}" for name, value in bad)
            return f"doStep at t = {time!r} s refused: input {listing} is not finite"
        if not (step > 0.0 and math.isfinite(step)):
            return f"doStep at t = {time!r} s refused: step size {step!r} must be > 0"
        control = (self.thrust, self.fin_pitch_moment, self.fin_yaw_moment)
        substeps = max(1, math.ceil(step / self.max_step_value - 1e-9))
        substep = step / substeps
        model, seaway = self.model, self.seaway

        def derivative(t, s):
            return model.derivative(t, s, seaway, control)

        state = self.state
        for j in range(substeps):
            state = rk4_step(derivative, time + j * substep, state, substep)
        end = time + step
        if not np.all(np.isfinite(state)):
            return f"doStep from t = {time!r} s to {end!r} s refused: the state became non-finite"
        clearance = model.hull_clearance(state, seaway, end)
        if clearance < 0.0:
            return (f"doStep from t = {time!r} s to {end!r} s refused: the vehicle broached "
                    f"(hull {-clearance:.3g} m above the free surface at x = {state[0]:.3f} m, "
                    f"y = {state[1]:.3f} m)")
        self.state, self.time = state, end
        self._update_outputs()
        return None

    def internal_state(self):
        seaway = self.seaway
        return {
            "state": self.state.tolist(), "time": self.time,
            "seaway": {"amplitude": seaway.amplitude.tolist(),
                       "frequency": seaway.frequency.tolist(),
                       "phase": seaway.phase.tolist(), "heading": seaway.heading.tolist(),
                       "water_depth": seaway.water_depth, "gravity": seaway.gravity},
        }

    def restore_internal_state(self, state):
        wave = state["seaway"]
        self._build(Seaway(wave["amplitude"], wave["frequency"], wave["phase"], wave["heading"],
                           wave["water_depth"], wave["gravity"]))
        self.state = np.array(state["state"], dtype=float)
        self.time = state["time"]
