"""Tests of elevator_analysis.fractional.operators against analytic results and independent methods.

References nobody tuned: closed forms for powers and exponentials (Gamma and Mittag-Leffler
functions), the semigroup law, direct (non-FFT) convolution, measured convergence orders.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import gamma as Gamma

from elevator_analysis.fractional._offline import (
    cq_starting_weights,
    cq_weights,
    gl_weights,
    soe_kernel,
)
from elevator_analysis.fractional.operators import (
    OFFLINE_METHODS,
    FractionalOperator,
    derivative,
    integral,
    mittag_leffler,
)

H = 1e-3
RNG_SEED = 20261214


def _abs_scale(order_signed: float, x: np.ndarray, h: float) -> np.ndarray:
    """``h^-g sum_k |w_k| |x_{n-k}|``: the natural scale of a GL output sample."""
    w = np.abs(gl_weights(order_signed, x.shape[0])) * h ** (-order_signed)
    return np.convolve(w, np.abs(x))[: x.shape[0]]


# --------------------------------------------------------------------------- Mittag-Leffler
def test_mittag_leffler_special_cases():
    z = np.linspace(-5.0, 3.0, 41)
    # E_{1,1} = exp and E_{2,1}(z^2) = cosh z. The series cancels for z < 0: its error is
    # ~1e-16 * E(|z|) / |E(z)| = 1e-16 e^{10} = 2.2e-12 relative at z = -5, hence 1e-11.
    np.testing.assert_allclose(mittag_leffler(z, 1.0, 1.0), np.exp(z), rtol=1e-11)
    np.testing.assert_allclose(mittag_leffler(z**2, 2.0, 1.0), np.cosh(z), rtol=1e-13)
    # E_{1,2}(z) = (e^z - 1)/z; same reasoning (1e-12: the reference itself cancels near 0)
    zz = z[z != 0]
    np.testing.assert_allclose(mittag_leffler(zz, 1.0, 2.0), np.expm1(zz) / zz, rtol=1e-12)


def test_mittag_leffler_rejects_large_argument():
    with pytest.raises(ValueError, match=r"max \|z\| must be in"):
        mittag_leffler(40.0, 1.0, 1.0)


# --------------------------------------------------------------------------- offline: analytic
@pytest.mark.parametrize("alpha", [0.3, 0.5, 1.0, 1.7])
@pytest.mark.parametrize("k", [0, 1, 2])
def test_integral_of_powers_default_exact(alpha, k):
    # cq3's starting weights make it exact for 1, t, t^2: only round-off remains. The
    # starting weights are found from moments with cancellation ~n^2 at n = 2000, so 1e-10
    # relative (pointwise, every sample) is round-off with a margin of 100.
    n = 2001
    t = np.arange(n) * H
    y = integral(t**k, H, alpha)
    exact = Gamma(k + 1) / Gamma(k + 1 + alpha) * t ** (k + alpha)
    np.testing.assert_allclose(y[1:], exact[1:], rtol=1e-10)
    assert y[0] == 0.0


@pytest.mark.parametrize("beta", [0.2, 0.5, 0.9, 1.0])
@pytest.mark.parametrize("k", [0, 1, 2])
def test_derivative_of_powers_default_exact(beta, k):
    # same argument as for integrals; the derivative of t^0 (=t^-beta/Gamma(1-beta)) is
    # exact too. Sample 0 is singular or the plain discrete value and is skipped.
    n = 2001
    t = np.arange(n) * H
    y = derivative(t**k, H, beta)
    exact = Gamma(k + 1) / Gamma(k + 1 - beta) * t[1:] ** (k - beta)
    # atol: D^1 1 = 0 exactly, and the discrete value is round-off of size eps / h = 2e-13
    np.testing.assert_allclose(y[1:], exact, rtol=1e-10, atol=1e-10)


def test_default_meets_target_half_integral_of_t_squared():
    # Accuracy target: max relative error <= 1e-6 for I^0.5 t^2 on [0, 10] at h = 1e-3.
    t = np.arange(10_001) * H
    y = integral(t**2, H, 0.5)
    exact = Gamma(3) / Gamma(3.5) * t**2.5
    assert np.max(np.abs(y[1:] - exact[1:]) / exact[1:]) <= 1e-6


# method -> (first sample checked, tolerance relative to max |exact| on the checked part).
# Sizes: the measured error at h = 1e-3 times 5-10. gl converges only at fixed t > 0 (its
# start-up error near t = 0 is O(h^alpha)), so it is checked on t >= 0.1: measured 2e-3
# (O(h)); cq2 measured 2e-7 (O(h^2)); cq3 measured 1.5e-10 (O(h^3)), on every sample.
EXP_TOL = {"gl": (100, 1e-2), "cq2": (1, 2e-6), "cq3": (1, 2e-9)}


@pytest.mark.parametrize("method", sorted(OFFLINE_METHODS))
def test_exponential_through_mittag_leffler(method):
    # I^a e^{lt} = t^a E_{1,1+a}(l t),  D^b e^{lt} = t^-b E_{1,1-b}(l t), l = -1, t in [0, 2];
    # the reference itself is good to 1e-15 there (|z| <= 2).
    first, tol = EXP_TOL[method]
    t = np.arange(2001) * H
    f = np.exp(-t)
    y = integral(f, H, 0.6, method)
    ref = t**0.6 * mittag_leffler(-t, 1.0, 1.6)
    assert np.max(np.abs(y - ref)[first:]) < tol * np.max(np.abs(ref))
    y = derivative(f, H, 0.4, method)
    ref = t[first:] ** -0.4 * mittag_leffler(-t[first:], 1.0, 0.6)
    assert np.max(np.abs(y[first:] - ref)) < tol * np.max(np.abs(ref))


@pytest.mark.parametrize(("method", "expected"), sorted(OFFLINE_METHODS.items()))
def test_convergence_order(method, expected):
    # Error at t = 1 of I^0.5, I^1.7 and D^0.5 of e^{-t} (not a polynomial, so the starting
    # weights do not make the CQ exact). log2 of successive error ratios approaches the order;
    # +-0.15 allows the pre-asymptotic O(h^{p+1}) terms at h = 1/100..1/800 (measured: within
    # 0.1 of the order, the worst being cq3's derivative at 2.90 for h = 1/100 -> 1/200).
    for op, order, b in ((integral, 0.5, 1.5), (integral, 1.7, 2.7), (derivative, 0.5, 0.5)):
        errs = []
        for n in (100, 200, 400, 800):
            h = 1.0 / n
            t = np.arange(n + 1) * h
            y = op(np.exp(-t), h, order, method)
            exact = mittag_leffler(-1.0, 1.0, b)
            errs.append(abs(y[-1] - exact))
        rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all(np.abs(rates - expected) < 0.15), (op.__name__, rates)


def test_semigroup_and_inverse():
    # Lemma 1: I^a I^b = I^{a+b}. With cq3 the right side is third-order accurate (1e-10);
    # the left applies cq3 to I^0.3 sin t ~ t^1.3, for which the order drops to ~2 (the
    # starting weights assume integer powers): measured 1e-7 at h = 1e-3, so 1e-6 relative.
    t = np.arange(2001) * H
    f = np.sin(t)
    lhs = integral(integral(f, H, 0.3), H, 0.45)
    rhs = integral(f, H, 0.75)
    assert np.max(np.abs(lhs - rhs)) < 1e-6 * np.max(np.abs(rhs))
    # D^b I^b = identity: the plain CQ parts are exact inverses (generating functions
    # multiply to 1) and only the starting corrections differ: same size, 1e-6.
    # Near t = 0 the input I^0.6 sin t ~ t^1.6 is not a polynomial and the derivative's
    # starting weights (O(1) there) leave an O(h^1.6) = 1.6e-5 error (measured 3.7e-5 at
    # the first two samples): bound 1e-4 there, 1e-6 from t = 0.01 on.
    back = derivative(integral(f, H, 0.6), H, 0.6)
    assert np.max(np.abs(back[1:] - f[1:])) < 1e-4
    assert np.max(np.abs(back[10:] - f[10:])) < 1e-6 * np.max(np.abs(f))
    # For gl the identity is exact in exact arithmetic: round-off only (1e-12).
    back = derivative(integral(f, H, 0.6, "gl"), H, 0.6, "gl")
    assert np.max(np.abs(back - f)) < 1e-12


def test_order_limits():
    t = np.arange(1001) * H
    f = np.cos(3 * t) + t
    # I^eps f -> f as eps -> 0, linearly: I^eps f - f ~ eps (f(0)(-ln t - euler_gamma) + ...),
    # measured 6.3 eps (offline) and 6.9 eps (streaming GL) for eps = 1e-4 and 1e-6 on
    # t in [h, 1]; bound 10 eps.
    for eps in (1e-4, 1e-6):
        y = integral(f, H, eps)
        assert np.max(np.abs(y[1:] - f[1:])) < 10 * eps
        y = FractionalOperator(-eps, H).run(f)
        assert np.max(np.abs(y - f)) < 10 * eps
    # D^1 with gl is the backward difference (f_n - f_{n-1}) / h with f_{-1} = 0, exactly.
    d = derivative(f, H, 1.0, "gl")
    np.testing.assert_allclose(d[1:], np.diff(f) / H, rtol=0, atol=1e-9)
    # D^1 with cq3 is the BDF3 difference (plus starting weights): compare with the analytic
    # derivative; the BDF3 error is about h^3 |f''''| / 4 = 2e-8, so 1e-7.
    d = derivative(f, H, 1.0)
    np.testing.assert_allclose(d[1:], -3 * np.sin(3 * t[1:]) + 1, atol=1e-7)
    # D^(1-eps) -> D^1: continuity in the order. Since f(0) = 1 the difference contains
    # f(0) t^(eps-1) / Gamma(eps) ~ eps / t, i.e. eps / h = 1e-4 at the first sample
    # (measured 5e-5 of max |D^1 f| = 3): bound 1e-4 relative.
    d2 = derivative(f, H, 1.0 - 1e-7)
    assert np.max(np.abs(d2[1:] - d[1:])) < 1e-4 * np.max(np.abs(d[1:]))


@pytest.mark.parametrize("method", sorted(OFFLINE_METHODS))
def test_fft_equals_direct_convolution_at_every_sample(method):
    # A popular package applies an unpadded FFT (circular convolution): only its last sample
    # is right. Here every sample must equal the direct causal sum; FFT round-off is ~1e-16
    # times sqrt(N) of the output scale, so 1e-12 of that scale is safe.
    rng = np.random.default_rng(RNG_SEED)
    n = 3000
    x = rng.standard_normal(n)
    g = -0.7
    p = OFFLINE_METHODS[method]
    w = gl_weights(g, n) if method == "gl" else cq_weights(g, n, p)
    direct = np.array([np.dot(w[: i + 1][::-1], x[: i + 1]) for i in range(n)]) * H ** (-g)
    if method != "gl":
        direct += cq_starting_weights(g, n, p) @ x[:p] * H ** (-g)
    y = integral(x, H, 0.7, method)
    scale = np.convolve(np.abs(w), np.abs(x))[:n] * H ** (-g)
    assert np.max(np.abs(y - direct) / scale) < 1e-12


# --------------------------------------------------------------------------- streaming
@pytest.mark.parametrize("order", [-0.5, -0.9, 0.3, 0.7, 1.0, -1.4])
def test_streaming_full_equals_offline_gl(order):
    # Same weights, same sum; offline uses an FFT, so agreement is to round-off: 1e-13 of
    # the natural scale h^-g sum |w_k||x_{n-k}| (FFT error ~ 1e-16 sqrt(N)).
    rng = np.random.default_rng(RNG_SEED)
    x = rng.standard_normal(1500)
    y = FractionalOperator(order, H, "full").run(x)
    ref = integral(x, H, -order, "gl") if order < 0 else derivative(x, H, order, "gl")
    assert np.max(np.abs(y - ref) / _abs_scale(order, x, H)) < 1e-13


@pytest.mark.parametrize("order", [-0.5, -0.9, -0.1, 0.1, 0.5, 0.95, -1.5])
@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_soe_equals_full_within_tol(order, tol):
    # The SOE weights are verified to relative error <= tol for k < horizon, hence every
    # output obeys |soe - full| <= tol * h^-g sum |w_k||x_{n-k}| (plus round-off 1e-14).
    rng = np.random.default_rng(RNG_SEED)
    n = 2500
    x = rng.standard_normal(n) + 1.0
    soe = FractionalOperator(order, H, "soe", tol=tol, horizon=10_000)
    assert 0 < soe.tol_achieved <= tol
    y = soe.run(x)
    full = FractionalOperator(order, H, "full").run(x)
    err = np.abs(y - full) / _abs_scale(order, x, H)
    assert np.max(err) <= tol + 1e-14


def test_soe_weights_over_long_horizon():
    # the construction check is itself sampled (all k < 2000, 4000 log-spaced above);
    # re-check densely on [0, 2e5) that no weight in between exceeds the tolerance.
    for g in (-0.7, 0.3):
        kern = soe_kernel(g, 200_000, 1e-9)
        w = gl_weights(g, 200_000)
        approx = kern.weights(200_000)
        assert np.max(np.abs(approx - w) / np.abs(w)) <= 1e-9
        assert kern.n_exp < 80  # O(m) memory per signal, m ~ 45-55 here
        # beyond the horizon the lumped Gauss nodes keep it small (measured 7e-10 at 5x)
        approx = soe_kernel(g, 40_000, 1e-9).weights(200_000)
        assert np.max(np.abs(approx - w) / np.abs(w)) <= 1e-8


def test_short_memory_is_truncated_gl():
    # "short" is exactly the GL sum over the last memory_samples samples (round-off 1e-13).
    rng = np.random.default_rng(RNG_SEED)
    x = rng.standard_normal(800)
    op = FractionalOperator(-0.5, H, "short", memory=0.1)
    assert op.memory_samples == 100
    y = op.run(x)
    w = gl_weights(-0.5, 100) * H**0.5
    ref = np.convolve(w, x)[:800]
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-13 * np.max(np.abs(ref)))


def test_streaming_reset_and_scalar_output():
    op = FractionalOperator(-0.5, H)
    first = [op.step(1.0) for _ in range(5)]
    assert all(isinstance(v, float) for v in first)
    op.reset()
    again = [op.step(1.0) for _ in range(5)]
    assert first == again
    op.reset()
    out = op.step(np.ones(3))  # a new batch shape is allowed after reset
    assert out.shape == (3,)
    # integral of a constant: h^0.5 * sum of GL weights (exact to round-off), n = 0 -> h^0.5
    assert first[0] == pytest.approx(math.sqrt(H), rel=1e-9)


def test_streaming_integer_orders():
    # order 0 is the identity, order 1 the backward difference, order -1 the running sum
    # (rectangle rule): exact to round-off (1e-12 absolute on O(1)..O(N h) values).
    x = np.sin(np.arange(300) * 0.05)
    np.testing.assert_allclose(FractionalOperator(0.0, H).run(x), x, atol=1e-15)
    d = FractionalOperator(1.0, H).run(x)
    np.testing.assert_allclose(d, np.diff(x, prepend=0.0) / H, atol=1e-9)
    s = FractionalOperator(-1.0, H).run(x)
    np.testing.assert_allclose(s, np.cumsum(x) * H, atol=1e-12)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: integral(np.ones(5), H, 0.0), r"order must be in \(0, inf\) -, got 0"),
        (lambda: integral(np.ones(5), H, -0.5), r"order must be in \(0, inf\) -"),
        (lambda: integral(np.ones(5), H, float("nan")), r"order must be in"),
        (lambda: integral(np.ones(5), 0.0, 0.5), r"h must be in \(0, inf\) s, got 0"),
        (lambda: integral(np.ones(5), -1e-3, 0.5), r"h must be in \(0, inf\) s"),
        (lambda: integral([1.0, np.nan], H, 0.5), r"values must be finite; element 1"),
        (lambda: integral([1.0, np.inf], H, 0.5), r"values must be finite"),
        (lambda: integral(np.ones((2, 2, 2)), H, 0.5), r"values must have shape \(N,\)"),
        (lambda: integral([], H, 0.5), r"values must have shape"),
        (lambda: integral(np.ones(5), H, 0.5, method="rl"), r"method must be one of"),
        (lambda: derivative(np.ones(5), H, 1.5), r"order must be in \(0, 1\] -, got 1.5"),
        (lambda: derivative(np.ones(5), H, 0.0), r"order must be in \(0, 1\] -"),
        (lambda: FractionalOperator(1.5, H), r"order must be in \[-2, 1\] -, got 1.5"),
        (lambda: FractionalOperator(float("nan"), H), r"order must be in"),
        (lambda: FractionalOperator(0.5, 0.0), r"h must be in \(0, inf\) s, got 0"),
        (lambda: FractionalOperator(0.5, H, "fast"), r"method must be one of"),
        (lambda: FractionalOperator(0.5, H, tol=0.0), r"tol must be in \[1e-12, 0.01\] -"),
        (
            lambda: FractionalOperator(0.5, H, horizon=5),
            r"horizon must be in \[10, 1e\+07\] samples",
        ),
        (lambda: FractionalOperator(0.5, H, "short", memory=0.0), r"memory must be in \(0"),
    ],
)
def test_bad_input_raises(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("method", ["soe", "full", "short"])
def test_streaming_bad_steps(method):
    op = FractionalOperator(-0.5, H, method)
    op.step(np.zeros(4))
    with pytest.raises(ValueError, match=r"x must have the batch shape \(4,\) .* got shape \(3,\)"):
        op.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"x must have the batch shape"):
        op.step(0.0)
    with pytest.raises(ValueError, match=r"x must be finite; element 2"):
        op.step(np.array([0.0, 1.0, np.nan, 0.0]))
    # a rejected step leaves the state untouched
    ref = FractionalOperator(-0.5, H, method)
    ref.step(np.zeros(4))
    assert np.array_equal(op.step(np.ones(4)), ref.step(np.ones(4)))
    with pytest.raises(ValueError, match=r"scalar or shape \(B,\)"):
        FractionalOperator(-0.5, H, method).step(np.zeros((2, 2)))
    scalar = FractionalOperator(-0.5, H, method)
    scalar.step(1.0)
    with pytest.raises(ValueError, match=r"x must be finite, got nan"):
        scalar.step(float("nan"))
    with pytest.raises(ValueError, match=r"x must have the batch shape \(\) .* got shape \(2,\)"):
        scalar.step(np.ones(2))


# --------------------------------------------------------------------------- Oustaloup
@pytest.mark.parametrize("gamma", [0.5, -0.5, 0.3, -0.8])
def test_oustaloup_accuracy_in_band(gamma):
    # Oustaloup, band [1e-2, 1e3] rad/s, N = 7, checked one decade inside each edge.
    # Measured: <= 0.05 dB and <= 4.3 deg (the phase ripple near the edges sets the limit);
    # bounds 0.1 dB / 5 deg leave a factor ~1.2-2 for nothing but platform round-off.
    from elevator_analysis.fractional.operators import oustaloup, oustaloup_accuracy

    acc = oustaloup_accuracy(oustaloup(gamma, 1e-2, 1e3, 7), gamma, 1e-2, 1e3)
    assert (acc.w_low, acc.w_high) == pytest.approx((1e-1, 1e2))
    assert acc.max_mag_error_db < 0.1
    assert acc.max_phase_error_deg < 5.0
    # the error falls with N (N = 3 -> 7: 1.3 dB -> 0.05 dB measured)
    worse = oustaloup_accuracy(oustaloup(gamma, 1e-2, 1e3, 3), gamma, 1e-2, 1e3)
    assert worse.max_mag_error_db > 5 * acc.max_mag_error_db


def test_oustaloup_edges_are_worse_than_inside():
    # Why the 1-decade margin is recommended: over the whole design band the phase error is
    # several times larger than one decade inside it (measured 27 deg vs 3.1 deg here).
    from elevator_analysis.fractional.operators import oustaloup, oustaloup_accuracy

    g = oustaloup(0.6, 1e-2, 1e2, 6)
    inner = oustaloup_accuracy(g, 0.6, 1e-2, 1e2, margin_decades=1.0)
    edge = oustaloup_accuracy(g, 0.6, 1e-2, 1e2, margin_decades=0.0)
    assert edge.max_phase_error_deg > 3 * inner.max_phase_error_deg
    assert edge.max_mag_error_db > 3 * inner.max_mag_error_db


@pytest.mark.parametrize("gamma", [0.5, -0.5, 0.2])
def test_refined_oustaloup(gamma):
    # Order N + 2; in band (1-decade margin) measured <= 0.70 dB / 3.8 deg for N = 5, bounds
    # 1.2 dB / 5 deg; over the whole band it beats the plain filter in phase (measured 20.7
    # vs 23.3 deg at gamma = 0.5).
    from elevator_analysis.fractional.operators import (
        oustaloup,
        oustaloup_accuracy,
        refined_oustaloup,
    )

    g = refined_oustaloup(gamma, 1e-2, 1e3, 5)
    assert g.poles().size == 7
    acc = oustaloup_accuracy(g, gamma, 1e-2, 1e3)
    assert acc.max_mag_error_db < 1.2 and acc.max_phase_error_deg < 5.0
    whole = oustaloup_accuracy(g, gamma, 1e-2, 1e3, margin_decades=0.0)
    plain = oustaloup_accuracy(oustaloup(gamma, 1e-2, 1e3, 5), gamma, 1e-2, 1e3, 0.0)
    assert whole.max_phase_error_deg < plain.max_phase_error_deg


@pytest.mark.parametrize("refined", [False, True])
@pytest.mark.parametrize("gamma", [0.5, -0.7])
def test_oustaloup_state_space_matches_transfer_function(refined, gamma):
    # Modal realisation: diagonal A with the real poles; its frequency response equals the
    # zero/pole form to 1e-10 relative (residues from products, no polynomial: round-off).
    from elevator_analysis.fractional.operators import (
        oustaloup,
        oustaloup_state_space,
        refined_oustaloup,
    )

    n = 9
    ss = oustaloup_state_space(gamma, 1e-3, 1e4, n, refined=refined)
    tf = refined_oustaloup(gamma, 1e-3, 1e4, n) if refined else oustaloup(gamma, 1e-3, 1e4, n)
    assert np.allclose(ss.A, np.diag(np.diag(ss.A)), atol=0)
    assert np.all(np.diag(ss.A) <= 0)
    w = np.geomspace(1e-3, 1e4, 50)
    r_ss = np.asarray(ss(1j * w)).reshape(-1)
    zeros, poles = tf.zeros(), tf.poles()
    # evaluate the zero/pole form directly (well conditioned) as the reference
    gain = np.asarray(tf(1j * 1.0)).reshape(-1)[0] / (np.prod(1j - zeros) / np.prod(1j - poles))
    s = 1j * w[:, None]
    r_zpk = gain * np.prod(s - zeros, axis=1) / np.prod(s - poles, axis=1)
    np.testing.assert_allclose(r_ss, r_zpk, rtol=1e-8)
    # balanced: |B_i| = |C_i|
    np.testing.assert_allclose(np.abs(ss.B.ravel()), np.abs(ss.C.ravel()), rtol=1e-12)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda f: f.oustaloup(0.0, 1e-2, 1e2, 5), r"gamma must be in \(-1, 0\) or \(0, 1\)"),
        (lambda f: f.oustaloup(1.0, 1e-2, 1e2, 5), r"gamma must be in \(-1, 1\) -, got 1"),
        (lambda f: f.oustaloup(0.5, 0.0, 1e2, 5), r"wb must be in \(0, inf\) rad/s"),
        (lambda f: f.oustaloup(0.5, 1e2, 1e1, 5), r"wh must be in \(100, inf\) rad/s"),
        (lambda f: f.oustaloup(0.5, 1e-2, 1e2, 0), r"N must be in \[1, 50\] -"),
        (lambda f: f.oustaloup(0.5, 1e-2, 1e2, 2.5), r"N must be an integer"),
        (lambda f: f.refined_oustaloup(0.5, 1e-2, 1e2, 5, b=-1), r"b must be in \(0, inf\)"),
        (
            lambda f: f.oustaloup_accuracy(f.oustaloup(0.5, 1e-2, 1e2, 5), 0.5, 1e-2, 1e2, 3),
            r"margin_decades must be in \[0, 2\) decades",
        ),
    ],
)
def test_oustaloup_bad_input(call, match):
    import elevator_analysis.fractional.operators as f

    with pytest.raises(ValueError, match=match):
        call(f)
