"""The floating vehicle's response to regular waves: the plant against capytaine.

``uvwaves vehicle rao FILE`` floats a vehicle file's hull with 1 % reserve
buoyancy at zero speed in regular head waves of a few millimetres and
compares its heave and pitch per metre of wave, from the plant's time
domain (the strip model), with capytaine's frequency-domain response of the
same hull: the added mass, radiation damping and wave excitation at each
frequency, the exact hydrostatic stiffness of the plant's closed-form
hydrostatics and the plant's linear pitch damping (docs/theory.rst §17).

The reference is the hull's physics only where the plant's buoyancy is the
BEM fluid's: :func:`displacing` gives the vehicle the mass that makes it so
(the paper's 88.7 kg in an ellipsoid of 86.94 kg of water would make the
plant's waterplane 3 % stiffer than the fluid capytaine solves for). An
ellipsoid is meshed on its wetted surface itself (its waterline exact). The
command takes only ellipsoids: a hull that is not symmetric fore and aft
(REMUS's) trims afloat and couples heave and pitch through its stiffness,
which :func:`reference_response` leaves out (for REMUS 100 its pitch comes out
about 28 times the wave slope at 0.5 rad/s: not a reference).
"""

import contextlib
import dataclasses
import json
import math
import sys

import numpy as np

from . import bem

__all__ = ["AMPLITUDE", "FREQUENCIES", "MESH", "displacing", "floating", "reference_response",
           "plant_response", "rao_table", "rao_command"]

#: The wave amplitude [m]: a few millimetres, the response linear.
AMPLITUDE = 0.003
#: The default wave frequencies [rad/s].
FREQUENCIES = (0.5, 1.0, 1.9, 2.8, 3.0)
#: capytaine's mesh (panels along, around the half hull).
MESH = (60, 24)
#: The degrees of freedom the head-sea response couples: surge, heave, pitch.
_COUPLED = (0, 2, 4)


def displacing(vehicle, reserve=bem.SURFACE_RESERVE):
    """``vehicle`` with ``reserve`` buoyancy and the mass that makes its
    buoyancy ``rho g`` times its wetted volume: ``rho V / (1 + reserve)``
    [kg], its inertia scaled with it (``Vehicle.tuned``)."""
    return vehicle.tuned(reserve_buoyancy=reserve,
                         mass=vehicle.rho * vehicle.hull.volume / (1.0 + reserve))


@dataclasses.dataclass(frozen=True)
class Floating:
    """A vehicle afloat: its CB depth [m], hydrostatic stiffness diagonal
    (heave [N/m], roll, pitch [N m/rad]), rigid-body mass matrix and
    capytaine body of its wetted hull (:func:`floating`)."""

    vehicle: object
    depth: float
    stiffness: np.ndarray
    rigid: np.ndarray
    body: object


def floating(vehicle, mesh=MESH):
    """The :class:`Floating` condition of ``vehicle`` (its own reserve
    buoyancy), with capytaine's body of its wetted hull on ``mesh``."""
    depth, stiffness, rigid = bem.floating_condition(vehicle, vehicle.reserve_buoyancy)
    wetted = hasattr(vehicle.hull, "wetted_panels")
    body = bem.hull_body(vehicle.hull, mesh, depth=depth, wetted=wetted)
    return Floating(vehicle, depth, stiffness, rigid, body if wetted else body.immersed_part())


def reference_response(condition, omega):
    """capytaine's surge, heave and pitch per metre of wave amplitude at
    ``omega`` [rad/s] in head waves (complex, time factor exp(-i omega t)):
    ``(-omega^2 (M_b + A) - i omega (B + D) + C) xi = X`` over the three
    coupled modes, ``D`` the plant's linear pitch damping."""
    vehicle = condition.vehicle
    added, damping = bem.radiation(condition.body, (omega,) * 6, vehicle.rho, vehicle.g)
    excitation = bem.excitation(condition.body, omega, 0.0, vehicle.rho, vehicle.g)
    modes = np.ix_(_COUPLED, _COUPLED)
    stiffness = np.diag((0.0, condition.stiffness[0], condition.stiffness[2]))
    viscous = np.diag((0.0, 0.0, vehicle.damping[1]))
    system = (-omega ** 2 * (condition.rigid + added)[modes]
              - 1j * omega * (damping[modes] + viscous) + stiffness)
    return np.linalg.solve(system, excitation[list(_COUPLED)])


def plant_response(condition, omega, wave_forcing="strip"):
    """The plant's heave [m] and pitch [rad] amplitudes per metre of wave at
    ``omega`` [rad/s] in a regular head wave of :data:`AMPLITUDE`, started at
    rest afloat: least squares from 40 s on over at least 60 wave periods,
    with the free oscillation the start sets ringing (its frequency searched
    within 5 % of the undamped one of the plant's own mass matrix and
    stiffness at the float)."""
    from uvwaves import Seaway, VehicleModel, simulate
    from uvwaves.dynamics import initial_state
    vehicle, depth = condition.vehicle, condition.depth
    start = initial_state((0.0, 0.0, depth))
    mass = VehicleModel.from_vehicle(vehicle).near_surface(start, Seaway.calm(), 0.0)[1]
    free = (math.sqrt(condition.stiffness[0] / mass[2, 2]),
            math.sqrt(condition.stiffness[2] / (mass[4, 4] - mass[0, 4] ** 2 / mass[0, 0])))
    run = simulate(vehicle=vehicle, seaway=Seaway.regular(AMPLITUDE, omega, 0.0, 0.0),
                   inputs=(0.0, 0.0, 0.0), duration=max(240.0, 60 * 2 * math.pi / omega),
                   step=0.01, state0=start, record_every=5, wave_forcing=wave_forcing)
    keep = run.time > 40.0
    t = run.time[keep]
    amplitudes = []
    for signal, ringing in ((run.z[keep], free[0]), (run.theta[keep], free[1])):
        best = None
        for frequency in ringing * np.linspace(0.95, 1.05, 101):
            basis = np.column_stack((np.ones_like(t), t, np.cos(omega * t), np.sin(omega * t),
                                     np.cos(frequency * t), np.sin(frequency * t)))
            coefficients, residual, *_ = np.linalg.lstsq(basis, signal, rcond=None)
            if best is None or residual[0] < best[0]:
                best = (residual[0], math.hypot(coefficients[2], coefficients[3]))
        amplitudes.append(best[1] / AMPLITUDE)
    return tuple(amplitudes)


def rao_table(vehicle, frequencies=FREQUENCIES, wave_forcing="strip", mesh=MESH,
              report=print):
    """One row a frequency: ``omega`` [rad/s], the plant's and capytaine's
    heave [m/m] and pitch [rad/m] amplitudes and their relative errors, for
    :func:`displacing` of ``vehicle`` afloat (one BEM solve and one run a
    frequency: some 10 s each)."""
    condition = floating(displacing(vehicle), mesh)
    rows = []
    for omega in frequencies:
        reference = np.abs(reference_response(condition, omega))
        heave, pitch = plant_response(condition, omega, wave_forcing)
        row = {"omega": omega, "heave": heave, "heave_bem": float(reference[1]),
               "heave_error": heave / reference[1] - 1.0, "pitch": pitch,
               "pitch_bem": float(reference[2]), "pitch_error": pitch / reference[2] - 1.0}
        rows.append(row)
        report(f"omega {omega:5.2f} rad/s: heave {heave:.4f} m/m (BEM {reference[1]:.4f}, "
               f"{100 * row['heave_error']:+.1f} %), pitch {pitch:.4f} rad/m (BEM "
               f"{reference[2]:.4f}, {100 * row['pitch_error']:+.1f} %)")
    return condition, rows


def rao_command(file, frequencies=None, wave_forcing="strip", json_output=False):
    """``uvwaves vehicle rao``: :func:`rao_table` of a vehicle file, printed
    (or as JSON)."""
    from uvwaves.vehicle_file import VehicleFileError, load_vehicle
    vehicle = load_vehicle(file)
    if vehicle.hull.shape != "ellipsoid":
        raise VehicleFileError(
            f"{file}: key 'hull.shape' = {vehicle.hull.shape!r} is not allowed here: must be "
            "'ellipsoid' (a hull symmetric fore and aft floats level, its heave and pitch "
            "stiffness uncoupled, as the reference takes them; another trims and couples them)")
    frequencies = tuple(frequencies) if frequencies else FREQUENCIES
    quiet = (lambda line: None) if json_output else print  # noqa: E731
    mass = displacing(vehicle).mass
    quiet(f"{vehicle.name}: afloat with {100 * bem.SURFACE_RESERVE:g} % reserve, its mass "
          f"{mass:.5g} kg so that its buoyancy is rho g times its wetted volume (its file's "
          f"{vehicle.mass:.5g} kg); regular head waves of {1000 * AMPLITUDE:g} mm, zero speed, "
          f"the {wave_forcing} model against capytaine ({MESH[0]} x {MESH[1]} panels)")
    with contextlib.redirect_stdout(sys.stderr if json_output else sys.stdout):
        # (capytaine's warnings, on the mesh's resolution say, print to stdout)
        condition, rows = rao_table(vehicle, frequencies, wave_forcing, report=quiet)
    if json_output:
        print(json.dumps({"vehicle": vehicle.name, "mass": mass, "floating_depth":
                          condition.depth, "wave_forcing": wave_forcing, "rows": rows}, indent=1))
    return 0
