"""The sweep with the real simulator and controllers (short runs: 1–2 s at h = 2 ms).

- (a chunk equals its single-run chunks, and per-run gains in one batch equal separate runs:
  the one parametrised test in ``test_kernels.py``);
- the same seed gives bit-identical rows in-process and on a process pool (Dask:
  ``test_sweep_dask.py``);
- an interrupted real sweep resumes to the same rows.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from elevator_analysis.robustness.sweep import (
    SweepSpec,
    evaluate_chunk,
    load_sweep_csv,
    run_sweep,
)

SPEC = SweepSpec(duration=1.5, h=2e-3, seed=5, chunk_size=3)
METRICS = ("rmse", "mae", "car_rmse", "car_mae", "peak_torque", "torque_variation",
           "saturated_fraction", "ride_peak_jerk")


def test_process_pool_equals_in_process():
    local = run_sweep(6, SPEC, workers=1)
    pooled = run_sweep(6, SPEC, workers=2)
    # bit-identical; repr compares floats exactly and a NaN (the oscillation of a run too
    # short for its window) as equal to itself
    assert repr(pooled.rows) == repr(local.rows)


def _interrupt_after(counter: str, k: int, spec, name, runs):
    p = Path(counter)
    n = int(p.read_text()) if p.exists() else 0
    if n >= k:
        raise KeyboardInterrupt
    p.write_text(str(n + 1))
    return evaluate_chunk(spec, name, runs)


def test_interrupted_real_sweep_resumes_to_the_same_rows(tmp_path):
    spec = SweepSpec(controllers=("fosmc-obs",), duration=1.0, h=2e-3, seed=9, chunk_size=2)
    out = tmp_path / "s.csv"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(7, spec, workers=1, out=out,
                  run_fn=functools.partial(_interrupt_after, str(tmp_path / "n"), 2))
    assert sorted(r["run"] for r in load_sweep_csv(out)) == [0, 1, 2, 3]
    resumed = run_sweep(7, spec, workers=1, out=out, resume=True)
    assert resumed.computed == 3
    # bit-identical (repr: NaN equal to itself)
    assert repr(resumed.rows) == repr(run_sweep(7, spec, workers=1).rows)
    assert np.array_equal(np.sort([r["run"] for r in load_sweep_csv(out)]), np.arange(7))
