"""A scenario bound to its FMUs: their files, model descriptions, the
connections and the recorded variables, checked against the FMUs.

:func:`prepare` is what every engine runs first (the fmpy master, libcosim,
the SSP export, the benchmark): it resolves (and if needed builds) each
instance's FMU and checks the scenario against their modelDescriptions.
"""

from fmpy import read_model_description

from ..toolchain.fmus import resolve_fmu
from .scenario import ScenarioError

__all__ = ["prepare"]


def prepare(scenario, fmu_directory=None):
    """Resolve the FMUs of a scenario and bind it to their model descriptions.

    Returns ``(paths, descriptions, connections, record)``; raises
    :class:`~uvwaves_orchestrator.cosim.scenario.ScenarioError` for a scenario that cannot run.
    """
    paths, descriptions = {}, {}
    for name, instance in scenario.instances.items():
        try:
            paths[name] = resolve_fmu(instance.fmu, scenario.base_directory, fmu_directory)
            descriptions[name] = read_model_description(paths[name])
        except FileNotFoundError as error:
            raise ScenarioError(scenario.source, f"instances.{name}.fmu", str(error)) from None
        except Exception as error:  # a broken archive or modelDescription
            raise ScenarioError(scenario.source, f"instances.{name}.fmu",
                                f"cannot read {instance.fmu!r}: {error}") from None
        if descriptions[name].coSimulation is None:
            raise ScenarioError(scenario.source, f"instances.{name}.fmu",
                                f"{instance.fmu!r} is not a co-simulation FMU")
    connections, record = scenario.bind(descriptions)
    return paths, descriptions, connections, record
