"""Hull coefficients by the boundary-element method (capytaine).

``uvwaves vehicle compute FILE`` meshes the vehicle's hull, computes the
unbounded-fluid added mass with capytaine at two mesh sizes, extrapolates
(the panel error falls with the square of the panel size) and writes the
result with the displaced volume, the capytaine version and the meshes to
the hull-coefficients file the vehicle file names, so that nothing
downstream needs capytaine. :func:`excitation` gives the wave excitation
(Froude-Krylov + diffraction) on a fixed hull for the checks against the
long-wave model.

Frames: uvwaves' body axes are x fore, y starboard, z down; capytaine's are
x fore, y port, z up (free surface z = 0). The two differ by a rotation of
pi about x, so vectors and matrices map through ``diag(1, -1, -1)`` for
both forces and moments.
"""

import json
import pathlib
import sys

import numpy as np

from uvwaves.hull import MeshHull
from uvwaves.vehicle_file import (VehicleFileError, coefficients_path, hull_from_mapping,
                                  load_vehicle, read_vehicle_file)

from ..cosim.results import write_toml

__all__ = ["compute_command", "excitation_command", "DEFAULT_MESHES", "compute_coefficients", "added_mass", "excitation", "hull_body",
           "write_coefficients", "DOF_NAMES", "excitation_table", "EXCITATION_FREQUENCIES"]

#: Wave frequencies of the excitation tables [rad/s]: the paper's band.
EXCITATION_FREQUENCIES = (0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0)

#: (panels along, panels around the half hull) of the two meshes of the convergence check
DEFAULT_MESHES = ((40, 12), (80, 24))
DOF_NAMES = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
_FLIP = np.array((1.0, -1.0, -1.0, 1.0, -1.0, -1.0))   # uvwaves <-> capytaine axes
_ROUND_OFF = 1e-12
_COEFFICIENT_NAMES = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")


def _capytaine():
    try:
        import capytaine
    except ImportError:
        raise ImportError("computing hull coefficients needs capytaine: "
                          "pip install -e '.[bem]'") from None
    capytaine.set_logging("WARNING")
    return capytaine


def hull_body(hull, mesh=DEFAULT_MESHES[0], depth=None, vertices_faces=None):
    """A capytaine FloatingBody of the hull with its six rigid-body dofs about
    the CB: the half hull (``mesh`` = panels along, around) mirrored about
    the vertical centre plane, or a full mesh ``vertices_faces`` (body axes,
    origin at the CB); its CB ``depth`` [m] below the free surface, or
    centred at the origin for the unbounded fluid."""
    cpt = _capytaine()
    vertices, faces = vertices_faces if vertices_faces is not None else hull.panels(*mesh)
    vertices = vertices * _FLIP[:3]
    centre = np.zeros(3)
    if depth is not None:
        centre[2] = -depth
        vertices = vertices + centre
    surface = cpt.Mesh(vertices, faces)
    if vertices_faces is None:
        surface = cpt.ReflectionSymmetricMesh(half=surface, plane="xOz")
    return cpt.FloatingBody(mesh=surface, dofs=cpt.rigid_body_dofs(rotation_center=centre),
                            center_of_mass=centre)


def _solver(free_surface):
    cpt = _capytaine()
    # near the surface the tabulated default Green function is too noisy for
    # the small radiation terms; Liang-Wu-Noblesse is accurate there
    green = cpt.LiangWuNoblesseGF() if free_surface else None
    return cpt.BEMSolver(method="direct", **({"green_function": green} if green else {}))


def _mesh_hydrostatics(hull, mesh):
    """capytaine's volume and centre of buoyancy of the panel mesh [m^3, m, body
    axes], the hull taken 10 m under the surface so that all of it counts."""
    body = hull_body(hull, mesh, depth=10.0)
    centre = np.asarray(body.mesh.center_of_buoyancy) - (0.0, 0.0, -10.0)
    return float(body.mesh.volume), (centre * _FLIP[:3]).tolist()


def added_mass(body, rho):
    """The unbounded-fluid added mass of ``body`` [kg, kg m, kg m^2], 6 x 6 in
    uvwaves' body axes, at density ``rho``."""
    cpt = _capytaine()
    problems = [cpt.RadiationProblem(body=body, radiating_dof=dof, omega=1.0,
                                     free_surface=np.inf, water_depth=np.inf, rho=rho)
                for dof in DOF_NAMES]
    results = _solver(False).solve_all(problems, progress_bar=False)
    matrix = np.array([[result.added_mass[dof] for dof in DOF_NAMES] for result in results])
    matrix = _FLIP[:, None] * matrix * _FLIP[None, :]
    matrix = 0.5 * (matrix + matrix.T)   # symmetric in theory; BEM to its accuracy
    # terms the hull's symmetries make zero come out as round-off: zero them
    matrix[np.abs(matrix) < _ROUND_OFF * np.max(np.abs(matrix))] = 0.0
    return matrix


def excitation(body, omega, heading, rho, g=9.81):
    """The wave excitation (Froude-Krylov + diffraction) on the fixed body per
    metre of wave amplitude, in uvwaves' body axes: complex amplitudes (time
    factor exp(-i omega t), capytaine's convention) of the forces [N/m] and
    moments [N m/m], the waves travelling towards ``heading`` [rad] (0 along
    +x, pi/2 along +y: starboard; deep water)."""
    cpt = _capytaine()
    from capytaine.bem.airy_waves import froude_krylov_force
    # capytaine's wave direction is measured from +x towards its +y (port)
    problem = cpt.DiffractionProblem(body=body, omega=omega, wave_direction=-heading,
                                     free_surface=0.0, water_depth=np.inf, rho=rho, g=g)
    result = _solver(True).solve(problem)
    froude_krylov = froude_krylov_force(problem)
    forces = np.array([result.forces[dof] + froude_krylov[dof] for dof in DOF_NAMES])
    return _FLIP * forces


def excitation_table(vehicle_file, depths=(10.0, 2.0), headings=(0.0, 45.0, 90.0),
                     frequencies=EXCITATION_FREQUENCIES, mesh=DEFAULT_MESHES[1], report=print):
    """capytaine's wave excitation on a vehicle file's fixed hull, per metre of
    amplitude, for each depth [m], heading [deg] and frequency [rad/s]: a JSON-ready
    dict with the capytaine version and mesh (minutes of BEM: computed once,
    kept as a data file, `uvwaves vehicle excitation`)."""
    cpt = _capytaine()
    vehicle = load_vehicle(vehicle_file)
    rows = []
    for depth in depths:
        body = hull_body(vehicle.hull, mesh, depth=depth)
        for heading in headings:
            for omega in frequencies:
                force = excitation(body, omega, np.radians(heading), vehicle.rho, vehicle.g)
                rows.append({"depth": depth, "heading_deg": heading, "omega": omega,
                             "real": force.real.tolist(), "imag": force.imag.tolist()})
            report(f"{vehicle.name}: depth {depth:g} m, heading {heading:g} deg done")
    return {"vehicle": pathlib.Path(vehicle_file).name, "capytaine": cpt.__version__,
            "mesh": list(mesh), "faces": int(body.mesh.nb_faces), "rho": vehicle.rho,
            "g": vehicle.g, "method": "direct BEM, Liang-Wu-Noblesse Green function, infinite "
            "depth, free surface z = 0; Froude-Krylov + diffraction; time factor exp(-i omega "
            "t); uvwaves body axes (x fore, y starboard, z down), moments about the CB",
            "rows": rows}


def compute_coefficients(vehicle_file, meshes=DEFAULT_MESHES, report=print):
    """Compute the hull coefficients of a vehicle file and write them to the
    file it names (``hull.coefficients``); returns that file's path.

    For an analytic hull (ellipsoid, Myring profile) the added mass is
    computed at the two ``meshes`` and extrapolated; for a mesh file at its
    own mesh, with its volume, CB, inertia estimate and clearance discs.
    """
    cpt = _capytaine()
    vehicle_file = pathlib.Path(vehicle_file)
    data = read_vehicle_file(vehicle_file)
    target = coefficients_path(vehicle_file, data)
    if target is None:
        raise VehicleFileError(f"{vehicle_file}: key 'hull.coefficients' is missing: name the "
                               "file the hull coefficients go to, e.g. "
                               f"coefficients = \"{vehicle_file.stem}.hull.toml\"")
    rho = float((data.get("hydrodynamics") or {}).get("rho", 1025.0))
    table = {"source": {"capytaine": cpt.__version__, "method":
                        "unbounded fluid, direct BEM, half mesh mirrored about y = 0"}}
    shape = (data.get("hull") or {}).get("shape")
    if shape == "mesh":
        mesh_file = vehicle_file.parent / str(data["hull"].get("file", ""))
        if not mesh_file.is_file():
            raise VehicleFileError(f"{vehicle_file}: key 'hull.file' = "
                                   f"{data['hull'].get('file')!r} is not allowed: no such mesh "
                                   f"file beside the vehicle file")
        loaded = cpt.load_mesh(str(mesh_file))
        hull = MeshHull(np.asarray(loaded.vertices), np.asarray(loaded.faces))
        table["hull"] = hull.summary()
        body = hull_body(hull, vertices_faces=(hull.vertices, hull.faces))
        table["source"]["method"] = "unbounded fluid, direct BEM, the file's mesh"
        table["source"]["faces"] = [int(len(hull.faces))]
        matrix = added_mass(body, rho)
        report(f"{vehicle_file}: mesh {mesh_file.name}, {len(hull.faces)} faces, "
               f"V = {hull.volume:.6g} m^3; one mesh: no convergence check")
        _report_matrix(report, [matrix], matrix, [len(hull.faces)])
    else:
        hull = hull_from_mapping(data, where=str(vehicle_file))
        matrices, faces, checks = [], [], []
        for mesh in meshes:
            body = hull_body(hull, mesh)
            matrices.append(added_mass(body, rho))
            faces.append(int(body.mesh.nb_faces))
            checks.append(_mesh_hydrostatics(hull, mesh))
        coarse, fine = matrices[0], matrices[-1]
        ratio = meshes[-1][0] / meshes[0][0]
        matrix = fine + (fine - coarse) / (ratio**2 - 1.0)
        table["source"]["meshes"] = [list(mesh) for mesh in meshes]
        table["source"]["faces"] = faces
        table["source"]["extrapolation"] = (f"Richardson, second order: fine + (fine - coarse)"
                                            f" / {ratio**2 - 1.0:g}")
        table["hull"] = {"volume": hull.volume, "displaced_mass": rho * hull.volume,
                         "mesh_volumes": [volume for volume, _ in checks],
                         "mesh_centers_of_buoyancy": [centre for _, centre in checks]}
        report(f"{vehicle_file}: {shape} hull, V = {hull.volume:.6g} m^3 (the meshes "
               + ", ".join(f"{volume:.6g}" for volume, _ in checks) + f"), rho V = "
               f"{rho * hull.volume:.4g} kg, length {hull.length:.4g} m, CB at the origin (the "
               "meshes' within " + f"{max(max(map(abs, c)) for _, c in checks):.1e} m)")
        _report_matrix(report, matrices, matrix, faces)
    table["added_mass"] = {"rho": rho, "matrix": matrix.tolist()}
    write_coefficients(target, table, vehicle_file)
    load_vehicle(vehicle_file)   # the file now loads with its coefficients
    report(f"wrote {target}")
    return target


def _report_matrix(report, matrices, extrapolated, faces):
    columns = "".join(f"{f'{n} faces':>14}" for n in faces)
    spread = len(matrices) > 1
    report(f"  {'':8}{columns}" + (f"{'difference':>14}{'extrapolated':>14}" if spread else ""))
    for i, name in enumerate(_COEFFICIENT_NAMES):
        # (0.0 - x: a term that is zero prints as 0, not -0)
        values = "".join(f"{0.0 - m[i, i]:14.5g}" for m in matrices)
        line = f"  {name:8}{values}"
        if spread:
            first, last = matrices[0][i, i], matrices[-1][i, i]
            difference = f"{100.0 * abs(last - first) / abs(last):.2f} %" if last else \
                "0 (symmetry)"
            line += f"{difference:>14}{0.0 - extrapolated[i, i]:14.5g}"
        report(line)
    off = np.abs(extrapolated - np.diag(np.diag(extrapolated)))
    i, j = np.unravel_index(np.argmax(off), off.shape)
    report(f"  largest coupling term: M_f[{i},{j}] = {extrapolated[i, j]:.4g} "
           "(kg m; the fore-aft asymmetry's heave-pitch and sway-yaw terms)")


def write_coefficients(path, table, vehicle_file):
    """Write the hull-coefficients TOML (floats as repr: they round-trip exactly)."""
    header = (f"# Hull coefficients of {pathlib.Path(vehicle_file).name}, written by "
              "`uvwaves vehicle compute`; do not edit by hand.\n"
              "# Units: m^3, m, m^2, kg/m^3; added mass in kg, kg m, kg m^2 about the CB,\n"
              "# uvwaves body axes (x fore, y starboard, z down).\n\n")
    write_toml(path, table, header)


def compute_command(file):
    """``uvwaves vehicle compute``: :func:`compute_coefficients`, reported on stdout."""
    compute_coefficients(file, report=print)
    return 0


def excitation_command(file, out):
    """``uvwaves vehicle excitation``: :func:`excitation_table` written as JSON to ``out``."""
    table = excitation_table(file, report=lambda line: print(line, file=sys.stderr))
    pathlib.Path(out).write_text(json.dumps(table, indent=1) + "\n")
    print(f"wrote {out}")
    return 0
