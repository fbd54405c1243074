"""Report section builders, one module each; every module exposes ``build(ctx) -> Section``.

The order of :data:`SECTION_IDS` is the order of the report. A builder adds its bullets to
the report's opening Findings block with ``sec.finding(text)``
(:meth:`~elevator_analysis.report.document.Section.finding`): one sentence generated from the
section's own results, every number in it formatted as the section prints it (see
:mod:`elevator_analysis.report.findings`, which also holds the generators of the existing
sections' bullets).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from elevator_analysis.config import OPTIONAL_SECTION_IDS, SECTION_IDS

__all__ = ["SECTION_IDS", "OPTIONAL_SECTION_IDS", "available_sections"]


def available_sections() -> dict[str, Callable]:
    """Map section id to its builder, in report order (the optional sections last)."""
    out = {}
    for sid in SECTION_IDS + OPTIONAL_SECTION_IDS:
        try:
            module = importlib.import_module(f"{__name__}.{sid}")
        except ModuleNotFoundError as exc:  # section not written yet
            if exc.name == f"{__name__}.{sid}":
                continue
            raise
        out[sid] = module.build
    return out
