"""Hull coefficients by BEM (capytaine) against Lamb, and the long-wave model
against capytaine's wave excitation."""

import math
import pathlib
import shutil

import numpy as np
import pytest

import uvwaves
from uvwaves.dynamics import VehicleModel
from uvwaves.ellipsoid import added_mass as lamb_added_mass
from uvwaves.hull import EllipsoidHull
from uvwaves.vehicle_file import load_vehicle

capytaine = pytest.importorskip("capytaine", reason="the BEM tests need capytaine "
                                                    "(pip install -e '.[bem]')")
from uvwaves_orchestrator.studies import bem  # noqa: E402  (needs capytaine's presence checked first)

ROOT = pathlib.Path(__file__).resolve().parents[1]


def extrapolated_added_mass(hull, rho):
    """As `uvwaves vehicle compute` does: the two default meshes, extrapolated."""
    (coarse, fine) = (bem.added_mass(bem.hull_body(hull, mesh), rho) for mesh in bem.DEFAULT_MESHES)
    ratio = bem.DEFAULT_MESHES[1][0] / bem.DEFAULT_MESHES[0][0]
    return fine + (fine - coarse) / (ratio**2 - 1.0)


def test_bem_added_mass_of_the_paper_ellipsoid_is_lambs():
    """All six diagonal terms within 0.5 % of Lamb (measured: 0.22 % worst, roll)."""
    hull = EllipsoidHull(1.0, 0.135, 0.15)
    matrix = extrapolated_added_mass(hull, 1025.0)
    np.testing.assert_allclose(np.diag(matrix), np.diag(lamb_added_mass(1.0, 0.135, 0.15, 1025.0)),
                               rtol=5e-3)
    off = matrix - np.diag(np.diag(matrix))
    assert np.max(np.abs(off)) < 1e-6 * np.max(matrix)      # a centred ellipsoid couples nothing


def test_bem_added_mass_of_a_sphere_is_half_its_displaced_mass():
    radius = 0.2
    hull = EllipsoidHull(radius, radius, radius)
    matrix = extrapolated_added_mass(hull, 1000.0)
    half = 0.5 * 1000.0 * hull.volume
    np.testing.assert_allclose(np.diag(matrix)[:3], half, rtol=5e-3)
    # turning, a sphere moves no fluid; the faceted one a little (measured 4e-6 rho V r^2)
    assert np.max(np.abs(np.diag(matrix)[3:])) < 1e-4 * 2 * half * radius**2


def test_vehicle_compute_reproduces_the_shipped_coefficients(tmp_path, capsys):
    """The command writes the coefficients file the REMUS file names, equal to the one
    in the repository, and prints both meshes side by side."""
    for name in ("remus100.toml", "remus100.hull.toml"):
        shutil.copy(ROOT / "vehicles" / name, tmp_path / name)
    (tmp_path / "remus100.hull.toml").unlink()
    from uvwaves_orchestrator.cli import main
    assert main(["vehicle", "compute", str(tmp_path / "remus100.toml")]) == 0
    printed = capsys.readouterr().out
    assert "1008 faces" in printed and "3936 faces" in printed and "extrapolated" in printed
    computed, shipped = (load_vehicle(path / "remus100.toml") for path in (tmp_path,
                                                                           ROOT / "vehicles"))
    np.testing.assert_allclose(computed.added_mass, shipped.added_mass, rtol=1e-9, atol=1e-9)


def model_wave_force(model, omega, heading, depth):
    """The long-wave model's force and moment on the fixed hull per metre of amplitude:
    eq. (3) linearized with the body held still, (M_f + Mbar)[:, :3] dV/dt at the CB,
    as complex amplitudes (time factor exp(-i omega t))."""
    seaway = uvwaves.Seaway.regular(1.0, omega, 0.0, heading)
    centre = np.array((0.0, 0.0, depth))
    now = seaway.kinematics(centre, 0.0)[2]
    quarter = seaway.kinematics(centre, 0.5 * math.pi / omega)[2]
    return model.fluid_mass[:, :3] @ (now + 1j * quarter)


FREQUENCIES = (0.6, 1.0, 1.4, 2.0)


def test_long_wave_force_on_the_remus_hull_at_10_m_against_bem(capsys):
    """Surge and heave in head seas, sway and heave in beam seas, omega = 0.6-2 rad/s:
    within 5 % in magnitude (measured: 2.3 % worst, surge at 2 rad/s, on the coarse
    mesh, whose volume is 1.3 % short). The pitch and yaw moments are printed
    beside BEM's: the model has only their added-mass coupling part."""
    vehicle = load_vehicle(ROOT / "vehicles" / "remus100.toml")
    model = VehicleModel.from_vehicle(vehicle)
    body = bem.hull_body(vehicle.hull, bem.DEFAULT_MESHES[0], depth=10.0)
    worst = (0.0, None)
    lines = []
    for heading, dofs in ((0.0, (0, 2)), (0.5 * math.pi, (1, 2))):
        for omega in FREQUENCIES:
            reference = np.abs(bem.excitation(body, omega, heading, vehicle.rho))
            modelled = np.abs(model_wave_force(model, omega, heading, 10.0))
            for dof in dofs:
                error = abs(modelled[dof] / reference[dof] - 1.0)
                worst = max(worst, (error, (bem.DOF_NAMES[dof], heading, omega)))
            lines.append(f"heading {math.degrees(heading):3.0f} deg omega {omega}: pitch "
                         f"{modelled[4]:.3f} (BEM {reference[4]:.3f}), yaw {modelled[5]:.3f} "
                         f"(BEM {reference[5]:.3f}) N m/m")
    with capsys.disabled():
        print("\nREMUS 100-class hull at 10 m, model vs capytaine:\n  " + "\n  ".join(lines)
              + f"\n  worst force error {100 * worst[0]:.2f} % at {worst[1]}")
    assert worst[0] < 0.05


def write_obj(path, vertices, faces):
    """A Wavefront OBJ file, as any mesher writes one (1-based vertex indices)."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices.tolist()]
    lines += ["f " + " ".join(str(i + 1) for i in dict.fromkeys(face)) for face in faces]
    path.write_text("\n".join(lines) + "\n")


def test_a_mesh_file_hull(tmp_path):
    """The REMUS profile as an OBJ mesh (80 x 48 panels, not centred on its CB): its volume,
    CB and added mass as the analytic hull's to the mesh's accuracy, and the vehicle runs."""
    hull = load_vehicle(ROOT / "vehicles" / "remus100.toml").hull
    half = hull.panels(80, 24)
    vertices = np.concatenate((half[0], half[0] * (1.0, -1.0, 1.0))) + (0.3, 0.0, -0.1)
    faces = np.concatenate((half[1], (half[1] + len(half[0]))[:, ::-1]))
    write_obj(tmp_path / "hull.obj", vertices, faces)
    text = (ROOT / "vehicles" / "remus100.toml").read_text()
    start, end = text.index("[hull]"), text.index("[mass]")
    text = (text[:start] + '[hull]\nshape = "mesh"\nfile = "hull.obj"\n'
            'coefficients = "mesh.hull.toml"\n\n' + text[end:]).replace("REMUS100", "MeshAUV")
    (tmp_path / "mesh_auv.toml").write_text(text)
    bem.compute_coefficients(tmp_path / "mesh_auv.toml", report=lambda line: None)
    vehicle = load_vehicle(tmp_path / "mesh_auv.toml")
    assert vehicle.hull.volume == pytest.approx(hull.volume, rel=5e-3)       # -0.32 % panels
    shipped = load_vehicle(ROOT / "vehicles" / "remus100.toml")
    np.testing.assert_allclose(np.diag(vehicle.added_mass)[[0, 1, 2, 4, 5]],
                               np.diag(shipped.added_mass)[[0, 1, 2, 4, 5]], rtol=1e-2)
    assert vehicle.added_mass[2, 4] == pytest.approx(shipped.added_mass[2, 4], rel=0.05)
    result = uvwaves.simulate(vehicle=vehicle, inputs=(6.6, 0.0, 0.0), duration=5.0)
    assert result.status == "ok" and result.u[-1] > 0.5


def test_a_missing_mesh_file_is_one_line(tmp_path, capsys):
    (tmp_path / "v.toml").write_text(
        (ROOT / "vehicles" / "remus100.toml").read_text()
        .replace('shape = "myring"', 'shape = "mesh"\nfile = "nowhere.stl"'))
    from uvwaves_orchestrator.cli import main
    assert main(["vehicle", "compute", str(tmp_path / "v.toml")]) == 2
    error = capsys.readouterr().err.strip()
    assert "\n" not in error and "'hull.file' = 'nowhere.stl'" in error
