"""The analysis report: one command writes HTML, Markdown, metrics.json, figures and CSVs.

A report is a list of :class:`~elevator_analysis.report.document.Section`, each made by a
builder in :mod:`elevator_analysis.report.sections` from a :class:`ReportContext`. Builders
share expensive results (say, the four-case comparison) through ``ctx.cache``. The report
opens with a Findings block (:mod:`elevator_analysis.report.findings`, ``id="summary"``) made
of the bullets the built sections contribute with ``section.finding(text)``; they are also
written to ``metrics.json["findings"]``.

Examples
--------
>>> from elevator_analysis.report import build_report
>>> paths = build_report("reports", quick=True)          # doctest: +SKIP
>>> paths["html"]                                          # doctest: +SKIP
'reports/index.html'
"""

from __future__ import annotations

import datetime as _dt
import os
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.report.document import FigureBlock, Section, Table, Text
from elevator_analysis.report.findings import findings_section
from elevator_analysis.report.render import FigureWriter, write_outputs

__all__ = ["ReportContext", "build_report", "environment_info", "Section", "Text", "Table",
           "FigureBlock"]

TITLE = "elevator-analysis report"


@dataclass
class ReportContext:
    """What every section builder gets.

    Attributes
    ----------
    params : ElevatorParams
        The elevator analysed.
    quick : bool
        Reduced version (fewer points, shorter sweeps) for a fast look.
    config : dict
        The parsed configuration file (empty for the defaults).
    cache : dict
        Results shared between sections (keys chosen by the builders).
    progress : callable
        ``progress(message)`` reports progress (stderr on the CLI).
    """

    params: ElevatorParams = field(default_factory=ElevatorParams)
    quick: bool = False
    config: dict[str, Any] = field(default_factory=dict)
    cache: dict[str, Any] = field(default_factory=dict)
    progress: Callable[[str], None] = lambda message: None

    @property
    def trip(self):
        """The configuration's :class:`~elevator_analysis.profiles.trip.Trip` (the paper's
        without one)."""
        from elevator_analysis.profiles.trip import Trip

        return self.config.get("trip") or Trip()


def _git_revision() -> str:
    """Short git revision of the toolkit's checkout (``-dirty`` if modified), else unknown.

    An editable install is found from the package's own folder; a regular install (into
    site-packages) falls back to the working directory, where the README's set-up command
    runs from the checkout.
    """
    here = Path(__file__).resolve().parent
    for where in (here, Path.cwd()):
        try:
            top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=where,
                                 capture_output=True, text=True, timeout=5)
            if top.returncode != 0 or not (Path(top.stdout.strip()) / "elevator_analysis"
                                           ).is_dir():
                continue
            rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=where,
                                 capture_output=True, text=True, timeout=5).stdout.strip()
            if not rev:
                continue
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                                   cwd=where, capture_output=True, text=True, timeout=5)
            return rev + ("-dirty" if dirty.stdout.strip() else "")
        except (OSError, subprocess.SubprocessError):
            continue
    return "unknown"


def environment_info() -> dict[str, str]:
    """Versions and revision that make a report reproducible."""
    import platform

    import casadi
    import control
    import matplotlib
    import numba
    import numpy
    import scipy

    from elevator_analysis import __version__

    backend = f"numba {numba.__version__}"
    return {
        "elevator_analysis": __version__,
        "simulation_backend": backend,
        "git_revision": _git_revision(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "control": control.__version__,
        "casadi": casadi.__version__,
        "matplotlib": matplotlib.__version__,
        "date": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
    }


def _reproducibility_section(info: dict, timings: dict, quick: bool) -> Section:
    sec = Section("reproducibility", "Reproducibility: versions and settings")
    sec.text(
        "Every number and figure in this report was computed by the command shown below, "
        "with the versions listed. Nothing is typed in by hand."
    )
    cmd = "elevator-analysis report" + (" --quick" if quick else "")
    sec.text(f"Command: `{cmd}`")
    sec.table("versions", ["item", "value"], [[k, v] for k, v in info.items()],
              caption="Software versions and revision", fold=True)
    sec.table("section_timings", ["section", "wall time [s]"],
              [[k, v] for k, v in timings.items()], caption="Time spent per section",
              fold=True)
    sec.metrics = {"section_seconds": timings}
    return sec


def build_report(out: str | Path = "reports", *, quick: bool = False,
                 params: ElevatorParams | None = None, config: dict | None = None,
                 sections: list[str] | None = None,
                 progress: Callable[[str], None] | None = None) -> dict:
    """Build the report and write it into ``out``.

    Parameters
    ----------
    out : str or Path
        Output directory. An earlier report there is replaced **as a whole** when the new
        report is complete: it is built in a sibling staging folder,
        ``.<name>.building-<pid>-*`` (removed if the build fails or is interrupted), and
        swapped in at the end; other files in ``out`` (a sweep's CSV, say) are kept. The
        working directory, a repository root and a mount point are refused.
    quick : bool
        Reduced report.
    params : ElevatorParams, optional
        Elevator to analyse (nominal by default).
    config : dict, optional
        Parsed configuration (see :mod:`elevator_analysis.config`).
    sections : list of str, optional
        Section ids to build (all of :data:`elevator_analysis.report.sections.SECTION_IDS`
        by default; a repeated id is built once); the optional ones
        (``OPTIONAL_SECTION_IDS``: ``"identification"``) only when named.
    progress : callable, optional
        Called with one message per section.

    Returns
    -------
    dict
        Paths written: ``html``, ``markdown``, ``metrics`` (under ``out``), ``figures``,
        ``tables`` (relative to ``out``).

    Raises
    ------
    ValueError
        An unknown section, or ``out`` a file, the working directory (or one holding it),
        a repository root or a mount point.
    TypeError
        ``params`` not an :class:`ElevatorParams` (or ``config`` not a dict).
    OSError
        ``out``'s folder not writable (checked before any computation).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "report"
    >>> paths = build_report(out, quick=True, sections=["model"])
    >>> sorted(p.name for p in out.iterdir())
    ['figures', 'index.html', 'metrics.json', 'report.md', 'tables']
    """
    import matplotlib

    matplotlib.use("Agg")
    from elevator_analysis.report.sections import available_sections

    if params is not None and not isinstance(params, ElevatorParams):
        raise TypeError(f"params must be an ElevatorParams or None, got "
                        f"{type(params).__name__}")
    if config is not None and not isinstance(config, dict):
        raise TypeError(f"config must be a dict (see load_config) or None, got "
                        f"{type(config).__name__}")
    if sections is not None and (isinstance(sections, str) or not all(
            isinstance(s, str) for s in sections)):
        raise TypeError(f"sections must be a list of section ids, got {sections!r}")
    progress = progress or (lambda message: None)
    ctx = ReportContext(params=params or ElevatorParams(), quick=quick, config=config or {},
                        progress=progress)
    builders = available_sections()
    # a repeated section is built once (``--section model --section model``)
    from elevator_analysis.config import SECTION_IDS

    wanted = ([s for s in builders if s in SECTION_IDS] if sections is None
              else list(dict.fromkeys(sections)))
    unknown = [s for s in wanted if s not in builders]
    if unknown:
        raise ValueError(f"unknown report section(s) {unknown}; choose from {list(builders)}")
    if not wanted:
        raise ValueError(f"no report section given; choose from {list(builders)}")
    out = Path(out)
    final = _check_target(out)
    stage = _staging_dir(final, out)
    try:
        paths = _build_into(stage, wanted, builders, ctx, quick, progress)
        _swap_in(stage, final)
    except OSError as exc:
        shutil.rmtree(stage, ignore_errors=True)
        # say where the user asked for the report, not the staging folder (a full disk)
        msg = str(exc.strerror if exc.errno is not None and exc.strerror else exc)
        raise type(exc)(exc.errno, msg.replace(str(stage), str(out))) from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return dict(paths, html=str(out / "index.html"), markdown=str(out / "report.md"),
                metrics=str(out / "metrics.json"))


def _build_into(stage: Path, wanted, builders, ctx, quick, progress) -> dict:
    built, timings = [], {}
    writer = FigureWriter(stage, workers=2)
    try:
        for i, sid in enumerate(wanted, 1):
            progress(f"[{i}/{len(wanted)}] {sid} ...")
            t0 = time.perf_counter()
            section = builders[sid](ctx)
            timings[sid] = round(time.perf_counter() - t0, 2)
            built.append(section)
            # Figures are rendered in the background while the next section computes.
            for block in section.blocks:
                if isinstance(block, FigureBlock):
                    writer.submit(block.figure, block.name)
            progress(f"[{i}/{len(wanted)}] {sid} done in {timings[sid]:.1f} s")
        # the Findings block opens the report: the bullets of the sections built above
        built.insert(0, findings_section(built))
        info = environment_info()
        built.append(_reproducibility_section(info, timings, quick))
        meta = dict(info, quick=quick, params=ctx.params.to_dict(), trip=ctx.trip.to_dict())
        progress("writing figures and pages ...")
        return write_outputs(stage, TITLE, built, meta, writer=writer)
    except BaseException:
        writer.terminate()
        raise
    finally:
        writer.close()


# ------------------------------------------------------------ all or nothing
_REPORT_ENTRIES = ("metrics.json", "index.html", "report.md", "figures", "tables")
"""What a report consists of in its folder; anything else there (a sweep's CSV, a
``.gitkeep``) belongs to the user and is carried over into the new report folder."""
_STAGE_TAG = ".building-"


def _check_target(out: Path) -> Path:
    """The resolved report directory, checked before any computation.

    A report replaces its own files in ``out`` as a whole, so ``out`` must not be a file,
    the working directory (or one holding it), a repository root or a mount point; other
    files in it are kept. Its parent must be writable.
    """
    from elevator_analysis.io import check_output_path

    # a file, a device or a FIFO is refused, and so is one in the place of a report's own
    # file or folder (the swap would remove it with the old report)
    check_output_path(out, "report folder", folder=True)
    final = out.resolve()
    if final.is_dir():
        for entry in _REPORT_ENTRIES:
            check_output_path(out / entry, "report folder entry",
                              folder=entry in ("figures", "tables"))
    cwd = Path.cwd().resolve()
    if final == cwd or final in cwd.parents or final.parent == final:
        raise ValueError(f"report folder {out} is the working directory or holds it; a "
                         "report replaces its folder as a whole, so give a sub-folder such "
                         "as reports/")
    if final.is_dir() and ((final / ".git").exists() or os.path.ismount(final)):
        raise ValueError(f"report folder {out} is a repository root or a mount point; a "
                         "report replaces its folder as a whole, so give a sub-folder such "
                         "as reports/")
    parent = final.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OSError(exc.errno, f"cannot create the folder of the report {out}: "
                                 f"{exc.strerror}", str(parent)) from None
    if not os.access(parent, os.W_OK | os.X_OK):
        raise PermissionError(f"cannot write the report {out}: its folder {parent} is not "
                              "writable")
    return final


def _staging_dir(final: Path, out: Path) -> Path:
    """A new sibling of ``final`` the report is built in (``.<name>.building-<pid>-*``).

    Leftovers of builds whose process is gone (a SIGKILL) are removed first; user files a
    kill caught on their way into the new folder are moved back first.
    """
    prefix = f".{final.name}{_STAGE_TAG}"
    for old in final.parent.glob(prefix + "*"):
        pid = old.name[len(prefix):].split("-", 1)[0]
        if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
            if final.is_dir():
                for entry in old.iterdir():
                    if entry.name not in _REPORT_ENTRIES and not (final / entry.name).exists():
                        os.rename(entry, final / entry.name)
            shutil.rmtree(old, ignore_errors=True)
    try:
        stage = Path(tempfile.mkdtemp(prefix=f"{prefix}{os.getpid()}-", dir=final.parent))
    except OSError as exc:
        raise OSError(exc.errno, f"cannot write the report {out}: {exc.strerror}",
                      str(final.parent)) from None
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(stage, 0o777 & ~umask)     # mkdtemp makes it 0700; a report is a plain folder
    return stage


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _rename_exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False if unsupported."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_uint]
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    return False          # e.g. EINVAL on a file system without exchange: fall back


def _swap_in(stage: Path, final: Path) -> None:
    """Put the finished report ``stage`` at ``final``, removing any earlier report there.

    The user's own files in ``final`` (anything but :data:`_REPORT_ENTRIES`) are moved into
    ``stage`` first; then the two folders are exchanged in one step where the system allows
    it, so ``final`` is at every instant either the whole old or the whole new report.
    SIGINT and SIGTERM wait until the swap is done; a SIGKILL inside it leaves user files
    in the staging folder, which the next run moves back. Elsewhere the old folder is moved
    aside first.
    """
    import stat

    from elevator_analysis.errors import deferred_interrupts

    if not final.exists():
        os.rename(stage, final)
        return
    # an interrupt is held until the swap is done (blocking the signals would not do: the
    # kernel hands a process-wide signal to another thread, and Python runs its handler in
    # the main thread at once)
    with deferred_interrupts():
        os.chmod(stage, stat.S_IMODE(final.stat().st_mode))
        for entry in final.iterdir():
            if entry.name not in _REPORT_ENTRIES and not (stage / entry.name).exists():
                os.rename(entry, stage / entry.name)
        if _rename_exchange(stage, final):
            shutil.rmtree(stage, ignore_errors=True)          # now the old report
            return
        aside = Path(tempfile.mkdtemp(prefix=f".{final.name}.old-", dir=final.parent))
        os.rename(final, aside / "report")
        os.rename(stage, final)
        shutil.rmtree(aside, ignore_errors=True)
