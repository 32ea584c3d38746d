"""The FMU toolchain: building the FMUs with pythonfmu (``build``), finding
or building them for a run (``fmus``) and compiling their native code, the
FMI library and the kernel library, for every target (``native``);
``plant_host.c`` is a C host with no Python that drives a plant FMU (for the
benchmarks and the tests).
"""
