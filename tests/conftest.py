"""Shared fixtures: the FMUs built once per test session, and a small fmpy wrapper."""

import importlib.util
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _load_builder():
    spec = importlib.util.spec_from_file_location("build_fmu", ROOT / "build_fmu.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def build_fmu():
    """The project's build_fmu.py as a module."""
    return _load_builder()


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
