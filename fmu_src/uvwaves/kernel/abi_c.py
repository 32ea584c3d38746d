"""The kernel's contract written in C, from :mod:`uvwaves.kernel.abi`.

:func:`c_header` is ``kernel_abi.h``, which the build
(``orchestrator/toolchain/native.py``) places beside the native library's
sources: the layouts' offsets, the entries' prototypes and function-pointer
types, the descriptors' structs, the numbers (:func:`c_numbers`) and
message templates C shares with Python. :func:`c_kernels_source` is the C
over numba's objects that picks a CPU level. ``tests/test_kernel_abi.py``
compiles the header and checks that C sees every size, offset and number
Python does.
"""

from ..actuators import ACTUATED, ACTUATOR_OUTPUTS
from ..sensors import MEASURED, SENSED
from ..validation import FAILURE, NOT_FINITE
from ..waves import MAX_WAVES, POSITION_RANGE
from . import abi
from .levels import MISSING_LEVEL, UNKNOWN_LEVEL


def _field_declaration(field, kind):
    if kind in abi.ENTRIES:
        return f"{kind.capitalize()}Entry {field}"
    if ":" in kind:
        element, count = kind.split(":")
        return f"{'char' if element == 'text' else 'double'} {field}[{count}]"
    return f"{abi.Entry.C_TYPES[kind]}{'' if kind.endswith('s') else ' '}{field}"



def c_header():
    """``kernel_abi.h``: the layouts' offsets, the entries' prototypes and
    function-pointer types, and the descriptors' structs."""
    lines = ["/* Written by uvwaves/kernel/abi_c.py from uvwaves/kernel/abi.py: do not edit. */",
             "#ifndef UVWAVES_KERNEL_ABI_H", "#define UVWAVES_KERNEL_ABI_H", "",
             "#include <stdint.h>", ""]
    for layout in abi.LAYOUTS:
        lines += layout.c_defines() + [""]
    for entry in abi.ENTRIES.values():
        lines += [f"/* {entry.description} */",
                  f"typedef int64_t (*{entry.name.capitalize()}Entry)({entry.c_parameters()});",
                  f"int64_t uvwaves_{entry.name}({entry.c_parameters()});", ""]
    lines += ["/* the CPU level the entries run (see c_kernels_source) */",
              "int uvwaves_select(const char *requested, char *message, int64_t size);",
              "const char *uvwaves_level(void);", ""]
    lines += _c_constants()
    for type_name, fields in abi.DESCRIPTORS.values():
        lines.append("typedef struct {")
        for field, kind, text in fields:
            lines.append(f"    {_field_declaration(field, kind)};  /* {text} */")
        lines += [f"}} {type_name};", ""]
    return "\n".join(lines + ["#endif", ""])


def _c_text(text):
    """A C string literal of ``text`` (ASCII)."""
    return '"' + text.encode("ascii").decode().replace("\\", "\\\\").replace('"', '\\"') + '"'


def c_numbers():
    """The numbers the native library shares with Python ({name: value};
    ``UVWAVES_<name>`` in the header)."""
    return {"WAVE_ROWS": abi.WAVE_ROWS, "WEIGHT_ROWS": abi.WEIGHT_ROWS, "MAX_WAVES": MAX_WAVES,
               "GENERATOR_WORDS": abi.GENERATOR_WORDS, "MAX_SUBSTEPS": abi.MAX_SUBSTEPS,
               "INITIALIZE_WORK_FIXED": abi.initialize_work(0), "MODEL_PLANT": abi.MODEL_PLANT,
               "N_OUTPUTS": abi.N_OUTPUTS, "IMMERSION": abi.IMMERSION, "STEP_INPUTS": abi.STEP_INPUTS,
               "STATE_SIZE": abi.STATE_SIZE,
               "STEP_REFERENCES": abi.STEP_REFERENCES,
               # the most value references a compiled model reads and writes (a law's
               # are fewer than the plant's)
               "MAX_REFERENCES": max(abi.STEP_REFERENCES, len(SENSED) + len(MEASURED),
                                     len(ACTUATED) + len(ACTUATOR_OUTPUTS)),
               "MODEL_LAW": abi.MODEL_LAW, "MODEL_SENSORS": abi.MODEL_SENSORS,
               "MODEL_ACTUATORS": abi.MODEL_ACTUATORS, "MODEL_EMPTY": abi.MODEL_EMPTY,
               "SENSED": len(SENSED), "MEASURED": len(MEASURED),
               "ACTUATED": len(ACTUATED), "ACTUATOR_OUTPUTS": len(ACTUATOR_OUTPUTS), "INIT_OK": abi.INIT_OK,
               **{f"ALLOWED_{kind.upper()}": code for kind, code in abi.ALLOWED_KINDS.items()},
               **{name: value for name, value in vars(abi).items()
                  if name.startswith("STEP_") and isinstance(value, int)}}


def _c_constants():
    """The numbers and messages the native library shares with Python."""
    numbers = c_numbers()
    lines = ["/* numbers and messages shared with Python (kernel/abi.py) */",
             "#define UVWAVES_UNUSED __attribute__((unused))"]
    lines += [f"#define UVWAVES_{name} {value}" for name, value in numbers.items()]
    lines += [f"#define UVWAVES_TYPE_{kind.upper()} '{code}'" for kind, code in abi.VARIABLE_TYPES.items()]
    lines += [f"#define UVWAVES_CAUSALITY_{causality.upper()} '{code}'"
              for causality, code in abi.CAUSALITIES.items()]
    lines += [f"#define UVWAVES_MODEL_MAGIC {abi.MODEL_MAGIC}ULL",
              f"#define UVWAVES_KERNELS_LIBRARY {_c_text(abi.KERNELS_LIBRARY)}",
              f"#define UVWAVES_MODEL_FILE {_c_text(abi.MODEL_FILE)}",
              *(f"#define UVWAVES_KERNELS_SUFFIX_{name.upper().replace('-', '_')} {_c_text(suffix)}"
                for name, suffix in abi.KERNELS_SUFFIXES.items()),
              f"#define UVWAVES_CPU_VARIABLE {_c_text(abi.CPU_VARIABLE)}",
              f"#define UVWAVES_PRECOMPILED_VARIABLE {_c_text(abi.PRECOMPILED_VARIABLE)}",
              f"#define UVWAVES_PYTHON_SLAVE_VARIABLE {_c_text(abi.PYTHON_SLAVE_VARIABLE)}",
              f"#define UVWAVES_POSITION_RANGE {POSITION_RANGE!r}",
              "#define UVWAVES_INITIALIZE_WORK(n) (UVWAVES_INITIALIZE_WORK_FIXED + (n))",
              "/* message templates: {name!r}, {name:spec}, {name} (see abi.INIT_MESSAGES) */",
              f"#define UVWAVES_NOT_FINITE {_c_text(NOT_FINITE)}",
              f"#define UVWAVES_FAILURE {_c_text(FAILURE)}",
              f"#define UVWAVES_STEP_SIZE_MESSAGE {_c_text(abi.STEP_SIZE_MESSAGE)}",
              f"#define UVWAVES_SUBSTEPS_MESSAGE {_c_text(abi.SUBSTEPS_MESSAGE)}",
              f"#define UVWAVES_KERNEL_CHOICE {_c_text(abi.KERNEL_CHOICE)}",
              f"#define UVWAVES_KERNEL_FORCED {_c_text(abi.KERNEL_FORCED)}",
              f"#define UVWAVES_KERNEL_BEST {_c_text(abi.KERNEL_BEST)}"]
    for name, messages in (("INIT_MESSAGES", abi.INIT_MESSAGES), ("STEP_MESSAGES", abi.STEP_MESSAGES),
                           ("CONTINUOUS_MESSAGES", abi.CONTINUOUS_MESSAGES)):
        size = max(messages) + 1
        lines.append(f"static const char *const UVWAVES_{name}[{size}] UVWAVES_UNUSED = {{")
        lines += [f"    {_c_text(messages.get(code, ''))}," for code in range(size)]
        lines.append("};")
    lines.append(f"static const char *const UVWAVES_STEP_NAMES[{len(abi.STEP_VARIABLES)}] "
                 "UVWAVES_UNUSED = {")
    lines += [f"    {_c_text(name)}," for name in abi.STEP_VARIABLES]
    lines.append("};")
    for name, texts in (("STATE_NAMES", abi.STATE_VARIABLES),
                        ("DERIVATIVE_NAMES", abi.DERIVATIVE_VARIABLES)):
        lines.append(f"static const char *const UVWAVES_{name}[{abi.STATE_SIZE}] UVWAVES_UNUSED = {{")
        lines += [f"    {_c_text(text)}," for text in texts]
        lines.append("};")
    lines.append(f"static const double UVWAVES_STATE_NOMINALS[{abi.STATE_SIZE}] UVWAVES_UNUSED = {{"
                 + ", ".join(repr(nominal) for nominal in abi.STATE_NOMINALS) + "};")
    lines.append(f"static const char *const UVWAVES_FIN_INPUT_NAMES[{len(abi.FIN_INPUT_VARIABLES)}][2] "
                 "UVWAVES_UNUSED = {")
    lines += [f"    {{{_c_text(pitch)}, {_c_text(yaw)}}}," for pitch, yaw in abi.FIN_INPUT_VARIABLES]
    lines.append("};")
    lines.append(f"static const char *const UVWAVES_PLANT_NAMES[{len(abi.PLANT.fields)}] "
                 "UVWAVES_UNUSED = {")
    lines += [f"    {_c_text(name)}," for name, _, _ in abi.PLANT.fields]
    lines += ["};", "/* 1: a PLANT field a vehicle file's plant has no variable for (HULL_PARAMETERS) */",
              f"static const char UVWAVES_PLANT_HULL[{len(abi.PLANT.fields)}] UVWAVES_UNUSED = {{"
              + ", ".join("1" if name in abi.HULL_PARAMETERS else "0" for name, _, _ in abi.PLANT.fields)
              + "};", f"#define UVWAVES_INITIALIZED_SIZE {abi.INITIALIZED.size}"]
    lines += [f"#define UVWAVES_INITIALIZED_{name.upper()} {getattr(abi.INITIALIZED, name)}"
              for name, _, _ in abi.INITIALIZED.fields]
    lines.append(f"static const char *const UVWAVES_INITIALIZED_NAMES[{len(abi.INITIALIZED.fields)}] "
                 "UVWAVES_UNUSED = {")
    lines += [f"    {_c_text(name)}," for name, _, _ in abi.INITIALIZED.fields]
    return lines + ["};", ""]


def c_kernels_source(levels=None):
    """The C entry points over the objects numba emits for each CPU level
    (entries.level_objects), whose functions ``uvwaves_<name>_kernel_<suffix>``
    use numba's calling convention: a status (0 when the function returned),
    a pointer for the result and one for exception details, then the
    arguments. The kernels cannot raise (they allocate nothing and run with
    numba's IEEE error model); were one to, the entry returns -1, which every
    caller takes as a refused step or update.

    ``uvwaves_<name>`` calls the level :func:`uvwaves_select` chose (the
    best this CPU runs, by CPUID, when the library loads); it returns -1 while
    none is chosen. ``uvwaves_select(requested, message, size)`` chooses as
    :func:`choose_level` does: 0 with a level (``uvwaves_level`` names it), 1
    when none runs here, -1 with the message for a refused ``requested``.

    ``levels`` (default the x86-64 ones) chosen by CPUID; given, for another
    architecture, they are taken to run on every CPU of it (its baseline).
    """
    portable = levels is not None
    levels = list(abi.CPU_LEVELS) if levels is None else list(levels)
    lines = ["/* Written by uvwaves/kernel/abi_c.py from uvwaves/kernel/abi.py: do not edit. */",
             '#include "kernel_abi.h"', "#include <stdio.h>", "#include <string.h>", ""]
    for level in levels:
        suffix = abi.level_suffix(level)
        for entry in abi.ENTRIES.values():
            names = ", ".join(name for name, _ in entry.arguments)
            lines += [f"int32_t uvwaves_{entry.name}_kernel_{suffix}(int64_t *result, "
                      f"void **exception, {entry.c_parameters()});", "",
                      f"static int64_t {entry.name}_{suffix}({entry.c_parameters()})", "{",
                      "    int64_t result = 0;", "    void *exception = 0;",
                      f"    int32_t status = uvwaves_{entry.name}_kernel_{suffix}(&result, "
                      f"&exception, {names});", "    return status == 0 ? result : -1;", "}", ""]
    lines += ["typedef struct {", "    const char *name;"]
    lines += [f"    {entry.name.capitalize()}Entry {entry.name};" for entry in abi.ENTRIES.values()]
    lines += ["} Level;", "", f"static const Level LEVELS[{len(levels)}] = {{"]
    lines += [f'    {{"{level}", ' + ", ".join(f"{entry.name}_{abi.level_suffix(level)}"
                                               for entry in abi.ENTRIES.values()) + "},"
              for level in levels]
    lines += ["};", "static const Level *selected = 0;", "",
              "/* Whether this CPU (and its operating system) runs a level: CPUID. */",
              "static int level_runs(int level)", "{"]
    if portable:
        lines += ["    (void)level;", "    return 1;   /* the architecture's baseline */", "}", ""]
    else:
        lines += ["    __builtin_cpu_init();", "    switch (level) {"]
        lines += [f'    case {i}: return __builtin_cpu_supports("{level}");'
                  for i, level in enumerate(levels)]
        lines += ["    default: return 0;", "    }", "}", ""]
    lines += [
              "int uvwaves_select(const char *requested, char *message, int64_t size)", "{",
              "    int best = -1;",
              f"    for (int i = 0; i < {len(levels)}; ++i)",
              "        if (level_runs(i)) best = i;",
              "    if (requested == 0 || requested[0] == 0) {",
              "        selected = best < 0 ? 0 : &LEVELS[best];", "        return best < 0 ? 1 : 0;",
              "    }",
              f"    for (int i = 0; i < {len(levels)}; ++i) {{",
              "        if (strcmp(requested, LEVELS[i].name) != 0) continue;",
              "        if (!level_runs(i)) {",
              f"            snprintf(message, (size_t)size, {_c_format(MISSING_LEVEL)}, requested,",
              '                     best < 0 ? "none" : LEVELS[best].name);',
              "            return -1;", "        }", "        selected = &LEVELS[i];",
              "        return 0;", "    }",
              f"    snprintf(message, (size_t)size, {_c_format(UNKNOWN_LEVEL)}, requested);",
              "    return -1;", "}", "",
              'const char *uvwaves_level(void) { return selected ? selected->name : ""; }', "",
              "/* The best level this CPU runs, chosen when the library loads. */",
              "__attribute__((constructor)) static void choose_best(void)", "{",
              "    char unused[1];", "    uvwaves_select(0, unused, 0);", "}", ""]
    for entry in abi.ENTRIES.values():
        names = ", ".join(name for name, _ in entry.arguments)
        lines += [f"int64_t uvwaves_{entry.name}({entry.c_parameters()})", "{",
                  f"    return selected ? selected->{entry.name}({names}) : -1;", "}", ""]
    lines += ["/* numba's inline reference counting names this for an array whose count",
              " * drops to zero; the kernels' arrays all wrap the caller's memory (no",
              " * count), so it is never called, but the library must link without",
              " * numba's runtime. */",
              "#ifndef _WIN32", '__attribute__((visibility("hidden")))', "#endif",
              "void NRT_MemInfo_call_dtor(void *meminfo)",
              "{", "    (void)meminfo;", "}", ""]
    return "\n".join(lines)


def _c_format(template):
    """A message template of choose_level as a C string literal for snprintf."""
    return _c_text(template.replace("%", "%%").replace("{value}", "%s").replace("{best}", "%s"))
