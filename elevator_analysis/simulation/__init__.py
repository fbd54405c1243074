"""The one simulator: cases, the compiled closed loop, results and metrics.

- ``cases``: ``Case``, ``paper_cases``, TOML cases.
- ``simulator``: ``simulate``, ``simulate_batch``, ``compare`` (prepare → run → assemble).
- ``results``: the one list of signals, ``SimulationResult``, ``BatchResult``.
- ``metrics`` and ``_metrics``: MAE, RMSE, reductions, ride-quality metrics.
- ``spec``: ``Spec``, what counts as a run in spec, and the out-of-spec rate.
"""
