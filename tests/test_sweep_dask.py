"""The same seed gives bit-identical sweep results locally and on a Dask LocalCluster
(stand-in run functions for the machinery, then the real simulator).

The cluster uses real worker processes (``processes=True``, 2 workers, 1 thread each): that is
what checks that nothing in a chunk depends on the process it runs in. One cluster serves the
whole module to keep the test fast.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")

sys.path.insert(0, str(Path(__file__).parent))
import test_sweep as stand_in  # noqa: E402  (stand-in run functions)

from elevator_analysis.robustness.executors import open_executor  # noqa: E402
from elevator_analysis.robustness.sweep import SweepSpec, load_sweep_csv, run_sweep  # noqa: E402

SPEC = SweepSpec(chunk_size=4, seed=11, controllers=("fosmc-obs", "fosmc", "pismc"))


@pytest.fixture(scope="module")
def dask_executor():
    import cloudpickle

    # workers cannot import the test module: ship the stand-ins by value
    cloudpickle.register_pickle_by_value(stand_in)
    try:
        with open_executor(workers=2, scheduler="local") as ex:
            yield ex
    finally:
        cloudpickle.unregister_pickle_by_value(stand_in)


def test_local_and_dask_are_bit_identical(dask_executor, tmp_path):
    local = run_sweep(20, SPEC, run_fn=stand_in.fake_run, workers=1)
    out = tmp_path / "dask.csv"
    remote = run_sweep(20, SPEC, run_fn=stand_in.fake_run, executor=dask_executor, out=out)
    # exact equality, no tolerance (repr: a NaN oscillation of a short run equals itself)
    assert repr(remote.rows) == repr(local.rows)
    assert sorted(load_sweep_csv(out), key=lambda r: (r["controller"], r["run"])) == \
        sorted(local.rows, key=lambda r: (r["controller"], r["run"]))


def test_dask_retries_a_failed_chunk(dask_executor, tmp_path):
    run = functools.partial(stand_in.flaky_run, str(tmp_path))
    res = run_sweep(16, SPEC, run_fn=run, executor=dask_executor)
    assert len(list(tmp_path.iterdir())) == 6                # 2 chunks × 3 controllers failed
    assert res.rows == run_sweep(16, SPEC, run_fn=stand_in.fake_run, workers=1).rows


def test_real_simulation_on_dask_is_bit_identical(dask_executor):
    """The real simulator in fresh worker processes gives the same bits as in-process."""
    spec = SweepSpec(duration=1.5, h=2e-3, seed=5, chunk_size=3)
    local = run_sweep(6, spec, workers=1)
    remote = run_sweep(6, spec, executor=dask_executor)
    # exact equality, no tolerance (repr: a NaN oscillation of a short run equals itself)
    assert repr(remote.rows) == repr(local.rows)
