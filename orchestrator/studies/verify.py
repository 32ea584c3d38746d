"""``uvwaves verify``: the headline checks of the physics with what they
measure and what each is required to meet (the figures of docs/theory.rst)."""

import json

import numpy as np

from .monolithic import PAPER_CASES, paper_seaway

__all__ = ["verify_command", "verification_figures", "format_figures"]


def verification_figures():
    """The headline checks of the physics, as (name, measured, requirement) rows."""
    import uvwaves
    from uvwaves import verification

    rows = []
    for name, drift in verification.kirchhoff_drifts().items():
        rows.append((f"Kirchhoff limit, 100 s: relative drift of {name}", drift, "< 1e-9"))
    restoring = verification.restoring_drifts()
    rows.append(("restoring only, 100 s: relative drift of E + U",
                 restoring["energy_plus_potential"], "< 1e-9"))
    for heading in (0.0, 0.7):
        rows.append((f"single wave (heading {heading} rad), 60 s: Jacobi integral drift",
                     verification.jacobi_drift(heading)[0], "< 1e-9"))
    rows.append(("neutral body vs fluid particle after 40 s [m]",
                 verification.fluid_following_error()[0], "< 1e-6"))
    orders = verification.rk4_orders()[1]
    rows.append(("RK4 observed orders (h = 0.04/0.02, 0.02/0.01)",
                 ", ".join(f"{order:.3f}" for order in orders), "4 +- 0.3"))
    cylinder = verification.cylinder_agreement()
    rows.append(("cylinder (paper case): first-harmonic relative difference",
                 cylinder["first_harmonic_rel"], "< 1e-6"))
    rows.append(("cylinder: mean-force ratio model/exact vs ka/I1(2ka)",
                 f"{cylinder['mean_ratio']:.9f} vs {cylinder['mean_ratio_theory']:.9f}",
                 "equal to 1e-6"))
    sensors = verification.sensor_statistics()
    rows.append(("sensors, 1e5 samples: depth noise mean - bias [sampling errors]",
                 sensors["depth_mean_sigmas"], "< 3"))
    rows.append(("sensors, 1e5 samples: depth noise deviation - sigma [sampling errors]",
                 sensors["depth_std_sigmas"], "< 3"))
    rows.append(("sensors: gyro Allan deviation slopes (tau <= 0.1 s, >= 50 s)",
                 f"{sensors['allan_slope_short']:.3f}, {sensors['allan_slope_long']:.3f}",
                 "-0.5 +- 0.05, +0.5 +- 0.15"))
    servo = verification.servo_response()
    rows.append(("fin servo, 20 deg step through its 0.1 s lag: error from the exponential "
                 "[rad]", servo["lag_error"], "< 1e-12"))
    rows.append(("fin servo, rate-limited: the ramp's slope [deg/s]",
                 f"{np.degrees(servo['ramp_slope']):.9f}", "30"))
    rows.append(("fin servo, rate-limited: error from the ramp, then the lag [rad]",
                 servo["ramp_error"], "< 1e-12"))
    lift = verification.fin_lift_errors()
    rows.append(("fin lift in steady flow: relative error from 1/2 rho S C_La delta u^2",
                 lift["lift_error"], "< 1e-12"))
    rows.append(("fin angle of attack in a regular wave: error from eq. (5) by hand [rad]",
                 lift["wave_angle_error"], "< 1e-12"))
    controller = uvwaves.DepthHeadingPD()
    for case in PAPER_CASES:
        result = uvwaves.simulate(seaway=paper_seaway(case, 0), controller=controller,
                                  duration=60.0, step=0.01)
        depth = result.z[result.time >= 15.0]
        heading = np.degrees(result.psi[result.time >= 30.0])
        rows.append((f"{case}: depth range for t >= 15 s [m]",
                     f"[{depth.min():.4f}, {depth.max():.4f}]", "bounded about 10"))
        rows.append((f"{case}: heading range for t >= 30 s [deg]",
                     f"[{heading.min():.4f}, {heading.max():.4f}]", "within 0.5 of 10"))
    return rows


def format_figures(rows):
    """The rows as an aligned table, one line each."""
    width = max(len(name) for name, _, _ in rows)
    return "\n".join(f"{name:<{width}}  "
                     f"{(f'{measured:.3g}' if isinstance(measured, float) else measured):>28}  "
                     f"({requirement})" for name, measured, requirement in rows)


def verify_command(json_output=False):
    """``uvwaves verify``: print the figures (a table, or JSON); returns 0."""
    rows = verification_figures()
    print(json.dumps({name: measured for name, measured, _ in rows}, indent=2) if json_output
          else format_figures(rows))
    return 0
