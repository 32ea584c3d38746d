"""The compiled kernel's contract, stated once, as data.

Everything the Python side, numba's kernels and the FMUs' C library must
agree on is described here, and every other statement of it is generated:

* the packed arrays the kernels read and write (:class:`Layout`: named
  fields with sizes, offsets computed, so no two fields can overlap): the
  vehicle constants (:data:`MODEL`), the flow a plant carries from step to
  step (:data:`FLOW`), a step's scratch (:data:`STEP_SCRATCH`) and the RK4
  scratch (:data:`RK_SCRATCH`);
* the C entry points of the kernel (:data:`ENTRIES`: name, arguments and
  their kinds), from which come the numba C signatures
  (:func:`numba_signature`), the ctypes signatures (:func:`ctypes_arguments`)
  and the C prototypes and function-pointer types;
* the descriptors the FMU's Python half fills for the C library
  (:data:`DESCRIPTORS`: the plant's step and a controller's law), as ctypes
  structures (:func:`descriptor_type`) that C reads by field name;
* :mod:`uvwaves.kernel.abi_c` writes all of it in C (``kernel_abi.h``, the
  kernels' level picker); ``tests/test_kernel_abi.py`` compiles it and checks
  that C sees every size, offset and number Python does.

No numba here: the FMU's Python half and the build read it too.
"""

import ctypes

from ..dynamics import OUTPUT_NAMES, STATE_SIZE, STATES
from ..hull import CLEARANCE_DISCS, MAX_SECTIONS, NO_SECTIONS
from ..plant import MIN_MAX_STEP, plant_fields
from ..vehicle import HULL_PARAMETERS, VehicleParameters
from ..matrices import SINGULAR
from ..radiation import MAX_DEPTHS
from ..sensors import MEASURED, SENSED
from ..waves import SeawayParameters
from .levels import (CPU_LEVELS, CPU_VARIABLE, CpuLevelError, choose_level, level_features,
                     level_suffix)

__all__ = ["Layout", "Entry", "STATE_SIZE", "MAX_SECTIONS", "MIN_MAX_STEP", "MAX_SUBSTEPS", "CPU_LEVELS", "CPU_VARIABLE", "CpuLevelError", "level_suffix",
           "level_features", "choose_level", "STEP_OK", "STEP_BAD_INPUT", "STEP_NOT_FINITE",
           "STEP_OUT_OF_WATER", "STEP_GROUNDED", "FIN_INPUT_VARIABLES", "KERNELS_SUFFIXES", "PORTABLE_LEVEL", "STEP_OUT_OF_RANGE", "CONTINUOUS_MESSAGES", "STATE_VARIABLES", "DERIVATIVE_VARIABLES", "STATE_NOMINALS", "MODEL", "VEHICLE", "TABLE", "HULL_PARAMETERS", "table_sections", "parameter_layout", "SEAWAY", "FLOW", "STEP_SCRATCH", "SENSORS", "ACTUATORS",
           "RK_SCRATCH", "LAYOUTS", "ENTRIES", "DESCRIPTORS", "ctypes_arguments", "numba_signature", "descriptor_type"]


class Layout:
    """A flat float64 array of named fields, in order.

    ``fields`` is a sequence of ``(name, size, description)``; a field's
    offset is the sum of the sizes before it. ``layout.name`` is the offset of
    the field ``name`` and ``layout[name]`` its ``slice``; ``layout.size`` the
    whole length.
    """

    def __init__(self, name, description, fields):
        self.name, self.description = name, description
        self.fields = tuple(fields)
        self._offsets, offset = {}, 0
        for field, size, _ in self.fields:
            if field in self._offsets or not isinstance(size, int) or size < 0:
                raise ValueError(f"layout {name}: field {field!r} repeated or of size {size!r}")
            if hasattr(Layout, field) or field in ("name", "description", "fields", "size"):
                raise ValueError(f"layout {name}: field {field!r} is the name of an attribute "
                                 "of the layout itself")
            self._offsets[field] = (offset, size)
            offset += size
        self.size = offset

    def __getattr__(self, field):
        try:
            return self.__dict__["_offsets"][field][0]
        except KeyError:
            raise AttributeError(f"layout {self.__dict__.get('name')} has no field {field!r}") \
                from None

    def __getitem__(self, field):
        offset, size = self._offsets[field]
        return slice(offset, offset + size)

    def c_defines(self):
        """``#define`` lines of the offsets and the size, for C."""
        prefix = f"UVWAVES_{self.name.upper()}"
        lines = [f"/* {self.description} */"]
        lines += [f"#define {prefix}_{field.upper()} {self._offsets[field][0]}  /* {text} */"
                  for field, _, text in self.fields]
        return lines + [f"#define {prefix}_SIZE {self.size}"]


#: Most RK4 substeps one communication step may take (a step of h > this many
#: times max_step is refused): a few seconds of work, never an endless call.
MAX_SUBSTEPS = 1_000_000

#: The plant's outputs (dynamics.OUTPUT_NAMES): how many, and where the hull's
#: immersion (VehicleModel.immersion: its lowest point's depth below the
#: surface plane) follows them in an array of the outputs (body.look's; its
#: sign is the immersion's), as numbers the kernels take as constants.
N_OUTPUTS = len(OUTPUT_NAMES)
IMMERSION = N_OUTPUTS
#: The plant step's inputs (thrust and the fins') and its value references:
#: the inputs, then the outputs (STEP_VARIABLES).
STEP_INPUTS = 3
STEP_REFERENCES = STEP_INPUTS + N_OUTPUTS

#: Outcomes of the plant's step (the "step" entry; FastPlant.step): it succeeded;
#: an input was not finite; the new state or its outputs were not; all of the
#: hull left the water; it reached the sea bottom; it left the horizontal range
#: the wave phases keep their precision in (waves.POSITION_RANGE). Only
#: STEP_OK commits the step.
(STEP_OK, STEP_BAD_INPUT, STEP_NOT_FINITE, STEP_OUT_OF_WATER, STEP_GROUNDED,
 STEP_OUT_OF_RANGE) = range(6)
#: The rate [1/s] at which the Model Exchange derivative ("derivative" entry)
#: pulls the quaternion back to the unit sphere: slow beside the vehicle's
#: modes, so that it adds no stiffness, and fast beside a run's drift.
QUATERNION_PULL = 1.0

MODEL = Layout("model", "the vehicle constants, packed by fastpath.pack_model", (
    ("fluid", 36, "M_f + Mbar, 6 x 6 row-major"),
    ("body", 36, "M_b - Mbar, 6 x 6"),
    ("inverse", 36, "(M_b + M_f)^-1, 6 x 6"),
    ("semi_axes", 3, "ellipsoid semi-axes a, b, c [m]"),
    ("slope", 1, "sum of A k over the wave components: the steepest surface slope"),
    ("crest", 1, "sum of A over the wave components: the highest crest [m]"),
    ("k_max", 1, "largest wavenumber of the components [1/m]"),
    ("omega_max", 1, "largest frequency of the components [rad/s]"),
    ("water_depth", 1, "the sea bottom's depth [m] (inf: deep water)"),
    ("current", 5, "the current: its velocity at the surface (North, East) [m/s], the change "
                   "to its bottom value (North, East) [m/s], the depth of that change [m] (0: "
                   "uniform)"),
    ("hull_reach", 1, "no hull point is farther from the CB [m]"),
    ("antenna", 2, "the GPS antenna's point: body x and z from the CB [m]"),
    ("drag", 4, "1/2 rho S, cd0, cd1, cl_alpha"),
    ("net_weight", 1, "weight minus the whole hull's buoyancy [N]"),
    ("buoyancy", 1, "the whole hull's buoyancy [N] (at the surface: its wetted part's)"),
    ("damping", 3, "roll, pitch, yaw [N m s]"),
    ("limit", 1, "fin moment limit [N m]"),
    ("arm", 1, "stern-plane arm r_sp [m]"),
    ("weight_arm", 3, "m g r_cm [N m]"),
    ("heave_sign", 1, "sign of the heave fin force (eq. 9)"),
    ("fins", 4, "the fin input (0 moments, 1 angles), then the fins' rho S C_L_alpha / 2 "
                "[kg/m], position x_f [m] and stall angle [rad] (uvwaves.fins)"),
    ("n_discs", 1, "number of clearance discs (0: the ellipsoid of semi_axes)"),
    ("discs", 4 * CLEARANCE_DISCS, "the discs: centre x, y, z and radius each [m]"),
    ("disc_shares", CLEARANCE_DISCS, "each disc's share of the hull's volume "
                                     "(hydrostatics.disc_shares)"),
    ("n_sections", 1, "strip-model sections (0: the point model)"),
    ("sections", 4 * MAX_SECTIONS, "x, then the masses along b1, b2, b3 of each section"),
    ("section_added", 3 * MAX_SECTIONS, "the added-mass part of each section's masses "
                                        "along b1, b2, b3"),
    ("section_shapes", 3 * MAX_SECTIONS, "each section's share of the volume and its mean "
                                         "half-width and half-height [m] "
                                         "(hydrostatics.section_shapes)"),
    ("n_depths", 1, "depths of the near-surface table (0: none; uvwaves.radiation)"),
    ("surface_depths", MAX_DEPTHS, "its submergences: the CB's depth below the surface [m]"),
    ("surface_fluid", 36 * MAX_DEPTHS, "M_f + Mbar at each, 6 x 6 row-major"),
    ("surface_mass", 36 * MAX_DEPTHS, "M_b + M_f at each"),
    ("surface_damping", 36 * MAX_DEPTHS, "the radiation damping B at each"),
    ("surface_sections", 6 * MAX_DEPTHS, "the strip sections' added-mass coefficients "
                                         "alpha, beta along b1, b2, b3 at each "
                                         "(VehicleModel.surface_sections)"),
    ("surface_scratch", 144, "not a constant: the derivative's scratch near the surface, the "
                             "interpolated M_b + M_f, its inverse and the inversion's work"),
))

def parameter_layout(name, description, fields, extra=()):
    """A layout of parameters, one value each, from their descriptions
    (``dataclasses.Field`` of :func:`uvwaves.validation.parameter`: the
    parameter sets of :mod:`uvwaves.plant`), then ``extra`` fields."""
    return Layout(name, description, (
        *((field.name, 1, f"{field.metadata['description']} [{field.metadata['unit']}]")
          for field in fields), *extra))


VEHICLE = parameter_layout("vehicle", "the paper's ellipsoid vehicle's parameters "
                           "(plant.VehicleParameters)", plant_fields((VehicleParameters,)))



def table_sections(n):
    """Where TABLE's strip model in ``n`` sections starts, from TABLE.sections:
    its sections' centroids x [m], volumes [m^3], sway and heave integrals
    [m^3] (``hull.sections(n)``), n values each."""
    return 2 * n * (n - 1)


TABLE = Layout("table", "a vehicle file's vehicle, packed by the build (fastpath.pack_table) for "
               "the plant's parameters to tune at initialization (kernel.vehicle.pack_tuned)", (
    ("mass", 1, "the file's mass [kg]"),
    ("rho", 1, "the file's water density [kg/m^3]"),
    ("center_of_mass", 3, "r_cm from the CB [m]; the plant's r_cm replaces its z"),
    ("inertia", 9, "about the CB at the file's mass [kg m^2], 3 x 3"),
    ("added_mass", 36, "M_f at the file's density, 6 x 6"),
    ("displaced_mass", 1, "the mass in Mbar [kg]"),
    ("follows_mass", 1, "1: Mbar holds m, and follows a new mass (Vehicle.tuned)"),
    ("follows_density", 1, "1: Mbar holds rho V, and follows a new density"),
    ("volume", 1, "the hull's volume V [m^3]"),
    ("neutral", 1, "1: buoyancy equal to weight; 0: rho V g"),
    ("reference_area", 1, "the lift and drag reference area S [m^2]"),
    ("heave_sign", 1, "sign of the heave fin force (eq. 9)"),
    ("has_finless", 1, "1: finless_damping replaces the damping when the fins take angles"),
    ("finless_damping", 3, "roll, pitch, yaw without the fins' share [N m s]"),
    ("semi_axes", 3, "an ellipsoid hull's semi-axes [m] (n_discs 0)"),
    ("hull_reach", 1, "no hull point is farther from the CB [m]"),
    ("n_discs", 1, "number of clearance discs (0: the ellipsoid of semi_axes)"),
    ("discs", 4 * CLEARANCE_DISCS, "the discs: centre x, y, z and radius each [m]"),
    ("disc_shares", CLEARANCE_DISCS, "each disc's share of the hull's volume "
                                     "(hydrostatics.disc_shares)"),
    ("has_sections", 1, "1: the hull has cross-sections, so the strip model is allowed"),
    ("length", 1, "the hull's length along b1, which its sections divide [m]"),
    ("sections", table_sections(MAX_SECTIONS + 1), "the hull in n = 1 ... MAX_SECTIONS "
                                                     "sections (table_sections)"),
    ("n_depths", 1, "depths of the near-surface table (0: none; uvwaves.radiation)"),
    ("surface_depths", MAX_DEPTHS, "its submergences [m]"),
    ("surface_added", 36 * MAX_DEPTHS, "the added mass's change from M_f at each, at the file's "
                                       "density, 6 x 6"),
    ("surface_damping", 36 * MAX_DEPTHS, "the radiation damping B at each, at that density"),
))

#: A seaway's parameters (its gravity is the vehicle's ``g``).
SEAWAY = parameter_layout("seaway", "a plant's seaway parameters (waves.SeawayParameters), then "
                          "the gravity", plant_fields((SeawayParameters,)),
                          (VEHICLE.fields[VEHICLE.g],))

#: Rows of a plant's ``waves``: kx, ky, omega, phase, k, bottom reflection (0
#: in deep water), amplitude.
WAVE_ROWS = 7
#: Rows of its ``coefficients``: the weights of Seaway._precompute for vx, vy
#: (hc), vz (vs), ax, ay, gxx, gxy, gyy (hs), az, gxz, gyz (vc), times the
#: finite-depth norm.
WEIGHT_ROWS = 11
#: Points of the grid the spreading's inverse CDF is tabulated on (waves._sample_spreading).
SPREADING_GRID = 8193
#: Words of a random generator's array (kernel.random): state (high, low), increment (high, low).
GENERATOR_WORDS = 4
#: Scratch of the vehicle's packing (kernel.vehicle: pack_ellipsoid, pack_tuned) [values].
VEHICLE_WORK = 144 + 4 * MAX_SECTIONS + 64


def initialize_work(n_waves):
    """Scratch of the plant's initialization for ``n_waves`` components [values]."""
    return SEAWAY.size + VEHICLE.size + VEHICLE_WORK + n_waves + 2 * SPREADING_GRID


#: The plant FMU's parameters the compiled initialization reads, by their FMU
#: variables' names (plant.PLANT_PARAMETERS'); the native library fills it by
#: name from the FMU's variables.
PLANT = parameter_layout("plant", "the plant FMU's parameters (plant.PLANT_PARAMETERS)",
                         plant_fields())

#: What the compiled initialization reports back besides the arrays
#: ("initialize" entry): the wave components made, and the numbers a refusal's
#: message names (see MESSAGES).
INITIALIZED = Layout("initialized", "what the plant's initialization reports", (
    ("n_waves", 1, "the wave components made"),
    ("half_draft", 1, "draft / 2 [m]"),
    ("omega", 1, "the first frequency whose component is not finite [rad/s]"),
    ("height", 1, "how far the hull starts above the free surface [m]"),
    ("bottom", 1, "depth of the hull's lowest point at the start [m]"),
))

#: Outcomes of the plant's initialization ("initialize" entry): it succeeded;
#: the centre of mass lies outside the hull; omega_min >= omega_max; the
#: spectrum is not finite on the band; the hull starts all above the surface
#: or below the sea bottom; the mass matrix is singular; the strip model is asked
#: of a hull with no cross-sections (a vehicle file's mesh hull).
(INIT_OK, INIT_MASS_OUTSIDE, INIT_BAND, INIT_SPECTRUM, INIT_ABOVE_SURFACE, INIT_BELOW_BOTTOM,
 INIT_SINGULAR, INIT_NO_SECTIONS) = range(8)
#: The outcomes that refuse the start alone: the plant's arrays are made by then.
INIT_START_REFUSALS = (INIT_ABOVE_SURFACE, INIT_BELOW_BOTTOM)

_REFUSED = "doStep from t = {t!r} s to {t_end!r} s refused: "
_WHERE = "at x = {x:.3f} m, y = {y:.3f} m"
#: The plant's messages beyond a parameter's own checks, as templates both
#: Python (``str.format``) and the native library (its own renderer) fill:
#: ``{name!r}`` a number as Python's repr writes it, ``{name:.Ng}``,
#: ``{name:.Nf}`` and ``{name:g}`` printf's, ``{name}`` a text or a whole
#: number. The names are the FMU's parameters, INITIALIZED's fields and, in a
#: step's, ``t``, ``t_end``, ``step``, ``x``, ``y`` and the others shown.
#: Initialization: by INIT_ outcome.
INIT_MESSAGES = {
    INIT_MASS_OUTSIDE: "parameter 'r_cm' = {r_cm!r} is not allowed: the CM must lie inside the "
                       "hull, |r_cm| < draft/2 = {half_draft!r}",
    INIT_BAND: "parameter 'omega_min' = {omega_min!r} is not allowed: must be < omega_max = "
               "{omega_max!r}",
    INIT_SPECTRUM: "parameter 'omega_min' = {omega_min!r} is not allowed with omega_max = "
                   "{omega_max!r} and g = {g!r}: the spectrum or its components are not finite "
                   "at omega = {omega:.6g} rad/s",
    INIT_ABOVE_SURFACE: "parameter 'z0' = {z0!r} is not allowed: all of the hull starts above "
                        "the free surface (its lowest point {height:.3g} m above it)",
    INIT_BELOW_BOTTOM: "parameter 'water_depth' = {water_depth!r} is not allowed: the hull "
                       "starts with its lowest point {bottom:.4g} m deep, so the water must be "
                       "deeper than that (or 0 for deep water)",
    INIT_SINGULAR: SINGULAR,
    INIT_NO_SECTIONS: NO_SECTIONS,
}
#: What a state refused by the co-simulation's step has (a STEP_ outcome's reason).
_REFUSALS = {
    STEP_NOT_FINITE: "the state became non-finite",
    STEP_OUT_OF_WATER: "the vehicle left the water (all of the hull above the free surface, its "
                       "lowest point {height:.3g} m above it " + _WHERE + ")",
    STEP_GROUNDED: "the hull hit the sea bottom (its lowest point {bottom:.4g} m deep, "
                   "water_depth = {water_depth!r} m, " + _WHERE + ")",
    STEP_OUT_OF_RANGE: "the vehicle left the {range:g} m around the origin in which the wave "
                       "phases keep their precision (" + _WHERE + ")",
}
#: A refused step: by STEP_ outcome.
STEP_MESSAGES = {
    STEP_BAD_INPUT: "doStep at t = {t!r} s refused: input {listing} is not finite",
    **{outcome: _REFUSED + reason for outcome, reason in _REFUSALS.items()},
}
#: A Model Exchange host's integration that reached a state the co-simulation
#: refuses (the "observe" entry's outcome; the host is told to stop), or whose
#: inputs are not finite: by STEP_ outcome.
CONTINUOUS_MESSAGES = {
    STEP_BAD_INPUT: "at t = {t!r} s input {listing} is not finite",
    **{outcome: "the integration stops at t = {t!r} s: " + reason
       for outcome, reason in _REFUSALS.items()},
}
#: A step refused for its size: not > 0 (every FMU), or too many substeps (the plant's).
STEP_SIZE_MESSAGE = "doStep at t = {t!r} s refused: step size {step!r} must be > 0"
SUBSTEPS_MESSAGE = ("doStep at t = {t!r} s refused: a step of {step!r} s would take {substeps} "
                    "substeps of max_step = {max_step!r} s; at most {max_substeps} are allowed "
                    "(take shorter steps or raise max_step)")
#: The line an FMU logs at instantiation on its precompiled kernel: {level}, {how}
#: (one of the two after it), {runner} ("without Python" from the native library).
KERNEL_CHOICE = "kernel: precompiled for {level} ({how}){runner}"
KERNEL_FORCED, KERNEL_BEST = f"forced by {CPU_VARIABLE}", "the best level this CPU runs"


FLOW = Layout("flow", "what a plant carries from step to step: the flow at a point, the point, "
              "and the origin at which its phases are exact (NaN: none yet)", (
    ("values", 13, "velocity, acceleration, gradient (xx xy yy zz xz yz), elevation"),
    ("point", 4, "x, y, z, t of the flow values"),
    ("origin", 4, "x, y, z, t of the exact phases"),
))

RK_SCRATCH = Layout("rk", "the RK4 scratch of integrator.advance", (
    ("state", 13, "the state, on return the new one"),
    ("k1", 13, "stage derivatives"), ("k2", 13, ""), ("k3", 13, ""), ("k4", 13, ""),
    ("stage", 13, "a stage's point"),
    ("outputs", N_OUTPUTS, "the plant's outputs a law reads from"),
    ("commands", 3, "the law's commands"),
))

STEP_SCRATCH = Layout("scratch", "a plant step's scratch (FastPlant.scratch)", (
    ("state", 13, "the new state"),
    ("outputs", IMMERSION + 1, "its outputs, the hull's immersion last"),
    ("bottom", 1, "depth of the hull's lowest point in the new state, when it grounded [m]"),
    ("flow", 13, "the flow at the new point"),
    ("inputs", 3, "thrust and the fin moments held over the step"),
    ("rk", RK_SCRATCH.size, "the RK4 scratch"),
))


SENSORS = Layout("sensors", "the Sensors FMU's state (kernel.sensors), besides its generator", (
    ("time", 1, "the present communication point [s]"),
    ("last", 1, "the point the depth lag's value is of [s]"),
    ("ready", 1, "1 once the lag has a value (0: it takes the first depth as it is)"),
    ("lag", 1, "the depth lag's value there [m]"),
    ("bias", 3, "the body-rate biases at the present point [rad/s]"),
    ("origin", 1, "the first communication point: the sensors sample at origin + k / rate [s]"),
    ("count", 4, "each sensor's next sample k: depth, IMU, DVL, GPS"),
    ("due", 4, "1 where the present point takes a new sample, per sensor"),
    ("noise", len(SENSED), "the noise drawn for the present point's samples, SENSED order"),
    ("held", len(MEASURED), "the last samples, MEASURED order"),
))


ACTUATORS = Layout("actuators", "the Actuators FMU's state (kernel.actuators)", (
    ("angles", 2, "the stern planes' and the rudder's angles [rad]"),
    ("thrust", 1, "the propeller's thrust [N]"),
))


#: Every layout of the contract, in the header's order.
LAYOUTS = (MODEL, VEHICLE, TABLE, SEAWAY, PLANT, INITIALIZED, FLOW, RK_SCRATCH, STEP_SCRATCH,
           SENSORS, ACTUATORS)


class Entry:
    """A C entry point of the kernel: ``int64 uvwaves_<name>(arguments)``.

    ``arguments`` is a sequence of ``(name, kind)`` with the kinds ``real``
    (double), ``integer`` (int64), ``reals`` (double *), ``integers``
    (int64 *) and ``words`` (uint64 *).
    """

    C_TYPES = {"real": "double", "integer": "int64_t", "reals": "double *",
               "integers": "int64_t *", "words": "uint64_t *"}

    def __init__(self, name, description, arguments):
        self.name, self.description = name, description
        self.arguments = tuple(arguments)

    @property
    def kinds(self):
        return tuple(kind for _, kind in self.arguments)

    def c_parameters(self):
        return ", ".join(f"{self.C_TYPES[kind]}{'' if kind.endswith('s') else ' '}{name}"
                         for name, kind in self.arguments)


#: What every Sensors (and Actuators) entry takes after its times: the
#: parameters (sensors.SensorSettings' or actuators.ActuatorSettings' fields in
#: order), the state (SENSORS, ACTUATORS), the generator, the FMU's values and
#: the value references of its inputs then outputs.
_SENSOR_ARGUMENTS = (("settings", "reals"), ("n_settings", "integer"), ("state", "reals"),
           ("generator", "words"), ("values", "reals"), ("n_values", "integer"),
           ("references", "integers"))

ENTRIES = {entry.name: entry for entry in (
    Entry("step", "one communication step of the plant (FastPlant.step); 0 or a STEP_ outcome",
          (("t", "real"), ("t_end", "real"), ("step_size", "real"), ("substeps", "integer"),
           ("state", "reals"), ("values", "reals"), ("n_values", "integer"),
           ("references", "integers"), ("scratch", "reals"), ("model", "reals"),
           ("waves", "reals"), ("n_waves", "integer"), ("coefficients", "reals"),
           ("flow", "reals"), ("phases", "reals"), ("next_phases", "reals"),
           ("work", "reals"))),
    Entry("control", "a controller's outputs (FastLaw.update); 1 for a non-finite input",
          (("law", "integer"), ("gains", "reals"), ("n_gains", "integer"), ("values", "reals"),
           ("n_values", "integer"), ("references", "integers"), ("n_inputs", "integer"))),
    Entry("initialize", "the plant's arrays, initial state and outputs from its parameters "
          "and its vehicle table (TABLE; none, n_table 0: the paper's ellipsoid) "
          "(kernel.initialization); 0 or an INIT_ outcome",
          (("t", "real"), ("parameters", "reals"), ("table", "reals"), ("n_table", "integer"),
           ("state", "reals"), ("values", "reals"),
           ("n_values", "integer"), ("references", "integers"), ("model", "reals"),
           ("waves", "reals"), ("capacity", "integer"), ("coefficients", "reals"),
           ("flow", "reals"), ("phases", "reals"), ("work", "reals"), ("generator", "words"),
           ("report", "reals"))),
    Entry("components", "how many wave components the plant's parameters (PLANT) make",
          (("parameters", "reals"),)),
    Entry("actuators_start", "the Actuators FMU's state at rest (kernel.actuators.start); 0",
          (("t", "real"),) + _SENSOR_ARGUMENTS),
    Entry("actuators_update", "the Actuators FMU's outputs (kernel.actuators.update); 0",
          _SENSOR_ARGUMENTS),
    Entry("actuators_step", "the Actuators FMU's step (kernel.actuators.step); 0 or "
          "STEP_BAD_INPUT", (("t", "real"), ("step_size", "real")) + _SENSOR_ARGUMENTS),
    Entry("sensors_start", "the Sensors FMU's state and first samples (kernel.sensors.start); 0",
          (("t", "real"),) + _SENSOR_ARGUMENTS),
    Entry("sensors_update", "the Sensors FMU's outputs for its inputs (kernel.sensors.update); "
          "1 for a non-finite input", _SENSOR_ARGUMENTS),
    Entry("sensors_step", "the Sensors FMU's step (kernel.sensors.step); 0 or STEP_BAD_INPUT",
          (("t", "real"), ("step_size", "real")) + _SENSOR_ARGUMENTS),
    Entry("derivative", "the plant's state derivative as a Model Exchange host integrates it "
          "(kernel.body.continuous_derivative); 0 or a STEP_ outcome",
          (("t", "real"), ("state", "reals"), ("values", "reals"), ("n_values", "integer"),
           ("references", "integers"), ("unit", "reals"), ("out", "reals"), ("model", "reals"),
           ("waves", "reals"), ("n_waves", "integer"), ("coefficients", "reals"),
           ("flow", "reals"), ("phases", "reals"), ("work", "reals"))),
    Entry("observe", "the plant's outputs at a Model Exchange host's state, into values as a "
          "step writes them (kernel.integrator.observe); 0 or the STEP_ outcome of a step "
          "ending there", (("t", "real"), ("state", "reals"), ("values", "reals"),
                           ("n_values", "integer"), ("references", "integers"),
                           ("scratch", "reals"), ("model", "reals"), ("waves", "reals"),
                           ("n_waves", "integer"), ("coefficients", "reals"), ("flow", "reals"),
                           ("phases", "reals"), ("work", "reals"))),
    Entry("outputs", "the plant's outputs at a point (FastPlant.outputs); 0",
          (("t", "real"), ("state", "reals"), ("out", "reals"), ("model", "reals"),
           ("waves", "reals"), ("n_waves", "integer"), ("coefficients", "reals"),
           ("flow", "reals"), ("phases", "reals"))),
)}

_CTYPES = {"real": ctypes.c_double, "integer": ctypes.c_int64, "reals": ctypes.c_void_p,
           "integers": ctypes.c_void_p, "words": ctypes.c_void_p}


def ctypes_arguments(name):
    """The ctypes argument types of the entry ``name``."""
    return tuple(_CTYPES[kind] for kind in ENTRIES[name].kinds)


def numba_signature(name, types):
    """The numba C signature of the entry ``name`` (``types``: ``numba.types``)."""
    kinds = {"real": types.float64, "integer": types.int64,
             "reals": types.CPointer(types.float64), "integers": types.CPointer(types.int64),
             "words": types.CPointer(types.uint64)}
    return types.int64(*[kinds[kind] for kind in ENTRIES[name].kinds])


#: What the FMU's Python half hands the C library so that it calls a kernel
#: itself: descriptor name -> (C type name, fields (name, kind, description)).
#: ``function`` is the address of the entry named.
DESCRIPTORS = {
    "step": ("StepDescriptor", (
        ("function", "step", "the plant's step entry (NULL: step through Python)"),
        ("state", "reals", "the state [13]"),
        ("references", "integers", "value references of the inputs, then of the outputs"),
        ("scratch", "reals", "the step's scratch"),
        ("model", "reals", "the packed vehicle constants"),
        ("waves", "reals", "the wave components"),
        ("n_waves", "integer", "their number"),
        ("coefficients", "reals", "their weights"),
        ("flow", "reals", "the flow carried from step to step"),
        ("phases", "reals", "the phases at its origin"),
        ("next_phases", "reals", "the phases at a new origin"),
        ("work", "reals", "the phases at a point"),
        ("clock", "reals", "the slave's own end of the last step [1]"),
        ("max_step", "real", "largest RK4 substep [s]"),
        ("max_substeps", "real", "more substeps per step: Python refuses the step"),
    )),
    "control": ("LawDescriptor", (
        ("function", "control", "the law entry (NULL: outputs through Python)"),
        ("law", "integer", "the law's number"),
        ("gains", "reals", "its gains"),
        ("n_gains", "integer", "their number"),
        ("references", "integers", "value references of the inputs, then of the commands"),
        ("n_inputs", "integer", "the number of inputs"),
    )),
    # The FMU's model file (resources/uvwaves_model.bin, written by the build):
    # what the native library needs to run the FMU with no Python: a ModelRecord,
    # then n_variables VariableRecords (by value reference), n_allowed
    # AllowedRecords (the parameters' checks, in order) and, for the plant of a
    # vehicle file, its TABLE (n_table doubles).
    "model": ("ModelRecord", (
        ("magic", "integer", "MODEL_MAGIC"),
        ("kind", "integer", "MODEL_PLANT, MODEL_LAW, MODEL_SENSORS, MODEL_ACTUATORS or MODEL_EMPTY"),
        ("law", "integer", "a controller's law number (control.LawNumber)"),
        ("n_variables", "integer", "variable records that follow"),
        ("n_allowed", "integer", "check records after them"),
        ("n_table", "integer", "values of the plant's vehicle table after them (TABLE.size; 0: "
                               "the paper's ellipsoid, made from its parameters)"),
        ("guid", "text:64", "the FMU's GUID (instantiation token)"),
    )),
    "variable": ("VariableRecord", (
        ("type", "integer", "a VARIABLE_TYPES code"),
        ("causality", "integer", "a CAUSALITIES code"),
        ("start", "real", "the start value (NaN: none)"),
        ("name", "text:64", "the variable's name"),
    )),
    "allowed": ("AllowedRecord", (
        ("reference", "integer", "the parameter's value reference"),
        ("kind", "integer", "ALLOWED_REAL, ALLOWED_INTEGER or ALLOWED_CHOICE"),
        ("above", "integer", "1: strictly above low"),
        ("low", "real", "the least value"),
        ("high", "real", "the greatest value"),
        ("when", "integer", "the value reference it depends on (-1: none)"),
        ("n_when", "integer", "how many of when_values"),
        ("when_values", "real:4", "the values of ``when`` for which it applies"),
        ("n_choices", "integer", "how many of choices"),
        ("choices", "real:8", "the values allowed (ALLOWED_CHOICE)"),
        ("text", "text:256", "what is allowed, for the message"),
    )),
}
#: The environment variables that choose how an FMU runs: "0" switches its
#: precompiled kernel off (numba's, in the Python slave); "1" asks for its
#: Python slave (still on the precompiled kernel) where the native library
#: would run it alone.
PRECOMPILED_VARIABLE, PYTHON_SLAVE_VARIABLE = "UVWAVES_PRECOMPILED", "UVWAVES_PYTHON_SLAVE"
#: The FMU files the native library reads from the resources folder: the
#: kernel library (the platform's suffix added) and the model file.
KERNELS_LIBRARY, MODEL_FILE = "uvwaves_kernels", "uvwaves_model.bin"
#: The kernel library's file name after KERNELS_LIBRARY, per platform the native
#: library is built for: no two architectures share a resource file.
KERNELS_SUFFIXES = {"linux": ".so", "windows": ".dll", "linux-aarch64": "-aarch64.so"}
#: The kernel's one level on a platform without x86-64 levels (aarch64: its
#: baseline, ARMv8-A): numba's IR made for no CPU in particular, emitted for it.
PORTABLE_LEVEL = "generic"
#: The plant's variables its step reads and writes (the "step" entry's
#: references), in order: the inputs, then the outputs.
STEP_VARIABLES = ("thrust", "fin_pitch_moment", "fin_yaw_moment", *OUTPUT_NAMES)
assert len(STEP_VARIABLES) == STEP_REFERENCES
#: The plant's fin inputs for each value of its ``fin_input`` parameter (the
#: step reads them in place of STEP_VARIABLES' second and third): the moments
#: (0), or the fin angles (1).
FIN_INPUT_VARIABLES = (("fin_pitch_moment", "fin_yaw_moment"), ("stern_plane_angle", "rudder_angle"))
#: The model file's first word, and its kinds of FMU.
MODEL_MAGIC = 0x3130_4C44_4F4D_5655   # "UVMODL01"
#: MODEL_EMPTY is the benchmarks' FMU with no model (outputs 0, a step that
#: only checks its inputs): the floor of a compiled FMU's cost.
MODEL_PLANT, MODEL_LAW, MODEL_SENSORS, MODEL_ACTUATORS, MODEL_EMPTY = 1, 2, 3, 4, 5
#: The codes of a variable's type and causality in the native library's
#: layout (per value reference; the model file's VariableRecord): FMI 3.0's
#: independent time is a variable of its own type and causality, and a
#: tunable parameter (one that may be set between steps) one of its own
#: causality.
VARIABLE_TYPES = {"Real": "R", "Integer": "I", "time": "T"}
CAUSALITIES = {"parameter": "p", "tunable": "t", "input": "i", "output": "o",
               "independent": "x", "local": "l"}
#: The plant's continuous states as a Model Exchange host reads them (the
#: state vector's order, dynamics.STATES), their derivatives' variables and
#: their nominal values.
STATE_VARIABLES = tuple(name for name, _, _, _ in STATES)
DERIVATIVE_VARIABLES = tuple(f"der({name})" for name in STATE_VARIABLES)
STATE_NOMINALS = tuple(nominal for _, _, nominal, _ in STATES)
#: Kinds of AllowedRecord (validation.Allowed's "real", "integer", "choice").
ALLOWED_KINDS = {"real": 0, "integer": 1, "choice": 2}


def _field_ctype(kind):
    if kind in ENTRIES:
        return ctypes.c_void_p
    if ":" in kind:   # an array in the structure: text:N (chars) or real:N
        element, count = kind.split(":")
        return (ctypes.c_char if element == "text" else ctypes.c_double) * int(count)
    return _CTYPES[kind]


_descriptor_types = {}


def descriptor_type(name):
    """The ctypes Structure of the descriptor ``name`` (made once)."""
    if name not in _descriptor_types:
        type_name, fields = DESCRIPTORS[name]
        _descriptor_types[name] = type(type_name, (ctypes.Structure,), {
            "_fields_": [(field, _field_ctype(kind)) for field, kind, _ in fields]})
    return _descriptor_types[name]
