"""
A regular wave (Figure 7)
=========================

One plane progressive wave (eq. 5) of 0.74 m amplitude and 0.86 rad/s, the
peak of the 10 m/s sea: the depth under the paper's PD controller settles
into a steady oscillation at the wave's frequency, since the PD law sees the
wave's vertical flow only through its effect on the vehicle. As in the paper
the heading's axis is narrowed around its set-point to show the small yaw the
waves couple in. (The paper's Figure 6 is a sketch of the control objective:
the depth guidance of theory §7.3.)
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves

seaway = uvwaves.Seaway.regular(0.7396, 0.8603)
result = uvwaves.simulate(seaway=seaway, controller=uvwaves.DepthHeadingPD(), duration=60.0)
z = result.state[:, 2]
late = result.time >= 20.0
print(f"RMS depth error from t = 20 s: {math.sqrt(np.mean((z[late] - 10.0) ** 2)):.3f} m; "
      f"oscillation period {2 * math.pi / 0.8603:.2f} s")

figure, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 6))
axes[0].plot(result.time, z)
axes[0].axhline(10.0, color="C3", linestyle="--")
axes[0].invert_yaxis()
axes[0].set_ylabel("depth z [m]")
axes[1].plot(result.time, np.degrees(result.theta))
axes[1].set_ylabel("pitch θ [deg]")
axes[2].plot(result.time, np.degrees(result.psi))
axes[2].axhline(10.0, color="C3", linestyle="--")
axes[2].set_ylim(9.8, 10.2)   # narrowed, as in the paper: the unsteady coupling shows
axes[2].set_ylabel("heading ψ [deg]")
axes[2].set_xlabel("time t [s]")
figure.suptitle("a regular wave, A = 0.74 m, ω = 0.86 rad/s: the paper's PD controller")
figure.tight_layout()
