"""EmptyPlant: UnderwaterVehicle's interface with a step that does nothing.

A benchmark fixture (``uvwaves bench``): co-simulating it with
EmptyController measures what the master and the FMI layer cost per step,
the floor under any plant.
"""

from uvwaves_fmi import EmptySlave
from uvwaves_fmi.interfaces import PLANT_VARIABLES


class EmptyPlant(EmptySlave):
    """The plant's variables; every output stays 0 and a step changes nothing."""

    VARIABLES = PLANT_VARIABLES
    description = "uvwaves benchmark fixture: the plant's interface, no model"
    author = "uvwaves"
