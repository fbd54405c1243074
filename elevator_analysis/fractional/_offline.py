"""Convolution weights and sum-of-exponentials kernels behind
:mod:`elevator_analysis.fractional.operators`.

Private module: the public API and its documentation live in ``fractional.py``. All weights
here are for the operator ``D^gamma`` with ``gamma`` the signed order (negative = integral)
and time step 1; the caller scales by ``h**(-gamma)``.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

__all__ = [
    "gl_weights",
    "cq_weights",
    "cq_starting_weights",
    "SoeKernel",
    "soe_kernel",
]

def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _gl_weights(gamma: float, n: int) -> np.ndarray:
    k = np.arange(1, n, dtype=float)
    w = np.empty(n)
    w[0] = 1.0
    if n > 1:
        np.cumprod(1.0 - (gamma + 1.0) / k, out=w[1:])
    return w


@lru_cache(maxsize=16)
def gl_weights(gamma: float, n: int) -> np.ndarray:
    """Grünwald–Letnikov weights ``w_k = (-1)^k binom(gamma, k)``, ``k = 0..n-1``.

    They are the coefficients of ``(1 - z)**gamma``; computed by the product
    ``w_k = w_{k-1} (1 - (gamma + 1)/k)`` (relative round-off grows like ``sqrt(k)`` ulp:
    about 1e-13 at k = 10^6). Cached, read-only.
    """
    return _readonly(_gl_weights(gamma, n))


@lru_cache(maxsize=16)
def cq_weights(gamma: float, n: int, p: int) -> np.ndarray:
    """Lubich's BDF``p`` convolution-quadrature weights, coefficients of ``delta(z)**gamma``.

    ``delta(z) = sum_{i=1..p} (1 - z)**i / i = (1 - z) q(z)`` with ``q(0) = sum 1/i`` and
    roots ``z_r`` of ``q`` outside the unit disc (``z = 3`` for ``p = 2``; ``|z| = 2.35``
    for ``p = 3``). Hence ``delta**gamma = q(0)**gamma (1-z)**gamma prod_r (1 - z/z_r)**gamma``:
    the GL weights filtered by one short FIR per root (the coefficients of
    ``(1 - z/z_r)**gamma`` decay like ``|z_r|**-k``; they are cut below 1e-40 relative).
    """
    poly = np.zeros(p)  # q(z) = sum_{i=1..p} (1 - z)**(i - 1) / i, ascending powers of z
    for i in range(1, p + 1):
        poly[:i] += np.array([math.comb(i - 1, j) * (-1) ** j for j in range(i)]) / i
    roots = np.roots(poly[::-1]) if p > 1 else np.array([])
    w = gl_weights(gamma, n).astype(complex)
    for r in roots:
        m = min(n, int(math.ceil(40.0 / math.log10(abs(r)))) + 1)
        fir = gl_weights(gamma, m) * (1.0 / r) ** np.arange(m)
        w = np.convolve(w, fir)[:n]
    w = w.real * poly[0] ** gamma
    return _readonly(np.ascontiguousarray(w))


@lru_cache(maxsize=16)
def cq_starting_weights(gamma: float, n: int, p: int) -> np.ndarray:
    """Starting weights ``W[n, j]`` (``j < p``) that make the BDF``p`` CQ exact for ``t**q``.

    For every output index ``n`` the corrected quadrature
    ``sum_k omega_{n-k} f_k + sum_j W[n, j] f_j`` reproduces ``D^gamma t**q`` at ``t = n``
    (``h = 1``) for ``q = 0..p-1`` (Lubich 1986: the exponents below the order ``p``; those
    weights decay in ``n``, so they do not amplify other terms of ``f`` near 0). The plain
    convolution of ``omega`` with ``k**q`` is computed from running moments
    ``M_i(n) = sum_{m<=n} omega_m m**i``, so each sample is accurate relative to its own size
    (an FFT would not be at small ``n``). Row 0 makes integrals start at exactly 0; for
    derivatives (``gamma > 0``) ``t = 0`` is singular and row 0 is zero (the plain value).
    """
    s = min(p, n)
    om = cq_weights(gamma, n, p)
    m = np.arange(n, dtype=float)
    moments = [np.cumsum(om * m**i) for i in range(s)]
    rhs = np.empty((s, n))
    with np.errstate(divide="ignore", invalid="ignore"):
        _fill_rhs(rhs, gamma, m, moments)
    vander = np.array([[float(j) ** q for j in range(s)] for q in range(s)])
    vander[0, 0] = 1.0
    w = np.linalg.solve(vander, rhs).T.copy()
    w[0] = 0.0
    if gamma < 0:
        w[0, 0] = -om[0]
    return _readonly(w)


def _fill_rhs(rhs: np.ndarray, gamma: float, m: np.ndarray, moments: list) -> None:
    from scipy.special import rgamma  # lazy: ~0.2 s to import, not on the loop path

    for q in range(rhs.shape[0]):
        exact = math.gamma(q + 1) * rgamma(q + 1 - gamma) * m ** (q - gamma)
        conv = sum(math.comb(q, i) * (-1) ** i * m ** (q - i) * moments[i] for i in range(q + 1))
        rhs[q] = exact - conv
    rhs[:, 0] = 0.0


class SoeKernel:
    """Sum-of-exponentials representation of GL weights, ``w_k ~ sum_j c_j r_j**(k - k0)``.

    Attributes
    ----------
    gamma : float
        Fractional part of the order, in (-1, 1].
    k0 : int
        Weights ``w_0 .. w_{k0-1}`` are kept exactly (``head``); ``k >= k0`` use the sum.
    head : ndarray
        The exact leading weights.
    decay, coef : ndarray
        ``r_j`` and ``c_j`` (empty if the order is an integer: then ``head`` is exact).
    tol_achieved : float
        Largest relative weight error ``|w~_k - w_k| / |w_k|`` found for ``k0 <= k < horizon``
        (all ``k < 2000`` plus 4000 log-spaced ``k`` above).
    """

    def __init__(self, gamma, k0, head, decay, coef, tol_achieved, horizon):
        self.gamma = gamma
        self.k0 = k0
        self.head = _readonly(np.asarray(head, dtype=float))
        self.decay = _readonly(np.asarray(decay, dtype=float))
        self.coef = _readonly(np.asarray(coef, dtype=float))
        self.tol_achieved = float(tol_achieved)
        self.horizon = int(horizon)

    @property
    def n_exp(self) -> int:
        """Number of exponentials ``m``."""
        return int(self.decay.size)

    def weights(self, n: int) -> np.ndarray:
        """The approximate weights ``w~_k`` for ``k = 0..n-1`` (for tests and diagnostics)."""
        k = np.arange(n)
        out = np.zeros(n)
        nh = min(n, self.k0)
        out[:nh] = self.head[:nh]
        if self.n_exp and n > self.k0:
            kk = (k[self.k0 :] - self.k0).astype(float)
            out[self.k0 :] = np.exp(np.outer(kk, np.log(self.decay))) @ self.coef
        return out


def _gauss_lump(nodes: np.ndarray, weights: np.ndarray, n_gauss: int):
    """Gauss rule of the positive discrete measure ``sum_j weights_j delta(nodes_j)``.

    Lanczos with full re-orthogonalisation on ``diag(nodes)`` (Stieltjes procedure); the
    ``n_gauss``-point rule integrates polynomials of degree ``2 n_gauss - 1`` exactly
    against the measure.
    """
    total = weights.sum()
    n_gauss = min(n_gauss, nodes.size)
    q = np.sqrt(weights / total)
    basis = [q]
    alpha, beta = [], []
    for i in range(n_gauss):
        v = nodes * basis[-1]
        for b in basis:
            v -= (b @ v) * b
        for b in basis:  # second pass for orthogonality to round-off
            v -= (b @ v) * b
        alpha.append(float(basis[-1] @ (nodes * basis[-1])))
        nv = float(np.linalg.norm(v))
        if i == n_gauss - 1 or nv < 1e-300:
            break
        beta.append(nv)
        basis.append(v / nv)
    k = len(alpha)
    jac = np.diag(alpha) + np.diag(beta[: k - 1], 1) + np.diag(beta[: k - 1], -1)
    theta, vec = np.linalg.eigh(jac)
    return np.clip(theta, 0.0, None), total * vec[0] ** 2


def _soe_nodes(gamma: float, k0: int, horizon: int, tol: float, dx: float, pad: float):
    """Trapezoid rule in ``x = ln s`` for the Beta-integral representation of ``w_k``.

    ``w_k = -(sin(pi gamma)/pi) * int_0^inf exp(-s k) exp(s gamma) (1 - exp(-s))**gamma ds``
    (valid for ``gamma > -1`` and ``k > gamma``). Nodes with ``s < 1/horizon`` (for which
    ``exp(-s k)`` is a low-degree polynomial over the horizon) are lumped into a 10-point
    Gauss rule of their own discrete measure (this also keeps the error small well beyond
    the horizon). The rule stops at the top where ``exp(-s (k0 - gamma)) < tol e^-pad``.
    """
    const = -math.sin(math.pi * gamma) / math.pi
    x_max = math.log((math.log(1.0 / tol) + pad) / (k0 - gamma))
    s_lump = 1.0 / horizon
    # below x_low the neglected mass is < tol * 1e-14 of the lumped mass
    x_low = math.log(s_lump) - (math.log(1.0 / tol) + 14.0 * math.log(10.0)) / (1.0 + gamma)
    x = np.arange(x_max, x_low, -dx)
    s = np.exp(x)
    small = s < 1e-8
    # log(1 - e^-s) = log s + log((1 - e^-s)/s), the last term -> -s/2 as s -> 0
    safe_s = np.where(small, 1.0, s)
    log_ratio = np.where(small, -0.5 * s, np.log(-np.expm1(-safe_s) / safe_s))
    logc = -s * (k0 - gamma) + gamma * (x + log_ratio) + x
    c = abs(const) * dx * np.exp(logc)
    big = s >= s_lump
    s_l, c_l = _gauss_lump(s[~big] / s_lump, c[~big], 10)
    s_all = np.concatenate((s[big], s_l * s_lump))
    c_all = np.concatenate((c[big], c_l)) * math.copysign(1.0, const)
    keep = c_all != 0.0
    return s_all[keep], c_all[keep]


def _check_ks(k0: int, horizon: int) -> np.ndarray:
    dense = np.arange(k0, min(horizon, 2000))
    if horizon <= 2000:
        return dense
    sparse = np.unique(np.geomspace(2000, horizon - 1, 4000).astype(np.int64))
    return np.concatenate((dense, sparse))


@lru_cache(maxsize=32)
def soe_kernel(gamma: float, horizon: int, tol: float) -> SoeKernel:
    """Build and verify the sum-of-exponentials GL kernel for ``gamma`` in (-1, 1].

    Candidate rules (trapezoid step ``dx`` from 1.2 to 0.4 times ``2 pi 1.45 / (ln(1/tol) + 3)``,
    two top cut-offs) are built, sorted by size and verified in that order; the first whose
    measured relative weight error over ``k0 <= k < horizon`` is ``<= tol`` is returned.
    """
    if gamma == round(gamma) or abs(math.sin(math.pi * gamma)) < 1e-14:
        g = float(round(gamma))
        head = gl_weights(g, 3)[: 2 if g == 1 else 1]
        return SoeKernel(g, head.size, head, [], [], 0.0, horizon)
    k0 = 0 if gamma < 0 else 1
    head = gl_weights(gamma, max(k0, 1))[:k0]
    ks = _check_ks(k0, horizon)
    lag = (ks - k0).astype(float)
    exact = _gl_weights(gamma, horizon)[ks]  # not cached: horizon may be 10^7
    dx0 = 2.0 * math.pi * 1.45 / (math.log(1.0 / tol) + 3.0)
    cands = []
    for mult in (1.2, 1.1, 1.0, 0.9, 0.8, 0.65, 0.5, 0.4):
        for pad in (0.0, 8.0):
            s, c = _soe_nodes(gamma, k0, horizon, tol, dx0 * mult, pad)
            cands.append((s.size, -mult, s, c))
    cands.sort(key=lambda cand: cand[:2])
    best = np.inf
    for _, _, s, c in cands:
        approx = np.exp(-np.outer(lag, s)) @ c
        err = float(np.max(np.abs(approx - exact) / np.abs(exact)))
        if err <= tol:
            return SoeKernel(gamma, k0, head, np.exp(-s), c, err, horizon)
        best = min(best, err)
    raise ValueError(f"tol={tol:g} cannot be reached with a sum of exponentials (best {best:.2g})")
