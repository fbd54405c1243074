"""The gain-design procedure: stored defaults, its fairness properties, bounds, gain files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from elevator_analysis.controllers._gainbase import DEFAULT_GAINS_PATH
from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.gains import (
    PAPER_CASE_LIMITS,
    default_gains,
    design_gains,
    disturbance_bound,
    gain_set_to_dict,
    gains_from_dict,
    gains_table,
    load_gains,
    rope_anti_resonance,
    save_gains,
)
from elevator_analysis.controllers.observer import ObserverGains
from elevator_analysis.controllers.speed import FOSMCGains, PIGains, PISMCGains
from elevator_analysis.model.params import GRAVITY, ElevatorParams

P = ElevatorParams()


def test_stored_defaults_equal_the_procedure():
    # exact: the procedure rounds to 4 significant digits and the stored file is its output
    # (regenerate it with ``python tests/test_gains.py --write``)
    assert json.loads(DEFAULT_GAINS_PATH.read_text()) == gain_set_to_dict(design_gains(P))
    assert gain_set_to_dict(default_gains()) == gain_set_to_dict(design_gains(P))
    # and the dataclass defaults are the no-observer FOSMC, PISMC and observer sets
    d = default_gains()
    assert FOSMCGains() == d["fosmc"]["gains"]
    assert PISMCGains() == d["pismc"]["gains"]
    assert ObserverGains() == d["fosmc-obs"]["observer"]
    for name in d:
        assert controller(name).gains == d[name]["gains"]


def test_anti_resonance_is_the_held_sheave_rope_mode():
    # independent of python-control: with the sheave held, the car bounces on its rope at
    # √(k_car/m_car); the lowest over the cases is the 20-person car at the bottom landing
    k_cwt, k_car = P.rope_stiffness(0.0)
    m = P.with_payload(1300.0).car_total_mass
    # 1e-6 relative: eigenvalue (zero) computation of a 6-state model, well-conditioned;
    # the anti-resonance is in Hz
    assert rope_anti_resonance(P) == pytest.approx(math.sqrt(k_car / m) / (2 * math.pi),
                                                   rel=1e-6)


def test_disturbance_bound_from_the_physics():
    b = disturbance_bound(P)
    assert b.worst_case == 4
    row = b.per_case[3]
    R, J = P.sheave_radius, P.sheave_inertia
    p4 = P.with_payload(1300.0)
    assert row["gravity"] == pytest.approx((2300.0 - 1800.0) * GRAVITY * R, rel=1e-12)
    # quasi-static rope torque R(m_w + m_car)a is the floor of the rope term; the dynamic
    # overshoot adds less than 15 % here (jerk ramps ≥ 0.9 s vs rope periods ≤ 0.4 s)
    quasi = R * (p4.counterweight_mass + p4.car_total_mass) * 1.5
    assert quasi < row["ropes"] < 1.15 * quasi
    assert b.d_max == pytest.approx(R / J * (abs(row["gravity"]) + 40.0 + row["ropes"]),
                                    rel=1e-12)
    # brake release of the empty car (gravity alone) is inside the bound
    assert abs(P.control_gain * P.gravity_torque) < b.d_max
    assert 25.0 < b.d_max < 40.0
    # rate: (R/J) R 2 j (m_w + m_car) for the fast profile, 20 persons
    assert b.d_rate_max == pytest.approx(R / J * R * 2 * 1.3 * 4100.0, rel=1e-12)
    assert len(b.per_case) == len(PAPER_CASE_LIMITS)


def test_procedure_gives_every_controller_the_same_bandwidth_and_budget():
    gs = design_gains(P)
    w_c = gs["pismc"]["gains"].integral_gain / gs["pismc"]["gains"].proportional_gain
    # one octave below the anti-resonance (4 significant digits: rel 5e-4)
    assert w_c == pytest.approx(0.5 * 2 * math.pi * rope_anti_resonance(P), rel=5e-4)
    assert 1.0 < w_c / (2 * math.pi) < 1.5          # the ~1-1.5 Hz of the design brief
    f = gs["fosmc"]["gains"]
    e_ref = 0.01
    # the FOSMC surface's describing gain at e_ref puts the crossover of ρ k_eq s^{-α0} at ω_c
    k_eq = (f.low_power_gain * e_ref**f.low_power_exponent
            + f.high_power_gain * e_ref**f.high_power_exponent) / e_ref
    crossover = (f.surface_weight * k_eq) ** (1.0 / f.surface_order)
    assert crossover == pytest.approx(w_c, rel=2e-3)   # two 4-digit roundings
    # the two power terms balance at e_ref, and g(e)/e is smallest near it (no weaker level)
    assert f.low_power_gain * e_ref**0.5 == pytest.approx(f.high_power_gain * e_ref**1.5,
                                                          rel=1e-3)
    e = np.geomspace(1e-5, 1.0, 200)
    ratio = (f.low_power_gain * e**-0.5 + f.high_power_gain * e**0.5) / k_eq
    assert ratio.min() > 0.999
    # switching: κ × the disturbance each faces
    bound = disturbance_bound(P)
    assert f.switching_gain == pytest.approx(1.2 * bound.d_max, rel=1e-3)
    assert gs["pismc"]["gains"].switching_gain == f.switching_gain
    o = gs["fosmc-obs"]["observer"]
    d_res = bound.d_rate_max / o.estimate_linear_gain
    assert gs["fosmc-obs"]["gains"].switching_gain == pytest.approx(1.2 * d_res, rel=1e-3)
    assert o.estimate_linear_gain == pytest.approx(5 * w_c, rel=1e-3)
    # the observer-free FOSMC dominates the bound, as its reaching condition demands
    # (docs: theory/laws, Designed gains)
    assert f.switching_gain > bound.d_max


def test_design_options_and_errors():
    gs = design_gains(P, bandwidth_hz=1.0, d_max=10.0, d_rate_max=5.0)
    assert gs["pismc"]["gains"].integral_gain == pytest.approx(2 * math.pi, rel=5e-4)
    assert gs["pismc"]["gains"].switching_gain == 12.0
    for kw in ({"bandwidth_hz": 0.0}, {"separation": 1.0}, {"margin": 0.5},
               {"error_scale": -1.0}):
        with pytest.raises(ValueError, match=next(iter(kw))):
            design_gains(P, **kw)


def test_gain_set_round_trips_json_and_dict(tmp_path):
    gs = design_gains(P)
    path = save_gains(tmp_path / "g.json", gs)
    back = load_gains(path)
    assert gain_set_to_dict(back) == gain_set_to_dict(gs)
    assert gains_from_dict(json.loads(path.read_text()))["fosmc"]["gains"] == gs["fosmc"]["gains"]
    # a controller built from the file equals the one built from the set
    c = controller("fosmc-obs", gains=path)
    assert c.gains == gs["fosmc-obs"]["gains"]
    assert c.observer.gains == gs["fosmc-obs"]["observer"]
    # batched gains survive the round trip as lists
    g = FOSMCGains(switching_gain=np.array([1.0, 2.0]))
    assert FOSMCGains.from_dict(g.to_dict()) == g


def test_toml_gain_file_with_partial_entries(tmp_path):
    path = tmp_path / "tuned.toml"
    path.write_text('[pismc.gains]\nswitching_gain = 25.0\n\n'
                    '["fosmc-obs".observer]\nestimate_linear_gain = 60.0\n')
    gs = load_gains(path)
    assert gs["pismc"]["gains"].switching_gain == 25.0
    assert gs["pismc"]["gains"].integral_gain == default_gains()["pismc"]["gains"].integral_gain
    assert gs["fosmc-obs"]["observer"].estimate_linear_gain == 60.0
    assert gs["fosmc-obs"]["gains"] == default_gains()["fosmc-obs"]["gains"]
    assert controller("pismc", gains=path).gains.switching_gain == 25.0
    with pytest.raises(ValueError, match="no entry 'fosmc'"):
        controller("fosmc", gains=path)


def test_gain_file_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"pismc": {"gains": {"switching_gain": -1}}}')
    with pytest.raises(ValueError, match=r"bad.json: switching_gain \(K\) must be in"):
        load_gains(bad)
    bad.write_text('{"lqr": {}}')
    with pytest.raises(ValueError, match=r"unknown controller or gain names \['lqr'\]"):
        load_gains(bad)
    bad.write_text('{"pismc": {}, "lqr": {}}')
    with pytest.raises(ValueError, match="unknown controller 'lqr'"):
        load_gains(bad)
    bad.write_text('{"fosmc": {"observer": {}}}')
    with pytest.raises(ValueError, match="unknown block 'observer' for 'fosmc'"):
        load_gains(bad)
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not valid"):
        load_gains(bad)
    with pytest.raises(ValueError, match="unknown controller or gain names"):
        gains_from_dict({"switching_gain": 1.0, "estimate_linear_gain": 2.0})
    with pytest.raises(ValueError, match="unknown FOSMCGains field 'k9'"):
        FOSMCGains.from_dict({"k9": 1.0})


def test_gains_table_rows():
    rows = gains_table()
    # fosmc-obs, fosmc, pismc, pismc-obs (+ its observer, the same as fosmc-obs's), pi
    n = len(FOSMCGains.field_names()) * 2 + len(PISMCGains.field_names()) * 2 \
        + len(ObserverGains.field_names()) * 2 + len(PIGains.field_names())
    assert len(rows) == n
    r = next(r for r in rows if r["controller"] == "fosmc" and r["name"] == "switching_gain")
    assert r["symbol"] == "k4" and r["unit"] == "m/s²" and r["block"] == "controller"
    assert {r["block"] for r in rows if r["controller"] == "fosmc-obs"} == {"controller",
                                                                            "observer"}


def test_design_gains_rejects_non_positive_disturbance_bounds():
    import pytest

    from elevator_analysis.controllers.gains import design_gains

    for kw in ({"d_max": 0.0}, {"d_rate_max": 0.0}, {"d_max": float("nan")}):
        with pytest.raises(ValueError, match="d_"):
            design_gains(**kw)


def test_observer_switching_gain_never_exceeds_the_benchmarks():
    # a very slow design makes the observer residual large; it is capped at d_max
    from elevator_analysis.controllers.gains import design_gains

    gs = design_gains(bandwidth_hz=0.01)
    assert gs["fosmc-obs"]["gains"].switching_gain <= gs["fosmc"]["gains"].switching_gain


def test_the_paper_trip_designs_the_stored_defaults():
    from elevator_analysis.controllers.factory import designed_controllers
    from elevator_analysis.controllers.gains import case_limits, designed_gain_set
    from elevator_analysis.profiles.trip import Trip

    assert case_limits() == case_limits(Trip()) == PAPER_CASE_LIMITS
    # exact: the same procedure on the same numbers
    assert gain_set_to_dict(design_gains(P, trip=Trip())) == json.loads(
        DEFAULT_GAINS_PATH.read_text())
    assert designed_gain_set(P, Trip()) is not None
    assert gain_set_to_dict(designed_gain_set(P, Trip())) == gain_set_to_dict(default_gains())
    for name, ctrl in designed_controllers(P, trip=Trip()).items():
        assert ctrl.gains == default_gains()[name]["gains"]


def test_a_configured_trip_bounds_the_disturbance_by_its_own_limits():
    from elevator_analysis.controllers.factory import designed_controllers
    from elevator_analysis.controllers.gains import case_limits
    from elevator_analysis.profiles.trip import Trip

    gentle = Trip(rated_speed=1.6, acceleration=0.6, jerk=0.65, distance=12.0)
    cases = case_limits(gentle)
    fast = gentle.limits("fast")
    assert [c[0] for c in cases] == [c[0] for c in PAPER_CASE_LIMITS]      # the payloads
    assert cases[0][1:] == (0.6, 0.65) and cases[3][1:] == (fast["a_max"], fast["j_max"])
    b = disturbance_bound(P, cases)
    # analytic: the rate bound is linear in the jerk, (R/J) R 2 j (m_w + m_car) at the
    # rated car, so it scales with the fast trip's jerk exactly (1e-12: round-off)
    assert b.d_rate_max == pytest.approx(disturbance_bound(P).d_rate_max * fast["j_max"] / 1.3,
                                         rel=1e-12)
    # |D| of case 4 by the formula, with the trip's fast limits (independent of the code's
    # loop: the same physics written out)
    p4 = P.with_payload(1300.0)
    k_cwt, k_car = p4.rope_stiffness(np.linspace(0.0, 20.0, 11))
    w_cwt = math.sqrt(k_cwt.min() / p4.counterweight_mass)
    w_car = math.sqrt(k_car.min() / p4.car_total_mass)
    R, J = P.sheave_radius, P.sheave_inertia
    a, j = fast["a_max"], fast["j_max"]
    ropes = R * (p4.counterweight_mass * (a + 2 * j / w_cwt)
                 + p4.car_total_mass * (a + 2 * j / w_car))
    d4 = R / J * (abs(p4.gravity_torque) + p4.coulomb_friction + ropes)
    assert b.per_case[3]["d"] == pytest.approx(d4, rel=1e-12)
    assert b.d_max < disturbance_bound(P).d_max          # gentler trips, smaller bound
    gs = designed_controllers(P, trip=gentle)
    # κ × the trip's bound, to the 4 significant digits of the design
    assert gs["fosmc"].gains.switching_gain == pytest.approx(1.2 * b.d_max, rel=5e-4)
    assert gs["fosmc"].gains.switching_gain < default_gains()["fosmc"]["gains"].switching_gain


if __name__ == "__main__":      # python tests/test_gains.py --write: the stored defaults
    import sys

    if sys.argv[1:] != ["--write"]:
        raise SystemExit("usage: python tests/test_gains.py --write")
    save_gains(DEFAULT_GAINS_PATH, design_gains(P))
    print(f"wrote {DEFAULT_GAINS_PATH}")
