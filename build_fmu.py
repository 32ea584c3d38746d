"""Build the uvwaves FMUs from the checkout: ``python build_fmu.py [--dest DIR] [--fmi {2,3}]
[--vehicle FILE]``, the same as ``uvwaves build`` (the work is in ``orchestrator/toolchain/build.py``)."""

import sys

from uvwaves_orchestrator.toolchain.build import main

sys.exit(main())
