"""The analysis report: one command writes HTML, Markdown, metrics.json, figures and CSVs.

A report is a list of :class:`~elevator_analysis.report.document.Section`, each made by a
builder in :mod:`elevator_analysis.report.sections` from a :class:`ReportContext`. Builders
share expensive results (say, the four-case comparison) through ``ctx.cache``.

Examples
--------
>>> from elevator_analysis.report import build_report
>>> paths = build_report("reports", quick=True)          # doctest: +SKIP
>>> paths["html"]                                          # doctest: +SKIP
'reports/index.html'
"""

from __future__ import annotations

import datetime as _dt
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..params import ElevatorParams
from .document import FigureBlock, Section, Table, Text
from .render import FigureWriter, write_outputs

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

    from .. import __version__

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
              caption="Software versions and revision")
    sec.table("section_timings", ["section", "wall time [s]"],
              [[k, v] for k, v in timings.items()], caption="Time spent per section")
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
        Output directory (created if needed).
    quick : bool
        Reduced report.
    params : ElevatorParams, optional
        Elevator to analyse (nominal by default).
    config : dict, optional
        Parsed configuration (see :mod:`elevator_analysis.config`).
    sections : list of str, optional
        Section ids to build (all by default), see
        :data:`elevator_analysis.report.sections.SECTION_IDS`.
    progress : callable, optional
        Called with one message per section.

    Returns
    -------
    dict
        Paths written: ``html``, ``markdown``, ``metrics``, ``figures``, ``tables``.
    """
    import matplotlib

    matplotlib.use("Agg")
    from .sections import available_sections

    progress = progress or (lambda message: None)
    ctx = ReportContext(params=params or ElevatorParams(), quick=quick, config=config or {},
                        progress=progress)
    builders = available_sections()
    wanted = list(builders) if sections is None else sections
    unknown = [s for s in wanted if s not in builders]
    if unknown:
        raise ValueError(f"unknown report section(s) {unknown}; choose from {list(builders)}")
    built, timings = [], {}
    writer = FigureWriter(Path(out), workers=2)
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
        info = environment_info()
        built.append(_reproducibility_section(info, timings, quick))
        meta = dict(info, quick=quick, params=ctx.params.to_dict())
        progress("writing figures and pages ...")
        return write_outputs(Path(out), TITLE, built, meta, writer=writer)
    finally:
        writer.close()
