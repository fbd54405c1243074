r"""Fractional integrals and derivatives: offline and streaming operators, Oustaloup filters.

All operators are Riemann–Liouville with lower terminal ``t = 0`` (the brake release) and
zero history, as in the paper's Eq. 17–18:

.. math::

    I^\alpha f(t) = \frac{1}{\Gamma(\alpha)} \int_0^t (t-\tau)^{\alpha-1} f(\tau)\,d\tau,
    \qquad D^\beta f = \frac{d}{dt} I^{1-\beta} f .

Signals are sampled uniformly, ``values[n] = f(n h)``, with time along axis 0; a 2-D array
``(N, B)`` is a batch of ``B`` independent signals (one code path: a single signal is a
batch of one, and gives the same numbers).

Offline operators
-----------------
:func:`integral` and :func:`derivative` return arrays of the same shape as ``values``.

``method="cq3"`` (default)
    Lubich's convolution quadrature built on BDF3, with starting weights that make it exact
    (to round-off) for 1, t and t² at every sample. Convergence order **3** at fixed
    ``t > 0`` for smooth ``f`` (measured 2.99 for ``I^0.5 e^{-t}``). For ``f`` with a
    non-integer power near 0 (e.g. ``f = I^0.3 g``) the order drops to about 2 (the
    starting weights assume integer powers). Output samples ``n < 2`` use ``f_0..f_2``
    (non-causal there: an offline method). ``I^0.5 t²`` on [0, 10] at ``h = 1e-3``: max
    pointwise relative error 2.6e-12 (target 1e-6).
``method="cq2"``
    The same with BDF2 and starting weights for 1 and t: order **2**. Not exact for t²:
    ``I^0.5 t²`` at ``h = 1e-3`` has pointwise relative error 0.25 at the first sample
    (6e-9 relative to the largest value). Exactness for t² with BDF2 was tried and
    rejected: its starting weights grow like ``n^α`` and amplify non-polynomial terms.
``method="gl"``
    Grünwald–Letnikov, ``h^{-γ} Σ_k w_k f_{n-k}`` with ``w_k = (-1)^k binom(γ, k)``.
    Convergence order **1** at fixed ``t > 0`` (near ``t = 0`` the error of an integral of a
    function with ``f(0) ≠ 0`` is ``O(h^α)``). Causal; the streaming ``"full"`` and ``"soe"``
    methods are this operator.

All convolutions run on FFTs with full zero padding (``scipy.signal.fftconvolve``), so every
sample equals the direct (linear) convolution to round-off; the first 256 output samples are
summed directly so that small early values are accurate relative to their own size.

Streaming operator
------------------
:class:`FractionalOperator` realises ``D^order`` (``order < 0``: integral of order
``-order``, as in ``s^order``) one sample at a time with the GL weights:

``"full"``
    full-memory GL sum; O(n) per step, identical to offline ``"gl"`` to round-off.
``"short"``
    short-memory principle: the GL sum truncated to the last ``memory`` seconds
    (``memory_samples`` weights, O(memory/h) per step). Its truncation error is not
    controlled: for an integral of order α of a positive signal the neglected share of the
    weight mass at time ``t`` is about ``1 - (memory/t)^α`` (measured for ``I^0.7`` with
    1 s of memory over 10 s: 72 % of the output). Provided for comparison only.
``"soe"`` (default, **use this in the controller**)
    the GL weights ``w_k`` for ``k ≥ k0`` (``k0 = 0`` for integrals, 1 for derivatives) are
    replaced by a sum of ``m`` exponentials ``Σ_j c_j r_j^{k-k0}`` (for ``tol = 1e-9``:
    m = 37–66 over orders and horizons 10^4–10^6, 46 and 49 for orders −0.7 and 0.3 at
    horizon 10^5; about 8 fewer for 1e-6; up to 79 as the order → 1).
    The exponentials
    come from a trapezoid rule in ``ln s`` applied to the exact Beta-integral representation

    .. math::

        w_k = -\frac{\sin \pi\gamma}{\pi} \int_0^\infty e^{-sk}\, e^{s\gamma}
              (1 - e^{-s})^{\gamma}\, ds \qquad (\gamma > -1,\ k > \gamma),

    nodes with ``s < 1/horizon`` being lumped into a 10-point Gauss rule of their own
    measure (the idea of Gauss–Jacobi kernel compression, Baffet & Hesthaven 2017; compare
    Jiang, Zhang, Zhang & Zhang 2017). After construction the relative error of every
    approximated weight is measured for ``k < horizon`` and the step is refined until it is
    ``≤ tol``. Hence ``|y_soe - y_full| ≤ tol · h^{-γ} Σ_k |w_k| |x_{n-k}|`` for
    ``n < horizon``: it is the same discrete operator as ``"full"`` to ``tol`` (beyond the
    horizon the error grows only slowly: measured ≤ 8e-10 up to 30 × horizon for
    ``tol = 1e-9``, orders −0.7, −0.5, 0.3, 0.9, thanks to the Gauss lumping). One step
    costs three (integral) or four (derivative) array operations on an ``(m, B)`` state
    (``y *= r; y += x; out = c·y``), plus the input check; memory O(m) per signal.
    Orders below −1 are an SOE of the fractional part followed by exact running sums.

**Controller recommendation.** Use ``FractionalOperator(-alpha0, h, "soe")`` for
``I^{α0}`` and ``FractionalOperator(1 - alpha0, h, "soe")`` for ``D^{1-α0}`` (or the
backward difference of the ``I^{α0}`` output, which is the same GL operator) with the
defaults ``tol=1e-9``, ``horizon=100_000`` (a 10 s run at 1 ms needs 10^4 samples). Why:
it is the full-memory GL operator to 1e-9 with m = 46–49 numbers of state per signal and a
constant cost per step. Measured with ``python benchmarks/bench_fractional.py`` (2 shared
cores; α0 = 0.7, orders −0.7 and 0.3; ranges over the two orders and two runs):

===========  =======  ==============  ===================  =======================
N steps      B        soe             full                 soe error vs full
===========  =======  ==============  ===================  =======================
10^4         1        0.04–0.10 s     0.06–0.16 s          ≤ 6.5e-10 (of abs. sum)
10^4         1000     0.55–1.2 s      15–34 s (extrap.)
10^5         1        0.37–0.57 s     3.5–4.7 s            ≤ 6.5e-10
10^5         1000     5.3–8.5 s       ≈ 1500–1660 s        speedup 190–310×
===========  =======  ==============  ===================  =======================

(The full-memory extrapolation underestimates: at N = 10^4, B = 1000 a real run took 32 s.)

At B = 1 the step costs about 4–7 µs, set by numpy call overhead (so the speedup over
``"full"`` is only ~10× at N = 10^5; it grows like N). ``tol=1e-6`` gives m ≈ 37 instead of
46–49 (≈ 20 % faster for large B). ``"short"`` is not recommended: with 1 s of memory its
error is 72 % of the output for ``I^0.7`` and 4–6 % of the maximum for ``D^0.3``.
The streaming operators are GL, i.e. first-order accurate approximations of the
continuous operators (relative error O(h) ≈ 1e-3 at h = 1 ms, larger just after t = 0).

Oustaloup filters
-----------------
:func:`oustaloup` and :func:`refined_oustaloup` give rational approximations of ``s^γ``
valid in a band ``[ω_b, ω_h]`` rad/s, :func:`oustaloup_accuracy` measures their magnitude
(dB) and phase (degrees) errors in the band shrunk by ``margin_decades`` at each end, and
:func:`oustaloup_state_space` gives a well-conditioned diagonal (modal) realisation for
CasADi. See :mod:`elevator_analysis.fractional.oustaloup` for the formulas.

Examples
--------
>>> import numpy as np
>>> h = 1e-3
>>> t = np.arange(10_001) * h
>>> y = integral(t**2, h, 0.5)              # I^0.5 t^2 = Gamma(3)/Gamma(3.5) t^2.5
>>> bool(abs(y[-1] - 2 / 3.3233509704478426 * 10**2.5) < 1e-9 * y[-1])
True
>>> op = FractionalOperator(-0.5, h)        # streaming I^0.5, "soe"
>>> out = [op.step(v) for v in t[:5]]
"""

from __future__ import annotations

import math

import numpy as np

import elevator_analysis._kernels as _kernels
from elevator_analysis.errors import check_finite, check_range
from elevator_analysis.fractional._offline import (
    cq_starting_weights,
    cq_weights,
    gl_weights,
    soe_kernel,
)
from elevator_analysis.fractional.oustaloup import (
    oustaloup,
    oustaloup_accuracy,
    oustaloup_state_space,
    refined_oustaloup,
)

__all__ = [
    "integral",
    "derivative",
    "FractionalOperator",
    "mittag_leffler",
    "oustaloup",
    "refined_oustaloup",
    "oustaloup_accuracy",
    "oustaloup_state_space",
    "OFFLINE_METHODS",
    "STREAMING_METHODS",
]

#: Offline methods and their convergence order for smooth ``f`` at fixed ``t > 0``.
OFFLINE_METHODS: dict[str, int] = {"cq3": 3, "cq2": 2, "gl": 1}
#: Streaming methods.
STREAMING_METHODS = ("soe", "full", "short")

_DIRECT_SAMPLES = 256


def _check_method(method: str, allowed) -> str:
    if method not in allowed:
        raise ValueError(f"method must be one of {sorted(allowed)}, got {method!r}")
    return method


def _prepare_values(values) -> tuple[np.ndarray, bool]:
    arr = np.asarray(values, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[0] == 0:
        raise ValueError(
            f"values must have shape (N,) or (N, B) with N >= 1 samples, got shape {arr.shape}"
        )
    check_finite("values", arr)
    return (arr[:, None] if arr.ndim == 1 else arr), arr.ndim == 1


def _causal_convolve(w: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``y[n] = sum_{k<=n} w[k] x[n-k]`` along axis 0 of ``x`` (shape (N, B)).

    The first ``_DIRECT_SAMPLES`` outputs are summed directly (Toeplitz product); the rest
    come from a fully zero-padded FFT convolution, so every sample is the linear convolution
    to round-off.
    """
    n = x.shape[0]
    y = np.empty_like(x)
    nd = min(n, _DIRECT_SAMPLES)
    idx = np.arange(nd)
    lag = idx[:, None] - idx[None, :]
    toep = np.where(lag >= 0, w[np.clip(lag, 0, None)], 0.0)
    y[:nd] = np.einsum("nk,kb->nb", toep, x[:nd])  # not BLAS: columns stay bit-identical
    if n > nd:
        from scipy.signal import fftconvolve  # lazy: scipy.signal is slow to import

        y[nd:] = fftconvolve(x, w[:, None], mode="full", axes=0)[nd:n]
    return y


def _offline(values, h: float, gamma: float, method: str) -> np.ndarray:
    x, was_1d = _prepare_values(values)
    n = x.shape[0]
    p = OFFLINE_METHODS[method]
    if method == "gl":
        y = _causal_convolve(gl_weights(gamma, n), x)
    else:
        y = _causal_convolve(cq_weights(gamma, n, p), x)
        y += np.einsum("nj,jb->nb", cq_starting_weights(gamma, n, p), x[: min(p, n)])
    y *= h ** (-gamma)
    return y[:, 0] if was_1d else y


def integral(values, h: float, order: float, method: str = "cq3") -> np.ndarray:
    r"""Riemann–Liouville fractional integral ``I^order`` of a uniformly sampled signal.

    Parameters
    ----------
    values : array_like, shape (N,) or (N, B)
        Samples ``f(n h)``, ``n = 0..N-1``, time along axis 0 (any unit ``[u]``).
    h : float
        Sample period [s], in (0, inf).
    order : float
        Integration order α [-], in (0, inf).
    method : {"cq3", "cq2", "gl"}
        ``"cq3"``: BDF3 convolution quadrature with starting weights, order 3 (default);
        ``"cq2"``: BDF2 likewise, order 2; ``"gl"``: Grünwald–Letnikov, order 1. See the
        module docstring.

    Returns
    -------
    ndarray, same shape as ``values``
        ``I^α f(n h)`` [u·s^α]; sample 0 is exactly 0.

    Raises
    ------
    ValueError
        If ``h`` or ``order`` is out of range, ``values`` is not finite or badly shaped, or
        ``method`` is unknown.

    Examples
    --------
    >>> import numpy as np
    >>> h = 0.01
    >>> y = integral(np.ones(101), h, 0.5)     # I^0.5 1 = t^0.5 / Gamma(1.5)
    >>> round(float(y[-1]), 9) == round(1 / 0.886226925452758, 9)
    True
    """
    h = check_range("h", h, "s", 0.0, None)
    order = check_range("order", order, "-", 0.0, None)
    _check_method(method, OFFLINE_METHODS)
    return _offline(values, h, -order, method)


def derivative(values, h: float, order: float, method: str = "cq3") -> np.ndarray:
    r"""Riemann–Liouville fractional derivative ``D^order`` of a uniformly sampled signal.

    Parameters
    ----------
    values : array_like, shape (N,) or (N, B)
        Samples ``f(n h)``, ``n = 0..N-1``, time along axis 0 (unit ``[u]``).
    h : float
        Sample period [s], in (0, inf).
    order : float
        Differentiation order β [-], in (0, 1]; ``order = 1`` is the first derivative of the
        signal extended by zero for ``t < 0`` (BDF3 / BDF2 / backward difference).
    method : {"cq3", "cq2", "gl"}
        As for :func:`integral`.

    Returns
    -------
    ndarray, same shape as ``values``
        ``D^β f(n h)`` [u·s^-β]. At ``t = 0`` the exact value is infinite unless
        ``f(0) = 0``; sample 0 holds the discrete operator's finite value ``h^-β w_0 f_0``.

    Raises
    ------
    ValueError
        As for :func:`integral`, and for ``order > 1``.

    Examples
    --------
    >>> import numpy as np
    >>> h = 0.01
    >>> t = np.arange(101) * h
    >>> y = derivative(t, h, 0.5)               # D^0.5 t = t^0.5 / Gamma(1.5)
    >>> bool(abs(y[-1] - 1 / 0.886226925452758) < 1e-9)
    True
    """
    h = check_range("h", h, "s", 0.0, None)
    order = check_range("order", order, "-", 0.0, 1.0)
    _check_method(method, OFFLINE_METHODS)
    return _offline(values, h, order, method)


def _zeros(rows: int, shape: tuple) -> np.ndarray:
    """Zero state ``(rows, B)``: always a strided view of a ``(rows, B + 1)`` array.

    numpy's einsum takes a different (pairwise) summation path for a contiguous single
    column; the strided view keeps the per-column arithmetic of a batch, so a batch of one
    gives bit-identical results to any column of a larger batch. Every batch size gets the
    same (non-contiguous) layout, so numba compiles the laws once for all of them.
    """
    b = shape[0]
    return np.zeros((rows, b + 1))[:, :b]


#: Orders ``[low, high]`` :class:`FractionalOperator` accepts (GL error constant
#: ``≈ γ(γ−1)/2 · h/t``: at most 3 h/t at the low end; measured in its docstring).
STREAMING_ORDER_RANGE = (-2.0, 1.0)


class FractionalOperator:
    r"""Streaming ``D^order`` (``order < 0``: integral of order ``-order``), one sample per step.

    Parameters
    ----------
    order : float
        Signed order γ [-], in [-2, 1] (:data:`STREAMING_ORDER_RANGE`): γ < 0 integral
        ``I^{-γ}``, γ = 0 identity, 0 < γ ≤ 1 derivative, as in ``s^γ``. The GL sum is
        first-order accurate with an error constant that grows like ``γ(γ−1)/2``: the
        relative error on the ramp ``x = t`` at ``t = 1000 h`` (same for every method),
        measured, is 1e-4 at γ = 0.3 and 0.7, 1.0e-3 at −1, 3.0e-3 at −2, 1.0e-2 at −4,
        5.6e-2 at −10 and 2.5 (the result 3.5× too large) at −50. Orders below −2 are
        refused; integrate first (``integral``, CQ3) for higher-order integrals.
    h : float
        Sample period [s], in (0, inf).
    method : {"soe", "full", "short"}
        ``"soe"`` sum-of-exponentials GL kernel (default, recommended), ``"full"``
        full-memory GL sum, ``"short"`` GL sum over the last ``memory`` seconds.
    memory : float, optional
        Memory length [s] of ``"short"``, in (0, inf); default 1 s. Rounded to
        ``memory_samples = max(1, round(memory / h))`` samples.
    tol : float, optional
        Relative weight tolerance of ``"soe"`` [-], in [1e-12, 1e-2]; default 1e-9 (the GL
        weights themselves carry ~1e-13 relative round-off at k = 10^5).
    horizon : int, optional
        Number of samples [-] over which ``"soe"`` meets ``tol``, in [10, 1e7]; default
        100 000 (100 s at 1 ms). Each decade of horizon adds about 6 exponentials. Beyond
        the horizon the weight error grows (see the module docstring).
    check_finite : bool, optional
        Check each input sample for NaN/inf (one reduction per step); default True.

    Attributes
    ----------
    n_exp : int
        Number of exponentials (``"soe"``), else 0.
    tol_achieved : float
        Measured max relative weight error of ``"soe"`` (≤ ``tol``), else 0.
    steps : int
        Samples consumed since construction or :meth:`reset`.

    Notes
    -----
    ``step(x)`` takes the newest sample ``x`` (scalar, or shape (B,) for a batch of
    independent signals) and returns ``h^{-γ} Σ_k w_k x_{n-k}`` with the GL weights ``w_k``
    (a float for scalar input, a new (B,) array otherwise). The batch shape is fixed by the
    first step after construction or :meth:`reset`.

    Examples
    --------
    >>> import numpy as np
    >>> integ = FractionalOperator(-0.7, 1e-3)            # I^0.7
    >>> deriv = FractionalOperator(0.3, 1e-3)             # D^0.3
    >>> e = np.full(4, 0.1)                               # batch of B = 4 errors
    >>> for _ in range(3):
    ...     si, sd = integ.step(e), deriv.step(e)
    >>> si.shape
    (4,)
    """

    def __init__(
        self,
        order: float,
        h: float,
        method: str = "soe",
        *,
        memory: float | None = None,
        tol: float = 1e-9,
        horizon: int = 100_000,
        check_finite: bool = True,
    ):
        self.order = check_range("order", order, "-", STREAMING_ORDER_RANGE[0],
                                 STREAMING_ORDER_RANGE[1], low_inclusive=True)
        self.h = check_range("h", h, "s", 0.0, None)
        self.method = _check_method(method, STREAMING_METHODS)
        self.tol = check_range("tol", tol, "-", 1e-12, 1e-2, low_inclusive=True)
        self.horizon = int(check_range("horizon", horizon, "samples", 10, 1e7, low_inclusive=True))
        self.check_finite = bool(check_finite)
        mem = 1.0 if memory is None else memory
        self.memory = check_range("memory", mem, "s", 0.0, None)
        self.memory_samples = max(1, round(self.memory / self.h))
        g = self.order
        self._scale = self.h ** (-g)
        self.n_exp = 0
        self.tol_achieved = 0.0
        if method == "soe":
            self._n_sums = max(0, math.floor(-g))  # orders <= -1: exact running sums
            frac = g + self._n_sums
            self._kern = soe_kernel(frac, self.horizon, self.tol)
            self.n_exp = self._kern.n_exp
            self.tol_achieved = self._kern.tol_achieved
            # derivatives (k0 >= 1): the newest k0 samples are extra state rows with the exact
            # head weights, so one einsum gives head + tail
            head = self._kern.head[::-1] * self._scale
            self._coef = np.concatenate((self._kern.coef * self._scale, head))
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget all samples; the next :meth:`step` is ``t = 0`` and may set a new batch shape."""
        self._shape: tuple | None = None
        self.steps = 0

    def _start(self, shape: tuple) -> None:
        # Internally always a batch (B,), B = 1 for scalar input, and every reduction is an
        # einsum (not BLAS), so that each column of a batch gives bit-identical numbers.
        self._shape = shape
        shape = shape or (1,)
        if self.method == "soe":
            m, k0 = self.n_exp, self._kern.k0
            # one row per signal of the batch, the exponentials then the newest k0 samples
            # (the scalar law of _kernels.soe_step runs on each row)
            self._state = np.zeros(shape + (m + k0,))
            # writable copies: the kernels' cached arrays are read-only
            self._decay = np.array(self._kern.decay, dtype=float)
            self._coefs = np.array(self._coef, dtype=float)
            self._sums = [np.zeros(shape) for _ in range(self._n_sums)]
            self._push = self._push_soe
        elif self.method == "full":
            self._cap = 1024
            self._hist = _zeros(self._cap, shape)
            self._w = gl_weights(self.order, self._cap) * self._scale
            self._push = self._push_full
        else:
            length = self.memory_samples
            self._w = gl_weights(self.order, length) * self._scale
            self._ring = _zeros(2 * length, shape)
            self._push = self._push_short

    # ------------------------------------------------------------------ kernels
    def _push_soe(self, x):
        x = np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float),
                                                 self._state.shape[:1]))
        y = np.empty(x.shape[0])
        _kernels.soe_batch(self._state, self._decay, self._coefs, self.n_exp,
                           self._state.shape[1], x, y)      # the one law of the operator
        for acc in self._sums:
            acc += y
            y = acc.copy()
        return y

    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray, int]:
        """``(decay, coef, n_exp)`` of the ``"soe"`` law (:func:`._kernels.soe_step`).

        For the controllers, which step the operator inside their compiled law: ``decay``
        (n_exp,) per-sample decay of each exponential, ``coef`` (n_exp + k0,) the weight of
        each state row (``h^{-γ}`` included). Only ``"soe"`` operators of order in [-1, 1]
        have them; order −1, the ordinary integral, is exact: one exponential that does not
        decay, of weight ``h`` (its GL weights are all 1).

        Returns
        -------
        tuple
            ``(decay, coef, n_exp)``: two ndarrays and an int.

        Examples
        --------
        >>> FractionalOperator(-1.0, 1e-3).kernel_arrays()
        (array([1.]), array([0.001]), 1)
        """
        if self.method == "soe" and self.order == -1.0:
            return np.array([1.0]), np.array([self._scale]), 1
        if self.method != "soe" or self._n_sums:
            raise ValueError("kernel_arrays needs method 'soe' and an order in [-1, 1], got "
                             f"method {self.method!r}, order {self.order:g}")
        return (np.array(self._kern.decay, dtype=float), np.array(self._coef, dtype=float),
                int(self.n_exp))

    def _push_full(self, x):
        n = self.steps
        if n == self._cap:
            cap = 2 * self._cap
            hist = _zeros(cap, self._hist.shape[1:])
            hist[cap - n :] = self._hist
            self._hist, self._cap = hist, cap
            self._w = gl_weights(self.order, cap) * self._scale
        pos = self._cap - 1 - n
        self._hist[pos] = x
        return np.einsum("n,nb->b", self._w[: n + 1], self._hist[pos:])

    def _push_short(self, x):
        length = self.memory_samples
        pos = (-1 - self.steps) % length
        self._ring[pos] = x
        self._ring[pos + length] = x
        return np.einsum("n,nb->b", self._w, self._ring[pos : pos + length])

    # ------------------------------------------------------------------ public
    def step(self, x) -> float | np.ndarray:
        """Consume the newest sample and return the operator's current output.

        Parameters
        ----------
        x : float or array_like, shape (B,)
            Newest sample ``f(n h)`` [u]; same shape at every step since the last reset.

        Returns
        -------
        float or ndarray, shape (B,)
            ``D^γ f(n h)`` [u·s^-γ] (GL discretisation; a new array at each call).

        Raises
        ------
        ValueError
            If the shape differs from the first step's, or ``x`` is not finite (when
            ``check_finite``). The state is unchanged in that case.
        """
        if isinstance(x, (float, int)) and self._shape == ():  # scalar fast path
            if self.check_finite and not math.isfinite(x):
                raise ValueError(f"x must be finite, got {x!r}")
            y = self._push(float(x))
            self.steps += 1
            return float(y[0])
        xa = np.asarray(x, dtype=float)
        if xa.shape != self._shape:
            if self._shape is not None:
                raise ValueError(
                    f"x must have the batch shape {self._shape} fixed by the first step, "
                    f"got shape {xa.shape}; call reset() to start a new batch"
                )
            if xa.ndim > 1:
                raise ValueError(f"x must be a scalar or shape (B,), got shape {xa.shape}")
            self._start(xa.shape)
        if self.check_finite and not math.isfinite(xa.sum()):
            check_finite("x", xa)
            raise ValueError("x must be finite; its sum overflows")
        y = self._push(xa)
        self.steps += 1
        return float(y[0]) if not self._shape else y

    def run(self, values) -> np.ndarray:
        """Feed a whole signal (shape (N,) or (N, B)) through :meth:`step`; return outputs.

        Parameters
        ----------
        values : array_like
            The input signal, shape (N,) or (N, B), one row per sample.

        Returns
        -------
        numpy.ndarray
            The operator's output at each sample, the shape of ``values``.
        """
        arr = np.asarray(values, dtype=float)
        return np.array([self.step(v) for v in arr])

    def __repr__(self) -> str:
        extra = f", n_exp={self.n_exp}" if self.method == "soe" else ""
        return (
            f"FractionalOperator(order={self.order:g}, h={self.h:g}, "
            f"method={self.method!r}{extra})"
        )


def mittag_leffler(z, a: float, b: float = 1.0) -> np.ndarray:
    r"""Two-parameter Mittag-Leffler function ``E_{a,b}(z) = Σ_k z^k / Γ(a k + b)``.

    Power series summed until the terms fall below 1e-40 of the largest term. Its relative
    error is about ``1e-16 · E_{a,b}(|z|) / |E_{a,b}(z)|``: round-off level for ``z ≥ 0``,
    but the series cancels for ``z < 0`` (e.g. 2e-12 at ``z = -5``, 5e-8 at ``z = -10``
    for ``a = b = 1``). Meant for moderate arguments, as in tests.

    Parameters
    ----------
    z : array_like
        Argument(s) [-], real or complex, ``|z| ≤ 30``.
    a : float
        In (0, inf).
    b : float
        Any real number (``1/Γ`` at the poles is 0).

    Returns
    -------
    ndarray
        ``E_{a,b}(z)``, same shape as ``z``.

    Examples
    --------
    >>> round(float(mittag_leffler(1.0, 1.0, 1.0)), 12)     # E_{1,1}(z) = e^z
    2.718281828459
    """
    a = check_range("a", a, "-", 0.0, None)
    b = check_range("b", b, "-", None, None)
    zz = np.asarray(z)
    zmax = float(np.max(np.abs(zz))) if zz.size else 0.0
    check_range("max |z|", zmax, "-", 0.0, 30.0, low_inclusive=True)
    # number of terms: |z|^k / Gamma(a k + b) < 1e-17 * max term
    from scipy.special import gammaln, rgamma  # lazy: ~0.2 s to import, not on the loop path

    k = np.arange(0, 4000)
    logterm = k * math.log(max(zmax, 1e-300)) - gammaln(np.maximum(a * k + b, 1e-300))
    keep = logterm > logterm.max() - 40.0 * math.log(10.0)
    n_terms = int(np.flatnonzero(keep)[-1]) + 2
    out = np.zeros(zz.shape, dtype=np.result_type(zz, float))
    power = np.ones_like(out)
    for j in range(n_terms):
        out = out + power * rgamma(a * j + b)
        power = power * zz
    return out
