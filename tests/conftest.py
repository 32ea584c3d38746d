"""Shared fixtures: the FMUs built once per test session, and a small fmpy wrapper."""

import fcntl   # the suite runs on Linux (its hosts, Wine and qemu are Linux's)
import json
import os
import pathlib
import subprocess
import sys

import pytest

from uvwaves_orchestrator.toolchain import build


@pytest.fixture(scope="session", autouse=True)
def kernels_compiling():
    """numba's kernels (``fastpath.ensure_compiled``) compiled into the cache by
    a process of their own from the session's first test on, while the first
    tests build the FMUs (whose kernel library numba emits in processes of
    their own): from an empty cache each takes about 2 minutes. A test that
    needs a kernel before it is ready waits for the cache's compile lock and
    loads what that process wrote. One per session (the first worker's); a
    process, not a thread, so that the worker's own Python runs meanwhile."""
    if os.environ.get("PYTEST_XDIST_WORKER", "gw0") != "gw0":
        yield None
        return
    compiling = subprocess.Popen([sys.executable, "-c", "from uvwaves import fastpath; "
                                  "fastpath.ensure_compiled()"])
    yield compiling
    compiling.wait()


@pytest.fixture(scope="session")
def build_fmu():
    """The FMU build (uvwaves_orchestrator.toolchain.build)."""
    return build


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory, build_fmu):
    """{(model identifier, FMI version): path} of FMUs built from the working
    tree, once for the session: under pytest-xdist the first worker builds
    them into the session's folder (its workers' common parent) and the others
    wait for it and read the list it wrote."""
    if os.environ.get("PYTEST_XDIST_WORKER") is None:
        return build_fmu.build_all(tmp_path_factory.mktemp("fmus"), fmi=3)
    shared = tmp_path_factory.getbasetemp().parent   # the session's, not the worker's
    listing = shared / "fmus.json"
    with open(shared / "fmus.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not listing.exists():
            built = build_fmu.build_all(shared / "fmus", fmi=3)
            listing.write_text(json.dumps([[name, version, str(path)]
                                           for (name, version), path in built.items()]))
    return {(name, version): pathlib.Path(path)
            for name, version, path in json.loads(listing.read_text())}


@pytest.fixture(scope="session")
def fmus(built_fmus):
    """{model identifier: path} of the FMI 2.0 FMUs."""
    return {name: path for (name, version), path in built_fmus.items() if version == 2}


@pytest.fixture(scope="session")
def fmus3(built_fmus):
    """{model identifier: path} of the FMI 3.0 FMUs."""
    return {name: path for (name, version), path in built_fmus.items() if version == 3}


@pytest.fixture(scope="module")
def native_host(tmp_path_factory):
    """orchestrator/toolchain/plant_host.c compiled: a C host of the FMUs with no Python of its own."""
    from uvwaves_orchestrator.toolchain import native
    host = native.compile_host(tmp_path_factory.mktemp("host"))
    if host is None:
        pytest.skip("no C compiler (cc or gcc) to build the C host")
    return host


@pytest.fixture(scope="module")
def unzipped(fmus, tmp_path_factory):
    """{model identifier: folder} of the FMI 2.0 FMUs, unzipped."""
    from fmpy import extract
    root = tmp_path_factory.mktemp("unzipped")
    return {name: pathlib.Path(extract(str(path), str(root / name))) for name, path in fmus.items()}
