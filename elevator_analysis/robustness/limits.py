"""The sizes a sweep or a tuning may have: checked before anything is allocated.

A module of plain numbers (no numpy, no compiled code), so that the command line can state
and check them while it parses its arguments. :mod:`elevator_analysis.robustness.sweep`
re-exports the sweep's.

Examples
--------
>>> MAX_RUNS, MAX_CHUNK_SIZE
(1000000, 10000)
"""

from __future__ import annotations

__all__ = ["MAX_RUNS", "MAX_CHUNK_SIZE", "MAX_BATCH_SAMPLES", "MAX_SEED", "MAX_DURATION",
           "MAX_WORKERS", "MAX_RETRIES", "MAX_TIMEOUT", "MAX_BUDGET", "MAX_POPULATION",
           "MAX_CSV_BYTES"]

MAX_RUNS = 1_000_000
"""Most runs per controller in one sweep: the rows of a sweep are held in memory (about
1 kB each), so a million runs of five controllers is about 5 GB. Checked before anything
is allocated."""

MAX_CHUNK_SIZE = 10_000
"""Most runs per chunk (one batch simulation of ``chunk_size`` loops)."""

MAX_BATCH_SAMPLES = 20_000_000
"""Most ``chunk_size × samples per run`` of one chunk's batch simulation (the default 100
runs of 10 s at 1 ms are 1 000 100), which bounds a worker's memory near 1-2 GB."""

MAX_SEED = 2**63 - 1
"""Largest seed of a sweep or a tuning (a signed 64-bit integer)."""

MAX_DURATION = 3600.0
"""Longest simulated run of a sweep or a tuning [s] (an hour)."""

MAX_WORKERS = 512
"""Most local worker processes (or Dask ``LocalCluster`` workers) of one sweep."""

MAX_RETRIES = 100
"""Most retries of a failed chunk."""

MAX_TIMEOUT = 3600.0
"""Longest wait for a Dask scheduler [s]."""

MAX_BUDGET = 100_000
"""Most candidate gain sets one controller's tuning evaluates (``tune --budget``, the
report's ``tuning_budget``); the default single-objective budget is 60, the Pareto one
1000."""

MAX_POPULATION = 10_000
"""Largest NSGA-II population of ``tune --pareto``."""

MAX_CSV_BYTES = 8 * 2**30
"""Largest sweep CSV read back (8 GiB): a million runs of five controllers, at about 360
bytes a row, are some 1.8 GB."""
