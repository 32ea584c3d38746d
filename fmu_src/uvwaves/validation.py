"""Parameter checks shared by the physics modules.

Every check raises :class:`ValueError` with a message that names the
parameter, the value it was given and what is allowed, so that a wrong
scenario file or FMU parameter is diagnosed in one read.
"""

import math

__all__ = ["require_finite", "require_positive", "require_nonnegative", "require_within",
           "require_integer", "require_less", "require_choice"]


def _fail(name, value, allowed):
    raise ValueError(f"parameter '{name}' = {value!r} is not allowed: {allowed}")


def require_finite(name, value):
    """Return ``float(value)``; reject NaN and infinities."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        _fail(name, value, "must be a real number")
    if not math.isfinite(number):
        _fail(name, value, "must be a finite real number")
    return number


def require_positive(name, value):
    """Return ``float(value)``; require a finite number > 0."""
    number = require_finite(name, value)
    if number <= 0.0:
        _fail(name, value, "must be > 0")
    return number


def require_nonnegative(name, value):
    """Return ``float(value)``; require a finite number >= 0."""
    number = require_finite(name, value)
    if number < 0.0:
        _fail(name, value, "must be >= 0")
    return number


def require_within(name, value, low, high, unit):
    """Return ``float(value)``; require ``low <= value <= high`` [``unit``]."""
    number = require_finite(name, value)
    if not low <= number <= high:
        _fail(name, value, f"must be from {low:g} to {high:g} {unit}")
    return number


def require_integer(name, value, minimum, maximum=None):
    """Return ``int(value)``; require a whole number >= ``minimum`` (and <=
    ``maximum`` when given)."""
    allowed = (f"must be a whole number >= {minimum}" if maximum is None else
               f"must be a whole number from {minimum} to {maximum}")
    try:
        whole = not isinstance(value, bool) and float(value).is_integer()
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole:
        _fail(name, value, allowed)
    number = int(value)
    if number < minimum or (maximum is not None and number > maximum):
        _fail(name, value, allowed)
    return number


def require_less(name_low, low, name_high, high):
    """Require ``low < high`` for two already-checked numbers."""
    if not low < high:
        _fail(name_low, low, f"must be < {name_high} = {high!r}")


def require_choice(name, value, choices):
    """Require ``value`` to be one of ``choices``."""
    if value not in choices:
        _fail(name, value, f"must be one of {', '.join(repr(c) for c in choices)}")
    return value
