"""EmptyController: DepthHeadingPD's interface with a step that does nothing.

A benchmark fixture (``uvwaves bench``), the partner of EmptyPlant.
"""

from uvwaves_fmi import EmptySlave
from uvwaves_fmi.interfaces import CONTROLLER_VARIABLES


class EmptyController(EmptySlave):
    """The controller's variables; every output stays 0 and a step changes nothing."""

    VARIABLES = CONTROLLER_VARIABLES["DepthHeadingPD"]
    description = "uvwaves benchmark fixture: the controller's interface, no law"
    author = "uvwaves"
