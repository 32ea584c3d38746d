"""UnderwaterVehicle: the wave-plus-vehicle plant as an FMI 2.0 co-simulation FMU.

A thin adapter from FMI variables to :mod:`uvwaves`: the parameters build a
:class:`uvwaves.VehicleParameters` (or tune the vehicle of a vehicle file, for
a plant built with ``uvwaves build --vehicle``) and a :class:`uvwaves.Seaway`, and each
communication step integrates :class:`uvwaves.VehicleModel` with RK4 in
``ceil(h / max_step)`` equal substeps, the inputs held over the step.
"""

import math

import numpy as np

from uvwaves import Seaway, VehicleModel, VehicleParameters, initial_state
from uvwaves.plant import InitialConditions
from uvwaves.dynamics import OUTPUT_NAMES, WAVE_FORCINGS
from uvwaves.fastpath import FastPlant, ensure_compiled, pack_table
from uvwaves.fins import FIN_INPUTS
from uvwaves.kernel.abi import (CLEARANCE, FIN_INPUT_VARIABLES, INIT_ABOVE_SURFACE,
                                INIT_BELOW_BOTTOM, INIT_MESSAGES, MAX_SUBSTEPS, MODEL_PLANT,
                                N_OUTPUTS, STEP_INPUTS, STEP_MESSAGES, STEP_OK,
                                STEP_SCRATCH, SUBSTEPS_MESSAGE)
from uvwaves.vehicle_file import vehicle_from_mapping
from uvwaves.validation import parameter_fields
from uvwaves.vehicle import PLANT_VEHICLE_FIELDS
from uvwaves.waves import POSITION_RANGE, SeawayParameters
from uvwaves_fmi import AdapterSlave
from uvwaves_fmi.interfaces import (PLANT_VARIABLES,
                                    plant_variables)  # noqa: F401 (a vehicle file's class uses it)


class UnderwaterVehicle(AdapterSlave):
    """The Battista-Woolsey vehicle in a seaway (outputs in NED and body axes)."""

    VARIABLES = PLANT_VARIABLES
    description = "Underwater vehicle in ocean waves (Battista & Woolsey), uvwaves plant"
    author = "uvwaves"
    start_time = 0.0
    USES_KERNEL = True
    MODEL_KIND = MODEL_PLANT
    #: A vehicle file's tables and its hull coefficients' (a plant built for a
    #: vehicle file: ``uvwaves_orchestrator.toolchain.build.vehicle_class``); None: the paper's vehicle.
    VEHICLE_FILE = None
    HULL_COEFFICIENTS = None

    @classmethod
    def model_table(cls):
        """The vehicle file's vehicle as the native library's compiled
        initialization reads it (``abi.TABLE``); None for the paper's, which
        it makes from the parameters."""
        return None if cls.VEHICLE_FILE is None else pack_table(cls.file_vehicle())

    @classmethod
    def file_vehicle(cls):
        """The vehicle of VEHICLE_FILE, before the host's parameters."""
        return vehicle_from_mapping(cls.VEHICLE_FILE, cls.HULL_COEFFICIENTS,
                                    where=f"the vehicle of {cls.__name__}")

    def _vehicle_model(self):
        # the parameters come checked (Variable.allowed)
        forcing, sections = WAVE_FORCINGS[self.wave_forcing], self.n_sections
        fin_input = FIN_INPUTS[self.fin_input]
        if self.VEHICLE_FILE is None:
            self.vehicle = self._settings(VehicleParameters)
            return VehicleModel.from_parameters(self.vehicle, forcing, sections, fin_input)
        self.vehicle = self.file_vehicle().plant_tuned(
            {name: float(getattr(self, name)) for name in PLANT_VEHICLE_FIELDS})
        return VehicleModel.from_vehicle(self.vehicle, forcing, sections, fin_input)

    def _settings(self, settings):
        """The parameter set ``settings`` (a dataclass of uvwaves.plant) of
        this FMU's parameters."""
        return settings(**{field.name: getattr(self, field.name)
                           for field in parameter_fields(settings)})

    def _make_seaway(self):
        return self._settings(SeawayParameters).seaway(self.g)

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
        most substeps a step may take; None without numba."""
        native = self.plant.native_step(self.state, self._step_references)
        return None if native is None else {
            **native, "clock": self._clock.ctypes.data, "max_step": self.max_step_value,
            "max_substeps": float(MAX_SUBSTEPS)}

    def _build(self, seaway):
        self.model = self._vehicle_model()
        self.seaway = seaway
        self.plant = FastPlant(self.model, seaway, kernels=self.kernels)
        self.max_step_value = self.max_step
        self._step_references = self.references(
            ("thrust", *FIN_INPUT_VARIABLES[self.fin_input]) + OUTPUT_NAMES).astype(np.int64)
        self._clock = np.zeros(1)

    def initialize_model(self):
        if self.kernels is None:   # numba's kernel, compiled or from the kernel cache
            ensure_compiled("plant")
        self._build(self._make_seaway())
        start = self._settings(InitialConditions)
        self.state = initial_state(start.position, start.attitude, start.velocity)
        self.time = self.start_time
        values = self.plant.outputs(self.time, self.state)
        if values[-1] < 0.0:
            raise ValueError(INIT_MESSAGES[INIT_ABOVE_SURFACE].format(z0=self.z0,
                                                                      height=-values[-1]))
        bottom = self.model.hull_bottom(self.state)
        if bottom >= self.seaway.water_depth:
            raise ValueError(INIT_MESSAGES[INIT_BELOW_BOTTOM].format(
                water_depth=self.water_depth, bottom=bottom))
        self._set_outputs(values)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time)
        super().setup_experiment(start_time, stop_time, tolerance)

    def _set_outputs(self, values):
        # the last value is the hull's clearance below the surface, no output
        self.reals[self._step_references[STEP_INPUTS:]] = values[:N_OUTPUTS]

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
        listing = ", ".join(f"'{name}' = {value!r}" for name, value in self.nonfinite_inputs())
        return STEP_MESSAGES[outcome].format(
            t=time, t_end=time + step, x=new[0], y=new[1], listing=listing,
            height=-scratch[STEP_SCRATCH.outputs + CLEARANCE], bottom=scratch[STEP_SCRATCH.bottom],
            water_depth=self.water_depth, range=POSITION_RANGE)

    def internal_state(self):
        seaway = self.seaway
        return {
            "state": self.state.tolist(), "time": self.time, "memory": self.plant.memory(),
            "seaway": {"amplitude": seaway.amplitude.tolist(),
                       "frequency": seaway.frequency.tolist(),
                       "phase": seaway.phase.tolist(), "heading": seaway.heading.tolist(),
                       "water_depth": seaway.water_depth, "gravity": seaway.gravity},
        }

    def restore_internal_state(self, state):
        wave = state["seaway"]
        self._build(Seaway(wave["amplitude"], wave["frequency"], wave["phase"], wave["heading"],
                           wave["water_depth"], wave["gravity"]))
        self.state = np.array(state["state"], dtype=float)
        self.time = state["time"]
        self.plant.restore_memory(state["memory"])

