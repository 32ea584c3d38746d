"""The README's and the user guide's examples (``docs/guide/*.md``) run as
written: a broken example fails the suite.

Python blocks run in a fresh interpreter from a folder whose ``build/fmus``
holds the FMUs built for this session; TOML blocks load with the project's
scenario and sweep readers; every shell block runs as a script in a user's
folder, but those marked as not to be run (the suite's own command, a server
that never exits), each saying why.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

from uvwaves_orchestrator.cosim.scenario import load_scenario, tomllib
from uvwaves_orchestrator.studies.sweep import load_sweep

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


@pytest.mark.parametrize("marker, scenario", [
    ("sensors.measured_*", "natural_seaway_sensors"),
    ("actuators.propeller_thrust", "natural_seaway_actuators")])
def test_a_wiring_fragment_is_the_shipped_scenarios(folder, marker, scenario):
    """The guide's fragment of a device's wiring (its Gauss-Seidel order, its
    connections, the plant parameters it sets) is the shipped scenario's."""
    fragment = tomllib.loads(next(code for code in TOML if marker in code))
    shipped = load_scenario(folder / "scenarios" / f"{scenario}.toml")
    assert fragment["experiment"]["order"] == shipped.order
    assert [(c["from"], c["to"]) for c in fragment["connections"]] == [
        (c.source, c.target) for c in shipped.connections]
    for name, value in fragment.get("instances", {}).get("plant", {}).get(
            "parameters", {}).items():
        assert shipped.instances["plant"].parameters[name] == value, name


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


#: A shell block the suite does not run says why in an HTML comment just before
#: it (invisible on the site): the suite's own command, a server that never exits.
NOT_RUN = re.compile(r"<!-- not run by the suite: (.+?) -->$")
HOSTS = pathlib.Path(os.environ.get("UVWAVES_TEST_HOSTS", ROOT.parent / "shared" / "hosts"))


def _shell_blocks():
    """[(name, code, why it is not run or None)] of every bash block of the pages."""
    blocks = []
    for page in PAGES:
        text = page.read_text()
        for k, match in enumerate(re.finditer(r"```bash\n(.*?)```", text, re.S)):
            before = text[:match.start()].rstrip("\n").rsplit("\n", 1)[-1]
            reason = NOT_RUN.match(before)
            blocks.append((f"{page.stem}-{k}", match.group(1), reason and reason.group(1)))
    return blocks


SHELL = _shell_blocks()
#: What a block needs beyond the project, by a word of it: the extra or host, how to get it.
NEEDS = {"uvwaves vehicle compute": ("capytaine", "the bem extra's capytaine"),
         "design-lqr": ("control", "the control extra's python-control")}
#: What a walk-through leaves in its folder, by a word of it.
LEAVES = {"uvwaves vehicle compute": ("results/my_auv/plot.png", "vehicles/my_auv.hull.toml"),
          "design-lqr scenarios/remus100": ("results/my_lqr/plot.png",),
          "OMSimulator": ("oms.csv",), "uvwaves sweep": ("results/operability/runs.csv",),
          "compare-controllers": ("results/natural_seaway_actuators/plot.png",)}


def test_every_shell_block_is_run_or_says_why_not():
    assert len(SHELL) >= 10
    skipped = [(name, reason) for name, _, reason in SHELL if reason]
    assert all(len(reason) > 20 for _, reason in skipped), skipped
    assert len(skipped) <= 5, skipped   # the set-up commands, the docs build, the wheel, dask


def _hosts_path(tmp_path):
    """A folder of the FMI hosts the blocks name (OMSimulator, fmusim, ecos) where the
    suite finds them; skips the block where one is missing."""
    folder = tmp_path / "hosts"
    folder.mkdir()
    for name, host in (("OMSimulator", HOSTS / "omsimulator" / "bin" / "OMSimulator"),
                       ("fmusim", HOSTS / "fmusim")):
        if host.exists():
            (folder / name).symlink_to(host)
    try:
        import ecospy
        binaries = pathlib.Path(ecospy.__file__).parent / "binaries"
        shutil.copytree(binaries, folder / "ecos-binaries")
        (folder / "ecos-binaries" / "ecos").chmod(0o755)   # the wheel keeps no executable bit
        (folder / "ecos").symlink_to(folder / "ecos-binaries" / "ecos")
    except Exception:   # without Debian's libtbb12 ecospy's import raises OSError
        pass
    return folder


@pytest.mark.parametrize("name, code", [(name, code) for name, code, reason in SHELL
                                        if not reason],
                         ids=[name for name, _, reason in SHELL if not reason])
def test_a_shell_block_runs_as_written(tmp_path, fmus, name, code):
    """Every shell block of the README and the guide that is meant to be run,
    as written, in a user's folder (the shipped scenarios, sweeps and vehicles
    copied there; the FMUs built for this session; the hosts where the suite
    finds them, on the PATH an ``env -i`` sets): it exits 0 and leaves what it
    says it writes."""
    for word, (module, what) in NEEDS.items():
        if word in code:
            pytest.importorskip(module, reason=f"the block needs {what}")
    for part in ("scenarios", "vehicles", "sweeps"):
        shutil.copytree(ROOT / part, tmp_path / part)
    fmu_dir = next(iter(fmus.values())).parent
    (tmp_path / "build").mkdir()
    (tmp_path / "build" / "fmus").symlink_to(fmu_dir)   # as after the first run
    hosts = _hosts_path(tmp_path)
    for tool in ("OMSimulator", "fmusim", "ecos"):
        if f" {tool} " in code and not (hosts / tool).exists():
            pytest.skip(f"{tool} is not on this machine (the suite's hosts: {HOSTS}; ecospy)")
    script = code.replace("env -i PATH=/usr/bin:/bin", f"env -i PATH={hosts}:/usr/bin:/bin")
    path = os.pathsep.join((str(pathlib.Path(sys.executable).parent), os.environ["PATH"]))
    run = subprocess.run(["bash", "-e", "-c", script], cwd=tmp_path, capture_output=True,
                         text=True, timeout=900,
                         env={**os.environ, "PATH": path, "MPLBACKEND": "Agg",
                              "UVWAVES_FMU_DIR": str(fmu_dir)})
    assert run.returncode == 0, (run.stdout[-2000:], run.stderr[-2000:])
    for word, files in LEAVES.items():
        if word in code:
            for file in files:
                assert (tmp_path / file).is_file(), file
    if "uvwaves vehicle compute" in code:
        assert (fmu_dir / "MyAUV.fmu").is_file()