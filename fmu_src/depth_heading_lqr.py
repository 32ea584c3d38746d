"""DepthHeadingLQR: linear-quadratic depth and heading control as an FMU.

A thin adapter over :class:`uvwaves.DepthHeadingLQR` (state feedback about a
trim, gains from ``uvwaves design-lqr``); its interface is
``uvwaves_fmi.interfaces.LQR_VARIABLES``.
"""

from uvwaves import DepthHeadingLQR as Law
from uvwaves_fmi import FeedthroughSlave
from uvwaves_fmi.interfaces import LQR_VARIABLES


class DepthHeadingLQR(FeedthroughSlave):
    """LQR depth and heading control about a trim, commands for UnderwaterVehicle."""

    VARIABLES = LQR_VARIABLES
    LAW = Law
    description = "LQR depth and heading controller (python-control design), uvwaves"
    author = "uvwaves"
