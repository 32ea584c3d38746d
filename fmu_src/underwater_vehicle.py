"""UnderwaterVehicle: the wave-plus-vehicle plant as an FMI 2.0 co-simulation FMU.

A thin adapter from FMI variables to :mod:`uvwaves`: its parameters (those
of ``uvwaves.plant``, by name) and, for a plant built with ``uvwaves build
--vehicle``, that vehicle's table go to the kernel's initialization
(:meth:`uvwaves.fastpath.FastPlant.from_parameters`, the entry the native
library's compiled backend runs too), and each communication step
integrates the plant with RK4 in ``ceil(h / max_step)`` equal substeps, the
inputs held over the step.
"""

import json
import math
import pathlib

import numpy as np

from uvwaves.dynamics import OUTPUT_NAMES
from uvwaves.fastpath import FastPlant, ensure_compiled, pack_table
from uvwaves.kernel.abi import (DERIVATIVE_VARIABLES, IMMERSION, FIN_INPUT_VARIABLES, INIT_OK, MAX_SUBSTEPS,
                                STATE_VARIABLES,
                                MODEL_PLANT, PLANT, STEP_MESSAGES, STEP_OK, STEP_SCRATCH,
                                SUBSTEPS_MESSAGE)
from uvwaves.vehicle_file import vehicle_from_mapping
from uvwaves.waves import POSITION_RANGE
from uvwaves_fmi import AdapterSlave
from uvwaves_fmi.interfaces import PLANT_VARIABLES, plant_variables


class UnderwaterVehicle(AdapterSlave):
    """The Battista-Woolsey vehicle in a seaway (outputs in NED and body axes)."""

    VARIABLES = PLANT_VARIABLES
    description = "Underwater vehicle in ocean waves (Battista & Woolsey), uvwaves plant"
    author = "uvwaves"
    start_time = 0.0
    USES_KERNEL = True
    MODEL_KIND = MODEL_PLANT
    #: A plant built for a vehicle file (``uvwaves build --vehicle``) names the
    #: file beside this script (in the FMU's bundle) that holds the vehicle
    #: file's tables and its hull coefficients' (JSON: ``vehicle``,
    #: ``coefficients``); None: the paper's vehicle.
    VEHICLE_RESOURCE = None
    VEHICLE_FILE = None
    HULL_COEFFICIENTS = None

    def __init_subclass__(cls, **options):
        if cls.__dict__.get("VEHICLE_RESOURCE") is not None:
            stored = json.loads((pathlib.Path(__file__).parent / cls.VEHICLE_RESOURCE).read_text())
            cls.VEHICLE_FILE, cls.HULL_COEFFICIENTS = stored["vehicle"], stored["coefficients"]
            cls.VARIABLES = plant_variables(cls.file_vehicle())
            cls.description = "uvwaves plant: " + cls.VEHICLE_FILE.get("description", cls.__name__)
        super().__init_subclass__(**options)   # registers the variables

    @classmethod
    def model_table(cls):
        """The vehicle file's vehicle as the kernel's initialization reads it
        (``abi.TABLE``, made once per class); None for the paper's, which it
        makes from the parameters."""
        if cls.VEHICLE_FILE is None:
            return None
        if "_table" not in cls.__dict__:
            cls._table = pack_table(cls.file_vehicle())
        return cls._table

    @classmethod
    def file_vehicle(cls):
        """The vehicle of VEHICLE_FILE, before the host's parameters (made once
        per class: its variables and its table both come from it)."""
        if "_vehicle" not in cls.__dict__:
            cls._vehicle = vehicle_from_mapping(cls.VEHICLE_FILE, cls.HULL_COEFFICIENTS,
                                                where=f"the vehicle of {cls.__name__}")
        return cls._vehicle

    # The FMU's own clock lives in an array: the native library advances it when
    # it takes a step without Python (native_step).
    @property
    def time(self):
        return float(self._clock[0])

    @time.setter
    def time(self, value):
        self._clock[0] = value

    def native_step(self):
        """For the native library: the fields of ``uvwaves.kernel.abi``'s "step"
        descriptor, the plant's compiled step with its arrays
        (``FastPlant.native_step``), the clock's address, max_step and the
        most substeps a step may take; None where the step has no C address
        (neither numba nor a precompiled kernel: the library then steps through
        Python)."""
        native = self.plant.native_step(self.state, self._step_references)
        return None if native is None else {
            **native, "clock": self._clock.ctypes.data, "max_step": self.max_step_value,
            "max_substeps": float(MAX_SUBSTEPS)}

    def _prepare(self, plant):
        """Hold ``plant`` (a FastPlant) and what its steps read: max_step, the
        step's value references (the fin inputs fin_input names), the clock."""
        self.plant = plant
        self.max_step_value = self.max_step
        self._step_references = self.references(
            ("thrust", *FIN_INPUT_VARIABLES[self.fin_input]) + OUTPUT_NAMES).astype(np.int64)
        self._clock = np.zeros(1)
        self._local_references = self.references(STATE_VARIABLES + DERIVATIVE_VARIABLES)

    def initialize_model(self):
        if self.kernels is None:   # numba's kernel, compiled or from the kernel cache
            ensure_compiled("plant")
        # the parameters come checked (Variable.allowed); a vehicle file's plant
        # has no ellipsoid dimensions
        values = {name: getattr(self, name) for name, _, _ in PLANT.fields if hasattr(self, name)}
        self._prepare(None)   # the references the initialization writes the outputs at
        plant, self.state, outcome, report = FastPlant.from_parameters(
            values, self.model_table(), self.start_time, self.reals, self._step_references,
            kernels=self.kernels)
        if outcome != INIT_OK:
            raise ValueError(FastPlant.refusal(outcome, report, values))
        self.plant = plant
        self.time = self.start_time

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time)
        super().setup_experiment(start_time, stop_time, tolerance)

    def advance(self, time, step):
        substeps = max(1, math.ceil(step / self.max_step_value - 1e-9))
        if substeps > MAX_SUBSTEPS:
            # for good: a master that retries the same step (fmpy does) must not loop
            return SUBSTEPS_MESSAGE.format(t=time, step=step, substeps=substeps,
                                           max_step=self.max_step_value,
                                           max_substeps=MAX_SUBSTEPS)
        # The host's t_k and this FMU's own end of the last step agree up to
        # rounding; continuing from the FMU's own time lets the seaway's flow,
        # already evaluated there for the outputs, be reused.
        start = self.time if abs(time - self.time) <= 1e-9 * max(1.0, abs(time)) else time
        end = start + step
        outcome = self.plant.step(start, end, self.state, step / substeps, substeps, self.reals,
                                  self._step_references)
        if outcome == STEP_OK:
            self.time = end
            return None
        scratch = self.plant.scratch
        new = scratch[STEP_SCRATCH["state"]]   # the refused state
        return STEP_MESSAGES[outcome].format(
            t=time, t_end=time + step, x=new[0], y=new[1], listing=self.nonfinite_listing(),
            height=-scratch[STEP_SCRATCH.outputs + IMMERSION], bottom=scratch[STEP_SCRATCH.bottom],
            water_depth=self.water_depth, range=POSITION_RANGE)

    def refresh_locals(self):
        """The quaternion's and the derivatives' variables (those a Model Exchange
        host reads) at the present state, the inputs as set."""
        if self.in_initialization:
            self._before_get()   # the model of the values set so far
        if getattr(self, "plant", None) is None:
            return
        outcome, rate = self.plant.continuous_derivative(self.time, self.state, self.reals,
                                                         self._step_references)
        self.reals[self._local_references] = np.concatenate(
            (self.state, rate if outcome == STEP_OK else np.full(len(rate), np.nan)))

    def internal_state(self):
        plant = self.plant
        return {"state": self.state.tolist(), "time": self.time, "memory": plant.memory(),
                "arrays": {"model": plant.model.tolist(), "waves": plant.waves.tolist(),
                           "coefficients": plant.coefficients.tolist()}}

    def restore_internal_state(self, state):
        arrays = state["arrays"]
        self._prepare(FastPlant.from_arrays(arrays["model"], arrays["waves"],
                                            arrays["coefficients"], kernels=self.kernels))
        self.state = np.array(state["state"], dtype=float)
        self.time = state["time"]
        self.plant.restore_memory(state["memory"])
