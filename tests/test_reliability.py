"""Reliability (issue 16): nothing lost, nothing mixed, nothing left running, one-line errors.

Each test names the item of issue 16 it checks. The CLI runs in-process (``main(argv)``)
wherever that is enough; subprocesses only where signals or process trees are the point.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import time
from pathlib import Path

import pytest
from test_sweep import fake_run, interrupting_run

from elevator_analysis.cli import main
from elevator_analysis.errors import ElevatorAnalysisError
from elevator_analysis.sweep import SweepSpec, load_sweep_csv, run_sweep

ROOT = Path(__file__).resolve().parents[1]
SPEC = SweepSpec(chunk_size=4, seed=3)


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _alive(pid: int) -> bool:
    """Whether ``pid`` is a live process (a zombie counts as dead)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            state = fh.read().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state not in ("Z", "X")


def _descendants(pid: int) -> set[int]:
    """Every process whose ancestry reaches ``pid`` (read from /proc)."""
    parents: dict[int, int] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            with contextlib.suppress(OSError, IndexError):
                with open(f"/proc/{d}/stat") as fh:
                    parents[int(d)] = int(fh.read().rsplit(")", 1)[1].split()[1])
    out, frontier = set(), {pid}
    while frontier:
        frontier = {c for c, p in parents.items() if p in frontier} - out
        out |= frontier
    return out


def _one_line_error(capsys, argv) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2, (argv, code, err)
    assert len(lines) == 1, (argv, err)
    assert "Traceback" not in err
    return lines[0]


# ============================================================ item 2: validate first
@pytest.mark.parametrize("extra", [["--h", "0.05"], ["--duration", "0.0015", "--h", "0.001"],
                                   ["--h", "1e-9"]])
def test_item2_bad_settings_leave_the_old_results_untouched(tmp_path, capsys, extra):
    out = tmp_path / "s.csv"
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    before = out.read_bytes()
    _one_line_error(capsys, ["sweep", "--runs", "8", "--out", str(out), "--quiet", *extra])
    assert out.read_bytes() == before


def test_item2_sweep_and_case_accept_the_same_h():
    from elevator_analysis.cases import MAX_SAMPLE_PERIOD, Case

    with pytest.raises(ValueError, match="h must be in"):
        Case(h=0.05)
    with pytest.raises(ValueError, match="h must be in"):
        SweepSpec(h=0.05)
    SweepSpec(h=MAX_SAMPLE_PERIOD)                       # the case's largest h is the sweep's
    with pytest.raises(ValueError, match="duration must be at least"):
        SweepSpec(duration=0.0015, h=0.001)


def test_item2_replacing_a_sweep_keeps_the_old_file_until_the_new_one_completes(tmp_path):
    out = tmp_path / "s.csv"
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    before = out.read_bytes()
    counter = tmp_path / "count"
    other = SweepSpec(chunk_size=4, seed=4)
    with pytest.raises(KeyboardInterrupt, match="s.csv.partial"):
        run_sweep(8, other, run_fn=functools.partial(interrupting_run, str(counter), 2),
                  workers=1, out=out)
    assert out.read_bytes() == before                    # old results still readable
    assert len(load_sweep_csv(out.with_name("s.csv.partial"))) == 8   # 2 chunks of 4 kept
    # --resume continues the replacement, then swaps it in
    res = run_sweep(8, other, run_fn=fake_run, workers=1, out=out, resume=True)
    assert res.computed == 24 - 8
    assert not out.with_name("s.csv.partial").exists()
    assert load_sweep_csv(out) == run_sweep(8, other, run_fn=fake_run, workers=1).rows
    assert json.loads(out.with_name("s.csv.meta.json").read_text())["seed"] == 4


# ============================================================ item 3: lock, duplicates
def test_item3_a_second_writer_fails_at_once_naming_the_file_and_pid(tmp_path, capsys):
    import fcntl

    out = tmp_path / "s.csv"
    fd = os.open(tmp_path / "s.csv.lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.write(fd, b"4242\n")
    try:
        t0 = time.monotonic()
        with pytest.raises(ElevatorAnalysisError, match=r"s\.csv is in use .*PID 4242"):
            run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
        line = _one_line_error(capsys, ["sweep", "--runs", "4", "--out", str(out), "--quiet"])
        assert "PID 4242" in line and str(out) in line
        assert time.monotonic() - t0 < 30    # "at once": no waiting for the holder (loose)
        assert not out.exists()
    finally:
        os.close(fd)
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)     # released: works


def test_item3_and_14_resume_drops_duplicate_rows_and_says_how_many(tmp_path, capsys):
    out = tmp_path / "s.csv"
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    lines = out.read_text().splitlines(keepends=True)
    out.write_text("".join(lines + lines[1:6]))           # 5 rows written twice
    res = run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert res.dropped_duplicates == 5 and res.computed == 0
    assert len(load_sweep_csv(out)) == 24                 # gone from the file for good
    again = run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert again.dropped_duplicates == 0
    # and on the command line, in one progress line
    out.write_text(out.read_text() + "".join(lines[1:3]))
    code = main(["sweep", "--runs", "8", "--chunk-size", "4", "--seed", "3", "--out", str(out),
                 "--resume", "--workers", "1", "--controller", "all"])
    err = capsys.readouterr().err
    # settings differ from SPEC's fake run? no: same spec, so resume runs and reports
    assert code == 0 and "dropped 2 duplicate" in err


# ============================================================ item 14: meta and CSV
@pytest.mark.parametrize("meta", ["[1, 2]", "42", '"text"', "{not json", b"\xff\xfe"])
def test_item14_and_16_damaged_meta_file_is_one_line_naming_it(tmp_path, capsys, meta):
    out = tmp_path / "s.csv"
    run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out)
    mp = tmp_path / "s.csv.meta.json"
    mp.write_bytes(meta if isinstance(meta, bytes) else meta.encode())
    with pytest.raises(ValueError, match="s.csv.meta.json"):
        run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    line = _one_line_error(capsys, ["sweep", "--runs", "4", "--out", str(out), "--resume"])
    assert "s.csv.meta.json" in line


def test_item16_bad_csv_value_names_the_file_line_and_column(tmp_path):
    out = tmp_path / "s.csv"
    run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out)
    lines = out.read_text().splitlines(keepends=True)
    lines[3] = lines[3].replace(lines[3].split(",")[2], "oops", 1)
    out.write_text("".join(lines))
    with pytest.raises(ValueError, match=r"s\.csv: line 4: column 'rmse' holds 'oops'"):
        run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
