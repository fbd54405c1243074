"""The quick robustness report section: figure and table names, metrics, no tuning."""

from __future__ import annotations

import elevator_analysis.report.sections.robustness as robustness
from elevator_analysis.report import ReportContext
from elevator_analysis.report.document import FigureBlock, Table


def test_quick_section_names_and_metrics():
    sec = robustness.build(ReportContext(quick=True))
    assert sec.id == "robustness"
    names = [b.name for b in sec.blocks if isinstance(b, FigureBlock | Table)]
    assert names and all(n.startswith("robustness_") for n in names)
    assert len(names) == len(set(names))
    m = sec.metrics
    assert m["runs"] == robustness.QUICK["runs"]
    assert set(m["controllers"]) == {"fosmc-obs", "fosmc", "pismc", "pismc-obs", "pi"}
    for v in m["controllers"].values():
        assert 0.0 <= v["failure_rate"] <= 1.0
    assert "tuning" not in m                                   # the quick report skips it
