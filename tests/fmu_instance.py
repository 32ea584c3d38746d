"""A minimal fmpy co-simulation wrapper for the FMU tests.

It records every log message the FMU sends, so tests can check what a
user of an FMI tool would read.
"""

import ctypes
import shutil

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]
_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


class Instance:
    """One FMU instance: instantiate, set parameters, initialize, step."""

    def __init__(self, path, name="instance", parameters=None, start_time=0.0, initialize=True):
        self.description = read_model_description(path)
        self.directory = extract(path)
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.messages = []

        def logger(environment, instance, status, category, message):
            self.messages.append((STATUS[status], message.decode("utf-8")))

        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_libc.free)
        self.fmu = FMU2Slave(guid=self.description.guid, unzipDirectory=self.directory,
                             modelIdentifier=self.description.coSimulation.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self.start_time = start_time
        if initialize:
            self.initialize(parameters or {})

    def vr(self, names):
        return [self.variables[name].valueReference for name in names]

    def set(self, values):
        reals = {k: v for k, v in values.items() if self.variables[k].type == "Real"}
        integers = {k: v for k, v in values.items() if self.variables[k].type == "Integer"}
        if reals:
            self.fmu.setReal(self.vr(reals), [float(v) for v in reals.values()])
        if integers:
            self.fmu.setInteger(self.vr(integers), [int(v) for v in integers.values()])

    def get(self, names):
        return self.fmu.getReal(self.vr(names))

    def initialize(self, parameters):
        self.fmu.setupExperiment(startTime=self.start_time)
        self.fmu.enterInitializationMode()
        self.set(parameters)
        self.fmu.exitInitializationMode()

    def step(self, time, step):
        """doStep; returns the FMI status as a string (OK, DISCARD, ...)."""
        try:
            self.fmu.doStep(time, step)
        except FMICallException as error:
            return STATUS[error.status]
        return "OK"

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.directory, ignore_errors=True)
