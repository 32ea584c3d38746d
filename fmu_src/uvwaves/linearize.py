"""Trim and linearization of the plant: the model a control design starts from.

:func:`find_trim` solves for steady, straight and level flight at a given
thrust (a root solve for surge and heave speed, pitch and the stern planes'
pitch moment); :func:`linearize` differentiates the plant's equations of
motion (the compiled kernel of eq. 3, or the reference without numba) about
it by central differences. The state is the 12-vector

    (x, y, z, phi, theta, psi, u, v, w, p, q, r)

(NED position [m], ZYX Euler angles [rad], body velocity [m/s, rad/s]), the
inputs are ``(thrust [N], fin_pitch_moment [N m], fin_yaw_moment [N m])``
and the disturbances a uniform background flow at the CB,
``(flow_north, flow_down [m/s], flow_north_rate, flow_down_rate [m/s^2])``:
the horizontal and vertical wave velocity and local acceleration a seaway
imposes (for a vehicle small against the wavelength).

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
from .fastpath import COMPILED, FastPlant
from .validation import require_finite, require_positive
from .vehicle import Vehicle, VehicleParameters
from .waves import Seaway

__all__ = ["STATE_NAMES", "INPUT_NAMES", "DISTURBANCE_NAMES", "Trim", "LinearModel",
           "find_trim", "linearize", "name_modes", "vehicle_model"]

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
INPUT_NAMES = ("thrust", "fin_pitch_moment", "fin_yaw_moment")
DISTURBANCE_NAMES = ("flow_north", "flow_down", "flow_north_rate", "flow_down_rate")
#: Scale of each state, input and disturbance for the difference steps.
_STATE_SCALE = np.array((1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1))
_STEP = np.finfo(float).eps ** (1.0 / 3.0)


def vehicle_model(vehicle=None):
    """The VehicleModel of a Vehicle, VehicleParameters or vehicle file (default: the paper's)."""
    if vehicle is None:
        vehicle = VehicleParameters()
    if isinstance(vehicle, VehicleParameters):
        vehicle = vehicle.vehicle()
    if not isinstance(vehicle, Vehicle):
        from .vehicle_file import load_vehicle
        vehicle = load_vehicle(vehicle)
    return VehicleModel.from_vehicle(vehicle)


class _Plant:
    """The 12-state right-hand side f(x, u, d) of the plant model."""

    def __init__(self, model):
        self.model = model
        self.fast = FastPlant(model, Seaway.calm()) if COMPILED else None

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


@dataclasses.dataclass(frozen=True)
class Trim:
    """Steady, straight and level flight: the state (12) and inputs (3) there."""

    state: np.ndarray
    inputs: np.ndarray

    @property
    def speed(self):
        """Speed through the water [m/s]."""
        return float(math.hypot(self.state[6], self.state[8]))

    def as_dict(self):
        return {**dict(zip(STATE_NAMES, map(float, self.state))),
                **dict(zip(INPUT_NAMES, map(float, self.inputs)))}


def find_trim(vehicle=None, thrust=50.0, depth=10.0, heading=0.0):
    """The trim of a vehicle at ``thrust`` [N], ``depth`` [m] and ``heading`` [rad].

    Solves ``u_dot = w_dot = q_dot = 0`` and ``z_dot = 0`` for ``u``, ``w``,
    ``theta`` and the stern planes' pitch moment (roll, sway, the rates and
    the yaw moment zero); raises ValueError when no trim is found (a vehicle
    too heavy for its lift, say).
    """
    return _solve_trim(_Plant(vehicle_model(vehicle)), thrust, depth, heading)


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
    return Trim(state, np.array((thrust, solution.x[3], 0.0)))


@dataclasses.dataclass(frozen=True)
class LinearModel:
    """``x' = A dx + B du + E dd``, ``y = C dx + D du`` about a trim.

    ``dx``, ``du``, ``dd`` are deviations from the trim (states
    :data:`STATE_NAMES`, inputs :data:`INPUT_NAMES`, disturbances
    :data:`DISTURBANCE_NAMES`); the outputs are the states.
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    D: np.ndarray
    trim: Trim

    def eigenvalues(self):
        """Open-loop eigenvalues [1/s], sorted by real part."""
        values = np.linalg.eigvals(self.A)
        return values[np.lexsort((values.imag, values.real))]

    def statespace(self, with_disturbances=False):
        """The model as a ``control.StateSpace`` (python-control, the ``control``
        extra); with the disturbances as extra inputs after the commands."""
        import control
        inputs = INPUT_NAMES + (DISTURBANCE_NAMES if with_disturbances else ())
        B = np.hstack((self.B, self.E)) if with_disturbances else self.B
        D = np.hstack((self.D, np.zeros((12, 4)))) if with_disturbances else self.D
        return control.ss(self.A, B, self.C, D, inputs=list(inputs), outputs=list(STATE_NAMES),
                          states=list(STATE_NAMES))


def linearize(vehicle=None, trim=None, thrust=50.0, step=_STEP):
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

    Returns
    -------
    LinearModel
    """
    plant = _Plant(vehicle_model(vehicle))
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
    return LinearModel(A, B, E, np.eye(12), np.zeros((12, 3)), trim)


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
    as in the difference steps); the causes are those of a finless,
    bottom-heavy, neutrally buoyant hull in straight flight.
    """
    values, vectors = np.linalg.eig(linear.A)
    free = iter(_free_states(linear.A, tolerance))
    modes = []
    for value, vector in zip(values, vectors.T):
        weight = dict(zip(STATE_NAMES, np.abs(vector) / _STATE_SCALE))
        if abs(value) < tolerance:
            # a zero eigenvalue per free state (the eigenvectors of the repeated
            # root do not tell them apart: heading feeds the East position)
            mode = next(free, "free")
            cause = _MARGINAL.get(mode, "a state nothing restores")
        else:
            longitudinal = sum(weight[s] for s in _LONGITUDINAL)
            lateral = sum(weight[s] for s in _LATERAL)
            mode, cause = _classify(value, weight, longitudinal >= lateral)
        stability = ("marginal" if abs(value.real) < tolerance else
                     "unstable" if value.real > 0 else "stable")
        modes.append({"eigenvalue": complex(value), "mode": mode, "cause": cause,
                      "stability": stability})
    return sorted(modes, key=lambda m: (-m["eigenvalue"].real, m["eigenvalue"].imag))


def _free_states(A, tolerance):
    """The states no other state depends on but through free states: each adds
    a zero eigenvalue (A is block triangular in them)."""
    free = []
    changed = True
    while changed:
        changed = False
        for j, name in enumerate(STATE_NAMES):
            others = [i for i, other in enumerate(STATE_NAMES) if other not in free]
            if name not in free and np.all(np.abs(A[others, j]) < tolerance * max(
                    1.0, np.max(np.abs(A)))):
                free.append(name)
                changed = True
    return [name for name in STATE_NAMES if name in free]


def _classify(value, weight, longitudinal):
    if longitudinal:
        if weight["u"] > max(weight["w"], weight["q"], weight["theta"]):
            return "surge", "the drag on the surge speed"
        if value.real > 0 and abs(value.imag) < 1e-9:
            if value.real > 0.5:
                return ("pitch-heave divergence", "the Munk moment (m33 - m11) u w of the finless "
                        "hull outweighs the bottom-heaviness restoring moment")
            return ("slow pitch divergence", "the bottom-heaviness moment, balanced by the Munk "
                    "moment of the heave velocity it calls for, turns the pitch slowly away "
                    "(none without bottom-heaviness)")
        return "pitch-heave", "pitch and heave damped by lift, drag and the pitch damping"
    if abs(value.imag) > 1e-9 and weight["p"] + weight["phi"] > weight["r"] + weight["v"]:
        return "roll pendulum", "the bottom-heaviness restoring moment, lightly damped"
    if value.real > 0 and abs(value.imag) < 1e-9:
        return ("yaw-sway divergence", "the Munk moment (m22 - m11) u v of the finless hull, "
                "with no restoring moment in yaw")
    return "yaw-sway", "yaw and sway damped by the side force and the yaw damping"
