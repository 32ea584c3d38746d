"""Model-based controller design: LQR depth and heading control (python-control).

:func:`design_lqr` linearizes the plant about its trim at the given thrust
(:mod:`uvwaves.linearize`), keeps the states the stern planes act on
(:data:`~uvwaves.control.LQR_STATES`: all but the horizontal position, which
nothing in calm water depends on), and solves the continuous-time LQR
problem with python-control (the ``control`` extra) for the two fin moments.
The weights follow Bryson's rule: ``Q = diag(1 / largest_deviation^2)``,
``R = diag(1 / moment_limit^2)``, so each weight says how far a state may
stray before it costs as much as a saturated fin.
"""

import math

import numpy as np

from .control import LQR_STATES, DepthHeadingLQR
from .linearize import SERVO_STATE_NAMES, linearize, with_actuators

__all__ = ["LARGEST_DEVIATIONS", "ACTUATED_DEVIATIONS", "ACTUATED_INPUT_SCALE",
           "DEPTH_ERROR_LIMIT", "design_lqr"]

#: Bryson's rule: the deviation of each LQR state that costs as much as a
#: saturated moment [m, rad, m/s, rad/s]. Depth and heading are what the
#: controller is for (5 cm, 0.6 deg); pitch, heave and pitch rate are let
#: go where holding depth in a wave needs them; the surge speed is the
#: thrust's, not the fins'. Chosen on the paper's vehicle: the smallest RMS
#: depth error in the regular wave of a grid over the z, theta, w and q
#: weights, with the calm-water climb pitched less than 10 deg.
LARGEST_DEVIATIONS = {"z": 0.05, "phi": 0.5, "theta": 1.0, "psi": 0.01, "u": 10.0, "v": 0.5,
                      "w": 1.0, "p": 1.0, "q": 1.0, "r": 0.3}
#: Bryson's rule for a design through real actuators (``design_lqr(...,
#: actuators=...)``): the servos' rate limit cannot follow the wave rejection
#: the weights above ask for (the fins then sit at their rate limit 42 % of the
#: time and the heading runs away), so depth and heading weigh less and the
#: fin angles little. Chosen on the paper's vehicle through the servos of
#: scenarios/natural_seaway_actuators.toml: the smallest RMS depth error in
#: its natural seaway of a grid over the z, theta, w, q, r, psi and fin-angle
#: weights and the input scale (docs/guide "Designing a controller").
ACTUATED_DEVIATIONS = {**LARGEST_DEVIATIONS, "z": 0.5, "theta": 1.0, "psi": 1.0, "w": 1.0,
                       "q": 1.0, "r": 1.0, **{name: 2.0 for name in SERVO_STATE_NAMES}}
#: The fin moment that costs as much as those deviations, in a design through
#: real actuators [N m] (half the paper's saturation; from the same grid).
ACTUATED_INPUT_SCALE = 35.0
#: The depth error the law acts on at most [m] (DepthHeadingLQR.depth_error_limit).
DEPTH_ERROR_LIMIT = 0.2


def design_lqr(vehicle=None, thrust=50.0, depth_setpoint=10.0, heading_setpoint=math.radians(10.0),
               moment_limit=69.6, deviations=None, depth_error_limit=DEPTH_ERROR_LIMIT,
               actuators=None):
    """An LQR depth and heading controller for a vehicle at a thrust.

    Parameters
    ----------
    vehicle : Vehicle, VehicleParameters or vehicle file, optional
        Default: the paper's vehicle.
    thrust : float
        Constant thrust [N]; the trim is found at it.
    depth_setpoint, heading_setpoint : float
        [m], [rad].
    moment_limit : float
        Saturation of the fin moments [N m], also the input weight's scale.
    deviations : dict, optional
        Overrides of :data:`LARGEST_DEVIATIONS` (of :data:`ACTUATED_DEVIATIONS`
        with ``actuators``).
    depth_error_limit : float
        [m], see :class:`~uvwaves.control.DepthHeadingLQR`.
    actuators : uvwaves.actuators.ActuatorSettings, optional
        Design for fins as angles behind these actuators: on the plant of fin
        angles with the servos' states (:func:`~uvwaves.linearize.with_actuators`),
        weighted by :data:`ACTUATED_DEVIATIONS` and :data:`ACTUATED_INPUT_SCALE`.
        The law reads no fin angle, so their gains are dropped (output
        feedback): the closed loop returned is that of the gains kept, servos
        included. The rate limit, which no linear model holds, is met by the
        weights (chosen in the co-simulation through the servos), not by a
        reference governor; the law's saturation stays ``moment_limit``.

    Returns
    -------
    law : DepthHeadingLQR
    closed_loop : ndarray
        The closed-loop eigenvalues of the linear model [1/s].
    linear : uvwaves.linearize.LinearModel
    """
    try:
        import control
    except ImportError:
        raise ImportError("the LQR design needs python-control: pip install -e '.[control]'") \
            from None
    if actuators is None:
        linear = linearize(vehicle, thrust=thrust)
        designed = LQR_STATES
        largest, input_scale = {**LARGEST_DEVIATIONS, **(deviations or {})}, moment_limit
    else:
        linear = with_actuators(linearize(vehicle, thrust=thrust, fin_input="angles"), actuators)
        designed = LQR_STATES + tuple(name for name in SERVO_STATE_NAMES
                                      if name in linear.state_names)
        largest, input_scale = {**ACTUATED_DEVIATIONS, **(deviations or {})}, ACTUATED_INPUT_SCALE
    rows = [linear.state_names.index(name) for name in designed]
    A = linear.A[np.ix_(rows, rows)]
    B = linear.B[rows][:, 1:3]          # the fin moments; the thrust stays at the trim's
    Q = np.diag([1.0 / largest[name] ** 2 for name in designed])
    R = np.eye(2) / input_scale**2
    full, _, _ = control.lqr(A, B, Q, R)
    gain = full[:, :len(LQR_STATES)]    # the law reads the vehicle's states alone
    kept = np.zeros_like(full)
    kept[:, :len(LQR_STATES)] = gain
    closed_loop = np.linalg.eigvals(A - B @ kept)
    trim = linear.trim.as_dict()
    gains = {f"k_{axis}_{state}": float(gain[i, j]) for i, axis in enumerate(("pitch", "yaw"))
             for j, state in enumerate(LQR_STATES)}
    law = DepthHeadingLQR(depth_setpoint=depth_setpoint, heading_setpoint=heading_setpoint,
                          thrust_command=thrust, moment_limit=moment_limit,
                          trim_theta=trim["theta"], trim_u=trim["u"], trim_w=trim["w"],
                          trim_pitch_moment=trim["fin_pitch_moment"],
                          depth_error_limit=depth_error_limit, **gains)
    return law, np.sort_complex(closed_loop), linear
