"""The added mass and wave damping near the surface (uvwaves.radiation,
docs/theory.rst §17): the shipped table against capytaine, the rule that
carries it to other hulls, its interpolation, and the floating vehicle's
motion with it."""

import dataclasses
import json
import math
import pathlib

import numpy as np
import pytest

from uvwaves import Seaway, VehicleModel, VehicleParameters, ellipsoid_surface_table
from uvwaves.dynamics import initial_state
from uvwaves.ellipsoid import added_mass as lamb_added_mass
from uvwaves.ellipsoid import surface_radiation
from uvwaves.hull import EllipsoidHull
from uvwaves.hydrostatics import cap_fraction
from uvwaves.radiation import SurfaceRadiation, scaled_table

SEMI_AXES = ellipsoid_surface_table.SEMI_AXES


def bem_study():
    pytest.importorskip("capytaine", reason="the BEM checks need capytaine (pip install -e '.[bem]')")
    from uvwaves_orchestrator.studies import bem
    return bem


def dimensionless(bem, hull, depth, omegas, mesh, rho=1025.0, g=9.81):
    """capytaine's added-mass change and damping of ``hull`` at CB ``depth``,
    dimensionless as the shipped table (radiation.scaled_table)."""
    unbounded = bem.added_mass(bem.hull_body(hull, mesh), rho)
    added, damping = bem.radiation(bem.hull_body(hull, mesh, depth=depth).immersed_part(),
                                   omegas, rho, g)
    deep = np.diag(lamb_added_mass(*hull.semi_axes, rho))
    scale = np.sqrt(np.outer(deep, deep))
    return (added - unbounded) / scale, damping / (scale * math.sqrt(g / hull.semi_axes[2]))


def test_the_shipped_table_is_capytaines():
    """The table at 0.94 half heights (just above the floating depth),
    recomputed on its two meshes and extrapolated as ``uvwaves vehicle
    surface`` does: its entries between the modes taken at the heave's
    frequency (surge, sway, heave, yaw; one solve a mesh) within 1e-4 of
    the largest of the matrix (the table sets entries below that to 0, the
    BEM's round-off of the terms the hull's symmetry makes zero; the others
    agree within 1e-9)."""
    bem = bem_study()
    k = ellipsoid_surface_table.DEPTHS.index(0.94)
    heave = ellipsoid_surface_table.FREQUENCIES[2]
    modes = [j for j in range(6) if ellipsoid_surface_table.FREQUENCIES[j] == heave]
    hull = EllipsoidHull(*SEMI_AXES)
    computed = [dimensionless(bem, hull, 0.94 * SEMI_AXES[2], (heave,) * 6, mesh)
                for mesh in ellipsoid_surface_table.MESHES]
    ratio = ellipsoid_surface_table.MESHES[1][0] / ellipsoid_surface_table.MESHES[0][0]
    for index, shipped in ((0, ellipsoid_surface_table.ADDED_MASS),
                           (1, ellipsoid_surface_table.DAMPING)):
        coarse, fine = computed[0][index], computed[1][index]
        expected = fine + (fine - coarse) / (ratio ** 2 - 1.0)
        got = np.array(shipped[36 * k:36 * k + 36]).reshape(6, 6)
        for i in modes:
            for j in modes:
                limit = (1e-4 if got[i, j] == 0.0 else 1e-9) * np.max(np.abs(got))
                assert abs(got[i, j] - expected[i, j]) <= limit, (i, j)


def test_the_table_is_dimensionless_under_froude_scaling():
    """The rule that carries the table to other dimensions is exact for a hull
    scaled alike in all directions with the frequencies as sqrt(g / c):
    capytaine's coefficients of the hull twice as large, twice as deep, at
    1/sqrt(2) the frequencies, made dimensionless, are the hull's (1e-6 of
    the largest; one coarse mesh)."""
    bem = bem_study()
    omegas = ellipsoid_surface_table.FREQUENCIES
    small = dimensionless(bem, EllipsoidHull(*SEMI_AXES), 0.2, omegas, (20, 8))
    large = dimensionless(bem, EllipsoidHull(*(2.0 * np.array(SEMI_AXES))), 0.4,
                          tuple(omega / math.sqrt(2.0) for omega in omegas), (20, 8))
    for one, other in zip(small, large):
        assert np.max(np.abs(one - other)) <= 1e-6 * np.max(np.abs(one))


def test_the_table_goes_to_the_deep_model_continuously():
    """Interpolated between its depths, the table's matrices move by at most
    their largest slope times a depth change of 1e-9 m across every depth of
    the table; from the last one on the model is the deep one, the matrices
    there the deep ones to the bit."""
    model = VehicleModel.from_parameters(VehicleParameters(reserve_buoyancy=0.01))
    table = model.surface_radiation
    calm = Seaway.calm()
    slopes = [np.max(np.abs(np.diff(values, axis=0)), axis=(1, 2)) / np.diff(table.depths)
              for values in (model.surface_fluid, model.surface_mass, model.surface_damping)]
    epsilon = 1e-9
    for depth in table.depths[:-1]:
        above, below = (model.near_surface(initial_state((0.0, 0.0, depth + offset)), calm, 0.0)
                        for offset in (-epsilon, epsilon))
        for i, slope in enumerate(slopes):
            change = np.max(np.abs(below[i] - above[i]))
            assert change <= 2 * epsilon * np.max(slope) + 1e-15 * np.max(np.abs(above[i]))
    np.testing.assert_array_equal(model.surface_fluid[-1], model.fluid_mass)
    np.testing.assert_array_equal(model.surface_mass[-1], model.mass_matrix)
    assert not np.any(model.surface_damping[-1])
    assert model.near_surface(initial_state((0.0, 0.0, table.deepest)), calm, 0.0) is None
    assert model.near_surface(initial_state((0.0, 0.0, table.deepest - 1e-9)), calm, 0.0)


def test_a_new_density_scales_the_table():
    parameters = VehicleParameters(rho=1000.0)
    table, paper = parameters.vehicle().surface_radiation, VehicleParameters().vehicle().surface_radiation
    np.testing.assert_allclose(table.added_mass, paper.added_mass * (1000.0 / 1025.0), rtol=1e-14)
    np.testing.assert_allclose(table.damping, paper.damping * (1000.0 / 1025.0), rtol=1e-14)
    np.testing.assert_array_equal(table.depths, paper.depths)


def test_bad_tables_are_refused_by_name():
    depths = (0.0, 0.1, 0.5)
    zeros = np.zeros((3, 6, 6))
    with pytest.raises(ValueError, match="'surface_radiation.depths'.*increasing"):
        SurfaceRadiation((0.0, 0.5, 0.1), zeros, zeros)
    with pytest.raises(ValueError, match="'surface_radiation.damping'.*3 finite 6 x 6"):
        SurfaceRadiation(depths, zeros, np.zeros((2, 6, 6)))
    ones = np.ones((3, 6, 6))
    with pytest.raises(ValueError, match="'surface_radiation.added_mass'.*zero at the last"):
        SurfaceRadiation(depths, ones, zeros)
    assert dataclasses.replace(scaled_table(depths, zeros.ravel(), zeros.ravel(), 0.15,
                                            np.ones(6), 9.81)).deepest == pytest.approx(0.075)
    assert surface_radiation(1.0, 0.135, 0.15, 1025.0, 9.81).deepest == pytest.approx(
        ellipsoid_surface_table.DEPTHS[-1] * 0.15)


def waterplane_and_volume(vertices, faces, depth):
    """The waterline's vertices (z = -depth, fore to aft), the waterplane's
    area (the polygon they span with their mirror) and the wetted volume
    (the integral of x n_x over the panels, triangles, both halves; the
    waterplane adds nothing to it) of a half mesh of the wetted surface."""
    line = vertices[np.abs(vertices[:, 2] + depth) < 1e-15]
    line = line[np.argsort(line[:, 0])]
    area = np.sum(np.diff(line[:, 0]) * (line[1:, 1] + line[:-1, 1]))
    volume = 0.0
    for quad in faces:
        for corners in ((quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])):
            p = vertices[list(corners)]
            volume += p[:, 0].mean() * 0.5 * np.cross(p[1] - p[0], p[2] - p[0])[0]
    return line, area, 2.0 * abs(volume)


@pytest.mark.parametrize("submergence", (0.8828, 0.3, -0.5))
def test_the_wetted_surface_mesh_carries_the_waterline(submergence):
    """The mesh of the level hull's wetted surface the floating checks give
    capytaine (EllipsoidHull.wetted_panels) at CB depths 0.88 c (floating),
    0.3 c and -0.5 c: its waterline vertices on the exact waterline ellipse
    (1e-12), nothing above the surface, and the waterplane's area and the
    wetted volume converging to the closed forms as the square of the
    panels' size (the error at least 3 times smaller at twice the panels;
    measured at the floating depth: the area -8.4e-3, -2.1e-3, -5.2e-4 on
    30 x 12, 60 x 24, 120 x 48 panels, against capytaine's clipping of the
    whole hull's mesh: -5.9e-2, -1.5e-2, -3.5e-3)."""
    hull = EllipsoidHull(*SEMI_AXES)
    a, b, c = SEMI_AXES
    depth = submergence * c
    area = math.pi * a * b * (1.0 - submergence ** 2)
    volume = hull.volume * cap_fraction(1.0 + submergence)
    errors = []
    for mesh in ((30, 12), (60, 24), (120, 48)):
        vertices, faces = hull.wetted_panels(*mesh, depth)
        line, got_area, got_volume = waterplane_and_volume(vertices, faces, depth)
        assert len(line) > mesh[0] // 3
        assert np.max(np.abs((line[:, 0] / a) ** 2 + (line[:, 1] / b) ** 2
                             - (1.0 - submergence ** 2))) < 1e-12
        assert np.min(vertices[:, 2]) >= -depth - 1e-15
        errors.append((abs(got_area / area - 1.0), abs(got_volume / volume - 1.0)))
    for coarse, fine in zip(errors, errors[1:]):
        assert fine[0] < coarse[0] / 3.0 and fine[1] < coarse[1] / 3.0
    assert errors[1][0] < 3e-3 and errors[1][1] < 4e-3


# --------------------------------------------------------------------------
# the floating vehicle against capytaine's frequency-domain response

#: away from the pitch (1.54 rad/s) and heave (2.35 rad/s) resonances by 15 % or more
RAO_FREQUENCIES = (0.5, 1.9, 2.8, 3.0)


def seakeeping_study():
    bem_study()
    from uvwaves_orchestrator.studies import seakeeping
    return seakeeping


@pytest.fixture(scope="module")
def floating():
    """The paper's vehicle with 1 % reserve and the mass that makes its
    buoyancy rho g times its wetted volume, as in the BEM's fluid (86.08 kg:
    ``seakeeping.displacing``), afloat, with the capytaine body of its wetted
    hull (the mesh of the wetted surface itself, whose waterline is exact)."""
    seakeeping = seakeeping_study()
    return seakeeping.floating(seakeeping.displacing(VehicleParameters().vehicle()))


def test_a_displacing_vehicle_has_the_buoyancy_of_the_bem_fluid():
    """``seakeeping.displacing``: the plant's buoyancy, (1 + r) times the
    weight over the volume, is then rho g V exactly; the paper's 88.7 kg
    would make it 3 % more. The inertia scales with the mass."""
    seakeeping = seakeeping_study()
    paper = VehicleParameters(reserve_buoyancy=0.01).vehicle()
    vehicle = seakeeping.displacing(paper)
    buoyancy = lambda v: (1.0 + v.reserve_buoyancy) * v.mass * v.g   # noqa: E731
    assert buoyancy(vehicle) == pytest.approx(vehicle.rho * vehicle.g * vehicle.hull.volume,
                                              rel=1e-14)
    np.testing.assert_allclose(vehicle.inertia, paper.inertia * vehicle.mass / paper.mass,
                               rtol=1e-14)
    assert buoyancy(paper) / buoyancy(vehicle) == pytest.approx(1.0304, abs=1e-4)


def test_the_floating_vehicle_heaves_and_pitches_in_head_waves_as_capytaine(floating):
    """Afloat at zero speed in regular head waves of 3 mm, the vehicle's heave
    and pitch per metre of wave at omega = 0.5-3 rad/s away from its
    resonances (the strip model), against capytaine's frequency-domain
    response of the same hull (its added mass, damping and excitation at
    each frequency, on the mesh of its wetted surface; ``uvwaves vehicle
    rao`` prints the same): heave within 10 %, pitch within 15 %, the issue's
    bound (measured: heave +0.3 / +3.0 / -6.3 / -2.1 %, pitch +1.3 / +10.6 /
    +2.7 / +2.3 % at 0.5 / 1.9 / 2.8 / 3 rad/s; at 1 rad/s, left out for the
    suite's time, +0.6 % and -1.4 %). The pitch holds because the strip
    sections' added masses follow the table's near the surface
    (``VehicleModel.surface_sections``): with the deep ones it was -40 % at
    1.9 rad/s and -22 % at 2.8. The long-wave heave limit is 1 m/m in both.
    The point model's heave, the flow taken at the CB, is 25 % above BEM's
    at 2.8 rad/s (docs/theory.rst §17)."""
    seakeeping = seakeeping_study()
    lines, worst = [], [0.0, 0.0]
    for omega in RAO_FREQUENCIES:
        reference = np.abs(seakeeping.reference_response(floating, omega))[1:]
        got = seakeeping.plant_response(floating, omega)
        errors = [value / expected - 1.0 for value, expected in zip(got, reference)]
        worst = [max(old, abs(error)) for old, error in zip(worst, errors)]
        lines.append(f"omega {omega:4.2f}: heave {got[0]:.4f} m/m (BEM {reference[0]:.4f}, "
                     f"{100 * errors[0]:+.1f} %), pitch {got[1]:.4f} rad/m (BEM "
                     f"{reference[1]:.4f}, {100 * errors[1]:+.1f} %)")
    print("\nstrip model:\n" + "\n".join(lines))
    assert worst[0] < 0.10 and worst[1] < 0.15, "\n".join(lines)


def free_frequency(vehicle, displacement):
    """The plant's free oscillation frequency [rad/s] afloat in calm water,
    started at rest with ``displacement`` (index 2: heave [m], 4: pitch
    [rad]) from rest: upward zero crossings over 120 s."""
    from uvwaves import simulate
    bem = bem_study()
    depth = bem.floating_condition(vehicle)[0]
    index, size = displacement
    position, euler = [0.0, 0.0, depth + (size if index == 2 else 0.0)], [0.0, 0.0, 0.0]
    euler[1] = size if index == 4 else 0.0
    run = simulate(vehicle=vehicle, seaway=Seaway.calm(), inputs=(0.0, 0.0, 0.0),
                   duration=120.0, step=0.005, state0=initial_state(position, euler))
    signal = (run.z - depth) if index == 2 else run.theta
    up = np.flatnonzero((signal[:-1] < 0.0) & (signal[1:] >= 0.0))
    exact = run.time[up] - signal[up] / (signal[up + 1] - signal[up]) * 0.005
    return 2 * math.pi / np.mean(np.diff(exact))


def test_the_floating_vehicles_resonances_are_capytaines(floating):
    """The heave and pitch natural frequencies of the floating vehicle (free
    oscillations of 0.1 mm and 0.005 rad, its damping that small) against
    capytaine's undamped resonances of the same hull, iterated on its added
    mass at each frequency: heave sqrt(C33 / (m + A33)), pitch with surge
    free, C55 = omega^2 (M55 - M15^2 / M11) (M = M_b + A): within 3 %
    (measured 2.3336 against 2.3406 rad/s and 1.5410 against 1.5415)."""
    bem = bem_study()
    vehicle, stiffness, rigid, body = (floating.vehicle, floating.stiffness, floating.rigid,
                                       floating.body)
    heave, pitch = ellipsoid_surface_table.FREQUENCIES[2], ellipsoid_surface_table.FREQUENCIES[4]
    for _ in range(2):      # from the table's (uncoupled) frequencies: converged to 1e-4
        added, _ = bem.radiation(body, (heave,) * 6, vehicle.rho, vehicle.g)
        heave = math.sqrt(stiffness[0] / (rigid[2, 2] + added[2, 2]))
        added, _ = bem.radiation(body, (pitch,) * 6, vehicle.rho, vehicle.g)
        mass = rigid + added
        pitch = math.sqrt(stiffness[2] / (mass[4, 4] - mass[0, 4] ** 2 / mass[0, 0]))
    heave_plant = free_frequency(vehicle, (2, 1e-4))
    pitch_plant = free_frequency(vehicle, (4, 0.005))
    print(f"\nheave {heave_plant:.4f} rad/s (BEM {heave:.4f}), pitch {pitch_plant:.4f} "
          f"(BEM {pitch:.4f})")
    assert heave_plant == pytest.approx(heave, rel=0.03)
    assert pitch_plant == pytest.approx(pitch, rel=0.03)


def test_remus_carries_a_surface_table_of_its_own_hull():
    """REMUS 100's hull-coefficients file holds its near-surface table
    (``uvwaves vehicle surface vehicles/remus100.toml``), of this vehicle:
    computed where the plant floats it with 1 % reserve (its CB's depth
    again within 1e-9 m), over submergences from half out to 17 radii down,
    and the vehicle loads with it, zero at its last depth."""
    from uvwaves.vehicle_file import load_vehicle, read_vehicle_file
    from uvwaves_orchestrator.studies.bem import SURFACE_RESERVE, floating_condition
    root = pathlib.Path(__file__).resolve().parents[1] / "vehicles"
    remus = load_vehicle(root / "remus100.toml")
    stored = read_vehicle_file(root / "remus100.hull.toml")["surface_radiation"]
    assert stored["reserve"] == SURFACE_RESERVE
    assert floating_condition(remus)[0] == pytest.approx(stored["floating_depth"], abs=1e-9)
    table = remus.surface_radiation
    assert table.depths[0] == 0.0
    assert table.deepest == pytest.approx(17.0 * stored["half_height"])
    assert stored["half_height"] == pytest.approx(remus.hull.diameter / 2, rel=1e-3)
    model = VehicleModel.from_vehicle(remus)
    assert np.all([np.min(np.linalg.eigvalsh(mass)) > 0.0 for mass in model.surface_mass])


def test_vehicle_rao_prints_the_plant_against_capytaine(capsys):
    """``uvwaves vehicle rao FILE --omega W --json``: the rows the heave test
    judges (heave +3.0 %, pitch +10.6 % at 1.9 rad/s) and the mass the
    comparison gives the vehicle; its stdout is the JSON alone
    (capytaine's warnings go to stderr)."""
    seakeeping_study()
    from uvwaves_orchestrator.cli import main
    file = pathlib.Path(__file__).resolve().parents[1] / "vehicles" / "paper_ellipsoid.toml"
    assert main(["vehicle", "rao", str(file), "--omega", "1.9", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["mass"] == pytest.approx(86.083, abs=1e-3)
    (row,) = printed["rows"]
    assert row["omega"] == 1.9 and abs(row["heave_error"]) < 0.10 \
        and abs(row["pitch_error"]) < 0.15
    for mode in ("heave", "pitch"):
        assert row[f"{mode}_error"] == pytest.approx(row[mode] / row[f"{mode}_bem"] - 1.0,
                                                     rel=1e-12)


def test_vehicle_rao_refuses_a_hull_that_trims_afloat(capsys):
    """REMUS's Myring hull is not symmetric fore and aft: the reference's
    uncoupled stiffness does not hold for it, and the command says so."""
    seakeeping_study()
    from uvwaves_orchestrator.cli import main
    file = pathlib.Path(__file__).resolve().parents[1] / "vehicles" / "remus100.toml"
    assert main(["vehicle", "rao", str(file)]) == 2
    error = capsys.readouterr().err
    assert "key 'hull.shape' = 'myring' is not allowed here: must be 'ellipsoid'" in error
