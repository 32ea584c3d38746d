"""The user-facing half of uvwaves: runs, result files, plots and the CLI.

The orchestrator knows the vehicle only through the ``uvwaves`` package's
public API (and, for co-simulation, through FMUs and fmpy); it owns every
file, plot and terminal interaction.
"""
