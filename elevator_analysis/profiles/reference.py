"""Reference speed profiles and ride-quality measures (docs: theory/profiles).

* :class:`Profile` — one class for every piecewise-polynomial profile: the paper's literal
  Eq. (68)/(69), the closed-form S-curve and the optimiser's output. It stores breakpoints and
  one *velocity* polynomial per segment (in local time ``τ = t − t_i``); velocity,
  acceleration, jerk and position are all evaluated by one code path
  (:func:`numpy.searchsorted` + Horner), vectorised over ``t``.
* :func:`paper_profile` — the comfort (Eq. 68, p = 0.5) and fast (Eq. 69, q = 0.65) profiles,
  reproduced *literally* from the paper's formulas, rounding jumps included
  (:meth:`Profile.velocity_jumps`).
* :func:`scurve` / :func:`min_time` — the exact, continuous, minimum-time 7-segment
  jerk-limited rest-to-rest profile for ``(distance, v_max, a_max, j_max)``, all four regimes.
* :func:`ride_quality` — ISO 18738-1 style measures from any sampled acceleration signal, a
  :class:`Profile` or a simulation result.

Examples
--------
>>> p = paper_profile("comfort")
>>> round(float(p.position(p.duration)), 4), p.duration, p.t_end
(13.2075, 8.566, 10.0)
>>> s = scurve(13.2075, 2.5, 1.2, 1.0)
>>> round(s.duration, 4)
8.5663
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from elevator_analysis.errors import check_range

__all__ = [
    "Profile",
    "paper_profile",
    "scurve",
    "min_time",
    "scurve_regime",
    "RideQuality",
    "ride_quality",
    "PAPER_PROFILES",
    "SAMPLE_UNITS",
]

SAMPLE_UNITS = {"t": "s", "position": "m", "velocity": "m/s", "acceleration": "m/s²",
                "jerk": "m/s³"}
"""Unit of every column of :meth:`Profile.sample`, :meth:`Profile.to_csv` and
:meth:`Profile.to_pandas`."""

PAPER_PROFILES = ("comfort", "fast")
"""Names accepted by :func:`paper_profile`."""


# ====================================================================== Profile
@dataclass(frozen=True, eq=False)
class Profile:
    """A piecewise-polynomial speed profile ``v(t)`` [m/s] on ``[0, t_end]``.

    Segment ``i`` covers ``[breakpoints[i], breakpoints[i+1])`` and its velocity is
    ``v(t) = Σ_k coefficients[i, k] · (t − breakpoints[i])**k`` (ascending powers, local time).
    Acceleration and jerk are the piecewise derivatives; position is the exact piecewise
    integral, continuous even where the velocity jumps, starting from ``position(0) = 0``.

    Outside ``[0, t_end]``: before ``t = 0`` the profile is at rest at position 0 (v = a = j = 0);
    after ``t_end`` it holds its final speed (a = j = 0; at rest for every rest-to-rest
    profile of this module).

    Parameters
    ----------
    breakpoints : array_like, shape (n+1,)
        Strictly increasing segment boundaries [s], starting at 0; the last one is ``t_end``.
    coefficients : array_like, shape (n, d+1)
        Velocity polynomial per segment in local time, ascending powers [m/s, m/s², m/s³, …].
    duration : float, optional
        End of motion [s] (arrival). Defaults to the start of the trailing run of
        zero-velocity segments, or ``t_end``.
    name : str
        Label used in plots and tables.
    info : dict
        Free metadata (e.g. the optimiser's status and solve time).

    Examples
    --------
    >>> prof = Profile.from_jerk([1.0, 1.0, 1.0], [1.0, 0.0, -1.0])
    >>> float(prof.velocity(3.0)), float(prof.acceleration(1.5)), float(prof.position(3.0))
    (2.0, 1.0, 3.0)
    """

    breakpoints: np.ndarray
    coefficients: np.ndarray
    duration: float | None = None
    name: str = "profile"
    info: dict = field(default_factory=dict)
    _offsets: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        bp = np.asarray(self.breakpoints, dtype=float).ravel()
        c = np.atleast_2d(np.asarray(self.coefficients, dtype=float))
        if bp.size < 2 or c.shape[0] != bp.size - 1:
            raise ValueError("breakpoints must have one more entry than coefficients has rows, "
                             f"got {bp.size} breakpoints and {c.shape[0]} segments")
        if not (np.all(np.isfinite(bp)) and np.all(np.isfinite(c))):
            raise ValueError("breakpoints and coefficients must be finite")
        if bp[0] != 0.0 or np.any(np.diff(bp) <= 0.0):
            raise ValueError("breakpoints must start at 0 s and increase strictly")
        # position at the start of each segment: exact integral of the previous segments
        widths = np.diff(bp)
        powers = np.arange(1, c.shape[1] + 1)
        seg_int = (c / powers * widths[:, None] ** powers).sum(axis=1)
        offsets = np.concatenate([[0.0], np.cumsum(seg_int)[:-1]])
        dur = self.duration
        if dur is None:
            moving = np.flatnonzero(np.any(c != 0.0, axis=1))
            dur = float(bp[moving[-1] + 1]) if moving.size else 0.0
        dur = check_range("duration", dur, "s", 0.0, float(bp[-1]), low_inclusive=True)
        for name, value in (("breakpoints", bp), ("coefficients", c), ("duration", dur),
                            ("_offsets", offsets)):
            object.__setattr__(self, name, value)
        bp.setflags(write=False)
        c.setflags(write=False)

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        state.pop("_grids", None)        # the sampled grids (:meth:`sampled`) stay behind
        return state

    # ----------------------------------------------------------- construction
    @classmethod
    def from_jerk(cls, durations: Sequence[float], jerks: Sequence[float], *,
                  t_end: float | None = None, name: str = "profile",
                  info: dict | None = None, min_width: float = 0.0) -> Profile:
        """Build a rest-to-rest profile from piecewise-constant jerk.

        Parameters
        ----------
        durations : sequence of float
            Phase durations [s] (≥ 0); phases not longer than ``min_width`` are dropped.
        jerks : sequence of float
            Jerk in each phase [m/s³].
        t_end : float, optional
            End of the run [s]; when it exceeds the motion, a segment holding the final speed
            is appended (a rest segment for a rest-to-rest move).
        name : str
            Label of the profile, as for :class:`Profile`.
        info : dict, optional
            Free-form details kept with the profile, as for :class:`Profile`.
        min_width : float
            Phases of this length or shorter [s] are removed.

        Returns
        -------
        Profile
            Velocity ``v_i + a_i τ + j_i τ²/2`` per phase, starting at rest.

        Examples
        --------
        >>> float(Profile.from_jerk([1, 1], [1, -1]).velocity(2.0))
        1.0
        """
        d = np.asarray(durations, dtype=float).ravel()
        j = np.asarray(jerks, dtype=float).ravel()
        if d.shape != j.shape:
            raise ValueError("durations and jerks must have the same length")
        keep = d > min_width
        d, j = d[keep], j[keep]
        v = a = 0.0
        rows = []
        for w, jj in zip(d, j, strict=True):
            rows.append([v, a, 0.5 * jj])
            v, a = v + a * w + 0.5 * jj * w * w, a + jj * w
        bp = np.concatenate([[0.0], np.cumsum(d)])
        motion = float(bp[-1])
        if t_end is not None:
            t_end = check_range("t_end", t_end, "s", 0.0, None)
            # 1e-9 relative: an end "at arrival" computed elsewhere may differ by round-off
            if t_end < motion * (1 - 1e-9):
                raise ValueError(f"t_end must be at least the trip's duration {motion:.6g} s "
                                 f"(the run cannot end before the car arrives), got {t_end:g}")
        if t_end is not None and t_end > motion * (1 + 1e-12):
            bp = np.append(bp, float(t_end))
            rows.append([v, 0.0, 0.0])
        return cls(bp, np.array(rows), duration=motion, name=name, info=dict(info or {}))

    def renamed(self, name: str) -> Profile:
        """A copy labelled ``name``.

        Parameters
        ----------
        name : str
            The new label.

        Returns
        -------
        Profile
            The same segments under the new name.
        """
        return replace(self, name=name, info=dict(self.info))

    # ------------------------------------------------------------ evaluation
    @property
    def t_end(self) -> float:
        """End of the run [s] (the last breakpoint)."""
        return float(self.breakpoints[-1])

    @property
    def n_segments(self) -> int:
        """Number of polynomial segments."""
        return int(self.coefficients.shape[0])

    @property
    def distance(self) -> float:
        """Travel ``position(t_end)`` [m]."""
        return float(self.position(self.t_end))

    def _eval(self, t, order: int):
        return self._eval_orders(t, (order,))[0]

    def _eval_orders(self, t, orders) -> list:
        """The profile's derivatives of ``orders`` (−1: position) at ``t``, one segment
        search for all of them."""
        t_arr = np.asarray(t, dtype=float)
        bp, c = self.breakpoints, self.coefficients
        idx = np.clip(np.searchsorted(bp, t_arr, side="right") - 1, 0, c.shape[0] - 1)
        tau = t_arr - bp[idx]
        deg = c.shape[1] - 1
        after = t_arr > bp[-1]
        any_after = np.any(after)
        outs = []
        for order in orders:
            if order >= 0:  # derivative of the velocity polynomial, Horner in tau
                out = np.zeros_like(tau)
                for k in range(deg, order - 1, -1):
                    fac = math.perm(k, order)
                    out = out * tau + fac * c[idx, k]
            else:  # position: offset + integral
                out = np.zeros_like(tau)
                for k in range(deg, -1, -1):
                    out = out * tau + c[idx, k] / (k + 1)
                out = self._offsets[idx] + out * tau
            if any_after:   # hold the final speed after t_end
                w = bp[-1] - bp[-2]
                if order == 0:
                    hold = np.polynomial.polynomial.polyval(w, c[-1])
                elif order > 0:
                    hold = 0.0
                else:
                    v_end = np.polynomial.polynomial.polyval(w, c[-1])
                    hold = self._eval(bp[-1], -1) + v_end * (t_arr - bp[-1])
                out = np.where(after, hold, out)
            out = np.where(t_arr < 0.0, 0.0, out)
            outs.append(out.item() if np.ndim(out) == 0 and np.ndim(t) == 0 else out)
        return outs

    def sampled(self, h: float, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Velocity [m/s], acceleration [m/s²] and position [m] at ``t_k = k h``,
        ``k = 0 … n−1`` (read-only arrays, computed once per grid and kept with the profile).

        Parameters
        ----------
        h : float
            Sample period [s].
        n : int
            Number of samples.

        Returns
        -------
        tuple of numpy.ndarray
            ``(velocity, acceleration, position)``, each of shape (n,), equal to
            ``velocity(t)``, ``acceleration(t)``, ``position(t)`` for ``t = arange(n) * h``.

        Examples
        --------
        >>> prof = Profile.from_jerk([1.0, 1.0, 1.0], [1.0, 0.0, -1.0])
        >>> v, a, x = prof.sampled(0.5, 7)
        >>> float(v[6]), float(a[3]), float(x[6])
        (2.0, 1.0, 3.0)
        """
        key = (float(h), int(n))
        memo = self.__dict__.get("_grids")
        if memo is None:
            memo = {}
            object.__setattr__(self, "_grids", memo)
        got = memo.get(key)
        if got is None:
            got = tuple(self._eval_orders(np.arange(key[1]) * key[0], (0, 1, -1)))
            for x in got:
                x.setflags(write=False)
            if len(memo) >= 8:      # a few grids per profile at most
                memo.pop(next(iter(memo)))
            memo[key] = got
        return got

    def velocity(self, t):
        """Velocity ``v(t)`` [m/s]; ``t`` [s] scalar or array (same shape out).

        Parameters
        ----------
        t : float or array_like
            Time [s]; an array gives an array of its shape.

        Returns
        -------
        float or numpy.ndarray
            Velocity [m/s] at ``t``.
        """
        return self._eval(t, 0)

    def acceleration(self, t):
        """Acceleration ``dv/dt`` [m/s²], piecewise derivative (right-continuous).

        Parameters
        ----------
        t : float or array_like
            Time [s]; an array gives an array of its shape.

        Returns
        -------
        float or numpy.ndarray
            Acceleration [m/s²] at ``t``.
        """
        return self._eval(t, 1)

    def jerk(self, t):
        """Jerk ``d²v/dt²`` [m/s³], piecewise derivative (right-continuous).

        Parameters
        ----------
        t : float or array_like
            Time [s]; an array gives an array of its shape.

        Returns
        -------
        float or numpy.ndarray
            Jerk [m/s³] at ``t``.
        """
        return self._eval(t, 2)

    def position(self, t):
        """Position ``∫₀ᵗ v dt`` [m], exact and continuous.

        Parameters
        ----------
        t : float or array_like
            Time [s]; an array gives an array of its shape.

        Returns
        -------
        float or numpy.ndarray
            Position [m] at ``t``.
        """
        return self._eval(t, -1)

    def velocity_jumps(self) -> np.ndarray:
        """Velocity jumps at the interior breakpoints, shape (n-1, 2): ``(t_i, v(t_i⁺) − v(t_i⁻))``.

        Zero for a continuous profile; the paper's literal profiles jump by up to 8.8e-4 m/s.

        Returns
        -------
        numpy.ndarray
            Shape (n-1, 2): breakpoint time [s] and jump [m/s].

        Examples
        --------
        >>> jumps = paper_profile("fast").velocity_jumps()
        >>> round(float(abs(jumps[:, 1]).max()), 7)
        0.0008842
        """
        bp, c = self.breakpoints, self.coefficients
        w = np.diff(bp)[:-1]
        left = np.array([np.polynomial.polynomial.polyval(w[i], c[i]) for i in range(w.size)])
        right = c[1:, 0]
        return np.column_stack([bp[1:-1], right - left]) if w.size else np.zeros((0, 2))

    def sample(self, h: float = 1e-3, t_end: float | None = None) -> dict[str, np.ndarray]:
        """Sample on a uniform grid ``t = 0, h, …, t_end``.

        Parameters
        ----------
        h : float
            Sample period [s], > 0.
        t_end : float, optional
            Last sample time [s]; the profile's end by default.

        Returns
        -------
        dict
            ``t`` [s], ``position`` [m], ``velocity`` [m/s], ``acceleration`` [m/s²],
            ``jerk`` [m/s³].
        """
        h = check_range("h", h, "s", 0.0, None)
        t_stop = self.t_end if t_end is None else check_range("t_end", t_end, "s", 0.0, None,
                                                              low_inclusive=True)
        if t_stop / h > MAX_PROFILE_SAMPLES:
            raise ValueError(f"sampling {t_stop:g} s at h = {h:g} s gives {t_stop / h:.3g} "
                             f"samples, more than {MAX_PROFILE_SAMPLES} (MAX_PROFILE_SAMPLES); "
                             f"use h >= {t_stop / MAX_PROFILE_SAMPLES:.3g} s")
        t = np.arange(int(round(t_stop / h)) + 1) * h
        return {"t": t, "position": self.position(t), "velocity": self.velocity(t),
                "acceleration": self.acceleration(t), "jerk": self.jerk(t)}

    def limits(self) -> dict[str, float]:
        """Exact maxima over the profile: ``max_velocity`` [m/s], ``max_acceleration``
        [m/s²], ``max_jerk`` [m/s³] (checked at breakpoints and interior extrema).

        Returns
        -------
        dict of str to float
            ``{"max_velocity", "max_acceleration", "max_jerk"}``.
        """
        bp, c = self.breakpoints, self.coefficients
        ts = [bp]
        if c.shape[1] == 3:  # interior velocity extrema of quadratic segments (vectorised)
            with np.errstate(divide="ignore", invalid="ignore"):
                tau = -c[:, 1] / (2.0 * c[:, 2])
            ok = np.isfinite(tau) & (tau > 0) & (tau < np.diff(bp))
            ts.append(bp[:-1][ok] + tau[ok])
        elif c.shape[1] > 3:  # higher degree: real roots of v' and v'' in each segment
            P = np.polynomial.Polynomial
            for i, width in enumerate(np.diff(bp)):
                v = P(c[i])
                for d in (v.deriv(1), v.deriv(2)):
                    r = d.roots() if d.degree() > 0 else np.array([])
                    r = r.real[(np.abs(r.imag) < 1e-12) & (r.real > 0) & (r.real < width)]
                    ts.append(bp[i] + r)
        t = np.concatenate(ts)
        eps = 1e-12 * max(1.0, self.t_end)
        tl = np.clip(np.concatenate([t, t - eps]), 0, None)
        return {"max_velocity": float(np.max(np.abs(self.velocity(tl)))),
                "max_acceleration": float(np.max(np.abs(self.acceleration(tl)))),
                "max_jerk": float(np.max(np.abs(self.jerk(tl))))}


    # ------------------------------------------------------ tables, figures
    def to_csv(self, path=None, h: float = 1e-3) -> str:
        """:meth:`sample` as CSV: ``t, position, velocity, acceleration, jerk`` (units in
        :data:`SAMPLE_UNITS`), one row per sample at full precision. Written atomically to
        ``path`` when given; the text is returned either way.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write (atomically); nothing is written without it.
        h : float
            Sample period [s], > 0.

        Returns
        -------
        str
            The CSV text.
        """
        from elevator_analysis._tabular import signals_csv

        return signals_csv(self._samples(h), path)

    def to_pandas(self, h: float = 1e-3):
        """:meth:`sample` as a :class:`pandas.DataFrame`, one row per sample.

        The columns of :meth:`to_csv`; ``attrs`` holds ``units``, ``name``, ``duration`` [s]
        and ``distance`` [m].

        Parameters
        ----------
        h : float
            Sample period [s], > 0.

        Returns
        -------
        pandas.DataFrame
            One row per sample.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install 'elevator-analysis[pandas]'``).

        Examples
        --------
        >>> df = paper_profile("comfort").to_pandas(h=0.01)
        >>> df.attrs["units"]["jerk"], len(df)
        ('m/s³', 1001)
        """
        from elevator_analysis._tabular import require_pandas, signals_frame

        require_pandas()
        return signals_frame(self._samples(h), {"name": self.name, "duration": self.duration,
                                                "distance": self.distance})

    def _samples(self, h: float) -> dict[str, tuple[np.ndarray, str]]:
        return {k: (v, SAMPLE_UNITS[k]) for k, v in self.sample(h).items()}

    def plot(self, quantities: Sequence[str] = ("position", "velocity", "acceleration", "jerk"),
             *, h: float = 2e-3, title: str | None = None, ax=None):
        """Position, velocity, acceleration and jerk over ``[0, t_end]``, one panel each.

        Parameters
        ----------
        quantities : sequence of str
            Rows, from ``"position"``, ``"velocity"``, ``"acceleration"``, ``"jerk"``.
        h : float
            Sample step of the curves [s].
        title : str, optional
            Figure title (default: name, distance and duration).
        ax : matplotlib.axes.Axes or sequence of Axes, optional
            One Axes per quantity, of one figure, to draw into; a new figure by default.

        Returns
        -------
        matplotlib.figure.Figure
            The figure of :func:`elevator_analysis.plots.profiles.plot_profiles`.

        Examples
        --------
        >>> [ax.get_ylabel() for ax in paper_profile("fast").plot(["velocity", "jerk"]).axes]
        ['velocity [m/s]', 'jerk [m/s³]']
        """
        from elevator_analysis.plots.profiles import plot_profiles

        if title is None:
            title = (f"{self.name}: {self.distance:.6g} m in {self.duration:.4g} s "
                     f"(run to t_end = {self.t_end:.4g} s)")
        return plot_profiles([self], h=h, quantities=quantities, title=title, ax=ax)

    def __repr__(self) -> str:
        lim = self.limits()
        return (f"Profile({self.name!r}, duration={self.duration:.4g} s, "
                f"t_end={self.t_end:.4g} s, distance={self.distance:.6g} m, "
                f"peaks: v={lim['max_velocity']:.4g} m/s, a={lim['max_acceleration']:.4g} m/s², "
                f"j={lim['max_jerk']:.4g} m/s³; {self.n_segments} segments)")


# ================================================================ paper profiles
# The paper's Eq. (68)/(69) as literal tables (docs: theory/profiles): (start, end, kind,
# constants). kinds:
#   "sq"   : k t²                      "lin" : v0 + s (t − t0)
#   "cap"  : vmax − k (tb − t)²         "const": vmax
#   "dcap" : vmax − k (t − t0)²         "tail": k (te − t)²
_PAPER_TABLES = {
    "comfort": (0.5, [
        (0.0, 1.2, "sq", ()), (1.2, 2.083, "lin", (0.72, 1.2)),
        (2.083, 3.283, "cap", (2.5, 3.283)), (3.283, 5.283, "const", (2.5,)),
        (5.283, 6.483, "dcap", (2.5, 5.283)), (6.483, 7.366, "lin", (1.78, -1.2)),
        (7.366, 8.566, "tail", (8.566,)), (8.566, 10.0, "const", (0.0,)),
    ]),
    "fast": (0.65, [
        (0.0, 1.154, "sq", ()), (1.154, 2.667, "lin", (0.865, 1.5)),
        (2.667, 3.821, "cap", (4.0, 3.821)), (3.821, 4.746, "const", (4.0,)),
        (4.746, 5.899, "dcap", (4.0, 4.746)), (5.899, 7.412, "lin", (3.135, -1.5)),
        (7.412, 8.566, "tail", (8.566,)), (8.566, 10.0, "const", (0.0,)),
    ]),
}


def _local_coefficients(t0: float, kind: str, k: float, consts: tuple) -> list[float]:
    """Velocity polynomial of one literal segment, expanded exactly in τ = t − t0."""
    if kind == "sq":                       # k t² = k (τ + t0)²
        return [k * t0 * t0, 2 * k * t0, k]
    if kind == "lin":                      # v0 + s (t − t_a), written from its own t_a = t0
        v0, s = consts
        return [v0, s, 0.0]
    if kind == "cap":                      # vmax − k (tb − t)², tb − t = (tb − t0) − τ
        vmax, tb = consts
        d = tb - t0
        return [vmax - k * d * d, 2 * k * d, -k]
    if kind == "dcap":                     # vmax − k (t − ta)², t − ta = τ + (t0 − ta)
        vmax, ta = consts
        d = t0 - ta
        return [vmax - k * d * d, -2 * k * d, -k]
    if kind == "tail":                     # k (te − t)², te − t = (te − t0) − τ
        (te,) = consts
        d = te - t0
        return [k * d * d, -2 * k * d, k]
    if kind == "const":
        return [consts[0], 0.0, 0.0]
    raise AssertionError(kind)  # pragma: no cover


def paper_profile(name: str = "comfort") -> Profile:
    """The paper's reference profile, Eq. (68) ``"comfort"`` or Eq. (69) ``"fast"``, literally.

    The paper's formulas are reproduced term by term, with its rounded constants (docs:
    theory/profiles, The paper's two profiles), so the velocity jumps slightly at some breakpoints
    (comfort: +4e-4 m/s at 2.083 s and −4e-4 m/s at 7.366 s; fast: −6.15e-4 m/s at 1.154 s, ∓1.15e-4
    m/s at 2.667 s and 7.412 s, and −8.84e-4 m/s at 5.899 s, where the deceleration parabola spans
    1.153 s instead of 1.154 s; see :meth:`Profile.velocity_jumps`).
    Acceleration and jerk are the piecewise derivatives; position is the exact integral
    (travel 13.2075 m for comfort, ≈ 18.98 m for fast).

    Parameters
    ----------
    name : {"comfort", "fast"}
        Comfort: p = 0.5, v_max 2.5 m/s, a_max 1.2 m/s², jerk 1.0 m/s³.
        Fast: q = 0.65, v_max 4 m/s, a_max 1.5 m/s², jerk 1.3 m/s³.

    Returns
    -------
    Profile
        ``duration`` = 8.566 s (arrival), ``t_end`` = 10 s (end of the run).

    Examples
    --------
    >>> p = paper_profile("fast")
    >>> float(p.velocity(4.0)), float(p.acceleration(0.5))
    (4.0, 0.65)
    """
    if name not in _PAPER_TABLES:
        raise ValueError(f"name must be one of {list(PAPER_PROFILES)}, got {name!r}")
    k, table = _PAPER_TABLES[name]
    bp = [row[0] for row in table] + [table[-1][1]]
    coeffs = [_local_coefficients(t0, kind, k, consts) for t0, _, kind, consts in table]
    eq = 68 if name == "comfort" else 69
    return Profile(np.array(bp), np.array(coeffs), duration=table[-1][0],
                   name=f"paper {name}", info={"source": f"paper Eq. ({eq})"})


# ===================================================================== S-curves
LIMIT_RANGES = {"distance": ("m", 0.0, 1e4, False), "v_max": ("m/s", 1e-3, 50.0, True),
                "a_max": ("m/s²", 1e-3, 50.0, True), "j_max": ("m/s³", 1e-3, 500.0, True)}
"""Accepted trip and limits, ``{name: (unit, low, high, low included)}``: a travel up to
10 km and limits from 1e-3 to 50 m/s, 50 m/s² and 500 m/s³, far beyond any elevator
(about 20 m/s, 1.5 m/s² for comfort). Extremes such as ``j_max = 1e300`` or
``a_max = 1e-300`` overflow or divide by zero in the closed form and in IPOPT's scaling."""

MAX_PROFILE_SAMPLES = 10_000_000
"""Most samples :meth:`Profile.sample` returns (five arrays of 80 MB each)."""


def _check_limits(distance, v_max, a_max, j_max):
    values = {"distance": distance, "v_max": v_max, "a_max": a_max, "j_max": j_max}
    return tuple(check_range(k, v, LIMIT_RANGES[k][0], LIMIT_RANGES[k][1], LIMIT_RANGES[k][2],
                             low_inclusive=LIMIT_RANGES[k][3]) for k, v in values.items())


def _scurve_times(D: float, V: float, A: float, J: float):
    """Jerk time ``tj``, constant-acceleration time ``ta``, cruise time ``tv`` and regime."""
    if V * J >= A * A:               # a_max reachable on the way to v_max
        tj, ta = A / J, V / A - A / J
    else:
        tj, ta = math.sqrt(V / J), 0.0
    d_acc = V * (2 * tj + ta)         # distance of acceleration + deceleration to/from V
    if D >= d_acc:
        return tj, ta, (D - d_acc) / V, ("i" if ta > 0 or V * J == A * A else "ii")
    # v_max not reached
    if D >= 2 * A ** 3 / (J * J):     # a_max still reached: v² + (A²/J) v − A D = 0
        v = 2 * A * D / (A * A / J + math.sqrt((A * A / J) ** 2 + 4 * A * D))
        return A / J, v / A - A / J, 0.0, "iii"
    return (D / (2 * J)) ** (1 / 3), 0.0, 0.0, "iv"


def scurve_regime(distance: float, v_max: float, a_max: float, j_max: float) -> str:
    """Which limits the minimum-time S-curve reaches.

    Parameters
    ----------
    distance : float
        Travel [m], > 0.
    v_max, a_max, j_max : float
        Limits [m/s], [m/s²], [m/s³], > 0.

    Returns
    -------
    str
        ``"i"`` both v_max and a_max reached, ``"ii"`` a_max not reached, ``"iii"`` v_max not
        reached, ``"iv"`` neither.

    Examples
    --------
    >>> scurve_regime(13.2075, 2.5, 1.2, 1.0), scurve_regime(0.5, 2.5, 1.2, 1.0)
    ('i', 'iv')
    """
    return _scurve_times(*_check_limits(distance, v_max, a_max, j_max))[3]


def min_time(distance: float, v_max: float, a_max: float, j_max: float) -> float:
    """Minimum rest-to-rest travel time [s] under ``|v| ≤ v_max``, ``|a| ≤ a_max``, ``|j| ≤ j_max``.

    Closed form: with ``tj`` the jerk time, ``ta`` the constant-acceleration time and ``tv`` the
    cruise time of :func:`scurve`, ``T = 4 tj + 2 ta + tv``. In regime (i)/(ii) this is
    ``T = D/v_max + v_max/a_max + a_max/j_max`` resp. ``D/v_max + 2 sqrt(v_max/j_max)``;
    in regime (iv) ``T = 4 (D / (2 j_max))^(1/3)``.

    Parameters
    ----------
    distance : float
        Travel [m], in (0, 1e4].
    v_max, a_max, j_max : float
        Limits [m/s], [m/s²], [m/s³], in [1e-3, 50], [1e-3, 50], [1e-3, 500]
        (:data:`LIMIT_RANGES`).

    Returns
    -------
    float
        The minimum time ``T`` [s].

    Examples
    --------
    >>> round(min_time(13.2075, 2.5, 1.2, 1.0), 4)
    8.5663
    """
    tj, ta, tv, _ = _scurve_times(*_check_limits(distance, v_max, a_max, j_max))
    return 4 * tj + 2 * ta + tv


def scurve(distance: float, v_max: float, a_max: float, j_max: float, *,
           t_end: float | None = None) -> Profile:
    """Minimum-time, continuous, 7-segment jerk-limited rest-to-rest profile (closed form).

    Jerk sequence ``+j, 0, −j, 0, −j, 0, +j`` with durations ``tj, ta, tj, tv, tj, ta, tj``;
    segments of zero length (short trips) are dropped. Regimes (see :func:`scurve_regime`):

    (i) both limits reached: ``tj = a/j``, ``ta = v/a − a/j``, ``tv = (D − v(2tj+ta))/v``;
    (ii) a_max not reached (``v j < a²``): ``tj = sqrt(v/j)``, ``ta = 0``;
    (iii) v_max not reached: peak speed ``v_p`` solves ``v_p² + (a²/j) v_p − a D = 0``,
          ``tj = a/j``, ``ta = v_p/a − a/j``, ``tv = 0`` (needs ``D ≥ 2a³/j²``);
    (iv) neither: ``tj = (D/(2j))^(1/3)``, ``ta = tv = 0``.

    Parameters
    ----------
    distance : float
        Travel [m], in (0, 1e4].
    v_max, a_max, j_max : float
        Speed [m/s], acceleration [m/s²] and jerk [m/s³] limits, in [1e-3, 50],
        [1e-3, 50] and [1e-3, 500] (:data:`LIMIT_RANGES`).
    t_end : float, optional
        End of the run [s] (a rest segment is appended); defaults to the arrival time.

    Returns
    -------
    Profile
        ``duration`` = :func:`min_time`; ``info["regime"]`` names the regime.

    Raises
    ------
    ValueError
        Non-positive or non-finite input, naming the argument, its unit and range.

    Examples
    --------
    >>> s = scurve(2.0, 2.5, 1.5, 1.0)
    >>> s.info["regime"], round(float(s.position(s.duration)), 12)
    ('iv', 2.0)
    """
    D, V, A, J = _check_limits(distance, v_max, a_max, j_max)
    tj, ta, tv, regime = _scurve_times(D, V, A, J)
    durations = [tj, ta, tj, tv, tj, ta, tj]
    jerks = [J, 0.0, -J, 0.0, -J, 0.0, J]
    T = 4 * tj + 2 * ta + tv
    return Profile.from_jerk(durations, jerks, t_end=t_end, name="S-curve",
                             min_width=1e-13 * T,
                             info={"regime": regime, "distance": D, "v_max": V, "a_max": A,
                                   "j_max": J})


# ================================================================= ride quality
from elevator_analysis.profiles.ride import RideQuality, ride_quality  # noqa: E402  (re-exported: part of this API)
