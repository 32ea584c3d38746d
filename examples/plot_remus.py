"""
Another vehicle: a REMUS 100-class AUV
======================================

The vehicle of ``vehicles/remus100.toml`` (a Myring hull with coefficients
from a panel-method computation, Prestero's drag and damping) in the paper's
natural seaway at its 1.5 m/s cruise, with the PD gains re-tuned for it as
``scenarios/remus100_natural_seaway.toml`` does; the same with the wave
feedforward.
"""

import math
import pathlib

import matplotlib.pyplot as plt
import numpy as np

import uvwaves
from uvwaves.vehicle_file import load_vehicle

try:
    ROOT = pathlib.Path(__file__).resolve().parents[1]
except NameError:   # run by sphinx-gallery from the examples folder
    ROOT = pathlib.Path.cwd().parent
vehicle = load_vehicle(ROOT / "vehicles" / "remus100.toml")
gains = dict(kp_pitch=80.0, kd_pitch=10.0, kp_yaw=80.0, kd_yaw=10.0, look_ahead=2.0,
             vehicle_length=1.3327, thrust_command=6.6, moment_limit=8.6)
laws = {"PD, re-tuned": uvwaves.DepthHeadingPD(**gains),
        "PD + feedforward": uvwaves.DepthHeadingFeedforward(**gains, cruise_speed=1.5,
                                                            feedforward_lead=0.3)}
seaway = uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, seed=0)

figure, axis = plt.subplots(figsize=(7, 3.5))
for name, law in laws.items():
    result = uvwaves.simulate(seaway=seaway, controller=law, vehicle=vehicle, duration=60.0)
    z = result.state[:, 2]
    rms = math.sqrt(np.mean((z[result.time >= 20.0] - 10.0) ** 2))
    print(f"{name}: RMS depth error from t = 20 s {rms:.3f} m")
    axis.plot(result.time, z, label=f"{name}: RMS {rms:.3f} m")
axis.axhline(10.0, color="k", linewidth=0.8, linestyle=":")
axis.invert_yaxis()
axis.set_xlabel("time t [s]")
axis.set_ylabel("depth z [m]")
axis.legend(fontsize="small")
figure.tight_layout()
