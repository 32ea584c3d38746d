"""The kernel's C entry points, and their code emitted ahead of time.

Each entry of ``abi.ENTRIES`` (the plant's, the laws', the devices') is a function of
flat pointers and sizes that wraps them as arrays (``numba.carray``) and
calls the kernel: :func:`cfunc` compiles it as a numba ``cfunc`` (the
address the FMU's native library calls when numba is at hand);
:func:`kernel_ir` lowers them to LLVM IR once and :func:`level_objects`
emits it as relocatable objects for each CPU level of the precompiled
library the build links (``orchestrator/toolchain/native.py``).
"""

import re

from .. import jit
from ..actuators import ACTUATED, ACTUATOR_OUTPUTS
from ..sensors import MEASURED, SENSED
from . import OPTIONS, PlantArrays, abi, actuators, sensors
from .body import continuous_derivative, look
from .initialization import initialize, n_components
from .integrator import observe, step
from .laws import control
from .random import GENERATOR_WORDS
from .seaway import WAVE_ROWS, WEIGHT_ROWS

__all__ = ["ENTRY_NAMES", "cfunc", "kernel_ir", "level_objects"]

#: numba, once loaded (jit.load); the entries call numba.carray
numba = None
# the arrays' sizes, as numbers numba takes as constants
_MODEL_SIZE, _FLOW_SIZE, _SCRATCH_SIZE = abi.MODEL.size, abi.FLOW.size, abi.STEP_SCRATCH.size
_PLANT_SIZE, _REPORT_SIZE = abi.PLANT.size, abi.INITIALIZED.size
_STEP_REFERENCES, _IMMERSION = abi.STEP_REFERENCES, abi.IMMERSION
_WORK_FIXED = abi.initialize_work(0)
_SENSORS_SIZE, _SENSOR_REFERENCES = abi.SENSORS.size, len(SENSED) + len(MEASURED)
_ACTUATORS_SIZE = abi.ACTUATORS.size
_ACTUATOR_REFERENCES = len(ACTUATED) + len(ACTUATOR_OUTPUTS)


def _control_entry(law, gains, n_gains, values, n_values, references, n_inputs):
    return control(law, numba.carray(gains, n_gains), numba.carray(values, n_values),
                   numba.carray(references, n_inputs + 3), n_inputs)


@jit.jitable
def _plant_arrays(model, waves, n_waves, coefficients, flow, phases, work):
    """The plant's arrays over the entry's pointers."""
    return PlantArrays(numba.carray(model, _MODEL_SIZE),
                       numba.carray(waves, (WAVE_ROWS, n_waves)),
                       numba.carray(coefficients, (WEIGHT_ROWS, n_waves)),
                       numba.carray(flow, _FLOW_SIZE), numba.carray(phases, (4, n_waves)),
                       numba.carray(work, (4, n_waves)))


def _step_entry(t, t_end, step_size, substeps, state, values, n_values, references, scratch,
                model, waves, n_waves, coefficients, flow, phases, next_phases, work):
    return step(t, t_end, step_size, substeps, numba.carray(state, 13),
                numba.carray(values, n_values), numba.carray(references, _STEP_REFERENCES),
                numba.carray(scratch, _SCRATCH_SIZE),
                _plant_arrays(model, waves, n_waves, coefficients, flow, phases, work),
                numba.carray(next_phases, (4, n_waves)))


def _outputs_entry(t, state, out, model, waves, n_waves, coefficients, flow, phases):
    # the outputs need no phase scratch: ``phases`` stands in for it
    look(t, numba.carray(state, 13), numba.carray(out, _IMMERSION + 1),
         _plant_arrays(model, waves, n_waves, coefficients, flow, phases, phases), True)
    return 0


def _derivative_entry(t, state, values, n_values, references, unit, out, model, waves, n_waves,
                      coefficients, flow, phases, work):
    return continuous_derivative(t, numba.carray(state, 13), numba.carray(values, n_values),
                                 numba.carray(references, _STEP_REFERENCES),
                                 numba.carray(unit, 13), numba.carray(out, 13),
                                 _plant_arrays(model, waves, n_waves, coefficients, flow,
                                               phases, work))


def _observe_entry(t, state, values, n_values, references, scratch, model, waves, n_waves,
                   coefficients, flow, phases, work):
    return observe(t, numba.carray(state, 13), numba.carray(values, n_values),
                   numba.carray(references, _STEP_REFERENCES),
                   numba.carray(scratch, _SCRATCH_SIZE),
                   _plant_arrays(model, waves, n_waves, coefficients, flow, phases, work))


def _initialize_entry(t, parameters, table, n_table, state, values, n_values, references, model,
                      waves, capacity, coefficients, flow, phases, work, generator, report):
    parameters = numba.carray(parameters, _PLANT_SIZE)
    n = min(n_components(parameters), capacity)
    # the outputs need no phase scratch: ``phases`` stands in for it
    return initialize(t, parameters, numba.carray(table, n_table), numba.carray(state, 13),
                      numba.carray(values, n_values),
                      numba.carray(references, _STEP_REFERENCES),
                      _plant_arrays(model, waves, n, coefficients, flow, phases, phases),
                      numba.carray(work, _WORK_FIXED + capacity),
                      numba.carray(generator, GENERATOR_WORDS), numba.carray(report, _REPORT_SIZE))


def _components_entry(parameters):
    return n_components(numba.carray(parameters, _PLANT_SIZE))


@jit.jitable
def _sensor_arrays(settings, n_settings, state, generator, values, n_values, references):
    return (numba.carray(settings, n_settings), numba.carray(state, _SENSORS_SIZE),
            numba.carray(generator, GENERATOR_WORDS), numba.carray(values, n_values),
            numba.carray(references, _SENSOR_REFERENCES))


def _sensors_start_entry(t, settings, n_settings, state, generator, values, n_values, references):
    return sensors.start(t, *_sensor_arrays(settings, n_settings, state, generator, values,
                                            n_values, references))


def _sensors_update_entry(settings, n_settings, state, generator, values, n_values, references):
    return sensors.update(*_sensor_arrays(settings, n_settings, state, generator, values,
                                          n_values, references))


def _sensors_step_entry(t, step_size, settings, n_settings, state, generator, values, n_values,
                        references):
    return sensors.step(t, step_size, *_sensor_arrays(settings, n_settings, state, generator,
                                                       values, n_values, references))


@jit.jitable
def _actuator_arrays(settings, n_settings, state, generator, values, n_values, references):
    return (numba.carray(settings, n_settings), numba.carray(state, _ACTUATORS_SIZE),
            numba.carray(generator, GENERATOR_WORDS), numba.carray(values, n_values),
            numba.carray(references, _ACTUATOR_REFERENCES))


def _actuators_start_entry(t, settings, n_settings, state, generator, values, n_values,
                           references):
    return actuators.start(t, *_actuator_arrays(settings, n_settings, state, generator, values,
                                                n_values, references))


def _actuators_update_entry(settings, n_settings, state, generator, values, n_values,
                            references):
    return actuators.update(*_actuator_arrays(settings, n_settings, state, generator, values,
                                              n_values, references))


def _actuators_step_entry(t, step_size, settings, n_settings, state, generator, values,
                          n_values, references):
    return actuators.step(t, step_size, *_actuator_arrays(settings, n_settings, state,
                                                           generator, values, n_values,
                                                           references))


#: abi.ENTRIES name -> the function numba compiles for it
_ENTRY_FUNCTIONS = {"control": _control_entry, "step": _step_entry, "outputs": _outputs_entry,
                    "derivative": _derivative_entry, "observe": _observe_entry,
                    "initialize": _initialize_entry, "components": _components_entry,
                    "sensors_start": _sensors_start_entry, "sensors_update": _sensors_update_entry,
                    "sensors_step": _sensors_step_entry,
                    "actuators_start": _actuators_start_entry,
                    "actuators_update": _actuators_update_entry,
                    "actuators_step": _actuators_step_entry}
#: The entries' names, in the order of the table above
ENTRY_NAMES = tuple(_ENTRY_FUNCTIONS)
_C_OPTIONS = {"nopython": True, "error_model": "numpy"}
_cfuncs = {}


def _load():
    global numba
    numba = jit.load()
    return numba


def _entry(name):
    """(entry function, its numba C signature)."""
    _load()
    return _ENTRY_FUNCTIONS[name], abi.numba_signature(name, numba.types)


def cfunc(name):
    """The C entry ``name`` (of ``abi.ENTRIES``) as a numba cfunc, made on
    first use so that importing the package stays cheap; None without numba
    or where it cannot be compiled (the callers keep the Python path)."""
    if not jit.AVAILABLE:
        return None
    if name not in _cfuncs:
        entry, signature = _entry(name)
        try:
            _cfuncs[name] = numba.cfunc(signature, cache=True, **_C_OPTIONS)(entry)
        except RuntimeError:   # no cache folder numba can use
            _cfuncs[name] = numba.cfunc(signature, **_C_OPTIONS)(entry)
        except Exception:      # cannot be compiled here: callers keep the Python path
            _cfuncs[name] = None
    return _cfuncs[name]


def kernel_ir(names):
    """The C entries ``names`` (of ``abi.ENTRIES``) as numba lowers them,
    before any optimization, in one LLVM module (its text): the entry
    ``uvwaves_<name>_kernel`` (:func:`level_objects` adds a level's suffix),
    every other symbol local, no attribute naming a CPU. numba must be
    loaded with ``NUMBA_OPT=0`` (its optimized IR holds this machine's
    intrinsics) and compile them in this process (its cache keeps no IR):
    call it in a fresh process with an empty kernel cache. It reads numba's
    code generator's internals (a library's final module), which is why
    numba is pinned to the versions tested (pyproject.toml).

    numba's front end (typing and lowering) is most of a compile, and the
    IR is the same for every CPU: one front end serves every level and
    architecture, and entries compiled in separate processes (their
    internal symbols local to each) link into one library."""
    _load()
    from numba.core import config
    if config.OPT != 0:
        raise RuntimeError("numba optimizes its IR for this machine's CPU: set NUMBA_OPT=0 "
                           "before importing it")
    return _CPU_ATTRIBUTES.sub("", str(_entry_module(names)))


#: The function attributes that tie numba's IR to the CPU it was made for.
_CPU_ATTRIBUTES = re.compile(r'"target-(?:cpu|features)"="[^"]*"')


def level_objects(ir, level, triples):
    """The entries of ``ir`` (:func:`kernel_ir`) as relocatable object code
    for the CPU level ``level`` ({triple: bytes} for each of ``triples``, the
    first of which sets the architecture; x86-64 Linux and Windows share
    one): ``uvwaves_<name>_kernel_<suffix>`` (``abi.level_suffix``), optimized
    by LLVM's O3 pipeline for that level (an x86-64 level of
    ``abi.CPU_LEVELS``, features from the level's CPU name alone; another
    architecture's baseline, ``abi.PORTABLE_LEVEL``) and position-independent.

    On x86-64 the code computes what numba's JIT kernel compiled for the same
    level does, bit for bit (tested): neither allows fast-math or contracted
    multiply-adds, so no optimization may change a result, and both call
    the same libm functions."""
    import llvmlite.binding as llvm
    llvm.initialize_all_targets()      # the other architectures' backends
    llvm.initialize_all_asmprinters()
    suffix = abi.level_suffix(level)
    machines = [llvm.Target.from_triple(triple).create_target_machine(
        cpu=level, features="", opt=3, reloc="pic", codemodel="default") for triple in triples]
    module = llvm.parse_assembly(ir)
    for function in module.functions:
        if function.name.startswith("uvwaves_") and function.name.endswith("_kernel"):
            function.name = f"{function.name}_{suffix}"
    module.triple = triples[0]
    module.data_layout = str(machines[0].target_data)
    builder = llvm.create_pass_builder(machines[0], llvm.create_pipeline_tuning_options(
        speed_level=3))
    builder.getModulePassManager().run(module, builder)
    objects = {}
    for triple, machine in zip(triples, machines):
        module.triple = triple
        objects[triple] = machine.emit_object(module)
    return objects


def _entry_module(names):
    """The C entries ``names`` compiled by numba, linked into one LLVM module:
    the entry ``uvwaves_<name>_kernel``, every other symbol local."""
    import llvmlite.binding as llvm
    merged = None
    for name in names:
        entry, signature = _entry(name)
        dispatcher = numba.njit(signature, no_cpython_wrapper=True, no_cfunc_wrapper=True,
                                **OPTIONS)(entry)
        compiled = dispatcher.overloads[signature.args]
        library = compiled.library
        library._ensure_finalized()
        module = llvm.parse_bitcode(library._final_module.as_bitcode())
        for symbol in module.functions:
            if symbol.is_declaration:
                continue
            if symbol.name == compiled.fndesc.mangled_name:
                symbol.name = f"uvwaves_{name}_kernel"
            else:
                symbol.linkage = "internal"
        for variable in module.global_variables:
            if not variable.is_declaration:
                variable.linkage = "internal"
        if merged is None:
            merged = module
        else:
            merged.link_in(module)
    return merged
