"""
Near the surface: the point and the strip model
===============================================

At 3 m depth the hull is one to two diameters below the troughs, and the
wave's variation along it gives a pitch moment the paper's point model
(the flow at the CB only) lacks. The strip model (16 sections, each feeling
the flow at its own centroid) adds it; with the paper's stiff PD law the two
runs differ by centimetres in depth.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves

seaway = uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, seed=0)
law = uvwaves.DepthHeadingPD(depth_setpoint=3.0)
start = uvwaves.initial_state(position=(0.0, 0.0, 5.0))
runs = {forcing: uvwaves.simulate(seaway=seaway, controller=law, state0=start, duration=60.0,
                                  wave_forcing=forcing)
        for forcing in ("point", "strip")}
late = runs["point"].time >= 20.0
difference = runs["strip"].state[:, 2] - runs["point"].state[:, 2]
print(f"RMS depth difference from t = 20 s: {100 * math.sqrt(np.mean(difference[late] ** 2)):.2f} cm")

figure, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
for forcing, style in (("point", "-"), ("strip", "--")):
    axes[0].plot(runs[forcing].time, runs[forcing].state[:, 2], style, label=f"{forcing} model")
axes[0].invert_yaxis()
axes[0].set_ylabel("depth z [m]")
axes[0].legend(fontsize="small")
axes[1].plot(runs["point"].time, 100 * difference, color="C3")
axes[1].set_ylabel("z strip − point [cm]")
axes[1].set_xlabel("time t [s]")
figure.tight_layout()
