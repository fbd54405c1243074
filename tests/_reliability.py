"""Helpers shared by the reliability tests (``tests/test_reliability_*.py``): processes,
one-line errors, special files."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

from elevator_analysis.cli import main

ROOT = Path(__file__).resolve().parents[1]


def env(**extra: str) -> dict:
    """The environment of a subprocess that imports this checkout."""
    out = dict(os.environ)
    out["PYTHONPATH"] = str(ROOT) + os.pathsep + out.get("PYTHONPATH", "")
    out.update(extra)
    return out


def alive(pid: int) -> bool:
    """Whether ``pid`` is a live process (a zombie counts as dead)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            state = fh.read().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state not in ("Z", "X")


def descendants(pid: int) -> set[int]:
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


def wait_gone(pids, seconds: float = 5.0) -> list[int]:
    """The processes of ``pids`` still alive after waiting up to ``seconds``."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(alive(k) for k in pids):
        time.sleep(0.1)
    return [k for k in pids if alive(k)]


def one_line_error(capsys, argv) -> str:
    """Run the CLI in-process; it must exit 2 with one line on stderr and no traceback."""
    try:
        code = main(argv)
    except SystemExit as exc:                    # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2, (argv, code, err)
    assert len(lines) == 1, (argv, err)
    assert "Traceback" not in err
    return lines[0]


def start(argv: list[str], cwd: Path | None = None, **extra_env: str) -> subprocess.Popen:
    """``python -m elevator_analysis ARGV`` in its own session (its own process group)."""
    return subprocess.Popen([sys.executable, "-m", "elevator_analysis", *argv], cwd=cwd,
                            env=env(PYTHONFAULTHANDLER="1", **extra_env),
                            start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@contextlib.contextmanager
def reaped(proc: subprocess.Popen):
    """Whatever happens in the block, no process of ``proc``'s group is left behind. A
    process that does not end in time is made to dump its threads' stacks first (the
    subprocesses run with ``PYTHONFAULTHANDLER``), into the failure's message."""
    try:
        yield proc
    except subprocess.TimeoutExpired as exc:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGABRT)
            try:
                _, err = proc.communicate(timeout=10)
            except Exception:  # noqa: BLE001 - the dump is a diagnosis, not the failure
                err = ""
            raise AssertionError(f"{exc}; its threads:\n{(err or '')[-8000:]}") from exc
        raise
    finally:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        with contextlib.suppress(Exception):
            proc.communicate(timeout=30)


def wait_until(cond, proc: subprocess.Popen, timeout: float = 180.0,
               step: float = 0.02) -> bool:
    """Poll ``cond()`` until it holds (True) or ``proc`` ends or ``timeout`` s pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if cond():
            return True
        time.sleep(step)
    return False


def maps(pid: int) -> str:
    """The shared objects mapped into ``pid`` (empty once it is gone)."""
    try:
        with open(f"/proc/{pid}/maps") as fh:
            return fh.read()
    except OSError:
        return ""


def make_special(path: Path, kind: str) -> Path:
    """A file at ``path`` the toolkit must neither write nor read: a FIFO, a Unix socket, a
    character device like ``/dev/null`` (root only: skipped otherwise), a symbolic link to
    ``/dev/null`` or ``/dev/zero``, or a link to nothing."""
    import stat

    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        try:
            os.mknod(path, stat.S_IFCHR | 0o600, os.makedev(1, 3))
        except PermissionError:
            import pytest

            pytest.skip("making a device node needs root")
    elif kind == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(path))
        s.close()
    elif kind == "devnull":
        path.symlink_to("/dev/null")
    elif kind == "devzero":
        path.symlink_to("/dev/zero")
    elif kind == "dangling":
        path.symlink_to(path.parent / "nothing-here")
    else:
        raise ValueError(kind)
    return path


def still_special(path: Path, kind: str) -> bool:
    """Whether the special file made by :func:`make_special` is still what it was."""
    import stat

    if kind in ("devnull", "devzero", "dangling"):
        return path.is_symlink() and os.readlink(path).endswith(
            {"devnull": "/dev/null", "devzero": "/dev/zero", "dangling": "nothing-here"}[kind])
    mode = os.lstat(path).st_mode
    if kind == "device":
        return stat.S_ISCHR(mode) and os.lstat(path).st_rdev == os.makedev(1, 3)
    return stat.S_ISFIFO(mode) if kind == "fifo" else stat.S_ISSOCK(mode)
