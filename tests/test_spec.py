"""The spec a run must keep, and the oscillation metric it checks."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import elevator_analysis as ea
from elevator_analysis.simulation.loop import OSCILLATION_MIN_WINDOW, oscillation_window
from elevator_analysis.simulation.spec import SPEC_CRITERIA

IN_SPEC = {"diverged": 0.0, "rmse": 0.002, "saturated_fraction": 0.0, "oscillation": 2e-4,
           "stop_error": 0.003, "rollback": 0.001}


@pytest.fixture(scope="module")
def disturbed_run():
    # the 1 Hz external torque keeps the car oscillating at standstill: a window with signal
    case = dataclasses.replace(ea.paper_cases(variant="disturbed")[1], duration=10.0)
    return ea.simulate(case, ea.controller("pi"))


def test_oscillation_is_the_error_spread_over_the_second_half_of_the_final_constant_phase(
        disturbed_run):
    r = disturbed_run
    start = oscillation_window(r.v_ref, r.a_ref, r.case.h)
    # the paper ride stops at 8.565 s; the window is the second half of what follows
    stop = int(np.flatnonzero((r.v_ref != 0.0) | (r.a_ref != 0.0))[-1]) + 1
    assert start == stop + (r.t.size - stop) // 2
    e = (r.v_ref - r.v_sheave)[start:]
    two_pass = float(np.sqrt(np.mean((e - e.mean()) ** 2)))
    # Welford's running update against the two-pass formula: rounding only (≈ N ε)
    assert r.metrics["oscillation"] == pytest.approx(two_pass, rel=1e-9)
    assert r.metrics["oscillation"] > 1e-3      # the disturbance's ripple is there to find


def test_oscillation_is_nan_without_a_final_constant_phase_long_enough():
    case = dataclasses.replace(ea.paper_cases()[1], duration=1.0)
    r = ea.simulate(case, ea.controller("pi"))
    assert r.a_ref[-1] != 0.0                   # the run ends while the car accelerates
    assert math.isnan(r.metrics["oscillation"])
    v = np.r_[np.linspace(0.0, 1.0, 10), np.zeros(2 * int(OSCILLATION_MIN_WINDOW / 1e-3) - 2)]
    assert oscillation_window(v, np.zeros_like(v), 1e-3) == -1


def test_oscillation_is_a_sweep_column():
    from elevator_analysis.robustness.sweep_spec import METRIC_COLUMNS
    assert "oscillation" in METRIC_COLUMNS


def test_a_run_within_every_limit_is_in_spec_and_one_at_a_limit_too():
    spec = ea.Spec()
    assert spec.check(IN_SPEC) == () and spec.in_spec(IN_SPEC)
    at = {**IN_SPEC, **{m: getattr(spec, f) for f, m in SPEC_CRITERIA.items()}}
    assert spec.check(at) == ()


def test_each_limit_passed_is_named_in_the_order_of_the_criteria():
    spec = ea.Spec()
    for f, m in SPEC_CRITERIA.items():
        over = {**IN_SPEC, m: np.nextafter(getattr(spec, f), math.inf)}
        assert spec.check(over) == (m,)
    everything = {**IN_SPEC, **{m: 10.0 * getattr(spec, f) for f, m in SPEC_CRITERIA.items()}}
    assert spec.check(everything) == tuple(SPEC_CRITERIA.values())


def test_a_diverged_run_is_out_of_spec_for_divergence_alone():
    nan = dict.fromkeys(IN_SPEC, math.nan)
    assert ea.Spec().check({**nan, "diverged": 1.0}) == ("diverged",)
    assert ea.Spec().check({**IN_SPEC, "rmse": math.inf}) == ("diverged",)


def test_an_infinite_limit_is_off_and_a_nan_metric_is_not_checked():
    spec = ea.Spec(max_rmse=math.inf)
    assert spec.check({**IN_SPEC, "rmse": 1e6}) == ()
    assert ea.Spec().check({**IN_SPEC, "stop_error": math.nan}) == ()
    assert "rim RMSE" not in spec.describe()


@pytest.mark.parametrize("field, value, unit", [
    ("max_rmse", -1e-3, "m/s"), ("max_saturated_fraction", 1.5, "-"),
    ("max_oscillation", math.nan, "m/s"), ("max_stop_error", True, "m"),
    ("max_rollback", "1", "m")])
def test_a_limit_out_of_range_names_its_field_unit_and_range(field, value, unit):
    with pytest.raises(ValueError, match=rf"^{field} must be a number in \[0, .*\] {unit}"):
        ea.Spec(**{field: value})


def test_the_out_of_spec_rate_counts_divergence_as_its_part():
    rows = [IN_SPEC, {**IN_SPEC, "rmse": 0.01, "rollback": 0.05},
            {"diverged": 1, "rmse": math.nan}, {**IN_SPEC, "oscillation": 0.01}]
    r = ea.out_of_spec_rate(rows)
    assert r["runs"] == 4
    assert (r["out_of_spec"], r["diverged"]) == (0.75, 0.25)
    assert (r["rmse"], r["rollback"], r["oscillation"], r["stop_error"]) == (
        0.25, 0.25, 0.25, 0.0)
    assert math.isnan(ea.out_of_spec_rate([])["out_of_spec"])


def test_a_batch_is_checked_run_by_run_as_its_runs_are_one_by_one():
    cases = [dataclasses.replace(c, duration=10.0) for c in ea.paper_cases().values()]
    batch = ea.simulate_batch(cases, ea.controller("fosmc-obs"), on_divergence="mark",
                              ride=False, store_signals=False)
    spec = ea.Spec()
    per_run = [spec.check({k: v[i] for k, v in batch.metrics.items()})
               for i in range(len(cases))]
    assert spec.check_batch(batch.metrics) == per_run
    with pytest.raises(ValueError, match="one value per run"):
        spec.check_batch({"rmse": [1.0, 2.0], "diverged": [0.0]})
