"""Outputs: a report is replaced as a whole or not at all, and the toolkit writes only regular
files and folders it was asked for, refusing anything else before any work and leaving it as
it was."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _reliability import (
    descendants,
    make_special,
    one_line_error,
    reaped,
    still_special,
    wait_gone,
)
from _reliability import env as _env
from test_sweep import fake_run

from elevator_analysis.cli import main
from elevator_analysis.robustness.sweep import SweepSpec, run_sweep

SPEC = SweepSpec(chunk_size=4, seed=3)


# ============================================================ a report, all or nothing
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


def _wait_for_figures_in_stage(proc: subprocess.Popen, out: Path, progress: list[str],
                               timeout: float = 120) -> bool:
    """Wait until the running report has written figures into its staging folder (the
    moment a report written in place would mix two runs) while it still computes; False if
    it got to writing its pages first (an interrupt then may come after the swap)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if any("writing figures and pages" in line for line in progress):
            return False
        if any(list((s / "figures").glob("*.png")) for s in _stages(out)):
            return True
        if [p for p in (out / "figures").glob("*.png") if p.name != "stale_bode.png"]:
            return True
        time.sleep(0.05)
    return False


def _signal_a_report(out: Path, sig) -> tuple:
    """Start a report over an earlier one, send ``sig`` once it has written figures into its
    staging folder (to the process group for Ctrl-C), and return ``(earlier report, the
    process, its stderr, its workers still alive 5 s later)``."""
    import threading

    before = _fake_old_report(out)
    proc = _start_report(out, "--section", "model", "--section", "profiles")
    progress: list[str] = []

    def read() -> None:
        for line in proc.stderr:
            progress.append(line)

    reader = threading.Thread(target=read, daemon=True)
    with reaped(proc):
        reader.start()
        started = _wait_for_figures_in_stage(proc, out, progress)
        kids = descendants(proc.pid)
        if started:
            os.killpg(proc.pid, sig) if sig == signal.SIGINT else os.kill(proc.pid, sig)
        proc.wait(timeout=120)
        reader.join(30)
        survivors = wait_gone(kids)               # no worker survives it by 5 s
    if not started:
        pytest.skip("the report finished its computation before it could be interrupted")
    assert kids, "the report had no worker processes to check"
    return before, proc, "".join(progress), survivors


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.slow
def test_an_interrupted_report_leaves_the_old_one_whole_and_no_stage(tmp_path, sig):
    out = tmp_path / "R"
    before, proc, err, survivors = _signal_a_report(out, sig)
    assert proc.returncode == (130 if sig == signal.SIGINT else 143), err
    assert _snapshot(out) == before                       # the old report, untouched
    assert _stages(out) == []                             # nothing left behind
    assert survivors == []
    last = [x for x in err.splitlines() if x.strip()][-1]
    assert last.startswith("elevator-analysis: ") and "Traceback" not in err
    assert ("terminated" if sig == signal.SIGTERM else "interrupted") in last


@pytest.mark.slow
def test_a_killed_report_keeps_the_old_one_and_leaves_no_process(tmp_path, capsys):
    out = tmp_path / "R"
    before, _, _, survivors = _signal_a_report(out, signal.SIGKILL)
    assert survivors == []
    assert _snapshot(out) == before
    # a later run replaces the old report as a whole: no stale files, no leftover stage,
    # and a repeated --section is built once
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


@pytest.mark.slow
def test_user_files_caught_in_a_killed_swap_are_moved_back(tmp_path):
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


@pytest.mark.parametrize("setup, match", [
    ("file", "is a file"), ("repo", "repository root"), ("cwd", "working directory")])
def test_report_refuses_a_folder_it_must_not_replace(tmp_path, capsys, monkeypatch, setup,
                                                     match):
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
    line = one_line_error(capsys, ["report", "--quick", "--section", "model", "--out",
                                   str(out)])
    assert match in line
    assert time.perf_counter() - t0 < 30   # refused before the computation (loose bound)
    if setup == "repo":
        assert (tmp_path / "R" / "thesis.tex").read_text() == "precious"


def test_an_unwritable_report_folder_is_refused_before_the_computation(tmp_path, capsys):
    blocker = tmp_path / "plain_file"
    blocker.write_text("x")                   # a folder that cannot be created (even as root)
    t0 = time.perf_counter()
    line = one_line_error(capsys, ["report", "--quick", "--out", str(blocker / "R")])
    assert "plain_file" in line and ".building" not in line
    assert time.perf_counter() - t0 < 30      # before the ~15 s computation (loose bound)
    if os.geteuid() != 0:
        parent = tmp_path / "ro"
        parent.mkdir()
        parent.chmod(0o500)
        try:
            line = one_line_error(capsys, ["report", "--quick", "--out", str(parent / "R")])
            assert "not writable" in line and ".building" not in line
        finally:
            parent.chmod(0o700)


def test_a_write_failure_inside_the_report_names_the_report_folder(tmp_path, monkeypatch):
    import elevator_analysis.report.render as render

    def full_disk(path, text, encoding="utf-8"):
        raise OSError(28, f"cannot write {path}: No space left on device")

    monkeypatch.setattr(render, "atomic_write_text", full_disk)
    from elevator_analysis.report import build_report

    with pytest.raises(OSError) as err:
        build_report(tmp_path / "R", quick=True, sections=["model"])
    assert str(tmp_path / "R") in str(err.value) and ".building-" not in str(err.value)
    assert not (tmp_path / "R").exists() and _stages(tmp_path / "R") == []


@pytest.mark.slow
def test_build_report_in_a_script_without_a_main_guard_works_as_written(tmp_path):
    import textwrap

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


def test_the_main_guard_is_recognised_in_its_two_spellings_only():
    import ast

    from elevator_analysis.report.render import _is_main_guard

    assert _is_main_guard(ast.parse('__name__ == "__main__"', mode="eval").body)
    assert _is_main_guard(ast.parse("'__main__' == __name__", mode="eval").body)
    assert not _is_main_guard(ast.parse('__name__ != "__main__"', mode="eval").body)
    assert not _is_main_guard(ast.parse("True", mode="eval").body)


def test_a_failed_atomic_write_names_the_file_not_the_temporary(tmp_path):
    from elevator_analysis.io import atomic_write_text

    blocker = tmp_path / "plain"
    blocker.write_text("x")
    with pytest.raises(OSError) as err:
        atomic_write_text(blocker / "out.txt", "data")
    assert "out.txt" in str(err.value)
    assert ".out.txt." not in str(err.value)             # no mkstemp name


# ============================================================ touch only what it writes
# Every output option, each given a path that is not a regular file (a folder where a
# folder is asked): the command must refuse it before any work, exit 2 with one line
# naming it, and leave it as it was. ``{x}`` is the special file, ``{d}`` its folder.
OUTPUT_OPTIONS = [
    ["sweep", "--runs", "4", "--quiet", "--out", "{x}"],
    ["sweep", "--runs", "4", "--quiet", "--out", "{d}/s.csv", "--plot", "{x}"],
    ["simulate", "--case", "1", "--controller", "pi", "--csv", "{x}"],
    ["simulate", "--case", "1", "--controller", "pi", "--plot", "{x}"],
    ["compare", "--plot", "{x}"],
    ["compare", "--csv-dir", "{x}"],
    ["tune", "--controller", "pi", "--out", "{x}"],
    ["tune", "--pareto", "--controller", "pi", "--out", "{x}"],
    ["optimize-profile", "--csv", "{x}"],
    ["fixed-time", "--quick", "--plot", "{x}"],
    ["report", "--quick", "--out", "{x}"],
    ["identify", "{d}/ride.csv", "--out", "{x}"],
    ["identify", "{d}/ride.csv", "--plot", "{x}"],
]
SPECIAL_KINDS = ["fifo", "device", "devnull", "socket", "dangling"]


def _special_name(argv: list[str], kind: str) -> str:
    """The special file's name: a figure option keeps its extension, so that the path is
    refused for what it is, not for its name."""
    flag = argv[argv.index("{x}") - 1]
    return {"--plot": f"{kind}.png", "--csv-dir": kind, "--out": f"{kind}.out"}.get(
        flag, f"{kind}.csv")


@pytest.mark.parametrize("kind", SPECIAL_KINDS)
@pytest.mark.parametrize("argv", OUTPUT_OPTIONS, ids=lambda a: " ".join(a[:2] + a[-2:-1]))
def test_an_output_that_is_not_a_regular_file_is_refused_and_left_alone(
        tmp_path, capsys, monkeypatch, argv, kind):
    monkeypatch.chdir(tmp_path)
    target = make_special(tmp_path / _special_name(argv, kind), kind)
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = [a.format(x=target, d=tmp_path) for a in argv]
    t0 = time.perf_counter()
    line = one_line_error(capsys, argv)
    assert target.name in line, line
    assert time.perf_counter() - t0 < 60       # before any work (loose: the imports)
    assert still_special(target, kind)
    assert sorted(p.name for p in tmp_path.iterdir()) == before   # nothing created


@pytest.mark.parametrize("where, kind", [
    ("compare --csv-dir: a signals file", "fifo"),
    ("report --out: its index.html", "fifo"),
    ("report --out: its figures folder", "devnull"),
    ("tune --out: its tuning record", "fifo"),
    ("sweep --out: its partial file", "fifo"),
    ("sweep --out: its meta file", "devnull"),
    ("sweep --out: its lock file", "devnull"),
    ("sweep --out: its lock file", "socket"),
])
def test_a_special_file_among_the_files_an_output_implies_is_refused(tmp_path, capsys,
                                                                     monkeypatch, where,
                                                                     kind):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    if where.startswith("compare"):
        out.mkdir()
        target = make_special(out / "case1_pi.csv", kind)
        argv = ["compare", "--csv-dir", str(out)]
    elif where.startswith("report"):
        out.mkdir()
        target = make_special(out / ("index.html" if "index" in where else "figures"), kind)
        argv = ["report", "--quick", "--section", "model", "--out", str(out)]
    elif where.startswith("tune"):
        target = make_special(tmp_path / "g.tuning.json", kind)
        argv = ["tune", "--controller", "pi", "--out", str(tmp_path / "g.json")]
    else:
        name = {"partial": "s.csv.partial", "meta": "s.csv.meta.json",
                "lock": "s.csv.lock"}[where.split()[-2]]
        target = make_special(tmp_path / name, kind)
        argv = ["sweep", "--runs", "4", "--quiet", "--out", str(tmp_path / "s.csv")]
    line = one_line_error(capsys, argv)
    assert target.name in line, line
    assert still_special(target, kind)
    assert not (tmp_path / "s.csv").exists()


@pytest.mark.parametrize("name, content, resume", [
    ("thesis.tex", b"\\documentclass{article}\n", False),
    ("results.csv", b"a,b\n1,2\n", False),
    ("results.csv", b"a,b\n1,2\n", True),
    ("s.csv.meta.json", b"my notes, not JSON settings\n", False),
    ("s.csv.lock", b"a lock file of something else entirely\n", False),
    ("s.csv.partial", b"time,speed\n0,1\n", False),
])
def test_a_sweep_never_replaces_a_file_of_another_format(tmp_path, capsys, name, content,
                                                         resume):
    path = tmp_path / name
    path.write_bytes(content)
    out = path if not name.startswith("s.csv.") else tmp_path / "s.csv"
    line = one_line_error(capsys, ["sweep", "--runs", "4", "--quiet", "--out", str(out),
                                   *(["--resume"] if resume else [])])
    assert name in line
    assert path.read_bytes() == content


def test_the_library_refuses_special_files_too(tmp_path):
    from elevator_analysis.io import atomic_write_text, check_output_path

    fifo = make_special(tmp_path / "f", "fifo")
    for call in (lambda: atomic_write_text(fifo, "x"),
                 lambda: run_sweep(4, SPEC, run_fn=fake_run, workers=1, out=fifo),
                 lambda: check_output_path(fifo, "out")):
        with pytest.raises(ValueError, match="is a FIFO"):
            call()
    assert still_special(fifo, "fifo")
    plain = tmp_path / "plain"
    plain.write_text("x")
    with pytest.raises(NotADirectoryError, match="is a file; give a folder"):
        check_output_path(plain, "folder", folder=True)
    with pytest.raises(IsADirectoryError, match="is a folder; give a file name"):
        check_output_path(tmp_path, "file")


def test_a_symlink_to_a_regular_file_is_an_ordinary_output(tmp_path):
    """A link to a regular file is written like the file (only special targets are
    refused); the file it pointed to is left as it was."""
    from elevator_analysis.io import atomic_write_text

    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    atomic_write_text(link, "new")
    assert link.read_text() == "new" and real.read_text() == "old"
