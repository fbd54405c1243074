"""One list of signals and one of metrics (``_quantities.py``): the loop's logs, the result
fields, the CSV columns, the units, a result's metrics, a sweep's columns and the comparison
table all derive from them."""

from __future__ import annotations

import dataclasses
import inspect
import re

import pytest

import elevator_analysis._kernels as K
from elevator_analysis._quantities import METRICS, SIGNALS, metric
from elevator_analysis.controllers.factory import controller
from elevator_analysis.simulation.cases import Case
from elevator_analysis.simulation.comparison import TABLE_METRICS, compare, comparison_rows
from elevator_analysis.simulation.results import (
    CSV_COLUMNS,
    METRIC_UNITS,
    UNITS,
    SimulationResult,
)
from elevator_analysis.simulation.simulator import simulate


def test_the_loop_logs_every_loop_signal_once_in_the_lists_order():
    loop = [s.name for s in SIGNALS if s.source == "loop"]
    assert list(K.LOGGED) == loop
    source = inspect.getsource(K.finish)
    logged = re.findall(r"_log\(logs, slot, LOG_(\w+), k,", source)
    assert sorted(n.lower() for n in logged) == sorted(loop)     # each once
    for name in loop:
        assert getattr(K, f"LOG_{name.upper()}") == loop.index(name)


def test_result_fields_csv_columns_and_units_are_the_signals():
    fields = [f.name for f in dataclasses.fields(SimulationResult)]
    stored = [s.name for s in SIGNALS if s.source in ("time", "reference", "loop")]
    assert [f for f in fields if f in UNITS] == stored          # declared, in the list's order
    for s in SIGNALS:
        if s.source == "derived":
            assert isinstance(getattr(SimulationResult, s.name), property), s.name
    assert CSV_COLUMNS == [s.name for s in SIGNALS]
    assert UNITS == {s.name: s.unit for s in SIGNALS}
    r = simulate(Case("x", h=5e-3, duration=0.5), controller("pismc"))
    assert r.to_csv().splitlines()[0].split(",") == CSV_COLUMNS
    assert {k: u for k, (_, u) in r.signals.items()} == {k: UNITS[k] for k in r.signals}


def test_a_results_metrics_are_the_list_of_metrics_in_its_order():
    case = Case("x", h=5e-3, duration=0.5)
    full = simulate(case, controller("fosmc"))
    lean = simulate(case, controller("fosmc"), ride=False)
    assert list(full.metrics) == [m.name for m in METRICS]
    assert list(lean.metrics) == [m.name for m in METRICS if m.source != "ride"]
    assert METRIC_UNITS == {m.name: m.unit for m in METRICS}
    for m in METRICS:
        if m.alias_of is not None:
            assert full.metrics[m.name] == full.metrics[m.alias_of]
    res = compare({1: case}, ["pi"], ride=False)
    row = comparison_rows(res)[0]
    assert list(row) == ["case", "controller", *TABLE_METRICS, "diverged"]
    assert TABLE_METRICS == tuple(m.name for m in METRICS if m.table)


def test_a_sweeps_columns_are_the_lists_columns():
    from elevator_analysis.plots.robustness import METRIC_LABELS
    from elevator_analysis.robustness.sweep import (
        METRIC_COLUMN_UNITS,
        METRIC_COLUMNS,
        SweepSpec,
        evaluate_chunk,
        sweep_columns,
    )

    listed = sorted((m for m in METRICS if m.column is not None), key=lambda m: m.column)
    assert [m.column for m in listed] == list(range(len(listed)))   # no gap, no repeat
    assert METRIC_COLUMNS == tuple(m.name for m in listed)
    assert sweep_columns()[2:2 + len(listed)] == list(METRIC_COLUMNS)
    assert METRIC_COLUMN_UNITS == {m.name: m.unit for m in listed}
    assert set(METRIC_LABELS) == {m.name for m in listed if m.source != "flag"}
    row = evaluate_chunk(SweepSpec(duration=0.3, h=5e-3), "pismc", [0])[0]
    assert list(row) == sweep_columns()
    with pytest.raises(KeyError):
        metric("not_a_metric")
