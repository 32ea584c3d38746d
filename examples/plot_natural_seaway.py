"""
The paper's natural seaway (Figure 8)
=====================================

The vehicle of Battista & Woolsey, started at rest 12 m deep, is brought to
10 m and a heading of 10 degrees by the paper's PD controller with look-ahead
depth guidance, in a Pierson-Moskowitz sea of 10 m/s wind sampled in 15
components (eqs. 6-7). The depth settles within seconds and then follows the
waves' vertical flow within about half a metre: the steady oscillation the
paper attributes to the disturbance the PD law cannot reject.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves

seaway = uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, seed=0)
result = uvwaves.simulate(seaway=seaway, controller=uvwaves.DepthHeadingPD(), duration=60.0,
                          step=0.01)
z = result.state[:, 2]
print(f"RMS depth error from t = 20 s: "
      f"{math.sqrt(np.mean((z[result.time >= 20.0] - 10.0) ** 2)):.3f} m")

figure, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 6))
axes[0].plot(result.time, z)
axes[0].axhline(10.0, color="C3", linestyle="--", label="set-point")
axes[0].invert_yaxis()
axes[0].set_ylabel("depth z [m]")
axes[0].legend()
axes[1].plot(result.time, np.degrees(result.theta))
axes[1].set_ylabel("pitch θ [deg]")
axes[2].plot(result.time, np.degrees(result.psi))
axes[2].axhline(10.0, color="C3", linestyle="--")
axes[2].set_ylim(9.8, 10.2)   # narrowed around the set-point: the wave's yaw is small
axes[2].set_ylabel("heading ψ [deg]")
axes[2].set_xlabel("time t [s]")
figure.suptitle("Pierson-Moskowitz sea, 10 m/s wind: the paper's PD controller")
figure.tight_layout()
