"""Ride-quality measures in the manner of ISO 18738-1 (re-exported by :mod:`.profiles`).

:func:`ride_quality` works on any sampled acceleration signal: a profile sampled finely or a
simulated car (noisy, h = 1 ms). See its docstring for each definition and unit.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields

import numpy as np

from elevator_analysis._kernels.common import in_threads
from elevator_analysis._kernels.common import jit as _jit
from elevator_analysis._tabular import Tabular
from elevator_analysis.errors import check_range

__all__ = ["RideQuality", "ride_quality", "ride_rows"]


def _measure(unit: str):
    return field(metadata={"unit": unit})


@dataclass(frozen=True)
class RideQuality(Tabular, Mapping):
    """Ride-quality measures of one trip (see :func:`ride_quality`); also a read-only mapping.

    Its keys are the measures below (:meth:`units` gives each one's unit). ``to_pandas()`` /
    ``to_csv()`` give one row of them (``attrs`` hold the settings of the measurement), so
    several trips concatenate into one table. :meth:`plot` draws the trip's acceleration with
    the measures, for a result of :func:`ride_quality` (which keeps the trip it measured).

    Attributes
    ----------
    max_acceleration : float
        max |a| of the low-passed acceleration [m/s²].
    max_jerk : float
        max |da/dt| of the (jerk-)low-passed acceleration [m/s³].
    a95 : float
        95th percentile of |a| over the constant-acceleration regions [m/s²].
    a95_acceleration, a95_deceleration : float
        The same over the regions with a > 0 resp. a < 0 [m/s²] (NaN when absent).
    vibration_pp : float
        Peak-to-peak of the high-passed acceleration over the constant-speed region [m/s²].
    residual_vibration_pp : float
        Peak-to-peak of the acceleration after arrival [m/s²] (NaN with no samples after it).
    max_velocity : float
        max |v| [m/s].
    flight_time : float
        ``motion_end − motion_start`` [s]: the time the speed is above ``speed_threshold``.
    motion_start, motion_end : float
        First and last time |v| exceeds the speed threshold [s].

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import paper_profile
    >>> s = paper_profile("comfort").sample(1e-3)
    >>> rq = ride_quality(s["t"], s["acceleration"], s["velocity"])
    >>> rq["max_velocity"] == rq.max_velocity, len(rq.to_dict()) == len(rq)
    (True, True)
    >>> repr(rq)[:59]
    'RideQuality(max |a| 1.2 m/s², max |jerk| 1.03 m/s³, a95 1.2'
    >>> rq.units()["max_jerk"], list(rq.to_pandas().columns) == list(rq)
    ('m/s³', True)
    """

    max_acceleration: float = _measure("m/s²")
    max_jerk: float = _measure("m/s³")
    a95: float = _measure("m/s²")
    a95_acceleration: float = _measure("m/s²")
    a95_deceleration: float = _measure("m/s²")
    vibration_pp: float = _measure("m/s²")
    residual_vibration_pp: float = _measure("m/s²")
    max_velocity: float = _measure("m/s")
    flight_time: float = _measure("s")
    motion_start: float = _measure("s")
    motion_end: float = _measure("s")
    _trip: dict | None = field(default=None, init=False, repr=False, compare=False)

    def __getitem__(self, key: str) -> float:
        if key not in self._keys():
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self):
        return iter(self._keys())

    def __len__(self) -> int:
        return len(self._keys())

    @classmethod
    def _keys(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls) if f.init)

    @classmethod
    def units(cls) -> dict[str, str]:
        """The unit of every measure.

        Returns
        -------
        dict of str to str
            ``{measure: unit}``, in the order of the keys.
        """
        return {f.name: f.metadata["unit"] for f in fields(cls) if f.init}

    def __repr__(self) -> str:
        return (f"RideQuality(max |a| {self.max_acceleration:.3g} m/s², max |jerk| "
                f"{self.max_jerk:.3g} m/s³, a95 {self.a95:.3g} m/s², vibration "
                f"{self.vibration_pp:.3g} m/s² pp, residual {self.residual_vibration_pp:.3g} "
                f"m/s² pp, max v {self.max_velocity:.3g} m/s, flight {self.flight_time:.3g} s)")

    def _table(self) -> tuple[dict, dict]:
        settings = dict((self._trip or {}).get("settings", {}))
        return {k: ([float(getattr(self, k))], u) for k, u in self.units().items()}, settings

    @property
    def signals(self) -> dict[str, tuple[np.ndarray, str]] | None:
        """The trip measured: ``{name: (array, unit)}`` of ``t``, ``acceleration``, the
        low-passed ``acceleration_lowpassed`` and ``velocity``; None for measures built by
        hand."""
        if self._trip is None:
            return None
        trip = self._trip
        t, a = trip["t"], trip["a"]
        st = trip["settings"]
        sos, zi, pad = _filter_args(t.size, 1.0 / trip["h"], st["lowpass_hz"],
                                    st["filter_order"])
        return {"t": (t, "s"), "acceleration": (a, "m/s²"),
                "acceleration_lowpassed": (_filtfilt(sos, zi, pad, a), "m/s²"),
                "velocity": (trip["v"], "m/s")}

    def plot(self, ax=None):
        """The trip's acceleration, raw and low-passed, with the measures marked.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.plot_ride_quality` of these measures.

        Raises
        ------
        ValueError
            The measures were not made by :func:`ride_quality` (no trip to draw).
        """
        from elevator_analysis.plots.profiles import plot_ride_quality

        return plot_ride_quality(self, ax=ax)

    def to_dict(self) -> dict[str, float]:
        """Plain ``{name: value}`` dictionary.

        Returns
        -------
        dict of str to float
            Every measure, keyed as the attributes.
        """
        return {k: float(getattr(self, k)) for k in self._keys()}


_NONE = np.empty((0, 6))       # the coefficients of a disabled filter (typed placeholders,
_NONE_ZI = np.empty((0, 2))    # read-only like the designed ones: one compiled signature)
for _arr in (_NONE, _NONE_ZI):
    _arr.setflags(write=False)


def _butter_sos_closed_form(order: int, cutoff: float, fs: float) -> np.ndarray:
    """Second-order sections of a digital Butterworth low-pass of even ``order``.

    The design of ``scipy.signal.butter(order, cutoff, fs=fs, output="sos")`` written out:
    analog prototype poles ``-exp(iπm/2n)``, ``m = -n+1, -n+3, …, n-1``, scaled to the
    pre-warped cut-off ``4 tan(π Wn / 2)`` (``Wn = 2 cutoff / fs``), mapped by the bilinear
    transform at a sampling rate of 2, all zeros at z = -1; each conjugate pair is one section,
    ordered as ``zpk2sos(pairing="nearest")`` orders them (poles farthest from the unit circle
    first) with the whole gain in the first section. Agrees with scipy to round-off (tested).
    """
    n = int(order)
    wn = 2.0 * cutoff / fs
    warped = 2.0 * 2.0 * math.tan(math.pi * wn / 2.0)
    m = np.arange(-n + 1, n, 2)
    p = warped * -np.exp(1j * math.pi * m / (2 * n))     # analog poles, gain warped**n
    k = warped ** n
    fs2 = 4.0
    pz = (fs2 + p) / (fs2 - p)
    kz = k * np.real(1.0 / np.prod(fs2 - p))
    upper = pz[pz.imag > 0]                              # one pole of each conjugate pair
    upper = upper[np.argsort(-np.abs(np.abs(upper) - 1.0), kind="stable")]
    sos = np.zeros((n // 2, 6))
    for s, q in enumerate(upper):
        g = kz if s == 0 else 1.0
        sos[s] = (g, 2.0 * g, g, 1.0, -2.0 * q.real, q.real * q.real + q.imag * q.imag)
    return sos


@functools.lru_cache(maxsize=64)
def _butter_sos(order: int, cutoff: float, fs: float) -> tuple[np.ndarray, np.ndarray, int]:
    """A low-pass's second-order sections, the steady-state initial conditions of each section
    per unit input (``scipy.signal.sosfilt_zi``) and ``sosfiltfilt``'s default pad length;
    designed once per setting.

    Even orders (the default 2 among them) are designed in closed form without importing
    ``scipy.signal`` (about 0.5 s per process); odd orders import it here, on first use.
    """
    if order % 2 == 0:
        sos = _butter_sos_closed_form(order, cutoff, fs)
    else:
        from scipy.signal import butter  # lazy: only for a non-default, odd order

        sos = np.asarray(butter(order, cutoff, btype="low", fs=fs, output="sos"), float)
    zi = np.empty((sos.shape[0], 2))
    scale = 1.0
    for s in range(sos.shape[0]):                        # lfilter_zi of each section
        b0, b1, b2, _, a1, a2 = sos[s]
        c0, c1 = b1 - a1 * b0, b2 - a2 * b0
        z0 = (c0 + c1) / (1.0 + a1 + a2)
        zi[s] = (scale * z0, scale * (c1 - a2 * z0))
        scale *= (b0 + b1 + b2) / (1.0 + a1 + a2)
    padlen = 3 * (2 * sos.shape[0] + 1 - min(int(np.sum(sos[:, 2] == 0)),
                                             int(np.sum(sos[:, 5] == 0))))
    for arr in (sos, zi):
        arr.setflags(write=False)
    return sos, zi, padlen


def _filter_args(n: int, fs: float, cutoff: float | None, order: int):
    """``(sos, zi, padlen)`` of the low-pass applied to ``n`` samples, ``padlen = -1`` when
    the filter is disabled (no cut-off, a cut-off at or above Nyquist, or too few samples)."""
    if cutoff is None or cutoff >= 0.5 * fs or n < 3 * (2 * order + 1):
        return _NONE, _NONE_ZI, -1
    return _butter_sos(int(order), float(cutoff), float(fs))


@_jit
def _sos_pass(sos, state, y, forward):
    """Filter ``y`` in place (direct form II transposed, ``scipy.signal.sosfilt``'s
    recurrence), forwards or backwards, from and into ``state``."""
    m = y.size
    if sos.shape[0] == 1:               # one section (the default order 2): in registers
        b0, b1, b2, a1, a2 = sos[0, 0], sos[0, 1], sos[0, 2], sos[0, 4], sos[0, 5]
        z0, z1 = state[0, 0], state[0, 1]
        for j in range(m):
            i = j if forward else m - 1 - j
            x = y[i]
            out = b0 * x + z0
            z0 = b1 * x - a1 * out + z1
            z1 = b2 * x - a2 * out
            y[i] = out
        state[0, 0], state[0, 1] = z0, z1
        return
    for j in range(m):
        i = j if forward else m - 1 - j
        x = y[i]
        for s in range(sos.shape[0]):
            out = sos[s, 0] * x + state[s, 0]
            state[s, 0] = sos[s, 1] * x - sos[s, 4] * out + state[s, 1]
            state[s, 1] = sos[s, 2] * x - sos[s, 5] * out
            x = out
        y[i] = x


@_jit
def _filtfilt(sos, zi, padlen, x):
    """``scipy.signal.sosfiltfilt(sos, x)`` (odd extension by ``padlen``, steady-state
    initial conditions at both ends); ``x`` itself when ``padlen < 0``."""
    n = x.size
    pad = max(padlen, 0)
    y = np.empty(n + 2 * pad)
    for i in range(n):
        y[pad + i] = x[i]
    if padlen < 0:
        return y
    for i in range(padlen):
        y[i] = 2.0 * x[0] - x[padlen - i]
        y[padlen + n + i] = 2.0 * x[n - 1] - x[n - 2 - i]
    state = np.empty((zi.shape[0], 2))
    x0 = y[0]
    for s in range(zi.shape[0]):
        state[s, 0] = zi[s, 0] * x0
        state[s, 1] = zi[s, 1] * x0
    _sos_pass(sos, state, y, True)
    y0 = y[y.size - 1]
    for s in range(zi.shape[0]):
        state[s, 0] = zi[s, 0] * y0
        state[s, 1] = zi[s, 1] * y0
    _sos_pass(sos, state, y, False)
    return y[padlen:padlen + n]


@_jit
def _p95(srt):
    """``numpy.percentile(values, 95)`` of the sorted ``values`` (linear method, numpy's
    interpolation written out); NaN when empty."""
    n = srt.size
    if n == 0:
        return math.nan
    virtual = (n - 1) * 0.95
    lo = math.floor(virtual)
    g = virtual - lo
    i = min(int(lo), n - 1)
    j = min(i + 1, n - 1)
    a, b = srt[i], srt[j]
    d = b - a
    return b - d * (1.0 - g) if g >= 0.5 else a + d * g


@_jit
def _heapsort(x, n):
    """Sort ``x[:n]`` in place (heapsort: plain loops, quick to compile)."""
    for start in range(n // 2 - 1, -1, -1):
        _sift(x, start, n)
    for end in range(n - 1, 0, -1):
        x[0], x[end] = x[end], x[0]
        _sift(x, 0, end)


@_jit
def _sift(x, root, n):
    while True:
        child = 2 * root + 1
        if child >= n:
            return
        if child + 1 < n and x[child] < x[child + 1]:
            child += 1
        if x[root] >= x[child]:
            return
        x[root], x[child] = x[child], x[root]
        root = child


@_jit
def _plateau_p95(a_lp, level):
    """The 95th percentiles of |a_lp| over the samples with |a_lp| >= level: all of them,
    those with a_lp > 0 and those with a_lp < 0 (two sorts, merged for the first)."""
    n = a_lp.size
    pos = np.empty(n)
    neg = np.empty(n)
    n_pos = n_neg = n_zero = 0
    for i in range(n):
        x = a_lp[i]
        if abs(x) >= level:
            if x > 0:
                pos[n_pos] = x
                n_pos += 1
            elif x < 0:
                neg[n_neg] = -x
                n_neg += 1
            else:
                n_zero += 1
    _heapsort(pos, n_pos)
    _heapsort(neg, n_neg)
    pos = pos[:n_pos]
    neg = neg[:n_neg]
    both = np.zeros(n_zero + n_pos + n_neg)     # the zeros first, then the merge
    i, j = 0, 0
    for k in range(n_zero, both.size):
        if j >= n_neg or (i < n_pos and pos[i] <= neg[j]):
            both[k] = pos[i]
            i += 1
        else:
            both[k] = neg[j]
            j += 1
    return _p95(both), _p95(pos), _p95(neg)


@_jit
def _ptp(x):
    lo = hi = x[0]
    for v in x:
        lo = min(lo, v)
        hi = max(hi, v)
    return hi - lo


@_jit
def _ride_run(t, a, v, h, lp_sos, lp_zi, lp_pad, j_sos, j_zi, j_pad, plateau_fraction,
              speed_threshold, cruise_fraction, guard, arrival_time, settle, out):
    """The measures of :func:`ride_quality` of one uniformly sampled run into ``out`` (11
    values in :class:`RideQuality`'s field order); ``arrival_time`` NaN = the default."""
    n = t.size
    a_lp = _filtfilt(lp_sos, lp_zi, lp_pad, a)
    a_j = _filtfilt(j_sos, j_zi, j_pad, a)
    max_jerk = max(abs((a_j[1] - a_j[0]) / h), abs((a_j[n - 1] - a_j[n - 2]) / h))
    for i in range(1, n - 1):                       # numpy.gradient, central differences
        max_jerk = max(max_jerk, abs((a_j[i + 1] - a_j[i - 1]) / (2.0 * h)))
    amax = 0.0
    for x in a_lp:
        amax = max(amax, abs(x))
    a95, a95_acc, a95_dec = _plateau_p95(a_lp, plateau_fraction * amax)

    speed = np.empty(n)
    vmax = 0.0
    for i in range(n):
        speed[i] = abs(v[i])
        vmax = max(vmax, speed[i])
    i0, i1, moving = 0, n - 1, False
    for i in range(n):
        if speed[i] > speed_threshold:
            i0, moving = i, True
            break
    if moving:
        for i in range(n - 1, -1, -1):
            if speed[i] > speed_threshold:
                i1 = i
                break
    c0, c1 = -1, -1
    if vmax > 0:
        for i in range(n):
            if speed[i] >= cruise_fraction * vmax:
                if c0 < 0:
                    c0 = i
                c1 = i
    vib = math.nan
    if c0 >= 0 and c1 - c0 > 2 * guard + 2:      # detrended peak-to-peak (least squares)
        lo, hi = c0 + guard, c1 - guard + 1
        m = hi - lo
        xm = ym = 0.0
        for i in range(lo, hi):
            xm += t[i] - t[lo]
            ym += a_lp[i]
        xm /= m
        ym /= m
        sxy = sxx = 0.0
        for i in range(lo, hi):
            dx = (t[i] - t[lo]) - xm
            sxy += dx * (a_lp[i] - ym)
            sxx += dx * dx
        slope = sxy / sxx
        c0 = ym - slope * xm
        r_lo, r_hi = math.inf, -math.inf
        for i in range(lo, hi):
            r = a_lp[i] - (c0 + slope * (t[i] - t[lo]))
            r_lo = min(r_lo, r)
            r_hi = max(r_hi, r)
        vib = r_hi - r_lo
    if math.isnan(arrival_time):
        # the first sample after the last moving one where the car is stopped (speed below
        # 1 % of the threshold) or its speed changes sign
        stop_level = 0.01 * speed_threshold
        tail = n - i1
        found = tail
        for j in range(tail):
            if abs(v[i1 + j]) <= stop_level:
                found = j
                break
        for j in range(1, min(found, tail - 1) + 1):
            if (math.copysign(1.0, v[i1 + j - 1]) < 0) != (math.copysign(1.0, v[i1 + j]) < 0):
                found = j
                break
        t_arr = t[i1 + found] if found < tail else t[i1]
    else:
        t_arr = arrival_time
    first = n
    for i in range(n):
        if t[i] >= t_arr + settle:
            first = i
            break
    out[0] = amax
    out[1] = max_jerk
    out[2] = a95
    out[3] = a95_acc
    out[4] = a95_dec
    out[5] = vib
    out[6] = _ptp(a_lp[first:]) if n - first > 1 else math.nan
    out[7] = vmax
    out[8] = t[i1] - t[i0] if moving else 0.0
    out[9] = t[i0] if moving else math.nan
    out[10] = t[i1] if moving else math.nan


def _trip_of(t, a, v, h, arrival_time):
    """``(t, a, v, arrival_time)`` of what :func:`ride_quality` was given: arrays, a
    :class:`~elevator_analysis.profiles.reference.Profile` or a simulation result."""
    is_profile = callable(getattr(t, "sample", None)) and hasattr(t, "duration")
    is_result = all(hasattr(t, k) for k in ("t", "a_car", "v_car"))
    if not (is_profile or is_result):
        if a is None:
            raise ValueError("ride_quality needs the acceleration a [m/s²] with the times t, "
                             "or a Profile or a simulation result in place of t")
        if h is not None:
            raise ValueError("h (the sample period of a Profile) does not apply to arrays: "
                             "they are measured at their own times t")
        return t, a, v, arrival_time
    what = "a Profile" if is_profile else "a simulation result"
    if a is not None or v is not None:
        raise ValueError(f"ride_quality of {what} takes no a or v: they come from it")
    if is_profile:
        s = t.sample(1e-3 if h is None else h)
        return (s["t"], s["acceleration"], s["velocity"],
                t.duration if arrival_time is None else arrival_time)
    if h is not None:
        raise ValueError("h (the sample period of a Profile) does not apply to a simulation "
                         "result: it is measured at its own samples")
    if t.a_car is None or t.v_car is None:
        raise ValueError("the simulation result's signals are not stored "
                         "(store_signals=False): there is no car acceleration to measure")
    if arrival_time is None:
        arrival_time = getattr(getattr(getattr(t, "case", None), "profile", None), "duration",
                               None)
    return t.t, t.a_car, t.v_car, arrival_time


def ride_quality(t, a=None, v=None, *, h: float | None = None,
                 lowpass_hz: float | None = 10.0,
                 jerk_lowpass_hz: float | None = 5.0, plateau_fraction: float = 0.9,
                 speed_threshold: float = 0.01, cruise_fraction: float = 0.995,
                 cruise_guard: float = 0.5, arrival_time: float | None = None,
                 filter_order: int = 2) -> RideQuality:
    """Ride-quality measures in the manner of ISO 18738-1 from a sampled acceleration.

    Works on a simulated car (noisy, h = 1 ms) as well as on a profile sampled finely, given
    as arrays ``(t, a, v)``, as a :class:`~elevator_analysis.profiles.reference.Profile`
    (sampled every ``h``, its own acceleration and velocity, arrival at its ``duration``) or
    as a simulation result (its car acceleration ``a_car`` and speed ``v_car``, arrival at the
    end of its case's profile: the measures of the simulator's ``ride_*`` metrics). Samples
    must be increasing in time; a non-uniform grid is linearly resampled at its median step.
    Filters are zero-phase Butterworth low-passes of order ``filter_order``, applied forwards
    and backwards as ``scipy.signal.sosfiltfilt`` applies them (odd extension, steady-state
    initial conditions); a cut-off at or above the Nyquist frequency disables that filter.
    The measures run compiled by numba; even orders are designed in closed form and odd
    orders by ``scipy.signal.butter`` (imported on first use).

    Definitions (units in brackets):

    * ``max_acceleration`` [m/s²]: max |a_lp|, ``a_lp`` = ``a`` low-passed at ``lowpass_hz``
      (ISO 18738-1 evaluates acceleration with a 10 Hz low-pass).
    * ``max_jerk`` [m/s³]: max |d a_j / dt| by central differences (:func:`numpy.gradient`),
      ``a_j`` = ``a`` low-passed at ``jerk_lowpass_hz`` (default 5 Hz: finite differences
      amplify noise in proportion to frequency, so the jerk needs the lower cut-off). The
      Butterworth filter overshoots a jerk step: an ideal S-curve with ``j_max`` reads about
      1.034 ``j_max`` here, so compare against a limit with that margin.
    * ``a95`` [m/s²]: the 95th percentile of |a_lp| over the *constant-acceleration regions*,
      defined as the samples where |a_lp| ≥ ``plateau_fraction`` · max|a_lp| (default 90 %);
      ``a95_acceleration`` / ``a95_deceleration`` restrict this to a_lp > 0 / a_lp < 0.
    * ``vibration_pp`` [m/s²]: peak-to-peak of ``a_lp`` over the *constant-speed region*
      after removing its linear trend (the low-frequency motion component; least squares).
      The region is where |v| ≥ ``cruise_fraction`` · V_max, shortened by ``cruise_guard`` [s]
      at each end so that the end of the acceleration ramps is excluded; NaN when the trip
      has no such region (short trips that never cruise). A detrend is used rather than a
      1 Hz high-pass because the high-pass of the jerk-limited ramps leaks ~0.02 m/s² into the
      cruise, which would dominate a well-damped car's vibration.
    * ``residual_vibration_pp`` [m/s²]: peak-to-peak of ``a_lp`` after arrival,
      t ≥ ``arrival_time`` + 1/``lowpass_hz``. The default arrival is when the car stops
      after ``motion_end``: its speed falls below 1 % of ``speed_threshold`` or first changes
      sign (an elastic car swings through zero); ``motion_end`` itself is still on the final
      ramp. Pass the profile's ``duration`` for a simulated car to measure from the planned
      arrival. The offset of one filter period keeps the
      zero-phase filter's spread of the final jerk step (~7e-3 m/s² for 1 m/s³) out of the
      measure. NaN with fewer than two samples there.
    * ``max_velocity`` [m/s]: max |v|; ``v`` defaults to the trapezoidal integral of ``a``
      from rest.
    * ``flight_time`` [s]: ``motion_end − motion_start``, the first and last instants at which
      |v| > ``speed_threshold`` [m/s].

    Parameters
    ----------
    t : array_like, Profile or SimulationResult
        Sample times [s], increasing; or a profile or a simulation result to measure (then
        without ``a`` and ``v``).
    a : array_like, optional
        Acceleration [m/s²] at ``t`` (e.g. the car acceleration ẍ2); needed with times.
    v : array_like, optional
        Velocity [m/s] at ``t``.
    h : float, optional
        Sample period [s] of a profile (1 ms by default); only for a profile.
    lowpass_hz, jerk_lowpass_hz : float or None
        Low-pass cut-offs [Hz]; ``None`` disables the filter.
    plateau_fraction : float
        Fraction in (0, 1] of max|a_lp| defining the constant-acceleration regions.
    speed_threshold : float
        Speed [m/s] above which the car counts as moving.
    cruise_fraction : float
        Fraction in (0, 1] of V_max defining the constant-speed region.
    cruise_guard : float
        Time [s] cut from each end of the constant-speed region.
    arrival_time : float, optional
        Arrival [s] from which the residual vibration is measured.
    filter_order : int
        Butterworth order of each filter pass.

    Returns
    -------
    RideQuality
        Frozen dataclass, also a mapping (``rq["a95"]``) with ``.to_dict()``, ``.plot()``
        and ``.to_pandas()``.

    Raises
    ------
    ValueError
        Bad samples or settings; ``a`` missing with times, or ``a``/``v`` given with a
        profile or a result.

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import paper_profile
    >>> s = paper_profile("comfort").sample(1e-3)
    >>> rq = ride_quality(s["t"], s["acceleration"], s["velocity"])
    >>> round(rq.max_velocity, 3), round(rq.a95, 2), round(rq.flight_time, 2)
    (2.5, 1.2, 8.28)
    >>> round(ride_quality(paper_profile("comfort")).a95, 2)           # the profile itself
    1.2
    """
    t, a, v, arrival_time = _trip_of(t, a, v, h, arrival_time)
    t = np.asarray(t, dtype=float).ravel()
    a = np.asarray(a, dtype=float).ravel()
    if t.size < 3 or a.shape != t.shape:
        raise ValueError(f"t and a must be 1-D arrays of the same length >= 3, got "
                         f"{t.shape} and {a.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
        raise ValueError("t and a must be finite")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("t must be strictly increasing")
    plateau_fraction = check_range("plateau_fraction", plateau_fraction, "-", 0.0, 1.0)
    cruise_fraction = check_range("cruise_fraction", cruise_fraction, "-", 0.0, 1.0)
    speed_threshold = check_range("speed_threshold", speed_threshold, "m/s", 0.0, None)
    cruise_guard = check_range("cruise_guard", cruise_guard, "s", 0.0, None, low_inclusive=True)
    filter_order = int(check_range("filter_order", filter_order, "-", 1, 20,
                                   low_inclusive=True, high_inclusive=True))
    if v is not None:
        v = np.asarray(v, dtype=float).ravel()
        if v.shape != t.shape:
            raise ValueError(f"v must have the shape of t {t.shape}, got {v.shape}")
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) > 1e-6 * h:   # resample a non-uniform grid
        tu = t[0] + h * np.arange(int(np.floor((t[-1] - t[0]) / h)) + 1)
        a = np.interp(tu, t, a)
        v = None if v is None else np.interp(tu, t, v)
        t = tu
    if v is None:
        v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * h)])
    out = np.empty(len(RideQuality._keys()))
    _ride_run(t, a, v, h, *_settings(t.size, h, lowpass_hz, jerk_lowpass_hz, filter_order,
                                     plateau_fraction, speed_threshold, cruise_fraction,
                                     cruise_guard)[:-1],
              math.nan if arrival_time is None else float(arrival_time),
              _settle(lowpass_hz), out)
    rq = RideQuality(*(float(x) for x in out))
    settings = {"lowpass_hz": lowpass_hz, "jerk_lowpass_hz": jerk_lowpass_hz,
                "plateau_fraction": plateau_fraction, "speed_threshold": speed_threshold,
                "cruise_fraction": cruise_fraction, "cruise_guard": cruise_guard,
                "arrival_time": None if arrival_time is None else float(arrival_time),
                "filter_order": filter_order}
    object.__setattr__(rq, "_trip", {"t": t.copy(), "a": a.copy(), "v": v.copy(), "h": h,
                                     "settings": settings})
    return rq


def _settle(lowpass_hz: float | None) -> float:
    """The zero-phase filter's spread [s] left out after the arrival."""
    return 0.0 if lowpass_hz is None else 1.0 / lowpass_hz


def _settings(n, h, lowpass_hz, jerk_lowpass_hz, filter_order, plateau_fraction,
              speed_threshold, cruise_fraction, cruise_guard) -> tuple:
    """The compiled measure's arguments after ``t, a, v, h`` (and a trailing ``None``)."""
    fs = 1.0 / h
    return (*_filter_args(n, fs, lowpass_hz, filter_order),
            *_filter_args(n, fs, jerk_lowpass_hz, filter_order),
            float(plateau_fraction), float(speed_threshold), float(cruise_fraction),
            int(round(cruise_guard / h)), None)


def ride_rows(t, a_rows, v_rows, skip, arrival) -> np.ndarray:
    """:func:`ride_quality` with its default settings of many runs on one uniform grid.

    Parameters
    ----------
    t : ndarray
        Sample times [s], uniformly spaced, shared by all runs.
    a_rows, v_rows : ndarray
        ``(runs, samples)`` accelerations [m/s²] and velocities [m/s] (any strides).
    skip : ndarray of bool
        ``(runs,)``; a skipped run's measures are NaN.
    arrival : ndarray
        ``(runs,)`` arrival times [s] (NaN: the default arrival of :func:`ride_quality`).

    Returns
    -------
    ndarray
        ``(runs, 11)``: each run's measures in :class:`RideQuality`'s field order, equal to
        ``ride_quality(t, a_rows[r], v_rows[r], arrival_time=...)`` (the same compiled
        code).

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import paper_profile
    >>> s = paper_profile("comfort").sample(1e-3)
    >>> A = np.vstack([s["acceleration"]] * 2)
    >>> V = np.vstack([s["velocity"]] * 2)
    >>> rows = ride_rows(s["t"], A, V, np.array([False, True]), np.full(2, np.nan))
    >>> rq = ride_quality(s["t"], A[0], V[0])
    >>> bool(rows[0, 7] == rq.max_velocity), bool(np.isnan(rows[1, 0]))
    (True, True)
    """
    t = np.ascontiguousarray(t, dtype=float)
    if t.size < 3:
        raise ValueError(f"t must have at least 3 samples, got {t.size}")
    h = float(np.median(np.diff(t)))
    a_rows = np.asarray(a_rows, dtype=float)
    v_rows = np.asarray(v_rows, dtype=float)
    skip = np.asarray(skip, dtype=bool)
    bad = ~skip & ~np.all(np.isfinite(a_rows), axis=1)
    if bad.any():
        raise ValueError(f"t and a must be finite (run {int(np.flatnonzero(bad)[0])})")
    args = _settings(t.size, h, 10.0, 5.0, 2, 0.9, 0.01, 0.995, 0.5)[:-1]
    arrival = np.asarray(arrival, dtype=float)
    settle = _settle(10.0)
    out = np.full((a_rows.shape[0], len(RideQuality._keys())), np.nan)

    def rows(part) -> None:
        for r in part:      # one compiled signature with ride_quality: C rows
            _ride_run(t, np.ascontiguousarray(a_rows[r]), np.ascontiguousarray(v_rows[r]), h,
                      *args, float(arrival[r]), settle, out[r])

    todo = np.flatnonzero(~skip)
    in_threads(rows, np.array_split(todo, max(1, min(todo.size // 16, 8))))
    return out
