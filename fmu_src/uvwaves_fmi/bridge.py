"""The Python half of the FMUs' native FMI library (``fmu_src/native/``).

The library (C, the FMI 2.0 and 3.0 co-simulation APIs) owns the values of
all variables in two buffers and calls into Python only to instantiate,
initialize, step, reset and handle the FMU state. It calls
:func:`instantiate` once per instance and then the methods of the returned
:class:`NativeSlave`; every method returns an FMI status (0 OK ... 4 Fatal)
and never raises: a Python exception is logged and becomes Error (Discard
in a step), so a host never sees a crash or a Fatal it did not earn.
Messages go to the host's logger through a C function of the library.
"""

import ctypes
import importlib
import math
import pathlib
import sys

import numpy as np

from uvwaves.control import LAWS
from uvwaves.kernel import abi

from .core import SlaveCore, escape
from .kernels import MODEL_FILE

__all__ = ["instantiate", "NativeSlave", "MODEL_FILE", "model_file"]

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
_LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
#: The codes of the layout the library reads (per value reference), as bytes.
_TYPES = {kind: code.encode() for kind, code in abi.VARIABLE_TYPES.items()}
_CAUSALITIES = {causality: code.encode() for causality, code in abi.CAUSALITIES.items()}


def _causality(variable):
    """A variable's causality code (abi.CAUSALITIES): a tunable parameter its own."""
    return _CAUSALITIES["tunable" if variable.tunable else variable.causality]

if not hasattr(sys, "argv"):   # an interpreter the library started has none
    sys.argv = [""]


def _record(record, **fields):
    structure = abi.descriptor_type(record)
    for field, kind, _ in abi.DESCRIPTORS[record][1]:   # arrays as ctypes wants them
        if kind.startswith("real:") and field in fields:
            values = list(fields[field])
            fields[field] = (ctypes.c_double * int(kind[5:]))(*values)
        elif kind.startswith("text:") and field in fields:
            text = fields[field].encode()
            if len(text) >= int(kind[5:]):
                raise ValueError(f"{record} record: {field} {fields[field]!r} is too long")
            fields[field] = text
    return bytes(structure(**fields))


def model_file(cls, fmi):
    """The model file of the slave class ``cls`` built for FMI ``fmi`` (bytes),
    or None where the FMU runs its Python slave (``cls.MODEL_KIND`` None).

    The variables by value reference (FMI 3.0's independent time last), their
    start values and the parameters' checks (``Variable.allowed``) as records,
    then the class's ``model_table()`` (a vehicle file's plant's vehicle), so
    that the native library sets, checks, initializes and steps the FMU by
    its compiled kernel alone."""
    if cls.MODEL_KIND is None:
        return None
    law = -1
    if cls.MODEL_KIND == abi.MODEL_LAW:
        law = [entry.name for entry in LAWS].index(cls.__name__)
    variables = list(cls.VARIABLES)
    index = {variable.name: i for i, variable in enumerate(variables)}
    records = [_record("variable", type=ord(_TYPES[v.kind]), causality=ord(_causality(v)),
                       start=math.nan if v.start is None else float(v.start), name=v.name)
               for v in variables]
    if fmi == 3:
        records.append(_record("variable", type=ord(_TYPES["time"]),
                               causality=ord(_CAUSALITIES["independent"]), start=math.nan,
                               name="time"))
    checks = []
    for i, variable in enumerate(variables):
        for allowed in variable.allowed:
            when, values = (-1, ()) if allowed.when is None else (index[allowed.when[0]],
                                                                  allowed.when[1])
            checks.append(_record(
                "allowed", reference=i, kind=abi.ALLOWED_KINDS[allowed.kind],
                above=int(allowed.above), low=allowed.low, high=allowed.high, when=when,
                n_when=len(values), when_values=values, n_choices=len(allowed.choices),
                choices=allowed.choices, text=allowed.text))
    table = cls.model_table()
    table = b"" if table is None else np.ascontiguousarray(table, dtype="<f8").tobytes()
    header = _record("model", magic=abi.MODEL_MAGIC, kind=cls.MODEL_KIND, law=law,
                     n_variables=len(records), n_allowed=len(checks),
                     n_table=len(table) // 8, guid=str(cls.build_guid()))
    return b"".join([header, *records, *checks, table])


def _slave_class(resources):
    module_name = (pathlib.Path(resources) / "slavemodule.txt").read_text().strip()
    module = importlib.import_module(module_name)
    defined = [value for value in vars(module).values()
               if isinstance(value, type) and issubclass(value, SlaveCore)
               and value.__module__ == module.__name__]
    # the most derived one (a vehicle's plant subclasses the plant), as pythonfmu's builder picks
    classes = [cls for cls in defined if not any(other is not cls and issubclass(other, cls)
                                                 for other in defined)]
    if len(classes) != 1:
        raise RuntimeError(f"{module_name} defines {len(classes)} slave classes, not one")
    return classes[0]


def instantiate(resources, instance_name, token, visible, logger_address, handle):
    """A :class:`NativeSlave` for the FMU whose resources folder is ``resources``.

    ``token`` is the GUID (instantiation token) the host read from the
    modelDescription; ``logger_address`` is the library's C logging function
    and ``handle`` the library's instance, passed back to it.
    """
    return NativeSlave(resources, instance_name, token, bool(visible), logger_address, handle)


class NativeSlave:
    """One FMU instance as the native library sees it."""

    def __init__(self, resources, instance_name, token, visible, logger_address, handle):
        self._logger = _LOGGER(logger_address)
        self._handle = handle
        self._class = _slave_class(resources)
        self._arguments = dict(instance_name=instance_name, resources=resources,
                               visible=visible)
        self.slave = self._class(**self._arguments)
        if token and token != str(self.slave.guid):
            raise ValueError(f"the host's GUID '{token}' is not this FMU's ('{self.slave.guid}'):"
                             " its modelDescription and its code come from different builds")
        kinds = {v.name: v.kind for v in self._class.VARIABLES}
        causalities = {v.name: _causality(v) for v in self._class.VARIABLES}
        variables = [self.slave.vars[vr] for vr in sorted(self.slave.vars)]
        # FMI 3.0's independent "time" is the one variable beyond VARIABLES.
        self.types = b"".join(_TYPES[kinds[v.name]] if v.name in kinds else _TYPES["time"]
                              for v in variables)
        self.causalities = b"".join(causalities[v.name] if v.name in kinds
                                    else _CAUSALITIES["independent"] for v in variables)
        self.names = b"\0".join(v.name.encode() for v in variables)
        self.feedthrough = int(bool(getattr(self.slave, "feedthrough", False)))
        # a step that only checks the inputs: the library does it itself
        self.stateless = int(bool(getattr(self.slave, "stateless", False)))
        self.time = 0.0
        self._buffers = None

    # ------------------------------------------------------------------
    def _flush(self):
        queue = self.slave.log_queue
        for entry in queue:
            self._logger(self._handle, int(getattr(entry.status, "value", entry.status)),
                         str(entry.category).encode(), str(entry.msg).encode("utf-8", "replace"))
        queue.clear()

    def _log(self, status, message):
        self._logger(self._handle, status, b"logStatusError" if status == ERROR else b"logAll",
                     escape(message).encode("utf-8", "replace"))

    def _run(self, what, function, *arguments):
        try:
            status = function(*arguments)
        except Exception as error:  # never let an exception reach the host
            return self._failed(what, error, ERROR)
        self._flush()
        return OK if status is None else status

    # ------------------------------------------------------------------
    def bind(self, reals_address, integers_address):
        """Keep the values in the library's buffers from now on."""
        n = len(self.types)
        reals = np.ctypeslib.as_array((ctypes.c_double * n).from_address(reals_address))
        integers = np.ctypeslib.as_array((ctypes.c_int32 * n).from_address(integers_address))
        self._buffers = (reals, integers)
        return self._run("bind", self.slave.attach, reals, integers)

    def setup_experiment(self, start, stop_defined, stop):
        self.time = float(start)
        return self._run("setupExperiment", self.slave.setup_experiment, start,
                         stop if stop_defined else None, None)

    def enter_initialization(self):
        return self._run("enterInitializationMode", self.slave.enter_initialization_mode)

    def exit_initialization(self):
        def exit_initialization():
            self.slave.exit_initialization_mode()
            return ERROR if self.slave.failure is not None else OK
        return self._run("exitInitializationMode", exit_initialization)

    def retune(self):
        """Take the tunable parameters set while stepping (checked: an Error,
        the values then restored by the library, where one is refused)."""
        return self._run("set", self.slave.retune)

    def refresh_outputs(self):
        """Bring the outputs up to date with the values set since."""
        slave = self.slave
        try:
            if slave.in_initialization:
                slave._before_get()
            elif slave.initialized:
                slave._after_set()
        except Exception as error:
            return self._failed("output update", error, ERROR)
        return OK

    def refresh_locals(self):
        """Bring the local variables (the plant's quaternion and its states'
        derivatives) up to date with the present state."""
        try:
            self.slave.refresh_locals()
        except Exception as error:
            return self._failed("the local variables' update", error, ERROR)
        return OK

    def do_step(self, time, step):
        # the hot path: no wrappers
        slave = self.slave
        try:
            status = OK if slave._step(time, step) else (
                ERROR if slave.failure is not None else DISCARD)
        except Exception as error:
            return self._failed("doStep", error, DISCARD)
        if slave.log_queue:
            self._flush()
        if status == OK:
            self.time = time + step
        return status

    def _failed(self, what, error, status):
        self._flush()
        self._log(status, f"{what} failed: {type(error).__name__}: {error}")
        return status

    def terminate(self):
        return self._run("terminate", self.slave.terminate)

    def reset(self):
        """A fresh slave at its start values, in the same buffers."""
        def reset():
            self.slave = self._class(**self._arguments)
            self.slave.attach(*self._buffers)
            self.time = 0.0
        return self._run("reset", reset)

    @property
    def fast_outputs(self):
        """For a controller on a compiled law: ``uvwaves.kernel.abi``'s "control"
        descriptor (``FastLaw.native``) for the library to update the outputs
        without Python; empty otherwise."""
        law = getattr(self.slave, "_fast_law", None)
        native = law.native() if law is not None and self.slave.initialized else None
        return bytes(abi.descriptor_type("control")(**native)) if native else b""

    @property
    def fast_step(self):
        """For a slave that can step without Python (the plant): ``uvwaves.kernel.abi``'s
        "step" descriptor (``native_step`` of the slave); empty otherwise."""
        native = getattr(self.slave, "native_step", None)
        fields = (native() if native is not None and self.slave.initialized
                  and self.slave.failure is None else None)
        return bytes(abi.descriptor_type("step")(**fields)) if fields else b""

    @property
    def failed(self):
        """1 when initialization failed (every step is refused)."""
        return int(self.slave.failure is not None)

    @property
    def failure(self):
        """Why initialization failed (UTF-8; empty when it did not)."""
        return (self.slave.failure or "").encode("utf-8", "replace")

    @property
    def initialized(self):
        """1 once initialization succeeded (also for a restored FMU state)."""
        return int(self.slave.initialized)

    @property
    def terminated(self):
        """1 when the last refused step cannot succeed on a retry (fmi2Terminated)."""
        return int(self.slave.terminated)

    def get_state(self, time):
        """The FMU state; ``time`` is the library's own (it steps stateless slaves)."""
        return {"slave": self.slave._get_fmu_state(), "time": time}

    def set_state(self, state):
        def set_state():
            self.slave._set_fmu_state(state["slave"])
            self.time = state["time"]
        return self._run("setFMUState", set_state)

    def serialize(self, state):
        return self.slave._fmu_state_to_bytes(state)

    def deserialize(self, data):
        return self.slave._fmu_state_from_bytes(bytes(data))

    def free(self):
        """Drop everything that points into the library before it frees them."""
        self.slave = self._buffers = self._logger = None
