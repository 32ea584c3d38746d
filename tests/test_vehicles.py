"""Hull shapes, vehicle files, and the plant on a vehicle other than the paper's."""

import math
import pathlib

import numpy as np
import pytest
from scipy.integrate import quad

import uvwaves
from uvwaves import fastpath
from uvwaves.dynamics import OUTPUT_NAMES, VehicleModel
from uvwaves.hull import EllipsoidHull, MeshHull, MyringHull
from uvwaves.vehicle_file import VehicleFileError, load_vehicle, read_vehicle_file

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAPER_FILE = ROOT / "vehicles" / "paper_ellipsoid.toml"
REMUS_FILE = ROOT / "vehicles" / "remus100.toml"
REMUS = load_vehicle(REMUS_FILE)
PRESTERO = MyringHull(0.191, 0.654, 0.541, 0.191, 2.0, 0.436, 0.0165, 0.0368)

requires_numba = pytest.mark.skipif(not fastpath.NUMBA, reason="numba is not installed")


def mirrored(vertices, faces):
    """The whole closed mesh from a starboard half (Hull.panels)."""
    return (np.concatenate((vertices, vertices * (1.0, -1.0, 1.0))),
            np.concatenate((faces, (faces + len(vertices))[:, ::-1])))


# --- hulls ---------------------------------------------------------------------------

def test_myring_profile_is_continuous_and_closes_at_its_tail_angle():
    hull = MyringHull(0.2, 0.6, 0.5, 0.2, 2.0, 0.4)
    xi_cb = hull._xi_cb
    for joint in (0.2, 0.8):   # nose | middle | tail, as xi from the nose tip
        left, right = hull.radius(xi_cb - joint + 1e-9), hull.radius(xi_cb - joint - 1e-9)
        assert left == pytest.approx(right, abs=1e-8)
    tip = 1.3 - 1e-6
    assert hull._profile(1.3) == pytest.approx(0.0, abs=1e-15)
    slope = (hull._profile(tip) - hull._profile(1.3)) / 1e-6
    assert slope == pytest.approx(math.tan(0.4), rel=1e-5)


def test_myring_volume_and_centroid_against_adaptive_quadrature():
    hull = PRESTERO
    ends = (hull.nose_offset, hull._xi_end)
    area = lambda xi: math.pi * float(hull._profile(xi)) ** 2      # noqa: E731
    points = [hull.nose_length, hull.nose_length + hull.mid_length]
    volume = quad(area, *ends, points=points, epsabs=0, epsrel=1e-13)[0]
    moment = quad(lambda xi: xi * area(xi), *ends, points=points, epsabs=0, epsrel=1e-13)[0]
    assert hull.volume == pytest.approx(volume, rel=1e-12)
    assert hull._xi_cb == pytest.approx(moment / volume, rel=1e-12)
    assert hull.length == pytest.approx(1.3327, abs=1e-12)     # Prestero's length


@pytest.mark.parametrize("hull", [EllipsoidHull(1.0, 0.135, 0.15), PRESTERO],
                         ids=["ellipsoid", "myring"])
def test_panel_meshes_converge_to_the_hull_at_second_order(hull):
    """Volume, centroid and uniform inertia of the panel mesh (MeshHull) against the
    analytic hull: the volume error falls by 4 (+-0.3) per halving of the panels."""
    errors = []
    for n in (20, 40, 80):
        mesh = MeshHull(*mirrored(*hull.panels(2 * n, n // 2 + 2 * (n // 20))))
        errors.append(abs(mesh.volume / hull.volume - 1.0))
        assert np.max(np.abs(mesh.offset)) < 1e-3 * hull.length
        inertia = mesh.uniform_inertia(10.0)
        np.testing.assert_allclose(np.diag(inertia), np.diag(hull.uniform_inertia(10.0)),
                                   rtol=5 * errors[-1] + 1e-12)
    assert errors[-1] < 1e-3
    assert 3.7 < errors[1] / errors[2] < 4.3


def test_immersion_of_an_axisymmetric_hull():
    """Level: the lowest point is d/2 below the CB; nose down: the nose's flat
    end (xi_cb - nose_offset ahead of the CB), in the reference and the kernel;
    the sea bottom is found by the same discs."""
    model = VehicleModel.from_vehicle(REMUS)
    calm = uvwaves.Seaway.calm()
    level = uvwaves.initial_state((0.0, 0.0, 2.0))
    assert model.immersion(level, calm, 0.0) == pytest.approx(2.0 + 0.0955, abs=1e-12)
    nose_down = uvwaves.initial_state((0.0, 0.0, -0.1), euler=(0.0, -math.pi / 2, 0.0))
    ahead = PRESTERO._xi_cb - PRESTERO.nose_offset
    assert model.immersion(nose_down, calm, 0.0) == pytest.approx(-0.1 + ahead, abs=1e-9)
    above = uvwaves.initial_state((0.0, 0.0, -0.2))
    assert model.immersion(above, calm, 0.0) == pytest.approx(-0.2 + 0.0955, abs=1e-12)
    if fastpath.NUMBA:
        plant = fastpath.FastPlant(model, calm)
        for state in (nose_down, above):
            assert plant.outputs(0.0, state)[len(OUTPUT_NAMES)] == pytest.approx(
                model.immersion(state, calm, 0.0), abs=1e-12)
    assert model.hull_bottom(level) == pytest.approx(2.0 + 0.0955, abs=1e-12)
    nose_up = uvwaves.initial_state((0.0, 0.0, 2.0), euler=(0.0, math.pi / 2, 0.0))
    assert model.hull_bottom(nose_up) > 2.0 + 0.5 * REMUS.hull.length - ahead - 0.05
    assert model.hull_reach >= max(ahead, 0.0955)


# --- vehicle files -------------------------------------------------------------------

def test_the_default_vehicle_file_is_the_paper_vehicle_bit_for_bit():
    from_file = VehicleModel.from_vehicle(load_vehicle(PAPER_FILE))
    from_parameters = VehicleModel.from_parameters(uvwaves.VehicleParameters())
    for name, value in vars(from_parameters).items():
        other = getattr(from_file, name)
        assert (value is None and other is None) or np.array_equal(value, other), name
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)
    for reference in (False, True):
        a = uvwaves.simulate(seaway=seaway, duration=5.0, reference=reference)
        b = uvwaves.simulate(vehicle=PAPER_FILE, seaway=seaway, duration=5.0,
                             reference=reference)
        assert np.array_equal(a.state, b.state) and np.array_equal(a.control, b.control)


def _write(tmp_path, text, name="vehicle.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("change, key", [
    (("[mass]", "[mass]\ncolour = 1"), "mass.colour"),
    (("mass = 88.7", "mass = -1.0"), "mass.mass"),
    (("mass = 88.7", "mass = \"heavy\""), "mass.mass"),
    (("semi_axes = [1.0, 0.135, 0.15]", "semi_axes = [1.0, 0.135]"), "hull.semi_axes"),
    (("shape = \"ellipsoid\"", "shape = \"cube\""), "hull.shape"),
    (("method = \"lamb\"", "method = \"magic\""), "added_mass.method"),
    (("cd0 = 0.28", "cd0 = nan"), "hydrodynamics.cd0"),
    (("arm = 0.8", "arms = 0.8"), "stern_planes.arms"),
    (("arm = 0.8 ", "# arm = 0.8 "), "stern_planes.arm"),
    (("name = \"PaperEllipsoid\"", "name = \"2fast\""), "name"),
])
def test_a_bad_vehicle_file_fails_in_one_line_naming_the_key(tmp_path, change, key):
    text = PAPER_FILE.read_text()
    assert change[0] in text
    path = _write(tmp_path, text.replace(change[0], change[1], 1))
    with pytest.raises(VehicleFileError) as error:
        load_vehicle(path)
    message = str(error.value)
    assert "\n" not in message and str(path) in message and f"'{key}'" in message


def test_lamb_for_a_hull_that_is_no_ellipsoid_is_refused(tmp_path):
    text = REMUS_FILE.read_text().replace('method = "bem"', 'method = "lamb"')
    with pytest.raises(VehicleFileError, match="added_mass.method.*ellipsoids only"):
        load_vehicle(_write(tmp_path, text))


def test_a_bem_vehicle_without_its_coefficients_says_what_to_run(tmp_path):
    with pytest.raises(VehicleFileError, match="uvwaves vehicle compute"):
        load_vehicle(_write(tmp_path, REMUS_FILE.read_text()))


def test_given_added_mass_and_inertia(tmp_path):
    matrix = np.diag((1.0, 30.0, 30.0, 0.0, 2.8, 2.8))
    matrix[2, 4] = matrix[4, 2] = 0.3
    rows = ",\n".join(f"  [{', '.join(map(repr, row))}]" for row in matrix.tolist())
    text = (REMUS_FILE.read_text().replace('method = "bem"', f'method = "given"\nmatrix = [\n{rows}\n]')
            .replace('coefficients = "remus100.hull.toml"\n', ""))
    vehicle = load_vehicle(_write(tmp_path, text))
    np.testing.assert_array_equal(vehicle.added_mass, matrix)
    np.testing.assert_array_equal(vehicle.inertia, np.diag((0.177, 3.45, 3.45)))
    asymmetric = text.replace("[0.0, 0.0, 0.3, 0.0, 2.8, 0.0]", "[0.0, 0.0, 0.5, 0.0, 2.8, 0.0]")
    with pytest.raises(VehicleFileError, match="'added_mass'.*symmetric"):
        load_vehicle(_write(tmp_path, asymmetric, "asymmetric.toml"))


def test_an_omitted_inertia_is_the_uniform_hull_about_the_cm_moved_to_the_cb(tmp_path):
    _write(tmp_path, (ROOT / "vehicles" / "remus100.hull.toml").read_text(), "remus100.hull.toml")
    text = REMUS_FILE.read_text().replace("inertia = [0.177, 3.45, 3.45]", "")
    vehicle = load_vehicle(_write(tmp_path, text))
    uniform = PRESTERO.uniform_inertia(30.48)
    shift = 30.48 * 0.0196**2
    np.testing.assert_allclose(np.diag(vehicle.inertia), np.diag(uniform) + (shift, shift, 0.0),
                               rtol=1e-14)
    # close to Prestero's measured 3.45 kg m^2 in pitch (a uniform hull: 3.39)
    assert vehicle.inertia[1, 1] == pytest.approx(3.45, rel=0.03)


def test_tuning_mass_and_density_moves_what_depends_on_them():
    heavier = REMUS.tuned(mass=2 * REMUS.mass, rho=1.01 * REMUS.rho)
    np.testing.assert_allclose(heavier.inertia, 2 * REMUS.inertia, rtol=1e-15)
    np.testing.assert_allclose(heavier.added_mass, 1.01 * REMUS.added_mass, rtol=1e-15)
    assert heavier.displaced_mass == pytest.approx(1.01 * REMUS.displaced_mass, rel=1e-15)
    paper = load_vehicle(PAPER_FILE)
    assert paper.tuned(mass=90.0).displaced_mass == 90.0     # the paper's Mbar holds m
    assert REMUS.tuned(mass=REMUS.mass).inertia is REMUS.inertia


# --- the plant on the REMUS-class vehicle --------------------------------------------

def test_the_remus_hull_couples_heave_and_pitch():
    """A fore-aft asymmetric hull: M_f[2, 4] = M_f[4, 2] and M_f[1, 5] = -M_f[2, 4] (axisymmetry)."""
    coupling = REMUS.added_mass[2, 4]
    assert abs(coupling) > 0.05
    assert REMUS.added_mass[4, 2] == pytest.approx(coupling, rel=1e-12)
    assert REMUS.added_mass[1, 5] == pytest.approx(-coupling, rel=1e-9)


@requires_numba
def test_compiled_kernel_matches_the_reference_for_the_remus_vehicle():
    """1e-12 relative on random states, the cross-coupling terms included."""
    model = VehicleModel.from_vehicle(REMUS)
    seaway = uvwaves.Seaway.pierson_moskowitz(10.0, seed=0)
    plant = fastpath.FastPlant(model, seaway)
    rng = np.random.default_rng(7)
    for _ in range(200):
        state = np.concatenate((rng.normal(size=3) * 3 + (0, 0, 12), rng.normal(size=4),
                                rng.normal(size=6)))
        state[3:7] /= np.linalg.norm(state[3:7])
        control = rng.normal(size=3) * 5
        reference = model.derivative(0.9, state, seaway, tuple(control))
        assert np.max(np.abs(plant.derivative(0.9, state, control) - reference)) \
            <= 1e-12 * np.max(np.abs(reference))
        outputs = model.outputs(state, seaway, 0.9)
        np.testing.assert_allclose(plant.outputs(0.9, state)[:len(OUTPUT_NAMES)],
                                   [outputs[name] for name in OUTPUT_NAMES], rtol=1e-12,
                                   atol=1e-12)


def _remus_controller(**changes):
    scenario = read_vehicle_file(ROOT / "scenarios" / "remus100_natural_seaway.toml")
    parameters = dict(scenario["instances"]["controller"]["parameters"], **changes)
    return uvwaves.DepthHeadingPD(**parameters)


def test_the_remus_scenario_holds_depth():
    """Calm water: within 0.5 m of 10 m from t = 20 s (measured 1.2 mm); the
    paper's natural seaway: within 0.4 m (measured 0.334 m)."""
    vehicle, controller = REMUS, _remus_controller()
    calm = uvwaves.simulate(vehicle=vehicle, controller=controller, duration=60.0,
                            control_period=0.01)
    late = calm.time >= 20.0
    assert np.max(np.abs(calm.z[late] - 10.0)) < 0.5
    sea = uvwaves.simulate(vehicle=vehicle, controller=controller, duration=60.0,
                           seaway=uvwaves.Seaway.pierson_moskowitz(10.0, seed=0),
                           control_period=0.01)
    late = sea.time >= 20.0
    assert np.max(np.abs(sea.z[late] - 10.0)) < 0.4
    assert np.max(np.abs(np.degrees(sea.psi[late]) - 10.0)) < 0.2
