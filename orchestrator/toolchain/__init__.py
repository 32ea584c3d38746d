"""The FMU toolchain: building the FMUs with pythonfmu (``build``; its
builder runs in a process of its own, ``build_worker``), finding or building
them for a run (``fmus``) and compiling their native code, the FMI library
and the kernel library, for every target (``native``; the kernel's object
code emitted by ``emit_kernels``); ``plant_host.c`` is a C host with no
Python that drives a plant FMU (for the benchmarks and the tests).
"""
