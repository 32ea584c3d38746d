"""
The actuators: a fin servo's step response and the fins' lift through stall
===========================================================================

What the Actuators FMU and the fin model do (docs/theory.rst §15), run here
on arrays. Left: a 20 deg stern-plane command through the default servo
(a 0.1 s lag, 30 deg/s, +-25 deg): it ramps at exactly the rate limit, then
decays as the lag; without the rate limit it is the lag's exponential. The
servo is solved exactly over each communication step (``uvwaves verify``
prints the errors). Right: the paper's vehicle's stern-plane pitch moment
against the plane angle at the 50 N cruise speed, in calm water: the lift
1/2 rho S C_La delta u^2 times the arm, held past the 25 deg stall, where it
is the paper's 69.6 N m saturation (a positive angle lifts the stern and
pitches the nose down: Prestero's signs).
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves
from uvwaves import verification
from uvwaves.fins import fin_wrench
from uvwaves.linearize import find_trim

servo = verification.servo_response(angle=math.radians(20.0), n=150)
model = uvwaves.VehicleModel.from_parameters(uvwaves.VehicleParameters(), fin_input="angles")
speed = find_trim().speed
angles = np.radians(np.linspace(-40.0, 40.0, 161))
moments = [fin_wrench(delta, 0.0, (speed, 0.0, 0.0), model.fin_lift_scale, model.fin_position,
                      model.fin_stall_angle)[1][1] for delta in angles]

figure, (left, right) = plt.subplots(1, 2, figsize=(9.5, 4))
left.plot(servo["time"], np.degrees(servo["lagged"]), label="lag 0.1 s alone")
left.plot(servo["time"], np.degrees(servo["limited"]), label="lag and 30 deg/s rate limit")
left.axhline(20.0, color="0.6", linestyle="--", linewidth=0.8, label="command")
left.set_xlabel("time t [s]")
left.set_ylabel("stern-plane angle [deg]")
left.legend(fontsize="small")
right.plot(np.degrees(angles), moments)
right.axhline(69.6, color="0.6", linestyle="--", linewidth=0.8, label="paper's saturation")
right.axhline(-69.6, color="0.6", linestyle="--", linewidth=0.8)
right.set_xlabel("stern-plane angle delta_s [deg]")
right.set_ylabel("pitch moment [N m]")
right.legend(fontsize="small")
figure.tight_layout()
print(f"ramp slope {math.degrees(servo['ramp_slope']):.6f} deg/s; moment at stall "
      f"{max(moments):.2f} N m at {speed:.3f} m/s")
