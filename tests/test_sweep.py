"""Sweep machinery with a stand-in run function: sampling, chunking, executors, CSV,
resume after an interruption, retries and error paths (no simulator needed)."""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import functools
import math
import os
from pathlib import Path

import numpy as np
import pytest

import elevator_analysis as ea
from elevator_analysis.errors import ElevatorAnalysisError
from elevator_analysis.robustness.distributions import Uncertainty, parse_distribution, sample_runs
from elevator_analysis.robustness.executors import (
    ChunkFailedError,
    CsvAppender,
    SerialExecutor,
    chunk_runs,
    end_pool,
    open_executor,
    read_csv_rows,
    run_chunks,
)
from elevator_analysis.robustness.sweep import (
    SweepSpec,
    _result_rows,
    load_sweep_csv,
    run_sweep,
    summarize,
    sweep_columns,
)


def fake_run(spec: SweepSpec, name: str, runs) -> list[dict]:
    """Stand-in for evaluate_chunk: metrics are a deterministic function of the samples."""
    s = sample_runs(np.asarray(runs), spec.seed, spec.uncertainty)
    off = {"fosmc-obs": 0.0, "fosmc": 1.0, "pismc": 2.0, "pismc-obs": 3.0, "pi": 4.0}[name]
    metrics = []
    for j in range(len(s["run"])):
        x = s["payload"][j] * 1e-4 + s["noise_std"][j] + off
        metrics.append({"rmse": x, "mae": 0.8 * x, "car_rmse": 1.1 * x, "car_mae": x,
                        "peak_torque": 100 * x, "torque_variation": 1e3 * x,
                        "saturated_fraction": 0.0, "ride_peak_acceleration": x,
                        "ride_peak_jerk": x, "ride_a95": x, "oscillation": 1e-3 * x,
                        "diverged": s["payload"][j] > 1500})
    return _result_rows(name, s, metrics, spec.uncertainty)


def interrupting_run(counter: str, k: int, spec, name, runs):
    """Computes k chunks, then behaves like Ctrl-C."""
    p = Path(counter)
    n = int(p.read_text()) if p.exists() else 0
    if n >= k:
        raise KeyboardInterrupt
    p.write_text(str(n + 1))
    return fake_run(spec, name, runs)


def flaky_run(marker_dir: str, spec, name, runs):
    """Fails the first attempt of every chunk starting at an odd multiple of the chunk size
    (a marker file per chunk makes this work across processes)."""
    marker = Path(marker_dir) / f"{name}-{int(runs[0])}"
    if int(runs[0]) % 8 == 4 and not marker.exists():
        marker.write_text("failed once")
        raise RuntimeError("injected worker failure")
    return fake_run(spec, name, runs)


def dying_run(marker_dir: str, spec, name, runs):
    """The worker process dies (as if killed) on the first attempt of the chunk at run 4."""
    marker = Path(marker_dir) / f"{name}-{int(runs[0])}"
    if int(runs[0]) == 4 and name == "fosmc" and not marker.exists():
        marker.write_text("died once")
        os._exit(1)
    return fake_run(spec, name, runs)


def always_fails(spec, name, runs):
    raise RuntimeError("broken")


SPEC = SweepSpec(chunk_size=4, seed=3, controllers=("fosmc-obs", "fosmc", "pismc"))


def test_sampling_is_per_run_deterministic():
    a = sample_runs(20, seed=5)
    b = sample_runs(range(10, 20), seed=5)
    for k in a:
        assert np.array_equal(a[k][10:], b[k])          # exact: same generator per run
    c = sample_runs(20, seed=6)
    assert not np.array_equal(a["payload"], c["payload"])


def test_distributions_respect_their_support():
    s = sample_runs(500, seed=0)
    u = Uncertainty()
    for name in u.names():
        lo, hi = getattr(u, name).support
        assert np.all((s[name] >= lo) & (s[name] <= hi)), name
    # truncated normal: the sample mean of 500 draws is within 4 standard errors
    sd = 1.25 * 0.94   # sd of a normal truncated at ±3 sd is 0.986 sd; 0.94 is conservative
    assert abs(s["sheave_inertia"].mean() - 25.0) < 4 * sd / math.sqrt(500)


@pytest.mark.parametrize("text", ["weird(1,2)", "uniform(1)", "uniform(2, 1)", "normal(0,-1)",
                                  "uniform(a, b)", "lognormal(-1, 1)", "nonsense"])
def test_bad_distribution_names_the_key(text):
    with pytest.raises(ValueError, match="payload"):
        Uncertainty().with_overrides({"payload": text})


def test_unknown_parameter_and_out_of_range_support():
    with pytest.raises(ValueError, match="unknown uncertain parameter"):
        Uncertainty().with_overrides({"mass": "fixed(1)"})
    with pytest.raises(ValueError, match="payload"):
        Uncertainty(payload=parse_distribution("uniform(-5, 10)"))


def test_runs_must_be_positive():
    with pytest.raises(ValueError, match="> 0"):
        sample_runs(0, seed=1)
    with pytest.raises(ValueError, match="> 0"):
        run_sweep(-3, SPEC, run_fn=fake_run, workers=1)


def test_unknown_controller():
    with pytest.raises(ValueError, match="unknown controller 'lqr'"):
        SweepSpec(controllers=("lqr",))


def test_chunking_does_not_change_results():
    a = run_sweep(12, SPEC, run_fn=fake_run, workers=1)
    b = run_sweep(12, SweepSpec(chunk_size=5, seed=3, controllers=SPEC.controllers),
                  run_fn=fake_run, workers=1)
    assert a.rows == b.rows
    assert len(a.rows) == 36 and a.computed == 36


def test_process_pool_equals_in_process():
    a = run_sweep(12, SPEC, run_fn=fake_run, workers=1)
    with cf.ProcessPoolExecutor(max_workers=2) as ex:
        b = run_sweep(12, SPEC, run_fn=fake_run, executor=ex)
    assert a.rows == b.rows                                # bit-identical


def test_csv_roundtrip_is_bit_exact(tmp_path):
    out = tmp_path / "s.csv"
    res = run_sweep(10, SPEC, run_fn=fake_run, workers=1, out=out)
    header, raw = read_csv_rows(out)
    assert header == sweep_columns()
    assert "run" in header and "rmse" in header
    assert len(raw) == 30
    back = sorted(load_sweep_csv(out), key=lambda r: (r["controller"], r["run"]))
    assert back == sorted(res.rows, key=lambda r: (r["controller"], r["run"]))


def test_resume_after_interruption_computes_only_missing(tmp_path):
    out = tmp_path / "s.csv"
    counter = tmp_path / "count"
    run = functools.partial(interrupting_run, str(counter), 4)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(16, SPEC, run_fn=run, workers=1, out=out)
    partial_rows = load_sweep_csv(out)
    assert len(partial_rows) == 4 * 4                  # 4 finished chunks of 4, none lost
    # resume with a function that counts what it computes
    counter.unlink()
    run = functools.partial(interrupting_run, str(counter), 100)
    res = run_sweep(16, SPEC, run_fn=run, workers=1, out=out, resume=True)
    n_chunks = int(counter.read_text())
    assert n_chunks == 3 * 16 // 4 - 4                 # only the missing chunks
    assert res.computed == 48 - 16
    full = run_sweep(16, SPEC, run_fn=fake_run, workers=1)
    assert res.rows == full.rows                       # identical to an uninterrupted sweep
    assert sorted((r["controller"], r["run"]) for r in load_sweep_csv(out)) == \
        sorted((r["controller"], r["run"]) for r in full.rows)


def test_resume_drops_a_half_written_row(tmp_path):
    out = tmp_path / "s.csv"
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    text = out.read_text()
    lines = text.splitlines(keepends=True)
    out.write_text("".join(lines[:-1]) + lines[-1][:10])       # a kill inside a write
    res = run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert res.computed == 1
    assert out.read_text() .count("\n") == 25 and len(load_sweep_csv(out)) == 24


def test_resume_refuses_other_settings(tmp_path):
    out = tmp_path / "s.csv"
    run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out)
    with pytest.raises(ValueError, match="different settings"):
        run_sweep(4, SweepSpec(seed=4, chunk_size=4), run_fn=fake_run, workers=1, out=out,
                  resume=True)


def test_meta_file_records_the_information_and_resume_refuses_another_level(tmp_path):
    import json

    out = tmp_path / "s.csv"
    run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out)
    meta = out.with_name(out.name + ".meta.json")
    levels = json.loads(meta.read_text())["information"]
    assert levels == {n: "paper" for n in SPEC.controllers}
    assert run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True).computed == 12
    other = dataclasses.replace(SPEC, information="weighing")
    with pytest.raises(ValueError, match=r"different settings: information levels "
                                         r"fosmc-obs paper.*this sweep asks fosmc-obs weighing"):
        run_sweep(12, other, run_fn=fake_run, workers=1, out=out, resume=True)


def test_sweep_spec_refuses_an_unknown_level():
    with pytest.raises(ValueError, match=r"information must be one of \['paper'"):
        SweepSpec(information="full")
    with pytest.raises(ValueError, match="information given for unknown controller 'lqr'"):
        SweepSpec(information={"lqr": "paper"})


def test_failed_chunk_is_retried(tmp_path):
    run = functools.partial(flaky_run, str(tmp_path))
    with cf.ProcessPoolExecutor(max_workers=2) as ex:
        res = run_sweep(16, SPEC, run_fn=run, executor=ex)
    assert len(list(tmp_path.iterdir())) == 2 * 3      # chunks starting at 4 and 12, 3 ctrls
    assert res.rows == run_sweep(16, SPEC, run_fn=fake_run, workers=1).rows


def test_dead_worker_process_is_replaced_and_its_chunk_retried(tmp_path):
    run = functools.partial(dying_run, str(tmp_path))
    with open_executor(workers=2) as ex:
        res = run_sweep(16, SPEC, run_fn=run, executor=ex)
        assert ex.restarts >= 1
    assert res.rows == run_sweep(16, SPEC, run_fn=fake_run, workers=1).rows


@pytest.mark.skipif(not Path("/dev/shm").is_dir(),
                    reason="POSIX named semaphores are files in /dev/shm on Linux only")
def test_an_ended_pool_has_released_its_named_semaphores():
    """A spawn pool's queues hold named semaphores; once ``end_pool`` returns they are
    unlinked, so a process ending at once (``os._exit``) leaves none to the resource
    tracker (which would warn about them after the command's last line)."""
    import multiprocessing as mp
    import time

    pool = cf.ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"))
    pool.submit(time.sleep, 60)                          # a running task, ended with it
    locks = [getattr(q, a) for q in (pool._call_queue, pool._result_queue)
             for a in ("_rlock", "_wlock", "_sem") if getattr(q, a, None) is not None]
    files = [Path("/dev/shm") / f"sem.{lock._semlock.name.lstrip('/')}" for lock in locks]
    del locks                                            # no reference kept here
    assert len(files) == 5 and all(f.exists() for f in files)   # seen while it runs
    end_pool(pool)
    assert [f for f in files if f.exists()] == []


def test_chunk_failing_after_retries_raises():
    with pytest.raises(ChunkFailedError, match="failed 3 times"):
        run_sweep(4, SPEC, run_fn=always_fails, workers=1, retries=2)


def test_run_chunks_generic_and_csv_appender(tmp_path):
    got = {}
    run_chunks(divmod, [(7, 2), (9, 4)], SerialExecutor(), lambda i, r: got.update({i: r}))
    assert got == {0: (3, 1), 1: (2, 1)}
    assert [c.tolist() for c in chunk_runs([5, 6, 7], 2)] == [[5], [6, 7]]   # aligned on 2
    with pytest.raises(ValueError):
        chunk_runs([1], 0)
    p = tmp_path / "a.csv"
    CsvAppender(p, ["run", "x"]).append([{"run": 1, "x": 0.1 + 0.2}])
    with pytest.raises(ValueError, match="columns"):
        CsvAppender(p, ["run", "y"])
    assert read_csv_rows(p)[1] == [{"run": "1", "x": repr(0.1 + 0.2)}]


def test_summary_statistics():
    res = run_sweep(40, SweepSpec(seed=1, chunk_size=10), run_fn=fake_run, workers=1)
    summ = res.summary()
    assert set(summ) == {"fosmc-obs", "fosmc", "pismc", "pismc-obs", "pi"}
    div = res.column("diverged", "fosmc")
    assert summ["fosmc"]["divergence_rate"] == pytest.approx(div.mean(), abs=0)
    ok = res.column("rmse", "fosmc")[div == 0]
    assert summ["fosmc"]["rmse"]["median"] == np.median(ok)
    assert summarize([])  == {}


def test_summary_counts_out_of_spec_runs_with_divergence_as_their_part():
    res = run_sweep(40, SweepSpec(seed=1, chunk_size=10), run_fn=fake_run, workers=1)
    # the limit at the median of fake_run's rmse: about half of the runs pass it
    rows = [r for r in res.rows if r["controller"] == "fosmc-obs"]
    limit = float(np.median([r["rmse"] for r in rows]))
    spec = ea.Spec(max_rmse=limit)
    s = res.summary(spec)["fosmc-obs"]
    div = np.array([r["diverged"] for r in rows], dtype=bool)
    over = np.array([r["rmse"] > limit for r in rows]) & ~div
    assert s["divergence_rate"] == s["out_of_spec"]["diverged"] == div.mean()
    assert s["out_of_spec"]["rmse"] == over.mean()
    assert s["out_of_spec_rate"] == (div | over).mean() > div.mean()
    # the sweep's own limits are the default of summary()
    res2 = run_sweep(40, SweepSpec(seed=1, chunk_size=10, limits=spec), run_fn=fake_run,
                     workers=1)
    assert res2.summary()["fosmc-obs"] == s
    assert "limits" not in res2.spec.to_dict()          # limits judge rows, not make them


def test_unreachable_scheduler_is_a_quick_clear_error():
    with pytest.raises(ElevatorAnalysisError, match="cannot reach the Dask scheduler"):
        with open_executor(scheduler="tcp://127.0.0.1:1", timeout=1.0):
            pass


def test_bad_workers():
    with pytest.raises(ValueError, match="workers"):
        with open_executor(workers=0):
            pass
