"""The user-facing half of uvwaves: runs, result files, plots and the CLI.

The orchestrator knows the vehicle only through the ``uvwaves`` package's
public API (and, for co-simulation, through FMUs and fmpy); it owns every
file, plot and terminal interaction.

Rooms: ``cosim`` (the co-simulation runtime), ``studies`` (what is run over
many runs, and the figures), ``toolchain`` (building the FMUs); ``cli``
parses and dispatches, ``project`` knows where the project's files are.
"""
