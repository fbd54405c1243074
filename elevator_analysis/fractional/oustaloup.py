r"""Oustaloup rational approximations of ``s^gamma`` (re-exported by ``fractional``).

Conventions (Xue's, in which ``N`` is the filter order):

* **Oustaloup**, for ``0 < |gamma| < 1``:
  ``G(s) = ω_h^γ Π_{k=1..N} (s + ω'_k) / (s + ω_k)`` with
  ``ω'_k = ω_b μ^{(2k-1-γ)/(2N)}``, ``ω_k = ω_b μ^{(2k-1+γ)/(2N)}``, ``μ = ω_h/ω_b``.
  With ``N = 2M + 1`` this is the classical filter with ``k = -M..M``.
* **Refined Oustaloup** (Xue, Zhao & Chen 2006), for ``0 < γ < 1``: the same zeros and
  poles, gain ``(d ω_h / b)^γ`` and the extra factor
  ``(d s² + b ω_h s) / (d (1-γ) s² + b ω_h s + d γ)``; order ``N + 2``. Defaults
  ``b = 10``, ``d = 9``. For ``-1 < γ < 0`` it is the reciprocal of the filter for ``-γ``
  (which has a pole at ``s = 0``: an exact integrator factor).

**Accuracy.** Both fit ``s^γ`` well only inside the band, and degrade in the last decade at
each end; so choose ``[ω_b, ω_h]`` one decade wider on each side than the frequencies that
matter, and check with :func:`oustaloup_accuracy` (``margin_decades=1``). Measured for
``γ = ±0.5``, band [1e-2, 1e3] rad/s, checked on [1e-1, 1e2]:

=====  ===================  ===================
N      Oustaloup            refined (order N+2)
=====  ===================  ===================
3      1.34 dB, 9.1°        1.80 dB, 9.0°
5      0.24 dB, 4.0°        0.70 dB, 3.8°
7      0.05 dB, 2.4°        0.50 dB, 2.2°
9      0.03 dB, 2.7°        0.47 dB, 2.5°
=====  ===================  ===================

Beyond N ≈ 7 the phase error one decade inside the edges no longer falls: it is set by the
band edges, so widen the band rather than raise N. Without the margin (checked on the
whole band) the errors are about 1–2 dB and 20–25°; the refined filter is better there
(0.9 dB, 20° at N = 9) but worse inside. For γ = −0.8 the phase error is about 4.5°.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from elevator_analysis.errors import check_range

if TYPE_CHECKING:
    import control

__all__ = [
    "oustaloup",
    "refined_oustaloup",
    "oustaloup_accuracy",
    "oustaloup_state_space",
    "OustaloupAccuracy",
]


def _check(gamma: float, wb: float, wh: float, n: int, refined: bool) -> tuple:
    gamma = check_range("gamma", gamma, "-", -1.0, 1.0, high_inclusive=False)
    if gamma == 0.0:
        raise ValueError("gamma must be in (-1, 0) or (0, 1) -, got 0")
    wb = check_range("wb", wb, "rad/s", 0.0, None)
    wh = check_range("wh", wh, "rad/s", wb, None)
    if int(n) != n:
        raise ValueError(f"N must be an integer in [1, 50] -, got {n!r}")
    n = int(check_range("N", n, "-", 1, 50, low_inclusive=True))
    return gamma, wb, wh, n


def _oustaloup_zpk(gamma: float, wb: float, wh: float, n: int):
    k = np.arange(1, n + 1)
    mu = wh / wb
    zeros = -wb * mu ** ((2 * k - 1 - gamma) / (2 * n))
    poles = -wb * mu ** ((2 * k - 1 + gamma) / (2 * n))
    return zeros, poles, wh**gamma


def _refined_zpk(gamma: float, wb: float, wh: float, n: int, b: float, d: float):
    if gamma < 0:
        z, p, k = _refined_zpk(-gamma, wb, wh, n, b, d)
        return p, z, 1.0 / k
    zeros, poles, _ = _oustaloup_zpk(gamma, wb, wh, n)
    # (d s^2 + b wh s) / (d (1-g) s^2 + b wh s + d g)
    extra_zeros = np.array([0.0, -b * wh / d])
    extra_poles = np.roots([d * (1.0 - gamma), b * wh, d * gamma])
    gain = (d * wh / b) ** gamma / (1.0 - gamma)
    return (
        np.concatenate((zeros, extra_zeros)),
        np.concatenate((poles.astype(complex), extra_poles)),
        gain,
    )


def _real_if_close(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=complex)
    return a.real.copy() if np.all(np.abs(a.imag) <= 1e-12 * np.abs(a)) else a


def oustaloup(gamma: float, wb: float, wh: float, N: int) -> control.TransferFunction:
    r"""Oustaloup's recursive approximation of ``s^gamma`` in the band ``[wb, wh]``.

    Parameters
    ----------
    gamma : float
        Order [-], in (-1, 0) or (0, 1); negative for an integral.
    wb, wh : float
        Band edges [rad/s], ``0 < wb < wh``.
    N : int
        Filter order (number of real zero/pole pairs) [-], in [1, 50].

    Returns
    -------
    control.TransferFunction
        Built from zeros, poles and gain. For high ``N`` prefer
        :func:`oustaloup_state_space` (the polynomial coefficients are ill-conditioned).

    Examples
    --------
    >>> G = oustaloup(0.5, 1e-2, 1e3, 5)
    >>> acc = oustaloup_accuracy(G, 0.5, 1e-2, 1e3)
    >>> acc.max_mag_error_db < 0.3 and acc.max_phase_error_deg < 5
    True
    """
    gamma, wb, wh, N = _check(gamma, wb, wh, N, False)
    z, p, k = _oustaloup_zpk(gamma, wb, wh, N)
    import control  # lazy: python-control is slow to import and the loop never uses it

    return control.zpk(z, p, k)


def refined_oustaloup(
    gamma: float, wb: float, wh: float, N: int, b: float = 10.0, d: float = 9.0
) -> control.TransferFunction:
    r"""Refined Oustaloup approximation of ``s^gamma`` (Xue, Zhao & Chen 2006).

    Parameters
    ----------
    gamma : float
        Order [-], in (-1, 0) or (0, 1).
    wb, wh : float
        Band edges [rad/s], ``0 < wb < wh``.
    N : int
        Order of the Oustaloup part [-], in [1, 50]; the filter has order ``N + 2``.
    b, d : float
        Weighting parameters [-], in (0, inf); Xue's defaults ``b = 10``, ``d = 9``.

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> G = refined_oustaloup(0.5, 1e-2, 1e3, 5)
    >>> G.poles().size
    7
    """
    gamma, wb, wh, N = _check(gamma, wb, wh, N, True)
    b = check_range("b", b, "-", 0.0, None)
    d = check_range("d", d, "-", 0.0, None)
    z, p, k = _refined_zpk(gamma, wb, wh, N, b, d)
    import control

    return control.zpk(_real_if_close(z), _real_if_close(p), k)


@dataclass(frozen=True)
class OustaloupAccuracy:
    """Worst errors of an approximation of ``s^gamma`` on ``[w_low, w_high]`` rad/s.

    Attributes
    ----------
    max_mag_error_db : float
        Largest magnitude error [dB].
    max_phase_error_deg : float
        Largest phase error [deg].
    w_low : float
        Lower end of the frequencies checked [rad/s].
    w_high : float
        Upper end of the frequencies checked [rad/s].

    Examples
    --------
    >>> acc = oustaloup_accuracy(oustaloup(0.5, 1e-2, 1e3, 7), 0.5, 1e-2, 1e3)
    >>> acc.w_low, acc.w_high
    (0.1, 100.0)
    """

    max_mag_error_db: float
    max_phase_error_deg: float
    w_low: float
    w_high: float


def oustaloup_accuracy(
    sys, gamma: float, wb: float, wh: float, margin_decades: float = 1.0, n_points: int = 400
) -> OustaloupAccuracy:
    r"""Max magnitude [dB] and phase [deg] errors of ``sys`` against ``(jω)^gamma``.

    The errors are taken on ``n_points`` log-spaced frequencies in
    ``[wb·10^margin, wh·10^-margin]``: the recommended use is to design the filter one decade
    wider on each side than the frequencies of interest (``margin_decades = 1``), because
    the approximation degrades in the last decade before each band edge.

    Parameters
    ----------
    sys : control.TransferFunction or control.StateSpace
        The approximation (SISO).
    gamma : float
        The order it approximates [-].
    wb, wh : float
        Design band [rad/s].
    margin_decades : float
        Decades [-] removed at each end, in [0, inf) and less than half the band.
    n_points : int
        Number of frequencies [-].

    Returns
    -------
    OustaloupAccuracy
        ``max_mag_error_db = max |20 log10|G(jω)| - 20 γ log10 ω|``,
        ``max_phase_error_deg = max |arg G(jω) - 90 γ|``, and the checked band.

    Examples
    --------
    >>> acc = oustaloup_accuracy(oustaloup(-0.7, 1e-3, 1e4, 9), -0.7, 1e-3, 1e4)
    >>> acc.w_low, acc.w_high
    (0.01, 1000.0)
    """
    check_range("wb", wb, "rad/s", 0.0, None)
    check_range("wh", wh, "rad/s", wb, None)
    half = math.log10(wh / wb) / 2.0
    check_range("margin_decades", margin_decades, "decades", 0.0, half, low_inclusive=True,
                high_inclusive=False)
    lo, hi = wb * 10.0**margin_decades, wh * 10.0**-margin_decades
    w = np.geomspace(lo, hi, int(n_points))
    resp = np.asarray(sys(1j * w), dtype=complex).reshape(-1)
    mag_err = 20.0 * np.log10(np.abs(resp)) - 20.0 * gamma * np.log10(w)
    phase_err = np.degrees(np.angle(resp * np.exp(-1j * math.pi / 2.0 * gamma)))
    return OustaloupAccuracy(
        float(np.max(np.abs(mag_err))), float(np.max(np.abs(phase_err))), float(lo), float(hi)
    )


def oustaloup_state_space(
    gamma: float,
    wb: float,
    wh: float,
    N: int,
    refined: bool = False,
    b: float = 10.0,
    d: float = 9.0,
) -> control.StateSpace:
    r"""Well-conditioned modal realisation of the (refined) Oustaloup filter.

    ``G(s) = D + Σ_i r_i / (s - p_i)`` with residues from the zero/pole form directly (no
    polynomial is formed). ``A`` is diagonal with the real poles (a complex pair, which the
    refined filter has only for small ``ω_h``, becomes a real 2×2 block), and
    ``B_i = sqrt|r_i|``, ``C_i = sign(r_i) sqrt|r_i|`` balance input and output gains.

    Parameters
    ----------
    gamma, wb, wh : float
        Order [-] and band edges [rad/s], as for :func:`oustaloup` / :func:`refined_oustaloup`.
    N : int
        Filter order (number of real zero/pole pairs) [-], as for :func:`oustaloup`.
    refined : bool
        Realise :func:`refined_oustaloup` instead of :func:`oustaloup`.
    b, d : float
        Refined-filter parameters [-].

    Returns
    -------
    control.StateSpace
        ``(A, B, C, D)`` as numpy arrays in ``.A``, ``.B``, ``.C``, ``.D``.

    Examples
    --------
    >>> ss = oustaloup_state_space(0.5, 1e-2, 1e3, 7)
    >>> bool(np.allclose(ss.A, np.diag(np.diag(ss.A))))
    True
    """
    gamma, wb, wh, N = _check(gamma, wb, wh, N, refined)
    if refined:
        b = check_range("b", b, "-", 0.0, None)
        d = check_range("d", d, "-", 0.0, None)
        z, p, k = _refined_zpk(gamma, wb, wh, N, b, d)
    else:
        z, p, k = _oustaloup_zpk(gamma, wb, wh, N)
    z = np.asarray(z, dtype=complex)
    p = np.asarray(p, dtype=complex)
    scale = np.max(np.abs(p)) + np.max(np.abs(z))
    gaps = np.abs(p[:, None] - p[None, :]) + np.eye(p.size) * scale
    if np.min(gaps) < 1e-9 * scale:
        raise ValueError("oustaloup_state_space needs distinct poles; change N, b or d")
    res = np.array(
        [k * np.prod(pi - z) / np.prod(np.delete(pi - p, i)) for i, pi in enumerate(p)]
    )
    blocks_a, blocks_b, blocks_c = [], [], []
    done = np.zeros(p.size, dtype=bool)
    for i, (pi, ri) in enumerate(zip(p, res, strict=True)):
        if done[i]:
            continue
        done[i] = True
        if abs(pi.imag) <= 1e-12 * abs(pi):
            g = math.sqrt(abs(ri.real))
            blocks_a.append(np.array([[pi.real]]))
            blocks_b.append(np.array([[g]]))
            blocks_c.append(np.array([[math.copysign(g, ri.real)]]))
        else:  # complex pair: real 2x2 block, conjugate partner skipped
            j = int(np.argmin(np.abs(p - np.conj(pi)) + done * scale))
            done[j] = True
            blocks_a.append(np.array([[pi.real, -pi.imag], [pi.imag, pi.real]]))
            blocks_b.append(np.array([[1.0], [0.0]]))
            blocks_c.append(np.array([[2.0 * ri.real, -2.0 * ri.imag]]))
    n = sum(a.shape[0] for a in blocks_a)
    a_mat = np.zeros((n, n))
    pos = 0
    for blk in blocks_a:
        m = blk.shape[0]
        a_mat[pos : pos + m, pos : pos + m] = blk
        pos += m
    b_mat = np.vstack(blocks_b)
    c_mat = np.hstack(blocks_c)
    import control

    return control.ss(a_mat, b_mat, c_mat, np.array([[float(np.real(k))]]))
