"""FMI's state machine on every call: each function from each state, in native
C hosts (``call_order_host.c`` for FMI 2.0, co-simulation and Model Exchange,
``call_order_host3.c`` for 3.0), against the standards' tables.

The tables below are written from FMI 2.0 sections 4.2.4 and 3.2.3 and FMI
3.0 section 4.3 (co-simulation, no event mode), not from the FMUs' own mask tables, with
the project's one stated deviation: terminate is also taken in the Error state. A call where it is not
allowed must answer Error with one logged line naming the call and the
state; an allowed call must do its work. The plant runs once more under
valgrind: no invalid access in the FMU's library, whatever the call order.
"""

import pathlib
import re
import shutil
import subprocess

import pytest
from fmpy import read_model_description

from test_native import CLEAN_ENVIRONMENT, build_host, unzip

ROOT = pathlib.Path(__file__).resolve().parents[1]

STATES = ("Instantiated", "InitializationMode", "StepComplete", "StepFailed", "Terminated",
          "Error")
_ALL = set(STATES)
_READABLE = {"InitializationMode", "StepComplete", "StepFailed", "Terminated", "Error"}
_WRITABLE = {"Instantiated", "InitializationMode", "StepComplete"}
_STEPPED = {"StepComplete", "StepFailed", "Terminated"}
_STATE_FUNCTIONS = ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
                    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
                    "fmi2DeSerializeFMUstate")

#: function -> the states it may be called in
ALLOWED = {
    "fmi2SetDebugLogging": _ALL,
    "fmi2SetupExperiment": {"Instantiated"},
    "fmi2EnterInitializationMode": {"Instantiated"},
    "fmi2ExitInitializationMode": {"InitializationMode"},
    "fmi2Terminate": {"StepComplete", "StepFailed", "Error"},
    "fmi2Reset": _ALL,
    **{f"fmi2Get{kind}": _READABLE for kind in ("Real", "Integer", "Boolean", "String")},
    **{f"fmi2Set{kind}": _WRITABLE for kind in ("Real", "Integer", "Boolean", "String")},
    **{name: _ALL for name in _STATE_FUNCTIONS},
    "fmi2GetDirectionalDerivative": _READABLE,
    "fmi2SetRealInputDerivatives": _WRITABLE,
    "fmi2GetRealOutputDerivatives": _STEPPED | {"Error"},
    "fmi2DoStep": {"StepComplete"},
    "fmi2CancelStep": set(),
    **{f"fmi2Get{kind}Status": _STEPPED for kind in ("", "Real", "Integer", "Boolean", "String")},
}
#: what none of the FMUs has (an Error saying so where the call is allowed)
UNSUPPORTED = {"fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
               "fmi2GetRealOutputDerivatives"}
#: status kinds the FMUs do not have: Discard (section 4.2.3), not Error
NO_STATUS = {"fmi2GetStatus", "fmi2GetIntegerStatus", "fmi2GetStringStatus"}

#: Model Exchange's own functions (FMI 2.0 section 3.2.3): the states of a
#: Model Exchange instance each may be called in
EXCHANGE_STATES = ("Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode",
                   "Terminated", "Error")
_MODES = {"EventMode", "ContinuousTimeMode"}
_EXCHANGE_READABLE = {"InitializationMode", "Terminated", "Error"} | _MODES
EXCHANGE_ONLY = {
    "fmi2EnterEventMode": _MODES, "fmi2NewDiscreteStates": {"EventMode"},
    "fmi2EnterContinuousTimeMode": {"EventMode"},
    "fmi2CompletedIntegratorStep": {"ContinuousTimeMode"}, "fmi2SetTime": _MODES,
    "fmi2SetContinuousStates": {"ContinuousTimeMode"},
    "fmi2GetEventIndicators": _EXCHANGE_READABLE, "fmi2GetContinuousStates": _EXCHANGE_READABLE,
    "fmi2GetDerivatives": _MODES | {"Terminated", "Error"},
    "fmi2GetNominalsOfContinuousStates": _MODES | {"Instantiated", "Terminated", "Error"},
}
#: the plant as a Model Exchange instance: every function, the co-simulation's
#: own refused in every state
ALLOWED_EXCHANGE = {
    **{function: set() for function in ALLOWED},
    "fmi2SetDebugLogging": set(EXCHANGE_STATES), "fmi2SetupExperiment": {"Instantiated"},
    "fmi2EnterInitializationMode": {"Instantiated"},
    "fmi2ExitInitializationMode": {"InitializationMode"},
    "fmi2Terminate": _MODES | {"Error"}, "fmi2Reset": set(EXCHANGE_STATES),
    **{f"fmi2Get{kind}": _EXCHANGE_READABLE for kind in ("Real", "Integer", "Boolean", "String")},
    **{f"fmi2Set{kind}": {"Instantiated", "InitializationMode"} | _MODES
       for kind in ("Real", "Integer", "Boolean", "String")},
    **{name: set(EXCHANGE_STATES) for name in _STATE_FUNCTIONS},
    "fmi2GetDirectionalDerivative": _EXCHANGE_READABLE,
    **EXCHANGE_ONLY,
}

#: FMU -> (input set to NaN for StepFailed, output read, parameter and a bad value for Error)
CASES = {
    "UnderwaterVehicle": ("thrust", "z", "mass", "-1"),
    "DepthHeadingPD": ("z", "fin_pitch_moment", "vehicle_length", "-1"),
    "DepthHeadingPDC": ("z", "fin_pitch_moment", "vehicle_length", "-1"),
}


STATES3 = ("Instantiated", "InitializationMode", "StepMode", "StepDiscarded", "Terminated",
           "Error")
_WRITABLE3 = {"Instantiated", "InitializationMode", "StepMode"}
#: FMI 3.0: function -> the states it may be called in (None: not supported at all)
ALLOWED3 = {
    "fmi3SetDebugLogging": set(STATES3), "fmi3EnterInitializationMode": {"Instantiated"},
    "fmi3ExitInitializationMode": {"InitializationMode"}, "fmi3EnterStepMode": {"StepMode"},
    "fmi3Terminate": {"StepMode", "StepDiscarded", "Error"}, "fmi3Reset": set(STATES3),
    **{f"fmi3Get{kind}": set(STATES3) for kind in ("Float64", "Int32", "Boolean")},
    **{f"fmi3Set{kind}": _WRITABLE3 for kind in ("Float64", "Int32", "Boolean")},
    **{name.replace("fmi2", "fmi3").replace("FMUstate", "FMUState").replace("DeSerialize",
                                                                             "Deserialize"):
       set(STATES3) for name in _STATE_FUNCTIONS},
    "fmi3DoStep": {"StepMode"},
    # Model Exchange's alone ("not supported" in co-simulation where it is allowed)
    "fmi3GetDirectionalDerivative": {"InitializationMode", "StepMode", "Terminated"},
    # Model Exchange's (FMI 3.0 section 3.2.1): refused in a co-simulation instance
    **{name: set() for name in (
        "fmi3EnterEventMode", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode",
        "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
        "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
        "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators",
        "fmi3GetNumberOfContinuousStates")},
}
_EVALUATED3 = {"InitializationMode", "Terminated"} | _MODES
#: the FMI 3.0 plant as a Model Exchange instance
ALLOWED3_EXCHANGE = {
    **{function: set(EXCHANGE_STATES) for function, states in ALLOWED3.items()
       if states == set(STATES3)},
    "fmi3EnterInitializationMode": {"Instantiated"},
    "fmi3ExitInitializationMode": {"InitializationMode"}, "fmi3EnterStepMode": set(),
    "fmi3Terminate": _MODES | {"Error"}, "fmi3DoStep": set(),
    **{f"fmi3Set{kind}": {"Instantiated", "InitializationMode"} | _MODES
       for kind in ("Float64", "Int32", "Boolean")},
    "fmi3GetDirectionalDerivative": {"InitializationMode", "Terminated"} | _MODES,
    "fmi3EnterEventMode": {"ContinuousTimeMode"}, "fmi3UpdateDiscreteStates": {"EventMode"},
    "fmi3EnterContinuousTimeMode": {"EventMode"},
    "fmi3CompletedIntegratorStep": {"ContinuousTimeMode"}, "fmi3SetTime": _MODES,
    "fmi3SetContinuousStates": {"ContinuousTimeMode"},
    **{name: _EVALUATED3 for name in ("fmi3GetContinuousStateDerivatives",
                                      "fmi3GetEventIndicators", "fmi3GetContinuousStates",
                                      "fmi3GetNominalsOfContinuousStates")},
    "fmi3GetNumberOfEventIndicators": set(EXCHANGE_STATES),
    "fmi3GetNumberOfContinuousStates": set(EXCHANGE_STATES),
}


@pytest.fixture(scope="module")
def call_order_host(tmp_path_factory):
    return build_host("call_order_host", tmp_path_factory.mktemp("call_order"))


@pytest.fixture(scope="module")
def call_order_host3(tmp_path_factory):
    return build_host("call_order_host3", tmp_path_factory.mktemp("call_order3"))


def host_command(executable, fmus, name, directory):
    unzip(fmus[name], directory)
    description = read_model_description(directory)
    references = {v.name: v.valueReference for v in description.modelVariables}
    nan_input, output, parameter, bad = CASES[name]
    token = description.guid or description.instantiationToken
    return [str(executable), str(directory), name, token,
            str(references[nan_input]), str(references[output]), str(references[parameter]),
            bad]


def calls(stdout):
    """{(function, state): (status, value, n_messages, message)} from the host's lines."""
    found = {}
    for line in stdout.splitlines():
        if line.startswith("call "):
            _, function, state, status, value, count, *message = line.split(" ")
            found[function, state] = (int(status), float(value), int(count), " ".join(message))
    return found


def run_calls(executable, fmus, name, directory, allowed, states, environment=None):
    """The host's calls for one FMU: every function of ``allowed`` from every state."""
    run = subprocess.run(host_command(executable, fmus, name, directory), capture_output=True,
                         text=True, env={**CLEAN_ENVIRONMENT, **(environment or {})},
                         timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    found = calls(run.stdout)
    assert len(found) == len(allowed) * len(states)
    return found


def check(found, allowed, expected):
    """``allowed``: {function: its states, None for none}. A call where it is not
    allowed answers Error with one line naming it and the state; an allowed one
    answers OK with no message, but those of ``expected`` ({function: (status,
    text of its one message)})."""
    for (function, state), (status, value, count, message) in found.items():
        where = f"{function} in {state}: status {status}, {count} messages: {message}"
        if allowed[function] is not None and state not in allowed[function]:
            assert status == 3 and count == 1, where
            assert function in message and f"state {state}" in message, where
        elif function in expected:
            want, text = expected[function]
            assert status == want and count == 1 and text in message, where
        else:
            assert status == 0 and count == 0, where


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_function_from_every_state(call_order_host, fmus, tmp_path, name):
    """The co-simulation instances; the native library's FMUs also have Model
    Exchange's functions, refused in every state of a co-simulation instance."""
    allowed = ALLOWED if name == "DepthHeadingPDC" else \
        {**ALLOWED, **{function: set() for function in EXCHANGE_ONLY}}
    found = run_calls(call_order_host, fmus, name, tmp_path / name, allowed, STATES)
    # the C FMU has no FMU state, on purpose
    unsupported = UNSUPPORTED | (set(_STATE_FUNCTIONS) if name == "DepthHeadingPDC" else set())
    check(found, allowed, {**{f: (3, "not supported") for f in unsupported},
                           **{f: (2, "no status") for f in NO_STATUS}})
    # fmi2Terminated: true only where the instance cannot go on
    assert found["fmi2GetBooleanStatus", "StepComplete"][1] == 0.0
    assert found["fmi2GetBooleanStatus", "StepFailed"][1] == 1.0
    assert found["fmi2GetBooleanStatus", "Terminated"][1] == 0.0
    # the last successful time: the end of the one good step
    assert found["fmi2GetRealStatus", "StepFailed"][1] == pytest.approx(0.01, abs=1e-15)


def test_every_function_from_every_state_of_model_exchange(call_order_host, fmus, tmp_path):
    """The plant as a Model Exchange instance (FMI 2.0 section 3.2.3's table):
    its continuous states are those at rest (z = 12 m), their nominals
    z's 10 m; where no model was initialized (Error) the states and
    derivatives are refused with why."""
    found = run_calls(call_order_host, fmus, "UnderwaterVehicle", tmp_path / "plant",
                      ALLOWED_EXCHANGE, EXCHANGE_STATES, {"CALL_ORDER_INTERFACE": "me"})
    uninitialized = {key: found.pop(key) for key in [
        ("fmi2GetContinuousStates", "Error"), ("fmi2GetDerivatives", "Error"),
        ("fmi2GetDirectionalDerivative", "Error")]}
    for (function, state), (status, _, count, message) in uninitialized.items():
        assert status == 3 and count == 1 and "the model is not initialized" in message, message
    check(found, ALLOWED_EXCHANGE, {})
    # d z / d thrust: the plant has no direct feedthrough
    assert found["fmi2GetDirectionalDerivative", "ContinuousTimeMode"][1] == 0.0
    for state in ("InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated"):
        assert found["fmi2GetContinuousStates", state][1] == 12.0
    assert found["fmi2GetNominalsOfContinuousStates", "Instantiated"][1] == 10.0
    assert found["fmi2CompletedIntegratorStep", "ContinuousTimeMode"][1] == 0.0   # go on
    # a co-simulation function in a Model Exchange instance says so
    assert "it is a co-simulation function and this is a Model Exchange instance" in \
        found["fmi2DoStep", "ContinuousTimeMode"][3]


def test_every_function_from_every_state_of_model_exchange_fmi3(call_order_host3, fmus3,
                                                                tmp_path):
    """The FMI 3.0 plant as a Model Exchange instance (FMI 3.0 section 3.2.1's
    table); where no model was initialized (Error) its states and
    derivatives are refused with why."""
    found = run_calls(call_order_host3, fmus3, "UnderwaterVehicle", tmp_path / "plant",
                      ALLOWED3_EXCHANGE, EXCHANGE_STATES, {"CALL_ORDER_INTERFACE": "me"})
    check(found, ALLOWED3_EXCHANGE, {})
    for state in ("InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated"):
        assert found["fmi3GetContinuousStates", state][1] == 12.0
    assert found["fmi3GetNumberOfContinuousStates", "Instantiated"][1] == 13.0
    assert found["fmi3GetNumberOfEventIndicators", "Error"][1] == 0.0


@pytest.mark.parametrize("name", ["UnderwaterVehicle", "DepthHeadingPD"])
def test_every_function_from_every_state_fmi3(call_order_host3, fmus3, tmp_path, name):
    found = run_calls(call_order_host3, fmus3, name, tmp_path / name, ALLOWED3, STATES3)
    check(found, ALLOWED3, {f: (3, "not supported") for f, states in ALLOWED3.items()
                            if states is None or f == "fmi3GetDirectionalDerivative"})
    # doStep's terminateSimulation: the one step taken in Step Mode can go on
    assert found["fmi3DoStep", "StepMode"][1] == 0.0


@pytest.mark.parametrize("interface", ["cs", "me"])
def test_every_function_from_every_state_under_valgrind(call_order_host, fmus, tmp_path,
                                                        interface):
    """The plant's library, every call in every state of either interface: no
    invalid read, write or free."""
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        pytest.skip("valgrind is not installed (Debian package valgrind)")
    log = tmp_path / "valgrind.log"
    command = host_command(call_order_host, fmus, "UnderwaterVehicle", tmp_path / "plant")
    # the kernel library's x86-64-v3 level runs under valgrind (no AVX-512 there:
    # CPUID says so); numba's JIT is off in case it did not
    environment = {**CLEAN_ENVIRONMENT, "PYTHONMALLOC": "malloc", "NUMBA_DISABLE_JIT": "1",
                   "CALL_ORDER_INTERFACE": interface}
    run = subprocess.run([valgrind, f"--log-file={log}", "--num-callers=30", *command],
                         capture_output=True, text=True, env=environment, timeout=900)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert len(calls(run.stdout)) == len(ALLOWED_EXCHANGE) * len(STATES)   # all reached
    report = log.read_text()
    assert "ERROR SUMMARY" in report
    assert [record for record in re.split(r"^==\d+== $", report, flags=re.MULTILINE)
            if ours(record)] == []


#: C library functions an error is reported in on behalf of their caller
_LIBC = re.compile(r": (str\w*|mem\w*|__\w*_chk|free|malloc|calloc|realloc) \(")
#: the code under test: the FMU's library (no debug information) and the host
_OURS = re.compile(r"(UnderwaterVehicle\.so\)|uvwaves_kernels\.so\)|call_order_host\.c:)")


def ours(record):
    """True for a memory error whose innermost frame, past C library string and
    memory functions, is the FMU's library or the host (not the dynamic loader
    or Python, whose own reports valgrind shows too)."""
    if not re.search(r"== (Invalid (read|write|free)|Mismatched free|Conditional jump|"
                     r"Use of uninitialised)", record):
        return False
    frames = [line for line in record.splitlines() if re.search(r"==\s+(at|by) 0x", line)]
    while frames and _LIBC.search(frames[0]):
        frames.pop(0)
    return bool(frames) and bool(_OURS.search(frames[0]))
