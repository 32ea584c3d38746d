"""Time stepping in the kernel: RK4 over a communication step, the plant
FMU's step with its checks, and a monolithic run with the law in the loop.

The same scheme as :func:`uvwaves.dynamics.rk4_step` (docs/theory.rst §9):
classical RK4 with the quaternion renormalized after each step. Nothing
here allocates but :func:`simulate`'s two scratch arrays, so the FMU's step
runs without numba's runtime (the precompiled library).
"""

import math

import numpy as np

from ..waves import POSITION_RANGE
from . import LawArrays, compiled, compiled_inline
from .abi import (IMMERSION, FLOW, MODEL, N_OUTPUTS, RK_SCRATCH, STEP_BAD_INPUT, STEP_OUT_OF_WATER,
                  STEP_GROUNDED, STEP_INPUTS, STEP_NOT_FINITE, STEP_OK, STEP_OUT_OF_RANGE,
                  STEP_SCRATCH)
from .body import derivative_in_flow, hull_bottom, look, normalized, outputs, rotation
from .laws import commands
from .seaway import flow_near, place, renew

__all__ = ["advance", "step", "refusal", "observe", "simulate"]

_WATER_DEPTH, _HULL_REACH = MODEL.water_depth, MODEL.hull_reach
_POINT = FLOW.point
_RK_K1, _RK_K2, _RK_K3, _RK_K4 = RK_SCRATCH.k1, RK_SCRATCH.k2, RK_SCRATCH.k3, RK_SCRATCH.k4
_RK_STAGE, _RK_OUTPUTS, _RK_COMMANDS = RK_SCRATCH.stage, RK_SCRATCH.outputs, RK_SCRATCH.commands
_S_OUTPUTS, _S_FLOW, _S_INPUTS, _S_RK = (STEP_SCRATCH.outputs, STEP_SCRATCH.flow,
                                         STEP_SCRATCH.inputs, STEP_SCRATCH.rk)
_S_BOTTOM = STEP_SCRATCH.bottom
_N_OUTPUTS, _IMMERSION, _STEP_INPUTS = N_OUTPUTS, IMMERSION, STEP_INPUTS
_RK_SIZE = RK_SCRATCH.size   # numba takes a module's numbers as constants, not its objects


@compiled_inline
def _stage(t, s, held, law, out, plant, flow, seen, stage_commands):
    """One RK4 stage's derivative at time ``t``: the ``held`` commands, or
    (a law with a number >= 0) the law's at this stage (continuous control),
    made in ``stage_commands`` from the plant outputs in ``seen``."""
    if law.number >= 0:
        commands(law, s, flow, seen, stage_commands, plant.model)
        derivative_in_flow(s, stage_commands, out, plant, flow, t)
    else:
        derivative_in_flow(s, held, out, plant, flow, t)


@compiled
def advance(t, state, step, substeps, control, plant, rk, law):
    """``substeps`` RK4 steps of ``step`` from ``t`` (as ``dynamics.rk4_step``).

    The plant's ``flow`` holds the seaway's flow at ``(state[0:3], t)``,
    which the first stage would otherwise compute again, and the origin of
    its ``base`` phases (see abi.FLOW), which the later stages shift. With
    ``law.number`` < 0 the commands ``control`` are held over the step;
    otherwise the law gives them at every stage. ``rk`` (abi.RK_SCRATCH) is
    the caller's scratch, whose first 13 entries the new state is returned in.
    """
    s = rk[0:13]
    k1 = rk[_RK_K1:_RK_K1 + 13]
    k2 = rk[_RK_K2:_RK_K2 + 13]
    k3 = rk[_RK_K3:_RK_K3 + 13]
    k4 = rk[_RK_K4:_RK_K4 + 13]
    stage = rk[_RK_STAGE:_RK_STAGE + 13]
    seen = rk[_RK_OUTPUTS:_RK_OUTPUTS + _N_OUTPUTS]
    stage_commands = rk[_RK_COMMANDS:_RK_COMMANDS + 3]
    flow = plant.flow
    for i in range(13):
        s[i] = state[i]
    for n in range(substeps):
        time = t + n * step
        if n == 0:
            start = (flow[0], flow[1], flow[2], flow[3], flow[4], flow[5], flow[6], flow[7],
                     flow[8], flow[9], flow[10], flow[11], flow[12])
        else:
            start = flow_near(s[0], s[1], s[2], time, plant)
        _stage(time, s, control, law, k1, plant, start, seen, stage_commands)
        for i in range(13):
            stage[i] = s[i] + (0.5 * step) * k1[i]
        middle = flow_near(stage[0], stage[1], stage[2], time + 0.5 * step, plant)
        _stage(time + 0.5 * step, stage, control, law, k2, plant, middle, seen, stage_commands)
        for i in range(13):
            stage[i] = s[i] + (0.5 * step) * k2[i]
        middle = flow_near(stage[0], stage[1], stage[2], time + 0.5 * step, plant)
        _stage(time + 0.5 * step, stage, control, law, k3, plant, middle, seen, stage_commands)
        for i in range(13):
            stage[i] = s[i] + step * k3[i]
        end = flow_near(stage[0], stage[1], stage[2], time + step, plant)
        _stage(time + step, stage, control, law, k4, plant, end, seen, stage_commands)
        for i in range(13):
            s[i] = s[i] + (step / 6.0) * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        norm = math.sqrt(s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6])
        for i in range(3, 7):
            s[i] /= norm
    return s


@compiled
def refusal(new, out, plant, scratch):
    """Whether a step may end at the state ``new`` with its outputs ``out``
    (the hull's immersion last): STEP_OK, or the STEP_ outcome that refuses
    it (the hull's lowest point into ``scratch``'s ``bottom`` when it is
    grounded)."""
    for i in range(_IMMERSION + 1):
        if not math.isfinite(out[i]):
            return STEP_NOT_FINITE
    if out[_IMMERSION] < 0.0:
        return STEP_OUT_OF_WATER
    model = plant.model
    if new[2] + model[_HULL_REACH] >= model[_WATER_DEPTH]:
        bottom = hull_bottom(new, rotation(new[3], new[4], new[5], new[6]), model)
        if bottom >= model[_WATER_DEPTH]:
            scratch[_S_BOTTOM] = bottom
            return STEP_GROUNDED
    if not (abs(new[0]) <= POSITION_RANGE and abs(new[1]) <= POSITION_RANGE):
        return STEP_OUT_OF_RANGE
    return STEP_OK


@compiled
def observe(t, state, values, references, scratch, plant):
    """The outputs at a Model Exchange host's state (docs/theory.rst §12):
    the state with its quaternion normalized into ``scratch``'s ``state``,
    its outputs and the hull's immersion into ``scratch``'s ``outputs``, the
    outputs also into ``values`` at ``references[STEP_INPUTS:]`` when finite,
    and the plant's ``flow`` moved there. Returns the outcome a step ending
    at that state would have (:func:`refusal`; STEP_NOT_FINITE for a state
    not finite or a zero quaternion)."""
    new = scratch[0:13]
    if normalized(state, new) == 0.0:
        return STEP_NOT_FINITE
    out = scratch[_S_OUTPUTS:_S_OUTPUTS + _IMMERSION + 1]
    look(t, new, out, plant, True)
    outcome = refusal(new, out, plant, scratch)
    if outcome != STEP_NOT_FINITE:
        for i in range(_N_OUTPUTS):
            values[references[_STEP_INPUTS + i]] = out[i]
    return outcome


@compiled
def step(t, t_end, step_size, substeps, state, values, references, scratch, plant, next_base):
    """One communication step of the plant FMU, committed only when it succeeds
    (``substeps`` RK4 steps of ``step_size`` from ``t``; the outputs at ``t_end``).

    The inputs (thrust, fin moments) are read from ``values`` at
    ``references[0:3]``; on success the state moves on in place, the 19
    outputs go to ``values`` at ``references[STEP_INPUTS:]`` and the plant's
    ``flow`` (with ``base``, see abi.FLOW) to the new point. Returns an
    ``abi.STEP_*`` outcome; on failure nothing changes but ``scratch``
    (abi.STEP_SCRATCH: the refused state, outputs and immersion, flow) and
    ``next_base``, and ``flow`` and ``base``, if they did not belong to the
    start, are moved there.
    """
    control = scratch[_S_INPUTS:_S_INPUTS + 3]
    for i in range(3):
        control[i] = values[references[i]]
        if not math.isfinite(control[i]):
            return STEP_BAD_INPUT
    flow = plant.flow
    if not (flow[_POINT] == state[0] and flow[_POINT + 1] == state[1]
            and flow[_POINT + 2] == state[2] and flow[_POINT + 3] == t):
        renew(state[0], state[1], state[2], t, plant)
    new_flow = scratch[_S_FLOW:_S_FLOW + 13]
    held = LawArrays(-1, control, references)   # no law: the inputs are held over the step
    new = advance(t, state, step_size, substeps, control, plant,
                  scratch[_S_RK:_S_RK + _RK_SIZE], held)
    for i in range(13):
        scratch[i] = new[i]
        if not math.isfinite(new[i]):
            return STEP_NOT_FINITE
    out = scratch[_S_OUTPUTS:_S_OUTPUTS + _IMMERSION + 1]
    renewed = outputs(t_end, new, out, plant, next_base, new_flow, True)
    outcome = refusal(new, out, plant, scratch)
    if outcome != STEP_OK:
        return outcome
    for i in range(13):
        state[i] = new[i]
        flow[i] = new_flow[i]
    place(flow, new[0], new[1], new[2], t_end, renewed)
    if renewed:
        base = plant.base
        for row in range(4):
            for i in range(base.shape[1]):
                base[row, i] = next_base[row, i]
    for i in range(_N_OUTPUTS):
        values[references[_STEP_INPUTS + i]] = out[i]
    return STEP_OK


@compiled
def simulate(schedule, k_begin, k_end, state, control, law, plant, out, record, n_recorded):
    """Steps ``k_begin`` to ``k_end`` of a monolithic run (``uvwaves.simulate``),
    recording into ``record`` (times, states, controls) from row ``n_recorded``.

    ``schedule`` is (start time, step, number of steps, hold steps, record
    every, check the surface). ``state``, ``control``, the plant's arrays and
    ``out`` (the outputs at the current point) carry the run between calls.
    A law numbered < 0 holds ``control``; with hold steps 0 the law acts at
    every RK4 stage, else it is sampled every hold steps. Returns ``(rows
    recorded, outcome, step)``: outcome 0 ok, 1 non-finite state, 2 out of the water.
    """
    t0, step_size, n_steps, hold_steps, record_every, check_surface = schedule
    times, states, controls = record
    seen = np.empty(_N_OUTPUTS)
    rk = np.empty(_RK_SIZE)
    flow = plant.flow
    continuous = law.number >= 0 and hold_steps == 0
    stage_law = law if continuous else LawArrays(-1, law.gains, law.inputs)
    for k in range(k_begin, k_end):
        t = t0 + k * step_size
        if law.number >= 0 and hold_steps > 0 and k % hold_steps == 0:
            commands(law, state, flow[:13], seen, control, plant.model)
        new = advance(t, state, step_size, 1, control, plant, rk, stage_law)
        t_next = t0 + (k + 1) * step_size
        for i in range(13):
            if not math.isfinite(new[i]):
                return n_recorded, 1, k
        # what the law and the check read; the outputs only the FMU reports are left out
        look(t_next, new, out, plant, False)
        for i in range(13):
            state[i] = new[i]
        out_of_water = check_surface and out[_IMMERSION] < 0.0
        if out_of_water or (k + 1) % record_every == 0 or k + 1 == n_steps:
            if continuous and not out_of_water:
                commands(law, state, flow[:13], seen, control, plant.model)
            times[n_recorded] = t_next
            states[n_recorded, :] = state
            controls[n_recorded, :] = control
            n_recorded += 1
        if out_of_water:
            return n_recorded, 2, k
    return n_recorded, 0, k_end
