"""The controller FMUs: each law of ``uvwaves.control.LAWS`` behind the FMI interface.

The build (``orchestrator/toolchain/build.py``) makes one FMU per law from this
script, each FMU's class ``class <law name>(Controller)`` (the build's
entry module, ``build.ENTRY``): the class takes the
law, its variables (``uvwaves_fmi.interfaces.CONTROLLER_VARIABLES``: the
plant outputs the law reads, its three commands, its parameters) and its
description from the law's entry. Every controller reads plant outputs by
their names, so swapping controllers is one path in a scenario.
"""

from uvwaves.control import LAWS
from uvwaves_fmi import FeedthroughSlave
from uvwaves_fmi.interfaces import CONTROLLER_VARIABLES


class Controller(FeedthroughSlave):
    """A control law as an FMU; a subclass named after a law of LAWS is that law's FMU."""

    author = "uvwaves"

    def __init_subclass__(cls, **options):
        entry = next((entry for entry in LAWS if entry.name == cls.__name__), None)
        if entry is None:
            raise TypeError(f"controller class {cls.__name__!r} names no law of "
                            f"uvwaves.control.LAWS ({', '.join(law.name for law in LAWS)})")
        cls.LAW = entry.settings
        cls.VARIABLES = CONTROLLER_VARIABLES[entry.name]
        cls.description = entry.description
        super().__init_subclass__(**options)   # registers the variables set above
