"""uvwaves installed as users install a package: the sdist and the wheel of
``python -m build``, the wheel in a fresh virtual environment outside the
checkout, run from an empty folder; the plant it builds for a vehicle file
run where it lands (no Python, Windows)."""

import os
import pathlib
import subprocess
import sys
import sysconfig
import tarfile
import zipfile

import pytest
from fmpy import extract, read_model_description, simulate_fmu

from machines import run_without_python, windows_host
from uvwaves_orchestrator.project import SCENARIOS
from uvwaves_orchestrator.cosim.results import read_csv
from uvwaves_orchestrator.cosim.run import run_scenario

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: The top-level names the wheel may install: ours, each saying uvwaves.
TOP_LEVEL = {"uvwaves", "uvwaves_fmi", "uvwaves_orchestrator"}


@pytest.fixture(scope="module")
def distributions(tmp_path_factory):
    """(sdist, wheel) of ``python -m build`` (the wheel built from the sdist)."""
    pytest.importorskip("build", reason="the test extra's build package builds the wheel")
    out = tmp_path_factory.mktemp("dist")
    run = subprocess.run([sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    return next(out.glob("*.tar.gz")), next(out.glob("*.whl"))


@pytest.fixture(scope="module")
def installed(distributions, tmp_path_factory):
    """A fresh virtual environment with the wheel installed (not editable); the
    dependencies are this environment's, on its path after the venv's own
    site-packages. Returns its bin folder."""
    folder = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", str(folder)], check=True)
    python = folder / "bin" / "python"
    own = subprocess.run([str(python), "-c", "import sysconfig; "
                          "print(sysconfig.get_paths()['purelib'])"], capture_output=True,
                         text=True, check=True).stdout.strip()
    pathlib.Path(own, "_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--no-deps",
                    str(distributions[1])], check=True, capture_output=True)
    return folder / "bin"


def _environment():
    return {key: value for key, value in os.environ.items()
            if key not in ("UVWAVES_FMU_DIR", "PYTHONPATH")}


def test_the_distributions_hold_what_uvwaves_needs_and_no_generic_name(distributions):
    sdist, wheel = distributions
    names = zipfile.ZipFile(wheel).namelist()
    tops = {name.split("/")[0] for name in names if not name.split("/")[0].endswith(
        (".dist-info", ".data"))}
    assert tops == TOP_LEVEL
    for needed in ("uvwaves/kernel/abi.py", "uvwaves_fmi/core.py",
                   "uvwaves_orchestrator/fmu_src/underwater_vehicle.py",
                   "uvwaves_orchestrator/fmu_src/native/compiled.c",
                   "uvwaves_orchestrator/fmu_src/c_fmus/depth_heading_pd.c",
                   "uvwaves_orchestrator/toolchain/plant_host.c",
                   "uvwaves_orchestrator/scenarios/natural_seaway.toml",
                   "uvwaves_orchestrator/sweeps/operability.toml",
                   "uvwaves_orchestrator/vehicles/remus100.hull.toml"):
        assert needed in names, needed
    members = tarfile.open(sdist).getnames()
    assert any(name.endswith("fmu_src/native/slave.c") for name in members)
    assert any(name.endswith("scenarios/natural_seaway.toml") for name in members)


def test_the_wheel_runs_a_shipped_scenario_from_an_empty_folder(installed, fmus, tmp_path):
    """``uvwaves run natural_seaway`` from an empty folder, with the wheel's
    uvwaves (imported from the venv's own site-packages): exit 0, the FMUs and
    results written into that folder, z(60) that of the editable install
    (1e-12; the same sources, so the same FMUs)."""
    empty = tmp_path / "empty"
    empty.mkdir()
    where = subprocess.run([str(installed / "python"), "-c", "import uvwaves, uvwaves_fmi, "
                            "uvwaves_orchestrator as o; print(uvwaves.__file__); "
                            "print(uvwaves_fmi.__file__); print(o.__file__)"], cwd=empty,
                           capture_output=True, text=True, env=_environment(), check=True)
    for line in where.stdout.split():
        assert pathlib.Path(line).is_relative_to(installed.parent), where.stdout
    run = subprocess.run([str(installed / "uvwaves"), "run", "natural_seaway", "--quiet"],
                         cwd=empty, capture_output=True, text=True, env=_environment(),
                         timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    assert (empty / "build" / "fmus" / "UnderwaterVehicle.fmu").is_file()
    columns, _ = read_csv(empty / "results" / "natural_seaway" / "results.csv")
    editable = run_scenario(SCENARIOS / "natural_seaway.toml", tmp_path / "editable",
                            fmus["UnderwaterVehicle"].parent, plot=False)
    reference, _ = editable.results()
    assert abs(columns["plant.z"][-1] - reference["plant.z"][-1]) <= 1e-12


@pytest.fixture(scope="module")
def wheel_remus(installed, tmp_path_factory):
    """``uvwaves scenarios`` and ``uvwaves build --vehicle remus100`` run by the
    wheel from an empty folder: (the listing, the REMUS 100 plant it built
    there, that FMU unzipped)."""
    folder = tmp_path_factory.mktemp("wheel_build")
    listing = subprocess.run([str(installed / "uvwaves"), "scenarios"], cwd=folder,
                             capture_output=True, text=True, env=_environment(), check=True)
    build = subprocess.run([str(installed / "uvwaves"), "build", "--vehicle", "remus100"],
                           cwd=folder, capture_output=True, text=True, env=_environment(),
                           timeout=900)
    assert build.returncode == 0, build.stderr[-3000:]
    path = folder / "build" / "fmus" / "REMUS100.fmu"
    return listing.stdout, path, pathlib.Path(extract(str(path), str(folder / "unzipped")))


def test_the_wheel_lists_and_builds_shipped_files_by_name(wheel_remus):
    """``uvwaves scenarios`` lists the shipped files; ``uvwaves build --vehicle
    remus100`` builds the REMUS 100 plant into the current folder."""
    listing, path, _ = wheel_remus
    assert "natural_seaway_actuators" in listing and "remus100" in listing
    assert path.is_file()


def _host_arguments(folder):
    """plant_host.c's arguments for the REMUS 100 plant: 300 steps of 0.01 s at 50 N."""
    description = read_model_description(folder)
    variables = {v.name: v.valueReference for v in description.modelVariables}
    return [str(folder), "REMUS100", description.guid, "300", str(variables["thrust"]),
            str(variables["z"])]


def _z_here(path):
    """z after the host's run, from fmpy in this process (x86-64 Linux)."""
    result = simulate_fmu(str(path), stop_time=3.0, output_interval=0.01,
                          start_values={"thrust": 50.0}, output=["z"])
    return float(result["z"][-1])


def test_the_wheels_vehicle_plant_runs_with_no_python(wheel_remus, installed, native_host):
    """The plant the wheel built, in the C host in a mount namespace where no
    interpreter, not the venv either, can be found: fmpy's z here to 1e-12."""
    _, path, folder = wheel_remus
    run = run_without_python([str(native_host), *_host_arguments(folder)], folder,
                             hidden=(installed.parent,))
    assert run.returncode == 0 and run.stderr == "", (run.stdout, run.stderr)
    z = [float(line.split()[1]) for line in run.stdout.splitlines() if line.startswith("z ")]
    assert len(z) == 2 and abs(z[0] - _z_here(path)) <= 1e-12, (z, run.stdout)


def test_the_wheels_vehicle_plant_runs_on_windows(wheel_remus, tmp_path):
    """The same plant's win64 binary and kernel DLL under Wine: fmpy's z here to 1e-12."""
    _, path, folder = wheel_remus
    run = windows_host(tmp_path)
    arguments = _host_arguments(folder)
    result = run(["Z:" + arguments[0], *arguments[1:]])
    assert result.returncode == 0, (result.stdout, result.stderr[-2000:])
    z = [float(line.split()[1]) for line in result.stdout.splitlines() if line.startswith("z ")]
    assert len(z) == 2 and abs(z[0] - _z_here(path)) <= 1e-12, (z, result.stdout)
