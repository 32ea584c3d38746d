"""DepthHeadingPD: the paper's PD depth and heading controller as an FMU.

A thin adapter over :class:`uvwaves.DepthHeadingPD` (eq. 8 with look-ahead
depth guidance); its interface is ``uvwaves_fmi.interfaces.PD_VARIABLES``.
"""

from uvwaves import DepthHeadingPD as Law
from uvwaves_fmi import FeedthroughSlave
from uvwaves_fmi.interfaces import PD_VARIABLES


class DepthHeadingPD(FeedthroughSlave):
    """PD depth and heading control (paper eq. 8), commands for UnderwaterVehicle."""

    VARIABLES = PD_VARIABLES
    LAW = Law
    description = "PD depth and heading controller (Battista & Woolsey eq. 8), uvwaves"
    author = "uvwaves"
