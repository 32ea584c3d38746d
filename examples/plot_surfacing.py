"""
Surfacing: up on reserve buoyancy, awash, and down again
========================================================

The paper's vehicle with 1 % reserve buoyancy, 10 m deep in the paper's
Pierson-Moskowitz sea, its thrust cut and its planes neutral: it rises on its
reserve and breaks the surface at about 19 s, where only its wetted part
buoys it and the waves push only that part. Its 1 % reserve (8.7 N) does not
keep it there in a 2 m sea: the waves carry it down again, as deep as 6.6 m,
and it comes back to the surface three times before 90 s, its GPS antenna
(5 cm above the hull) clearing the water 3.6 % of the time from 25 s to
90 s. (With the deep added mass kept up to the surface it goes down to
4.4 m; no reference here checks that descent.) At 90 s the paper's law takes
over with a 5 m set-point and it dives. The run
is ``scenarios/surfacing.toml`` without the sensors, in process (the
scenario changes the law's parameters by its ``[[events]]``).

Near and at the surface the hull's added mass and wave-making damping are
capytaine's for its submergence (docs/theory.rst, section 17), each mode's
at the floating hull's natural frequency; green water, slamming and spray
are left out.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import uvwaves

vehicle = uvwaves.VehicleParameters(reserve_buoyancy=0.01)
seaway = uvwaves.Seaway.pierson_moskowitz(10.0, n_waves=15, seed=0)
adrift = uvwaves.DepthHeadingPD(depth_setpoint=0.0, thrust_command=0.0, moment_limit=0.0)
dive = uvwaves.DepthHeadingPD(depth_setpoint=5.0)
up = uvwaves.simulate(vehicle, seaway=seaway, controller=adrift, duration=90.0,
                      state0=uvwaves.initial_state(position=(0.0, 0.0, 10.0)), record_every=5)
down = uvwaves.simulate(vehicle, seaway=seaway, controller=dive, duration=60.0,
                        state0=up.state[-1], start_time=90.0, record_every=5)
time = np.concatenate((up.time, down.time[1:]))
states = np.concatenate((up.state, down.state[1:]))
model = uvwaves.VehicleModel.from_parameters(vehicle)
outputs = [model.outputs(state, seaway, t) for t, state in zip(time, states)]
wetted = np.array([o["wetted_fraction"] for o in outputs])
clearance = np.array([o["antenna_clearance"] for o in outputs])
awash = (time > 25.0) & (time < 90.0)
print(f"from 25 s to 90 s: the hull through the surface {100 * np.mean(wetted[awash] < 1):.0f} % "
      f"of the time, the antenna clear by 5 cm {100 * np.mean(clearance[awash] >= 0.05):.1f} %")

figure, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 6.5))
axes[0].plot(time, states[:, 2], label="CB depth z")
axes[0].plot(time, [-o["wave_elevation"] for o in outputs], color="0.6", linewidth=0.6,
             label="the surface over it")
axes[0].step((0.0, 90.0, 150.0), (0.0, 5.0, 5.0), where="post", color="C3", linestyle="--",
             label="set-point")
axes[0].invert_yaxis()
axes[0].set_ylabel("depth [m]")
axes[0].legend(fontsize="small", loc="lower right")
axes[1].plot(time, [math.degrees(o["theta"]) for o in outputs])
axes[1].set_ylabel("pitch θ [deg]")
axes[2].plot(time, clearance, color="C4", label="antenna above the water")
axes[2].fill_between(time, 0, 1, where=wetted < 1.0, color="C2", alpha=0.25,
                     transform=axes[2].get_xaxis_transform(), label="hull through the surface")
axes[2].axhline(0.0, color="0.4", linewidth=0.8)
axes[2].set_ylim(-2.0, 0.5)
axes[2].set_ylabel("height [m]")
axes[2].set_xlabel("time t [s]")
axes[2].legend(fontsize="small", loc="lower right")
figure.tight_layout()
