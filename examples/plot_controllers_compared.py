"""
Three controllers in the same sea
=================================

The paper's PD law, the PD law with feedforward of the wave's vertical flow
(the cure the paper proposes), and an LQR state feedback designed on the
linearized plant, each in the natural seaway of the previous example. The
feedforward removes most of the steady depth oscillation; the LQR law, tuned
for calm water, sits between the two.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves

seaway = uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, seed=0)
laws = {"PD (paper)": uvwaves.DepthHeadingPD(),
        "PD + feedforward": uvwaves.DepthHeadingFeedforward(),
        "LQR": uvwaves.DepthHeadingLQR()}

figure, axis = plt.subplots(figsize=(7, 3.5))
for name, law in laws.items():
    result = uvwaves.simulate(seaway=seaway, controller=law, duration=60.0, step=0.01)
    z = result.state[:, 2]
    rms = math.sqrt(np.mean((z[result.time >= 20.0] - 10.0) ** 2))
    axis.plot(result.time, z, label=f"{name}: RMS {rms:.3f} m from t = 20 s")
axis.axhline(10.0, color="k", linewidth=0.8, linestyle=":")
axis.set_ylim(10.8, 9.2)
axis.set_xlabel("time t [s]")
axis.set_ylabel("depth z [m]")
axis.legend(fontsize="small")
figure.tight_layout()
