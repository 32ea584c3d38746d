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

import dataclasses
import json
import math
import pathlib
import sys
import textwrap

import numpy as np

from uvwaves.hull import MeshHull
from uvwaves.hydrostatics import reach_along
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


def hull_body(hull, mesh=DEFAULT_MESHES[0], depth=None, vertices_faces=None, wetted=False):
    """A capytaine FloatingBody of the hull with its six rigid-body dofs about
    the CB: the half hull (``mesh`` = panels along, around) mirrored about
    the vertical centre plane, or a full mesh ``vertices_faces`` (body axes,
    origin at the CB); its CB ``depth`` [m] below the free surface, or
    centred at the origin for the unbounded fluid. ``wetted``: only the
    level hull's wetted surface, its waterline a line of the mesh
    (``EllipsoidHull.wetted_panels``), for the floating hull's waterplane;
    otherwise the whole hull, which ``immersed_part()`` clips."""
    cpt = _capytaine()
    if wetted and (depth is None or not hasattr(hull, "wetted_panels")):
        raise ValueError(f"a wetted-surface mesh is made for an ellipsoid at a depth, not a "
                         f"{hull.shape} hull at depth {depth!r}")
    if vertices_faces is not None:
        vertices, faces = vertices_faces
    else:
        vertices, faces = hull.wetted_panels(*mesh, depth) if wetted else hull.panels(*mesh)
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
    if target.is_file() and "surface_radiation" in read_vehicle_file(target):
        report(f"  the near-surface table of {target.name} is not kept (it was of the old "
               f"coefficients): run `uvwaves vehicle surface {vehicle_file}` again")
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


#: Submergences of the surface tables: the CB's depth below the calm surface
#: over the hull's half height (0: half out of the water, 1: the top awash).
#: The last is deep enough to be taken as unbounded fluid (the table's ends).
#: Not 1 itself: a hull touching the surface from below is BEM's singular
#: case (its two meshes 19 kg apart in the heave added mass there, against
#: under 4 kg at 0.94 and 0.5 kg at 1.08).
SURFACE_DEPTHS = (0.0, 0.25, 0.5, 0.65, 0.75, 0.82, 0.88, 0.94, 1.08, 1.2, 1.4, 1.7,
                  2.2, 3.0, 4.5, 7.0, 11.0, 17.0)
#: The reserve buoyancy of the floating condition whose natural frequencies the
#: table is taken at (the issue's 1 %: real AUVs carry 0.5-2 %)
SURFACE_RESERVE = 0.01
#: (panels along, around the half hull) of the surface tables' two meshes
SURFACE_MESHES = ((30, 12), (60, 24))
_RESTORED = (2, 3, 4)          # heave, roll, pitch: the modes with a natural frequency
_FREQUENCY_OF = (2, 2, 2, 3, 4, 2)   # whose frequency each mode's column is taken at


def radiation(body, omegas, rho, g=9.81):
    """Added mass and radiation damping of ``body`` in deep water with its
    free surface at z = 0, column j from the problem radiating dof j at
    ``omegas[j]`` [rad/s], in uvwaves' body axes (6 x 6 each, symmetrized)."""
    cpt = _capytaine()
    added, damping = np.zeros((6, 6)), np.zeros((6, 6))
    solver = _solver(True)
    for omega in sorted(set(omegas)):
        dofs = [j for j in range(6) if omegas[j] == omega]
        problems = [cpt.RadiationProblem(body=body, radiating_dof=DOF_NAMES[j], omega=omega,
                                         free_surface=0.0, water_depth=np.inf, rho=rho, g=g)
                    for j in dofs]
        for j, result in zip(dofs, solver.solve_all(problems, progress_bar=False)):
            added[:, j] = [result.added_mass[dof] for dof in DOF_NAMES]
            damping[:, j] = [result.radiation_damping[dof] for dof in DOF_NAMES]
    flip = _FLIP[:, None] * _FLIP[None, :]
    return 0.5 * (added + added.T) * flip, 0.5 * (damping + damping.T) * flip


def floating_condition(vehicle, reserve=SURFACE_RESERVE):
    """The level floating hull of ``vehicle`` with ``reserve`` buoyancy: its CB's
    depth [m], the model's hydrostatic stiffness diagonal (heave [N/m], roll,
    pitch [N m/rad], by central differences of the plant's own force) and
    the rigid-body mass matrix (6 x 6)."""
    from scipy.optimize import brentq

    import uvwaves
    from uvwaves.dynamics import VehicleModel
    floating = dataclasses.replace(vehicle, reserve_buoyancy=reserve, surface_radiation=None)
    model = VehicleModel.from_vehicle(floating)
    calm = uvwaves.Seaway.calm()

    def force(depth, roll=0.0, pitch=0.0):
        state = uvwaves.dynamics.initial_state((0.0, 0.0, depth), (roll, pitch, 0.0))
        return model.generalized_force(0.0, state, calm, (0.0, 0.0, 0.0))

    depth = brentq(lambda z: force(z)[2], -0.99 * model.hull_reach, model.hull_reach,
                   xtol=1e-14)
    step = 1e-5
    stiffness = np.array((
        -(force(depth + step)[2] - force(depth - step)[2]) / (2 * step),
        -(force(depth, step)[3] - force(depth, -step)[3]) / (2 * step),
        -(force(depth, 0.0, step)[4] - force(depth, 0.0, -step)[4]) / (2 * step)))
    return depth, stiffness, model.rigid_body_mass


def natural_frequencies(vehicle, depth, stiffness, rigid, mesh, report=print):
    """Heave, roll and pitch natural frequencies [rad/s] of the floating hull at
    CB ``depth``: omega = sqrt(C / (M_b + A(omega))), iterated on capytaine's
    added mass at ``mesh`` from the deep value."""
    body = hull_body(vehicle.hull, mesh, depth=depth).immersed_part()
    deep = np.diag(vehicle.added_mass)
    omegas = {}
    for mode, c in zip(_RESTORED, stiffness):
        omega = math.sqrt(c / (rigid[mode, mode] + deep[mode]))
        for _ in range(6):
            added, _ = radiation(body, (omega,) * 6, vehicle.rho, vehicle.g)
            new = math.sqrt(c / (rigid[mode, mode] + added[mode, mode]))
            converged = abs(new - omega) < 1e-4 * omega
            omega = new
            if converged:
                break
        omegas[mode] = omega
        report(f"  {DOF_NAMES[mode]}: C = {c:.5g}, natural frequency {omega:.4f} rad/s "
               f"(period {2 * math.pi / omega:.3f} s)")
    return omegas


def surface_table(vehicle, depths=SURFACE_DEPTHS, meshes=SURFACE_MESHES, report=print):
    """capytaine's added mass and radiation damping of ``vehicle``'s level hull
    at each CB submergence of ``depths`` (over the hull's half height),
    frequency-independent: each mode at the floating hull's natural frequency
    (heave, roll, pitch; surge, sway and yaw, which have none, at heave's).
    The added mass is kept as its change from the unbounded fluid's on the
    same mesh (so that the mesh's volume error cancels), extrapolated over
    the two ``meshes`` as for the deep coefficients; the last depth is
    taken as unbounded (both set to 0 there, what they were reported).
    Returns a JSON-ready dict (dimensional: m, kg, kg m^2, kg/s ...)."""
    cpt = _capytaine()
    discs = vehicle.hull.clearance_discs()
    half_height = float(reach_along(None if discs is not None else vehicle.hull.semi_axes, discs,
                                    (0.0, 0.0, 1.0)))
    floating, stiffness, rigid = floating_condition(vehicle)
    report(f"{vehicle.name}: floating with {SURFACE_RESERVE:.0%} reserve at CB depth "
           f"{floating:.6f} m ({floating / half_height:.4f} half heights)")
    omegas = natural_frequencies(vehicle, floating, stiffness, rigid, meshes[-1], report)
    by_mode = tuple(omegas[_FREQUENCY_OF[j]] for j in range(6))
    changes, dampings = [], []
    for mesh in meshes:
        unbounded = added_mass(hull_body(vehicle.hull, mesh), vehicle.rho)
        rows_a, rows_b = [], []
        for depth in depths:
            body = hull_body(vehicle.hull, mesh, depth=depth * half_height).immersed_part()
            added, damping = radiation(body, by_mode, vehicle.rho, vehicle.g)
            rows_a.append(added - unbounded)
            rows_b.append(damping)
        changes.append(np.array(rows_a))
        dampings.append(np.array(rows_b))
        report(f"  mesh {mesh}: done")
    ratio = meshes[-1][0] / meshes[0][0]
    change = changes[-1] + (changes[-1] - changes[0]) / (ratio**2 - 1.0)
    damping = dampings[-1] + (dampings[-1] - dampings[0]) / (ratio**2 - 1.0)
    deep = np.diag(vehicle.added_mass)
    report(f"  at the deepest point ({depths[-1]:g} half heights) the change of the heave "
           f"added mass is {change[-1, 2, 2] / deep[2]:.2e} of the deep value, its damping "
           f"{damping[-1, 2, 2]:.3g} kg/s: both taken as 0 there")
    change[-1], damping[-1] = 0.0, 0.0
    for k, depth in enumerate(depths):
        report(f"  h/c {depth:6.3f}: A33 {deep[2] + change[k, 2, 2]:8.3f} A55 "
               f"{deep[4] + change[k, 4, 4]:7.3f} A22 {deep[1] + change[k, 1, 1]:8.3f}  "
               f"B33 {damping[k, 2, 2]:8.4f} B55 {damping[k, 4, 4]:8.4f} B22 "
               f"{damping[k, 1, 1]:8.4f}   (mesh spread A33 "
               f"{abs(changes[-1][k, 2, 2] - changes[0][k, 2, 2]):.2g})")
    return {"capytaine": cpt.__version__, "meshes": [list(mesh) for mesh in meshes],
            "reserve": SURFACE_RESERVE, "half_height": half_height,
            "floating_depth": floating, "stiffness": stiffness.tolist(),
            "frequencies": list(by_mode), "submergences": list(depths),
            "depths": [d * half_height for d in depths],
            "added_mass_change": change.tolist(), "damping": damping.tolist()}


#: Relative size under which a surface table's entry is BEM round-off (the
#: terms the level hull's symmetries make zero: measured below 1e-5; the
#: smallest of the others 1e-2)
_TABLE_ROUND_OFF = 1e-4


def dimensionless_table(table, vehicle, report=print):
    """A :func:`surface_table` made dimensionless as
    :func:`uvwaves.radiation.scaled_table` reads it: depths over the half
    height, added-mass changes over ``sqrt(A_ii A_jj)``, damping over that
    times ``sqrt(g / c)`` (``A`` the deep added mass's diagonal); the added
    mass's positive part (:func:`_positive_part`); entries under 1e-4 of
    their matrix's largest set to 0."""
    deep = np.diag(vehicle.added_mass)
    scale = np.sqrt(np.outer(deep, deep))
    height = table["half_height"]
    frequency = math.sqrt(vehicle.g / height)
    result = {"depths": list(table["submergences"])}
    for name, divisor in (("added_mass_change", scale), ("damping", scale * frequency)):
        # a mode with no deep added mass (a body of revolution's roll) has none near
        # the surface either: 0 over 0 is 0
        matrices = np.divide(table[name], divisor, out=np.zeros((len(table[name]), 6, 6)),
                             where=divisor > 0.0)
        for k, matrix in enumerate(matrices):
            if name == "added_mass_change":
                matrix[:] = _positive_part(matrix, table["submergences"][k], report)
            matrix[np.abs(matrix) < _TABLE_ROUND_OFF * np.max(np.abs(matrix), initial=0.0)] = 0.0
        result[name] = matrices.ravel().tolist()
    return result


def _positive_part(change, submergence, report):
    """A dimensionless added-mass change whose added mass ``I + change`` is
    positive semi-definite: its negative eigenvalues (a mode's added mass at
    its frequency below zero, which a time-domain model cannot take) set to
    0. Being so over ``sqrt(A_ii A_jj)``, it stays so for every hull the
    table is carried to, and ``M_b`` + it is positive definite."""
    values, vectors = np.linalg.eigh(np.eye(6) + change)
    if values[0] >= 0.0:
        return change
    report(f"  h/c {submergence:g}: the added mass's eigenvalues "
           + ", ".join(f"{value:.3g}" for value in values[values < 0.0])
           + " (of the deep) set to 0, along " + ", ".join(
               "(" + " ".join(f"{x:.2f}" for x in vectors[:, i]) + ")"
               for i in np.flatnonzero(values < 0.0)))
    return vectors @ np.diag(np.clip(values, 0.0, None)) @ vectors.T - np.eye(6)


def _rows(values, width=6):
    """A flat tuple's text, ``width`` numbers (a matrix row) to a line."""
    lines = ["    " + " ".join(f"{value!r}," for value in values[i:i + width])
             for i in range(0, len(values), width)]
    return "(\n" + "\n".join(lines) + "\n)"


def write_ellipsoid_table(table, vehicle_file, vehicle, path, report=print):
    """Write the ellipsoid's surface table as the Python module
    ``uvwaves.ellipsoid_surface_table`` (numbers the kernel compiles in)."""
    scaled = dimensionless_table(table, vehicle, report)
    story = (f"Written by ``uvwaves vehicle surface {vehicle_file}``: do not edit. capytaine "
             f"{table['capytaine']}, direct BEM, Liang-Wu-Noblesse Green function, deep water, "
             f"the level hull clipped at the surface, meshes {table['meshes']} (half hull) "
             f"extrapolated. Each mode at the floating hull's natural frequency "
             f"({table['reserve']:.0%} reserve, CB {table['floating_depth']:.6f} m deep): "
             + ", ".join(f"{name} {omega:.4f}" for name, omega in zip(
                 ("surge", "sway", "heave", "roll", "pitch", "yaw"), table["frequencies"]))
             + " rad/s.")
    lines = [
        '"""The paper\'s ellipsoid near the free surface, dimensionless',
        "(uvwaves.radiation.scaled_table).",
        "",
        *textwrap.wrap(story, 79),
        '"""',
        "",
        "#: the semi-axes the table was computed for [m]",
        f"SEMI_AXES = {tuple(float(x) for x in vehicle.hull.semi_axes)!r}",
        "#: the frequencies each mode's column is taken at [rad/s] (surge ... yaw)",
        f"FREQUENCIES = {tuple(table['frequencies'])!r}",
        "#: the meshes (panels along, around the half hull), extrapolated",
        f"MESHES = {tuple(tuple(mesh) for mesh in table['meshes'])!r}",
        "#: the submergences over the half height c",
        f"DEPTHS = {tuple(scaled['depths'])!r}",
        "#: the added mass's change from the deep one over sqrt(A_ii A_jj), 6 x 6 per depth",
        f"ADDED_MASS = {_rows(scaled['added_mass_change'])}",
        "#: the radiation damping over sqrt(A_ii A_jj) sqrt(g / c), 6 x 6 per depth",
        f"DAMPING = {_rows(scaled['damping'])}",
    ]
    text = "\n".join(lines) + "\n"
    pathlib.Path(path).write_text(text)
    return path


def write_surface_coefficients(table, vehicle_file, vehicle, report=print):
    """Add the surface table, dimensionless, to the hull-coefficients file the
    vehicle file names (``[surface_radiation]``); returns its path."""
    vehicle_file = pathlib.Path(vehicle_file)
    target = coefficients_path(vehicle_file, read_vehicle_file(vehicle_file))
    if target is None or not target.is_file():
        raise VehicleFileError(f"{vehicle_file}: its hull-coefficients file is missing: run "
                               "`uvwaves vehicle compute` on it first")
    coefficients = read_vehicle_file(target)
    scaled = dimensionless_table(table, vehicle, report)
    coefficients["surface_radiation"] = {
        "capytaine": table["capytaine"], "meshes": table["meshes"],
        "reserve": table["reserve"], "floating_depth": table["floating_depth"],
        "frequencies": table["frequencies"], "half_height": table["half_height"],
        "depths": scaled["depths"], "added_mass": scaled["added_mass_change"],
        "damping": scaled["damping"]}
    write_coefficients(target, coefficients, vehicle_file)
    return target


def surface_command(file, out=None):
    """``uvwaves vehicle surface``: :func:`surface_table` of a vehicle file:
    for an ellipsoid written as ``uvwaves.ellipsoid_surface_table`` (or to
    ``out``), which every ellipsoid takes; for any other hull into its
    hull-coefficients file."""
    vehicle = load_vehicle(file)
    if vehicle.hull.shape == "mesh":
        raise VehicleFileError(f"{file}: key 'hull.shape' = 'mesh' is not allowed here: surface "
                               "tables are computed for the analytic hulls (ellipsoid, myring)")
    report = lambda line: print(line, file=sys.stderr)  # noqa: E731
    table = surface_table(vehicle, report=report)
    if vehicle.hull.shape == "ellipsoid":
        import uvwaves
        target = out or pathlib.Path(uvwaves.__file__).parent / "ellipsoid_surface_table.py"
        write_ellipsoid_table(table, file, vehicle, target, report=report)
    else:
        target = write_surface_coefficients(table, file, vehicle, report)
    load_vehicle(file)   # the file loads with its table
    print(f"wrote {target}")
    return 0
