"""The FMI version the adapter package is built for.

2 in the source tree; ``uvwaves build --fmi 3`` writes 3 into the copy that
an FMI 3.0 FMU bundles.
"""

FMI_VERSION = 2
