"""The trip (``ea.Trip``, the ``[trip]`` table) and what follows it: profiles, the paper's
cases scaled to an elevator, the sweep, and the scan defaults that scale with the rated load
and the travel."""

from __future__ import annotations

import numpy as np
import pytest

from elevator_analysis.config import parse_config
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.profiles.reference import min_time, paper_profile
from elevator_analysis.profiles.trip import PAPER_FAST_DISTANCE, Trip
from elevator_analysis.simulation.cases import paper_cases

SMALL = ElevatorParams(car_mass=1000.0, rated_load=630.0, counterweight_mass=1250.0,
                       sheave_radius=0.20)


def test_the_paper_trip_gives_the_paper_cases_bit_for_bit():
    default, explicit = paper_cases(), paper_cases(params=ElevatorParams(), trip=Trip())
    for k in (1, 2, 3, 4):
        a, b = default[k], explicit[k]
        assert (a.name, a.payload, a.duration, a.h) == (b.name, b.payload, b.duration, b.h)
        lit = paper_profile("comfort" if k < 3 else "fast")
        for prof in (a.profile, b.profile):
            assert np.array_equal(prof.breakpoints, lit.breakpoints)
            assert np.array_equal(prof.coefficients, lit.coefficients)
            assert prof.name == lit.name
    assert [c.payload for c in default.values()] == [0.0, 325.0, 325.0, 1300.0]
    assert {c.duration for c in default.values()} == {10.0}


def test_the_paper_fast_distance_is_the_integral_of_its_literal_profile():
    assert PAPER_FAST_DISTANCE == paper_profile("fast").distance


def test_another_trip_is_the_minimum_time_s_curve_of_its_limits():
    trip = Trip(rated_speed=1.6, acceleration=0.8, jerk=0.9, distance=12.0)
    for name in ("comfort", "fast"):
        lim = trip.limits(name)
        prof = trip.profile(name)
        got = prof.limits()
        # the closed form: its limits are reached to rounding (1e-12 relative)
        assert got["max_velocity"] == pytest.approx(lim["v_max"], rel=1e-12)
        assert got["max_acceleration"] == pytest.approx(lim["a_max"], rel=1e-12)
        assert float(prof.position(prof.t_end)) == pytest.approx(lim["distance"], rel=1e-12)
        assert prof.duration == pytest.approx(min_time(**lim), rel=1e-12)
        # the run holds the paper's 1.434 s at rest after the later arrival
        assert prof.t_end == trip.run_duration >= prof.duration + 1.434


def test_the_fast_trip_defaults_to_the_paper_ratios():
    trip = Trip(rated_speed=2.0, acceleration=1.0, jerk=0.5, distance=10.0)
    # the paper's fast trip over its comfort one: 4/2.5, 1.5/1.2, 1.3/1.0, 18.98/13.2075
    assert trip.fast_speed == pytest.approx(2.0 * 1.6, rel=1e-15)
    assert trip.fast_acceleration == pytest.approx(1.0 * 1.25, rel=1e-15)
    assert trip.fast_jerk == pytest.approx(0.5 * 1.3, rel=1e-15)
    assert trip.fast_distance == pytest.approx(10.0 * PAPER_FAST_DISTANCE / 13.2075, rel=1e-15)
    assert Trip(fast_speed=3.0).fast_speed == 3.0 and not Trip(fast_speed=3.0).is_paper


@pytest.mark.parametrize("field, value, fragment", [
    ("rated_speed", 0.0, "rated_speed must be in [0.001, 50] m/s, got 0.0"),
    ("jerk", 1e3, "jerk must be in [0.001, 500] m/s³"),
    ("distance", -1.0, "distance must be in (0, 10000] m"),
    ("fast_acceleration", float("nan"), "fast_acceleration"),
])
def test_a_trip_out_of_range_names_the_field_unit_and_range(field, value, fragment):
    with pytest.raises(ValueError, match=None) as err:
        Trip(**{field: value})
    assert fragment in str(err.value)


def test_the_trip_table_is_checked_and_must_fit_the_travel():
    cfg = parse_config({"trip": {"rated_speed": 1.6, "distance": 12}}, "t.toml")
    assert cfg["trip"] == Trip(rated_speed=1.6, distance=12.0)
    assert parse_config({})["trip"] == Trip()
    for table, fragment in (
            ({"rated_sped": 1.6}, "[trip] unknown key 'rated_sped'; did you mean 'rated_speed'?"),
            ({"rated_speed": "fast"}, "[trip] rated_speed must be a number [m/s]"),
            ({"rated_speed": True}, "[trip] rated_speed must be a number"),
            ({"distance": 50.0}, "[trip] fast_distance: the fast trip travels 71.86 m, more "
                                 "than the elevator's travel of 60 m")):
        with pytest.raises(ValueError) as err:
            parse_config({"trip": table}, "t.toml")
        assert str(err.value).startswith("t.toml: ") and fragment in str(err.value), err.value


def test_cases_from_a_configuration_follow_its_trip():
    cfg = parse_config({"trip": {"rated_speed": 1.6},
                        "cases": {"a": {"payload": 100.0},
                                  "b": {"profile": "fast", "duration": 20.0},
                                  "c": {"profile": {"distance": 5.0, "v_max": 1.0,
                                                    "a_max": 0.5, "j_max": 0.5}}}})
    trip = cfg["trip"]
    a, b, c = cfg["cases"].values()
    assert a.profile.name == "comfort trip" and a.duration == trip.run_duration
    assert b.profile.name == "fast trip" and b.duration == 20.0
    assert c.profile.name == "S-curve"
    # without a [trip] the names are the paper's literal profiles, for 10 s
    d = parse_config({"cases": {"d": {"profile": "fast"}}})["cases"]["d"]
    assert d.profile.name == "paper fast" and d.duration == 10.0


def test_paper_cases_scale_with_the_rated_load_and_follow_the_trip():
    trip = Trip(rated_speed=1.6)
    cases = paper_cases(params=SMALL, trip=trip)
    share = 630.0 / 1600.0
    assert [c.payload for c in cases.values()] == [0.0, 325.0 * share, 325.0 * share,
                                                   1300.0 * share]
    assert [c.profile.name for c in cases.values()] == ["comfort trip"] * 2 + ["fast trip"] * 2
    assert {c.duration for c in cases.values()} == {trip.run_duration}
    # the comfort trip at 1.6 m/s arrives after the paper's 10 s runs end: the run is longer
    assert min_time(13.2075, 1.6, 1.2, 1.0) > 10.0 and trip.run_duration > 10.0


def test_the_sweep_follows_the_trip_and_records_it_only_when_it_is_not_the_papers():
    from elevator_analysis.robustness.sweep import SweepSpec

    assert "trip" not in SweepSpec().to_dict()
    assert SweepSpec().reference().name == "paper comfort"
    trip = Trip(rated_speed=1.6)
    spec = SweepSpec(profile="fast", trip=trip, params=SMALL, duration=trip.run_duration)
    assert spec.to_dict()["trip"] == trip.to_dict()
    assert spec.reference().name == "fast trip"
    with pytest.raises(TypeError, match="trip must be a Trip"):
        SweepSpec(trip={"rated_speed": 1.6})


def test_scan_and_spread_defaults_scale_with_the_rated_load_and_the_travel():
    from elevator_analysis.model.analysis import rope_resonance_map
    from elevator_analysis.robustness.distributions import Uncertainty

    other = ElevatorParams(car_mass=1000.0, rated_load=630.0, counterweight_mass=1250.0,
                           travel=30.0, sheave_radius=0.2)
    m = rope_resonance_map(other, positions=None, payloads=None)
    assert np.array_equal(m.payloads, 630.0 * np.array([0.0, 0.25, 0.5, 0.75, 1.0]))
    assert m.positions[0] == 0.0 and m.positions[-1] == 30.0
    assert Uncertainty.around(other).payload.args == (0.0, 630.0)
    assert Uncertainty.around(ElevatorParams()) == Uncertainty()


def test_the_tuners_cases_keep_their_share_of_the_rated_load():
    from elevator_analysis.robustness.pareto import heldout_cases, training_cases

    share = 630.0 / 1600.0
    small = [c.payload for c in training_cases(h=5e-3, duration=1.0, params=SMALL)]
    nominal = [c.payload for c in training_cases(h=5e-3, duration=1.0)]
    # the same unit draws times each elevator's rated load: equal up to the rounding of
    # u·630 against (u·1600)·(630/1600), a few ulps
    assert small == pytest.approx([p * share for p in nominal], rel=1e-13)
    assert max(c.payload for c in heldout_cases(h=5e-3, duration=1.0, params=SMALL)) \
        <= 1.25 * 630.0


@pytest.mark.slow
def test_the_profiles_section_shows_the_configured_trips():
    from elevator_analysis.report import ReportContext
    from elevator_analysis.report.document import Table
    from elevator_analysis.report.sections.profiles import build

    trip = Trip(rated_speed=1.6)
    sec = build(ReportContext(quick=True, config={"trip": trip}))
    table = next(b for b in sec.blocks if isinstance(b, Table)
                 and b.name == "profiles_configured_trips")
    assert [r[0] for r in table.rows] == ["comfort", "fast"]
    assert table.rows[0][2] == 1.6 and table.rows[1][2] == trip.fast_speed
    assert sec.metrics["trip_run_duration"] == trip.run_duration
    assert sec.metrics["trip_arrival_comfort"] == pytest.approx(
        min_time(13.2075, 1.6, 1.2, 1.0), rel=1e-12)
