"""Metrics against hand-computed values (exact arithmetic on small arrays)."""

from __future__ import annotations

import numpy as np
import pytest

from elevator_analysis.simulation.metrics import (
    mae,
    peak_abs,
    reduction_percent,
    rmse,
    saturated_fraction,
    total_variation,
)


def test_mae_rmse_by_hand():
    e = np.array([3.0, -4.0, 0.0, 1.0])
    assert mae(e) == pytest.approx(2.0, abs=0)          # (3+4+0+1)/4, exact in binary
    assert rmse(e) == pytest.approx(np.sqrt(26 / 4), rel=1e-15)


def test_rmse_at_least_mae_and_equal_for_constant_magnitude():
    rng = np.random.default_rng(0)
    e = rng.standard_normal(1000)
    assert rmse(e) >= mae(e)                            # Cauchy–Schwarz
    c = np.array([0.5, -0.5, 0.5])
    assert rmse(c) == pytest.approx(mae(c), rel=1e-15)


def test_batch_axis():
    E = np.array([[1.0, -2.0], [3.0, 2.0]])             # (N=2, B=2)
    assert np.array_equal(mae(E), [2.0, 2.0])
    assert np.array_equal(peak_abs(E), [3.0, 2.0])
    assert np.array_equal(total_variation(E), [2.0, 4.0])
    assert np.array_equal(mae(E.T, axis=1), [2.0, 2.0])


def test_total_variation_and_peak():
    u = np.array([0.0, 5.0, -5.0, -5.0, 1.0])
    assert total_variation(u) == 5 + 10 + 0 + 6
    assert peak_abs(u) == 5.0
    assert total_variation(np.full(7, 3.0)) == 0.0      # constant: no chattering


def test_saturated_fraction():
    u = np.array([8000.0, -8000.0, 7999.0, 0.0])
    assert saturated_fraction(u, 8000.0) == 0.5
    # the tolerance counts a torque clipped with round-off as saturated
    assert saturated_fraction(np.array([8000.0 * (1 - 1e-12)]), 8000.0) == 1.0


def test_reduction_percent():
    assert reduction_percent(1.0, 4.0) == 75.0
    assert reduction_percent(4.0, 4.0) == 0.0
    assert reduction_percent(8.0, 4.0) == -100.0        # worse than the benchmark
    assert np.array_equal(reduction_percent(np.array([1.0, 2.0]), 4.0), [75.0, 50.0])
    assert np.isnan(reduction_percent(1.0, 0.0)) or np.isinf(reduction_percent(1.0, 0.0))
