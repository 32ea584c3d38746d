"""Trim and linearization of the plant: the model a control design starts from.

:func:`find_trim` solves for steady, straight and level flight at a given
thrust (a root solve for surge and heave speed, pitch and the stern planes'
pitch moment); :func:`linearize` differentiates the plant's equations of
motion (the compiled kernel of eq. 3, or the reference without numba) about
it by central differences. The state is the 12-vector

    (x, y, z, phi, theta, psi, u, v, w, p, q, r)

(NED position [m], ZYX Euler angles [rad], body velocity [m/s, rad/s]), the
inputs are ``(thrust [N], fin_pitch_moment [N m], fin_yaw_moment [N m])``
(with ``fin_input`` "angles": ``(thrust, stern_plane_angle [rad],
rudder_angle [rad])``, the fins' lift and damping in the model)
and the disturbances a uniform background flow at the CB,
``(flow_north, flow_down [m/s], flow_north_rate, flow_down_rate [m/s^2])``:
the horizontal and vertical wave velocity and local acceleration a seaway
imposes (for a vehicle small against the wavelength). :func:`with_actuators`
adds the fin servos' states to a model of fin angles, its inputs the moment
commands through the Actuators FMU's allocation (docs/theory.rst §15).

Step size: central differences err by ``h^2 f'''/6`` (truncation) plus
``eps |f| / h`` (rounding); with the states and inputs scaled to order one,
``h = eps^(1/3) ~ 6e-6`` balances the two at about 1e-10 relative, far below
what a design needs (the tests check against ``h/4``).
"""

import dataclasses
import math

import numpy as np
from scipy.optimize import root

from .attitude import euler_rates, quaternion_from_euler
from .dynamics import VehicleModel
from .fastpath import NUMBA, FastPlant
from .fins import allocate
from .kernel.abi import FIN_INPUT_VARIABLES
from .validation import require_finite, require_positive
from .vehicle import Vehicle, VehicleParameters
from .waves import Seaway

__all__ = ["STATE_NAMES", "INPUT_NAMES", "ANGLE_INPUT_NAMES", "SERVO_STATE_NAMES",
           "DISTURBANCE_NAMES", "Trim", "LinearModel", "find_trim", "linearize", "with_actuators",
           "name_modes", "vehicle_model"]

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
INPUT_NAMES = ("thrust", "fin_pitch_moment", "fin_yaw_moment")
#: The inputs of a plant that takes fin angles (fin_input "angles").
ANGLE_INPUT_NAMES = ("thrust",) + FIN_INPUT_VARIABLES[1]
#: The fin servos' states :func:`with_actuators` adds (the angles reached).
SERVO_STATE_NAMES = FIN_INPUT_VARIABLES[1]
DISTURBANCE_NAMES = ("flow_north", "flow_down", "flow_north_rate", "flow_down_rate")
#: Scale of each state, input and disturbance for the difference steps.
_STATE_SCALE = np.array((1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1))
_STEP = np.finfo(float).eps ** (1.0 / 3.0)


def vehicle_model(vehicle=None, fin_input="moments"):
    """The VehicleModel of a Vehicle, VehicleParameters or vehicle file (default:
    the paper's), its fins taking ``fin_input`` ("moments" or "angles")."""
    if vehicle is None:
        vehicle = VehicleParameters()
    if isinstance(vehicle, VehicleParameters):
        vehicle = vehicle.vehicle()
    if not isinstance(vehicle, Vehicle):
        from .vehicle_file import load_vehicle
        vehicle = load_vehicle(vehicle)
    return VehicleModel.from_vehicle(vehicle, fin_input=fin_input)


class _Plant:
    """The 12-state right-hand side f(x, u, d) of the plant model."""

    def __init__(self, model):
        self.model = model
        self.fast = FastPlant(model, Seaway.calm()) if NUMBA else None

    def __call__(self, x, u, d=(0.0, 0.0, 0.0, 0.0)):
        phi, theta, psi = x[3:6]
        state = np.concatenate((x[0:3], quaternion_from_euler(phi, theta, psi), x[6:12]))
        flow = (d[0], 0.0, d[1], d[2], 0.0, d[3]) + (0.0,) * 7
        if self.fast is not None:
            rates = self.fast.derivative_in_flow(state, u, flow)
        else:
            rates = self.model.derivative(0.0, state, _UniformFlow(flow), tuple(u))
        return np.concatenate((rates[0:3], euler_rates(phi, theta, *x[9:12]), rates[7:13]))


class _UniformFlow:
    """A flow uniform in space, as the reference model reads a seaway."""

    def __init__(self, flow):
        self.velocity, self.acceleration = np.array(flow[0:3]), np.array(flow[3:6])

    def kinematics(self, position, t):
        return self.velocity, np.zeros((3, 3)), self.acceleration

    def elevation(self, x, y, t):
        return 0.0

    # a flat surface at z = 0 (uvwaves.hydrostatics)
    highest_crest = steepest_slope = 0.0

    def surface(self, x, y, t):
        return 0.0, 0.0, 0.0

    def surface_motion(self, x, y, t):   # still: it does not rise (near_surface)
        return 0.0, 0.0, 0.0, 0.0


@dataclasses.dataclass(frozen=True)
class Trim:
    """Steady, straight and level flight: the state (12) and inputs (3) there,
    the inputs named by ``input_names``."""

    state: np.ndarray
    inputs: np.ndarray
    input_names: tuple = INPUT_NAMES

    @property
    def speed(self):
        """Speed through the water [m/s]."""
        return float(math.hypot(self.state[6], self.state[8]))

    def as_dict(self):
        return {**dict(zip(STATE_NAMES, map(float, self.state))),
                **dict(zip(self.input_names, map(float, self.inputs)))}


def find_trim(vehicle=None, thrust=50.0, depth=10.0, heading=0.0, fin_input="moments"):
    """The trim of a vehicle at ``thrust`` [N], ``depth`` [m] and ``heading`` [rad].

    Solves ``u_dot = w_dot = q_dot = 0`` and ``z_dot = 0`` for ``u``, ``w``,
    ``theta`` and the stern planes' pitch moment (or, with ``fin_input``
    "angles", their angle; roll, sway, the rates and the yaw input zero);
    raises ValueError when no trim is found (a vehicle too heavy for its
    lift, say).
    """
    return _solve_trim(_Plant(vehicle_model(vehicle, fin_input)), thrust, depth, heading)


def _solve_trim(plant, thrust, depth, heading):
    thrust = require_positive("thrust", thrust)
    depth, heading = require_finite("depth", depth), require_finite("heading", heading)
    drag_speed = math.sqrt(thrust / max(plant.model.drag_scale * plant.model.cd0, 1e-12))

    def state_of(unknowns):
        u, w, theta, _ = unknowns
        return np.array((0.0, 0.0, depth, 0.0, theta, heading, u, 0.0, w, 0.0, 0.0, 0.0))

    def residual(unknowns):
        rates = plant(state_of(unknowns), (thrust, unknowns[3], 0.0))
        return (rates[6], rates[8], rates[10], rates[2])

    solution = root(residual, (drag_speed, 0.0, 0.0, 0.0), method="hybr", tol=1e-14)
    state = state_of(solution.x)
    if not solution.success or np.max(np.abs(residual(solution.x))) > 1e-9:
        raise ValueError(f"parameter 'thrust' = {thrust!r} is not allowed: no steady level "
                         f"flight found ({solution.message})")
    names = ANGLE_INPUT_NAMES if plant.model.fin_input == "angles" else INPUT_NAMES
    return Trim(state, np.array((thrust, solution.x[3], 0.0)), names)


@dataclasses.dataclass(frozen=True)
class LinearModel:
    """``x' = A dx + B du + E dd``, ``y = C dx + D du`` about a trim.

    ``dx``, ``du``, ``dd`` are deviations from the trim (states
    ``state_names``: :data:`STATE_NAMES`, then :data:`SERVO_STATE_NAMES` for a
    model :func:`with_actuators`; inputs ``input_names``; disturbances
    :data:`DISTURBANCE_NAMES`); the outputs are the states.
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    D: np.ndarray
    trim: Trim
    state_names: tuple = STATE_NAMES
    input_names: tuple = INPUT_NAMES

    def eigenvalues(self):
        """Open-loop eigenvalues [1/s], sorted by real part."""
        values = np.linalg.eigvals(self.A)
        return values[np.lexsort((values.imag, values.real))]

    def statespace(self, with_disturbances=False):
        """The model as a ``control.StateSpace`` (python-control, the ``control``
        extra); with the disturbances as extra inputs after the commands."""
        import control
        inputs = self.input_names + (DISTURBANCE_NAMES if with_disturbances else ())
        B = np.hstack((self.B, self.E)) if with_disturbances else self.B
        D = np.hstack((self.D, np.zeros((len(self.A), 4)))) if with_disturbances else self.D
        return control.ss(self.A, B, self.C, D, inputs=list(inputs),
                          outputs=list(self.state_names), states=list(self.state_names))


def linearize(vehicle=None, trim=None, thrust=50.0, step=_STEP, fin_input="moments"):
    """The plant linearized about ``trim`` (default: :func:`find_trim` at ``thrust``).

    Parameters
    ----------
    vehicle : Vehicle, VehicleParameters or vehicle file, optional
        Default: the paper's vehicle.
    trim : Trim, optional
    thrust : float
        [N], for the default trim.
    step : float
        Relative central-difference step (see the module notes).
    fin_input : {"moments", "angles"}
        What the fins take (:class:`~uvwaves.dynamics.VehicleModel`).

    Returns
    -------
    LinearModel
    """
    plant = _Plant(vehicle_model(vehicle, fin_input))
    trim = _solve_trim(plant, thrust, 10.0, 0.0) if trim is None else trim
    x0, u0, d0 = trim.state, trim.inputs, np.zeros(4)
    input_scale = np.maximum(np.abs(u0), 1.0)

    def jacobian(function, point, scale):
        columns = []
        for i in range(len(point)):
            h = step * scale[i]
            plus, minus = point.copy(), point.copy()
            plus[i] += h
            minus[i] -= h
            columns.append((function(plus) - function(minus)) / (2.0 * h))
        return np.array(columns).T

    A = jacobian(lambda x: plant(x, u0, d0), x0, _STATE_SCALE)
    B = jacobian(lambda u: plant(x0, u, d0), u0.astype(float), input_scale)
    E = jacobian(lambda d: plant(x0, u0, d), d0, np.ones(4))
    names = ANGLE_INPUT_NAMES if fin_input == "angles" else INPUT_NAMES
    return LinearModel(A, B, E, np.eye(12), np.zeros((12, 3)), trim, STATE_NAMES, names)


def with_actuators(linear, settings):
    """A model of fin angles (``linearize(..., fin_input="angles")``) with the
    Actuators FMU in front: its inputs the moment commands, allocated to fin
    angles at the trim speed, ``delta_c = tau / (x_f k u0^2)``
    (:func:`uvwaves.fins.allocate`), and each fin's servo a state,
    ``d delta / dt = (delta_c - delta) / T`` (the rate and angle limits are
    not linear: the model holds while they are not reached). With T = 0 the
    angles are the allocated ones and no state is added. The thrust passes
    as it is (the laws hold it constant).

    Parameters
    ----------
    linear : LinearModel
        Of fin angles, inputs :data:`ANGLE_INPUT_NAMES`.
    settings : uvwaves.actuators.ActuatorSettings

    Returns
    -------
    LinearModel
        States ``STATE_NAMES + SERVO_STATE_NAMES`` (or STATE_NAMES for T = 0),
        inputs :data:`INPUT_NAMES`.
    """
    if linear.input_names != ANGLE_INPUT_NAMES:
        raise ValueError("parameter 'linear' is not allowed: must be a model of fin angles "
                         "(linearize(..., fin_input=\"angles\"))")
    speed_sq = max(abs(float(linear.trim.state[6])), settings.allocation_min_speed) ** 2
    per_moment, _ = allocate(1.0, 0.0, speed_sq, speed_sq, settings.lift_scale,
                             settings.fin_position)
    allocation = np.diag((1.0, per_moment, per_moment))    # thrust, then the two fins
    trim = Trim(linear.trim.state, linear.trim.inputs / np.diag(allocation), INPUT_NAMES)
    tau = settings.fin_time_constant
    if tau == 0.0:
        n = len(linear.A)
        return LinearModel(linear.A, linear.B @ allocation, linear.E, np.eye(n),
                           np.zeros((n, 3)), trim, linear.state_names, INPUT_NAMES)
    n = len(linear.A)
    A = np.zeros((n + 2, n + 2))
    A[:n, :n] = linear.A
    A[:n, n:] = linear.B[:, 1:3]            # the angles reached act on the plant
    A[n:, n:] = -np.eye(2) / tau            # the servos' lag
    B = np.zeros((n + 2, 3))
    B[:n, 0] = linear.B[:, 0]               # the thrust, at once
    B[n:, 1:3] = np.eye(2) * per_moment / tau
    E = np.vstack((linear.E, np.zeros((2, linear.E.shape[1]))))
    return LinearModel(A, B, E, np.eye(n + 2), np.zeros((n + 2, 3)), trim,
                       linear.state_names + SERVO_STATE_NAMES, INPUT_NAMES)


_LONGITUDINAL = ("theta", "u", "w", "q")
_LATERAL = ("phi", "psi", "v", "p", "r")
_MARGINAL = {
    "x": "North position: nothing in calm water depends on where the vehicle is",
    "y": "East position: nothing in calm water depends on where the vehicle is",
    "z": "depth: neutrally buoyant, no force depends on depth",
    "psi": "heading: no moment restores the yaw angle",
}


def name_modes(linear, tolerance=1e-7):
    """Each open- (or closed-) loop eigenvalue of ``linear.A`` with the mode it
    belongs to and its physical cause: a list of dicts (eigenvalue, mode,
    cause, stability "stable", "marginal" or "unstable"), least stable first.

    The mode is read off the eigenvector's largest entries (each state scaled
    as in the difference steps); the causes are those of a bottom-heavy,
    neutrally buoyant hull in straight flight, finless (the paper's moment
    input) or with the fins' lift (a model of fin angles, or with actuators).
    """
    values, vectors = np.linalg.eig(linear.A)
    names = linear.state_names
    scale = _scale(names)
    finned = SERVO_STATE_NAMES[0] in linear.input_names + names
    free = iter(_free_states(linear.A, names, tolerance))
    modes = []
    for value, vector in zip(values, vectors.T):
        weight = dict(zip(names, np.abs(vector) / scale))
        servo = sum(weight.get(name, 0.0) for name in SERVO_STATE_NAMES)
        if abs(value) < tolerance:
            # a zero eigenvalue per free state (the eigenvectors of the repeated
            # root do not tell them apart: heading feeds the East position)
            mode = next(free, "free")
            cause = _MARGINAL.get(mode, "a state nothing restores")
        elif servo > max(weight[name] for name in names if name not in SERVO_STATE_NAMES):
            mode, cause = "fin servo", "the servos' first-order lag (fin_time_constant)"
        else:
            longitudinal = sum(weight[s] for s in _LONGITUDINAL)
            lateral = sum(weight[s] for s in _LATERAL)
            mode, cause = _classify(value, weight, longitudinal >= lateral, finned)
        stability = ("marginal" if abs(value.real) < tolerance else
                     "unstable" if value.real > 0 else "stable")
        modes.append({"eigenvalue": complex(value), "mode": mode, "cause": cause,
                      "stability": stability})
    return sorted(modes, key=lambda m: (-m["eigenvalue"].real, m["eigenvalue"].imag))


def _scale(names):
    """The scale of each state (the servo angles' as the attitude's)."""
    return np.array([_STATE_SCALE[STATE_NAMES.index(name)] if name in STATE_NAMES else 0.1
                     for name in names])


def _free_states(A, names, tolerance):
    """The states no other state depends on but through free states: each adds
    a zero eigenvalue (A is block triangular in them)."""
    free = []
    changed = True
    while changed:
        changed = False
        for j, name in enumerate(names):
            others = [i for i, other in enumerate(names) if other not in free]
            if name not in free and np.all(np.abs(A[others, j]) < tolerance * max(
                    1.0, np.max(np.abs(A)))):
                free.append(name)
                changed = True
    return [name for name in names if name in free]


def _classify(value, weight, longitudinal, finned):
    hull = ("of the hull, beyond what the fins' lift restores" if finned else
            "of the finless hull")
    if longitudinal:
        if weight["u"] > max(weight["w"], weight["q"], weight["theta"]):
            return "surge", "the drag on the surge speed"
        if value.real > 0 and abs(value.imag) < 1e-9:
            if value.real > 0.5:
                return ("pitch-heave divergence", f"the Munk moment (m33 - m11) u w {hull} "
                        "outweighs the bottom-heaviness restoring moment")
            return ("slow pitch divergence", "the bottom-heaviness moment, balanced by the Munk "
                    "moment of the heave velocity it calls for, turns the pitch slowly away "
                    "(none without bottom-heaviness)")
        if value.real > 0:
            return ("pitch-heave oscillation", f"the Munk moment (m33 - m11) u w {hull}, "
                    "against the bottom-heaviness: an oscillation that grows")
        return "pitch-heave", ("pitch and heave damped by lift, drag and the pitch damping"
                               + (", the fins' lift" if finned else ""))
    if abs(value.imag) > 1e-9 and weight["p"] + weight["phi"] > weight["r"] + weight["v"]:
        return "roll pendulum", "the bottom-heaviness restoring moment, lightly damped"
    if value.real > 0 and abs(value.imag) < 1e-9:
        return ("yaw-sway divergence", f"the Munk moment (m22 - m11) u v {hull}, with no "
                "restoring moment in yaw")
    return "yaw-sway", ("yaw and sway damped by the side force and the yaw damping"
                        + (", the fins' lift" if finned else ""))
