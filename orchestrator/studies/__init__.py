"""Studies over runs: sweeps of sea states, controller comparisons, the
paper's figures, controller design, verification, BEM coefficients, the
monolithic reference run, benchmarks and the cross-check files.

Modules: ``sweep``, ``compare``, ``figures``, ``controller_design``
(``uvwaves linearize``, ``uvwaves design-lqr``), ``verify``, ``bem``,
``monolithic``, ``bench``, ``crosscheck``.
"""
