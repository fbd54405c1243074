"""The "profiles" report section (quick) and the profile plots."""

from __future__ import annotations

import pytest

from elevator_analysis.report.document import FigureBlock, Table


@pytest.fixture(scope="module")
def section(quick_sections, quick_context):
    return quick_sections["profiles"], quick_context


def test_section_contents(section):
    sec, ctx = section
    assert sec.id == "profiles"
    names = [b.name for b in sec.blocks if isinstance(b, FigureBlock | Table)]
    assert all(n.startswith("profiles_") for n in names)
    assert {"profiles_paper", "profiles_optimised", "profiles_flexible", "profiles_pareto",
            "profiles_jumps", "profiles_trip_times", "profiles_ride_quality"} <= set(names)
    m = sec.metrics
    # the largest rounding jump (fast profile at 5.899 s): 3.135 - (4 - 0.65·1.153²)
    assert m["max_velocity_jump"] == pytest.approx(abs(3.135 - (4 - 0.65 * 1.153**2)),
                                                   rel=1e-9)
    # comfort travel at 1.5 m/s²: D/v + v/a + a/j = 5.283 + 1.6667 + 1.5
    assert m["min_time_comfort_comfort_limit"] == pytest.approx(5.283 + 2.5 / 1.5 + 1.5,
                                                                rel=1e-6)
    assert m["flexible_max_car_acceleration"] < m["rigid_max_car_acceleration"]
    assert m["flexible_residual_vibration"] < m["rigid_residual_vibration"]
    assert "profiles" in ctx.cache and ctx.cache["profiles"]["flexible"].duration > 8.0
    for b in sec.blocks:
        if isinstance(b, FigureBlock):
            assert type(b.figure).__name__ == "Figure"
