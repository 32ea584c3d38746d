"""In-process simulation of vehicle, seaway and controller (no FMI).

:func:`simulate` is the monolithic reference against which co-simulations
are checked: the same :class:`~uvwaves.dynamics.VehicleModel`, integrated by
fixed-step RK4, with the controller either evaluated continuously (at every
RK4 stage) or sampled and held like a co-simulation master does.
"""

import dataclasses
import functools

import numpy as np

from .attitude import euler_from_quaternion
from .control import ControlLaw, DepthHeadingPD
from .dynamics import STATE_OUTPUT_NAMES, VehicleModel, initial_state as make_initial_state, rk4_step
from .dynamics import WAVE_FORCINGS
from .fastpath import NUMBA, FastLaw, FastPlant, ensure_compiled, simulate_compiled
from .fins import FIN_INPUTS
from .kernel.abi import INIT_OK, INIT_START_REFUSALS
from .plant import InitialConditions, PlantOptions
from .vehicle import Vehicle, VehicleParameters
from .validation import require_finite, require_integer, require_positive
from .waves import CALM, Seaway, SeawayParameters

__all__ = ["SimulationResult", "SimulationError", "simulate"]

#: Why a run stops when the vehicle is thrown clear of the sea.
OUT_OF_WATER = "vehicle left the water (all of the hull above the free surface) at t = {t:.6g} s"
STATE_NAMES = ("x", "y", "z", "q0", "q1", "q2", "q3", "u", "v", "w", "p", "q", "r")


@dataclasses.dataclass
class SimulationResult:
    """Time series of a simulation.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times [s].
    state : ndarray, shape (n, 13)
        ``(x, y, z, q0..q3, u, v, w, p, q, r)`` at each sample.
    control : ndarray, shape (n, 3)
        ``(thrust [N], fin_pitch_moment [N m], fin_yaw_moment [N m])`` as
        commanded at each sample (before the plant's saturation).
    status : str
        ``"ok"``, or why the run stopped early.
    """

    time: np.ndarray
    state: np.ndarray
    control: np.ndarray
    status: str = "ok"

    def __getattr__(self, name):
        if name in STATE_NAMES:
            return self.state[:, STATE_NAMES.index(name)]
        raise AttributeError(name)

    @functools.cached_property
    def euler(self):
        """ZYX Euler angles ``(phi, theta, psi)`` [rad], shape (n, 3)."""
        return np.array([euler_from_quaternion(q) for q in self.state[:, 3:7]])

    @property
    def phi(self):
        return self.euler[:, 0]

    @property
    def theta(self):
        return self.euler[:, 1]

    @property
    def psi(self):
        return self.euler[:, 2]


class SimulationError(RuntimeError):
    """A run that could not go on; ``result`` holds what was computed."""

    def __init__(self, message, result):
        super().__init__(message)
        self.result = result


def simulate(parameters=None, seaway=None, controller=None, duration=60.0, step=0.01,
             state0=None, inputs=None, control_period=None, record_every=1,
             start_time=0.0, check_surface=True, progress=None, reference=False, vehicle=None,
             wave_forcing="point", n_sections=16, fin_input="moments"):
    """Simulate the vehicle in a seaway under a controller, monolithically.

    Parameters
    ----------
    parameters : VehicleParameters, optional
        The paper's vehicle with these parameters (default: Table I).
    seaway : Seaway or SeawayParameters, optional
        The background flow (default: calm water), or the plant FMU's
        parameters of it (made under the vehicle's ``g``). Where the plant
        FMU's parameters say all of the vehicle (``parameters`` with its
        Python-only choices at their defaults) and of the seaway (these, or
        a seaway their :meth:`~uvwaves.waves.SeawayParameters.seaway` made
        under the vehicle's ``g``), the compiled kernel runs on the arrays
        the plant FMU's initialization makes
        (:meth:`~uvwaves.fastpath.FastPlant.from_parameters`); otherwise on
        arrays made from the objects. The two agree to the bit.
    controller : callable or None, optional
        Called with the plant outputs it names in its ``inputs`` attribute
        (``uvwaves.dynamics.OUTPUT_NAMES``; default ``z, phi, theta, psi,
        q, r``) as keyword arguments; returns ``(thrust, tau_theta,
        tau_psi)``. For example :class:`~uvwaves.control.DepthHeadingPD`
        (the default when ``inputs`` is not given either) or
        :class:`~uvwaves.control.DepthHeadingFeedforward`.
    duration : float
        Simulated time [s], > 0.
    step : float
        RK4 step [s], > 0; ``duration`` is covered in ``round(duration/step)``
        steps.
    state0 : array_like, shape (13,), optional
        Initial state (default: at rest, level, 12 m deep).
    inputs : tuple of 3 floats, optional
        Fixed ``(thrust, fin_pitch_moment, fin_yaw_moment)`` for an open-loop
        run; excludes ``controller``.
    control_period : float or None
        ``None`` evaluates the controller at every RK4 stage (continuous
        control). A multiple of ``step`` samples it at ``t0 + k
        control_period`` and holds it in between, as a co-simulation master
        with Gauss-Seidel ordering (controller first) does.
    record_every : int
        Record every n-th step.
    start_time : float
        ``t0`` [s].
    check_surface : bool
        Stop with :class:`SimulationError` when the hull leaves the water,
        all of it above the free surface
        (:meth:`~uvwaves.dynamics.VehicleModel.immersion`); a hull crossing
        the surface floats on its wetted part.
    progress : callable, optional
        Called as ``progress(steps_done, n_steps)`` as the run goes (after
        every step, or every 2000 steps on the compiled kernel), for progress
        bars on long runs.
    reference : bool
        Integrate the reference implementation of eq. (3)
        (:class:`~uvwaves.dynamics.VehicleModel`) step by step in Python.
        By default a run whose controller is one of :mod:`uvwaves.control`'s
        laws (or open loop) runs on the compiled kernel
        (:mod:`uvwaves.fastpath`; the same model, agreeing to about 1e-12),
        about 50 times faster; other controllers always take the reference
        path.
    vehicle : Vehicle, VehicleParameters, str or path, optional
        The vehicle instead of ``parameters``: a :class:`~uvwaves.vehicle.Vehicle`,
        parameters, or a vehicle file (:mod:`uvwaves.vehicle_file`).
    wave_forcing : {"point", "strip"}
        The paper's point model, or the strip model of the wave forcing in
        ``n_sections`` (:meth:`~uvwaves.dynamics.VehicleModel.strip_sections`).
    n_sections : int
        Strip model sections.
    fin_input : {"moments", "angles"}
        What the fins take (:class:`~uvwaves.dynamics.VehicleModel`): the
        paper's moments, or the stern-plane and rudder angles [rad] as the
        last two of ``inputs`` or of what ``controller`` returns (the laws of
        :mod:`uvwaves.control` command moments: they are refused here).

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        When the state stops being finite or the vehicle leaves the water; its
        ``result`` holds every sample computed before.
    """
    if vehicle is not None and parameters is not None:
        raise ValueError("parameters 'parameters' and 'vehicle' exclude each other: "
                         "give one of them")
    given = vehicle if vehicle is not None else \
        VehicleParameters() if parameters is None else parameters
    vehicle_parameters = given if isinstance(given, VehicleParameters) else None
    vehicle = _vehicle(given)
    if seaway is None:
        seaway = SeawayParameters(wave_model=CALM) if vehicle.g > 0 else Seaway.calm()
    if isinstance(seaway, SeawayParameters):
        seaway = seaway.seaway(vehicle.g)
    if inputs is not None and controller is not None:
        raise ValueError("parameters 'inputs' and 'controller' exclude each other: "
                         "give one of them")
    if inputs is None and controller is None:
        controller = DepthHeadingPD()
    duration = require_positive("duration", duration)
    step = require_positive("step", step)
    start_time = require_finite("start_time", start_time)
    record_every = require_integer("record_every", record_every, 1)
    n_steps = max(1, round(duration / step))
    hold_steps = None
    if control_period is not None and controller is not None:
        control_period = require_positive("control_period", control_period)
        hold_steps = round(control_period / step)
        if hold_steps < 1 or abs(hold_steps * step - control_period) > 1e-9 * control_period:
            raise ValueError(f"parameter 'control_period' = {control_period!r} is not "
                             f"allowed: must be a whole multiple of step = {step!r}")

    model = VehicleModel.from_vehicle(vehicle, wave_forcing, n_sections, fin_input)
    if model.fin_input == "angles" and isinstance(controller, ControlLaw):
        raise ValueError(f"parameter 'fin_input' = {fin_input!r} is not allowed with the "
                         f"controller {type(controller).__name__}: its commands are moments; "
                         "give open-loop inputs (angles) or a controller that returns angles")
    state = make_initial_state() if state0 is None else np.array(state0, dtype=float)
    if state.shape != (13,) or not np.all(np.isfinite(state)):
        raise ValueError(f"parameter 'state0' = {state0!r} is not allowed: "
                         "must be 13 finite numbers (X, q, nu)")

    if controller is not None:
        names = getattr(controller, "inputs", DepthHeadingPD.inputs)
        # The flow outputs cost a second seaway evaluation per RK4 stage: only
        # controllers that read them (feedforward) pay for it.
        with_flow = not set(names) <= set(STATE_OUTPUT_NAMES)

        def command(t, s):
            outputs = model.outputs(s, seaway, t, with_flow)
            return controller(**{name: outputs[name] for name in names})

    if not reference and NUMBA and (controller is None or FastLaw.supports(controller)):
        ensure_compiled("simulate")
        plant = _compiled_plant(model, seaway, vehicle_parameters, wave_forcing, n_sections,
                                fin_input)
        return _simulate_compiled(plant, controller, state, inputs, start_time, step,
                                  n_steps, hold_steps, record_every, check_surface, progress)

    held = inputs if inputs is not None else command(start_time, state)
    continuous = controller is not None and hold_steps is None

    if continuous:
        def derivative(t, s):
            return model.derivative(t, s, seaway, command(t, s))
    else:
        def derivative(t, s):
            return model.derivative(t, s, seaway, held)

    times, states, controls = [start_time], [state.copy()], [tuple(held)]

    def result(status):
        return SimulationResult(np.array(times), np.array(states), np.array(controls), status)

    for k in range(n_steps):
        t = start_time + k * step
        if hold_steps is not None and k % hold_steps == 0:
            held = command(t, state)
        state = rk4_step(derivative, t, state, step)
        t_next = start_time + (k + 1) * step
        if not np.all(np.isfinite(state)):
            raise SimulationError(f"state is no longer finite at t = {t_next:.6g} s",
                                  result(f"non-finite state at t = {t_next:.6g} s"))
        if check_surface and model.immersion(state, seaway, t_next) < 0.0:
            times.append(t_next)
            states.append(state.copy())
            controls.append(tuple(held))
            message = OUT_OF_WATER.format(t=t_next)
            raise SimulationError(message, result(message))
        if (k + 1) % record_every == 0 or k + 1 == n_steps:
            if continuous:
                held = command(t_next, state)
            times.append(t_next)
            states.append(state.copy())
            controls.append(tuple(held))
        if progress is not None:
            progress(k + 1, n_steps)
    return result("ok")


def _vehicle(vehicle):
    if isinstance(vehicle, VehicleParameters):
        return vehicle.vehicle()
    if isinstance(vehicle, Vehicle):
        return vehicle
    from .vehicle_file import load_vehicle   # a file: its reader only when one is given
    return load_vehicle(vehicle)


def _compiled_plant(model, seaway, vehicle_parameters, wave_forcing, n_sections, fin_input):
    """The compiled kernel's plant of ``model`` in ``seaway``: made as the plant
    FMU makes it, by the kernel's initialization, where the plant FMU's
    parameters say all of the vehicle (``vehicle_parameters``, its Python-only
    choices at their defaults) and the seaway (its ``parameters``, under the
    vehicle's ``g``); from the objects otherwise."""
    vehicle = None if vehicle_parameters is None else vehicle_parameters.parameters()
    if vehicle is None or seaway.parameters is None or seaway.gravity != vehicle["g"]:
        return FastPlant(model, seaway)
    strip = dict(n_sections=n_sections) if wave_forcing == "strip" else {}
    options = PlantOptions(wave_forcing=WAVE_FORCINGS.index(wave_forcing),
                           fin_input=FIN_INPUTS.index(fin_input), **strip)
    values = {**vehicle, **seaway.parameters.parameters(), **InitialConditions().parameters(),
              **options.parameters()}
    plant, _, outcome, report = FastPlant.from_parameters(values)
    # the start the initialization checks is the FMU's default, not this run's
    if outcome != INIT_OK and outcome not in INIT_START_REFUSALS:
        raise ValueError(FastPlant.refusal(outcome, report, values))
    return plant


def _simulate_compiled(plant, controller, state, inputs, start_time, step, n_steps,
                       hold_steps, record_every, check_surface, progress):
    times, states, controls, outcome, k = simulate_compiled(
        plant, controller, state, start_time, step, n_steps,
        inputs if inputs is not None else (0.0, 0.0, 0.0), hold_steps or 0, record_every,
        check_surface, progress)
    t_next = start_time + (k + 1) * step
    if outcome == 1:
        message = f"state is no longer finite at t = {t_next:.6g} s"
        raise SimulationError(message, SimulationResult(times, states, controls,
                                                        f"non-finite state at t = {t_next:.6g} s"))
    if outcome == 2:
        message = OUT_OF_WATER.format(t=t_next)
        raise SimulationError(message, SimulationResult(times, states, controls, message))
    return SimulationResult(times, states, controls, "ok")
