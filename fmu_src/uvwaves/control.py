"""Depth and heading control: look-ahead guidance, the PD law, the fin mapping.

Paper eqs. (8) and (9), Table II, and docs/theory.rst §7. All functions are pure;
angles in radians, moments in N m, forces in N.
"""

import dataclasses
import enum
import functools
import math
from typing import Callable, ClassVar, NamedTuple

from .attitude import euler_rates
from .jit import jitable
from .validation import (DEPTHS, ANGLES, MOMENTS, SPEEDS, THRUSTS, ParameterSet, parameter,
                         up_to, within)

#: The largest feedback gain [N m per m, rad, m/s or rad/s].
_MOST_GAIN = 1e7

__all__ = ["wrap_angle", "depth_guidance", "saturate", "stern_plane_wrench",
           "vertical_flow", "pd_law", "feedforward_law", "lqr_law", "ControlLaw", "parameter",
           "DepthHeadingPD", "DepthHeadingFeedforward", "DepthHeadingLQR", "LQR_STATES",
           "LQR_GAIN_NAMES", "Law", "LAWS", "LawNumber", "law_entry"]

# The laws are plain scalar functions marked jitable: Python calls them as
# they are, and the compiled kernel (uvwaves.kernel.laws) inlines the same code.
#
# Adding a law takes three things, all in this module: its parameters (a
# ControlLaw dataclass, each field made by `parameter`), its function
# (jitable, `(gains, inputs) -> (thrust, tau_theta, tau_psi)`), and its entry in
# LAWS. Its number, the kernel's dispatch, its FMU's variables, its FMU script
# and the build's list of FMUs all follow from that entry.

_TWO_PI = 2.0 * math.pi
#: Beyond this many radians ``2 pi n`` carries too few digits for ``angle -
#: 2 pi n``: such an angle is first reduced by the exact floating modulo.
_FEW_TURNS = 1e6


@jitable
def wrap_angle(angle):
    """Wrap a finite angle [rad] into ``(-pi, pi]``.

    ``angle - 2 pi n`` with ``n`` the nearest whole number of turns: exact
    (Sterbenz) for ``|angle| < 3 pi``, the differences of two wrapped angles;
    an angle in ``(-pi, pi]`` comes back as it is, bit for bit. One of more
    than ``_FEW_TURNS`` rad (a sensor's input gone wild) is reduced exactly
    first.
    """
    if abs(angle) > _FEW_TURNS:
        angle = angle % _TWO_PI
    wrapped = angle - _TWO_PI * round(angle / _TWO_PI)
    if wrapped <= -math.pi:
        return wrapped + _TWO_PI
    return wrapped - _TWO_PI if wrapped > math.pi else wrapped


@jitable
def depth_guidance(depth, depth_setpoint, look_ahead, vehicle_length):
    """Look-ahead pitch command ``theta_d = atan((z - z_d) / (k_x L))`` [rad].

    Parameters
    ----------
    depth : float
        Depth ``z`` [m], positive down.
    depth_setpoint : float
        Desired depth ``z_d`` [m].
    look_ahead : float
        ``k_x`` [-]; the look-ahead distance is ``k_x L``.
    vehicle_length : float
        ``L`` [m].

    Notes
    -----
    Too deep (``z > z_d``) gives ``theta_d > 0``, nose up, which with forward
    speed reduces the depth.
    """
    return math.atan((depth - depth_setpoint) / (look_ahead * vehicle_length))


@jitable
def saturate(value, limit):
    """Clip ``value`` to ``[-limit, limit]``."""
    return min(limit, max(-limit, value))


def stern_plane_wrench(thrust, pitch_moment, yaw_moment, r_sp, moment_limit,
                       heave_sign=1):
    """Body force and moment of the propeller and stern planes (eq. 9).

    The commanded moments are saturated at ``moment_limit`` first; the
    planes at ``x = -r_sp`` then produce the force
    ``f_c = (f_u, -tau_psi / r_sp, heave_sign * tau_theta / r_sp)`` together
    with the moment ``tau_c = (0, tau_theta, tau_psi)``. ``heave_sign = +1``
    is the sign consistent with ``tau = r x F`` for aft planes; the paper
    prints ``-1`` (docs/theory.rst §7.2).

    Returns
    -------
    force : tuple of 3 floats
        ``f_c`` [N], body axes.
    moment : tuple of 3 floats
        ``tau_c`` [N m] about the CB, body axes.
    """
    tau_theta = saturate(pitch_moment, moment_limit)
    tau_psi = saturate(yaw_moment, moment_limit)
    force = (thrust, -tau_psi / r_sp, heave_sign * tau_theta / r_sp)
    return force, (0.0, tau_theta, tau_psi)


class ControlLaw(ParameterSet):
    """What every law of :data:`LAWS` shares.

    A law is a frozen dataclass of this base whose fields are its parameters
    (each made by :func:`parameter`), with ``inputs``, the plant outputs it
    reads by name (see ``uvwaves.dynamics.OUTPUT_NAMES``). :attr:`gains` are
    the fields as floats, in order: what its compiled function reads.
    Calling the law with the inputs (positional, or by name) evaluates that
    function: ``(thrust, tau_theta, tau_psi)`` [N, N m, N m].
    """

    inputs: ClassVar[tuple] = ()

    def __call__(self, *inputs, **named):
        missing = self.inputs[len(inputs):]
        if len(inputs) > len(self.inputs) or set(named) != set(missing):
            raise TypeError(f"{type(self).__name__} takes the inputs {', '.join(self.inputs)}; "
                            f"got {len(inputs)} positional and {sorted(named)} by name")
        values = tuple(float(value) for value in inputs) + tuple(
            float(named[name]) for name in missing)
        return law_entry(self).function(self.gains, values)


@jitable
def _pd_commands(gains, z, phi, theta, psi, q, r, pitch_offset, pitch_offset_rate):
    """Eq. (8) with the pitch target ``theta_d + pitch_offset`` moving at
    ``pitch_offset_rate`` [rad/s] (both 0 for the paper's law)."""
    _, theta_rate, psi_rate = euler_rates(phi, theta, 0.0, q, r)
    theta_target = depth_guidance(z, gains[0], gains[6], gains[7]) + pitch_offset
    tau_theta = gains[2] * (theta_target - theta) - gains[3] * (theta_rate - pitch_offset_rate)
    tau_psi = gains[4] * wrap_angle(gains[1] - psi) - gains[5] * psi_rate
    return gains[8], saturate(tau_theta, gains[9]), saturate(tau_psi, gains[9])


@jitable
def pd_law(gains, inputs):
    """Eq. (8): ``(thrust, tau_theta, tau_psi)`` [N, N m, N m].

    ``gains`` is :attr:`DepthHeadingPD.gains`, ``inputs`` starts with
    ``(z, phi, theta, psi, q, r)`` (:attr:`DepthHeadingPD.inputs`): depth
    [m], Euler angles [rad] and the body rates ``q``, ``r`` [rad/s];
    ``theta_dot`` and ``psi_dot`` come from the ZYX kinematics (the roll
    rate ``p`` does not enter them).
    """
    return _pd_commands(gains, inputs[0], inputs[1], inputs[2], inputs[3], inputs[4], inputs[5],
                        0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class DepthHeadingPD(ControlLaw):
    """The paper's PD depth-and-heading controller (eq. 8, Table II).

    Parameters
    ----------
    depth_setpoint : float
        ``z_d`` [m].
    heading_setpoint : float
        ``psi_d`` [rad], from ``i1`` towards ``i2``.
    kp_pitch, kd_pitch, kp_yaw, kd_yaw : float
        Gains [N m/rad] and [N m s/rad].
    look_ahead : float
        ``k_x`` [-].
    vehicle_length : float
        ``L`` [m].
    thrust_command : float
        Constant surge thrust ``f_u`` [N].
    moment_limit : float
        Saturation of ``tau_theta`` and ``tau_psi`` [N m].
    """

    depth_setpoint: float = parameter(10.0, "m", "Desired depth z_d", DEPTHS)
    heading_setpoint: float = parameter(math.radians(10.0), "rad", "Desired heading psi_d",
                                        ANGLES)
    kp_pitch: float = parameter(800.0, "N.m/rad", "Pitch proportional gain",
                                within(0.0, _MOST_GAIN, "N.m/rad"))
    kd_pitch: float = parameter(500.0, "N.m.s/rad", "Pitch derivative gain",
                                within(0.0, _MOST_GAIN, "N.m.s/rad"))
    kp_yaw: float = parameter(800.0, "N.m/rad", "Yaw proportional gain",
                              within(0.0, _MOST_GAIN, "N.m/rad"))
    kd_yaw: float = parameter(500.0, "N.m.s/rad", "Yaw derivative gain",
                              within(0.0, _MOST_GAIN, "N.m.s/rad"))
    look_ahead: float = parameter(3.0, "1", "Look-ahead factor k_x (distance k_x L)",
                                  up_to(100.0, ""))
    vehicle_length: float = parameter(2.0, "m", "Vehicle length L", up_to(200.0, "m"))
    thrust_command: float = parameter(50.0, "N", "Constant thrust f_u", THRUSTS)
    moment_limit: float = parameter(69.6, "N.m", "Saturation of the commanded moments",
                                    within(0.0, MOMENTS.high, "N.m"))

    inputs: ClassVar[tuple] = ("z", "phi", "theta", "psi", "q", "r")


@jitable
def vertical_flow(phi, theta, q, r, flow, flow_rate):
    """Inertial vertical flow ``W`` [m/s] at the vehicle and its rate [m/s^2].

    From the body-axes flow ``v_f`` and its total derivative ``vf_dot``:
    ``W = i3 . R v_f`` and ``W_dot = i3 . R (vf_dot + omega x v_f)``, with
    the roll rate taken as zero (it is not measured by the controller).
    """
    row0, row1, row2 = (-math.sin(theta), math.cos(theta) * math.sin(phi),
                        math.cos(theta) * math.cos(phi))
    fu, fv, fw = flow
    vertical = row0 * fu + row1 * fv + row2 * fw
    # (0, q, r) x v_f = (q fw - r fv, r fu, -q fu)
    rate = (0.0 + row0 * (flow_rate[0] + (q * fw - r * fv)) + row1 * (flow_rate[1] + r * fu)
            + row2 * (flow_rate[2] + -q * fu))
    return vertical, rate


@jitable
def feedforward_law(gains, inputs):
    """:func:`pd_law` with the pitch offset ``atan((W + T W_dot) / U)``;
    ``gains`` is :attr:`DepthHeadingFeedforward.gains` (the PD gains, ``U``,
    ``T``), ``inputs`` the PD law's and the body-axes flow and its rate
    (:attr:`DepthHeadingFeedforward.inputs`)."""
    z, phi, theta, psi, q, r = inputs[0], inputs[1], inputs[2], inputs[3], inputs[4], inputs[5]
    vertical, rate = vertical_flow(phi, theta, q, r, (inputs[6], inputs[7], inputs[8]),
                                   (inputs[9], inputs[10], inputs[11]))
    offset = math.atan((vertical + gains[11] * rate) / gains[10])
    return _pd_commands(gains, z, phi, theta, psi, q, r, offset, rate / gains[10])


@dataclasses.dataclass(frozen=True)
class DepthHeadingFeedforward(DepthHeadingPD):
    """The PD law plus feedforward rejection of the wave's vertical flow.

    The vehicle moves through the water at about ``cruise_speed`` ``U``, so
    its depth rate is ``W - U sin(theta)`` (``W`` the local vertical flow,
    positive down). Pitching by ``theta_ff = atan((W + T W_dot) / U)`` on top
    of the guidance cancels the flow's push, with the lead ``T`` making up
    for the lag of the pitch loop; ``W_dot / U`` feeds the derivative term.
    This is the feedforward the paper proposes as the cure for the steady
    oscillation (Section IV-C).

    Parameters
    ----------
    cruise_speed : float
        ``U``, the speed through the water [m/s] (2.34 at 50 N thrust).
    feedforward_lead : float
        ``T`` [s].
    """

    cruise_speed: float = parameter(2.34, "m/s", "Speed through the water U used by the "
                                    "feedforward", up_to(SPEEDS.high, "m/s"))
    feedforward_lead: float = parameter(0.35, "s", "Lead T of the feedforward pitch: "
                                        "atan((W + T dW/dt) / U)", within(0.0, 10.0, "s"))

    inputs: ClassVar[tuple] = DepthHeadingPD.inputs + (
        "flow_u", "flow_v", "flow_w", "flow_du", "flow_dv", "flow_dw")


#: The states the LQR law feeds back, in its gain matrix's column order.
LQR_STATES = ("z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
#: The LQR law's gain parameters: row "pitch" (tau_theta) and row "yaw" (tau_psi).
LQR_GAIN_NAMES = tuple(f"k_{axis}_{state}" for axis in ("pitch", "yaw") for state in LQR_STATES)
#: Units of an LQR gain by the state it multiplies (the output is a moment).
_GAIN_UNITS = {"z": "N.m/m", "phi": "N.m/rad", "theta": "N.m/rad", "psi": "N.m/rad",
               "u": "N.m.s/m", "v": "N.m.s/m", "w": "N.m.s/m",
               "p": "N.m.s/rad", "q": "N.m.s/rad", "r": "N.m.s/rad"}


@jitable
def lqr_law(gains, inputs):
    """State feedback about a trim: ``(thrust, tau_theta, tau_psi)`` [N, N m, N m].

    ``tau = tau_trim - K (x - x_ref)`` with ``x = (z, phi, theta, psi, u, v,
    w, p, q, r)`` (``inputs``) and ``x_ref = (z_d, 0, theta_trim, psi_d,
    u_trim, 0, w_trim, 0, 0, 0)``, the heading error wrapped and the depth
    error clipped at the depth error limit (so that a far set-point is
    approached at a bounded pitch, not at the full fin moment); ``gains`` is
    :attr:`DepthHeadingLQR.gains` (set-points, thrust, limit, trim, depth
    error limit, then ``K`` row by row).
    """
    error = (saturate(inputs[0] - gains[0], gains[8]), inputs[1], inputs[2] - gains[4],
             wrap_angle(inputs[3] - gains[1]), inputs[4] - gains[5], inputs[5],
             inputs[6] - gains[6], inputs[7], inputs[8], inputs[9])
    tau_theta = gains[7]
    tau_psi = 0.0
    for i in range(10):
        tau_theta -= gains[9 + i] * error[i]
        tau_psi -= gains[19 + i] * error[i]
    return gains[2], saturate(tau_theta, gains[3]), saturate(tau_psi, gains[3])


@dataclasses.dataclass(frozen=True)
class _LQRSettings(ControlLaw):
    depth_setpoint: float = parameter(10.0, "m", "Desired depth z_d", DEPTHS)
    heading_setpoint: float = parameter(math.radians(10.0), "rad", "Desired heading psi_d",
                                        ANGLES)
    thrust_command: float = parameter(50.0, "N", "Constant thrust f_u (the trim's)", THRUSTS)
    moment_limit: float = parameter(69.6, "N.m", "Saturation of the commanded moments",
                                    within(0.0, MOMENTS.high, "N.m"))
    trim_theta: float = parameter(0.0, "rad", "Trim pitch angle",
                                  within(-math.pi / 2, math.pi / 2, "rad"))
    trim_u: float = parameter(2.340300, "m/s", "Trim surge velocity", SPEEDS)
    trim_w: float = parameter(0.0, "m/s", "Trim heave velocity", SPEEDS)
    trim_pitch_moment: float = parameter(0.0, "N.m", "Trim stern-plane pitch moment", MOMENTS)
    depth_error_limit: float = parameter(0.2, "m", "Largest depth error the law acts on (a far "
                                         "set-point is approached gently)",
                                         up_to(1000.0, "m"))

    inputs: ClassVar[tuple] = LQR_STATES

    @property
    def gain_matrix(self):
        """``K`` [N m per state unit], 2 x 10 (rows tau_theta, tau_psi)."""
        return [[float(getattr(self, f"k_{axis}_{state}")) for state in LQR_STATES]
                for axis in ("pitch", "yaw")]


#: The default gains: ``uvwaves.design.design_lqr()`` for the paper's vehicle at
#: 50 N (a test holds them to it), rows tau_theta and tau_psi over LQR_STATES.
_PAPER_LQR_GAINS = (-1392.0, 0.0, 2198.262, 0.0, 4.590400, 0.0, -442.0638, 0.0, 454.1728, 0.0,
                    0.0, -14.25655, 0.0, 6960.0, 0.0, -221.7313, 0.0, 49.14825, 0.0, 802.5207)


def _gain(name, value):
    axis, state = name[2:].split("_", 1)
    moment = "tau_theta" if axis == "pitch" else "tau_psi"
    return name, float, parameter(value, _GAIN_UNITS[state],
                                  f"LQR gain from {state} to the {axis} moment {moment}",
                                  within(-_MOST_GAIN, _MOST_GAIN, _GAIN_UNITS[state]))


DepthHeadingLQR = dataclasses.make_dataclass(
    "DepthHeadingLQR", [_gain(name, value) for name, value in zip(LQR_GAIN_NAMES, _PAPER_LQR_GAINS)],
    bases=(_LQRSettings,), frozen=True)
DepthHeadingLQR.__module__ = __name__
DepthHeadingLQR.__doc__ = """Linear-quadratic depth and heading control about a trim.

    The stern planes' moments by state feedback ``tau = tau_trim - K (x -
    x_ref)`` (:func:`lqr_law`), the thrust constant; ``K`` comes from an LQR
    design on the linearized plant (``uvwaves design-lqr``,
    :func:`uvwaves.design.design_lqr`). Parameters: ``depth_setpoint`` [m],
    ``heading_setpoint`` [rad], ``thrust_command`` [N], ``moment_limit``
    [N m], the trim (``trim_theta`` [rad], ``trim_u``, ``trim_w`` [m/s],
    ``trim_pitch_moment`` [N m]), ``depth_error_limit`` [m] and the gains ``k_pitch_<state>``,
    ``k_yaw_<state>`` of :data:`LQR_STATES` [N m per m, rad, m/s or rad/s].
    """


class Law(NamedTuple):
    """An entry of :data:`LAWS`."""

    #: the model identifier of its controller FMU
    name: str
    #: its parameters: a :class:`ControlLaw` dataclass
    settings: type
    #: its function, jitable: ``(gains, inputs) -> (thrust, tau_theta, tau_psi)``
    function: Callable
    #: its FMU's description
    description: str


#: Every control law, in the order of their numbers (:data:`LawNumber`).
LAWS = (
    Law("DepthHeadingPD", DepthHeadingPD, pd_law,
        "PD depth and heading controller (Battista & Woolsey eq. 8), uvwaves"),
    Law("DepthHeadingFeedforward", DepthHeadingFeedforward, feedforward_law,
        "PD depth and heading controller with wave feedforward (uvwaves), for UnderwaterVehicle"),
    Law("DepthHeadingLQR", DepthHeadingLQR, lqr_law,
        "LQR depth and heading controller (python-control design), uvwaves"),
)

#: A law's number, as the compiled kernel tells the laws apart: its place in LAWS.
LawNumber = enum.IntEnum("LawNumber", [(law.name, number) for number, law in enumerate(LAWS)])
LawNumber.__module__ = __name__


def law_entry(law):
    """The :data:`LAWS` entry of a law (an instance or its class): that of its
    class, else of the nearest registered base class; None if neither is."""
    return _entry_of_class(law if isinstance(law, type) else type(law))


@functools.cache   # a law's Python call looks its entry up every time
def _entry_of_class(settings):
    for base in settings.__mro__:
        for entry in LAWS:
            if entry.settings is base:
                return entry
    return None
