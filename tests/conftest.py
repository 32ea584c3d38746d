"""Shared fixtures: the FMUs built once per test session, and a small fmpy wrapper."""

import pytest

from orchestrator import build


@pytest.fixture(scope="session")
def build_fmu():
    """The FMU build (orchestrator.build)."""
    return build


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory, build_fmu):
    """{(model identifier, FMI version): path} of FMUs built from the working tree."""
    return build_fmu.build_all(tmp_path_factory.mktemp("fmus"), fmi=3)


@pytest.fixture(scope="session")
def fmus(built_fmus):
    """{model identifier: path} of the FMI 2.0 FMUs."""
    return {name: path for (name, version), path in built_fmus.items() if version == 2}


@pytest.fixture(scope="session")
def fmus3(built_fmus):
    """{model identifier: path} of the FMI 3.0 FMUs."""
    return {name: path for (name, version), path in built_fmus.items() if version == 3}
