"""The compiled ride-quality measures (profiles/ride.py) against scipy.signal and against a
pure-Python implementation (below, as the reference, its filters by scipy.signal).

Tolerances: the filter coefficients are the same formulas as scipy's, so they agree to a few
ulp. The steady-state initial conditions are solved in closed form where scipy calls LAPACK on
a 2 × 2 system whose condition number grows like (fs / 2π fc)² (≈ 250 at 10 Hz, 1 kHz): that
and the centred least-squares detrend (polyfit uses a scaled SVD) are the only differences,
measured at ≤ 6e-13 relative on every measure below, so 1e-11 relative leaves a 20× margin
for another platform's libm and BLAS while still failing on any real difference (a wrong
pad, initial condition or percentile index changes a measure by > 1e-6).
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
import scipy.signal as ss

from elevator_analysis.profiles import ride
from elevator_analysis.profiles.reference import paper_profile, ride_quality

RTOL = 1e-11   # see the module docstring


def _reference_ride_quality(t, a, v=None, *, lowpass_hz=10.0, jerk_lowpass_hz=5.0,
                            plateau_fraction=0.9, speed_threshold=0.01, cruise_fraction=0.995,
                            cruise_guard=0.5, arrival_time=None, filter_order=2) -> dict:
    """The implementation before the compiled one (scipy.signal filters, numpy measures)."""
    t = np.asarray(t, dtype=float).ravel()
    a = np.asarray(a, dtype=float).ravel()
    dt = np.diff(t)
    v = None if v is None else np.asarray(v, dtype=float).ravel()
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) > 1e-6 * h:
        tu = t[0] + h * np.arange(int(np.floor((t[-1] - t[0]) / h)) + 1)
        a = np.interp(tu, t, a)
        v = None if v is None else np.interp(tu, t, v)
        t = tu
    fs = 1.0 / h
    if v is None:
        v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * h)])

    def lowpass(x, cutoff):
        if cutoff is None or cutoff >= 0.5 * fs or x.size < 3 * (2 * filter_order + 1):
            return x
        return ss.sosfiltfilt(ss.butter(filter_order, cutoff, fs=fs, output="sos"), x)

    a_lp = lowpass(a, lowpass_hz)
    jerk = np.gradient(lowpass(a, jerk_lowpass_hz), h)
    amax = float(np.max(np.abs(a_lp)))
    plateau = np.abs(a_lp) >= plateau_fraction * amax

    def p95(mask):
        return float(np.percentile(np.abs(a_lp[mask]), 95)) if np.any(mask) else math.nan

    speed = np.abs(v)
    vmax = float(np.max(speed))
    moving = np.flatnonzero(speed > speed_threshold)
    i0, i1 = (int(moving[0]), int(moving[-1])) if moving.size else (0, t.size - 1)
    cruise = np.flatnonzero(speed >= cruise_fraction * vmax) if vmax > 0 else np.array([], int)
    guard = int(round(cruise_guard / h))
    vib = math.nan
    if cruise.size and cruise[-1] - cruise[0] > 2 * guard + 2:
        sl = slice(cruise[0] + guard, cruise[-1] - guard + 1)
        ts, seg = t[sl], a_lp[sl]
        trend = np.polynomial.polynomial.polyfit(ts - ts[0], seg, 1)
        vib = float(np.ptp(seg - np.polynomial.polynomial.polyval(ts - ts[0], trend)))
    if arrival_time is None:
        tail = v[i1:]
        stop = np.flatnonzero(np.abs(tail) <= 0.01 * speed_threshold)
        turn = np.flatnonzero(np.signbit(tail[:-1]) != np.signbit(tail[1:])) + 1
        found = [int(x[0]) for x in (stop, turn) if x.size]
        t_arr = float(t[i1 + min(found)]) if found else float(t[i1])
    else:
        t_arr = float(arrival_time)
    settle = 0.0 if lowpass_hz is None else 1.0 / lowpass_hz
    after = a_lp[t >= t_arr + settle]
    return dict(
        max_acceleration=amax, max_jerk=float(np.max(np.abs(jerk))), a95=p95(plateau),
        a95_acceleration=p95(plateau & (a_lp > 0)), a95_deceleration=p95(plateau & (a_lp < 0)),
        vibration_pp=vib,
        residual_vibration_pp=float(np.ptp(after)) if after.size > 1 else math.nan,
        max_velocity=vmax, flight_time=float(t[i1] - t[i0]) if moving.size else 0.0,
        motion_start=float(t[i0]) if moving.size else math.nan,
        motion_end=float(t[i1]) if moving.size else math.nan)


def _assert_same(got, want, rtol=RTOL):
    assert set(got) == set(want)
    for k, w in want.items():
        g = got[k]
        if math.isnan(w):
            assert math.isnan(g), k
        else:
            assert g == pytest.approx(w, rel=rtol, abs=1e-300), k


@pytest.fixture(scope="module")
def trip():
    s = paper_profile("comfort").sample(1e-3)
    rng = np.random.default_rng(7)
    noisy = s["acceleration"] + 0.05 * rng.standard_normal(s["t"].size)
    return s["t"], s["acceleration"], noisy, s["velocity"]


@pytest.mark.parametrize("order", [2, 4, 6, 8])
@pytest.mark.parametrize("cutoff", [0.3, 5.0, 10.0, 200.0])
def test_closed_form_butterworth_equals_scipy(order, cutoff):
    want = ss.butter(order, cutoff, fs=1000.0, output="sos")
    sos, zi, padlen = ride._butter_sos(order, cutoff, 1000.0)
    # same formulas as scipy: a few ulp of coefficients of size <= 2
    np.testing.assert_allclose(sos, want, rtol=0, atol=1e-14)
    # closed-form 2 x 2 solve against LAPACK's; condition ~ (fs / 2 pi fc)^2 <= 3e5 here
    np.testing.assert_allclose(zi, ss.sosfilt_zi(want), rtol=0, atol=3e5 * 1e-16 * 10)
    assert padlen == 3 * (2 * want.shape[0] + 1)       # sosfiltfilt's default


def test_odd_order_designed_by_scipy_on_demand():
    sos, zi, padlen = ride._butter_sos(3, 10.0, 1000.0)
    want = ss.butter(3, 10.0, fs=1000.0, output="sos")
    np.testing.assert_array_equal(sos, want)
    np.testing.assert_allclose(zi, ss.sosfilt_zi(want), rtol=0, atol=1e-12)
    # a first-order section (b2 = a2 = 0) shortens the pad as sosfiltfilt does
    assert padlen == 3 * (2 * 2 + 1 - min(np.sum(want[:, 2] == 0), np.sum(want[:, 5] == 0)))


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_filtfilt_equals_scipy(trip, order):
    t, _, noisy, _ = trip
    sos, zi, padlen = ride._butter_sos(order, 10.0, 1000.0)
    got = ride._filtfilt(sos, zi, padlen, noisy)
    want = ss.sosfiltfilt(ss.butter(order, 10.0, fs=1000.0, output="sos"), noisy)
    # round-off of 2 x 10^4 recursions of a filter with gain 1, plus the initial conditions
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.max(np.abs(noisy)))


@pytest.mark.parametrize("kwargs", [
    {}, {"arrival_time": 9.0}, {"filter_order": 1}, {"filter_order": 3},
    {"filter_order": 4}, {"lowpass_hz": None}, {"jerk_lowpass_hz": 600.0},
    {"plateau_fraction": 0.5, "cruise_guard": 0.0}, {"speed_threshold": 3.0},
])
@pytest.mark.parametrize("signal", ["clean", "noisy", "no_v"])
def test_ride_quality_equals_reference(trip, kwargs, signal):
    t, clean, noisy, v = trip
    a = clean if signal == "clean" else noisy
    vv = None if signal == "no_v" else v
    _assert_same(ride_quality(t, a, vv, **kwargs).to_dict(),
                 _reference_ride_quality(t, a, vv, **kwargs))


def test_ride_quality_non_uniform_grid_equals_reference(trip):
    t, _, noisy, v = trip
    tt = np.sort(np.random.default_rng(3).uniform(0.0, 10.0, 4000))
    a, vv = np.interp(tt, t, noisy), np.interp(tt, t, v)
    _assert_same(ride_quality(tt, a, vv).to_dict(), _reference_ride_quality(tt, a, vv))


def test_plateau_percentiles_with_zeros_and_ties(trip):
    """The merged percentile of the constant-acceleration samples (zeros, ties, one sign)."""
    t = trip[0]
    for a in (np.zeros(t.size), np.round(np.sin(t), 1), np.abs(np.sin(3 * t))):
        _assert_same(ride_quality(t, a, lowpass_hz=None, jerk_lowpass_hz=None).to_dict(),
                     _reference_ride_quality(t, a, lowpass_hz=None, jerk_lowpass_hz=None))


def test_ride_quality_rejects_bad_filter_order(trip):
    t, a, _, v = trip
    with pytest.raises(ValueError, match="filter_order"):
        ride_quality(t, a, v, filter_order=0)


def test_ride_rows_equals_single_calls(trip):
    t, clean, noisy, v = trip
    A = np.vstack([noisy, clean, 1.5 * noisy])
    V = np.vstack([v, v, 1.5 * v])
    arrival = np.array([np.nan, 9.0, np.nan])
    rows = ride.ride_rows(t, A, V, np.array([False, False, True]), arrival)
    for r in range(2):
        one = ride_quality(t, A[r], V[r], arrival_time=None if r == 0 else 9.0).to_dict()
        # one compiled code for both: bit for bit
        np.testing.assert_array_equal(rows[r], np.array(list(one.values())))
    assert np.all(np.isnan(rows[2]))                 # skipped
    with pytest.raises(ValueError, match="finite"):
        ride.ride_rows(t, np.vstack([np.full(t.size, np.nan)]), V[:1], np.array([False]),
                       arrival[:1])


def test_batch_ride_metrics_equal_reference():
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import simulate_batch

    cases = list(paper_cases().values())
    res = simulate_batch(cases, controller("fosmc-obs"))
    a, v = res.signals["a_car"], res.signals["v_car"]
    for r, case in enumerate(cases):
        want = _reference_ride_quality(res.t, a[:, r], v[:, r],
                                       arrival_time=case.profile.duration)
        for src, dst in (("max_acceleration", "ride_max_accel"), ("max_jerk", "ride_max_jerk"),
                         ("a95", "ride_a95"), ("vibration_pp", "ride_peak_to_peak"),
                         ("residual_vibration_pp", "ride_residual_pp")):
            got = float(res.metrics[dst][r])
            if math.isnan(want[src]):
                assert math.isnan(got), dst
            else:
                assert got == pytest.approx(want[src], rel=RTOL), dst


def test_simulate_does_not_import_scipy_signal():
    """The default simulate path (ride quality included) never imports scipy.signal, whose
    import costs about half a second per process."""
    code = ("import sys\n"
            "from elevator_analysis.simulation.cases import paper_cases\n"
            "from elevator_analysis.controllers.factory import controller\n"
            "from elevator_analysis.simulation.simulator import simulate\n"
            "r = simulate(paper_cases(duration=2.0)[1], controller('fosmc-obs'))\n"
            "assert r.metrics['ride_a95'] > 0\n"
            "print(sorted(m for m in sys.modules if m.startswith('scipy.signal')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=600, check=True).stdout.strip()
    assert out == "[]"
