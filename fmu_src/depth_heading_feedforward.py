"""DepthHeadingFeedforward: PD control plus wave feedforward, as an FMU.

A thin adapter over :class:`uvwaves.DepthHeadingFeedforward`; its interface
(``uvwaves_fmi.interfaces.FEEDFORWARD_VARIABLES``) is DepthHeadingPD's plus
the plant's flow outputs, so swapping the two is one path in a scenario.
"""

from uvwaves import DepthHeadingFeedforward as Law
from uvwaves_fmi import FeedthroughSlave
from uvwaves_fmi.interfaces import FEEDFORWARD_VARIABLES


class DepthHeadingFeedforward(FeedthroughSlave):
    """PD depth and heading control with feedforward of the wave's vertical flow."""

    VARIABLES = FEEDFORWARD_VARIABLES
    LAW = Law
    description = ("PD depth and heading controller with wave feedforward (uvwaves), "
                   "for UnderwaterVehicle")
    author = "uvwaves"
