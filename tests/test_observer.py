"""FASMO: convergence on the nominal plant, brake-release stability, sampled identities
(batch = runs one by one: the parametrised test in test_kernels.py).

References nobody tuned: the nominal rim-speed model integrated exactly (constant
disturbance, zero-order-hold torque) or with fine RK4 sub-steps (time-varying disturbance),
the paper's identity ``s_o = ė_o + β1 sig^ϕ1 + γ1 sig^φ1 + α1 e_o = D̂ − D`` and the explicit
Euler stability limit ``h F'(s) < 2``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from elevator_analysis.controllers.observer import FASMO, ObserverGains
from elevator_analysis.model.params import ElevatorParams

P = ElevatorParams()
A = P.viscous_friction / P.sheave_inertia   # H/J [1/s]
B_GAIN = P.control_gain                     # R/J [m/s² per N·m]


def run_open_loop(obs: FASMO, h: float, duration: float, disturbance, torque=100.0,
                  substeps: int = 1):
    """Nominal plant v̇ = −a v + b u + D(t) with u held; returns t, D(t_k), D̂_k."""
    n = int(round(duration / h))
    obs.reset(1, h, v0=np.zeros(1))
    v = np.zeros(1)
    u = np.full(1, torque)
    dt = h / substeps

    def f(t, v):
        return -A * v + B_GAIN * u + disturbance(t)

    ts, ds, dh = [], [], []
    t = 0.0
    for k in range(1, n + 1):
        for _ in range(substeps):                  # classic RK4
            k1 = f(t, v)
            k2 = f(t + dt / 2, v + dt / 2 * k1)
            k3 = f(t + dt / 2, v + dt / 2 * k2)
            k4 = f(t + dt, v + dt * k3)
            v = v + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += dt
        t = k * h
        ts.append(t)
        ds.append(float(disturbance(t)))
        dh.append(float(obs.step(v, u)[0]))
    return np.array(ts), np.array(ds), np.array(dh)


def test_constant_disturbance_is_recovered_to_round_off():
    # The measured disturbance inverts the exact ZOH step, so a constant D is seen exactly;
    # the observer then converges to it (any h).
    h = 1e-3
    phi, hold = math.exp(-A * h), -math.expm1(-A * h) / A
    obs = FASMO(design=P)
    obs.reset(1, h, v0=np.zeros(1))
    v, u, D = np.zeros(1), np.full(1, 250.0), 3.7
    for _ in range(500):
        v = phi * v + hold * (B_GAIN * u + D)
        d_hat = obs.step(v, u)
    # 1e-9: the difference quotient amplifies the ~1e-16 relative round-off of v (|v| ≲ 3 m/s)
    # by 1/h = 1e3; 1e-9 leaves a wide margin above that ~1e-12 floor.
    assert abs(d_hat[0] - D) < 1e-9
    assert abs(obs.d_meas[0] - D) < 1e-9


RATE = 2.0 * math.pi          # max |Ḋ| of the slowly varying disturbance [m/s³]


def slow_disturbance(t):
    """D(t) = 2 sin(π t) m/s², max |Ḋ| = 2π m/s³."""
    return 2.0 * math.sin(math.pi * t)


def _band(gains: ObserverGains, h: float) -> float:
    t, d, dh = run_open_loop(FASMO(gains, design=P), h, 3.0, slow_disturbance, substeps=4)
    after = t > 1.0                  # well after the initial transient (< 0.2 s)
    return float(np.max(np.abs(dh[after] - d[after])))


def test_slowly_varying_disturbance_band_scales_with_h():
    # Under the paper's Assumption 1 (Θ̂ ≥ |Ḋ|, here from the start) the sliding mode holds and
    # the sampled observer stays in an O(h) band. Per step D moves by hḊ; the semi-implicit step
    # keeps a residual q with q = x²/(x + hΘ̂) at x = q + hḊ, i.e. x = hḊΘ̂/(Θ̂ − Ḋ), and D̂_k
    # (an interval mean) lags D(t_k) by another hḊ/2: band ≤ h(ḊΘ̂/(Θ̂ − Ḋ) + Ḋ/2).
    theta = 10.0
    g = ObserverGains(adaptive_gain_initial=theta)
    hs = (2e-3, 1e-3, 5e-4)
    bands = [_band(g, h) for h in hs]
    for h, band in zip(hs, bands, strict=True):
        assert band < h * (RATE * theta / (theta - RATE) + RATE / 2)
    # halving h halves the band (first order; 0.4-0.6 allows for the higher-order terms)
    for coarse, fine in zip(bands, bands[1:], strict=False):
        assert 0.4 < fine / coarse < 0.6


def test_slowly_varying_disturbance_default_gains_lag_bound():
    # With Θ̂(0) = 0 the adaptive gain is still small after 3 s, and the estimate lags by the
    # error s* at which the observer's continuous terms balance the rate: F(s*) = max|Ḋ|.
    g = ObserverGains()
    lo, hi = 0.0, 1.0
    for _ in range(60):                                  # bisection for F(s*) = RATE
        mid = 0.5 * (lo + hi)
        f = (g.estimate_linear_gain * mid + g.estimate_high_gain * mid**2
             + g.estimate_low_gain * math.sqrt(mid))
        lo, hi = (mid, hi) if f < RATE else (lo, mid)
    s_star = hi
    h = 1e-3
    band = _band(g, h)
    # the growing Θ̂ only shrinks the lag; + hḊ for the sampling (interval mean, one step)
    assert band < s_star + h * RATE
    assert band > 0.5 * s_star                           # ... but it is that mechanism


def _brake_release(scheme: str, h: float = 1e-3, extra: float = 0.0):
    """Empty car at brake release: D jumps to −(R/J)·T_g ≈ +21.2 m/s² (counterweight heavier),
    plus ``extra`` [m/s²] (e.g. an external torque step at the release)."""
    d_release = -B_GAIN * P.gravity_torque + extra
    obs = FASMO(design=P, scheme=scheme)
    with np.errstate(all="ignore"):
        t, d, dh = run_open_loop(obs, h, 0.2, lambda t: d_release, torque=0.0)
    return d_release, dh


def _growth_factor(g: ObserverGains, s: float, h: float) -> float:
    """|s⁺|/|s| of one explicit Euler step, |1 − hF(s)/s| (F: magnitude of the RHS, Θ̂ = 0)."""
    f = (g.estimate_linear_gain * s + g.estimate_high_gain * s**g.estimate_high_exponent
         + g.estimate_low_gain * s**g.estimate_low_exponent)
    return abs(1.0 - h * f / s)


@pytest.mark.parametrize(("h", "extra"), [(1e-3, 0.0), (2e-3, 0.0), (1e-3, 20.0)])
def test_brake_release_semi_implicit_is_stable_and_monotone(h, extra):
    d_release, dh = _brake_release("semi-implicit", h, extra)
    assert 21.0 < d_release - extra < 21.5               # −(R/J)·T_g of the nominal elevator, empty
    # monotone approach from below, no overshoot, no chattering; -1e-11: the measured
    # disturbance carries ~1e-12 round-off (|v| ≲ 5 m/s, difference quotient 1/h)
    assert np.all(np.diff(dh) >= -1e-11)
    assert np.all(dh <= d_release + 1e-11)
    # converged within 0.1 s to 1e-9 (ZOH-exact measurement, see the constant-D test)
    n = int(round(0.1 / h))
    assert np.max(np.abs(dh[n:] - d_release)) < 1e-9


def test_brake_release_explicit_euler_overshoots_at_1ms():
    # At the first sample s = −D = −21.2 m/s² and h F'(s) > 2: explicit Euler is locally
    # unstable there. With the default gains its first step overshoots to the wrong side;
    # it survives only because it lands where |1 − hF(s)/s| < 1.
    g = ObserverGains()
    h = 1e-3
    d_release, dh = _brake_release("explicit", h)
    slope = h * (g.estimate_linear_gain + g.estimate_high_exponent * g.estimate_high_gain
                 * d_release ** (g.estimate_high_exponent - 1))
    assert slope > 2.0
    assert dh[1] > d_release + 0.1 * d_release          # > 10 % overshoot on the first step
    d_semi = _brake_release("semi-implicit", h)[1]
    assert d_semi[1] < d_release


@pytest.mark.parametrize(("h", "extra"), [(2e-3, 0.0), (1e-3, 20.0)])
def test_brake_release_explicit_euler_diverges_where_semi_implicit_does_not(h, extra):
    # Explicit Euler grows |s| when |1 − hF(s)/s| > 1: for the empty-car release at h = 2 ms,
    # or at h = 1 ms when an external torque step adds 20 m/s² at the release. The
    # semi-implicit runs of the same two situations are the parametrised test above.
    g = ObserverGains()
    d_release = -B_GAIN * P.gravity_torque + extra
    assert _growth_factor(g, d_release, h) > 1.0
    _, dh = _brake_release("explicit", h, extra)
    assert not np.all(np.isfinite(dh)) or np.max(np.abs(dh)) > 1e6


def test_explicit_and_semi_implicit_agree_for_small_steps():
    # Where h F'(s) ≪ 1 both schemes are the same first-order method.
    g = ObserverGains(estimate_high_gain=1.0, estimate_low_gain=0.5, estimate_linear_gain=5.0)
    h = 1e-4

    def dist(t):
        return 0.5 * math.sin(2.0 * t)

    _, d, semi = run_open_loop(FASMO(g, design=P), h, 1.0, dist)
    _, _, expl = run_open_loop(FASMO(g, design=P, scheme="explicit"), h, 1.0, dist)
    # both converge to within the O(h) band of the same trajectory; 2e-3 m/s² is ~1 % of the
    # initial error after the estimate's 0.2 s transient at α2 = 5 /s (differences are O(h))
    assert np.max(np.abs(semi[2000:] - expl[2000:])) < 2e-3


def test_auxiliary_error_satisfies_eq33_and_does_not_change_the_estimate():
    h = 1e-3
    g = ObserverGains()
    plain, aux = FASMO(g, design=P), FASMO(g, design=P, auxiliary=True)
    for o in (plain, aux):
        o.reset(1, h, v0=np.zeros(1))
    rng = np.random.default_rng(1)
    v = np.zeros(1)
    e_prev = aux.error.copy()
    for k in range(300):
        u = np.full(1, 500.0 * math.sin(0.01 * k))
        v = v + h * (-A * v + B_GAIN * u + 5.0 + 0.1 * rng.standard_normal(1))
        d1 = plain.step(v, u)
        d2 = aux.step(v, u)
        assert np.array_equal(d1, d2)                    # e_o never feeds D̂
        e = aux.error
        ae = abs(e_prev[0]) + 1e-300
        gain1 = (g.error_linear_gain + g.error_high_gain * ae ** (g.error_high_exponent - 1)
                 + g.error_low_gain * ae ** (g.error_low_exponent - 1))
        s_paper = (e[0] - e_prev[0]) / h + gain1 * e[0]   # Eq. (33) with ė_o sampled
        # 1e-7 relative: the difference quotient of e_o (|e| ≲ 0.1) cancels ~4 digits
        assert s_paper == pytest.approx(aux.s[0], rel=1e-7, abs=1e-9)
        e_prev = e.copy()


def test_first_step_without_v0_only_records_the_measurement():
    obs = FASMO(design=P)
    obs.reset(2, 1e-3)
    out = obs.step(np.array([1.0, 2.0]), np.zeros(2))
    assert np.array_equal(out, np.zeros(2))
    out = obs.step(np.array([1.0, 2.0]), np.zeros(2))       # now a real interval
    assert np.all(np.isfinite(out))


FIELDS_BAD = [
    ("error_high_gain", 0.0), ("error_low_gain", -1.0), ("error_linear_gain", float("nan")),
    ("error_high_exponent", 1.0), ("error_low_exponent", 1.0), ("error_low_exponent", 0.0),
    ("estimate_high_gain", -2.0), ("estimate_low_gain", 0.0), ("estimate_linear_gain", 0.0),
    ("estimate_high_exponent", 0.5), ("estimate_low_exponent", 1.5),
    ("adaptation_rate", 0.0), ("adaptive_gain_initial", -0.1),
]


@pytest.mark.parametrize(("field", "value"), FIELDS_BAD)
def test_invalid_gain_names_field_and_range(field, value):
    with pytest.raises(ValueError, match=rf"^{field} \(.+\) must be in [\[(]"):
        ObserverGains(**{field: value})


def test_invalid_gain_arrays_and_arguments():
    with pytest.raises(ValueError, match="estimate_linear_gain"):
        ObserverGains(estimate_linear_gain=np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match="1-D"):
        ObserverGains(adaptation_rate=np.ones((2, 2)))
    with pytest.raises(ValueError, match="number"):
        ObserverGains(adaptation_rate="fast")
    obs = FASMO(ObserverGains(adaptation_rate=np.ones(3)))
    with pytest.raises(ValueError, match="batch has 2"):
        obs.reset(2, 1e-3)
    with pytest.raises(ValueError, match="batch_size"):
        FASMO().reset(0, 1e-3)
    with pytest.raises(ValueError, match="h must be"):
        FASMO().reset(1, 0.0)
    with pytest.raises(ValueError, match="scheme"):
        FASMO(scheme="rk4")
    with pytest.raises(ValueError, match="ObserverGains"):
        FASMO(gains={"adaptation_rate": 1.0})


def test_adaptive_gain_grows_with_the_error_integral():
    # Θ̂(t) = Θ̂(0) + ϑ Σ h|s_k|: check the bookkeeping against the recorded errors.
    g = ObserverGains(adaptive_gain_initial=0.3)
    obs = FASMO(g, design=P)
    h = 1e-3
    obs.reset(1, h, v0=np.zeros(1))
    v, total = np.zeros(1), 0.0
    for _ in range(100):
        v = v + h * (-A * v + 2.0)
        obs.step(v, np.zeros(1))
        total += h * abs(obs.s[0])
    # 1e-12: a sum of 100 positive terms, relative round-off ~1e-14
    assert obs.adaptive_gain[0] == pytest.approx(0.3 + g.adaptation_rate * total, rel=1e-12)


def test_semi_implicit_keeps_the_fixed_time_property():
    # Fixed time: the convergence time does not grow with the initial error. For huge |s| the
    # semi-implicit step gives |s⁺| ≈ 1/(hβ2) ≈ 18 m/s² whatever s was (the ϕ2 = 2 term
    # dominates), and the adaptive Θ̂ grown on the big error only speeds the rest up; so the
    # number of samples to reach |s| < 1e-3 m/s² for a 1e4 or 1e8 jump is no more than for 1e2.
    g = ObserverGains()
    h = 1e-3
    steps = []
    for jump in (1e2, 1e4, 1e8):
        obs = FASMO(g, design=P)
        obs.reset(1, h, v0=np.zeros(1))
        v = np.zeros(1)
        phi, hold = math.exp(-A * h), -math.expm1(-A * h) / A
        for k in range(1, 2000):
            v = phi * v + hold * jump
            d_hat = obs.step(v, np.zeros(1))
            # 1e-3: far above the round-off of the measured D (~1e-16·|v|/h ≤ 1e-6 here)
            if abs(d_hat[0] - jump) < 1e-3:
                steps.append(k)
                break
    assert len(steps) == 3
    assert max(steps) <= steps[0] + 2                # +2: the first step's landing level
    assert steps[0] * h < 0.1                        # and that time is short: 0.1 s
    assert 1.0 / (h * g.estimate_high_gain) < 20.0   # the level every big jump lands at
