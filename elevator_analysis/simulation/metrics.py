"""Error and effort metrics of a simulated run (docs: theory/model, Metrics of a run;
paper Eq. 70–71).

All functions reduce along ``axis`` (default 0, time), so a ``(N, B)`` batch of signals gives
``(B,)`` metrics in one call.

Examples
--------
>>> import numpy as np
>>> e = np.array([0.1, -0.1, 0.2, 0.0])
>>> float(mae(e)), round(float(rmse(e)), 4)
(0.1, 0.1225)
>>> reduction_percent(0.5, 2.0)
75.0
"""

from __future__ import annotations

import numpy as np

__all__ = ["mae", "rmse", "total_variation", "peak_abs", "saturated_fraction",
           "reduction_percent"]


def mae(error, axis: int = 0):
    """Mean absolute error ``(1/N) Σ |e_k|`` over all samples (paper Eq. 70), unit of ``e``.

    Parameters
    ----------
    error : array_like
        Errors, one sample per entry along ``axis``.
    axis : int
        Axis of the samples.

    Returns
    -------
    float or numpy.ndarray
        The MAE, in the unit of ``error`` (an array when ``error`` has more axes).

    Examples
    --------
    >>> float(mae([1.0, -3.0]))
    2.0
    """
    return np.mean(np.abs(np.asarray(error, dtype=float)), axis=axis)


def rmse(error, axis: int = 0):
    """Root-mean-square error ``sqrt((1/N) Σ e_k²)`` over all samples (paper Eq. 71).

    Parameters
    ----------
    error : array_like
        Errors, one sample per entry along ``axis``.
    axis : int
        Axis of the samples.

    Returns
    -------
    float or numpy.ndarray
        The RMSE, in the unit of ``error`` (an array when ``error`` has more axes).

    Examples
    --------
    >>> float(rmse([3.0, -3.0]))
    3.0
    """
    e = np.asarray(error, dtype=float)
    return np.sqrt(np.mean(e * e, axis=axis))


def total_variation(signal, axis: int = 0):
    """Total variation ``Σ |u_{k+1} − u_k|`` (a chattering measure), unit of ``signal``.

    Parameters
    ----------
    signal : array_like
        The signal, one sample per entry along ``axis``.
    axis : int
        Axis of the samples.

    Returns
    -------
    float or numpy.ndarray
        The total variation, in the unit of ``signal``.

    Examples
    --------
    >>> float(total_variation([0.0, 2.0, 1.0]))
    3.0
    """
    return np.sum(np.abs(np.diff(np.asarray(signal, dtype=float), axis=axis)), axis=axis)


def peak_abs(signal, axis: int = 0):
    """Largest magnitude ``max |u_k|``, unit of ``signal``.

    Examples
    --------
    >>> float(peak_abs([1.0, -4.0, 2.0]))
    4.0
    """
    return np.max(np.abs(np.asarray(signal, dtype=float)), axis=axis)


def saturated_fraction(torque, limit, axis: int = 0, rtol: float = 1e-9):
    """Share of samples [-] at which ``|u_k|`` is at the limit (``≥ limit (1 − rtol)``).

    Examples
    --------
    >>> float(saturated_fraction([8000.0, 10.0, -8000.0, 0.0], 8000.0))
    0.5
    """
    u = np.abs(np.asarray(torque, dtype=float))
    return np.mean(u >= np.asarray(limit) * (1.0 - rtol), axis=axis)


def reduction_percent(ours, theirs):
    """Reduction of ``ours`` relative to ``theirs`` in percent: ``100 (theirs − ours)/theirs``.

    Positive when ``ours`` is smaller (better); the paper's tables use this form.

    Parameters
    ----------
    ours : float or array_like
        Our value (e.g. an RMSE).
    theirs : float or array_like
        The value compared against, nonzero.

    Returns
    -------
    float or numpy.ndarray
        The reduction [%].

    Examples
    --------
    >>> round(reduction_percent(0.6729, 1.0), 2)
    32.71
    """
    ours = np.asarray(ours, dtype=float)
    theirs = np.asarray(theirs, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = 100.0 * (theirs - ours) / theirs
    return float(out) if out.ndim == 0 else out
