"""``elevator-analysis report``: write the complete analysis report."""

from __future__ import annotations

import argparse
import time

from elevator_analysis.cli._common import progress
from elevator_analysis.cli._config import add_config_argument, configured

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="write the analysis report (HTML, Markdown, JSON, CSV)",
                       description="Write the complete analysis report into DIR "
                                   "(default: reports/).")
    p.add_argument("--out", default="reports", metavar="DIR",
                   help="output directory (default: reports)")
    p.add_argument("--quick", action="store_true", help="reduced report in about 15 s")
    add_config_argument(p, "also its [cases], [report] and [robustness] tables")
    p.add_argument("--section", action="append", dest="sections", metavar="ID",
                   help="build only this section (repeatable)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from elevator_analysis.report import build_report

    params, config, quick, sections = None, None, args.quick, args.sections
    cfg = configured(args)
    if cfg.config is not None:
        config = cfg.config
        params = cfg.params
        quick = quick or bool(config["report"].get("quick", False))
        sections = sections or config["report"].get("sections")
        if "fronts" in config["report"]:          # read before any work, not after it
            from elevator_analysis.controllers.fronts import fronts_by_level

            try:
                fronts_by_level(config["report"]["fronts"])
            except ValueError as exc:
                raise ValueError(f"{cfg.source}: [report] fronts: {exc}") from None
    t0 = time.perf_counter()
    paths = build_report(args.out, quick=quick, params=params, config=config,
                         sections=sections, progress=progress)
    progress(f"report written to {paths['html']} in {time.perf_counter() - t0:.1f} s")
    print(paths["html"])
    return 0
