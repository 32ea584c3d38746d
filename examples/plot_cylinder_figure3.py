"""
A fixed cylinder in a wave (Figure 3)
=====================================

The check behind the paper's Figure 3: the force on a fixed circular cylinder
under a plane progressive wave, from the exact potential flow (Froude-Krylov
plus diffraction, in the long-wave limit) and from the model's eq. (3), which
takes the flow at the centre only. For a cylinder small against the
wavelength (small ka) the two agree; theory §8 gives the numbers.
"""

import matplotlib.pyplot as plt
import numpy as np

from uvwaves.cylinder import CylinderInWave

case = CylinderInWave()
times, exact, model = case.time_series(n_periods=2.0, n_samples=240)
scale = case.rho * case.gravity * case.amplitude * 2.0 * case.radius
print(f"ka = {case.wavenumber * case.radius:.4f}; largest difference "
      f"{np.max(np.abs(exact - model)) / np.max(np.abs(exact)):.1e} of the force's amplitude")

figure, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
for axis, column, label in zip(axes, (0, 1), (r"$C_x$ (along $i_1$)", r"$C_z$ (along $i_3$, down)")):
    axis.plot(times, exact[:, column] / scale, "k", linewidth=2, label="exact potential flow")
    axis.plot(times, model[:, column] / scale, "C1--", label="model, eq. (3)")
    axis.set_ylabel(label)
axes[0].legend(fontsize="small")
axes[1].set_xlabel("time t [s]")
figure.suptitle("force coefficients F / (ρ g A 2a) on the fixed cylinder")
figure.tight_layout()
