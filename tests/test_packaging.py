"""uvwaves installed as users install a package: the sdist and the wheel of
``python -m build``, the wheel in a fresh virtual environment outside the
checkout, run from an empty folder."""

import os
import pathlib
import subprocess
import sys
import sysconfig
import tarfile
import zipfile

import pytest

from uvwaves_orchestrator.project import SCENARIOS
from uvwaves_orchestrator.results import read_csv
from uvwaves_orchestrator.run import run_scenario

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
                   "uvwaves_orchestrator/plant_host.c",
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


def test_the_wheel_lists_and_builds_shipped_files_by_name(installed, tmp_path):
    """``uvwaves scenarios`` lists the shipped files; ``uvwaves build --vehicle
    remus100`` builds the REMUS 100 plant into the current folder."""
    listing = subprocess.run([str(installed / "uvwaves"), "scenarios"], cwd=tmp_path,
                             capture_output=True, text=True, env=_environment(), check=True)
    assert "natural_seaway_actuators" in listing.stdout and "remus100" in listing.stdout
    build = subprocess.run([str(installed / "uvwaves"), "build", "--vehicle", "remus100"],
                           cwd=tmp_path, capture_output=True, text=True, env=_environment(),
                           timeout=900)
    assert build.returncode == 0, build.stderr[-3000:]
    assert (tmp_path / "build" / "fmus" / "REMUS100.fmu").is_file()
