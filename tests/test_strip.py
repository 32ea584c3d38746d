"""The strip model of the wave forcing: its identities, its convergence, and the
point and strip models against capytaine's excitation on fixed hulls.

The BEM numbers come from `uvwaves vehicle excitation` (minutes of capytaine,
run once; the files in tests/data name the capytaine version and mesh)."""

import json
import math
import pathlib

import numpy as np
import pytest

import uvwaves
from uvwaves import fastpath
from uvwaves.dynamics import VehicleModel
from uvwaves.vehicle_file import load_vehicle

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
VEHICLES = {"paper_ellipsoid": ROOT / "vehicles" / "paper_ellipsoid.toml",
            "remus100": ROOT / "vehicles" / "remus100.toml"}


class UniformFlow:
    """A flow uniform in space (any velocity and acceleration), as a seaway."""

    def __init__(self, velocity, acceleration):
        self.velocity, self.acceleration = np.array(velocity), np.array(acceleration)

    def kinematics(self, position, t):
        return self.velocity, np.zeros((3, 3)), self.acceleration

    def elevation(self, x, y, t):
        return 0.0

    # a flat surface at z = 0 (uvwaves.hydrostatics)
    highest_crest = steepest_slope = 0.0

    def surface(self, x, y, t):
        return 0.0, 0.0, 0.0

    def surface_motion(self, x, y, t):
        return 0.0, 0.0, 0.0, 0.0


def models(name, n_sections=16):
    vehicle = load_vehicle(VEHICLES[name])
    return (VehicleModel.from_vehicle(vehicle),
            VehicleModel.from_vehicle(vehicle, "strip", n_sections))


@pytest.mark.parametrize("name", VEHICLES)
def test_in_a_uniform_flow_the_strip_model_is_the_point_model(name):
    """Force and moment, and so the whole state derivative, within 1e-12 (measured: equal)."""
    point, strip = models(name)
    rng = np.random.default_rng(4)
    for _ in range(50):
        flow = UniformFlow(rng.normal(size=3), rng.normal(size=3))
        state = np.concatenate((rng.normal(size=3) + (0, 0, 5), rng.normal(size=4),
                                rng.normal(size=6)))
        state[3:7] /= np.linalg.norm(state[3:7])
        control = tuple(rng.normal(size=3) * 10)
        a, b = point.derivative(0.3, state, flow, control), strip.derivative(0.3, state, flow,
                                                                            control)
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a))


@pytest.mark.skipif(not fastpath.NUMBA, reason="numba is not installed")
@pytest.mark.parametrize("name", VEHICLES)
def test_the_compiled_strip_model_matches_the_reference(name):
    _, strip = models(name)
    seaway = uvwaves.Seaway.pierson_moskowitz(12.0, seed=1, spreading_exponent=2.0)
    plant = fastpath.FastPlant(strip, seaway)
    rng = np.random.default_rng(5)
    for _ in range(100):
        state = np.concatenate((rng.normal(size=3) * 2 + (0, 0, 4), rng.normal(size=4),
                                rng.normal(size=6)))
        state[3:7] /= np.linalg.norm(state[3:7])
        control = rng.normal(size=3) * 10
        reference = strip.derivative(0.7, state, seaway, tuple(control))
        assert np.max(np.abs(plant.derivative(0.7, state, control) - reference)) \
            <= 1e-12 * np.max(np.abs(reference))


def fixed_hull_force(model, depth, heading_deg, omega):
    """The model's linear wave force and moment on the hull held still, level, its
    CB ``depth`` under the calm surface, per metre of amplitude, as complex
    amplitudes (time factor exp(-i omega t)): the flow forcing of eq. (3)."""
    seaway = uvwaves.Seaway.regular(1.0, omega, 0.0, math.radians(heading_deg))
    state = uvwaves.initial_state((0.0, 0.0, depth))
    samples = []
    for t in (0.0, 0.5 * math.pi / omega):
        acceleration = seaway.kinematics(state[0:3], t)[2]
        samples.append(model.flow_forcing(t, state, np.eye(3), seaway, acceleration))
    return samples[0] + 1j * samples[1]


def comparison(name, depths):
    """(row, |point|, |strip|, |BEM|) for the rows of the BEM file at ``depths``."""
    table = json.loads((DATA / f"bem_excitation_{name}.json").read_text())
    point, strip = models(name)
    for row in table["rows"]:
        if row["depth"] in depths:
            bem = np.abs(np.array(row["real"]) + 1j * np.array(row["imag"]))
            yield (row, np.abs(fixed_hull_force(point, row["depth"], row["heading_deg"],
                                                row["omega"])),
                   np.abs(fixed_hull_force(strip, row["depth"], row["heading_deg"],
                                           row["omega"])), bem)


def check_against_bem(name, depths, capsys):
    """Force magnitudes within 3 %; the pitch moment in head seas and the pitch and
    yaw moments at 45 deg within 10 % where BEM's moment is above 1 % of its force
    times the half-length. Prints the table and the worst cases."""
    half_length = 0.5 * load_vehicle(VEHICLES[name]).hull.length
    worst = {}
    lines = []
    for row, point, strip, bem in comparison(name, depths):
        key = (row["depth"], row["heading_deg"])
        force = np.linalg.norm(bem[:3])
        for dof in range(3):
            if bem[dof] > 1e-3 * force:
                error = abs(strip[dof] / bem[dof] - 1.0)
                worst[key + ("force",)] = max(worst.get(key + ("force",), 0.0), error)
                assert error < 0.03, (name, row, dof, strip[dof], bem[dof])
        moments = {0.0: (4,), 45.0: (4, 5)}.get(row["heading_deg"], ())
        for dof in moments:
            if bem[dof] > 0.01 * force * half_length:
                error = abs(strip[dof] / bem[dof] - 1.0)
                worst[key + ("moment",)] = max(worst.get(key + ("moment",), 0.0), error)
                assert error < 0.10, (name, row, dof, strip[dof], bem[dof])
        lines.append(f"{row['depth']:4g} m {row['heading_deg']:3g} deg {row['omega']:.1f} rad/s: "
                     f"|F| BEM {force:8.2f} point {np.linalg.norm(point[:3]):8.2f} strip "
                     f"{np.linalg.norm(strip[:3]):8.2f} N/m; pitch BEM {bem[4]:7.3f} point "
                     f"{point[4]:7.3f} strip {strip[4]:7.3f}; yaw BEM {bem[5]:7.3f} point "
                     f"{point[5]:7.3f} strip {strip[5]:7.3f} N m/m")
    with capsys.disabled():
        print(f"\n{name}, strip model ({16} sections) and point model against BEM:\n  "
              + "\n  ".join(lines) + "\n  worst relative errors of the strip model: "
              + ", ".join(f"{k}: {100 * v:.1f} %" for k, v in sorted(worst.items())))


def test_the_strip_model_against_bem_on_the_paper_ellipsoid(capsys):
    check_against_bem("paper_ellipsoid", (10.0, 2.0), capsys)


def test_the_strip_model_against_bem_on_the_remus_hull_at_2_m(capsys):
    check_against_bem("remus100", (2.0,), capsys)


def test_the_point_model_has_no_pitch_moment_on_a_symmetric_hull_in_head_seas():
    point, _ = models("paper_ellipsoid")
    assert np.max(np.abs(fixed_hull_force(point, 2.0, 0.0, 1.4)[3:])) < 1e-12


class LinearFlow(UniformFlow):
    """A flow at rest whose acceleration varies along x: ``gradient * x``
    (a 3-vector per metre), over the flat surface at z = 0."""

    def __init__(self, gradient):
        super().__init__((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        self.gradient = np.array(gradient, dtype=float)

    def kinematics(self, position, t):
        return self.velocity, np.zeros((3, 3)), self.gradient * position[0]


@pytest.mark.parametrize("depth_over_c", [0.0, 0.5, 0.8828, 1.5, 4.0, 17.0])
def test_near_the_surface_the_sections_turn_the_hull_by_the_tables_added_mass(depth_over_c):
    """A level hull at CB depth ``h`` in a flow whose acceleration varies
    linearly along it (the flow's part that pitches and yaws a long hull):
    the strip model's moment changes from the deep one by the table's
    relative change of the pitch (yaw) added mass times the sections'
    second moment, ``-gamma (Delta A55 / A55) sum x^2 a_i`` (heave), and
    ``+gamma (Delta A66 / A66) sum x^2 a_i`` (sway), within 1e-12; the
    force not at all; from the table's last depth (17 c) on, the deep model."""
    _, model = models("paper_ellipsoid")
    table = model.surface_radiation
    depth = depth_over_c * model.semi_axes[2]
    state = uvwaves.initial_state((0.0, 0.0, depth))
    gamma = (0.0, 0.7, -1.3)
    flow = LinearFlow(gamma)
    near = model.near_surface(state, flow, 0.0)
    rate = np.zeros(3)
    deep = model.flow_forcing(0.0, state, np.eye(3), flow, rate)
    if near is None:
        assert depth >= table.deepest
        return
    got = model.flow_forcing(0.0, state, np.eye(3), flow, rate, model.fluid_mass, near[5])
    x, _, parts = model.strip
    k, w = table.interval(depth)
    change = (1.0 - w) * table.added_mass[k] + w * table.added_mass[k + 1]
    added = model.added_mass
    expected_pitch = -gamma[2] * change[4, 4] / added[4, 4] * np.sum(x ** 2 * parts[:, 2])
    expected_yaw = gamma[1] * change[5, 5] / added[5, 5] * np.sum(x ** 2 * parts[:, 1])
    scale = np.max(np.abs(deep))
    assert abs(got[4] - deep[4] - expected_pitch) <= 1e-12 * scale
    assert abs(got[5] - deep[5] - expected_yaw) <= 1e-12 * scale
    np.testing.assert_allclose(got[:3], deep[:3], rtol=0, atol=1e-12 * scale)
    if depth_over_c == 0.8828:   # afloat: the pitch added mass 43 % over the deep one
        assert change[4, 4] / added[4, 4] == pytest.approx(0.427, abs=0.01)


def test_the_section_count_is_converged():
    """The pitch moment in head seas at 2 m changes by less than 1 % from the default
    16 sections to 32 (measured 0.5 %)."""
    for name in VEHICLES:
        for omega in (0.6, 1.4, 2.0):
            default, double = (abs(fixed_hull_force(models(name, n)[1], 2.0, 0.0, omega)[4])
                               for n in (16, 32))
            assert abs(default / double - 1.0) < 0.01, (name, omega)


def test_the_plant_fmu_takes_the_strip_model(fmus, tmp_path):
    """The near-surface scenario through the FMUs with wave_forcing = 1: the same
    numbers as uvwaves.simulate with the strip model, sampling the controller at h."""
    from uvwaves_orchestrator.cosim.run import run_scenario
    from uvwaves_orchestrator.cosim.scenario import load_scenario
    scenario = load_scenario(ROOT / "scenarios" / "near_surface.toml").with_overrides(
        experiment={"stop": 20.0}, parameters={"plant.wave_forcing": 1})
    outcome = run_scenario(scenario, tmp_path, next(iter(fmus.values())).parent, plot=False)
    assert outcome.ok
    depth = outcome.results()[0]["plant.z"]
    sampled = uvwaves.simulate(seaway=uvwaves.Seaway.pierson_moskowitz(10.0, seed=0),
                               controller=uvwaves.DepthHeadingPD(depth_setpoint=3.0),
                               state0=uvwaves.initial_state((0.0, 0.0, 5.0)), duration=20.0,
                               control_period=0.01, wave_forcing="strip")
    assert np.max(np.abs(depth - sampled.z)) < 1e-9


def test_a_mesh_hull_has_no_strip_model():
    from uvwaves.hull import TabulatedHull
    hull = TabulatedHull(1.0, 2.0, 0.1, 0.5, np.eye(3), np.zeros((4, 4)))
    with pytest.raises(ValueError, match="'wave_forcing' = 'strip' is not allowed for a mesh"):
        hull.sections(16)
