"""Ride-quality measures in the manner of ISO 18738-1 (re-exported by :mod:`.profiles`).

:func:`ride_quality` works on any sampled acceleration signal: a profile sampled finely or a
simulated car (noisy, h = 1 ms). See its docstring for each definition and unit.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np

from elevator_analysis.errors import check_range

__all__ = ["RideQuality", "ride_quality"]


@dataclass(frozen=True)
class RideQuality(Mapping):
    """Ride-quality measures of one trip (see :func:`ride_quality`); also a read-only mapping.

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
    """

    max_acceleration: float
    max_jerk: float
    a95: float
    a95_acceleration: float
    a95_deceleration: float
    vibration_pp: float
    residual_vibration_pp: float
    max_velocity: float
    flight_time: float
    motion_start: float
    motion_end: float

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
        return tuple(f.name for f in fields(cls))

    def to_dict(self) -> dict[str, float]:
        """Plain ``{name: value}`` dictionary.

        Returns
        -------
        dict of str to float
            Every measure, keyed as the attributes.
        """
        return {k: float(getattr(self, k)) for k in self._keys()}


@functools.lru_cache(maxsize=64)
def _butter_sos(order: int, cutoff: float, btype: str, fs: float) -> np.ndarray:
    """The filter's second-order sections, designed once per setting (a sweep filters
    thousands of runs with the same few filters; the design cost more than the filtering)."""
    from scipy.signal import butter

    sos = butter(order, cutoff, btype=btype, fs=fs, output="sos")
    return sos


def _butter(x: np.ndarray, fs: float, cutoff: float | None, btype: str, order: int):
    if cutoff is None or cutoff >= 0.5 * fs or x.size < 3 * (2 * order + 1):
        return x if btype == "low" else x - np.mean(x)
    from scipy.signal import sosfiltfilt

    return sosfiltfilt(_butter_sos(int(order), float(cutoff), btype, float(fs)).copy(), x)


def ride_quality(t, a, v=None, *, lowpass_hz: float | None = 10.0,
                 jerk_lowpass_hz: float | None = 5.0, plateau_fraction: float = 0.9,
                 speed_threshold: float = 0.01, cruise_fraction: float = 0.995,
                 cruise_guard: float = 0.5, arrival_time: float | None = None,
                 filter_order: int = 2) -> RideQuality:
    """Ride-quality measures in the manner of ISO 18738-1 from a sampled acceleration.

    Works on a simulated car (noisy, h = 1 ms) as well as on a profile sampled finely. Samples
    must be increasing in time; a non-uniform grid is linearly resampled at its median step.
    Filters are zero-phase Butterworth filters (``scipy.signal.sosfiltfilt``, order
    ``filter_order``, applied forwards and backwards); a cut-off at or above the Nyquist
    frequency disables that filter.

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
    t : array_like
        Sample times [s], increasing.
    a : array_like
        Acceleration [m/s²] at ``t`` (e.g. the car acceleration ẍ2).
    v : array_like, optional
        Velocity [m/s] at ``t``.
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
        Frozen dataclass, also a mapping (``rq["a95"]``) with ``.to_dict()``.

    Examples
    --------
    >>> from elevator_analysis.profiles.reference import paper_profile
    >>> s = paper_profile("comfort").sample(1e-3)
    >>> rq = ride_quality(s["t"], s["acceleration"], s["velocity"])
    >>> round(rq.max_velocity, 3), round(rq.a95, 2), round(rq.flight_time, 2)
    (2.5, 1.2, 8.28)
    """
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
    fs = 1.0 / h
    if v is None:
        v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * h)])
    a_lp = _butter(a, fs, lowpass_hz, "low", filter_order)
    a_j = _butter(a, fs, jerk_lowpass_hz, "low", filter_order)
    jerk = np.gradient(a_j, h)
    amax = float(np.max(np.abs(a_lp)))

    plateau = np.abs(a_lp) >= plateau_fraction * amax
    def _p95(mask):
        return float(np.percentile(np.abs(a_lp[mask]), 95)) if np.any(mask) else math.nan

    speed = np.abs(v)
    vmax = float(np.max(speed))
    moving = np.flatnonzero(speed > speed_threshold)
    if moving.size:
        i0, i1 = int(moving[0]), int(moving[-1])
    else:
        i0, i1 = 0, t.size - 1
    cruise = np.flatnonzero(speed >= cruise_fraction * vmax) if vmax > 0 else np.array([], int)
    guard = int(round(cruise_guard / h))
    vib = math.nan
    if cruise.size and cruise[-1] - cruise[0] > 2 * guard + 2:
        sl = slice(cruise[0] + guard, cruise[-1] - guard + 1)
        ts, seg = t[sl], a_lp[sl]
        trend = np.polynomial.polynomial.polyfit(ts - ts[0], seg, 1)
        vib = float(np.ptp(seg - np.polynomial.polynomial.polyval(ts - ts[0], trend)))
    if arrival_time is None:
        # arrival: the car stops after its last sample above the speed threshold — its
        # speed falls below 1 % of the threshold or first changes sign (an elastic car
        # swings through zero) — not that last sample itself, which is still on the ramp
        tail = v[i1:]
        stop = np.flatnonzero(np.abs(tail) <= 0.01 * speed_threshold)
        turn = np.flatnonzero(np.signbit(tail[:-1]) != np.signbit(tail[1:])) + 1
        found = [int(x[0]) for x in (stop, turn) if x.size]
        t_arr = float(t[i1 + min(found)]) if found else float(t[i1])
    else:
        t_arr = float(arrival_time)
    settle = 0.0 if lowpass_hz is None else 1.0 / lowpass_hz   # zero-phase filter's spread
    after = a_lp[t >= t_arr + settle]
    return RideQuality(
        max_acceleration=amax,
        max_jerk=float(np.max(np.abs(jerk))),
        a95=_p95(plateau),
        a95_acceleration=_p95(plateau & (a_lp > 0)),
        a95_deceleration=_p95(plateau & (a_lp < 0)),
        vibration_pp=vib,
        residual_vibration_pp=float(np.ptp(after)) if after.size > 1 else math.nan,
        max_velocity=vmax,
        flight_time=float(t[i1] - t[i0]) if moving.size else 0.0,
        motion_start=float(t[i0]) if moving.size else math.nan,
        motion_end=float(t[i1]) if moving.size else math.nan,
    )
