"""Finding and building the project's FMUs.

A scenario names an FMU by path, by the name of one of the project's
FMUs (``UnderwaterVehicle.fmu``, or ``fmi3/UnderwaterVehicle.fmu`` for the
FMI 3.0 build), or by a vehicle file (``../vehicles/remus100.toml``: the
plant FMU built for that vehicle). Names resolve in the FMU build folder (``build/fmus/`` in
the current folder, or ``$UVWAVES_FMU_DIR``); an FMU there is rebuilt when it is
missing or was built from other sources than the installed ones (its
modelDescription ``version`` is the hash of its sources).
"""

import os
import pathlib
import sys

from fmpy import read_model_description

__all__ = ["build_command", "builder", "fmu_directory", "stale_fmus", "ensure_fmus", "resolve_fmu",
           "ensure_vehicle_fmu", "build_fmus"]

def builder():
    """:mod:`uvwaves_orchestrator.toolchain.build`, imported when a command needs it."""
    from . import build
    return build


def fmu_directory():
    """The FMU build folder: ``build/fmus`` in the current folder, or ``$UVWAVES_FMU_DIR``."""
    return pathlib.Path(os.environ.get("UVWAVES_FMU_DIR", pathlib.Path("build") / "fmus"))


def stale_fmus(directory=None, names=None, fmi=2):
    """Names of the project's FMUs that are missing or older than their sources."""
    directory = pathlib.Path(directory or fmu_directory())
    build = builder()
    stale = []
    for name in names or build.FMUS:
        path = build.fmu_path(name, directory, fmi)
        if not path.exists() or read_model_description(path).version != build.fmu_tag(name, fmi):
            stale.append(name)
    return stale


def _announce(names, directory):
    """One line before a build: the first on a machine takes minutes."""
    print(f"uvwaves: building {', '.join(f'{name}.fmu' for name in names)} into {directory} "
          "(missing or older than their sources; the first build on a machine also compiles "
          "their kernel for three CPU levels: about 2 minutes on 2 cores)", file=sys.stderr)


def ensure_fmus(directory=None, names=None, fmi=2):
    """Build what :func:`stale_fmus` reports; returns the names built."""
    directory = pathlib.Path(directory or fmu_directory())
    stale = stale_fmus(directory, names, fmi)
    if stale:
        _announce(stale, directory)
    for name in stale:
        if name in builder().C_FMUS:
            if builder().build_c_fmu(name, directory) is None:
                raise FileNotFoundError(f"{name}.fmu is written in C and needs a C compiler "
                                        "to be built (set CC)")
        else:
            builder().build_one(name, directory, fmi)
    return stale


def ensure_vehicle_fmu(vehicle_file, directory=None, fmi=2):
    """The plant FMU of a vehicle file in the build folder, built when missing
    or built from other sources or another version of the file."""
    directory = pathlib.Path(directory or fmu_directory())
    build = builder()
    name = build.vehicle_entry(vehicle_file).model_identifier
    path = build.fmu_path(name, directory, fmi)
    if not path.exists() or read_model_description(path).version != build.vehicle_tag(
            vehicle_file, fmi):
        _announce([name], directory)
        build.build_one(None, directory, fmi, vehicle=vehicle_file)
    return path.resolve()


def resolve_fmu(spec, base_directory, directory=None):
    """The FMU file for a scenario's ``fmu = ...`` value.

    An existing path (relative to the scenario's folder, then to the current
    folder) is used as it is; otherwise the name of a project FMU
    (``NAME.fmu``, or ``fmi3/NAME.fmu``) resolves in the build folder, built
    first if needed; a vehicle file (``*.toml``) gives its plant FMU
    (:func:`ensure_vehicle_fmu`). Raises ``FileNotFoundError``.
    """
    for candidate in (pathlib.Path(base_directory) / spec, pathlib.Path(spec)):
        if candidate.is_file():
            if candidate.suffix == ".toml":
                return ensure_vehicle_fmu(candidate, directory)
            return candidate.resolve()
    relative = pathlib.PurePosixPath(spec)
    name = relative.name[:-4] if relative.name.endswith(".fmu") else relative.name
    fmi = 3 if relative.parent.name == "fmi3" else 2
    known = {**builder().FMUS, **builder().C_FMUS}
    if name in known and (str(relative.parent) == "." or (
            str(relative.parent) == "fmi3" and name not in builder().C_FMUS)):
        directory = pathlib.Path(directory or fmu_directory())
        ensure_fmus(directory, [name], fmi)
        return builder().fmu_path(name, directory, fmi).resolve()
    raise FileNotFoundError(f"FMU '{spec}' not found (looked in {base_directory} and the "
                            f"current folder; project FMUs are "
                            f"{', '.join(known) or 'unavailable'}, as NAME.fmu or fmi3/NAME.fmu)")


def build_fmus(dest=None, fmi=2, vehicle=None):
    """``uvwaves build``: :func:`uvwaves_orchestrator.toolchain.build.build` into ``dest``
    (default the FMU build folder)."""
    return builder().build(dest or fmu_directory(), fmi, vehicle)


def build_command(dest=None, fmi=2, vehicle=None):
    """``uvwaves build``: build and list the FMUs with their sizes; returns 0."""
    for (name, version), path in build_fmus(dest, fmi, vehicle).items():
        print(f"{name} (FMI {version}.0): {path} ({path.stat().st_size / 1024:.0f} kB)")
    return 0
