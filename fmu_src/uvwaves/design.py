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
from .linearize import STATE_NAMES, linearize

__all__ = ["LARGEST_DEVIATIONS", "DEPTH_ERROR_LIMIT", "design_lqr"]

#: Bryson's rule: the deviation of each LQR state that costs as much as a
#: saturated moment [m, rad, m/s, rad/s]. Depth and heading are what the
#: controller is for (5 cm, 0.6 deg); pitch, heave and pitch rate are let
#: go where holding depth in a wave needs them; the surge speed is the
#: thrust's, not the fins'. Chosen on the paper's vehicle: the smallest RMS
#: depth error in the regular wave of a grid over the z, theta, w and q
#: weights, with the calm-water climb pitched less than 10 deg.
LARGEST_DEVIATIONS = {"z": 0.05, "phi": 0.5, "theta": 1.0, "psi": 0.01, "u": 10.0, "v": 0.5,
                      "w": 1.0, "p": 1.0, "q": 1.0, "r": 0.3}
#: The depth error the law acts on at most [m] (DepthHeadingLQR.depth_error_limit).
DEPTH_ERROR_LIMIT = 0.2


def design_lqr(vehicle=None, thrust=50.0, depth_setpoint=10.0, heading_setpoint=math.radians(10.0),
               moment_limit=69.6, deviations=None, depth_error_limit=DEPTH_ERROR_LIMIT):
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
        Overrides of :data:`LARGEST_DEVIATIONS`.
    depth_error_limit : float
        [m], see :class:`~uvwaves.control.DepthHeadingLQR`.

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
    linear = linearize(vehicle, thrust=thrust)
    rows = [STATE_NAMES.index(name) for name in LQR_STATES]
    A = linear.A[np.ix_(rows, rows)]
    B = linear.B[rows][:, 1:3]          # the fin moments; the thrust stays at the trim's
    largest = {**LARGEST_DEVIATIONS, **(deviations or {})}
    Q = np.diag([1.0 / largest[name] ** 2 for name in LQR_STATES])
    R = np.eye(2) / moment_limit**2
    gain, _, closed_loop = control.lqr(A, B, Q, R)
    trim = linear.trim.as_dict()
    gains = {f"k_{axis}_{state}": float(gain[i, j]) for i, axis in enumerate(("pitch", "yaw"))
             for j, state in enumerate(LQR_STATES)}
    law = DepthHeadingLQR(depth_setpoint=depth_setpoint, heading_setpoint=heading_setpoint,
                          thrust_command=thrust, moment_limit=moment_limit,
                          trim_theta=trim["theta"], trim_u=trim["u"], trim_w=trim["w"],
                          trim_pitch_moment=trim["fin_pitch_moment"],
                          depth_error_limit=depth_error_limit, **gains)
    return law, np.sort_complex(closed_loop), linear
