"""The control laws in the kernel, by number.

Each law of :data:`uvwaves.control.LAWS` is a jitable function ``(gains,
inputs) -> (thrust, tau_theta, tau_psi)``; :func:`law` calls the one of a
given number (``uvwaves.control.LawNumber``), a chain of comparisons made
from the table, so that a law added there is dispatched here with nothing
written by hand. Two callers: a controller FMU (:func:`control`, its inputs
read from the FMU's value array) and a monolithic run with the law in the
loop (:func:`commands`, its inputs taken from the plant's outputs).
"""

from .. import jit
from ..control import LAWS
from ..dynamics import KINEMATIC_OUTPUT_NAMES
from . import all_finite, compiled, compiled_inline
from .body import plant_outputs, pose_outputs, rotation

__all__ = ["MAX_INPUTS", "law", "commands", "control"]

#: Most inputs a law reads (the inputs tuple every law function is given).
MAX_INPUTS = 12


def _dispatch(entries):
    """``dispatch(number, gains, inputs)``: the function of ``entries[number]``
    (the last entry for a number matching none)."""
    last, function = len(entries) - 1, entries[-1].function
    if last == 0:
        def dispatch(number, gains, inputs):
            return function(gains, inputs)
    else:
        earlier = _dispatch(entries[:-1])

        def dispatch(number, gains, inputs):
            if number == last:
                return function(gains, inputs)
            return earlier(number, gains, inputs)
    return jit.jitable(dispatch, inline="always")


#: The commands of law number ``number`` for its ``inputs`` (a MAX_INPUTS-tuple).
law = _dispatch(LAWS)
if any(len(entry.settings.inputs) > MAX_INPUTS for entry in LAWS):
    raise ValueError(f"a law of uvwaves.control.LAWS reads more than {MAX_INPUTS} inputs")
if any(name not in KINEMATIC_OUTPUT_NAMES for entry in LAWS for name in entry.settings.inputs):
    raise ValueError("a law of uvwaves.control.LAWS reads an input that is not one of "
                     + ", ".join(KINEMATIC_OUTPUT_NAMES))


@compiled
def commands(law_arrays, s, flow, outputs, control, model):
    """The commands of the law ``law_arrays`` (:class:`~uvwaves.kernel.LawArrays`)
    at the state ``s``, with the seaway's ``flow`` there (and the current of
    ``model``), into ``control``; ``outputs`` is scratch for the plant's
    outputs it reads from (dynamics.KINEMATIC_OUTPUT_NAMES)."""
    indices = law_arrays.inputs
    rot = rotation(s[3], s[4], s[5], s[6])
    if _reads_flow(indices):
        plant_outputs(s, rot, flow, outputs, model)
    else:   # the pose and the velocities only: the flow's terms cost as much again
        pose_outputs(s, rot, outputs)
    result = law(law_arrays.number, law_arrays.gains, _gather(outputs, indices, len(indices)))
    for i in range(3):
        control[i] = result[i]


@compiled
def control(number, gains, values, references, n_inputs):
    """A controller FMU's outputs: the law's commands from ``values`` at
    ``references[:n_inputs]`` into ``values`` at the next three references.
    Returns 1 (changing nothing) when an input is not finite, else 0."""
    if not all_finite(values, references, n_inputs):
        return 1
    result = law(number, gains, _gather(values, references, n_inputs))
    for i in range(3):
        values[references[n_inputs + i]] = result[i]
    return 0


@compiled_inline
def _reads_flow(indices):
    """Whether a law reads any output past the pose and velocities (12)."""
    for i in range(len(indices)):
        if indices[i] >= 12:
            return True
    return False


@compiled_inline
def _gather(values, indices, n):
    """``values`` at the first ``n`` of ``indices``, padded with zeros to a
    MAX_INPUTS-tuple (the inputs every law function is given). Written out:
    a call per input, each passing the arrays, cost ten times as much."""
    return (values[indices[0]] if n > 0 else 0.0, values[indices[1]] if n > 1 else 0.0,
            values[indices[2]] if n > 2 else 0.0, values[indices[3]] if n > 3 else 0.0,
            values[indices[4]] if n > 4 else 0.0, values[indices[5]] if n > 5 else 0.0,
            values[indices[6]] if n > 6 else 0.0, values[indices[7]] if n > 7 else 0.0,
            values[indices[8]] if n > 8 else 0.0, values[indices[9]] if n > 9 else 0.0,
            values[indices[10]] if n > 10 else 0.0, values[indices[11]] if n > 11 else 0.0)
