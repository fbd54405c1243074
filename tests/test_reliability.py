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
from elevator_analysis.robustness.sweep import CONTROLLERS, SweepSpec, load_sweep_csv, run_sweep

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
    from elevator_analysis.simulation.cases import MAX_SAMPLE_PERIOD, Case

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
    assert res.computed == 8 * len(CONTROLLERS) - 8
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
    assert len(load_sweep_csv(out)) == 8 * len(CONTROLLERS)   # gone from the file for good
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
    # the user's own files beside the report (the sweep's default --out is reports/)
    (folder / "sweep.csv").write_text("controller,run\nfosmc,0\n")
    (folder / ".gitkeep").write_text("")
    (folder / "notes").mkdir()
    (folder / "notes" / "todo.txt").write_text("keep me")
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
        # a report written in place (before issue 16) mixes its figures into ``out`` here
        if [p for p in (out / "figures").glob("*.png") if p.name != "stale_bode.png"]:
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
        kids = _descendants(proc.pid)
        if started:
            os.killpg(proc.pid, sig) if sig == signal.SIGINT else os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=120)
        deadline = time.monotonic() + 5                   # item 4: no survivor within 5 s
        while time.monotonic() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        survivors = [k for k in kids if _alive(k)]
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    if not started:
        pytest.skip("the report finished before it could be interrupted")
    assert proc.returncode == (130 if sig == signal.SIGINT else 143), err
    assert _snapshot(out) == before                       # the old report, untouched
    assert _stages(out) == []                             # nothing left behind
    assert survivors == []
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
    # (item 16: a repeated --section is built once)
    assert main(["report", "--quick", "--section", "model", "--section", "model",
                 "--out", str(out)]) == 0
    assert capsys.readouterr().err.count("[1/1] model ...") == 1
    files = _snapshot(out)
    assert "figures/stale_bode.png" not in files and "tables/stale.csv" not in files
    for mine in ("sweep.csv", ".gitkeep", "notes/todo.txt"):     # the user's files, kept
        assert files[mine] == before[mine]
    assert b"old run" not in files["index.html"]
    assert json.loads(files["metrics.json"])["model"]          # the new section is there
    assert _stages(out) == []


@pytest.mark.parametrize("setup, match", [
    ("file", "is a file"), ("repo", "repository root"), ("cwd", "working directory")])
def test_item1_report_refuses_a_folder_it_must_not_replace(tmp_path, capsys, monkeypatch,
                                                           setup, match):
    out = tmp_path / "R"
    if setup == "file":
        out.write_text("not a folder")
    elif setup == "repo":
        (out / ".git").mkdir(parents=True)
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
    if setup == "repo":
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

    class Quiet(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args) -> None:      # the server's log is not the CLI's
            pass

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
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
    lines = [x for x in err.splitlines() if x.strip()]
    assert result["code"] == 2 and "Traceback" not in err
    assert len(lines) == 1 and "Dask scheduler" in lines[0], err
    assert not (tmp_path / "d.csv").exists()


# ============================================================ the table of bad inputs
# Every row: a command line a user might type, that must end with exit status 2, exactly
# one line on stderr and no traceback, before any long computation. ``{name}`` is one of the
# files prepared by ``bad_files``.
BAD_INPUTS = [
    # top level
    ["no-such-command"], ["--no-such-flag"],
    # modal
    ["modal", "--payload", "-1"], ["modal", "--payload", "abc"], ["modal", "--payload", "5000"],
    ["modal", "--payload", "nan"], ["modal", "--position", "-3"],
    ["modal", "--position", "1e6"], ["modal", "--position", "inf"], ["modal", "--model", "foo"],
    # optimize-profile
    ["optimize-profile", "--distance", "0"], ["optimize-profile", "--distance", "-1"],
    ["optimize-profile", "--distance", "abc"], ["optimize-profile", "--distance", "1e5"],
    ["optimize-profile", "--v-max", "0"], ["optimize-profile", "--v-max", "1e3"],
    ["optimize-profile", "--a-max", "1e-300"], ["optimize-profile", "--j-max", "1e300"],
    ["optimize-profile", "--j-max", "inf"], ["optimize-profile", "--h", "1e-8"],
    ["optimize-profile", "--h", "0"], ["optimize-profile", "--residual-tol", "-1"],
    ["optimize-profile", "--intervals", "0"],
    ["optimize-profile", "--csv", "{file}/p.csv"], ["optimize-profile", "--csv", "{dir}"],
    # simulate
    ["simulate", "--controller", "pismc"], ["simulate", "--case", "9", "--controller", "pismc"],
    ["simulate", "--case", "abc", "--controller", "pismc"],
    ["simulate", "--case", "1", "--controller", "foo"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "0.05"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "1e-7"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "-1"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "nan"],
    ["simulate", "--case", "1", "--controller", "pismc", "--h", "abc"],
    ["simulate", "--case", "1", "--controller", "pismc", "--payload", "-5"],
    ["simulate", "--case", "1", "--controller", "pismc", "--payload", "1e6"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{missing}"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{badutf8}"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{badtoml}"],
    ["simulate", "--case", "nope", "--controller", "pismc", "--cases", "{goodcases}"],
    ["simulate", "--case", "a", "--controller", "pismc", "--cases", "{dir}"],
    ["simulate", "--case", "1", "--controller", "pismc", "--csv", "{file}/run.csv"],
    ["simulate", "--case", "1", "--controller", "pismc", "--csv", "{dir}"],
    ["simulate", "--case", "1", "--controller", "pismc", "--backend", "fortran"],
    # compare
    ["compare", "--h", "0.5"], ["compare", "--h", "0"], ["compare", "--h", "abc"],
    ["compare", "--h", "1e-9"], ["compare", "--csv-dir", "{file}"],
    ["compare", "--backend", "fortran"],
    # bounds and fixed-time (argument checks that hold today; items 5, 11, 12 are others')
    ["bounds", "--controller", "pismc"], ["bounds", "--d-max", "-1"],
    ["bounds", "--d-max", "abc"], ["bounds", "--splitting", "0"],
    ["bounds", "--theta", "-1"], ["bounds", "--lyapunov-starts", "-1"],
    ["bounds", "--seed", "-1"], ["fixed-time", "--h", "0"], ["fixed-time", "--h", "abc"],
    ["fixed-time", "--duration", "-1"], ["fixed-time", "--band", "0"],
    ["fixed-time", "--points", "0"], ["fixed-time", "--points", "abc"],
    # sweep
    ["sweep"], ["sweep", "--runs", "0"], ["sweep", "--runs", "-1"], ["sweep", "--runs", "abc"],
    ["sweep", "--runs", "1e12"], ["sweep", "--runs", "1000000000000"],
    ["sweep", "--runs", "4", "--controller", "foo"], ["sweep", "--runs", "4", "--seed", "-1"],
    ["sweep", "--runs", "4", "--workers", "0"], ["sweep", "--runs", "4", "--chunk-size", "0"],
    ["sweep", "--runs", "4", "--chunk-size", "100000"],
    ["sweep", "--runs", "4", "--retries", "-1"], ["sweep", "--runs", "4", "--timeout", "0"],
    ["sweep", "--runs", "4", "--dist", "payload"], ["sweep", "--runs", "4", "--dist", "=x"],
    ["sweep", "--runs", "4", "--dist", "payload=uniform(5)"],
    ["sweep", "--runs", "4", "--dist", "payload=weird(1,2)"],
    ["sweep", "--runs", "4", "--dist", "nothere=uniform(0,1)"],
    ["sweep", "--runs", "4", "--dist", "payload=uniform(0,1e6)"],
    ["sweep", "--runs", "4", "--profile", "foo"], ["sweep", "--runs", "4", "--duration", "0"],
    ["sweep", "--runs", "4", "--duration", "5000"], ["sweep", "--runs", "4", "--h", "0.05"],
    ["sweep", "--runs", "4", "--h", "1e-9"],
    ["sweep", "--runs", "4", "--duration", "0.0015", "--h", "0.001"],
    ["sweep", "--runs", "4", "--gains", "{missing}"],
    ["sweep", "--runs", "4", "--gains", "{badjson}"],
    ["sweep", "--runs", "4", "--out", "{nometa}", "--resume"],
    ["sweep", "--runs", "4", "--out", "{dir}"], ["sweep", "--runs", "4", "--out", "{file}/s.csv"],
    ["sweep", "--runs", "4", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
    ["sweep", "--runs", "4", "--backend", "fortran"],
    # tune
    ["tune", "--budget", "0"], ["tune", "--budget", "abc"], ["tune", "--controller", "foo"],
    ["tune", "--seed", "-1"], ["tune", "--out", "{dir}"], ["tune", "--out", "{file}/g.json"],
    # report
    ["report", "--section", "foo"], ["report", "--config", "{missing}"],
    ["report", "--config", "{badutf8}"], ["report", "--config", "{badtoml}"],
    ["report", "--config", "{unknownkey}"], ["report", "--config", "{hugeruns}"],
    ["report", "--config", "{badelevator}"], ["report", "--config", "{badsection}"],
    ["report", "--config", "{badh}"], ["report", "--config", "{dir}"],
    ["report", "--out", "{file}"], ["report", "--out", "{repo}"], ["report", "--out", "{file}/R"],
    ["report", "--backend", "fortran"],
]


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory) -> dict[str, str]:
    d = tmp_path_factory.mktemp("bad_inputs")
    files = {
        "file": "plain.txt", "missing": "missing.toml", "badutf8": "latin1.toml",
        "badtoml": "broken.toml", "goodcases": "cases.toml", "unknownkey": "unknown.toml",
        "hugeruns": "huge.toml", "badelevator": "elevator.toml", "badsection": "section.toml",
        "badh": "h.toml", "badjson": "gains.json", "nometa": "nometa.csv",
    }
    paths = {k: d / v for k, v in files.items()}
    paths["file"].write_text("a plain file")
    paths["badutf8"].write_bytes('[elevator]\ncar_mass = 1200.0 # "caf\xe9"\n'.encode("latin-1"))
    paths["badtoml"].write_text("[elevator\ncar_mass = ")
    paths["goodcases"].write_text('[cases.light]\npayload = 130.0\nprofile = "comfort"\n')
    paths["unknownkey"].write_text("[elevator]\ncar_weight = 1.0\n")
    paths["hugeruns"].write_text("[robustness]\nruns = 1000000000000\n")
    paths["badelevator"].write_text("[elevator]\ncar_mass = -1.0\n")
    paths["badsection"].write_text('[report]\nsections = ["nope"]\n')
    paths["badh"].write_text("[robustness]\nh = 0.5\n")
    paths["badjson"].write_text("{not json")
    paths["nometa"].write_text("controller,run\nfosmc,0\n")
    (d / "foreign").mkdir()
    (d / "foreign" / "thesis.tex").write_text("precious")
    (d / "repo" / ".git").mkdir(parents=True)
    out = {k: str(v) for k, v in paths.items()}
    out["dir"] = str(d / "foreign")
    out["repo"] = str(d / "repo")
    return out


def test_the_table_has_at_least_100_bad_inputs_over_every_command():
    from elevator_analysis.cli import build_parser

    assert len(BAD_INPUTS) >= 100
    commands = set(build_parser()._subparsers._group_actions[0].choices)
    assert commands <= {argv[0] for argv in BAD_INPUTS}


@pytest.mark.parametrize("argv", BAD_INPUTS, ids=lambda a: " ".join(a)[:60])
def test_bad_input_is_exit_2_one_line_no_traceback(argv, bad_files, capsys, monkeypatch,
                                                  tmp_path):
    monkeypatch.chdir(tmp_path)                  # default outputs (reports/) go here
    argv = [a.format(**bad_files) for a in argv]
    try:
        code = main(argv)
    except SystemExit as exc:                    # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2, (argv, err)
    assert len(lines) == 1, (argv, err)
    assert "Traceback" not in err and ".building-" not in err
    assert Path(bad_files["dir"], "thesis.tex").read_text() == "precious"


# ============================================================ items 9, 10, 15: API
def test_item9_sizes_are_refused_before_allocation():
    from elevator_analysis.profiles.reference import MAX_PROFILE_SAMPLES, scurve
    from elevator_analysis.robustness.sweep import MAX_RUNS
    from elevator_analysis.simulation.cases import MAX_SAMPLES, Case

    with pytest.raises(ValueError, match="MAX_SAMPLES"):
        Case(h=1e-9)
    Case(h=1e-3, duration=3600.0)                        # an hour at 1 ms is allowed
    assert Case(h=1e-3, duration=3600.0).n_samples <= MAX_SAMPLES + 1
    with pytest.raises(ValueError, match=r"runs must be > 0 and <= 1000000"):
        run_sweep(MAX_RUNS + 1, SPEC, run_fn=fake_run, workers=1)
    with pytest.raises(ValueError, match="MAX_PROFILE_SAMPLES"):
        scurve(13.2, 2.5, 1.5, 1.0).sample(1e-8)
    assert scurve(13.2, 2.5, 1.5, 1.0).sample(1e-3)["t"].size < MAX_PROFILE_SAMPLES
    with pytest.raises(ValueError, match="chunk_size"):
        SweepSpec(chunk_size=10_000, duration=3600.0)    # 1e4 runs x 3.6e6 samples a batch


@pytest.mark.parametrize("call, exc, name", [
    (lambda: __import__("elevator_analysis").ElevatorParams(car_mass=True), ValueError,
     "car_mass"),
    (lambda: SweepSpec(params={}), TypeError, "params"),
    (lambda: SweepSpec(uncertainty="uniform(0, 1)"), TypeError, "uncertainty"),
    (lambda: SweepSpec(seed=True), ValueError, "seed"),
    (lambda: SweepSpec(h=True), ValueError, "h"),
    (lambda: SweepSpec(gains=[1]), TypeError, "gains"),
    (lambda: run_sweep(True, SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep(2.5, SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep("4", SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep([0, 1.5], SPEC, run_fn=fake_run, workers=1), TypeError, "runs"),
    (lambda: run_sweep(4, {"seed": 1}, run_fn=fake_run, workers=1), TypeError, "spec"),
    (lambda: __import__("elevator_analysis").modal_table({}), TypeError, "params"),
    (lambda: __import__("elevator_analysis").build_report("unused", params={}), TypeError,
     "params"),
    (lambda: __import__("elevator_analysis").build_report("unused", sections="model"),
     TypeError, "sections"),
])
def test_item15_loose_api_types_name_the_argument(call, exc, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(exc, match=name):
        call()
    assert not (tmp_path / "unused").exists()


def test_item15_optimal_profile_refuses_an_end_before_arrival():
    from elevator_analysis.profiles.optimal import optimal_profile
    from elevator_analysis.profiles.reference import min_time, scurve

    with pytest.raises(ValueError, match="t_end must be at least"):
        optimal_profile(13.2, t_end=1.0)
    with pytest.raises(ValueError, match="t_end must be at least"):
        scurve(13.2, 2.5, 1.5, 1.0, t_end=1.0)
    T = min_time(13.2, 2.5, 1.5, 1.0)
    assert scurve(13.2, 2.5, 1.5, 1.0, t_end=T).t_end == pytest.approx(T, rel=1e-12)


@pytest.mark.parametrize("kw", [{"j_max": 1e300}, {"a_max": 1e-300}, {"v_max": 1e300},
                                {"distance": 1e300}])
def test_item10_extreme_profile_limits_are_range_errors(kw):
    from elevator_analysis.profiles.reference import min_time, scurve

    args = {"distance": 13.2, "v_max": 2.5, "a_max": 1.5, "j_max": 1.0, **kw}
    name = next(iter(kw))
    for fn in (min_time, scurve):
        with pytest.raises(ValueError, match=rf"{name} must be in"):
            fn(**args)


# ============================================================ item 16: messages
def test_item16_atomic_write_failure_names_the_file_not_the_temporary(tmp_path):
    from elevator_analysis.io import atomic_write_text

    blocker = tmp_path / "plain"
    blocker.write_text("x")
    with pytest.raises(OSError) as err:
        atomic_write_text(blocker / "out.txt", "data")
    assert "out.txt" in str(err.value)
    assert ".out.txt." not in str(err.value)             # no mkstemp name


def test_item16_non_utf8_toml_names_the_file(tmp_path):
    from elevator_analysis.config import load_config

    p = tmp_path / "latin1.toml"
    p.write_bytes("[elevator] # caf\xe9\n".encode("latin-1"))
    with pytest.raises(ValueError, match=r"latin1\.toml: not UTF-8"):
        load_config(p)


def test_item16_closed_pipe_ends_quietly():
    # ``| head -1``: the reader goes away after one line
    cmd = (f"{sys.executable} -m elevator_analysis modal --json | head -c 10 >/dev/null; "
           "echo status=${PIPESTATUS[0]}")
    res = subprocess.run(["bash", "-c", cmd], env=_env(), capture_output=True, text=True,
                         timeout=120)
    assert res.stderr == "", res.stderr
    assert res.stdout.strip() in ("status=0", "status=141")   # 0 if it all fit in the pipe


def test_item16_closed_pipe_with_a_large_output_is_quiet_and_141(tmp_path):
    script = tmp_path / "big.py"
    script.write_text(textwrap.dedent("""
        import sys
        from elevator_analysis.cli import main
        import elevator_analysis.cli.model as m
        real = m.run_modal
        def run(args):
            for _ in range(200000):
                print("x" * 50)
            return 0
        m.run_modal = run
        sys.exit(main(["modal"]))
    """))
    res = subprocess.run(["bash", "-c", f"{sys.executable} {script} | head -1 >/dev/null; "
                                        "echo status=${PIPESTATUS[0]}"],
                         env=_env(), capture_output=True, text=True, timeout=120)
    assert res.stderr == "", res.stderr
    assert res.stdout.strip() == "status=141"


def test_item16_a_write_failure_inside_the_report_names_the_report_folder(tmp_path,
                                                                          monkeypatch):
    import elevator_analysis.report.render as render

    def full_disk(path, text, encoding="utf-8"):
        raise OSError(28, f"cannot write {path}: No space left on device")

    monkeypatch.setattr(render, "atomic_write_text", full_disk)
    from elevator_analysis.report import build_report

    with pytest.raises(OSError) as err:
        build_report(tmp_path / "R", quick=True, sections=["model"])
    assert str(tmp_path / "R") in str(err.value) and ".building-" not in str(err.value)
    assert not (tmp_path / "R").exists() and _stages(tmp_path / "R") == []


def test_item1_user_files_caught_in_a_killed_swap_are_moved_back(tmp_path):
    from elevator_analysis.report import build_report

    out = tmp_path / "R"
    _fake_old_report(out)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()                                          # a PID whose process is gone
    stale = tmp_path / f".R.building-{dead.pid}-x1"
    (stale / "figures").mkdir(parents=True)              # a SIGKILL inside the swap: the
    (stale / "figures" / "half.png").write_bytes(b"new")  # new report and one user file
    (stale / "results.csv").write_text("mine")           # on their way into the new folder
    build_report(out, quick=True, sections=["model"])
    assert (out / "results.csv").read_text() == "mine"
    assert (out / "notes" / "todo.txt").read_text() == "keep me"
    assert not stale.exists() and _stages(out) == []
    assert not (out / "figures" / "half.png").exists()


def test_item4_ctrl_c_on_the_process_group_is_one_line_and_exit_130(tmp_path):
    # Ctrl-C reaches every process of the group: the workers must leave it to the parent
    # (a forked worker used to inherit the CLI's handlers and print its own traceback)
    out = tmp_path / "s.csv"
    proc = _start_sweep(out)
    try:
        started = _wait_for_rows(proc, out)
        if started:
            os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    if not started:
        pytest.skip("the sweep finished before it could be interrupted")
    assert proc.returncode == 130
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and "interrupted" in lines[0], err


def test_item15_grid_step_is_validated_with_its_range():
    """``simulate_batch(grid_step=-1)`` names the argument and its range (issue 16, item 15)."""
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import simulate_batch

    case = paper_cases(h=5e-3, duration=0.1)[1]
    for bad in (-1.0, 0.0, 5.0, float("nan")):
        with pytest.raises(ValueError, match=r"grid_step must be in \(0, 1\]"):
            simulate_batch([case], controller("pismc"), grid_step=bad)
