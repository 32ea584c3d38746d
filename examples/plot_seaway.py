"""
A natural seaway from its spectrum
==================================

The Pierson-Moskowitz spectrum at 10 m/s wind (eq. 6) sampled in 15
components on 0.6-2 rad/s (eq. 7), and the free surface those components make
at the origin: the elevation's variance equals the sampled spectrum's area
(the sum of A_i²/2).
"""

import matplotlib.pyplot as plt
import numpy as np

import uvwaves
from uvwaves.waves import pierson_moskowitz

seaway = uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, seed=0)
omega = np.linspace(0.3, 2.5, 400)
times = np.arange(0.0, 120.0, 0.1)
elevation = np.array([seaway.elevation(0.0, 0.0, t) for t in times])
print(f"elevation variance {np.var(elevation):.4f} m², "
      f"sum of A²/2 {np.sum(seaway.amplitude ** 2) / 2:.4f} m²")

figure, (left, right) = plt.subplots(1, 2, figsize=(9, 3.5))
left.plot(omega, pierson_moskowitz(omega, 10.0))
left.vlines(seaway.frequency, 0, pierson_moskowitz(seaway.frequency, 10.0), color="C1",
            label="components")
left.set_xlabel("ω [rad/s]")
left.set_ylabel("S(ω) [m² s]")
left.legend()
right.plot(times, elevation)
right.set_xlabel("time t [s]")
right.set_ylabel("η at the origin [m]")
figure.tight_layout()
