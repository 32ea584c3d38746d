"""Running a scenario on Open Simulation Platform's libcosim (through libcosimpy).

libcosim's fixed-step algorithm steps every simulator over ``[t_k, t_k+1]``
with the values exchanged at ``t_k``: the master's ``jacobi`` algorithm. A
scenario that asks for Gauss-Seidel runs as Jacobi here, and the run record
says so. Times go to libcosim in integer nanoseconds.
"""

import ctypes
import time as clock
import types

from .master import CosimulationResult
from .scenario import ScenarioError

__all__ = ["cosimulate_libcosim", "available"]

_NANO = 1_000_000_000


def available():
    """Whether libcosimpy can be imported."""
    try:
        import libcosimpy  # noqa: F401
    except ImportError:
        return False
    return True


def _libcosim():
    try:
        from libcosimpy import CosimEnums, CosimExecution, CosimLogging, CosimObserver, CosimSlave
        from libcosimpy._internal import get_last_error_message, libcosimc, wrap_function
    except ImportError:
        raise RuntimeError("the libcosim engine needs libcosimpy: pip install libcosimpy "
                           "(or pip install -e '.[libcosim]')") from None
    CosimLogging.log_output_level(CosimLogging.CosimLogLevel.ERROR)
    return types.SimpleNamespace(
        Execution=CosimExecution.CosimExecution, LocalSlave=CosimSlave.CosimLocalSlave,
        Observer=CosimObserver.CosimObserver, REAL=CosimEnums.CosimVariableType.REAL,
        last_error=get_last_error_message, libcosimc=libcosimc, wrap_function=wrap_function)


def _execution(lib, start, step):
    """An execution starting at ``start`` (libcosimpy's constructor fixes 0)."""
    if start == 0.0:
        return lib.Execution.from_step_size(round(step * _NANO))
    create = lib.wrap_function(lib=lib.libcosimc(), funcname="cosim_execution_create",
                               argtypes=[ctypes.c_int64, ctypes.c_int64],
                               restype=ctypes.POINTER(lib.Execution))
    pointer = create(round(start * _NANO), round(step * _NANO))
    return lib.Execution(lib.Execution._CosimExecution__create_key, pointer)


def cosimulate_libcosim(scenario, fmu_paths, descriptions, connections, record, recorder=None,
                        progress=None):
    """Run a bound scenario on libcosim; same arguments and result as
    :func:`uvwaves_orchestrator.cosim.master.cosimulate` (plus the model descriptions)."""
    if scenario.uneven or scenario.checkpoint_every is not None or scenario.events:
        key = ("experiment.stop" if scenario.uneven else "events" if scenario.events
               else "experiment.checkpoint_every")
        raise ScenarioError(scenario.source, key, "the libcosim engine takes whole fixed steps, "
                            "keeps no checkpoints and changes no parameters while it runs: run "
                            "this scenario with the fmpy engine")
    lib = _libcosim()
    last_error = lib.last_error
    started = clock.perf_counter()
    guids = {name: descriptions[name].guid for name in scenario.instances}
    execution = _execution(lib, scenario.start, scenario.step)
    variables = {name: {v.name: v for v in descriptions[name].modelVariables}
                 for name in scenario.instances}
    index = {}
    for name in scenario.order:
        index[name] = execution.add_local_slave(lib.LocalSlave(fmu_path=str(fmu_paths[name]),
                                                               instance_name=name))
        if index[name] < 0:
            return CosimulationResult("error", f"{name}: libcosim could not load "
                                      f"{fmu_paths[name]}: {last_error()}", scenario.start, 0,
                                      clock.perf_counter() - started, guids)
    initial = {"Real": execution.real_initial_value, "Integer": execution.integer_initial_value,
               "Boolean": execution.boolean_initial_value,
               "String": execution.string_initial_value}
    for name, instance in scenario.instances.items():
        for key, value in instance.parameters.items():
            variable = variables[name][key]
            converted = {"Real": float, "Integer": int, "Boolean": bool, "String": str}[
                variable.type](value)
            initial[variable.type](index[name], variable.valueReference, converted)
    connect = {"Real": execution.connect_real_variables,
               "Integer": execution.connect_integer_variables,
               "Boolean": execution.connect_boolean_variables,
               "String": execution.connect_string_variables}
    for c in connections:
        source = variables[c.source_instance][c.source_variable]
        target = variables[c.target_instance][c.target_variable]
        if connect[source.type](index[c.source_instance], source.valueReference,
                                index[c.target_instance], target.valueReference) != 0:
            return CosimulationResult("error", f"libcosim refused the connection {c.source} -> "
                                      f"{c.target}: {last_error()}", scenario.start, 0,
                                      clock.perf_counter() - started, guids)
    observer = lib.Observer.create_last_value()
    execution.add_observer(observer)
    readers = _readers(observer, index, variables, record)
    # libcosim initializes inside its first step; a time-series observer keeps
    # the values of step 0 (t0), which the last-value observer has lost by then.
    first = lib.Observer.create_time_series()
    execution.add_observer(first)
    initial_readers, observed = _initial_readers(first, lib.REAL, index, variables, record)

    def emit(t, sources):
        if recorder is not None:
            recorder(t, [read() for read in sources])

    status, message, steps_done = "ok", "", 0
    time_now = scenario.start
    try:
        for k in range(scenario.n_steps):
            time_now = scenario.start + k * scenario.step
            if not execution.step():
                status, message = "error", (f"libcosim stopped in the step from t = "
                                            f"{time_now:.6g} s: {last_error()}")
                break
            if k == 0:
                emit(scenario.start, initial_readers)
                for slave, vr in observed:
                    first.stop_time_series(slave, vr, lib.REAL)
            steps_done = k + 1
            time_now = scenario.start + steps_done * scenario.step
            if steps_done % scenario.record_every == 0 or steps_done == scenario.n_steps:
                emit(time_now, readers)
            if progress is not None:
                progress(steps_done, scenario.n_steps)
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted by the user at t = {time_now:.6g} s"
    finally:
        del execution
    return CosimulationResult(status, message, time_now, steps_done,
                              clock.perf_counter() - started, guids)


def _initial_readers(observer, real_type, index, variables, record):
    readers, observed = [], []
    for qualified in record:
        name, _, variable_name = qualified.partition(".")
        variable = variables[name][variable_name]
        if variable.type != "Real":
            raise ValueError(f"the libcosim engine records Real variables only, not "
                             f"{qualified} ({variable.type})")
        observer.start_time_series(index[name], variable.valueReference, real_type)
        observed.append((index[name], variable.valueReference))
        readers.append(lambda slave=index[name], vr=variable.valueReference:
                       _step_zero(observer.time_series_real_samples(slave, vr, from_step=0,
                                                                    sample_count=4), qualified))
    return readers, observed


def _step_zero(samples, qualified):
    # (times, steps, values); asking for a single sample returns none in libcosimpy 0.0.6.
    _, steps, values = samples
    if not steps or steps[0] != 0:
        raise RuntimeError(f"libcosim kept no initial value of {qualified}")
    return values[0]


def _readers(observer, index, variables, record):
    getters = {"Real": observer.last_real_values, "Integer": observer.last_integer_values,
               "Boolean": observer.last_boolean_values, "String": observer.last_string_values}
    readers = []
    for qualified in record:
        name, _, variable_name = qualified.partition(".")
        variable = variables[name][variable_name]
        get = getters[variable.type]
        readers.append(lambda get=get, slave=index[name], vr=variable.valueReference:
                       get(slave, [vr])[0])
    return readers
