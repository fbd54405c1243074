"""Reliability (issue 16): nothing lost, nothing mixed, nothing left running, one-line errors.

Each test names the item of issue 16 it checks. The CLI runs in-process (``main(argv)``)
wherever that is enough; subprocesses only where signals or process trees are the point.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import signal
import subprocess
import sys
import textwrap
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


# ============================================================ item 1: atomic report
def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _fake_old_report(folder: Path) -> dict[str, bytes]:
    """An earlier report, by hand: the pages plus a figure and a table no new run makes."""
    (folder / "figures").mkdir(parents=True)
    (folder / "tables").mkdir()
    (folder / "index.html").write_text("<html>old run</html>")
    (folder / "report.md").write_text("# old run\n")
    (folder / "metrics.json").write_text('{"meta": {"run": "old"}}')
    (folder / "figures" / "stale_bode.png").write_bytes(b"old png")
    (folder / "tables" / "stale.csv").write_text("a,b\n1,2\n")
    return _snapshot(folder)


def _stages(folder: Path) -> list[Path]:
    return list(folder.parent.glob(f".{folder.name}.building-*"))


def _start_report(out: Path, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "elevator_analysis", "report", "--quick", "--out", str(out),
           *extra]
    return subprocess.Popen(cmd, cwd=out.parent, env=_env(), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _wait_for_figures_in_stage(proc: subprocess.Popen, out: Path, timeout: float = 120) -> bool:
    """Wait until the running report has written figures into its staging folder (the
    moment that used to mix two runs); False if it finished first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if any(list((s / "figures").glob("*.png")) for s in _stages(out)):
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_item1_and_4_interrupted_report_leaves_the_old_one_whole_and_no_stage(tmp_path, sig):
    out = tmp_path / "R"
    before = _fake_old_report(out)
    proc = _start_report(out, "--section", "model", "--section", "profiles")
    try:
        started = _wait_for_figures_in_stage(proc, out)
        if started:
            os.killpg(proc.pid, sig) if sig == signal.SIGINT else os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=120)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    if not started:
        pytest.skip("the report finished before it could be interrupted")
    assert proc.returncode == (130 if sig == signal.SIGINT else 143), err
    assert _snapshot(out) == before                       # the old report, untouched
    assert _stages(out) == []                             # nothing left behind
    last = [x for x in err.splitlines() if x.strip()][-1]
    assert last.startswith("elevator-analysis: ") and "Traceback" not in err
    assert ("terminated" if sig == signal.SIGTERM else "interrupted") in last


def test_item1_and_4_sigkilled_report_keeps_the_old_one_and_leaves_no_process(tmp_path,
                                                                              capsys):
    out = tmp_path / "R"
    before = _fake_old_report(out)
    proc = _start_report(out, "--section", "model", "--section", "profiles")
    try:
        started = _wait_for_figures_in_stage(proc, out)
        kids = _descendants(proc.pid)
        if started:
            os.kill(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=60)
        deadline = time.monotonic() + 5                   # item 4: no survivor within 5 s
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        survivors = [k for k in kids if _alive(k)]
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    if not started:
        pytest.skip("the report finished before it could be killed")
    assert kids, "the report had no worker processes to check"
    assert survivors == []
    assert _snapshot(out) == before
    # a later run replaces the old report as a whole: no stale files, no leftover stage
    assert main(["report", "--quick", "--section", "model", "--section", "model",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    files = _snapshot(out)
    assert "figures/stale_bode.png" not in files and "tables/stale.csv" not in files
    assert b"old run" not in files["index.html"]
    assert json.loads(files["metrics.json"])["model"]          # the new section is there
    assert _stages(out) == []


@pytest.mark.parametrize("setup, match", [
    ("file", "is a file"), ("foreign", "holds no report"), ("cwd", "working directory")])
def test_item1_report_refuses_a_folder_it_must_not_replace(tmp_path, capsys, monkeypatch,
                                                           setup, match):
    out = tmp_path / "R"
    if setup == "file":
        out.write_text("not a folder")
    elif setup == "foreign":
        out.mkdir()
        (out / "thesis.tex").write_text("precious")
    else:
        out.mkdir()
        monkeypatch.chdir(out)
        out = Path(".")
    t0 = time.perf_counter()
    line = _one_line_error(capsys, ["report", "--quick", "--section", "model", "--out",
                                    str(out)])
    assert match in line
    assert time.perf_counter() - t0 < 30   # refused before the computation (loose bound)
    if setup == "foreign":
        assert (tmp_path / "R" / "thesis.tex").read_text() == "precious"


def test_item16_unwritable_report_folder_is_refused_before_the_computation(tmp_path, capsys):
    blocker = tmp_path / "plain_file"
    blocker.write_text("x")                   # a folder that cannot be created (even as root)
    t0 = time.perf_counter()
    line = _one_line_error(capsys, ["report", "--quick", "--out", str(blocker / "R")])
    assert "plain_file" in line and ".building" not in line
    assert time.perf_counter() - t0 < 30      # before the ~15 s computation (loose bound)
    if os.geteuid() != 0:
        parent = tmp_path / "ro"
        parent.mkdir()
        parent.chmod(0o500)
        try:
            line = _one_line_error(capsys, ["report", "--quick", "--out", str(parent / "R")])
            assert "not writable" in line and ".building" not in line
        finally:
            parent.chmod(0o700)


# ============================================================ item 4: sweep workers
def _start_sweep(out: Path, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "elevator_analysis", "sweep", "--runs", "400",
           "--chunk-size", "10", "--workers", "2", "--controller", "pismc", "--duration", "2",
           "--h", "0.002", "--out", str(out), "--quiet", *extra]
    return subprocess.Popen(cmd, env=_env(), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _wait_for_rows(proc, out: Path, timeout: float = 120) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if out.exists() and sum(1 for _ in out.open()) > 1:
            return True
        time.sleep(0.05)
    return False


def test_item4_sigkilled_sweep_leaves_no_worker_within_5_s(tmp_path):
    out = tmp_path / "s.csv"
    proc = _start_sweep(out)
    try:
        started = _wait_for_rows(proc, out)
        kids = _descendants(proc.pid)
        if started:
            os.kill(proc.pid, signal.SIGKILL)            # the parent only, as the OOM killer
        proc.communicate(timeout=60)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        survivors = [k for k in kids if _alive(k)]
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    if not started:
        pytest.skip("the sweep finished before it could be killed")
    assert len(kids) >= 2, "expected the two worker processes"
    assert survivors == []


def test_item4_sigterm_keeps_finished_chunks_one_line_exit_143(tmp_path):
    out = tmp_path / "s.csv"
    proc = _start_sweep(out)
    try:
        started = _wait_for_rows(proc, out)
        kids = _descendants(proc.pid)
        if started:
            os.kill(proc.pid, signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    if not started:
        pytest.skip("the sweep finished before it could be terminated")
    assert proc.returncode == 143
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and "terminated" in lines[0] and "--resume" in lines[0], err
    rows = load_sweep_csv(out)
    assert rows and len(rows) % 10 == 0                  # whole chunks, kept
    assert not any(_alive(k) for k in kids)


# ============================================================ item 8: no main guard
def test_item8_build_report_in_a_script_without_a_main_guard_works_as_written(tmp_path):
    script = tmp_path / "make_report.py"
    marker = tmp_path / "runs.txt"
    script.write_text(textwrap.dedent(f"""
        import elevator_analysis as ea
        with open({str(marker)!r}, "a") as fh:
            fh.write("ran\\n")
        paths = ea.build_report({str(tmp_path / "R")!r}, quick=True, sections=["model"])
        print(paths["html"])
    """))
    res = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert marker.read_text() == "ran\n"                 # the script ran once, not per worker
    assert (tmp_path / "R" / "index.html").is_file()
    assert list((tmp_path / "R" / "figures").glob("*.svg"))


def test_item8_guard_detection():
    import ast

    from elevator_analysis.report.render import _is_main_guard

    assert _is_main_guard(ast.parse('__name__ == "__main__"', mode="eval").body)
    assert _is_main_guard(ast.parse("'__main__' == __name__", mode="eval").body)
    assert not _is_main_guard(ast.parse('__name__ != "__main__"', mode="eval").body)
    assert not _is_main_guard(ast.parse("True", mode="eval").body)


# ============================================================ item 6: not a Dask scheduler
def test_item6_a_server_that_is_not_dask_is_one_line_within_the_timeout(capsys, tmp_path):
    pytest.importorskip("dask.distributed")
    import http.server
    import threading

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.BaseHTTPRequestHandler)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    argv = ["sweep", "--runs", "4", "--scheduler", f"tcp://127.0.0.1:{srv.server_address[1]}",
            "--timeout", "1", "--out", str(tmp_path / "d.csv"), "--quiet"]
    result: dict = {}
    t = threading.Thread(target=lambda: result.update(code=main(argv)), daemon=True)
    try:
        t.start()
        t.join(60)            # it used to hang for minutes; 60 s is far beyond 1 s + start-up
    finally:
        srv.shutdown()
    assert not t.is_alive(), "the connection attempt ignored --timeout"
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip() and "HTTP" not in x and '" 400' not in x]
    assert result["code"] == 2 and "Traceback" not in err
    assert len(lines) == 1 and "Dask scheduler" in lines[0], err
    assert not (tmp_path / "d.csv").exists()
