"""Reference pages generated from where things are defined, not written twice.

Directives:

``.. uvwaves-fmu-variables:: MODEL_IDENTIFIER``
    the FMU's variables (name, causality, unit, start, allowed values,
    description) from ``uvwaves_fmi.interfaces``, which the FMUs' modelDescriptions
    are built from;
``.. uvwaves-continuous-states::``
    the plant's continuous states as a Model Exchange host sees them (order,
    variable, unit, nominal, derivative's variable), from ``uvwaves.dynamics.STATES``;
``.. uvwaves-file-keys:: scenario|sweep|vehicle``
    the keys of a file format, from the module that reads it.
"""

import math

from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList


def _cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def _start(variable):
    if variable.start is None:
        return "(calculated)"
    if isinstance(variable.start, float) and not math.isfinite(variable.start):
        return repr(variable.start)
    return f"{variable.start:g}" if isinstance(variable.start, float) else str(variable.start)


def _allowed(variable):
    texts = []
    for allowed in variable.allowed:
        text = allowed.text
        if allowed.when is not None:
            text += f" (when {allowed.when[0]} is {' or '.join(map(str, allowed.when[1]))})"
        texts.append(text)
    return "; ".join(texts)


def fmu_variables(model_identifier):
    """The variables of a project FMU by its model identifier."""
    from uvwaves_fmi.interfaces import (ACTUATORS_VARIABLES, CONTROLLER_VARIABLES,
                                        PLANT_VARIABLES, SENSORS_VARIABLES)
    if model_identifier == "UnderwaterVehicle":
        return PLANT_VARIABLES
    if model_identifier == "Sensors":
        return SENSORS_VARIABLES
    if model_identifier == "Actuators":
        return ACTUATORS_VARIABLES
    return CONTROLLER_VARIABLES[model_identifier]


def _table(header, rows, widths):
    lines = [".. list-table::", "   :header-rows: 1", f"   :widths: {' '.join(map(str, widths))}",
             ""]
    for row in (header, *rows):
        lines.append(f"   * - {_cell(row[0])}")
        lines += [f"     - {_cell(value)}" for value in row[1:]]
    return lines


class _Generated(Directive):
    required_arguments = 1

    def _parse(self, lines):
        node = nodes.container()
        self.state.nested_parse(StringList(lines, source="uvwaves_reference"), self.content_offset,
                                node)
        return node.children


def variables_table(variables):
    """The reStructuredText lines of a table of FMU ``variables``."""
    rows = [(f"``{v.name}``", v.causality, v.unit, _start(v), _allowed(v), v.description)
            for v in variables]
    return _table(("name", "causality", "unit", "start", "allowed", "description"), rows,
                  (15, 7, 7, 7, 26, 38))


class FmuVariables(_Generated):
    def run(self):
        return self._parse(variables_table(fmu_variables(self.arguments[0])))


class ContinuousStates(_Generated):
    required_arguments = 0

    def run(self):
        from uvwaves.dynamics import STATES
        rows = [(str(index), f"``{name}``", unit, f"{nominal:g}", f"``der({name})``")
                for index, (name, unit, nominal, _) in enumerate(STATES)]
        return self._parse(_table(("index", "state", "unit", "nominal", "derivative"), rows,
                                  (10, 30, 15, 15, 30)))


def _file_keys(kind):
    if kind == "scenario":
        from uvwaves_orchestrator.cosim import scenario
        return [("top level", scenario._TOP_KEYS), ("[experiment]", scenario._EXPERIMENT_KEYS),
                ("[instances.NAME]", scenario._INSTANCE_KEYS),
                ("[[connections]]", scenario._CONNECTION_KEYS), ("[record]", scenario._RECORD_KEYS)]
    if kind == "sweep":
        from uvwaves_orchestrator.studies import sweep
        return [("top level", sweep._TOP_KEYS)]
    if kind == "vehicle":
        from uvwaves import vehicle_file
        return [("top level" if table is None else f"[{table}]", keys)
                for table, keys in vehicle_file.SCHEMA.items()]
    raise ValueError(f"no file format {kind!r}")


class FileKeys(_Generated):
    def run(self):
        rows = [(table, ", ".join(f"``{key}``" for key in keys))
                for table, keys in _file_keys(self.arguments[0])]
        return self._parse(_table(("table", "keys"), rows, (25, 75)))


def setup(app):
    app.add_directive("uvwaves-fmu-variables", FmuVariables)
    app.add_directive("uvwaves-file-keys", FileKeys)
    app.add_directive("uvwaves-continuous-states", ContinuousStates)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
