"""Sweep workers run their batches on their share of the cores (robustness/executors.py)."""

from __future__ import annotations

import os

import numba

from elevator_analysis.robustness import executors


def test_pool_workers_get_their_share_of_numba_threads():
    want = max(1, min(numba.config.NUMBA_NUM_THREADS, (os.cpu_count() or 1) // 2))
    pool = executors.RestartingProcessPool(2)
    try:
        got = {pool.submit(numba.get_num_threads).result(timeout=120) for _ in range(4)}
    finally:
        pool.shutdown()
    assert got == {want}
    assert executors._worker_threads(1) == min(numba.config.NUMBA_NUM_THREADS,
                                               os.cpu_count() or 1)
    assert executors._worker_threads(10 * (os.cpu_count() or 1)) == 1   # never zero
