"""Report section builders, one module each; every module exposes ``build(ctx) -> Section``.

The order of :data:`SECTION_IDS` is the order of the report.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

__all__ = ["SECTION_IDS", "available_sections"]

SECTION_IDS = ["model", "profiles", "comparison", "bounds", "robustness", "drive"]


def available_sections() -> dict[str, Callable]:
    """Map section id to its builder, in report order."""
    out = {}
    for sid in SECTION_IDS:
        try:
            module = importlib.import_module(f"{__name__}.{sid}")
        except ModuleNotFoundError as exc:  # section not written yet
            if exc.name == f"{__name__}.{sid}":
                continue
            raise
        out[sid] = module.build
    return out
