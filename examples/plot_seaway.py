"""
A natural seaway from its spectrum (Figures 4 and 5)
====================================================

The Pierson-Moskowitz spectrum (eq. 6) for four wind speeds, and the paper's
sea at 10 m/s sampled in 15 components on 0.6-2 rad/s (eq. 7): the free
surface those components make, along the direction of travel and in time.
Over a long record the elevation's variance approaches the sampled
spectrum's area, the sum of A_i²/2 (3 % apart over the 600 s here).
"""

import matplotlib.pyplot as plt
import numpy as np

import uvwaves
from uvwaves.waves import pierson_moskowitz

seaway = uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, seed=0)
times = np.arange(0.0, 600.0, 0.1)
elevation = np.array([seaway.elevation(0.0, 0.0, t) for t in times])
print(f"Hs = {seaway.significant_wave_height:.3f} m; elevation variance {np.var(elevation):.4f} m², "
      f"sum of A²/2 {np.sum(seaway.amplitude ** 2) / 2:.4f} m²")

figure, (left, right) = plt.subplots(1, 2, figsize=(10, 3.8))
omega = np.linspace(0.2, 3.0, 600)
for speed in (5.0, 10.0, 15.0, 20.0):
    left.plot(omega, pierson_moskowitz(omega, speed), label=f"U = {speed:g} m/s")
left.vlines(seaway.frequency, 0.0, pierson_moskowitz(seaway.frequency, 10.0), color="k",
            linewidth=0.8, label="the 15 components")
left.set_xlim(0.2, 3.0)
left.set_ylim(0.0, 1.0)
left.set_xlabel("ω [rad/s]")
left.set_ylabel("S(ω) [m² s]")
left.legend(fontsize="small")
x = np.linspace(0.0, 200.0, 401)
right.plot(x, seaway.elevation(x, 0.0, 0.0))
right.set_xlabel("x [m], the direction of travel")
right.set_ylabel("η at t = 0 [m]")
figure.tight_layout()
