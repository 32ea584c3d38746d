"""The vehicle's actuators: stern-plane and rudder servos, the propeller.

A controller commands; its actuators follow with their own dynamics. This
module states the Actuators FMU's model (docs/theory.rst §15), which sits
between any controller and a plant that takes fin angles (``fin_input`` =
1):

* **the commanded fin angles**: the angle commands ``stern_plane_command``
  and ``rudder_command`` [rad] plus the angles that give the moment commands
  ``fin_pitch_moment`` and ``fin_yaw_moment`` [N m] of a moment law (the
  paper's PD, the feedforward, the LQR) at the measured surge speed ``u``
  (:func:`uvwaves.fins.allocate` with no flow angles, the speed floored at
  ``allocation_min_speed``), each clipped at ``fin_angle_limit``. The
  allocation lives here, not in the laws: an FMU's variables cannot change
  with a parameter, and here one plant and one set of laws serve both the
  ideal and the actuated loop;
* **each fin's servo**: ``d delta / dt = sat((c - delta) / T, R)``, a
  first-order lag of time constant ``fin_time_constant`` T whose rate is
  limited to ``fin_rate_limit`` R, the command c held over each
  communication step; solved exactly over the step (the ramp at R while
  the lag would be faster, then the exponential). T = 0 is a pure rate
  limit; "no rate limit" is a rate the servo never reaches (1e6 rad/s);
* **the propeller**: its thrust follows the commanded ``thrust``, saturated
  at ``thrust_limit`` either way, through a first-order lag of
  ``propeller_time_constant`` (0: at once), exactly.

The outputs at a communication point are the state's (no direct
feedthrough): the angles and thrust reached. All start at 0. The kernel
runs it (``uvwaves.kernel.actuators``); ``uvwaves.fastpath.FastActuators``
on arrays.

The defaults are the issue's scenario's: servos of 0.1 s, 30 deg/s,
+-25 deg (a typical small-AUV fin servo), a propeller lag of 0.5 s, and
the paper's vehicle's fins for the allocation.
"""

import dataclasses
import math

from .validation import DENSITIES, SPEEDS, THRUSTS, ParameterSet, parameter, up_to, within
from .vehicle import FIN_POSITIONS, VehicleParameters

__all__ = ["ACTUATED", "ACTUATOR_OUTPUTS", "ActuatorSettings", "IDEAL_SERVOS"]

#: The Actuators FMU's inputs, in the order the kernel takes them.
ACTUATED = ("stern_plane_command", "rudder_command", "fin_pitch_moment", "fin_yaw_moment",
            "thrust", "u")
#: Its outputs: the fins' angles and the propeller's thrust.
ACTUATOR_OUTPUTS = ("stern_plane_angle", "rudder_angle", "propeller_thrust")

_PAPER = VehicleParameters()


@dataclasses.dataclass(frozen=True)
class ActuatorSettings(ParameterSet):
    """The actuators' parameters (SI units), each a field made by
    :func:`uvwaves.validation.parameter`; their FMU variables follow from them."""

    fin_time_constant: float = parameter(0.1, "s", "Fin servos: time constant T of the "
                                         "first-order lag (0 = none)", within(0.0, 100.0, "s"))
    fin_rate_limit: float = parameter(math.radians(30.0), "rad/s", "Fin servos: largest rate "
                                      "(no limit: a rate never reached, e.g. 1e6)", up_to(1e6, "rad/s"))
    fin_angle_limit: float = parameter(math.radians(25.0), "rad", "Fin servos: largest angle "
                                       "either way", up_to(math.pi / 2, "rad"))
    propeller_time_constant: float = parameter(0.5, "s", "Propeller: time constant of its "
                                               "thrust's first-order lag (0 = none)",
                                               within(0.0, 100.0, "s"))
    thrust_limit: float = parameter(200.0, "N", "Propeller: largest thrust either way (four "
                                    "times the paper's 50 N cruise)", up_to(THRUSTS.high, "N"))
    rho: float = parameter(_PAPER.rho, "kg/m3", "Allocation: water density", DENSITIES)
    fin_area: float = parameter(_PAPER.fin_area, "m2", "Allocation: a fin pair's planform "
                                "area (the plant's fin_area)", up_to(100.0, "m2"))
    fin_lift_slope: float = parameter(_PAPER.fin_lift_slope, "1", "Allocation: the fins' lift "
                                      "slope, per rad (the plant's fin_lift_slope)",
                                      up_to(2.0 * math.pi, "per rad"))
    fin_position: float = parameter(_PAPER.fin_position, "m", "Allocation: the fins' position "
                                    "on the body x axis (the plant's fin_position)",
                                    within(*FIN_POSITIONS, "m"))
    allocation_min_speed: float = parameter(0.5, "m/s", "Allocation: the surge speed below "
                                            "which the moments are allocated as at this speed",
                                            up_to(SPEEDS.high, "m/s"))


    @property
    def lift_scale(self):
        """The allocation's ``k = rho S C_L_alpha / 2`` of a fin pair [kg/m]."""
        return 0.5 * self.rho * self.fin_area * self.fin_lift_slope


#: Servos and propeller that follow their commands at once (no lag, rate or
#: angle limit worth the name): the allocation alone.
IDEAL_SERVOS = ActuatorSettings(fin_time_constant=0.0, fin_rate_limit=1e6,
                                fin_angle_limit=math.pi / 2, propeller_time_constant=0.0,
                                thrust_limit=THRUSTS.high)
