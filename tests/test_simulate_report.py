"""The comparison report section and the simulation plots (smoke tests with real runs)."""

from __future__ import annotations

import numpy as np

from elevator_analysis.plots.simulation import envelope
from elevator_analysis.report.document import FigureBlock, Table


def test_quick_comparison_section(quick_sections, quick_context):
    ctx = quick_context
    sec = quick_sections["comparison"]
    figures = [b.name for b in sec.blocks if isinstance(b, FigureBlock)]
    tables = [b.name for b in sec.blocks if isinstance(b, Table)]
    assert all(n.startswith("comparison_") for n in figures + tables)
    assert {"comparison_case1", "comparison_case4", "comparison_error_bars",
            "comparison_reductions", "comparison_disturbance"} <= set(figures)
    assert {"comparison_errors", "comparison_reductions"} <= set(tables)
    cache = ctx.cache["comparison"]
    assert len(cache["results"]) == 20 and cache["h"] == 2e-3
    # the paper's numbers are shown beside ours, ours are computed
    red = {(r["case"], r["metric"], r["versus"]): r for r in sec.metrics["reductions"]}
    assert red[(1, "mae", "fosmc")]["paper"] == 32.71
    assert np.isfinite(red[(1, "mae", "fosmc")]["ours"])
    text = " ".join(b.markdown for b in sec.blocks if hasattr(b, "markdown"))
    assert "Why our reductions differ" in text


def test_envelope_keeps_the_band():
    t = np.arange(10001) * 1e-3
    y = np.where(np.arange(10001) % 2 == 0, 1.0, -1.0)     # a chattering ±1 signal
    te, ye = envelope(t, y, 500)
    assert te.size == 500 and ye.max() == 1.0 and ye.min() == -1.0
    assert np.all(np.diff(te) >= 0)
