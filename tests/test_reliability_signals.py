"""Signals: Ctrl-C and SIGTERM end every command the same way, from its start-up to its end,
inside IPOPT and under a Dask cluster: finished work kept, one line, exit status 130 or 143,
no traceback, no process left. ``--help`` and ``--version`` load no compiled code.

The subprocess tests are few, each with a timeout, and each reaps its process group.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from _reliability import descendants, env, maps, reaped, start, wait_gone, wait_until

from elevator_analysis.errors import Terminated, deferred_interrupts, interrupt_pending
from elevator_analysis.robustness.sweep import load_sweep_csv

EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143}
WORD = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated (SIGTERM)"}


def _lines(err: str) -> list[str]:
    return [x for x in err.splitlines() if x.strip()]


def _check_one_interrupt_line(proc, err: str, sig) -> str:
    """Exit status 130/143, no traceback, no warning of a swallowed interrupt, and the last
    line of stderr the one line saying so (and the only one that does)."""
    assert proc.returncode == EXIT[sig], err
    assert "Traceback" not in err and "KeyboardInterruptException" not in err, err
    lines = _lines(err)
    assert lines and lines[-1].startswith(f"elevator-analysis: {WORD[sig]}"), err
    assert sum(WORD[sig] in x for x in lines) == 1, err
    return lines[-1]


# ============================================================ sweeps on a process pool
def _start_sweep(out: Path, *extra: str) -> subprocess.Popen:
    return start(["sweep", "--runs", "400", "--chunk-size", "10", "--workers", "2",
                  "--controller", "pismc", "--duration", "2", "--h", "0.002", "--out",
                  str(out), "--quiet", *extra])


def _has_rows(out: Path):
    return lambda: out.exists() and sum(1 for _ in out.open()) > 1


def test_a_killed_sweep_leaves_no_worker_within_5_s(tmp_path):
    out = tmp_path / "s.csv"
    with reaped(_start_sweep(out)) as proc:
        started = wait_until(_has_rows(out), proc)
        kids = descendants(proc.pid)
        if started:
            os.kill(proc.pid, signal.SIGKILL)            # the parent only, as the OOM killer
        proc.communicate(timeout=60)
        survivors = wait_gone(kids)
    if not started:
        pytest.skip("the sweep finished before it could be killed")
    assert len(kids) >= 2, "expected the two worker processes"
    assert survivors == []


@pytest.mark.parametrize("sig, group", [(signal.SIGTERM, False), (signal.SIGINT, True)],
                         ids=["sigterm", "ctrl-c-on-the-group"])
@pytest.mark.slow
def test_an_interrupted_sweep_keeps_finished_chunks_in_one_line(tmp_path, sig, group):
    # Ctrl-C reaches every process of the group: the workers leave it to the parent
    out = tmp_path / "s.csv"
    with reaped(_start_sweep(out)) as proc:
        started = wait_until(_has_rows(out), proc)
        kids = descendants(proc.pid)
        if started:
            os.killpg(proc.pid, sig) if group else os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=60)
        survivors = wait_gone(kids)
    if not started:
        pytest.skip("the sweep finished before it could be interrupted")
    line = _check_one_interrupt_line(proc, err, sig)
    assert len(_lines(err)) == 1 and "--resume" in line, err
    rows = load_sweep_csv(out)
    assert rows and len(rows) % 10 == 0                  # whole chunks, kept
    assert f"; {len(rows)} new rows kept in {out}" in line   # and counted as they are
    assert survivors == []


@pytest.mark.slow
def test_sigterm_under_a_dask_local_cluster_is_one_line_and_leaves_no_process(tmp_path):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "s.csv"
    with reaped(_start_sweep(out, "--scheduler", "local")) as proc:
        started = wait_until(_has_rows(out), proc, timeout=300)
        kids = descendants(proc.pid)
        if started:
            os.kill(proc.pid, signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
        survivors = wait_gone(kids, 10.0)         # Dask's workers close over their comms
    if not started:
        pytest.skip("the sweep finished before it could be terminated")
    line = _check_one_interrupt_line(proc, err, signal.SIGTERM)
    assert len(_lines(err)) == 1 and "--resume" in line, err
    rows = load_sweep_csv(out)
    assert rows and len(rows) % 10 == 0
    assert survivors == []


# ============================================================ inside IPOPT
@pytest.mark.parametrize("argv, sig", [
    (["bounds", "--lyapunov-starts", "6", "--json"], signal.SIGTERM),
    (["optimize-profile", "--flexible", "--json"], signal.SIGTERM),
    (["optimize-profile", "--flexible", "--json"], signal.SIGINT),
], ids=["bounds-sigterm", "flexible-sigterm", "flexible-ctrl-c"])
@pytest.mark.slow
def test_an_interrupt_inside_ipopt_ends_the_command_at_once(argv, sig):
    with reaped(start(argv)) as proc:
        # IPOPT's library is mapped once the first solver is made; a little later a solve
        # is under way
        started = wait_until(lambda: "ipopt" in maps(proc.pid).lower(), proc)
        time.sleep(0.3)
        t0 = time.monotonic()
        if started and proc.poll() is None:
            os.kill(proc.pid, sig)
        out, err = proc.communicate(timeout=120)
        ended = time.monotonic() - t0
    if not started or "elevator-analysis: " not in err:
        pytest.skip("the command finished before it could be interrupted")
    _check_one_interrupt_line(proc, err, sig)
    # the whole bounds run is 8 checks of 6 starts, the flexible profile several passes;
    # stopped at IPOPT's next iteration it ends within seconds (loose: a loaded machine)
    assert ended < 60
    if argv[0] == "bounds" and out.strip():
        assert json.loads(out)["interrupted"] is True     # finished checks, kept and marked


def test_a_first_ctrl_c_lets_the_ipopt_start_finish_and_keeps_every_finished_check():
    with reaped(start(["bounds", "--lyapunov-starts", "4", "--json"])) as proc:
        started = wait_until(lambda: "ipopt" in maps(proc.pid).lower(), proc)
        time.sleep(0.3)
        if started and proc.poll() is None:
            os.kill(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    if not started or "interrupted" not in err:
        pytest.skip("the command finished before it could be interrupted")
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert _lines(err)[-1].startswith("elevator-analysis: interrupted: kept")
    assert json.loads(out)["interrupted"] is True


# ============================================================ from the first line on
def _in_imports(proc) -> bool:
    return "llvmlite" in maps(proc.pid)              # numba's compiler is being loaded


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("when", ["importing the compiled laws", "a moment later"])
@pytest.mark.slow
def test_an_interrupt_during_start_up_is_one_line_without_traceback(sig, when):
    with reaped(start(["simulate", "--case", "1", "--controller", "pi", "--h", "0.002"])
                ) as proc:
        started = wait_until(lambda: _in_imports(proc), proc, step=0.005)
        if when == "a moment later":
            time.sleep(0.15)
        if started and proc.poll() is None:
            os.kill(proc.pid, sig)
        _, err = proc.communicate(timeout=120)
    if not started or proc.returncode == 0:
        pytest.skip("the command finished before it could be interrupted")
    _check_one_interrupt_line(proc, err, sig)


_SWALLOWING = """
import sys, time
import elevator_analysis.cli.model as m
def run(args):
    print("running", file=sys.stderr, flush=True)
    for _ in range(100):
        try:
            time.sleep(10)
        except KeyboardInterrupt:
            pass                    # a library that swallows the interrupt
    return 0
m.run_modal = run
import elevator_analysis.cli as cli
sys.argv = ["elevator-analysis", "modal"]
sys.exit(cli.main())
"""


def test_a_third_interrupt_ends_a_command_whose_first_was_lost(tmp_path):
    """The second interrupt lets the clean-up finish; should the first have been swallowed
    by a library, the third ends the process at once, with the one line."""
    script = tmp_path / "swallow.py"
    script.write_text(_SWALLOWING)
    proc = subprocess.Popen([sys.executable, str(script)], env=env(), text=True,
                            stderr=subprocess.PIPE, start_new_session=True)
    with reaped(proc):
        assert proc.stderr.readline().strip() == "running"
        for _ in range(3):
            os.kill(proc.pid, signal.SIGINT)
            time.sleep(0.3)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err == "elevator-analysis: interrupted\n", err


# ============================================================ native code, in-process
@pytest.fixture
def raising_sigterm():
    """A SIGTERM handler that raises Terminated (the command line's), restored after."""
    def handler(signum, frame):
        raise Terminated

    old = signal.signal(signal.SIGTERM, handler)
    yield
    signal.signal(signal.SIGTERM, old)


def _signal_soon(sig, delay: float = 0.05) -> threading.Timer:
    t = threading.Timer(delay, os.kill, (os.getpid(), sig))
    t.start()
    return t


def _busy(seconds: float, seen: list) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        seen.append(interrupt_pending())
        time.sleep(0.01)


def test_an_interrupt_held_over_native_code_is_raised_when_it_ends(raising_sigterm):
    seen: list[bool] = []
    with pytest.raises(Terminated):
        with deferred_interrupts():
            _signal_soon(signal.SIGTERM).join()
            _busy(0.3, seen)                         # the handler ran and raised nothing
    assert seen and seen[-1] is True                 # pending: IPOPT would be stopped
    assert interrupt_pending() is False              # and cleared once raised


def test_a_handler_that_does_not_raise_changes_nothing_in_native_code():
    hits: list[int] = []
    old = signal.signal(signal.SIGTERM, lambda s, f: hits.append(s))
    try:
        with deferred_interrupts():
            _signal_soon(signal.SIGTERM).join()
            _busy(0.2, [])
    finally:
        signal.signal(signal.SIGTERM, old)
    assert hits == [signal.SIGTERM] and not interrupt_pending()


def test_nested_native_sections_raise_the_interrupt_once_at_the_outermost(raising_sigterm):
    reached = []
    with pytest.raises(Terminated):
        with deferred_interrupts():
            with deferred_interrupts():
                _signal_soon(signal.SIGTERM).join()
                _busy(0.2, [])
            reached.append("inner block ended without raising")
    assert reached


@pytest.mark.slow
def test_ipopt_stops_at_its_next_iteration_on_an_interrupt(raising_sigterm):
    from elevator_analysis.profiles.flexible import optimal_flexible_profile

    def solve(j_max: float):
        return optimal_flexible_profile(13.2075, 2.5, 1.5, j_max)

    solve(1.0)                                   # the problem built (once) and solved
    t0 = time.monotonic()
    solve(1.1)
    full = time.monotonic() - t0                 # one solve of the built problem
    if full < 0.5:
        pytest.skip("the solve is too quick here to be interrupted in the middle")
    timer = _signal_soon(signal.SIGTERM, 0.2 * full)
    t0 = time.monotonic()
    try:
        solve(1.2)
        raised = False
    except Terminated:
        raised = True
    stopped = time.monotonic() - t0
    timer.join()
    assert raised
    # stopped at IPOPT's next iteration, well before the solve would have ended (half of
    # the solve's time is a loose margin for a loaded machine)
    assert stopped < 0.2 * full + 0.5 * full


# ============================================================ no compiled code for help
def _unwritable(tmp_path: Path) -> dict[str, str]:
    """Cache, home and temporary folders that cannot be created (below a plain file, which
    even root cannot write into)."""
    blocker = tmp_path / "a-plain-file"
    blocker.write_text("x")
    return {"NUMBA_CACHE_DIR": str(blocker / "numba"), "HOME": str(blocker / "home"),
            "TMPDIR": str(blocker / "tmp"), "XDG_CACHE_HOME": str(blocker / "cache")}


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["sweep", "--help"],
                                  ["simulate", "--help"], ["report", "--help"]],
                         ids=" ".join)
def test_help_and_version_load_no_compiled_code(tmp_path, argv):
    res = subprocess.run([sys.executable, "-X", "importtime", "-m", "elevator_analysis",
                          *argv], env=env(**_unwritable(tmp_path)), capture_output=True,
                         text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.startswith("usage:" if "--help" in argv else "elevator-analysis ")
    imported = {line.split("|")[-1].strip() for line in res.stderr.splitlines()
                if line.startswith("import time:")}
    assert imported, "no import lines: -X importtime did not run"
    assert not {m for m in imported if m.split(".")[0] in ("numba", "llvmlite")}
    assert "elevator_analysis._kernels" not in imported
    assert "Traceback" not in res.stderr


def test_the_command_line_offers_the_controllers_of_the_registry():
    from elevator_analysis.cli import build_parser
    from elevator_analysis.controllers.registry import CONTROLLER_NAMES

    commands = build_parser()._subparsers._group_actions[0].choices
    (choice,) = [a for a in commands["simulate"]._actions if a.dest == "controller"]
    assert tuple(choice.choices) == CONTROLLER_NAMES
