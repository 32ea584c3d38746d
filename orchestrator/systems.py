"""A co-simulated system from a file, whatever its format: a scenario file
(TOML, :func:`orchestrator.scenario.load_scenario`) or an SSP archive
(:func:`orchestrator.ssp.load_ssp`). The readers of each format know nothing
of the other."""

import pathlib

from .scenario import load_scenario
from .ssp import load_ssp

__all__ = ["load_system"]


def load_system(path):
    """The :class:`~orchestrator.scenario.Scenario` of a ``.toml`` or ``.ssp`` file."""
    path = pathlib.Path(path)
    return load_ssp(path) if path.suffix.lower() == ".ssp" else load_scenario(path)
