"""The control laws in the kernel, by number.

Each law of :data:`uvwaves.control.LAWS` is a jitable function ``(gains,
inputs) -> (thrust, tau_theta, tau_psi)``; :func:`law` calls the one of a
given number (``uvwaves.control.LawNumber``), a chain of comparisons made
from the table, so that a law added there is dispatched here with nothing
written by hand. Two callers: a controller FMU (:func:`control`, its inputs
read from the FMU's value array) and a monolithic run with the law in the
loop (:func:`commands`, its inputs taken from the plant's outputs).
"""

import math

from .. import jit
from ..control import LAWS
from . import compiled
from .body import plant_outputs, rotation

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
    return jit.jitable(dispatch)


#: The commands of law number ``number`` for its ``inputs`` (a MAX_INPUTS-tuple).
law = _dispatch(LAWS)
if any(len(entry.settings.inputs) > MAX_INPUTS for entry in LAWS):
    raise ValueError(f"a law of uvwaves.control.LAWS reads more than {MAX_INPUTS} inputs")


@compiled
def commands(law_arrays, s, flow, outputs, control):
    """The commands of the law ``law_arrays`` (:class:`~uvwaves.kernel.LawArrays`)
    at the state ``s``, with the seaway's ``flow`` there, into ``control``;
    ``outputs`` (19) is scratch for the plant's outputs it reads from."""
    plant_outputs(s, rotation(s[3], s[4], s[5], s[6]), flow, outputs)
    indices = law_arrays.inputs
    result = law(law_arrays.number, law_arrays.gains, _gather(outputs, indices, len(indices)))
    for i in range(3):
        control[i] = result[i]


@compiled
def control(number, gains, values, references, n_inputs):
    """A controller FMU's outputs: the law's commands from ``values`` at
    ``references[:n_inputs]`` into ``values`` at the next three references.
    Returns 1 (changing nothing) when an input is not finite, else 0."""
    for i in range(n_inputs):
        if not math.isfinite(values[references[i]]):
            return 1
    result = law(number, gains, _gather(values, references, n_inputs))
    for i in range(3):
        values[references[n_inputs + i]] = result[i]
    return 0


@compiled
def _gather(values, indices, n):
    """``values`` at the first ``n`` of ``indices``, padded with zeros to a
    MAX_INPUTS-tuple (the inputs every law function is given)."""
    return (_pick(values, indices, n, 0), _pick(values, indices, n, 1),
            _pick(values, indices, n, 2), _pick(values, indices, n, 3),
            _pick(values, indices, n, 4), _pick(values, indices, n, 5),
            _pick(values, indices, n, 6), _pick(values, indices, n, 7),
            _pick(values, indices, n, 8), _pick(values, indices, n, 9),
            _pick(values, indices, n, 10), _pick(values, indices, n, 11))


@compiled
def _pick(values, indices, n, i):
    """``values[indices[i]]``, or 0 past the ``n`` indices."""
    return values[indices[i]] if i < n else 0.0
