"""SSP 1.0 archives: a whole co-simulated system in one file.

:func:`export_ssp` writes a scenario as ``SystemStructure.ssd`` (components
with their connectors, connections, parameter values as inline SSV
ParameterBindings, units, the default experiment) plus the FMUs under
``resources/``. The experiment's step, algorithm, order and recorded
variables, which SSP 1.0 has no element for, go into an annotation of type
``org.uvwaves.experiment`` inside the DefaultExperiment; the step also into
OpenModelica's ``org.openmodelica`` annotation of the system (a fixed-step
master), so OMSimulator takes it from the file. The SSD's name is an
identifier (the scenario file's name), the title its description: stricter
importers (OMSimulator) refuse a name that is not an identifier and any
annotation at the SSD's root.

:func:`load_ssp` reads such an archive back into a
:class:`~uvwaves_orchestrator.cosim.scenario.Scenario` (validating the SSD against the SSP
1.0 schema with fmpy), so ``uvwaves run SYSTEM.ssp`` runs it; libcosim, ecos
and OMSimulator run the same archive directly.
"""

import json
import pathlib
import re
import shutil
import zipfile
from xml.etree import ElementTree

from fmpy.ssp.ssd import read_ssd

from ..project import scratch_folder
from .binding import prepare
from .scenario import ScenarioError, parse_scenario

__all__ = ["export_ssp", "load_ssp", "ANNOTATION_TYPE"]

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
ANNOTATION_TYPE = "org.uvwaves.experiment"
#: OMSimulator's annotation of a system, and its schema's namespace.
OPENMODELICA_TYPE = "org.openmodelica"
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
_KINDS = {"input": "input", "output": "output", "parameter": "parameter"}
_BASE_UNIT_KEYS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset")

ElementTree.register_namespace("ssd", SSD)
ElementTree.register_namespace("ssc", SSC)
ElementTree.register_namespace("ssv", SSV)
ElementTree.register_namespace("oms", OMS)


def _q(namespace, tag):
    return f"{{{namespace}}}{tag}"


def _value_element(parent, kind, value, unit=None):
    attributes = {"value": str(value).lower() if kind == "Boolean" else repr(value)
                  if kind == "Real" else str(value)}
    if unit:
        attributes["unit"] = unit
    return ElementTree.SubElement(parent, _q(SSV, kind), attributes)


def system_name(scenario):
    """The SSD's name: the scenario file's name as an identifier."""
    name = re.sub(r"\W", "_", pathlib.Path(scenario.source).stem) or "system"
    return name if name[0].isalpha() or name[0] == "_" else f"_{name}"


#: The suffix of the system that holds a component integrated as Model
#: Exchange (OMSimulator's strongly coupled system), and its relative tolerance.
EXCHANGE_SYSTEM = "_me"
EXCHANGE_TOLERANCE = 1e-6


def export_ssp(scenario, path, fmu_directory=None, model_exchange=()):
    """Write ``scenario`` (bound to its FMUs) as an SSP 1.0 archive at ``path``.

    Each instance named in ``model_exchange`` goes into a system of its own,
    ``<instance>_me``, with OMSimulator's variable-step solver (CVODE,
    relative tolerance EXCHANGE_TOLERANCE, steps of at most the scenario's):
    OMSimulator then integrates that FMU through its Model Exchange
    interface, the others stepping as co-simulation. :func:`load_ssp` does
    not read such an archive back."""
    if scenario.events:
        raise ScenarioError(scenario.source, "events", "SSP 1.0 has no parameter changes while "
                            "a system runs: export the scenario without its [[events]]")
    paths, descriptions, connections, record = prepare(scenario, fmu_directory)
    exchangeable = [n for n in scenario.order if descriptions[n].modelExchange is not None]
    for name in model_exchange:
        if name not in exchangeable:
            raise ScenarioError(scenario.source, "model_exchange",
                                f"'{name}' is not an instance with a Model Exchange interface "
                                f"(those with one: {', '.join(exchangeable) or 'none'})")
    root = ElementTree.Element(_q(SSD, "SystemStructureDescription"),
                               {"version": "1.0", "name": system_name(scenario),
                                "description": scenario.title, "generationTool": "uvwaves"})
    system = ElementTree.SubElement(root, _q(SSD, "System"), {"name": "system"})
    elements = ElementTree.SubElement(system, _q(SSD, "Elements"))
    resources, units = {}, {}
    for name in scenario.order:
        description = descriptions[name]
        resource = f"resources/{pathlib.Path(paths[name]).name}"
        resources[resource] = paths[name]
        parent = elements if name not in model_exchange else \
            _exchange_system(elements, name, description, scenario.step)
        component = ElementTree.SubElement(parent, _q(SSD, "Component"), {
            "name": name, "type": "application/x-fmu-sharedlibrary", "source": resource})
        connectors = ElementTree.SubElement(component, _q(SSD, "Connectors"))
        for variable in description.modelVariables:
            if variable.causality not in _KINDS:
                continue
            connector = ElementTree.SubElement(connectors, _q(SSD, "Connector"), {
                "name": variable.name, "kind": _KINDS[variable.causality]})
            attributes = {}
            if variable.type == "Real" and variable.unit:
                attributes["unit"] = variable.unit
                units[variable.unit] = next(u for u in description.unitDefinitions
                                            if u.name == variable.unit)
            ElementTree.SubElement(connector, _q(SSC, variable.type), attributes)
        parameters = scenario.instances[name].parameters
        if parameters:
            variables = {v.name: v for v in description.modelVariables}
            bindings = ElementTree.SubElement(component, _q(SSD, "ParameterBindings"))
            binding = ElementTree.SubElement(bindings, _q(SSD, "ParameterBinding"))
            values = ElementTree.SubElement(binding, _q(SSD, "ParameterValues"))
            parameter_set = ElementTree.SubElement(values, _q(SSV, "ParameterSet"),
                                                   {"version": "1.0", "name": name})
            entries = ElementTree.SubElement(parameter_set, _q(SSV, "Parameters"))
            for key, value in parameters.items():
                variable = variables[key]
                entry = ElementTree.SubElement(entries, _q(SSV, "Parameter"), {"name": key})
                kind = variable.type
                value = float(value) if kind == "Real" else int(value) if kind == "Integer" \
                    else value
                _value_element(entry, kind, value, variable.unit if kind == "Real" else None)
    wires = ElementTree.SubElement(system, _q(SSD, "Connections"))
    def element(instance):   # an instance integrated as Model Exchange is its system's
        return instance + EXCHANGE_SYSTEM if instance in model_exchange else instance
    for connection in connections:
        ElementTree.SubElement(wires, _q(SSD, "Connection"), {
            "startElement": element(connection.source_instance),
            "startConnector": connection.source_variable,
            "endElement": element(connection.target_instance),
            "endConnector": connection.target_variable})
    if units:
        unit_list = ElementTree.SubElement(root, _q(SSD, "Units"))
        for name, definition in sorted(units.items()):
            unit = ElementTree.SubElement(unit_list, _q(SSC, "Unit"), {"name": name})
            base = definition.baseUnit
            attributes = {key: str(getattr(base, key)) for key in _BASE_UNIT_KEYS
                          if base is not None and getattr(base, key, None) not in (None, 0, 0.0)
                          and not (key == "factor" and getattr(base, key) == 1.0)}
            ElementTree.SubElement(unit, _q(SSC, "BaseUnit"), attributes)
    # OMSimulator's fixed-step master with the scenario's step (the system's last child)
    information = _annotation(system, OPENMODELICA_TYPE, _q(OMS, "Annotations"))
    ElementTree.SubElement(ElementTree.SubElement(information, _q(OMS, "SimulationInformation")),
                           _q(OMS, "FixedStepMaster"),
                           {"description": "oms-ma", "stepSize": repr(scenario.step),
                            "relativeTolerance": "0.0001"})
    default = ElementTree.SubElement(root, _q(SSD, "DefaultExperiment"),
                                     {"startTime": repr(scenario.start),
                                      "stopTime": repr(scenario.stop)})
    annotation = _annotation(default, ANNOTATION_TYPE)
    experiment = ElementTree.SubElement(annotation, "Experiment")
    experiment.text = json.dumps({"step": scenario.step, "algorithm": scenario.algorithm,
                                  "order": list(scenario.order), "record": record,
                                  "record_every": scenario.record_every})
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("SystemStructure.ssd",
                         ElementTree.tostring(root, encoding="utf-8", xml_declaration=True))
        for resource, source in resources.items():
            archive.write(source, resource)
    return path


def _exchange_system(elements, name, description, step):
    """The system ``<name>_me`` in ``elements`` for the component ``name``
    (added to the returned Elements by the caller, then completed here): a
    connector per input and output of the FMU, each wired to the component's
    of the same name, and OMSimulator's variable-step solver. The
    ``Connections`` and ``Annotations`` follow the Elements, as SSP 1.0 orders
    them."""
    inner = ElementTree.SubElement(elements, _q(SSD, "System"), {"name": name + EXCHANGE_SYSTEM})
    connectors = ElementTree.SubElement(inner, _q(SSD, "Connectors"))
    contents = ElementTree.SubElement(inner, _q(SSD, "Elements"))
    wires = ElementTree.SubElement(inner, _q(SSD, "Connections"))
    for variable in description.modelVariables:
        if variable.causality not in ("input", "output"):
            continue
        connector = ElementTree.SubElement(connectors, _q(SSD, "Connector"), {
            "name": variable.name, "kind": variable.causality})
        ElementTree.SubElement(connector, _q(SSC, variable.type),
                               {"unit": variable.unit} if variable.unit else {})
        # "" is the system itself: an output leaves the component for it, an input enters
        start, end = (name, "") if variable.causality == "output" else ("", name)
        ElementTree.SubElement(wires, _q(SSD, "Connection"), {
            "startElement": start, "startConnector": variable.name, "endElement": end,
            "endConnector": variable.name})
    information = _annotation(inner, OPENMODELICA_TYPE, _q(OMS, "Annotations"))
    ElementTree.SubElement(ElementTree.SubElement(information, _q(OMS, "SimulationInformation")),
                           _q(OMS, "VariableStepSolver"),
                           {"description": "cvode", "relativeTolerance": repr(EXCHANGE_TOLERANCE),
                            "minimumStepSize": "1e-12", "maximumStepSize": repr(step),
                            "initialStepSize": "1e-06"})
    return contents


def _annotation(parent, kind, child=None):
    """A new ``ssc:Annotation`` of type ``kind`` in ``parent``'s Annotations;
    returns it, or its new ``child`` element."""
    annotations = ElementTree.SubElement(parent, _q(SSD, "Annotations"))
    annotation = ElementTree.SubElement(annotations, _q(SSC, "Annotation"), {"type": kind})
    return annotation if child is None else ElementTree.SubElement(annotation, child)


def load_ssp(path, directory=None):
    """Read an SSP archive as a Scenario; its FMUs are extracted to ``directory``
    (by default a temporary folder, removed when the process exits). The SSD is validated on reading."""
    path = pathlib.Path(path)
    try:
        ssd = read_ssd(str(path))
    except FileNotFoundError:
        raise ScenarioError(path, "file", "not found") from None
    except Exception as error:
        raise ScenarioError(path, "SystemStructure.ssd", f"not a valid SSP 1.0 archive: "
                            f"{str(error).splitlines()[0]}") from None
    directory = pathlib.Path(directory or scratch_folder("ssp"))
    with zipfile.ZipFile(path) as archive:
        root = ElementTree.fromstring(archive.read("SystemStructure.ssd"))
        for name in archive.namelist():
            if name.startswith("resources/"):
                target = directory / name
                target.parent.mkdir(parents=True, exist_ok=True)
                with archive.open(name) as source, open(target, "wb") as sink:
                    shutil.copyfileobj(source, sink)
    experiment_node = root.find(f"{{{SSD}}}DefaultExperiment")
    settings = {}
    for annotation in root.iter(f"{{{SSC}}}Annotation"):
        if annotation.get("type") == ANNOTATION_TYPE:
            settings = json.loads(annotation.find("Experiment").text)
    if "step" not in settings:
        raise ScenarioError(path, "Annotations", f"no {ANNOTATION_TYPE} annotation with the "
                            "communication step; export the system with uvwaves export-ssp")
    instances = {}
    for component in ssd.system.elements:
        if not hasattr(component, "source"):
            raise ScenarioError(path, f"System '{component.name}'",
                                "a system within the system (how an FMU is integrated as Model "
                                "Exchange in OMSimulator) is not run here: export the scenario "
                                "without --model-exchange to run it with uvwaves")
        parameters = {}
        for binding in component.parameterBindings:
            for parameter_set in binding.parameterValues:
                for parameter in parameter_set.parameters:
                    convert = {"Real": float, "Integer": int,
                               "Boolean": lambda v: v.lower() == "true"}.get(parameter.type, str)
                    parameters[parameter.name] = convert(parameter.value)
        instances[component.name] = {"fmu": str(directory / component.source),
                                     "parameters": parameters}
    data = {
        "title": root.get("description") or root.get("name", path.stem),
        "experiment": {"start": float(experiment_node.get("startTime", 0.0))
                       if experiment_node is not None else 0.0,
                       "stop": float(experiment_node.get("stopTime")),
                       "step": settings["step"], "algorithm": settings.get("algorithm",
                                                                             "gauss-seidel"),
                       "order": settings.get("order", list(instances))},
        "instances": instances,
        "connections": [{"from": f"{c.startElement}.{c.startConnector}",
                         "to": f"{c.endElement}.{c.endConnector}"}
                        for c in ssd.system.connections],
        "record": {"variables": settings.get("record"), "every": settings.get("record_every", 1)},
    }
    if data["record"]["variables"] is None:
        del data["record"]["variables"]
    return parse_scenario(data, str(path), directory)
