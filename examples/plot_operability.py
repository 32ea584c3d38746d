"""
Operability: depth keeping against the sea state
================================================

A small sweep: the Pierson-Moskowitz sea at four wind speeds and three seeds
each, with the PD law and with the feedforward, the RMS depth error from
t = 20 s against the significant wave height. (``uvwaves sweep`` does this
through the FMUs, in parallel and on a cluster, with any scenario; here the
monolithic :func:`uvwaves.simulate` keeps the example short.)
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves

winds = (6.0, 8.0, 10.0, 12.0)
seeds = (0, 1, 2)
laws = {"PD": uvwaves.DepthHeadingPD(), "PD + feedforward": uvwaves.DepthHeadingFeedforward()}

figure, axis = plt.subplots(figsize=(6.5, 4))
for name, law in laws.items():
    heights, errors = [], []
    for wind in winds:
        for seed in seeds:
            seaway = uvwaves.Seaway.pierson_moskowitz(wind, n_waves=15, seed=seed)
            result = uvwaves.simulate(seaway=seaway, controller=law, duration=40.0)
            z = result.state[result.time >= 20.0, 2]
            heights.append(seaway.significant_wave_height)
            errors.append(math.sqrt(np.mean((z - 10.0) ** 2)))
    axis.plot(heights, errors, "o", label=name)
    print(f"{name}: RMS depth error {min(errors):.3f}-{max(errors):.3f} m over Hs "
          f"{min(heights):.2f}-{max(heights):.2f} m")
axis.set_xlabel("significant wave height Hs [m]")
axis.set_ylabel("RMS depth error from t = 20 s [m]")
axis.legend()
figure.tight_layout()
