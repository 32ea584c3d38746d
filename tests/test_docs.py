"""The documentation builds warning-free from the repository alone, and its
generated reference pages cover what they claim: every public name of
``uvwaves``, every variable of every built FMU. (The user guide's code blocks
run in ``tests/test_readme.py``.)"""

import html
import pathlib
import re
import shutil
import subprocess
import sys
import time
from importlib import metadata

import pytest
from fmpy import read_model_description

import uvwaves
from machines import wine
from uvwaves_orchestrator.toolchain import build

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: The longest an example may run when the docs are built [s].
EXAMPLE_BUDGET = 60.0


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The HTML site built into a temporary folder, warnings as errors (the
    generated sources, docs/auto_examples and docs/reference/generated, are
    left in the checkout, as a build there leaves them); (its folder, the
    build's seconds)."""
    pytest.importorskip("sphinx", reason="the docs extra is not installed: pip install -e '.[docs]'")
    pytest.importorskip("sphinx_gallery", reason="the docs extra is not installed")
    # the examples' budget is their own run: numba's kernels compiled first, as
    # after any first use (or loaded, once the suite's compiling process has them)
    from uvwaves import fastpath
    fastpath.ensure_compiled("simulate")
    work = tmp_path_factory.mktemp("docs")
    out = work / "html"
    started = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html",
                          "-d", str(work / "doctrees"), str(ROOT / "docs"), str(out)],
                         capture_output=True, text=True, timeout=900, cwd=ROOT,
                         env={"MPLBACKEND": "Agg", **_environment()})
    assert run.returncode == 0, (run.stdout[-3000:], run.stderr[-3000:])
    assert "WARNING" not in run.stderr, run.stderr[-3000:]
    return out, time.perf_counter() - started


def _environment():
    import os
    return {key: value for key, value in os.environ.items() if key != "MPLBACKEND"}


def test_every_public_name_has_an_api_page(site):
    out, _ = site
    for name in uvwaves.__all__:
        page = out / "reference" / "generated" / f"uvwaves.{name}.html"
        assert page.is_file(), f"uvwaves.{name} has no API page"
        assert f"uvwaves.{name}" in page.read_text()


def _sections(text):
    """{section id: its table's HTML} of the FMU reference page."""
    parts = re.split(r'<section id="([\w-]+)">', text)
    return {parts[i]: parts[i + 1].split("</table>")[0] for i in range(1, len(parts) - 1, 2)}


def test_the_fmu_pages_list_every_variable_of_the_built_fmus(site, fmus):
    out, _ = site
    sections = _sections((out / "reference" / "fmus.html").read_text())
    for name in build.FMUS:
        section = next(body for key, body in sections.items() if key.startswith(name.lower()))
        listed = re.findall(r'<span class="pre">([\w()]+)</span>', section)   # der(x) too
        description = read_model_description(str(fmus[name]))
        variables = [v.name for v in description.modelVariables]
        assert listed == variables, name
        for variable in description.modelVariables:   # each unit shows beside its name
            unit = variable.unit or getattr(variable.declaredType, "unit", None)
            if unit:
                assert html.escape(unit) in section


def test_every_example_runs_within_its_budget(site):
    out, seconds = site
    examples = sorted((ROOT / "examples").glob("plot_*.py"))
    assert len(examples) >= 4
    for example in examples:
        page = out / "auto_examples" / f"{example.stem}.html"
        text = page.read_text()
        assert page.is_file() and "sphx-glr-single-img" in text, example.name
        spent = float(re.search(r"Total running time of the script:.*?([\d.]+) seconds", text,
                                re.S).group(1))
        minutes = re.search(r"\((\d+) minutes", text)
        spent += 60.0 * int(minutes.group(1)) if minutes else 0.0
        assert spent <= EXAMPLE_BUDGET, (example.name, spent)
    print(f"docs built in {seconds:.1f} s")


def test_the_cli_and_file_pages_are_generated(site):
    out, _ = site
    cli = (out / "reference" / "cli.html").read_text()
    for command in ("run", "sweep", "build", "bench", "design-lqr"):
        assert f"<h3>{command}<" in cli, command
    files = (out / "reference" / "files.html").read_text()
    for key in ("checkpoint_every", "stern_planes", "metrics"):
        assert key in files, key


def _chromium():
    import shutil
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_the_math_renders_with_no_network(site, tmp_path):
    """The theory page's equations render from the site's own MathJax: in
    headless Chromium in a network namespace of its own (no request can leave
    the machine), every math element of the page becomes a rendered one."""
    import re
    out, _ = site
    page = (out / "theory.html").read_text()
    scripts = re.findall(r'<script[^>]*src="([^"]*mathjax[^"]*)"', page, flags=re.I)
    assert scripts and all(not s.startswith(("http:", "https:", "//")) for s in scripts), scripts
    assert all((out / s).is_file() for s in scripts), scripts
    chromium = _chromium()
    if chromium is None:
        pytest.skip("no Chromium (Debian's chromium) to render the page; .ci/run installs it")
    command = ["unshare", "-n", chromium, "--headless", "--no-sandbox", "--disable-gpu",
               "--no-first-run", "--disable-background-networking", "--disable-component-update",
               "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
               "--virtual-time-budget=30000", "--dump-dom", (out / "theory.html").as_uri()]
    run = subprocess.run(command, capture_output=True, text=True, timeout=300)
    if run.returncode != 0 and "unshare" in run.stderr:
        pytest.skip(f"no network namespace here (unshare -n): {run.stderr.strip()[:200]}")
    assert run.returncode == 0, run.stderr[-2000:]
    expected = len(re.findall(r'class="math[ "]', page))
    rendered = run.stdout.count("<mjx-container")
    assert expected > 100 and rendered >= expected, (rendered, expected)


def _importer_versions():
    """{importer: version} of the guide's table of importers tested."""
    text = (ROOT / "docs" / "guide" / "other_tools.md").read_text()
    table = text[text.index("| importer | version |"):]
    rows = [line.split("|")[1:3] for line in table.splitlines()[2:] if line.startswith("| ")]
    return {name.strip(): version.strip() for name, version in rows}


def _version_line(*command):
    """The first line a host's ``--version`` prints, or None where it is not here."""
    if command[0] is None or not pathlib.Path(command[0]).exists():
        return None
    run = subprocess.run([*command, "--version"], capture_output=True, text=True, timeout=60)
    return (run.stdout or run.stderr).splitlines()[0]


def test_the_importers_page_names_the_versions_tested():
    """The versions the guide's table gives are those this machine tests with:
    the Python packages' installed versions, each host's ``--version`` (a row
    whose importer is not here is not checked; fmpy always is)."""
    hosts = ROOT.parent / "shared" / "hosts"
    versions = _importer_versions()
    assert versions["fmpy"] == metadata.version("fmpy")
    for row, package in (("libcosim (libcosimpy)", "libcosimpy"), ("OSP's ecos (ecospy)", "ecospy")):
        try:
            assert versions[row] == metadata.version(package), row
        except metadata.PackageNotFoundError:
            pass
    lines = {"fmusim (Reference-FMUs)": (_version_line(str(hosts / "fmusim")), "fmusim {}"),
             "OMSimulator": (_version_line(str(hosts / "omsimulator" / "bin" / "OMSimulator")),
                             "OMSimulator {}"),
             "Wine": (_version_line(wine()), "wine-{}"),
             "qemu-aarch64 (qemu-user)": (_version_line(shutil.which("qemu-aarch64")),
                                          "qemu-aarch64 version {}")}
    for row, (line, pattern) in lines.items():
        number = versions[row].split(" (")[0]
        if line is not None:
            assert line.startswith(pattern.format(number)), (row, line, versions[row])
