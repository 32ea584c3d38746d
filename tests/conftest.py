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
def fmus(tmp_path_factory, build_fmu):
    """{model identifier: path} of FMUs built from the working tree."""
    return build_fmu.build_all(tmp_path_factory.mktemp("fmus"))
