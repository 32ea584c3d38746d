"""
The sensors: an IMU's Allan deviation and a depth through the sensor
====================================================================

What the Sensors FMU puts out (docs/theory.rst §14), run here on arrays by
:class:`uvwaves.fastpath.FastSensors`. Left: a gyro at rest for 1000 s at
100 Hz, white noise and a bias random walk exaggerated (K = 1e-4 rad/s per
root second) so that both show: the Allan deviation falls as tau^-1/2 and
then rises as tau^+1/2, as theory says. Right: a depth signal through the
default depth sensor (a Keller Series 33X-class sensor: 10 Hz, 5 mm noise,
a 1 cm bias, 2 mm steps, a 0.1 s lag).
"""

import dataclasses
import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves
from uvwaves.fastpath import FastSensors
from uvwaves.sensors import IDEAL, SENSED

step, n = 0.01, 100_000
gyro = dataclasses.replace(IDEAL, rate_noise=1e-3, rate_bias_walk=1e-4)
rate = FastSensors(gyro).run(np.zeros((n, len(SENSED))), step)[:, SENSED.index("p")]
sizes = np.unique(np.logspace(0, math.log10(n // 8), 40).astype(int))
tau, deviation = uvwaves.allan_deviation(rate, step, sizes)
theory = np.sqrt(1e-3 ** 2 * step / tau + 1e-4 ** 2 * tau / 3)

time = np.arange(0.0, 6.0, step)
true = np.zeros((len(time), len(SENSED)))
true[:, 0] = 10.0 + 0.3 * np.sin(2 * math.pi * time / 4.0)
true[:, SENSED.index("antenna_clearance")] = -10.0   # the GPS under water
depth = FastSensors(uvwaves.SensorSettings()).run(true, step)[:, 0]

figure, (left, right) = plt.subplots(1, 2, figsize=(9.5, 4))
left.loglog(tau, deviation, "o", markersize=3, label="measured (1e5 samples)")
left.loglog(tau, theory, "-", label=r"$\sqrt{\sigma^2\Delta/\tau + K^2\tau/3}$")
left.set_xlabel("averaging time tau [s]")
left.set_ylabel("Allan deviation of the rate [rad/s]")
left.legend(fontsize="small")
right.plot(time, true[:, 0], label="true depth")
right.step(time, depth, where="post", label="measured")
right.invert_yaxis()
right.set_xlabel("time t [s]")
right.set_ylabel("depth z [m]")
right.legend(fontsize="small")
figure.tight_layout()
print(f"Allan deviation: minimum {deviation.min():.2e} rad/s at tau = {tau[deviation.argmin()]:.2g} s")
