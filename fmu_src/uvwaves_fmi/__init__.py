"""FMI adapter layer shared by the uvwaves FMU scripts.

``core.py`` holds what every uvwaves FMU does; ``fmi2.py`` (pythonfmu) and
``fmi3.py`` (pythonfmu3) adapt it to one FMI version; ``interfaces.py``
defines every FMU's variables once. The FMU scripts import
:class:`AdapterSlave`, :class:`FeedthroughSlave`, :class:`SensorsSlave` and
:class:`ActuatorsSlave` from here and are the
same for both versions: ``target.FMI_VERSION`` picks the adapter.
"""

from .core import UNITS, Variable
from .target import FMI_VERSION

if FMI_VERSION == 3:
    from .fmi3 import ActuatorsSlave, AdapterSlave, EmptySlave, FeedthroughSlave, SensorsSlave
else:
    from .fmi2 import ActuatorsSlave, AdapterSlave, EmptySlave, FeedthroughSlave, SensorsSlave

__all__ = ["ActuatorsSlave", "AdapterSlave", "EmptySlave", "FeedthroughSlave", "SensorsSlave", "FMI_VERSION", "UNITS", "Variable"]
