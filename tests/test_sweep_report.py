"""The quick robustness report section: figure and table names, metrics, no tuning; its
second Monte Carlo runs each controller at its best shipped front point within the smallest
common torque-variation budget."""

from __future__ import annotations

import elevator_analysis.report.sections.robustness as robustness
from elevator_analysis.report import ReportContext
from elevator_analysis.report.document import FigureBlock, Table


def test_quick_section_names_and_metrics(quick_sections):
    sec = quick_sections["robustness"]
    assert sec.id == "robustness"
    names = [b.name for b in sec.blocks if isinstance(b, FigureBlock | Table)]
    assert names and all(n.startswith("robustness_") for n in names)
    assert len(names) == len(set(names))
    m = sec.metrics
    assert m["runs"] == robustness.QUICK["runs"]
    assert set(m["controllers"]) == {"fosmc-obs", "fosmc", "pismc", "pismc-obs", "pi"}
    for v in m["controllers"].values():
        assert 0.0 <= v["divergence_rate"] <= v["out_of_spec_rate"] <= 1.0
    assert "tuning" not in m                                   # the quick report skips it
    # the front points: recomputed here by brute force from the shipped fronts
    from elevator_analysis.robustness.pareto import shipped_fronts

    fronts = shipped_fronts()
    # the smallest budget (fixed before tuning) within which every front has a training point
    least = next(b for b in fronts["settings"]["budgets"]
                 if all(any(p["torque_variation"] <= b for p in e["front"])
                        for e in fronts["controllers"].values() if e["front"]))
    fp = m["front_points"]
    assert fp["budget"] == least
    assert set(fp["points"]) == {n for n, e in fronts["controllers"].items() if e["front"]}
    assert fp["runs"] == min(robustness.QUICK["tuned_runs"], robustness.QUICK["runs"])
    for name, k in fp["points"].items():
        front = fronts["controllers"][name]["front"]
        ok = [i for i, p in enumerate(front) if p["torque_variation"] <= least]
        assert k == min(ok, key=lambda i: front[i]["rmse"])      # by the training values
    assert set(fp["controllers"]) == set(fp["points"])
    for v in fp["controllers"].values():
        assert 0.0 <= v["divergence_rate"] <= v["out_of_spec_rate"] <= 1.0
    assert [f.section for f in sec.findings] == ["robustness"]
    assert "front points" in sec.findings[0].text


def test_a_tuning_budget_in_the_configuration_is_reported_unused_not_run():
    from elevator_analysis.report.document import Text

    sec = robustness.build(ReportContext(quick=True, config={"robustness": {
        "tuning_budget": 20, "runs": 4, "tuned_runs": 0}}))
    text = " ".join(b.markdown for b in sec.blocks if isinstance(b, Text))
    assert "`tuning_budget = 20` is not used" in text
    assert sec.metrics["runs"] == 4 and "front_points" not in sec.metrics
    assert "switched off" in text
