"""The Actuators FMU: the fin servos and the propeller between any controller
and a plant that takes fin angles (``uvwaves.actuators``; docs/theory.rst §15).

Its inputs are a law's commands by their names (and angle commands, and the
measured speed), its outputs the fin angles and the thrust reached; a
scenario feeds the plant's ``thrust`` from ``propeller_thrust`` by one
connection (see ``scenarios/natural_seaway_actuators.toml``).
"""

from uvwaves_fmi import ActuatorsSlave
from uvwaves_fmi.interfaces import ACTUATORS_VARIABLES


class Actuators(ActuatorsSlave):
    """Stern-plane and rudder servos (lag, rate and angle limits) and a propeller lag, with
    the allocation of commanded moments to fin angles."""

    author = "uvwaves"
    description = ("uvwaves actuators: stern-plane and rudder servos with a lag, a rate limit "
                   "and an angle limit, a propeller with a lag, moments allocated to fin angles")
    VARIABLES = ACTUATORS_VARIABLES
