"""Parameter checks shared by the physics modules.

Every check raises :class:`ValueError` with a message that names the
parameter, the value it was given and what is allowed, so that a wrong
scenario file or FMU parameter is diagnosed in one read.
"""

import dataclasses
import math
from typing import NamedTuple

__all__ = ["require_finite", "require_positive", "require_nonnegative", "require_within",
           "require_integer", "require_less", "require_choice", "Allowed", "FINITE", "POSITIVE",
           "NONNEGATIVE", "NOT_FINITE", "FAILURE", "within", "up_to", "whole", "DEPTHS", "ANGLES",
           "THRUSTS", "MOMENTS", "SPEEDS", "DENSITIES", "one_of", "failure", "parameter",
           "ParameterSet", "parameter_fields"]

#: What a real parameter that is NaN or infinite is told.
NOT_FINITE = "must be a finite real number"
#: The message of a refused parameter: its name, its value, what is allowed.
FAILURE = "parameter '{name}' = {value!r} is not allowed: {allowed}"


def failure(name, value, allowed):
    """The message of a parameter ``name`` whose ``value`` is refused."""
    return FAILURE.format(name=name, value=value, allowed=allowed)


def _fail(name, value, allowed):
    raise ValueError(failure(name, value, allowed))


def require_finite(name, value):
    """Return ``float(value)``; reject NaN and infinities."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        _fail(name, value, "must be a real number")
    if not math.isfinite(number):
        _fail(name, value, NOT_FINITE)
    return number


def require_positive(name, value):
    """Return ``float(value)``; require a finite number > 0."""
    number = require_finite(name, value)
    if number <= 0.0:
        _fail(name, value, POSITIVE.text)
    return number


def require_nonnegative(name, value):
    """Return ``float(value)``; require a finite number >= 0."""
    number = require_finite(name, value)
    if number < 0.0:
        _fail(name, value, NONNEGATIVE.text)
    return number


def require_within(name, value, low, high, unit):
    """Return ``float(value)``; require ``low <= value <= high`` [``unit``]."""
    number = require_finite(name, value)
    if not low <= number <= high:
        _fail(name, value, within(low, high, unit).text)
    return number


def require_integer(name, value, minimum, maximum=None):
    """Return ``int(value)``; require a whole number >= ``minimum`` (and <=
    ``maximum`` when given)."""
    allowed = whole(minimum, maximum).text
    try:
        integral = not isinstance(value, bool) and float(value).is_integer()
    except (TypeError, ValueError, OverflowError):
        integral = False
    if not integral:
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
        _fail(name, value, one_of(*choices).text)
    return value


class Allowed(NamedTuple):
    """What a parameter may take, as data: the FMUs check their parameters
    by these (:meth:`check` in Python, the native library from the same
    values in C), so both give the same message.

    ``kind`` is "real" (finite, ``low <= value <= high``, strictly above
    ``low`` when ``above``), "integer" (a whole number from ``low`` to
    ``high``) or "choice" (one of ``choices``); ``text`` is the message's
    "what is allowed"; with ``when = (other, values)`` the check applies only
    while the parameter ``other`` has one of ``values``.
    """

    kind: str
    text: str
    low: float = -math.inf
    high: float = math.inf
    above: bool = False
    choices: tuple = ()
    when: tuple = None

    def admits(self, value):
        """Whether ``value`` passes (a real one must also be finite)."""
        if self.kind == "choice":
            return value in self.choices
        if self.kind == "real" and not math.isfinite(value):
            return False
        return (value > self.low if self.above else value >= self.low) and value <= self.high

    def message(self, name, value):
        """Why ``value`` is refused (a non-finite real: :data:`NOT_FINITE`)."""
        real = self.kind == "real" and not math.isfinite(value)
        return failure(name, value, NOT_FINITE if real else self.text)

    def applies(self, values):
        """Whether the check applies, given the parameters' ``values`` (a mapping)."""
        return self.when is None or values[self.when[0]] in self.when[1]

    def only_when(self, other, *values):
        """This check, applied only while ``other`` has one of ``values``."""
        return self._replace(when=(other, tuple(values)))

    def check(self, name, value):
        """Raise ValueError with :meth:`message` when ``value`` is refused."""
        if self.kind == "real":
            require_finite(name, value)   # and a number at all
        if not self.admits(value):
            raise ValueError(self.message(name, value))


#: Any finite real number.
FINITE = Allowed("real", NOT_FINITE)
#: A finite number > 0.
POSITIVE = Allowed("real", "must be > 0", low=0.0, above=True)
#: A finite number >= 0.
NONNEGATIVE = Allowed("real", "must be >= 0", low=0.0)


def within(low, high, unit, text=None):
    """A finite number from ``low`` to ``high`` [``unit``] (``text``: the
    message's own words)."""
    return Allowed("real", text or f"must be from {low:g} to {high:g} {unit}".rstrip(),
                   low=low, high=high)


def up_to(high, unit):
    """A finite number > 0 and at most ``high`` [``unit``]."""
    return Allowed("real", f"must be > 0 and at most {high:g} {unit}".rstrip(), low=0.0,
                   high=high, above=True)


# The ranges of the physical quantities the models' parameters are: those of
# the vehicles this tool is for (AUVs of a few kg to a few tonnes), their
# sensors and servos, with room to spare.
#: A depth set-point [m]: to the deepest ocean, or above the surface (a
#: vehicle told to surface).
DEPTHS = within(-100.0, 11000.0, "m")
#: An angle [rad] (a heading, a phase, an attitude), either way round once.
ANGLES = within(-2.0 * math.pi, 2.0 * math.pi, "rad")
#: A thrust [N] and a fin moment [N m], either way.
THRUSTS = within(-1e5, 1e5, "N")
MOMENTS = within(-1e5, 1e5, "N.m")
#: A speed through the water [m/s], either way.
SPEEDS = within(-20.0, 20.0, "m/s")
#: Water's density [kg/m^3]: fresh water to dense brine.
DENSITIES = within(900.0, 1300.0, "kg/m3")


def whole(minimum, maximum=None):
    """A whole number >= ``minimum`` (and <= ``maximum``)."""
    text = (f"must be a whole number >= {minimum}" if maximum is None else
            f"must be a whole number from {minimum} to {maximum}")
    return Allowed("integer", text, low=minimum, high=math.inf if maximum is None else maximum)


def one_of(*choices):
    """One of ``choices`` (whole numbers)."""
    return Allowed("choice", f"must be one of {', '.join(repr(c) for c in choices)}",
                   choices=tuple(choices))


def parameter(default, unit, description, allowed, integer=False):
    """A model parameter (a control law's, the sensors', the plant's): a
    dataclass field carrying its unit (FMI unit name), description and the
    values it may take (an :class:`Allowed`: the range a real vehicle, sensor
    or servo has), from which its FMU variable, its place in the kernel's
    arrays, its checks in Python and C and its line in the reference are all
    made; ``integer``: an FMI Integer variable (else Real)."""
    return dataclasses.field(default=default, metadata={
        "unit": unit, "description": description, "allowed": allowed,
        "kind": "Integer" if integer else "Real"})


def parameter_fields(settings):
    """The :func:`parameter` fields of a dataclass (or its instance), in
    order: its other fields (a Python-only choice) are not FMU parameters."""
    return tuple(field for field in dataclasses.fields(settings) if "allowed" in field.metadata)


class ParameterSet:
    """A dataclass of :func:`parameter` fields (a control law, the sensors'
    settings, the plant's seaway, vehicle and start): each checked when made
    (a check that applies only while another parameter has some value, only
    then), and :attr:`gains`, the compiled code's view of them."""

    def __post_init__(self):
        values = {field.name: getattr(self, field.name) for field in dataclasses.fields(self)}
        for field in parameter_fields(self):
            allowed = field.metadata["allowed"]
            if allowed.applies(values):
                allowed.check(field.name, values[field.name])

    def parameters(self):
        """The FMU parameters' values by name, or None where a Python-only
        choice (a field of no :func:`parameter`) is not at its default: then
        the parameters do not say all of these settings."""
        kept = {field.name for field in parameter_fields(self)}
        if self != dataclasses.replace(type(self)(), **{name: getattr(self, name) for name in kept}):
            return None
        return {name: getattr(self, name) for name in kept}

    @property
    def gains(self):
        """The parameters as floats, in field order: what the kernel reads."""
        return tuple(float(getattr(self, field.name)) for field in parameter_fields(self))
