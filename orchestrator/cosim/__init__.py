"""The co-simulation: scenario files, the FMUs bound to them, the fmpy master
(and libcosim's) stepping them at fixed communication points, the recorded
results and the run's plots.

Modules: ``scenario`` (the scenario file), ``systems`` and ``ssp`` (a system
of FMUs, SSP files), ``binding`` (a scenario's FMUs and connections made
ready), ``master`` (the fmpy master), ``libcosim_engine`` (the same run on
libcosim), ``run`` (``uvwaves run``), ``results`` (CSV, TOML records),
``plots`` (the run's figures), ``progress`` (progress bars).
"""
