"""A co-simulated system from a file, whatever its format: a scenario file
(TOML, :func:`uvwaves_orchestrator.cosim.scenario.load_scenario`) or an SSP archive
(:func:`uvwaves_orchestrator.cosim.ssp.load_ssp`). The readers of each format know nothing
of the other."""

import pathlib

from .scenario import load_scenario
from .ssp import export_ssp, load_ssp

__all__ = ["export_command", "load_system"]


def load_system(path):
    """The :class:`~uvwaves_orchestrator.cosim.scenario.Scenario` of a ``.toml`` or ``.ssp`` file."""
    path = pathlib.Path(path)
    return load_ssp(path) if path.suffix.lower() == ".ssp" else load_scenario(path)


def export_command(scenario, output, fmu_dir=None, model_exchange=()):
    """``uvwaves export-ssp``: the scenario as an SSP archive; prints its path and size."""
    path = export_ssp(load_system(scenario), output, fmu_dir, model_exchange or ())
    print(f"{path} ({path.stat().st_size / 1024:.0f} kB)")
    return 0
