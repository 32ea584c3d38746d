"""The plant FMU's initialization in the kernel: its arrays from its parameters.

What the plant FMU's Python slave does at the end of initialization
(``fmu_src/underwater_vehicle.py``: the vehicle model, the seaway, the
initial state and outputs, and the checks that need them), in compiled
code, so that the native library initializes a plant with no interpreter in
the process: for the paper's ellipsoid from its parameters
(:func:`.vehicle.pack_ellipsoid`), for a vehicle file's plant from the table
its build packed (``abi.TABLE``), tuned by them (:func:`.vehicle.pack_tuned`). The parameters arrive checked one by
one (``Variable.allowed``: the native library makes those checks); what
is checked here needs several of them or the model: the CM inside the hull,
the frequency band, a finite spectrum, the hull between the surface and the
sea bottom at the start, a hull with cross-sections for the strip model (the codes ``abi.INIT_*``, their messages
``abi.INIT_MESSAGES``).

Every array is Python's to the last bit (:mod:`.vehicle`, :mod:`.synthesis`;
a test holds them to it), so the plant steps as the Python one does.
"""

import math

from . import compiled
from .abi import (IMMERSION, FLOW, INIT_ABOVE_SURFACE, INIT_BAND, INIT_BELOW_BOTTOM,
                  INIT_MASS_OUTSIDE, INIT_NO_SECTIONS, INIT_OK, INIT_SINGULAR, INIT_SPECTRUM, INITIALIZED, MODEL,
                  N_OUTPUTS, PLANT, SEAWAY, SPREADING_GRID, STEP_INPUTS, TABLE, VEHICLE,
                  VEHICLE_WORK)
from .body import hull_bottom, look, rotation
from .synthesis import n_components as synthesis_components, synthesize
from .vehicle import pack_ellipsoid, pack_tuned
from ..waves import CALM, REGULAR

__all__ = ["initialize", "n_components"]

# where each SEAWAY and VEHICLE field sits in PLANT, as numbers numba takes as constants
_SEAWAY_FIELDS = tuple(getattr(PLANT, name) for name, _, _ in SEAWAY.fields)
_VEHICLE_FIELDS = tuple(getattr(PLANT, name) for name, _, _ in VEHICLE.fields)
_START = tuple(getattr(PLANT, name) for name in ("x0", "y0", "z0", "phi0", "theta0", "psi0",
                                                   "u0", "v0", "w0", "p0", "q0", "r0"))
_KIND, _OMEGA_MIN, _OMEGA_MAX = PLANT.wave_model, PLANT.omega_min, PLANT.omega_max
_N_WAVES_PARAMETER = PLANT.n_waves
_R_CM, _DRAFT = PLANT.r_cm, PLANT.draft
_FORCING, _N_SECTIONS, _FIN_INPUT = PLANT.wave_forcing, PLANT.n_sections, PLANT.fin_input
_FINS, _HAS_SECTIONS = MODEL.fins, TABLE.has_sections
_N_WAVES, _HALF_DRAFT, _OMEGA = INITIALIZED.n_waves, INITIALIZED.half_draft, INITIALIZED.omega
_HEIGHT, _BOTTOM = INITIALIZED.height, INITIALIZED.bottom
_WATER_DEPTH, _POINT = MODEL.water_depth, FLOW.point
_FLOW_SIZE = FLOW.size
_IMMERSION, _N_OUTPUTS, _STEP_INPUTS = IMMERSION, N_OUTPUTS, STEP_INPUTS
_SEAWAY_SIZE, _PARAMETERS_SIZE = SEAWAY.size, SEAWAY.size + VEHICLE.size


@compiled
def n_components(parameters):
    """How many wave components the plant's ``parameters`` (``abi.PLANT``) make."""
    return synthesis_components(parameters[_KIND], parameters[_N_WAVES_PARAMETER])


@compiled
def initialize(t, parameters, table, state, values, references, plant, work, generator, report):
    """The plant's arrays (``plant``, a PlantArrays sized for its components:
    ``synthesis.n_components``), its initial ``state`` [13] and, at
    ``values[references[STEP_INPUTS:]]`` (``abi``), its outputs at time ``t`` from its
    ``parameters`` (``abi.PLANT``, each already checked; a vehicle file's
    plant has no ellipsoid dimensions) and its vehicle ``table``
    (``abi.TABLE``; empty: the paper's ellipsoid). ``work`` is scratch of
    ``abi.initialize_work(n)``, ``generator`` of ``random.GENERATOR_WORDS``.
    Returns ``abi.INIT_OK`` or the ``INIT_`` outcome refusing them, with
    what its message names in ``report`` (``abi.INITIALIZED``)."""
    seaway, vehicle = work[:_SEAWAY_SIZE], work[_SEAWAY_SIZE:_PARAMETERS_SIZE]
    work = work[_PARAMETERS_SIZE:]
    for i in range(len(_SEAWAY_FIELDS)):
        seaway[i] = parameters[_SEAWAY_FIELDS[i]]
    for i in range(len(_VEHICLE_FIELDS)):
        vehicle[i] = parameters[_VEHICLE_FIELDS[i]]
    report[_N_WAVES] = plant.waves.shape[1]
    ellipsoid = table.size == 0
    half_draft = 0.5 * parameters[_DRAFT]
    if ellipsoid and abs(parameters[_R_CM]) >= half_draft:
        report[_HALF_DRAFT] = half_draft
        return INIT_MASS_OUTSIDE
    model = plant.model
    for i in range(model.size):
        model[i] = 0.0
    sections = int(parameters[_N_SECTIONS]) if parameters[_FORCING] == 1.0 else 0
    if ellipsoid:
        packed = pack_ellipsoid(vehicle, model, work[:VEHICLE_WORK], sections)
    else:
        packed = pack_tuned(table, vehicle, model, work[:VEHICLE_WORK], sections,
                            parameters[_FIN_INPUT] == 1.0)
    if not packed:
        return INIT_SINGULAR
    if not ellipsoid and sections > 0 and table[_HAS_SECTIONS] != 1.0:
        return INIT_NO_SECTIONS
    model[_FINS] = parameters[_FIN_INPUT]
    kind = int(parameters[_KIND])
    if kind != CALM and kind != REGULAR and not (
            parameters[_OMEGA_MIN] < parameters[_OMEGA_MAX]):
        return INIT_BAND
    n = plant.waves.shape[1]
    failed = synthesize(seaway, plant.waves, plant.coefficients, model,
                        work[VEHICLE_WORK:VEHICLE_WORK + n + 2 * SPREADING_GRID], generator)
    if failed:
        report[_OMEGA] = plant.waves[2, failed - 1]
        return INIT_SPECTRUM
    phi, theta, psi = (0.5 * parameters[_START[3]], 0.5 * parameters[_START[4]],
                       0.5 * parameters[_START[5]])
    cr, sr, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cy, sy = math.cos(psi), math.sin(psi)
    state[0], state[1], state[2] = (parameters[_START[0]], parameters[_START[1]],
                                    parameters[_START[2]])
    state[3] = cr * cp * cy + sr * sp * sy     # attitude.quaternion_from_euler
    state[4] = sr * cp * cy - cr * sp * sy
    state[5] = cr * sp * cy + sr * cp * sy
    state[6] = cr * cp * sy - sr * sp * cy
    for i in range(6):
        state[7 + i] = parameters[_START[6 + i]]
    flow = plant.flow
    for i in range(_FLOW_SIZE):
        flow[i] = math.nan
    base = plant.base
    for row in range(4):
        for i in range(n):
            base[row, i] = 0.0
    out = work[:_IMMERSION + 1]
    look(t, state, out, plant, True)
    if out[_IMMERSION] < 0.0:
        report[_HEIGHT] = -out[_IMMERSION]
        return INIT_ABOVE_SURFACE
    bottom = hull_bottom(state, rotation(state[3], state[4], state[5], state[6]), model)
    if bottom >= model[_WATER_DEPTH]:
        report[_BOTTOM] = bottom
        return INIT_BELOW_BOTTOM
    for i in range(_N_OUTPUTS):
        values[references[_STEP_INPUTS + i]] = out[i]
    return INIT_OK
