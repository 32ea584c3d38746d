"""
The linearized vehicle: its modes as a pole map
===============================================

:mod:`uvwaves.linearize` finds the straight and level trim at 50 N thrust and
differentiates the plant's own equations of motion about it. The finless
ellipsoid is open-loop unstable: the Munk moments of its added masses turn it
away in pitch and yaw faster than the bottom-heaviness restores it, which is
why the stern planes' controller is part of the model.
"""

import matplotlib.pyplot as plt
import numpy as np

from uvwaves import linearize

linear = linearize.linearize(thrust=50.0)
modes = linearize.name_modes(linear)
for mode in modes:
    print(f"{mode['eigenvalue']:.4g}  {mode['mode']} ({mode['stability']})")

figure, axis = plt.subplots(figsize=(6, 4))
eigenvalues = np.array([mode["eigenvalue"] for mode in modes])
unstable = eigenvalues.real > 0
axis.scatter(eigenvalues.real[~unstable], eigenvalues.imag[~unstable], marker="x", label="stable")
axis.scatter(eigenvalues.real[unstable], eigenvalues.imag[unstable], marker="x", color="C3",
             label="unstable")
axis.axvline(0.0, color="k", linewidth=0.8)
axis.set_xlabel("Re λ [1/s]")
axis.set_ylabel("Im λ [1/s]")
axis.set_title("open-loop poles at the 50 N trim")
axis.legend()
figure.tight_layout()
