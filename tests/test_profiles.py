"""Tests of elevator_analysis.profiles.reference: literal paper profiles, S-curves, ride quality."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import linprog

from elevator_analysis.profiles.reference import (
    Profile,
    RideQuality,
    min_time,
    paper_profile,
    ride_quality,
    scurve,
    scurve_regime,
)


# --------------------------------------------------------------- the paper's formulas
def typed_comfort(t):
    """Eq. (68) typed in from the paper, evaluated with if/elif (independent)."""
    p = 0.5
    if t < 1.2:
        return p * t**2
    if t < 2.083:
        return 0.72 + 1.2 * (t - 1.2)
    if t < 3.283:
        return 2.5 - p * (3.283 - t) ** 2
    if t < 5.283:
        return 2.5
    if t < 6.483:
        return 2.5 - p * (t - 5.283) ** 2
    if t < 7.366:
        return 1.78 - 1.2 * (t - 6.483)
    if t < 8.566:
        return p * (8.566 - t) ** 2
    return 0.0


def typed_fast(t):
    """Eq. (69) typed in from the paper."""
    q = 0.65
    if t < 1.154:
        return q * t**2
    if t < 2.667:
        return 0.865 + 1.5 * (t - 1.154)
    if t < 3.821:
        return 4 - q * (3.821 - t) ** 2
    if t < 4.746:
        return 4.0
    if t < 5.899:
        return 4 - q * (t - 4.746) ** 2
    if t < 7.412:
        return 3.135 - 1.5 * (t - 5.899)
    if t < 8.566:
        return q * (8.566 - t) ** 2
    return 0.0


TYPED = {"comfort": (typed_comfort, [1.2, 2.083, 3.283, 5.283, 6.483, 7.366, 8.566]),
        "fast": (typed_fast, [1.154, 2.667, 3.821, 4.746, 5.899, 7.412, 8.566])}


@pytest.mark.parametrize("name", ["comfort", "fast"])
def test_literal_reproduction(name):
    f, bps = TYPED[name]
    prof = paper_profile(name)
    eps = 1e-9
    t = np.concatenate([np.linspace(0, 10, 2001), np.array(bps) - eps, np.array(bps),
                        np.array(bps) + eps])
    expected = np.array([f(x) for x in t])
    # 1e-12 m/s: the local re-expansion of each polynomial only adds float rounding.
    np.testing.assert_allclose(prof.velocity(t), expected, rtol=0, atol=1e-12)
    assert prof.duration == 8.566 and prof.t_end == 10.0
    # jumps: the left/right limits differ exactly as the paper's formulas do
    jumps = prof.velocity_jumps()
    np.testing.assert_allclose(jumps[:, 0], bps)
    ref = [f(b) - f(b - 1e-12) for b in bps]
    # 1e-9 m/s: the reference takes the left limit 1e-12 s early (slope <= 1.5 m/s^2).
    np.testing.assert_allclose(jumps[:, 1], ref, atol=1e-9)


def test_jump_sizes():
    c = paper_profile("comfort").velocity_jumps()[:, 1]
    f = paper_profile("fast").velocity_jumps()[:, 1]
    # exact rounding arithmetic of the paper's constants, e.g. 0.72 + 1.2*0.883 - 1.78
    np.testing.assert_allclose(c, [0, 4e-4, 0, 0, 0, -4e-4, 0], atol=1e-12)
    q = 0.65
    ref_fast = [0.865 - q * 1.154**2,
                (4 - q * 1.154**2) - (0.865 + 1.5 * 1.513),
                0.0, 0.0,
                3.135 - (4 - q * 1.153**2),
                q * 1.154**2 - (3.135 - 1.5 * 1.513),
                0.0]
    np.testing.assert_allclose(f, ref_fast, atol=1e-12)
    assert abs(f).max() < 9e-4


@pytest.mark.parametrize("name", ["comfort", "fast"])
def test_paper_derivatives_and_position(name):
    f, bps = TYPED[name]
    prof = paper_profile(name)
    edges = [0.0, *bps, 10.0]
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        tt = np.linspace(lo, hi, 9)[1:-1]
        h = 1e-5
        fd = np.array([(f(x + h) - f(x - h)) / (2 * h) for x in tt])
        # 1e-8: central difference of a quadratic is exact up to rounding (~1e-16/h).
        np.testing.assert_allclose(prof.acceleration(tt), fd, atol=1e-8)
        fd2 = np.array([(f(x + h) - 2 * f(x) + f(x - h)) / h**2 for x in tt])
        # 1e-4: second difference rounding error ~ 1e-16 / h^2 = 1e-6 relative to O(1).
        np.testing.assert_allclose(prof.jerk(tt), fd2, atol=1e-4)
    # position: adaptive quadrature of the paper's formula, integrated piece by piece
    tq = np.array([0.7, 2.0, 4.0, 6.0, 8.0, 8.566, 10.0])
    ref = [sum(quad(f, a, min(b, x))[0] for a, b in zip(edges[:-1], edges[1:], strict=True)
               if a < x) for x in tq]
    # 1e-10 m: quad's absolute error on smooth pieces.
    np.testing.assert_allclose(prof.position(tq), ref, atol=1e-10)
    travel = {"comfort": 13.2075, "fast": 18.98}[name]
    # fast: "about 18.98 m" (docs: theory/profiles); literal integral is 18.9809 m.
    assert prof.distance == pytest.approx(travel, abs=1e-12 if name == "comfort" else 1e-3)


def test_vectorised_and_scalar():
    p = paper_profile("comfort")
    assert isinstance(p.velocity(1.0), float)
    t = np.linspace(0, 10, 12).reshape(3, 4)
    for fn in (p.velocity, p.acceleration, p.jerk, p.position):
        assert fn(t).shape == (3, 4)
    assert p.velocity(-1.0) == 0.0 and p.position(-1.0) == 0.0
    assert p.position(12.0) == pytest.approx(p.distance)
    with pytest.raises(ValueError, match="name must be one of"):
        paper_profile("slow")


# -------------------------------------------------------------------------- S-curves
REGIMES = {  # (distance, v_max, a_max, j_max) -> expected regime
    "i": (13.2075, 2.5, 1.2, 1.0),
    "ii": (20.0, 1.0, 1.5, 1.0),
    "iii": (6.0, 4.0, 1.0, 2.0),
    "iv": (1.0, 2.5, 1.5, 1.0),
}


@pytest.mark.parametrize("regime", list(REGIMES))
def test_scurve_regimes(regime):
    D, V, A, J = REGIMES[regime]
    s = scurve(D, V, A, J)
    assert s.info["regime"] == regime == scurve_regime(D, V, A, J)
    assert s.duration == pytest.approx(min_time(D, V, A, J), rel=1e-14)
    # distance: exact position and a fine trapezoid (error ~ h^2 * max|a| * T / 12 < 1e-8 m)
    assert s.position(s.duration) == pytest.approx(D, rel=1e-12)
    t = np.linspace(0, s.duration, 200001)
    v = s.velocity(t)
    assert np.trapezoid(v, t) == pytest.approx(D, rel=1e-9)
    # limits (1e-12 relative: float rounding of the phase arithmetic)
    lim = s.limits()
    assert lim["max_velocity"] <= V * (1 + 1e-12)
    assert lim["max_acceleration"] <= A * (1 + 1e-12)
    assert lim["max_jerk"] <= J * (1 + 1e-12)
    assert np.all(v >= -1e-12)
    # continuity of v and a at every breakpoint (1e-12: rounding only)
    bp = s.breakpoints[1:-1]
    for fn in (s.velocity, s.acceleration):
        np.testing.assert_allclose(fn(bp), fn(bp - 1e-13), atol=1e-12)
    assert abs(s.velocity(s.duration)) < 1e-12 and abs(s.acceleration(s.duration)) < 1e-12
    if regime in ("i", "ii"):
        assert lim["max_velocity"] == pytest.approx(V, rel=1e-12)
    else:
        assert lim["max_velocity"] < V
    if regime in ("i", "iii"):
        assert lim["max_acceleration"] == pytest.approx(A, rel=1e-12)
    else:
        assert lim["max_acceleration"] < A


def test_min_time_known_formulas():
    # symmetric textbook cases: (i) T = D/v + v/a + a/j ; (iv) T = 4 (D/(2j))^(1/3)
    assert min_time(13.2075, 2.5, 1.2, 1.0) == pytest.approx(13.2075 / 2.5 + 2.5 / 1.2 + 1.2,
                                                             rel=1e-14)
    assert min_time(1.0, 2.5, 1.5, 1.0) == pytest.approx(4 * 0.5 ** (1 / 3), rel=1e-14)
    assert min_time(20.0, 1.0, 1.5, 1.0) == pytest.approx(20.0 + 2.0, rel=1e-14)
    # continuity of T across the regime boundaries (1e-9: closed forms meet exactly)
    D_iii = 2 * 1.0**3 / 2.0**2
    assert min_time(D_iii * (1 + 1e-12), 4.0, 1.0, 2.0) == pytest.approx(
        min_time(D_iii * (1 - 1e-12), 4.0, 1.0, 2.0), rel=1e-9)


def _lp_max_distance(T, V, A, J, n=300):
    """Brute force: max rest-to-rest distance in time T by an LP over piecewise-constant jerk."""
    h = T / n
    # state after k steps is linear in the jerks: a_k = h Σ j, v_k, p_k exact polynomials
    k = np.arange(n)
    rows_a, rows_v = [], []
    for m in range(1, n + 1):
        w = (k < m).astype(float)
        tau = (m - k - 1) * h  # time from the end of interval i to node m
        rows_a.append(w * h)
        rows_v.append(w * (h * h / 2 + h * tau))
    Aa, Av = np.array(rows_a), np.array(rows_v)
    tau_end = (n - k - 1) * h
    pos = h**3 / 6 + (h**2 / 2) * tau_end + (h * tau_end**2) / 2
    A_ub = np.vstack([Aa, -Aa, Av, -Av])
    b_ub = np.concatenate([np.full(n, A), np.full(n, A), np.full(n, V), np.full(n, V)])
    A_eq = np.vstack([Aa[-1], Av[-1]])
    res = linprog(-pos, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=[0, 0], bounds=[(-J, J)] * n,
                  method="highs")
    assert res.status == 0
    return -res.fun


@pytest.mark.parametrize("regime", list(REGIMES))
def test_min_time_brute_force(regime):
    D, V, A, J = REGIMES[regime]
    T = min_time(D, V, A, J)
    # A discretised LP (300 jerk intervals) is an independent upper/lower check: 1 % in time
    # covers the grid's restriction of the switching instants (error O(T/n) ~ 0.3 %).
    assert _lp_max_distance(1.01 * T, V, A, J) >= D
    assert _lp_max_distance(0.99 * T, V, A, J) < D


@pytest.mark.parametrize("arg,index", [("distance", 0), ("v_max", 1), ("a_max", 2),
                                       ("j_max", 3)])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.inf, math.nan])
def test_scurve_bad_input(arg, index, bad):
    args = [10.0, 2.5, 1.2, 1.0]
    args[index] = bad
    unit = ["m", "m/s", "m/s²", "m/s³"][index]
    # the ranges of profiles.LIMIT_RANGES, e.g. "v_max must be in [0.001, 50] m/s"
    with pytest.raises(ValueError, match=rf"{arg} must be in [\(\[][0-9.e-]+, [0-9.e+]+\] {unit}"):
        scurve(*args)
    with pytest.raises(ValueError, match=arg):
        min_time(*args)


def test_profile_validation():
    with pytest.raises(ValueError, match="breakpoints"):
        Profile(np.array([0.0, 1.0, 0.5]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="one more entry"):
        Profile(np.array([0.0, 1.0]), np.zeros((2, 3)))
    p = Profile.from_jerk([1, 1, 1], [1, 0, -1], t_end=5.0)
    assert p.duration == 3.0 and p.t_end == 5.0 and p.velocity(4.0) == pytest.approx(2.0)


# ---------------------------------------------------------------------- ride quality
def test_ride_quality_on_paper_profile():
    p = paper_profile("comfort")
    s = p.sample(1e-3)
    rq = ride_quality(s["t"], s["acceleration"], s["velocity"], arrival_time=p.duration)
    assert isinstance(rq, RideQuality) and rq["a95"] == rq.a95
    assert set(rq.to_dict()) == set(rq)
    # plateau 1.2 m/s²; the 10 Hz low-pass smears the 4e-4-jumps' tiny acceleration steps:
    # 2e-3 allows the filter's overshoot at the plateau corners.
    assert rq.a95 == pytest.approx(1.2, abs=2e-3)
    assert rq.max_acceleration == pytest.approx(1.2, abs=2e-3)
    # jerk 1.0 m/s³; the zero-phase 5 Hz low-pass overshoots a jerk step by a few %.
    assert rq.max_jerk == pytest.approx(1.0, rel=0.05)
    assert rq.max_velocity == pytest.approx(2.5, abs=1e-12)
    # |v| > 0.01 from sqrt(0.02) s until 8.566 - sqrt(0.02) s, to within one sample (1 ms)
    assert rq.flight_time == pytest.approx(8.566 - 2 * math.sqrt(0.02), abs=2e-3)
    assert rq.vibration_pp < 1e-6          # a profile at constant speed does not vibrate
    # after arrival the profile is at rest; 1e-4 m/s² is the zero-phase filter's tail of the
    # last jerk step one filter period (0.1 s) later.
    assert rq.residual_vibration_pp < 1e-4


def test_ride_quality_noisy_sampled_signal():
    p = scurve(13.2075, 2.5, 1.2, 1.0, t_end=10.0)
    s = p.sample(1e-3)
    rng = np.random.default_rng(1)
    amp, f = 0.05, 4.5
    a = s["acceleration"] + amp * np.sin(2 * np.pi * f * s["t"]) \
        + 0.01 * rng.standard_normal(s["t"].size)
    rq = ride_quality(s["t"], a)               # v integrated from a
    # vibration: 2*amp attenuated by |H(4.5 Hz)|² = 1/(1+0.45^4) = 0.96 of the 10 Hz
    # filter pass pair; 5 % covers that and the filtered noise (std ~ 1e-3 m/s²).
    assert rq.vibration_pp == pytest.approx(2 * amp, rel=0.05)
    assert rq.max_velocity == pytest.approx(2.5, abs=0.01)   # integrated noise ~ 1e-3 m/s
    assert rq.a95 == pytest.approx(1.2, abs=0.06)            # plateau ± vibration amplitude
    # non-uniform grids are resampled; result nearly unchanged (same signal)
    idx = np.sort(np.concatenate([np.arange(0, s["t"].size, 2), [1, 3]]))
    rq2 = ride_quality(s["t"][idx], a[idx])
    assert rq2.max_velocity == pytest.approx(rq.max_velocity, abs=0.01)


def test_ride_quality_short_trip_and_errors():
    s = scurve(1.0, 2.5, 1.5, 1.0, t_end=5.0).sample(1e-3)
    rq = ride_quality(s["t"], s["acceleration"], s["velocity"])
    assert rq.max_velocity < 2.5
    with pytest.raises(ValueError, match="same length"):
        ride_quality([0, 1, 2], [0, 1])
    with pytest.raises(ValueError, match="increasing"):
        ride_quality([0, 2, 1], [0, 1, 2])
    with pytest.raises(ValueError, match="finite"):
        ride_quality([0, 1, 2], [0, np.nan, 2])
    with pytest.raises(ValueError, match="plateau_fraction"):
        ride_quality(s["t"], s["acceleration"], plateau_fraction=1.5)


def test_profile_holds_final_state_after_t_end():
    s = scurve(5.0, 2.5, 1.5, 1.0)           # t_end = duration, last segment has jerk
    t = s.t_end + np.array([0.5, 2.0])
    np.testing.assert_array_equal(s.velocity(t), 0.0 * t + s.velocity(s.t_end))
    np.testing.assert_array_equal(s.acceleration(t), 0.0)
    np.testing.assert_array_equal(s.jerk(t), 0.0)
    np.testing.assert_allclose(s.position(t), 5.0, rtol=1e-12)


def test_residual_vibration_of_a_rigid_profile_is_nil_by_default():
    # A rigid profile does not vibrate after arrival. The default arrival must be when the
    # car stops, not the last sample above the speed threshold (0.14 s earlier on a 1 m/s³
    # ramp), which measured the ramp itself (0.04 m/s²).
    from elevator_analysis.profiles.reference import paper_profile, ride_quality

    s = paper_profile("comfort").sample(1e-3)
    rq = ride_quality(s["t"], s["acceleration"], s["velocity"])
    # 1e-3 m/s²: the zero-phase 10 Hz filter's tail of the final jerk step is ~1e-4
    assert rq.residual_vibration_pp < 1e-3


def test_limits_of_a_cubic_velocity_segment_are_exact():
    # v = t² − t³/2 on [0, 2]: v' = 0 at t = 4/3 gives v = 16/27; |a| and |j| peak at t = 2
    from elevator_analysis.profiles.reference import Profile

    lim = Profile([0.0, 2.0], [[0.0, 0.0, 1.0, -0.5]]).limits()
    assert abs(lim["max_velocity"] - 16 / 27) < 1e-12
    assert abs(lim["max_acceleration"] - 2.0) < 1e-12
    assert abs(lim["max_jerk"] - 4.0) < 1e-12


@pytest.mark.parametrize("name", ["comfort", "fast"])
def test_sampled_grid_equals_the_evaluations_bit_for_bit(name):
    import pickle

    prof = paper_profile(name)
    h, n = 1e-3, 12_001                       # past t_end: the held final state too
    t = np.arange(n) * h
    v, a, x = prof.sampled(h, n)
    assert np.array_equal(v, prof.velocity(t))
    assert np.array_equal(a, prof.acceleration(t))
    assert np.array_equal(x, prof.position(t))
    assert prof.sampled(h, n)[0] is v          # kept per grid ...
    assert not v.flags.writeable               # ... and read-only, so it cannot go stale
    again = pickle.loads(pickle.dumps(prof))   # a pickled profile leaves its grids behind
    assert "_grids" not in again.__dict__ and len(pickle.dumps(prof)) < 10 * 8 * n // 100
    assert np.array_equal(again.sampled(h, n)[2], x)
