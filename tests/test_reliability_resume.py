"""Sweeps and their results file: nothing lost, nothing mixed, nothing trusted that was not
checked. Settings are checked before the file is touched, a replaced file is kept until its
successor completes, one sweep writes a file at a time, and a resumed file's every row is
checked against the sweep's settings (its sampled parameters recomputed from the seed)."""

from __future__ import annotations

import fcntl
import functools
import json
import os
import time

import pytest
from _reliability import one_line_error
from test_sweep import fake_run, interrupting_run

from elevator_analysis.cli import main
from elevator_analysis.errors import ElevatorAnalysisError
from elevator_analysis.robustness.sweep import CONTROLLERS, SweepSpec, load_sweep_csv, run_sweep

SPEC = SweepSpec(chunk_size=4, seed=3)


@pytest.mark.parametrize("extra", [["--h", "0.05"], ["--duration", "0.0015", "--h", "0.001"],
                                   ["--h", "1e-9"]])
def test_bad_sweep_settings_leave_the_old_results_untouched(tmp_path, capsys, extra):
    out = tmp_path / "s.csv"
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    before = out.read_bytes()
    one_line_error(capsys, ["sweep", "--runs", "8", "--out", str(out), "--quiet", *extra])
    assert out.read_bytes() == before


def test_a_sweep_accepts_exactly_the_sample_periods_a_case_accepts():
    from elevator_analysis.simulation.cases import MAX_SAMPLE_PERIOD, Case

    with pytest.raises(ValueError, match="h must be in"):
        Case(h=0.05)
    with pytest.raises(ValueError, match="h must be in"):
        SweepSpec(h=0.05)
    SweepSpec(h=MAX_SAMPLE_PERIOD)                       # the case's largest h is the sweep's
    with pytest.raises(ValueError, match="duration must be at least"):
        SweepSpec(duration=0.0015, h=0.001)


def test_replacing_a_sweep_keeps_the_old_file_until_the_new_one_completes(tmp_path):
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
    assert res.computed == 8 * len(CONTROLLERS) - 8
    assert not out.with_name("s.csv.partial").exists()
    assert load_sweep_csv(out) == run_sweep(8, other, run_fn=fake_run, workers=1).rows
    assert json.loads(out.with_name("s.csv.meta.json").read_text())["seed"] == 4


def test_a_second_writer_fails_at_once_naming_the_file_and_pid(tmp_path, capsys):
    out = tmp_path / "s.csv"
    fd = os.open(tmp_path / "s.csv.lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.write(fd, b"4242\n")
    try:
        t0 = time.monotonic()
        with pytest.raises(ElevatorAnalysisError, match=r"s\.csv is in use .*PID 4242"):
            run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
        line = one_line_error(capsys, ["sweep", "--runs", "4", "--out", str(out), "--quiet"])
        assert "PID 4242" in line and str(out) in line
        assert time.monotonic() - t0 < 30    # "at once": no waiting for the holder (loose)
        assert not out.exists()
    finally:
        os.close(fd)
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)     # released: works


def test_resume_drops_duplicate_rows_and_says_how_many(tmp_path, capsys):
    out = tmp_path / "s.csv"
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    lines = out.read_text().splitlines(keepends=True)
    out.write_text("".join(lines + lines[1:6]))           # 5 rows written twice
    res = run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert res.dropped_duplicates == 5 and res.computed == 0
    assert len(load_sweep_csv(out)) == 8 * len(CONTROLLERS)   # gone from the file for good
    again = run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert again.dropped_duplicates == 0
    # and on the command line, in one progress line (the same settings as SPEC's)
    out.write_text(out.read_text() + "".join(lines[1:3]))
    code = main(["sweep", "--runs", "8", "--chunk-size", "4", "--seed", "3", "--out", str(out),
                 "--resume", "--workers", "1", "--controller", "all"])
    err = capsys.readouterr().err
    assert code == 0 and "dropped 2 duplicate" in err


@pytest.mark.parametrize("meta", ["[1, 2]", "42", '"text"', "{not json", b"\xff\xfe",
                                  '{"a": ' * 100 + "1" + "}" * 100, '{"seed": NaN}'])
def test_a_damaged_meta_file_is_one_line_naming_it(tmp_path, capsys, meta):
    out = tmp_path / "s.csv"
    run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out)
    mp = tmp_path / "s.csv.meta.json"
    mp.write_bytes(meta if isinstance(meta, bytes) else meta.encode())
    before = out.read_bytes()
    with pytest.raises(ValueError, match="s.csv.meta.json"):
        run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    line = one_line_error(capsys, ["sweep", "--runs", "4", "--out", str(out), "--resume"])
    assert "s.csv.meta.json" in line
    assert out.read_bytes() == before


@pytest.mark.parametrize("levels", [None, {"pi": "weighing"}, {"pi": "paper", "fosmc": "x"}],
                         ids=["none-recorded", "another-level", "another-controller-set"])
def test_resume_refuses_rows_of_other_information_levels_and_changes_nothing(tmp_path, capsys,
                                                                             levels):
    spec = SweepSpec(chunk_size=4, seed=3, controllers=("pi",))
    out = tmp_path / "s.csv"
    run_sweep(4, spec, run_fn=fake_run, workers=1, out=out)
    mp = tmp_path / "s.csv.meta.json"
    meta = json.loads(mp.read_text())
    if levels is None:
        del meta["information"]
    else:
        meta["information"] = levels
    mp.write_text(json.dumps(meta))
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(ValueError, match=r"information levels .* this sweep asks pi paper"):
        run_sweep(4, spec, run_fn=fake_run, workers=1, out=out, resume=True)
    line = one_line_error(capsys, ["sweep", "--runs", "4", "--chunk-size", "4", "--seed", "3",
                                   "--controller", "pi", "--out", str(out), "--resume",
                                   "--workers", "1", "--quiet"])
    assert "information levels" in line and "s.csv.meta.json" in line
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before   # unchanged


def test_a_bad_csv_value_names_the_file_line_and_column(tmp_path):
    out = tmp_path / "s.csv"
    run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out)
    lines = out.read_text().splitlines(keepends=True)
    lines[3] = lines[3].replace(lines[3].split(",")[2], "oops", 1)
    out.write_text("".join(lines))
    with pytest.raises(ValueError, match=r"s\.csv: line 4: column 'rmse' holds 'oops'"):
        run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)


# ============================================================ foreign and malformed rows
def _other_seed_row(out, cols, row):
    """The same controller and run, drawn from another seed."""
    other = run_sweep([int(row["run"])], SweepSpec(chunk_size=4, seed=4),
                      run_fn=fake_run, workers=1).rows
    match = next(r for r in other if r["controller"] == row["controller"])
    from elevator_analysis.io import format_value

    return {c: format_value(match[c]) for c in cols}


def _set(**changes):
    return lambda out, cols, row: {**row, **changes}


def _scaled(col: str, factor: float):
    return lambda out, cols, row: {**row, col: repr(float(row[col]) * factor)}


# Each: how a row of a finished 8-run sweep is changed, and what the refusal must say.
FOREIGN_ROWS = {
    "a row of another seed": (_other_seed_row, "not the one run"),
    "a controller not in the sweep": (_set(controller="lqr"), "controller 'lqr' is not one"),
    "a negative run index": (_set(run="-3"), "run '-3' is not a run index"),
    "a 24-digit run index": (_set(run="1" * 24), "is not a run index"),
    "a fractional run index": (_set(run="1.5"), "run '1.5' is not a run index"),
    "a run index past MAX_RUNS": (_set(run="1000000"), "run '1000000' is not a run index"),
    "another noise seed": (_set(noise_seed="12345"), "noise_seed 12345 is not the one"),
    "a noise seed of 30 digits": (_set(noise_seed="9" * 30), "is not a seed"),
    "a payload changed in its 9th digit": (_scaled("payload", 1 + 1e-9),
                                           "sampled payload"),
    "a rope stiffness off by 1 %": (_scaled("rope_axial_stiffness", 1.01),
                                    "sampled rope_axial_stiffness"),
    "an infinite sampled parameter": (_set(payload="inf"), "not a finite number"),
    "diverged neither 0 nor 1": (_set(diverged="2"), "diverged holds '2'"),
    "a metric that is not a number": (_set(mae="fast"), "column 'mae' holds 'fast'"),
}


@pytest.mark.parametrize("case", FOREIGN_ROWS, ids=lambda k: k.replace(" ", "-"))
def test_a_foreign_or_malformed_row_stops_the_resume_and_changes_nothing(tmp_path, capsys,
                                                                         case):
    import csv
    import io

    change, reason = FOREIGN_ROWS[case]
    out = tmp_path / "s.csv"
    run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    text = out.read_text()
    rows = list(csv.DictReader(io.StringIO(text)))
    cols = list(rows[0])
    rows[5] = change(out, cols, rows[5])                 # line 7 of the file
    buf = io.StringIO()
    w = csv.DictWriter(buf, cols, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    out.write_text(buf.getvalue())
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(ValueError) as err:
        run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert f"{out}: line 7: " in str(err.value) and reason in str(err.value), err.value
    line = one_line_error(capsys, ["sweep", "--runs", "8", "--chunk-size", "4", "--seed",
                                   "3", "--out", str(out), "--resume", "--workers", "1",
                                   "--quiet"])
    assert "line 7" in line and reason in line
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before   # unchanged


@pytest.mark.parametrize("damage, reason", [
    (lambda t: t.replace("\n", "\n" + "x" * 200_000 + ",", 1), "field larger than"),
    (lambda t: t[:200].encode() + b"\xff\xfe" + t[200:].encode(), "not UTF-8"),
    (lambda t: t + "pi,1,2\n", "has 3 fields"),
], ids=["a-200-kB-field", "a-byte-that-is-not-utf-8", "a-short-line"])
def test_a_damaged_results_file_is_one_line_naming_it_and_left_alone(tmp_path, capsys,
                                                                     damage, reason):
    out = tmp_path / "s.csv"
    run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out)
    data = damage(out.read_text())
    out.write_bytes(data if isinstance(data, bytes) else data.encode())
    before = out.read_bytes()
    line = one_line_error(capsys, ["sweep", "--runs", "4", "--chunk-size", "4", "--seed",
                                   "3", "--out", str(out), "--resume", "--workers", "1",
                                   "--quiet"])
    assert str(out) in line and reason in line, line
    assert out.read_bytes() == before


# ============================================================ dying before the meta file
def _full_disk_at(monkeypatch, target: str):
    """Make the write of the meta file, or of the CSV's header, fail as on a full disk."""
    import elevator_analysis.robustness.executors as executors
    import elevator_analysis.robustness.sweep_store as store

    def no_space(*args, **kwargs):
        raise OSError(28, "cannot write: No space left on device")

    if target == "meta":
        monkeypatch.setattr(store, "atomic_write_text", no_space)
    else:
        monkeypatch.setattr(executors.CsvAppender, "_write", no_space)


@pytest.mark.parametrize("target", ["meta", "header"])
def test_a_sweep_dying_at_its_start_leaves_nothing_resume_refuses(tmp_path, monkeypatch,
                                                                  target):
    out = tmp_path / "s.csv"
    with monkeypatch.context() as m:
        _full_disk_at(m, target)
        with pytest.raises(OSError, match="No space left"):
            run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    assert not out.exists()                              # no header-only CSV
    assert not out.with_name("s.csv.meta.json").exists()
    res = run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert res.computed == 8 * len(CONTROLLERS)
    assert load_sweep_csv(out) == run_sweep(8, SPEC, run_fn=fake_run, workers=1).rows


def test_a_header_only_file_without_settings_is_started_afresh_by_resume(tmp_path):
    """The state a sweep that dies between its header and its settings would leave."""
    from elevator_analysis.robustness.sweep import sweep_columns

    out = tmp_path / "s.csv"
    out.write_text(",".join(sweep_columns()) + "\n")
    res = run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert res.computed == 4 * len(CONTROLLERS)
    assert out.with_name("s.csv.meta.json").exists()


def test_a_full_disk_mid_sweep_takes_back_the_chunk_and_names_the_file(tmp_path,
                                                                       monkeypatch):
    import elevator_analysis.robustness.executors as executors

    out = tmp_path / "s.csv"
    real_write, calls = os.write, []

    def write(fd, data):
        calls.append(len(data))
        if len(calls) == 3:                              # the second chunk's rows
            real_write(fd, bytes(data)[: len(data) // 2])   # half of it reaches the disk
            raise OSError(28, "No space left on device")
        return real_write(fd, data)

    monkeypatch.setattr(executors.os, "write", write)
    with pytest.raises(OSError) as err:
        run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out)
    monkeypatch.undo()
    assert str(out) in str(err.value) and "No space left" in str(err.value)
    assert len(load_sweep_csv(out)) == 4                 # the first chunk, whole
    res = run_sweep(8, SPEC, run_fn=fake_run, workers=1, out=out, resume=True)
    assert load_sweep_csv(out) == run_sweep(8, SPEC, run_fn=fake_run, workers=1).rows
    assert res.computed == 8 * len(CONTROLLERS) - 4
