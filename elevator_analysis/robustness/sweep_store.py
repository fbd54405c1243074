"""The store of a sweep's results: one CSV file and its side files, touched only if they are
the sweep's own, resumed only from rows it checked.

For ``out = s.csv`` a sweep keeps

- ``s.csv``: one row per controller and run, appended chunk by chunk (crash-safe, see
  :class:`~elevator_analysis.robustness.executors.CsvAppender`);
- ``s.csv.meta.json``: the settings that made the rows (:meth:`SweepSpec.to_dict
  <elevator_analysis.robustness.sweep_spec.SweepSpec.to_dict>`), written **before** the CSV,
  so that a sweep dying in between (a full disk) leaves a state ``resume`` continues;
- ``s.csv.lock``: an exclusive ``flock`` held for the whole sweep, with the holder's PID;
- ``s.csv.partial`` (and its ``.meta.json``): where a sweep replacing an existing ``s.csv``
  writes until it completes, then swaps it in.

Every one of these paths is checked before any work: a regular file or absent, never a
device, a FIFO, a socket or a link to one, and, when it exists with content, of the
sweep's own format (a CSV whose header starts ``controller,run``, a settings object, a PID);
anything else is refused, naming it, and left as it was.

A resumed file is trusted only if its meta file records the sweep's settings, the
information level of every controller first (rows of another level are another
experiment), and after every row was checked against the sweep's settings:
its controller is one of the sweep's, its run index a whole number in ``[0, MAX_RUNS)``, its
values numbers, and its sampled parameters and noise seed those that ``default_rng([seed,
run])`` gives (:func:`~elevator_analysis.robustness.distributions.sample_runs`). The first
foreign or malformed row stops the resume with one ``ValueError`` naming the file, the line
and the reason, and nothing is changed.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis.errors import ElevatorAnalysisError, deferred_interrupts
from elevator_analysis.io import atomic_write_text, check_output_path, format_value, read_json
from elevator_analysis.robustness.distributions import sample_runs
from elevator_analysis.robustness.executors import (
    CsvAppender,
    _is_sweep_header,
    _read_csv,
)
from elevator_analysis.robustness.sweep_spec import CONTROLLERS, MAX_RUNS, SweepSpec

__all__ = ["SweepStore", "load_sweep_csv", "check_rows", "meta_path", "partial_path",
           "lock_path"]

_INTEGER_COLUMNS = ("run", "noise_seed", "diverged")
_RUN = re.compile(r"[0-9]{1,7}")
_SEED = re.compile(r"[0-9]{1,19}")
_REPAIR = "; --resume changed nothing (repair or remove the row, or use another --out)"


def meta_path(out: Path) -> Path:
    """``<out>.meta.json``: the settings of the rows in ``out``."""
    return out.with_name(out.name + ".meta.json")


def partial_path(out: Path) -> Path:
    """Where a sweep that replaces an existing ``out`` writes until it completes."""
    return out.with_name(out.name + ".partial")


def lock_path(out: Path) -> Path:
    """``<out>.lock``: held with ``flock`` for the whole sweep."""
    return out.with_name(out.name + ".lock")


# ------------------------------------------------------------------ reading rows
def _parse_row(row: Mapping[str, str]) -> dict:
    out: dict[str, Any] = {}
    for k, v in row.items():
        if k == "controller":
            out[k] = v
        elif k in _INTEGER_COLUMNS:
            out[k] = int(v)
        else:
            out[k] = float(v)
    return out


def _parses(key: str, value: str) -> bool:
    try:
        _parse_row({key: value})
    except ValueError:
        return False
    return True


def _parse_numbered(path: Path, numbered) -> list[dict]:
    out = []
    for line, r in numbered:
        try:
            out.append(_parse_row(r))
        except ValueError:
            bad = next(k for k, v in r.items() if not _parses(k, v))
            raise ValueError(f"{path}: line {line}: column {bad!r} holds {r[bad]!r:.40}, not "
                             "a number; the file is damaged (repair or remove it)") from None
    return out


def load_sweep_csv(path: str | Path) -> list[dict]:
    """Read the rows of a sweep CSV (numbers parsed, bit-exact floats).

    The file is read within bounds (a regular file, UTF-8, at most
    :data:`~elevator_analysis.robustness.limits.MAX_CSV_BYTES`).

    Parameters
    ----------
    path : str or pathlib.Path
        A CSV file written by :func:`~elevator_analysis.robustness.sweep.run_sweep`
        (``out=``) or :meth:`SweepResult.to_csv
        <elevator_analysis.robustness.sweep.SweepResult.to_csv>`.

    Returns
    -------
    list of dict
        One dict per row, keyed by the header.

    Raises
    ------
    ValueError
        A value that is not a number, naming the file, the line and the column; a file
        that cannot be read as a sweep CSV (named).

    Examples
    --------
    >>> import tempfile
    >>> p = Path(tempfile.mkdtemp()) / "sweep.csv"
    >>> _ = p.write_text("controller,run,rmse\\npi,0,0.25\\n")
    >>> load_sweep_csv(p)
    [{'controller': 'pi', 'run': 0, 'rmse': 0.25}]
    """
    path = Path(path)
    _, numbered, _ = _read_csv(path)
    return _parse_numbered(path, numbered)


def check_rows(path: Path, numbered: Sequence[tuple[int, Mapping[str, str]]],
               spec: SweepSpec) -> list[dict]:
    """Parse the ``(line, row)`` pairs of a resumed file, trusting none it did not check.

    Each row's controller must be one of ``spec.controllers``, its run index a whole number
    in ``[0, MAX_RUNS)``, ``diverged`` 0 or 1, every other value a number (the sampled
    parameters finite), and its sampled parameters and noise seed those of
    ``sample_runs([run], spec.seed, spec.uncertainty)``: the floats are written at full
    precision, so they agree to the last digits (compared within 1e-12 relative, far
    below the 1e-3 a draw of another seed or run differs by and far above the last-bit
    differences of vectorised inverse CDFs).

    Returns
    -------
    list of dict
        The parsed rows, in file order.

    Raises
    ------
    ValueError
        The first foreign or malformed row: the file, the line and the reason.
    """
    names = spec.uncertainty.names()

    def bad(line: int, why: str) -> ValueError:
        return ValueError(f"{path}: line {line}: {why}{_REPAIR}")

    rows = []
    for line, r in numbered:
        if r["controller"] not in spec.controllers:
            raise bad(line, f"controller {r['controller']!r:.40} is not one of this sweep's "
                            f"({', '.join(spec.controllers)})")
        if not _RUN.fullmatch(r["run"]) or int(r["run"]) >= MAX_RUNS:
            raise bad(line, f"run {r['run']!r:.40} is not a run index in [0, {MAX_RUNS - 1}]")
        if r.get("diverged") not in ("0", "1"):
            raise bad(line, f"diverged holds {r.get('diverged')!r:.40}, not 0 or 1")
        if not _SEED.fullmatch(r["noise_seed"]) or int(r["noise_seed"]) >= 2**62:
            raise bad(line, f"noise_seed {r['noise_seed']!r:.40} is not a seed in [0, 2^62)")
        (row,) = _parse_numbered(path, [(line, r)])
        off = next((k for k in names if not math.isfinite(row[k])), None)
        if off is not None:
            raise bad(line, f"the sampled {off} is {r[off]!r:.40}, not a finite number")
        rows.append(row)
    if not rows:
        return rows
    runs = np.unique(np.array([row["run"] for row in rows], dtype=np.int64))
    drawn = sample_runs(runs, spec.seed, spec.uncertainty)
    where = {int(run): j for j, run in enumerate(runs)}
    for (line, _), row in zip(numbered, rows, strict=True):
        j = where[row["run"]]
        if row["noise_seed"] != int(drawn["noise_seed"][j]):
            raise bad(line, f"noise_seed {row['noise_seed']} is not the one run {row['run']} "
                            f"of seed {spec.seed} draws ({int(drawn['noise_seed'][j])}); the "
                            "row is not from this sweep")
        for k in names:
            want = float(drawn[k][j])
            if not math.isclose(row[k], want, rel_tol=1e-12, abs_tol=1e-300):
                raise bad(line, f"the sampled {k} {row[k]!r} is not the one run {row['run']} "
                                f"of seed {spec.seed} draws ({want!r}); the row is not from "
                                "this sweep")
    return rows


def sort_rows(rows: list[dict]) -> list[dict]:
    """Rows by controller (in :data:`CONTROLLERS` order), then run."""
    order = {c: i for i, c in enumerate(CONTROLLERS)}
    return sorted(rows, key=lambda r: (order.get(r["controller"], 99), r["controller"],
                                       r["run"]))


def unique_rows(rows: list[dict]) -> list[dict]:
    """One row per (controller, run): a resumed file never counts a run twice."""
    seen: dict[tuple, dict] = {}
    for r in rows:
        seen.setdefault((r["controller"], r["run"]), r)
    return list(seen.values())


def _rewrite_csv(path: Path, columns: Sequence[str], rows: list[dict]) -> None:
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([format_value(r[c]) for c in columns])
    atomic_write_text(path, buf.getvalue())


def read_meta(mp: Path) -> dict:
    """The settings recorded in a meta file; a damaged one is a ``ValueError`` naming it."""
    try:
        old = read_json(mp, "sweep settings")
    except ValueError as exc:
        raise ValueError(f"--resume: {' '.join(str(exc).split())}; remove {mp} and drop "
                         "--resume, or use another --out") from None
    if not isinstance(old, dict):
        raise ValueError(f"--resume: {mp} holds a JSON {type(old).__name__}, not the settings "
                         "object a sweep writes; remove it and drop --resume, or use another "
                         "--out")
    return old


def _levels(levels: Any) -> str:
    """The information levels of a meta file, for a message (``none recorded`` if absent)."""
    if not isinstance(levels, Mapping) or not levels:
        return "(none recorded)"
    order = {c: i for i, c in enumerate(CONTROLLERS)}
    names = sorted(levels, key=lambda n: (order.get(n, len(order)), str(n)))
    return ", ".join(f"{n} {levels[n]}" for n in names)


# ------------------------------------------------------------------ own files only
def _head(path: Path, n: int = 4096) -> bytes:
    """The first ``n`` bytes of a regular file (checked by :func:`check_output_path`)."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        return os.read(fd, n)
    finally:
        os.close(fd)


def _has_content(path: Path) -> bool:
    return path.exists() and path.stat().st_size > 0


def _check_own(path: Path, kind: str) -> None:
    """``path`` is absent, empty or of the sweep's own ``kind`` ("csv", "meta", "lock")."""
    if not _has_content(path):
        return
    head = _head(path)
    if kind == "csv":
        ok = head.split(b"\n", 1)[0].split(b",")[:2] == [b"controller", b"run"]
        what = "a sweep's CSV (its first line does not start with 'controller,run')"
    elif kind == "meta":
        ok = head.lstrip().startswith(b"{")
        what = "a sweep's settings file (a JSON object)"
    else:
        ok = len(head) <= 32 and head.strip().isdigit()
        what = "a sweep's lock file (the PID of its holder)"
    if not ok:
        raise ValueError(f"{path} exists and is not {what}; a sweep changes only its own "
                         "files: move it or choose another --out")


@contextlib.contextmanager
def results_lock(out: Path):
    """Hold an exclusive ``flock`` on ``<out>.lock`` for the whole sweep.

    A second sweep on the same file fails at once, naming the file and the PID written into
    the lock by its holder. The lock file is left in place (unlinking it would let a third
    sweep lock a fresh file while the second still holds the old one). It is opened without
    following a symbolic link and must be a regular file.
    """
    import fcntl
    import stat

    path = lock_path(out)
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0)
                     | getattr(os, "O_NONBLOCK", 0), 0o666)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot create the lock file of {out}: {exc.strerror}",
                      str(path)) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ValueError(f"the lock file {path} of {out} is not a regular file")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise ElevatorAnalysisError(
                f"{out} is in use by another sweep (PID {holder}); wait for it to finish or "
                "choose another --out") from None
        pid = f"{os.getpid()}\n".encode()
        try:
            os.pwrite(fd, pid, 0)
            os.ftruncate(fd, len(pid))      # the sweep's own lock file (checked)
        except OSError as exc:
            raise OSError(exc.errno, f"cannot write the lock file {path}: {exc.strerror}",
                          str(path)) from None
        yield
    finally:
        os.close(fd)                 # releases the lock


class SweepStore:
    """The results file of one sweep and its side files (see the module docstring).

    Parameters
    ----------
    out : str or Path
        The CSV file.
    spec : SweepSpec
        The sweep's settings (recorded in the meta file, checked on resume).
    columns : sequence of str
        The CSV's columns (:func:`~elevator_analysis.robustness.sweep_spec.sweep_columns`).

    Attributes
    ----------
    target : Path or None
        The file being appended to (``out``, or its partial while replacing ``out``).
    kept : list of dict
        Rows of a resumed file, checked, one per (controller, run).
    dropped : int
        Repeated (controller, run) rows removed from a resumed file.
    appended : int
        Rows this sweep appended.
    """

    def __init__(self, out: str | Path, spec: SweepSpec, columns: Sequence[str]):
        self.out = Path(out)
        self.spec = spec
        self.columns = list(columns)
        self.partial = partial_path(self.out)
        self.target: Path | None = None
        self.writer: CsvAppender | None = None
        self.kept: list[dict] = []
        self.dropped = 0
        self.appended = 0

    def check_paths(self) -> None:
        """Before any work: every path is a regular file (or absent) of the sweep's own
        format, in a writable folder.

        Raises
        ------
        ValueError
            A special file, or a file of another format, naming it.
        OSError
            A folder in the way, or an unwritable folder.
        """
        out, partial = self.out, self.partial
        if out.is_dir():
            raise ValueError(f"out: {out} is a directory; give a CSV file name")
        for path, kind in ((out, "csv"), (partial, "csv"), (meta_path(out), "meta"),
                           (meta_path(partial), "meta"), (lock_path(out), "lock")):
            check_output_path(path, "out" if path == out else "sweep file")
            _check_own(path, kind)

    def open(self, resume: bool) -> None:
        """Open the store: continue a resumed file after checking it, or start a new one.

        Raises
        ------
        ValueError
            ``resume`` with settings other than the file's, a missing or damaged meta file,
            or a foreign or malformed row (nothing is changed).
        """
        out, partial = self.out, self.partial
        meta = json.dumps(self.spec.to_dict(), indent=1, sort_keys=True)
        if resume:
            # an interrupted replacement of ``out`` is continued first, else ``out``
            target = partial if _has_content(partial) else out
            if _has_content(target) and self._resume(target, meta):
                return
        self._start(partial if _has_content(out) else out, meta)

    def _resume(self, target: Path, meta: str) -> bool:
        """Check and continue ``target``; False if it holds nothing to keep."""
        header, numbered, _ = _read_csv(target)
        mp = meta_path(target)
        if not numbered and not mp.exists() and (not header or _is_sweep_header(header)):
            return False             # a header and no row: a sweep that died at its start
        if not mp.exists():
            raise ValueError(f"--resume: {mp} is missing, so the settings of {target} "
                             "cannot be checked; use another --out or drop --resume")
        old = read_meta(mp)
        new = json.loads(meta)
        if old.get("information") != new["information"]:
            # the laws' knowledge of the elevator differs: the rows are another experiment
            raise ValueError(f"--resume: {target} was written with different settings: "
                             f"information levels {_levels(old.get('information'))} (see "
                             f"{mp}), this sweep asks {_levels(new['information'])}; use "
                             "another --out or drop --resume")
        if old != new:
            raise ValueError(f"--resume: {target} was written with different settings"
                             f" (see {mp}); use another --out or drop --resume")
        if header != self.columns:
            raise ValueError(f"{target} has columns {header}, expected {self.columns}; "
                             "use another --out or drop --resume")
        rows = check_rows(target, numbered, self.spec)       # before anything changes
        self.target = target
        self.writer = CsvAppender(target, self.columns)      # drops a cut-short last line
        self.kept = unique_rows(rows)
        self.dropped = len(rows) - len(self.kept)
        if self.dropped:
            # rewrite the file without the repeats (atomically), so that they are gone for
            # good and not dropped again on every resume
            _rewrite_csv(target, self.columns, sort_rows(self.kept))
        return True

    def _start(self, target: Path, meta: str) -> None:
        """A new results file: its settings first, then its header (see the module
        docstring); on a failure in between, what this call created is removed."""
        # an earlier, unfinished replacement of ``out`` (checked to be the sweep's own): a
        # new sweep starts over
        self.partial.unlink(missing_ok=True)
        meta_path(self.partial).unlink(missing_ok=True)
        target.parent.mkdir(parents=True, exist_ok=True)
        existed = target.exists()
        atomic_write_text(meta_path(target), meta + "\n")
        try:
            self.writer = CsvAppender(target, self.columns)
        except BaseException:
            if not existed:
                target.unlink(missing_ok=True)
                meta_path(target).unlink(missing_ok=True)
            raise
        self.target = target

    def append(self, rows: Sequence[dict]) -> None:
        """Append one finished chunk's rows (Ctrl-C and SIGTERM are held until they are on
        disk and counted, so that the count an interrupted sweep reports is the file's)."""
        if self.writer is not None:
            with deferred_interrupts():
                self.writer.append(rows)
                self.appended += len(rows)

    def where(self) -> str:
        """How many new rows are kept where, for the message of an interrupted sweep."""
        if self.target != self.out:
            return (f"{self.appended} new rows kept in {self.target} (a --resume continues "
                    f"it; {self.out} is unchanged until it completes)")
        return f"{self.appended} new rows kept in {self.out} (--resume continues it)"

    def finish(self) -> None:
        """Swap a completed replacement in: results first, then their settings (a kill in
        between leaves new rows with old settings, which ``resume`` refuses)."""
        if self.target is not None and self.target != self.out:
            os.replace(self.target, self.out)
            os.replace(meta_path(self.target), meta_path(self.out))
