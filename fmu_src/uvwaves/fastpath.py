"""The compiled model's front: a plant, or a law, made ready for the kernel.

:mod:`uvwaves.kernel` evaluates eq. (3), the seaway and RK4 as compiled
kernels; this module prepares their arrays. A plant made from its
parameters (every plant FMU, in the native library and in its Python slave)
gets them from the kernel's own initialization
(:meth:`FastPlant.from_parameters`); a plant of a user's own
:class:`~uvwaves.dynamics.VehicleModel` and :class:`~uvwaves.waves.Seaway`
objects gets them packed from those objects (:class:`FastPlant`, the
reference's builder, which the tests hold the kernel's to, bit for bit).
It also prepares a control law of :data:`uvwaves.control.LAWS`
(:class:`FastLaw`), the sensors of :mod:`uvwaves.sensors`
(:class:`FastSensors`) and the actuators of :mod:`uvwaves.actuators`
(:class:`FastActuators`), runs a monolithic simulation on them
(:func:`simulate_compiled`) and compiles or loads the kernels once per
process (:func:`ensure_compiled`). The compiled path agrees with the
reference to rounding (a test holds it to 1e-12 relative on random states).

numba is optional: without it the kernels run as plain Python (a plant made
from its parameters: its initialization takes a hundredth of a second, a
step about twice the reference's time), and a plant of objects falls back
to the reference implementation (``VehicleModel.derivative``,
``rk4_step``, ``VehicleModel.outputs``), which gives the same numbers to
rounding, at numpy speed.
"""

import math

import numpy as np

from . import jit, kernel_cache
from .control import LAWS, law_entry, ControlLaw
from .dynamics import OUTPUT_NAMES, VehicleModel, rk4_step
from .fins import FIN_INPUTS
from .hull import CLEARANCE_DISCS
from .actuators import ACTUATED, ACTUATOR_OUTPUTS
from .kernel import (LawArrays, PlantArrays, actuators, body, entries, initialization,
                     integrator, laws, sensors)
from .kernel.abi import (ACTUATORS, IMMERSION, FLOW, GENERATOR_WORDS, INIT_MESSAGES, INITIALIZED,
                          MAX_SECTIONS,
                         MODEL, N_OUTPUTS, PLANT, RK_SCRATCH, SENSORS, STATE_SIZE, STEP_BAD_INPUT,
                         STEP_OUT_OF_WATER, STEP_GROUNDED, STEP_INPUTS, STEP_NOT_FINITE, STEP_OK,
                         STEP_OUT_OF_RANGE, STEP_REFERENCES, STEP_SCRATCH, TABLE, initialize_work,
                         table_sections)
from .sensors import MEASURED, SENSED
from .kernel.seaway import WAVE_ROWS, WEIGHT_ROWS, renew
from .waves import POSITION_RANGE

__all__ = ["NUMBA", "FastPlant", "FastLaw", "FastSensors", "FastActuators", "ensure_compiled", "simulate_compiled",
           "pack_model", "pack_table", "STEP_OK", "STEP_BAD_INPUT", "STEP_NOT_FINITE", "STEP_OUT_OF_WATER",
           "STEP_GROUNDED", "STEP_OUT_OF_RANGE"]

#: True when numba is there to compile the kernel (not with NUMBA_DISABLE_JIT set).
NUMBA = jit.AVAILABLE

_POINT = FLOW.point
#: The plant outputs as the kernel numbers them.
_OUTPUT_INDEX = {name: index for index, name in enumerate(OUTPUT_NAMES)}


def _number(law):
    """The law's number (``control.LawNumber``): its entry's place in LAWS."""
    return LAWS.index(law_entry(law))


def _law_arrays(law):
    """A supported law (or None: the commands held) as the kernels take it."""
    if law is None:
        return LawArrays(-1, np.zeros(1), np.zeros(0, dtype=np.int64))
    return LawArrays(_number(law), np.array(law.gains, dtype=float),
                     np.array([_OUTPUT_INDEX[name] for name in law.inputs], dtype=np.int64))


class FastLaw:
    """A control law of :mod:`uvwaves.control` evaluated by the compiled kernel.

    Parameters
    ----------
    law : uvwaves.control.ControlLaw
        A law of :data:`uvwaves.control.LAWS`; see :meth:`supports`.
    references : sequence of int
        Indices into the value array of the law's inputs (in ``law.inputs``
        order), then of ``thrust``, ``fin_pitch_moment``, ``fin_yaw_moment``.
    kernels : optional
        A precompiled kernel library (``uvwaves_fmi.kernels.PrecompiledKernels``)
        to run instead of numba's.
    """

    def __init__(self, law, references, kernels=None):
        self.kernels = kernels
        self.number = _number(law)
        self.gains = np.array(law.gains, dtype=float)
        self.references = np.asarray(references, dtype=np.int64)
        self.n_inputs = len(law.inputs)

    @classmethod
    def supports(cls, law, kernels=None):
        """True for a law the kernel (numba's, or the precompiled ``kernels``)
        reproduces: one of :data:`uvwaves.control.LAWS` (or a subclass that
        does not override ``__call__`` or ``gains``)."""
        kind = type(law)
        return ((NUMBA or kernels is not None) and law_entry(law) is not None
                and kind.__call__ is ControlLaw.__call__ and kind.gains is ControlLaw.gains)

    def update(self, values):
        """Write the commands for the inputs in ``values``; False (nothing
        written) when an input is not finite."""
        control = laws.control if self.kernels is None else self.kernels.control
        return control(self.number, self.gains, values, self.references, self.n_inputs) == 0

    def native(self):
        """The law for a caller in C: the fields of ``kernel.abi``'s "control"
        descriptor, ``function`` the address of its entry (what :meth:`update`
        does, 1 for a non-finite input) and the arrays' addresses, valid while
        this object lives. None without numba."""
        address = self.kernels.address("control") if self.kernels is not None else getattr(
            entries.cfunc("control"), "address", None)
        if address is None:
            return None
        return {"function": address, "law": self.number, "gains": self.gains.ctypes.data,
                "n_gains": len(self.gains), "references": self.references.ctypes.data,
                "n_inputs": self.n_inputs}


class _FastDevice:
    """A stateful model with the Sensors entries' shape (start, update, step
    over settings, state, generator, values, references) run by the compiled
    kernel on arrays: the base of :class:`FastSensors` and :class:`FastActuators`.

    Parameters
    ----------
    settings : a ParameterSet (its gains, in field order)
    start_time : float
        The first communication point [s].
    values, references : ndarray, optional
        The FMU's values and the references of the inputs then the outputs;
        by default :attr:`values` is just those numbers.
    kernels : optional
        A precompiled kernel library (``uvwaves_fmi.kernels.PrecompiledKernels``)
        to run instead of numba's.
    """

    #: the kernel module, the entries' prefix in the library, the state's
    #: size, the inputs' and outputs' names (set by each kind)
    KERNEL = ENTRY = None
    STATE_SIZE = 0
    INPUTS = OUTPUTS = ()

    def __init__(self, settings, start_time=0.0, values=None, references=None, kernels=None):
        self.settings = np.array(settings.gains)
        self.state = np.zeros(self.STATE_SIZE)
        self.generator = np.zeros(GENERATOR_WORDS, dtype=np.uint64)
        self.values = np.zeros(len(self.INPUTS) + len(self.OUTPUTS)) if values is None \
            else values
        self.references = np.arange(len(self.values), dtype=np.int64) if references is None \
            else np.asarray(references, dtype=np.int64)
        self.start_time = start_time
        # the kernel library's entries, or numba's kernels: the same arguments
        self._start, self._update, self._step = (
            (self.KERNEL.start, self.KERNEL.update, self.KERNEL.step) if kernels is None else
            tuple(getattr(kernels, f"{self.ENTRY}_{name}") for name in ("start", "update", "step")))
        self._start(start_time, *self._arrays())

    def _arrays(self):
        return self.settings, self.state, self.generator, self.values, self.references

    def outputs_for(self, inputs):
        """Set the inputs (INPUTS order) and return the outputs at the present
        communication point (OUTPUTS order)."""
        self.values[self.references[:len(self.INPUTS)]] = inputs
        self.update()
        return self.values[self.references[len(self.INPUTS):]].copy()

    def update(self):
        """The outputs for the inputs in :attr:`values`; 1 (nothing changed)
        when one is not finite, else 0."""
        return self._update(*self._arrays())

    def step(self, time, step):
        """From the communication point ``time`` to ``time + step`` with the
        inputs held; 0, or ``kernel.abi.STEP_BAD_INPUT`` (nothing changed)
        when one is not finite."""
        return self._step(time, step, *self._arrays())

    def run(self, inputs, step):
        """The outputs for the inputs ``inputs`` (one row per communication
        point, at ``start_time + k * step``, INPUTS order) as an array of one
        row per point (OUTPUTS order)."""
        inputs = np.asarray(inputs, dtype=float)
        out = np.empty((len(inputs), len(self.OUTPUTS)))
        for k, row in enumerate(inputs):
            if k:
                self.step(self.start_time + (k - 1) * step, step)
            out[k] = self.outputs_for(row)
        return out


class FastSensors(_FastDevice):
    """The sensors of :class:`uvwaves.sensors.SensorSettings` run by the
    compiled kernel, on arrays (what the Sensors FMU does through its
    variables): the true signals in (SENSED order), the measurements out
    (MEASURED order). They sample at ``start_time`` and then at
    ``start_time + k / rate``."""

    KERNEL, ENTRY, STATE_SIZE = sensors, "sensors", SENSORS.size
    INPUTS, OUTPUTS = SENSED, MEASURED

    def measure(self, true):
        """Set the true signals (SENSED order) and return the measurements
        at the present communication point (MEASURED order)."""
        return self.outputs_for(true)


class FastActuators(_FastDevice):
    """The actuators of :class:`uvwaves.actuators.ActuatorSettings` run by the
    compiled kernel, on arrays (what the Actuators FMU does through its
    variables): the commands and the measured speed in (ACTUATED order), the
    fin angles and the thrust out (ACTUATOR_OUTPUTS order)."""

    KERNEL, ENTRY, STATE_SIZE = actuators, "actuators", ACTUATORS.size
    INPUTS, OUTPUTS = ACTUATED, ACTUATOR_OUTPUTS


def pack_model(model):
    """The vehicle constants of a :class:`~uvwaves.dynamics.VehicleModel` as
    one flat array (``kernel.abi.MODEL``); the seaway's fields are 0."""
    packed = np.zeros(MODEL.size)
    packed[MODEL.fluid:MODEL.fluid + 36] = model.fluid_mass.ravel()
    packed[MODEL.body:MODEL.body + 36] = model.body_mass_excess.ravel()
    packed[MODEL.drag:MODEL.drag + 4] = (model.drag_scale, model.cd0, model.cd1, model.cl_alpha)
    packed[MODEL.net_weight] = model.net_weight
    packed[MODEL.buoyancy] = model.buoyancy
    packed[MODEL.damping:MODEL.damping + 3] = model.damping
    packed[MODEL.limit] = model.fin_moment_limit
    packed[MODEL.arm] = model.r_sp
    packed[MODEL.weight_arm:MODEL.weight_arm + 3] = model.weight_moment_arm
    packed[MODEL.heave_sign] = model.heave_fin_sign
    packed[MODEL.fins:MODEL.fins + 4] = (FIN_INPUTS.index(model.fin_input), model.fin_lift_scale,
                                         model.fin_position, model.fin_stall_angle)
    packed[MODEL.inverse:MODEL.inverse + 36] = model.inverse_mass.ravel()
    packed[MODEL.hull_reach] = model.hull_reach
    packed[MODEL.antenna:MODEL.antenna + 2] = model.antenna[[0, 2]]
    if model.semi_axes is not None:
        packed[MODEL.semi_axes:MODEL.semi_axes + 3] = model.semi_axes
    if model.hull_discs is not None:
        discs = model.hull_discs
        if len(discs) > CLEARANCE_DISCS:
            raise ValueError(f"a hull of {len(discs)} clearance discs is not allowed: "
                             f"at most {CLEARANCE_DISCS}")
        packed[MODEL.n_discs] = len(discs)
        packed[MODEL.discs:MODEL.discs + discs.size] = discs.ravel()
        packed[MODEL.disc_shares:MODEL.disc_shares + len(discs)] = model.disc_shares
    if model.strip is not None:
        x, masses, parts = model.strip
        if len(x) > MAX_SECTIONS:
            raise ValueError(f"parameter 'n_sections' = {len(x)} is not allowed: at most "
                             f"{MAX_SECTIONS}")
        packed[MODEL.n_sections] = len(x)
        packed[MODEL.sections:MODEL.sections + 4 * len(x)] = np.column_stack((x, masses)).ravel()
        packed[MODEL.section_added:MODEL.section_added + 3 * len(x)] = parts.ravel()
        packed[MODEL.section_shapes:MODEL.section_shapes + 3 * len(x)] = \
            model.strip_shapes.ravel()
    if model.surface_radiation is not None:
        n = len(model.surface_radiation.depths)
        packed[MODEL.n_depths] = n
        packed[MODEL.surface_depths:MODEL.surface_depths + n] = model.surface_radiation.depths
        for name, values in (("surface_fluid", model.surface_fluid),
                             ("surface_mass", model.surface_mass),
                             ("surface_damping", model.surface_damping)):
            start = getattr(MODEL, name)
            packed[start:start + 36 * n] = values.ravel()
        if model.surface_strip is not None:
            packed[MODEL.surface_sections:MODEL.surface_sections + 6 * n] = \
                model.surface_strip.ravel()
    return packed


def pack_table(vehicle):
    """A :class:`~uvwaves.vehicle.Vehicle` as the table its plant FMU carries
    (``kernel.abi.TABLE``): what the plant's parameters tune at
    initialization (``Vehicle.tuned``, in the kernel:
    ``kernel.vehicle.pack_tuned``), with the hull's strip model for every
    number of sections (none for a hull without cross-sections)."""
    hull = VehicleModel.from_vehicle(vehicle)
    table = np.zeros(TABLE.size)
    table[TABLE.mass], table[TABLE.rho] = vehicle.mass, vehicle.rho
    table[TABLE["center_of_mass"]] = vehicle.center_of_mass
    table[TABLE["inertia"]] = np.asarray(vehicle.inertia, dtype=float).ravel()
    table[TABLE["added_mass"]] = np.asarray(vehicle.added_mass, dtype=float).ravel()
    table[TABLE.displaced_mass] = vehicle.displaced_mass
    table[TABLE.follows_mass] = vehicle.displaced_mass == vehicle.mass
    table[TABLE.follows_density] = vehicle.displaced_mass == vehicle.rho * vehicle.hull.volume
    table[TABLE.volume] = vehicle.hull.volume
    table[TABLE.neutral] = vehicle.neutral_buoyancy
    table[TABLE.reference_area] = vehicle.reference_area
    table[TABLE.heave_sign] = vehicle.heave_fin_sign
    if vehicle.finless_damping is not None:
        table[TABLE.has_finless] = 1.0
        table[TABLE["finless_damping"]] = vehicle.finless_damping
    packed = pack_model(hull)
    for field in ("semi_axes", "hull_reach", "n_discs", "discs", "disc_shares", "n_depths",
                  "surface_depths", "surface_damping"):
        table[TABLE[field]] = packed[MODEL[field]]
    if vehicle.surface_radiation is not None:
        change = vehicle.surface_radiation.added_mass.ravel()
        table[TABLE.surface_added:TABLE.surface_added + len(change)] = change
    try:
        strips = [vehicle.hull.sections(n) for n in range(1, MAX_SECTIONS + 1)]
    except ValueError:   # a hull known by its tabulated properties: no cross-sections
        return table
    table[TABLE.has_sections] = 1.0
    table[TABLE.length] = vehicle.hull.length
    for n, strip in enumerate(strips, 1):
        start = TABLE.sections + table_sections(n)
        table[start:start + 4 * n] = np.concatenate(strip)
    return table


class FastPlant:
    """A vehicle model and seaway prepared for the compiled kernel.

    Parameters
    ----------
    model : uvwaves.dynamics.VehicleModel
    seaway : uvwaves.waves.Seaway
    reference : bool, optional
        Use the reference implementation instead of numba's kernel (which
        runs by default where numba is installed).
    kernels : optional
        A precompiled kernel library (``uvwaves_fmi.kernels.PrecompiledKernels``)
        for :meth:`outputs`, :meth:`step` and :meth:`native_step` instead of
        numba's (an FMU's, which then never imports numba).
    """

    def __init__(self, model, seaway, reference=False, kernels=None):
        self.reference_model, self.seaway = model, seaway
        n = seaway.n_waves
        waves = np.zeros((WAVE_ROWS, n))
        waves[0], waves[1] = seaway._kx, seaway._ky
        waves[2], waves[3], waves[4] = (seaway.absolute_frequency, seaway.phase,
                                        seaway.wavenumber)
        waves[6] = seaway.amplitude
        weights = np.vstack((seaway._coef_hc, seaway._coef_vs, seaway._coef_hs[:5],
                             seaway._coef_vc)) if n else np.zeros((WEIGHT_ROWS, 0))
        if not math.isinf(seaway.water_depth):   # else no bottom image (reflection 0)
            waves[5] = seaway._bottom_reflection
            weights = weights * seaway._finite_norm
        packed = pack_model(model)
        packed[MODEL.slope], packed[MODEL.crest] = seaway.steepest_slope, seaway.highest_crest
        packed[MODEL.water_depth] = seaway.water_depth
        packed[MODEL.current:MODEL.current + 5] = (*seaway.current[:2],
                                                   *seaway.current_change[:2],
                                                   seaway.current_shear_depth)
        if n:
            packed[MODEL.k_max] = float(np.max(seaway.wavenumber))
            # the fastest phase change: the absolute frequencies' (a current may turn one)
            packed[MODEL.omega_max] = float(np.max(np.abs(seaway.absolute_frequency)))
        self._take(packed, waves, np.ascontiguousarray(weights), kernels,
                   kernels is not None or (not reference and NUMBA))

    @classmethod
    def from_parameters(cls, parameters, table=None, t=0.0, values=None, references=None,
                        kernels=None):
        """A plant made from its parameters by the kernel's initialization, the
        one that makes a plant FMU's arrays in every case (the native library's
        compiled backend runs the same entry): ``parameters`` by name (of
        ``abi.PLANT``, already checked; a vehicle file's plant has no ellipsoid
        dimensions) and, for a vehicle file's plant, its ``table``
        (``pack_table``). The kernel runs as numba compiled it, as ``kernels``
        has it precompiled, or as plain Python where neither is there (a
        hundredth of a second); so does the plant's step.

        Returns ``(plant, state, outcome, report)``: the initial state [13],
        ``abi.INIT_OK`` or the ``INIT_`` outcome refusing the parameters, with
        what its message names (``abi.INITIALIZED``) in ``report``. The
        outputs at ``t`` go to ``values[references[STEP_INPUTS:]]`` (given)."""
        parameters = np.array([float(parameters.get(name, math.nan))
                               for name, _, _ in PLANT.fields])
        table = np.zeros(0) if table is None else np.ascontiguousarray(table, dtype=float)
        run = initialization if kernels is None else kernels
        n = int(run.n_components(parameters))
        plant = cls.__new__(cls)
        plant.reference_model = plant.seaway = None
        plant._take(np.zeros(MODEL.size), np.zeros((WAVE_ROWS, n)),
                    np.zeros((WEIGHT_ROWS, n)), kernels, True)
        if values is None:
            values = np.zeros(STEP_REFERENCES)
            references = np.arange(STEP_REFERENCES, dtype=np.int64)
        state, report = np.zeros(STATE_SIZE), np.zeros(INITIALIZED.size)
        outcome = run.initialize(float(t), parameters, table, state, values, references,
                                 plant.arrays, np.zeros(initialize_work(n)),
                                 np.zeros(GENERATOR_WORDS, dtype=np.uint64), report)
        return plant, state, int(outcome), report

    @staticmethod
    def refusal(outcome, report, parameters):
        """The message of :meth:`from_parameters`' ``outcome`` refusing
        ``parameters`` (by name), its ``report`` filled in, as the native
        library writes it (a parameter's value before the report's)."""
        reported = {name: float(report[i]) for i, (name, _, _) in enumerate(INITIALIZED.fields)}
        return INIT_MESSAGES[outcome].format(**{**reported, **parameters})

    @classmethod
    def from_arrays(cls, model, waves, coefficients, kernels=None):
        """A plant of the arrays another one made (an FMU state's), stepped by the kernel."""
        plant = cls.__new__(cls)
        plant.reference_model = plant.seaway = None
        plant._take(np.array(model, dtype=float),
                    np.array(waves, dtype=float).reshape(WAVE_ROWS, -1),
                    np.array(coefficients, dtype=float).reshape(WEIGHT_ROWS, -1), kernels, True)
        return plant

    def _take(self, model, waves, coefficients, kernels, by_kernel):
        """Hold the vehicle constants, the wave components and their weights,
        with the flow, phases and scratch a step needs; ``by_kernel``: stepped
        by the kernel rather than the reference."""
        self.kernels, self.compiled = kernels, by_kernel
        self.model, self.waves, self.coefficients = model, waves, coefficients
        n = waves.shape[1]
        # the flow where outputs() last looked, reused by advance(), and the phases
        # at its origin (see kernel.abi.FLOW)
        self._flow = np.full(FLOW.size, np.nan)
        self._phases = np.zeros((4, n))
        self._next_phases = np.zeros((4, n))
        self._work = np.zeros((4, n))
        self.scratch = np.zeros(STEP_SCRATCH.size)
        #: the arrays, as the kernels take them
        self.arrays = PlantArrays(self.model, self.waves, self.coefficients, self._flow,
                                  self._phases, self._work)

    def derivative(self, t, state, control):
        """The state derivative [13]."""
        state = np.asarray(state, dtype=float)
        if not self.compiled:
            return self.reference_model.derivative(t, state, self.seaway, tuple(control))
        out = np.empty(13)
        body.derivative(float(t), state, np.asarray(control, dtype=float), out, self.arrays)
        return out

    def derivative_in_flow(self, state, control, flow):
        """The state derivative [13] of the point model in a given flow at the CB
        instead of the seaway's: ``flow`` holds the inertial velocity [m/s] and
        local acceleration [m/s^2] (3 each), the gradient (xx, xy, yy, zz, xz,
        yz) [1/s] and the elevation [m], as ``kernel.seaway.sums`` gives them."""
        if self.model[MODEL.n_sections] > 0:
            raise ValueError("derivative_in_flow is the point model's: the strip model needs "
                             "the flow along the hull")
        out = np.empty(13)
        body.derivative_in_flow(np.asarray(state, dtype=float), np.asarray(control, dtype=float),
                                out, self.arrays, tuple(float(value) for value in flow), 0.0)
        return out

    def outputs(self, t, state):
        """The 19 plant outputs (``dynamics.OUTPUT_NAMES``) and, last, a number with the
        sign of the hull's immersion [m] (exact when it is not clearly positive)."""
        state = np.asarray(state, dtype=float)
        if not self.compiled:
            values = self.reference_model.outputs(state, self.seaway, t)
            return np.array([values[name] for name in OUTPUT_NAMES] + [
                self.reference_model.immersion(state, self.seaway, t)])
        out = np.empty(IMMERSION + 1)
        if self.kernels is None:
            body.look(float(t), state, out, self.arrays, True)
        else:   # the precompiled entry reports them all
            self.kernels.outputs(float(t), state, out, self.arrays)
        return out

    def continuous_derivative(self, t, state, values, references):
        """The state derivative [13] a Model Exchange host integrates, the
        inputs read from ``values[references[0:3]]`` as :meth:`step` reads
        them (``kernel.body.continuous_derivative``): ``(outcome, derivative)``
        with a ``STEP_*`` outcome."""
        out, unit = np.empty(13), np.empty(13)
        state = np.ascontiguousarray(state, dtype=float)
        kernel = body.continuous_derivative if self.kernels is None else \
            self.kernels.continuous_derivative
        return kernel(float(t), state, values, references, unit, out, self.arrays), out

    def observe(self, t, state, values, references):
        """The outputs at a Model Exchange host's state into
        ``values[references[STEP_INPUTS:]]`` as :meth:`step` writes them
        (``kernel.integrator.observe``, the quaternion normalized): the
        ``STEP_*`` outcome a step ending there would have. The normalized state
        and the outputs with the immersion are in :attr:`scratch`."""
        state = np.ascontiguousarray(state, dtype=float)
        kernel = integrator.observe if self.kernels is None else self.kernels.observe
        return kernel(float(t), state, values, references, self.scratch, self.arrays)

    def advance(self, t, state, step, substeps, control):
        """The state after ``substeps`` RK4 steps of ``step`` [s] from ``t``."""
        state = np.asarray(state, dtype=float)
        if not self.compiled:
            model, seaway, held = self.reference_model, self.seaway, tuple(control)
            for n in range(substeps):
                state = rk4_step(lambda time, s: model.derivative(time, s, seaway, held),
                                 t + n * step, state, step)
            return state
        if not np.array_equal(self._flow[_POINT:_POINT + 4], (state[0], state[1], state[2], t)):
            renew(state[0], state[1], state[2], float(t), self.arrays)
        control = np.asarray(control, dtype=float)
        rk = np.empty(RK_SCRATCH.size)
        integrator.advance(float(t), state, float(step), int(substeps), control, self.arrays, rk,
                           _law_arrays(None))
        return rk[:13].copy()

    def memory(self):
        """What the plant carries from step to step besides the state: the flow
        at the last point and the phases at its origin (see kernel.abi.FLOW), for
        an FMU state that continues bit for bit (:meth:`restore_memory`)."""
        return {"flow": self._flow.tolist(), "phases": self._phases.tolist()}

    def restore_memory(self, memory):
        """Take back what :meth:`memory` gave (in place: the native library
        holds these arrays' addresses)."""
        self._flow[:] = memory["flow"]
        self._phases[:] = memory["phases"]

    def step(self, t, t_end, state, step, substeps, values, references):
        """One communication step for an FMU: ``substeps`` RK4 steps of ``step``
        from ``t`` to ``t_end`` with the inputs read from ``values[references[0:3]]``.

        On success the state (a float array) moves on in place and the 19
        outputs go to ``values[references[STEP_INPUTS:]]``. Returns a ``STEP_*``
        outcome; on failure ``state`` and ``values`` are unchanged and
        :attr:`scratch` ``[13:33]`` holds the refused outputs (the immersion last).
        """
        if not self.compiled:
            return self._step_reference(t, t_end, state, step, substeps, values, references)
        kernel = integrator.step if self.kernels is None else self.kernels.step
        return kernel(t, t_end, step, substeps, state, values, references, self.scratch,
                      self.arrays, self._next_phases)

    def native_step(self, state, references):
        """:meth:`step` for a caller in C: the fields of ``kernel.abi``'s "step"
        descriptor this plant knows, ``function`` the address of the step
        entry and the addresses of the arrays (``state`` and ``references`` as
        given; ``values`` is the caller's), valid while this object and those
        arrays live. None without numba."""
        if not self.compiled:
            return None
        address = self.kernels.address("step") if self.kernels is not None else getattr(
            entries.cfunc("step"), "address", None)
        if address is None:
            return None
        arrays = {"state": state, "references": references, "scratch": self.scratch,
                  "model": self.model, "waves": self.waves, "coefficients": self.coefficients,
                  "flow": self._flow, "phases": self._phases, "next_phases": self._next_phases,
                  "work": self._work}
        return {"function": address, "n_waves": self.waves.shape[1],
                **{name: array.ctypes.data for name, array in arrays.items()}}

    def _step_reference(self, t, t_end, state, step, substeps, values, references):
        control = values[references[:3]]
        if not np.all(np.isfinite(control)):
            return STEP_BAD_INPUT
        new = self.advance(t, state, step, substeps, control)
        self.scratch[:13] = new
        if not np.all(np.isfinite(new)):
            return STEP_NOT_FINITE
        out = self.outputs(t_end, new)
        self.scratch[STEP_SCRATCH["outputs"]] = out
        if not np.all(np.isfinite(out)):
            return STEP_NOT_FINITE
        if out[IMMERSION] < 0.0:
            return STEP_OUT_OF_WATER
        bottom = self.reference_model.hull_bottom(new)
        if bottom >= self.seaway.water_depth:
            self.scratch[STEP_SCRATCH.bottom] = bottom
            return STEP_GROUNDED
        if not (abs(new[0]) <= POSITION_RANGE and abs(new[1]) <= POSITION_RANGE):
            return STEP_OUT_OF_RANGE
        state[:] = new
        values[references[STEP_INPUTS:]] = out[:N_OUTPUTS]
        return STEP_OK


def simulate_compiled(plant, law, state, start_time, step, n_steps, control, hold_steps,
                      record_every, check_surface, progress=None, chunk=2000):
    """A monolithic run on the compiled kernel (``uvwaves.simulate`` with
    ``reference=False``): ``plant`` a :class:`FastPlant`, ``law`` a control law
    :meth:`FastLaw.supports` (or None: ``control`` held), ``hold_steps`` 0 for
    continuous control. Returns ``(times, states, controls, outcome, step)``
    with the outcome of ``kernel.integrator.simulate``."""
    state = np.array(state, dtype=float)
    rows = n_steps // record_every + 3
    times, states, controls = np.empty(rows), np.empty((rows, 13)), np.empty((rows, 3))
    out = plant.outputs(start_time, state)
    arrays = _law_arrays(law)
    control = np.array(control, dtype=float)
    if law is not None:
        control[:] = law(*out[arrays.inputs])
    times[0], states[0], controls[0] = start_time, state, control
    recorded, outcome, k = 1, 0, 0
    schedule = (float(start_time), float(step), int(n_steps), int(hold_steps), int(record_every),
                bool(check_surface))
    for begin in range(0, n_steps, chunk):
        end = min(n_steps, begin + chunk)
        recorded, outcome, k = integrator.simulate(
            schedule, begin, end, state, control, arrays, plant.arrays, out,
            (times, states, controls), recorded)
        if outcome:
            break
        if progress is not None:
            progress(end, n_steps)
    plant._flow[_POINT:_POINT + 4] = np.nan   # the flow left behind is at no recorded point
    return times[:recorded], states[:recorded], controls[:recorded], outcome, k


def ensure_compiled(*parts):
    """Compile (or load from the cache) the kernels of ``parts`` - "plant"
    (the plant FMU's step), "laws" (the controller FMUs), "simulate"
    (:func:`uvwaves.simulate`); all by default - once per process, so that no
    FMU call pays for it later. A cache entry that fails to load is deleted
    and compiled again."""
    parts = [part for part in parts or _EXERCISES if part not in _compiled]
    if not NUMBA or not parts:
        return
    jit.load()   # numba and its target (a bad UVWAVES_CPU is the user's error, not the cache's)
    from .dynamics import VehicleModel, initial_state
    from .vehicle import VehicleParameters
    from .waves import Seaway
    model = VehicleModel.from_parameters(VehicleParameters())
    for part in parts:
        try:
            _EXERCISES[part](model, Seaway, initial_state)
        except Exception:   # a cache entry that does not load: compile afresh
            kernel_cache.clear()
            _EXERCISES[part](model, Seaway, initial_state)
        _compiled.append(part)
    kernel_cache.record()


def _exercise_plant(model, seaway_type, initial_state):
    # the FMU's path: its initialization, outputs, then fused steps (the rest loads when used)
    from .plant import plant_fields
    FastPlant.from_parameters({field.name: field.default for field in plant_fields()})
    plant = FastPlant(model, seaway_type.pierson_moskowitz(10.0, n_waves=2, seed=0))
    state = initial_state()
    plant.outputs(0.0, state)
    plant.step(0.0, 0.01, state, 0.01, 1, np.zeros(STEP_REFERENCES), np.arange(STEP_REFERENCES))
    entries.cfunc("step")


def _exercise_laws(model, seaway_type, initial_state):
    for entry in LAWS:
        law = entry.settings()
        FastLaw(law, np.arange(len(law.inputs) + 3)).update(np.ones(len(law.inputs) + 3))
    entries.cfunc("control")


def _exercise_simulate(model, seaway_type, initial_state):
    plant = FastPlant(model, seaway_type.pierson_moskowitz(10.0, n_waves=2, seed=0))
    for law in (None, *(entry.settings() for entry in LAWS)):
        for hold in (0, 1):
            simulate_compiled(plant, law, initial_state(), 0.0, 0.01, 2, (50.0, 0.0, 0.0), hold,
                              1, True)
    plant.derivative(0.0, initial_state(), (0.0, 0.0, 0.0))


_EXERCISES = {"plant": _exercise_plant, "laws": _exercise_laws, "simulate": _exercise_simulate}
_compiled = []
