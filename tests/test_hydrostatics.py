"""The wetted part of the ellipsoidal hull under a plane surface (uvwaves.hydrostatics)."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, optimize

from uvwaves import Seaway, VehicleModel, simulate
from uvwaves.attitude import quaternion_from_euler, rotation_matrix
from uvwaves.dynamics import initial_state
from uvwaves.hull import CLEARANCE_DISCS, _cosine_stations
from uvwaves.hydrostatics import cap_fraction, disc_shares, wetted_discs, wetted_ellipsoid
from uvwaves.radiation import SurfaceRadiation
from uvwaves.vehicle import VehicleParameters
from uvwaves.vehicle_file import load_vehicle

ROOT = Path(__file__).resolve().parent.parent

PAPER = VehicleParameters()
SEMI_AXES = np.array((PAPER.length / 2, PAPER.beam / 2, PAPER.draft / 2))


def wetted_by_slices(semi_axes, rotation, depth, slope):
    """Wetted volume fraction and centroid (body axes) by integrating over
    the hull's body-x slices, each an ellipse (b s, c s), s = sqrt(1 - x^2/a^2),
    cut by the plane's line: the circular segment's area and first moment
    after the ellipse's map to the unit disc, quadrature over x with the
    points where the line touches a slice (the roots of a quadratic) as
    breakpoints."""
    a, b, c = semi_axes
    n0, n1, n2 = rotation.T @ np.array((slope[0], slope[1], 1.0))
    across = math.hypot(n1 * b, n2 * c)   # the line's normal in the disc, over s

    def slice_(x):
        """(area, y moment, z moment) of the wet part of the slice at x."""
        scale = math.sqrt(max(0.0, 1.0 - (x / a) ** 2))
        if scale == 0.0:
            return 0.0, 0.0, 0.0
        t = (depth + n0 * x) / (across * scale)   # wet: w . v > -t in the unit disc
        if t >= 1.0:
            return math.pi * b * c * scale ** 2, 0.0, 0.0
        if t <= -1.0:
            return 0.0, 0.0, 0.0
        area = math.acos(-t) + t * math.sqrt(1.0 - t * t)
        first = 2.0 / 3.0 * (1.0 - t * t) ** 1.5
        disc_to_slice = b * c * scale ** 2
        return (disc_to_slice * area, disc_to_slice * first * b * scale * (n1 * b / across),
                disc_to_slice * first * c * scale * (n2 * c / across))

    # (depth + n0 x)^2 = across^2 (1 - x^2 / a^2): the slices the line touches
    roots = np.roots((n0 ** 2 + (across / a) ** 2, 2 * depth * n0, depth ** 2 - across ** 2))
    points = [float(root.real) for root in roots if abs(root.imag) < 1e-12 and abs(root) < a]

    def integral(function):
        return integrate.quad(function, -a, a, points=points or None, epsabs=1e-16,
                              epsrel=1e-13, limit=200)[0]

    volume = 4.0 / 3.0 * math.pi * a * b * c
    wet = integral(lambda x: slice_(x)[0])
    centroid = np.array([integral(lambda x: x * slice_(x)[0]), integral(lambda x: slice_(x)[1]),
                         integral(lambda x: slice_(x)[2])]) / wet
    return wet / volume, centroid


def random_cases(n, seed):
    """Attitudes, slopes and depths at which the plane cuts the paper's hull."""
    generator = np.random.default_rng(seed)
    for _ in range(n):
        euler = generator.uniform((-0.6, -0.8, -math.pi), (0.6, 0.8, math.pi))
        rotation = rotation_matrix(quaternion_from_euler(*euler))
        slope = generator.uniform(-0.3, 0.3, 2)
        towards_water = SEMI_AXES * (rotation.T @ np.array((*slope, 1.0)))
        reach = math.sqrt(towards_water @ towards_water)
        yield rotation, generator.uniform(-0.95, 0.95) * reach, slope


@pytest.mark.parametrize("case", list(random_cases(6, seed=3)), ids=lambda _: "")
def test_the_wetted_ellipsoid_matches_a_quadrature_over_the_hull(case):
    """The closed-form cap (the unit ball's) against a quadrature of the
    hull's slices (the unit disc's segments): volume fraction and centroid
    within 1e-9 (of the volume, of the semi-axes)."""
    rotation, depth, slope = case
    fraction, centroid = wetted_ellipsoid(SEMI_AXES, rotation, depth, slope)
    expected_fraction, expected_centroid = wetted_by_slices(SEMI_AXES, rotation, depth, slope)
    assert 0.0 < fraction < 1.0
    assert fraction == pytest.approx(expected_fraction, abs=1e-9)
    assert np.max(np.abs(centroid - expected_centroid) / SEMI_AXES) < 1e-9


def test_the_level_ellipsoid_follows_the_closed_form_over_the_whole_crossing():
    """Level hull, flat surface, the CB at depth d in [-c, c]: the wetted
    volume is pi a b [(c + d) - (c^3 + d^3) / (3 c^2)] and its centroid's z
    pi a b [(c^2 - d^2) / 2 - (c^4 - d^4) / (4 c^2)] / V_wet (slices of the
    hull), within 1e-12; nothing is wet above d = -c, all of it below d = c."""
    a, b, c = SEMI_AXES
    level = np.eye(3)
    for d in np.linspace(-c, c, 41)[1:-1]:
        fraction, centroid = wetted_ellipsoid(SEMI_AXES, level, d)
        wet = math.pi * a * b * ((c + d) - (c ** 3 + d ** 3) / (3 * c ** 2))
        moment = math.pi * a * b * ((c ** 2 - d ** 2) / 2 - (c ** 4 - d ** 4) / (4 * c ** 2))
        assert fraction == pytest.approx(wet / (4 / 3 * math.pi * a * b * c), abs=1e-12)
        assert centroid[:2] == pytest.approx((0.0, 0.0), abs=1e-15)
        assert centroid[2] == pytest.approx(moment / wet, abs=1e-12)
    assert wetted_ellipsoid(SEMI_AXES, level, -c)[0] == 0.0
    assert wetted_ellipsoid(SEMI_AXES, level, c)[0] == 1.0
    assert cap_fraction(1.0) == 0.5 and cap_fraction(2.0) == 1.0


@pytest.mark.parametrize("case", list(random_cases(20, seed=5)), ids=lambda _: "")
def test_the_wet_and_dry_parts_balance(case):
    """The hull is symmetric about its centre: the part wet at depth -d is the
    part dry at d turned about the CB, so f(d) + f(-d) = 1 and the first
    moments f(d) c(d) and f(-d) c(-d) are equal (within 1e-15)."""
    rotation, depth, slope = case
    wet, centroid = wetted_ellipsoid(SEMI_AXES, rotation, depth, slope)
    other, other_centroid = wetted_ellipsoid(SEMI_AXES, rotation, -depth, slope)
    assert wet + other == pytest.approx(1.0, abs=1e-15)
    assert np.max(np.abs(wet * centroid - other * other_centroid)) < 1e-15


@pytest.mark.parametrize("case", list(random_cases(20, seed=7)), ids=lambda _: "")
def test_the_wetted_volume_is_continuous_through_the_crossing(case):
    """A plane moved down by epsilon = 1e-9 m wets at most epsilon times the
    hull's largest horizontal section (the central one, pi a b c / |diag(abc)
    R^T i3|): the buoyancy moves by at most rho g times that area and epsilon.
    At the touching depths the fraction leaves 0 and reaches 1 with zero slope."""
    rotation, _, _ = case
    towards_water = SEMI_AXES * rotation[2]
    reach = math.sqrt(towards_water @ towards_water)
    largest = math.pi * np.prod(SEMI_AXES) / reach
    volume = 4 / 3 * math.pi * np.prod(SEMI_AXES)
    epsilon = 1e-9
    for depth in np.linspace(-reach, reach, 15):
        low = wetted_ellipsoid(SEMI_AXES, rotation, depth)[0]
        high = wetted_ellipsoid(SEMI_AXES, rotation, depth + epsilon)[0]
        assert 0.0 <= (high - low) * volume <= largest * epsilon * (1 + 1e-6) + 1e-22
    # at the touching depths: a millionth of the bound, the slope is zero there
    assert wetted_ellipsoid(SEMI_AXES, rotation, -reach + epsilon)[0] * volume < \
        1e-6 * largest * epsilon
    assert (1.0 - wetted_ellipsoid(SEMI_AXES, rotation, reach - epsilon)[0]) * volume < \
        1e-6 * largest * epsilon


# --------------------------------------------------------------------------
# a hull of discs (uvwaves.hydrostatics.wetted_discs): REMUS 100's Myring profile

REMUS = load_vehicle(ROOT / "vehicles" / "remus100.toml")
PROFILE = REMUS.hull
AFT, FORE = PROFILE._xi_cb - PROFILE._xi_end, PROFILE._xi_cb - PROFILE.nose_offset


def profile_discs(n):
    """The profile's exact radii at n cosine-spaced stations, ends included
    (MyringHull.clearance_discs at n)."""
    xi = _cosine_stations(PROFILE.nose_offset, PROFILE._xi_end, n - 1)
    discs = np.zeros((n, 4))
    discs[:, 0], discs[:, 3] = PROFILE._xi_cb - xi, PROFILE._profile(xi)
    return discs


def wetted_profile(rotation, depth, slope=(0.0, 0.0)):
    """The wetted fraction and centroid (from the volume's centroid) of the
    profile's exact circular slices cut by the plane, by 8-point
    Gauss-Legendre quadrature on 4000 panels along the axis (converged to
    about 1e-10: the segment's area is smooth but where it fills or empties)."""
    n0, n1, n2 = rotation.T @ np.array((slope[0], slope[1], 1.0))
    across = math.hypot(n1, n2)
    nodes, weights = np.polynomial.legendre.leggauss(8)
    edges = np.linspace(AFT, FORE, 4001)
    half = 0.5 * np.diff(edges)[:, None]
    x = (0.5 * (edges[:-1] + edges[1:]))[:, None] + half * nodes
    w = (half * weights).ravel()
    x = x.ravel()
    r = PROFILE.radius(x)
    u = np.clip((depth + n0 * x) / (across * r), -1.0, 1.0)
    area = r * r * (np.arccos(-u) + u * np.sqrt(1.0 - u * u))
    moment = 2.0 / 3.0 * (1.0 - u * u) ** 1.5 * r ** 3
    volume = w @ (math.pi * r * r)
    middle = w @ (x * math.pi * r * r) / volume
    wet = w @ area
    centroid = np.array((w @ (x * area), (w @ moment) * n1 / across,
                         (w @ moment) * n2 / across)) / wet
    return wet / volume, centroid - (middle, 0.0, 0.0)


def test_the_discs_converge_to_the_profile_as_they_grow():
    """Six random attitudes, slopes and depths across the crossing: the discs'
    wetted fraction and centroid against the exact slices, at 24 to 192
    discs. The error falls as about the square of the spacing (measured: the
    fraction's largest error 5.3e-4, 1.5e-4, 4e-5, 3.3e-6; the centroid's
    3.1e-4, 1.1e-4, 1.8e-5, 3.9e-6 m); the plant's 48 within 2e-4 and 2e-4 m."""
    generator = np.random.default_rng(1)
    errors = {n: [0.0, 0.0] for n in (24, 48, 96, 192)}
    for _ in range(6):
        euler = generator.uniform((-0.5, -0.6, -3.0), (0.5, 0.6, 3.0))
        rotation = rotation_matrix(quaternion_from_euler(*euler))
        slope, depth = generator.uniform(-0.2, 0.2, 2), generator.uniform(-0.1, 0.1)
        fraction, centroid = wetted_profile(rotation, depth, slope)
        assert 0.0 < fraction < 1.0
        for n in errors:
            discs = profile_discs(n)
            disc_fraction, disc_centroid = wetted_discs(discs, disc_shares(discs), rotation,
                                                        depth, slope)
            errors[n][0] = max(errors[n][0], abs(disc_fraction - fraction))
            errors[n][1] = max(errors[n][1], np.max(np.abs(disc_centroid - centroid)))
    assert errors[48][0] < 2e-4 and errors[48][1] < 2e-4
    assert errors[192][0] < 1e-5 and errors[192][1] < 1e-5
    assert errors[192][0] < errors[24][0] / 20 and errors[192][1] < errors[24][1] / 20
    assert CLEARANCE_DISCS == 48
    np.testing.assert_array_equal(profile_discs(48), PROFILE.clearance_discs())


def test_the_discs_wet_continuously_through_the_crossing():
    """Level and rolled, a plane moved down by 1e-9 m wets at most that times
    the discs' waterplane (the trapezoidal rule's 2 r dx, within 1e-3 of the
    profile's planform area); the fraction is exactly 0 above the hull and 1
    below it, and its centroid 0 there."""
    discs = PROFILE.clearance_discs()
    shares = disc_shares(discs)
    epsilon, radius = 1e-9, PROFILE.diameter / 2
    for roll in (0.0, 0.7):
        rotation = rotation_matrix(quaternion_from_euler(roll, 0.0, 0.0))
        for depth in np.linspace(-radius, radius, 21):
            low = wetted_discs(discs, shares, rotation, depth)[0]
            high = wetted_discs(discs, shares, rotation, depth + epsilon)[0]
            assert 0.0 <= (high - low) * PROFILE.volume <= \
                PROFILE.planform_area * epsilon * (1 + 1e-3) + 1e-22
        assert wetted_discs(discs, shares, rotation, -radius) == (0.0, pytest.approx(np.zeros(3)))
        whole = wetted_discs(discs, shares, rotation, radius)
        assert whole[0] == 1.0 and np.all(whole[1] == 0.0)


def test_a_buoyant_remus_floats_where_the_profile_displaces_its_weight():
    """REMUS 100 with 1 % reserve buoyancy, level and at rest in calm water: no
    heave force where the exact profile's wetted volume is V / 1.01 (within
    0.05 mm: the discs' rule)."""
    model = VehicleModel.from_vehicle(dataclasses.replace(REMUS, reserve_buoyancy=RESERVE))
    calm = Seaway.calm()
    radius = PROFILE.diameter / 2
    rest = optimize.brentq(lambda d: model.generalized_force(0.0, level_state(d), calm)[2],
                           -0.9 * radius, radius, xtol=1e-12)
    exact = optimize.brentq(lambda d: wetted_profile(np.eye(3), d)[0] * (1 + RESERVE) - 1.0,
                            -0.9 * radius, radius, xtol=1e-12)
    assert rest == pytest.approx(exact, abs=5e-5)
    assert 0.0 < rest < radius


# --------------------------------------------------------------------------
# the strip model's sections (uvwaves.hydrostatics.wetted_sections)


def test_the_strip_sections_converge_to_the_ellipsoid_as_they_grow():
    """A flat sea, so that every section's plane is the one plane: the
    sections' wetted fraction and centroid against the exact cap at six
    random attitudes and depths across the crossing, 4 to 64 sections. The
    error falls about as the square of the section length (measured: the
    fraction's largest error 1.1e-2, 3.4e-3, 7.7e-4, 1.6e-4, 3.1e-5; the
    centroid's 33, 7.4, 1.0, 0.32, 0.094 mm); the default 16 within 1e-3 and
    1.5 mm."""
    generator = np.random.default_rng(2)
    cases = [(generator.uniform((-0.5, -0.3, -3.0), (0.5, 0.3, 3.0)),
              generator.uniform(-0.1, 0.1)) for _ in range(6)]
    calm = Seaway.calm()
    errors = {}
    for n in (4, 8, 16, 32, 64):
        model = VehicleModel.from_parameters(PAPER, wave_forcing="strip", n_sections=n)
        worst = [0.0, 0.0]
        for euler, depth in cases:
            state = initial_state((0.0, 0.0, depth), euler)
            rotation = rotation_matrix(state[3:7])
            fraction, centroid = model.wetted(state, rotation, calm, 0.0)
            exact, exact_centroid = wetted_ellipsoid(SEMI_AXES, rotation, depth)
            assert 0.0 < exact < 1.0
            worst = [max(worst[0], abs(fraction - exact)),
                     max(worst[1], np.max(np.abs(centroid - exact_centroid)))]
        errors[n] = worst
    assert errors[16][0] < 1e-3 and errors[16][1] < 1.5e-3
    for coarse, fine in ((4, 16), (16, 64)):
        assert errors[fine][0] < errors[coarse][0] / 10 and errors[fine][1] < errors[coarse][1] / 8


def test_each_strip_section_floats_under_its_own_surface():
    """In a regular wave 10 m long the hull's ends stand under different
    surfaces: the sections' wetted fraction is that of each section under
    its own plane (its share of the volume times its segment), not the
    hull's under the plane over the CB."""
    model = VehicleModel.from_parameters(PAPER, wave_forcing="strip", n_sections=16)
    wave = Seaway.regular(0.1, math.sqrt(9.81 * 2 * math.pi / 10.0))
    state = initial_state((1.0, 0.0, 0.0))   # the hull from the crest (x = 0) to beyond a node
    rotation = rotation_matrix(state[3:7])
    fraction, _ = model.wetted(state, rotation, wave, 0.0)
    x = model.strip[0]
    share, half_width, half_height = model.strip_shapes.T
    expected = 0.0
    for xi, s, p, q in zip(x, share, half_width, half_height):
        elevation, slope_x, _ = wave.surface(1.0 + xi, 0.0, 0.0)
        u = np.clip(elevation / math.hypot(0.0, q), -1.0, 1.0)   # level: n = (slope, 0, 1)
        expected += s * (math.acos(-u) + u * math.sqrt(1.0 - u * u)) / math.pi
    assert fraction == pytest.approx(expected, abs=1e-12)
    under_one_plane = wetted_ellipsoid(SEMI_AXES, rotation, wave.elevation(1.0, 0.0, 0.0),
                                       wave.surface(1.0, 0.0, 0.0)[1:])[0]
    assert abs(fraction - under_one_plane) > 1e-3


# --------------------------------------------------------------------------
# the vehicle at the surface (uvwaves.dynamics, the compiled kernel)

RESERVE = 0.01
#: the paper's vehicle with 1 % reserve buoyancy, its drag, lift and damping off
FLOATER = VehicleParameters(reserve_buoyancy=RESERVE, cd0=0.0, cd1=0.0, cl_alpha=0.0,
                            roll_damping=0.0, pitch_damping=0.0, yaw_damping=0.0)


def floater(surface):
    """FLOATER's vehicle with the near-surface table's added mass and its
    radiation damping off (``surface`` "undamped"), or ("deep") with the
    deep added mass everywhere: no table."""
    vehicle = FLOATER.vehicle()
    table = vehicle.surface_radiation
    return dataclasses.replace(vehicle, surface_radiation=None if surface == "deep" else
                               SurfaceRadiation(table.depths, table.added_mass,
                                                table.damping * 0.0))


def floating_depth(reserve=RESERVE):
    """The CB's depth at which the level hull's wetted volume is V / (1 +
    reserve), from the slices' closed form (test_the_level_ellipsoid...)."""
    a, b, c = SEMI_AXES

    def excess(d):
        wet = math.pi * a * b * ((c + d) - (c ** 3 + d ** 3) / (3 * c ** 2))
        return wet * (1 + reserve) / (4 / 3 * math.pi * a * b * c) - 1.0
    return optimize.brentq(excess, -c, c, xtol=1e-15)


def level_state(depth, theta=0.0, velocity=(0.0,) * 6):
    return initial_state(position=(0.0, 0.0, depth), euler=(0.0, theta, 0.0), velocity=velocity)


def test_the_floating_vehicle_rests_where_it_displaces_its_weight():
    """Level and at rest in calm water, the vehicle of 1 % reserve buoyancy has
    no heave force where its wetted volume is V / 1.01 (the root of the
    model's heave acceleration within 1e-12 m of the closed form's) and no
    pitch moment there; released there it stays (1e-9 m over 20 s)."""
    model = VehicleModel.from_parameters(FLOATER)
    calm = Seaway.calm()
    rest = optimize.brentq(lambda d: model.derivative(0.0, level_state(d), calm)[9],
                           -0.14, 0.14, xtol=1e-15)
    assert rest == pytest.approx(floating_depth(), abs=1e-12)
    assert model.derivative(0.0, level_state(rest), calm)[11] == pytest.approx(0.0, abs=1e-12)
    run = simulate(parameters=FLOATER, seaway=calm, inputs=(0.0, 0.0, 0.0), duration=20.0,
                   state0=level_state(rest))
    assert np.max(np.abs(run.z - rest)) < 1e-9
    assert np.max(np.abs(run.theta)) < 1e-9


@pytest.mark.parametrize("surface", ["undamped", "deep"])
def test_the_floating_vehicle_heaves_at_its_hydrostatic_period(surface):
    """Displaced 0.1 mm down from its floating depth d, the vehicle heaves at
    2 pi sqrt((m + A33) / k), k = (B / V) A_wp the hydrostatic stiffness of the
    buoyancy B = 1.01 m g spread over the volume V (the paper's neutral vehicle
    displaces its own mass: B / V = 1.0305 rho g), A_wp = pi a b (1 - d^2 /
    c^2) the waterplane, A33 the near-surface table's at d with its damping
    off (or the deep added mass without the table): within 1 %."""
    a, b, c = SEMI_AXES
    rest = floating_depth()
    vehicle = floater(surface)
    model = VehicleModel.from_vehicle(vehicle)
    run = simulate(vehicle=vehicle, seaway=Seaway.calm(), inputs=(0.0, 0.0, 0.0),
                   duration=30.0, step=0.002, state0=level_state(rest + 1e-4))
    offset = run.z - rest
    upward = np.flatnonzero((offset[:-1] > 0.0) & (offset[1:] <= 0.0))
    crossings = run.time[upward] + offset[upward] / (offset[upward] - offset[upward + 1]) * 0.002
    period = np.mean(np.diff(crossings))
    stiffness = model.buoyancy / FLOATER.volume * math.pi * a * b * (1 - rest ** 2 / c ** 2)
    near = model.near_surface(level_state(rest), Seaway.calm(), 0.0)
    heave_mass = (model.mass_matrix if near is None else near[1])[2, 2]
    expected = 2 * math.pi * math.sqrt(heave_mass / stiffness)
    assert (near is None) == (surface == "deep")
    assert len(crossings) > 5
    assert period == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize("surface", ["deep", "undamped"])
def test_the_floating_vehicle_keeps_its_energy(surface):
    """Drag, lift and damping off, calm water: kinetic energy 1/2 nu^T (M_b +
    M_f) nu, the weight's potential - m g z_cm and the buoyancy's (B / V)
    int_wet z dV = B f (z_B + (R c_w)_z) sum to a constant over 100 heave
    periods, crossing the surface all the while: within 1e-6 of the energy
    that moves with the added mass at its deep value; with the near-surface
    table's added mass varying with the depth (its radiation damping off),
    within 5e-3 (measured 2.3e-3 at this 2 ms step, over the first 60 s 5.8e-4
    and 3.5e-4 at 1 ms: RK4 across the kinks of the table's linear
    interpolation), where without the terms of the added mass's rate
    (docs/theory.rst §17) it is 0.3 in the first 60 s."""
    from uvwaves.attitude import rotation_matrix as rotation_of
    from uvwaves.hydrostatics import wetted_ellipsoid as wetted
    vehicle = floater(surface)
    model = VehicleModel.from_vehicle(vehicle)
    start = level_state(floating_depth() + 0.03, theta=0.05, velocity=(0.0, 0.0, 0.05, 0, 0.02, 0))
    run = simulate(vehicle=vehicle, seaway=Seaway.calm(), inputs=(0.0, 0.0, 0.0),
                   duration=270.0, step=0.002, state0=start,
                   record_every=50)

    def energy(state):
        rotation = rotation_of(state[3:7])
        fraction, centroid = wetted(SEMI_AXES, rotation, state[2])
        near = model.near_surface(state, Seaway.calm(), 0.0)
        mass = model.mass_matrix if near is None else near[1]
        kinetic = 0.5 * state[7:13] @ mass @ state[7:13]
        weight = -FLOATER.mass * FLOATER.g * (state[2] + (rotation @ model.center_of_mass)[2])
        buoyancy = model.buoyancy * fraction * (state[2] + (rotation @ centroid)[2])
        return kinetic + weight + buoyancy

    energies = np.array([energy(state) for state in run.state])
    moving = max(0.5 * s[7:13] @ model.mass_matrix @ s[7:13] for s in run.state)
    fractions = [wetted(SEMI_AXES, rotation_of(s[3:7]), s[2])[0] for s in run.state]
    assert min(fractions) < 0.97 and max(fractions) == 1.0   # under and partly out
    bound = 1e-6 if surface == "deep" else 5e-3
    assert np.max(np.abs(energies - energies[0])) < bound * moving


# --------------------------------------------------------------------------
# the flow on the wetted part (docs/theory.rst §16)


@pytest.mark.parametrize("hull", ["ellipsoid", "discs"])
def test_a_hull_at_the_surface_feels_the_current_by_its_wetted_fraction(hull):
    """At rest in a uniform current of 1 m/s with part of the hull out of the
    water, the hull accelerates as the same hull moving at -f R^T v_c through
    still water (eq. 3 in a uniform flow depends on the relative velocity
    alone), f its wetted fraction: the flow acts on the wetted part only.
    Under water (f = 1) the whole current, as before; within 1e-12. (Met
    head-on: from astern the lift's angle of attack is +-pi by the sign of a
    zero, which the two would not share.)"""
    if hull == "ellipsoid":
        model = VehicleModel.from_parameters(VehicleParameters(reserve_buoyancy=0.01))
    else:
        model = VehicleModel.from_vehicle(dataclasses.replace(REMUS, reserve_buoyancy=0.01))
    calm = Seaway.calm()
    current = calm.with_current(1.0, 0.6)   # met head-on: heading 0.6 + pi
    for depth, pitch in ((0.02, 0.0), (-0.05, 0.1), (0.08, -0.2), (3.0, 0.1)):
        still = initial_state((0.0, 0.0, depth), (0.0, pitch, 0.6 + math.pi))
        rotation = rotation_matrix(still[3:7])
        wetted = model.wetted(still, rotation, current, 0.0)
        fraction = 1.0 if wetted is None else wetted[0]
        assert (fraction < 1.0) == (depth < 1.0)
        felt = fraction * rotation.T @ current.current_at(depth)[0]
        moving = initial_state((0.0, 0.0, depth), (0.0, pitch, 0.6 + math.pi),
                               (*-felt, 0.0, 0.0, 0.0))
        expected = model.derivative(0.0, moving, calm)[7:13]
        got = model.derivative(0.0, still, current)[7:13]
        assert np.max(np.abs(got - expected)) <= 1e-12 * np.max(np.abs(expected)), depth


def test_the_generalized_force_is_continuous_through_the_crossing():
    """The paper's vehicle with 1 % reserve in the paper's sea, moving, at
    random attitudes with the hull crossing the surface: moved down by
    epsilon = 1e-9 m, its generalized force (M nu_dot: buoyancy, its moment,
    the flow's forces on the wetted part) changes by at most C epsilon, C =
    rho g (1 + r) A + (A / V + 2 k_max) |F| with A the hull's largest
    section (pi a b c / min(a, b, c)) and |F| the largest entry. (Without the
    near-surface table, whose own continuity test_radiation checks.)"""
    parameters = VehicleParameters(reserve_buoyancy=0.01)
    model = VehicleModel.from_vehicle(dataclasses.replace(parameters.vehicle(),
                                                          surface_radiation=None))
    seaway = Seaway.pierson_moskowitz(10.0, seed=0)
    a, b, c = SEMI_AXES
    section = math.pi * a * b * c / min(a, b, c)
    k_max = float(np.max(seaway.wavenumber))
    generator = np.random.default_rng(11)
    epsilon, crossing = 1e-9, 0
    for _ in range(40):
        euler = generator.uniform((-0.3, -0.4, -math.pi), (0.3, 0.4, math.pi))
        state = initial_state((0.0, 0.0, 0.0), euler, generator.normal(size=6) * 0.3)
        state[0:2] = generator.uniform(-50.0, 50.0, 2)
        state[2] = generator.uniform(-0.15, 0.15) - seaway.elevation(state[0], state[1], 2.0)
        lower = state.copy()
        lower[2] += epsilon
        force = model.generalized_force(2.0, state, seaway)
        moved = model.generalized_force(2.0, lower, seaway)
        bound = (parameters.rho * parameters.g * 1.01 * section
                 + (section / parameters.volume + 2 * k_max) * np.max(np.abs(force))) * epsilon
        assert np.max(np.abs(moved - force)) <= bound + 1e-12 * np.max(np.abs(force))
        crossing += 0.0 < model.wetted(state, rotation_matrix(state[3:7]), seaway, 2.0)[0] < 1.0
    assert crossing > 20
