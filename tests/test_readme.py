"""The README's and the user guide's examples (``docs/guide/*.md``) run as
written: a broken example fails the suite.

Python blocks run in a fresh interpreter from a folder whose ``build/fmus``
holds the FMUs built for this session; TOML blocks load with the project's
scenario and sweep readers; the "Your own vehicle" walk-through runs as a shell
script. (The other shell commands are the CLI tests' and the native-host
tests' subject.)
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

from uvwaves_orchestrator.scenario import load_scenario, tomllib
from uvwaves_orchestrator.sweep import load_sweep

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs" / "guide").glob("*.md"))]
BLOCKS = [block for page in PAGES
          for block in re.findall(r"```(\w+)\n(.*?)```", page.read_text(), re.S)]
PYTHON = [code for language, code in BLOCKS if language == "python"]
TOML = [code for language, code in BLOCKS if language == "toml"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory, fmus):
    """A user's working folder: build/fmus as after the first run, and the scenarios."""
    work = tmp_path_factory.mktemp("readme")
    (work / "build").mkdir()
    (work / "build" / "fmus").symlink_to(next(iter(fmus.values())).parent)
    shutil.copytree(ROOT / "scenarios", work / "scenarios")
    shutil.copytree(ROOT / "vehicles", work / "vehicles")
    return work


def test_the_readme_has_its_examples():
    assert len(PYTHON) >= 3 and len(TOML) >= 2


@pytest.mark.parametrize("code", PYTHON, ids=[f"python{i}" for i in range(len(PYTHON))])
def test_python_example_runs(code, folder):
    if "libcosimpy" in code:
        pytest.importorskip("libcosimpy")
    run = subprocess.run([sys.executable, "-c", code], cwd=folder, capture_output=True,
                         text=True, timeout=300, env={**os.environ, "MPLBACKEND": "Agg"})
    assert run.returncode == 0, run.stderr[-2000:]


@pytest.mark.parametrize("code", TOML, ids=[f"toml{i}" for i in range(len(TOML))])
def test_every_toml_block_is_toml(code):
    """Fragments too (the sensors' wiring) read as TOML."""
    assert tomllib.loads(code)


def test_the_sensors_fragment_is_the_shipped_scenarios(folder):
    fragment = tomllib.loads(next(code for code in TOML if "sensors.measured_*" in code))
    shipped = load_scenario(folder / "scenarios" / "natural_seaway_sensors.toml")
    assert fragment["experiment"]["order"] == shipped.order
    assert [(c["from"], c["to"]) for c in fragment["connections"]] == [
        (c.source, c.target) for c in shipped.connections]


def test_the_actuators_fragment_is_the_shipped_scenarios(folder):
    fragment = tomllib.loads(next(code for code in TOML if "actuators.propeller_thrust" in code))
    shipped = load_scenario(folder / "scenarios" / "natural_seaway_actuators.toml")
    assert fragment["experiment"]["order"] == shipped.order
    assert [(c["from"], c["to"]) for c in fragment["connections"]] == [
        (c.source, c.target) for c in shipped.connections]
    assert (fragment["instances"]["plant"]["parameters"]["fin_input"]
            == shipped.instances["plant"].parameters["fin_input"] == 1)


def test_scenario_example_loads(folder):
    scenario_text = next(code for code in TOML if "[experiment]" in code and "stop =" in code)
    path = folder / "scenarios" / "readme_example.toml"
    path.write_text(scenario_text)
    scenario = load_scenario(path)
    assert scenario.stop == 60.0 and set(scenario.instances) == {"plant", "controller"}


def test_sweep_example_loads(folder):
    sweep_text = next(code for code in TOML if "[vary]" in code)
    (folder / "sweeps").mkdir(exist_ok=True)
    path = folder / "sweeps" / "readme_example.toml"
    path.write_text(sweep_text)
    sweep = load_sweep(path)
    assert len(list(sweep.runs())) == 7 * 8 * 2


WALKTHROUGHS = {"own_vehicle": "uvwaves vehicle compute", "controller_design": "uvwaves design-lqr"}


@pytest.mark.parametrize("name", WALKTHROUGHS)
def test_a_walkthrough_runs(tmp_path, fmus, name):
    """The README's walk-throughs ("Your own vehicle", "Designing a controller"),
    command by command, in a user's folder."""
    pytest.importorskip("capytaine", reason="uvwaves vehicle compute needs capytaine")
    pytest.importorskip("control", reason="uvwaves design-lqr needs python-control")
    script = next(code for language, code in BLOCKS
                  if language == "bash" and WALKTHROUGHS[name] in code)
    shutil.copytree(ROOT / "scenarios", tmp_path / "scenarios")
    shutil.copytree(ROOT / "vehicles", tmp_path / "vehicles")
    fmu_dir = next(iter(fmus.values())).parent
    path = os.pathsep.join((str(pathlib.Path(sys.executable).parent), os.environ["PATH"]))
    run = subprocess.run(["bash", "-e", "-c", script], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600,
                         env={**os.environ, "PATH": path, "MPLBACKEND": "Agg",
                              "UVWAVES_FMU_DIR": str(fmu_dir)})
    assert run.returncode == 0, run.stderr[-2000:]
    result = {"own_vehicle": "my_auv", "controller_design": "my_lqr"}[name]
    assert (tmp_path / "results" / result / "plot.png").is_file()
    if name == "own_vehicle":
        assert (tmp_path / "vehicles" / "my_auv.hull.toml").is_file()
        assert (fmu_dir / "MyAUV.fmu").is_file()
