r"""The fixed-time experiment: convergence time against the initial error, set against the
bounds.

:func:`fixed_time_experiment` runs the convergence runs of
:mod:`~elevator_analysis.verification.convergence` (the ideal loop, the observer alone, the
physical plant) and returns a :class:`FixedTimeResult`, which sets them against the bounds
of :mod:`~elevator_analysis.verification.bounds` (docs: theory/fixed_time).

The ideal loop runs until every point has settled, and for at least the bound it checks
(``T1 + T``) when one has not: a point is NaN (JSON ``null``) only if it did not settle
within a horizon as long as the bound, and it then counts as a violation.

What holds
    Reaching the surface is an integer-order law, fixed-time under ``k4 > d_max`` (Eq. 62).
    On ``s = 0`` the error obeys ``e = −ρ I^{α0} g(e)``, and for every ``α0 < 1`` it cannot
    vanish in finite time (Shen & Lam, Automatica 50 (2014) 547–551; Muñoz-Vázquez,
    Martínez-Fuentes and Fernández-Anaya, Fractal Fract. 7 (2023) 320): Eq. 55 does not
    apply, and the tracking error converges only practically, into a band. The contrast
    runs the integer-order law itself, ``α0 = 1`` exactly (``"integer-order"``), which has
    the fixed-time sliding phase. The report's sentences on what the results show are
    generated from them (:mod:`elevator_analysis.report.fixed_time_claims`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.verification.bounds import (
    SettlingBounds,
    design_disturbance,
    settling_bounds,
)
from elevator_analysis.verification.convergence import (  # noqa: F401 - re-exported
    DEFAULT_LAWS,
    DWELL_FRACTION,
    MIN_DWELL,
    ConvergenceCurve,
    StepProfile,
    growth_exponent,
    ideal_convergence,
    ideal_design,
    observer_convergence,
    observer_residual,
    physical_convergence,
    settle_time,
)

__all__ = ["FixedTimeResult", "fixed_time_experiment", "FLAT_EXPONENT", "MAX_POINTS",
           "MAX_H", "DEFAULT_LAWS", "ConvergenceCurve", "ideal_convergence",
           "observer_convergence", "physical_convergence", "observer_residual",
           "settle_time", "growth_exponent", "MIN_DWELL", "DWELL_FRACTION", "StepProfile",
           "ideal_design"]


@dataclass
class FixedTimeResult:
    """Everything the fixed-time experiment measured.

    Attributes
    ----------
    bounds : SettlingBounds
        Bounds of the main law with ``d_max = |D|`` of the ideal loop (0 by default).
    design_bounds : SettlingBounds
        Bounds with the design's ``d_max``
        (:func:`~elevator_analysis.verification.bounds.design_disturbance`).
    ideal : dict of ConvergenceCurve
    observer : dict of ConvergenceCurve
    physical : dict of ConvergenceCurve
    settings : dict
        ``horizon`` is the length of the ideal-loop run [s] (it stops once every point has
        settled, and runs to at least the bound it checks when one has not).

    Examples
    --------
    Seconds of simulation, so not run here:

    >>> res = fixed_time_experiment(quick=True)  # doctest: +SKIP
    >>> bool(res.within_bound().all())  # doctest: +SKIP
    True
    """

    bounds: SettlingBounds
    design_bounds: SettlingBounds
    ideal: dict
    observer: dict
    physical: dict
    settings: dict = field(default_factory=dict)

    @property
    def bound(self) -> float:
        """``T1 + T`` [s] of the ideal loop (``T1`` with the ideal loop's ``d_max``)."""
        return self.bounds.total_time

    def __repr__(self) -> str:
        e = np.concatenate([np.ravel(cv.initial_errors) for cv in self.ideal.values()]) \
            if self.ideal else np.zeros(0)
        span = f" {e.min():g}-{e.max():g} m/s" if e.size else ""
        inside = ""
        if "fosmc-obs" in self.ideal:
            ok = self.within_bound("fosmc-obs")
            inside = f", fosmc-obs within it at {int(ok.sum())}/{ok.size} points"
        return (f"FixedTimeResult(ideal loop: {len(self.ideal)} laws, initial errors{span}; "
                f"bound T1 + T = {self.bound:.3g} s{inside}; {len(self.observer)} observers, "
                f"{len(self.physical)} physical-plant controllers)")

    @property
    def horizon(self) -> float:
        """Length of the ideal-loop run [s]."""
        return float(self.ideal["fosmc-obs"].horizon)

    def within_bound(self, label: str = "fosmc-obs") -> np.ndarray:
        """Per point: settled, and no later than :attr:`bound` (an unsettled point is a
        violation: it did not settle within a horizon at least as long as the bound).

        Parameters
        ----------
        label : str
            A law of the ideal loop (a key of ``ideal``).

        Returns
        -------
        numpy.ndarray of bool
            One entry per initial error.
        """
        ts = self.ideal[label].settling_time
        return np.isfinite(ts) & (ts <= self.bound)

    def growth_exponents(self, decades: float = 2.0) -> dict:
        """``{label: {"settling", "reaching"}}``: :func:`growth_exponent` of each law.

        Parameters
        ----------
        decades : float
            How many decades of the largest initial errors the exponent is fitted over.

        Returns
        -------
        dict of str to dict of str to float
            ``{label: {"settling": exponent, "reaching": exponent}}`` [-].
        """
        return {k: {"settling": v.growth_exponent("settling_time", decades),
                    "reaching": v.growth_exponent("reaching_time", decades)}
                for k, v in self.ideal.items()}

    def _points(self, label: str) -> list[dict]:
        pts = self.ideal[label].points()
        for pt, ok in zip(pts, self.within_bound(label), strict=True):
            pt["within_bound"] = bool(ok)
            pt["reaching_within_bound"] = bool(pt["reaching_time"] <= self.bounds.reaching_time)
        return pts

    def to_dict(self) -> dict:
        """JSON form (the ``fixed-time --json`` contract).

        Keys: ``bound`` [s], ``horizon`` [s], ``points`` (the main ideal law, each with
        ``initial_error`` [m/s], ``settling_time`` [s], ``reaching_time`` [s],
        ``within_bound``, ``reaching_within_bound``, ``final_error`` [m/s]),
        ``settling_growth_exponent``, ``reaching_growth_exponent`` (top two decades),
        ``contrast`` (the other laws' points), ``contrast_growth_exponents``, the bounds
        (``reaching_time_bound`` with d = 0, ``design_reaching_time_bound`` with the design
        ``d_max``, ...), ``observer``, ``physical`` and ``settings``.

        Returns
        -------
        dict
            JSON-serialisable.
        """
        ge = self.growth_exponents()
        main = ge["fosmc-obs"]
        return {
            "bound": self.bound,
            "horizon": self.horizon,
            "settling_growth_exponent": main["settling"],
            "reaching_growth_exponent": main["reaching"],
            "all_within_bound": bool(self.within_bound().all()),
            "reaching_time_bound": self.bounds.reaching_time,
            "sliding_time_bound": self.bounds.sliding_time,
            "sliding_time_bound_integer": self.bounds.sliding_time_integer,
            "observer_time_bound": self.bounds.observer_time,
            "design_d_max": self.design_bounds.d_max,
            "design_reaching_time_bound": self.design_bounds.reaching_time,
            "design_bound": self.design_bounds.total_time,
            "points": self._points("fosmc-obs"),
            "contrast": {k: self._points(k) for k in self.ideal if k != "fosmc-obs"},
            "contrast_growth_exponents": {k: v for k, v in ge.items() if k != "fosmc-obs"},
            "observer": {k: v.points() for k, v in self.observer.items()},
            "physical": {k: v.points() for k, v in self.physical.items()},
            "settings": dict(self.settings),
        }

    def to_pandas(self):
        """One row per (law, initial error) of the ideal loop, as a ``pandas.DataFrame``.

        Columns: ``law``, ``initial_error_m_s``, ``settling_time_s``, ``reaching_time_s``,
        ``final_error_m_s``, ``within_bound``; ``attrs`` hold ``bound_s``, ``horizon_s``
        and the growth exponents.

        Returns
        -------
        pandas.DataFrame
            One row per (law, initial error).

        Raises
        ------
        ImportError
            Without pandas: ``pip install pandas``.

        Examples
        --------
        >>> df = fixed_time_experiment(quick=True).to_pandas()     # doctest: +SKIP
        >>> sorted(df["law"].unique())                             # doctest: +SKIP
        ['fosmc-obs', 'integer-order']
        """
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("FixedTimeResult.to_pandas needs pandas: pip install pandas"
                              ) from None
        rows = []
        for label, cv in self.ideal.items():
            wb = self.within_bound(label)
            for i, e in enumerate(cv.initial_errors):
                rows.append({"law": label, "initial_error_m_s": float(e),
                             "settling_time_s": float(cv.settling_time[i]),
                             "reaching_time_s": float(cv.reaching_time[i]),
                             "final_error_m_s": float(cv.final_error[i]),
                             "within_bound": bool(wb[i])})
        df = pd.DataFrame(rows)
        df.attrs.update({"bound_s": self.bound, "horizon_s": self.horizon,
                         "growth_exponents": self.growth_exponents(),
                         "band_m_s": self.settings.get("band")})
        return df

    def plot(self, ax=None):
        """Settling and reaching time against the initial error, with the bounds.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            :func:`elevator_analysis.plots.bounds.plot_convergence_times` (never shown).
        """
        from elevator_analysis.plots.bounds import plot_convergence_times

        return plot_convergence_times(self, ax=ax)


#: Largest number of initial errors of one experiment (sizes are checked before running).
MAX_POINTS = 200
#: The ideal-loop sample period is at most this [s] (the bounds are for the continuous loop).
MAX_H = 1e-3


def _check_h(h: float, e0_max: float, k3: float) -> float:
    """Refuse an ``h`` at which the sampled reaching law is unstable at the largest ``e0``.

    The explicit step of ``ṡ = −k3 |s|^{1/2} s`` is stable while
    ``1.5 h k3 |s|^{1/2} < 2`` (its local gain), and ``s(0) = e0``.
    """
    from elevator_analysis.errors import check_range

    check_range("h", h, "s", 0.0, MAX_H)
    h_max = 2.0 / (1.5 * k3 * math.sqrt(e0_max))
    if not h < h_max:
        raise ValueError(
            f"h = {h:g} s is too coarse for initial errors up to {e0_max:g} m/s: the sampled "
            f"reaching law k3|s|^(1/2)s (k3 = {k3:.4g}) is stable only for "
            f"h < 2/(1.5 k3 sqrt(e0)) = {h_max:.3g} s")
    return float(h)


def fixed_time_experiment(*, initial_errors=None, h: float | None = None,
                          duration: float | None = None, band: float | None = None,
                          observer_errors=None, physical_errors=None,
                          physical_duration: float = 2.0, physical_band: float = 0.05,
                          params: ElevatorParams | None = None, laws: dict | None = None,
                          quick: bool = False, progress=None) -> FixedTimeResult:
    """Run the whole fixed-time experiment (module docstring).

    The ideal loop runs until every point has settled (:data:`MIN_DWELL`), and for at least
    the bound it checks (``T1 + T``) when one has not: a point is ``NaN`` only if it did
    not settle within a horizon at least as long as the bound, and then counts as a
    violation (:meth:`FixedTimeResult.within_bound`).

    Parameters
    ----------
    initial_errors : array_like, optional
        Ideal-loop ``e(0)`` [m/s], at most :data:`MAX_POINTS`; default 13 values over
        1e-3 … 1e3 (6 decades; quick: 6 over 1e-3 … 1e2).
    h : float, optional
        Ideal-loop sample period [s], in (0, 1e-3] and small enough for the sampled
        reaching law at the largest ``e(0)`` (:func:`_check_h`); default 1e-4 (quick 2e-4).
    duration : float, optional
        The longest ideal-loop run [s]; default, and at least, the bound ``T1 + T`` (a
        shorter one is extended to the bound, ``settings["horizon_extended"]``).
    band : float, optional
        Ideal-loop band of ``|e|`` and ``|s|`` [m/s]; default 5e-4 (quick 2e-3).
    observer_errors : array_like, optional
        Initial ``|D̂ − D|`` [m/s²]; default 1e-2 … 1e2.
    physical_errors : array_like, optional
        Speed steps [m/s] for the physical plant; default 0.1 … 5.
    physical_duration : float
        Horizon of the physical runs [s].
    physical_band : float
        Band of the physical runs [m/s] (above the 1 ms chattering band ``≈ k4 h`` of FOSMC
        without observer, 0.04 m/s).
    params : ElevatorParams, optional
        Nominal elevator (nominal by default).
    laws : dict, optional
        See :func:`ideal_convergence`; default the paper law and the integer-order law
        (``"fosmc-obs"``, ``"integer-order"`` of :data:`DEFAULT_LAWS`, α0 = 1).
    quick : bool
        Fewer points and a coarser ``h`` (the defaults above; explicit values win).
    progress : callable, optional
        ``progress(message)``, called once every input has been validated, before the runs.

    Returns
    -------
    FixedTimeResult

    Examples
    --------
    >>> res = fixed_time_experiment(quick=True)                # doctest: +SKIP
    >>> res.to_dict()["points"][0]["within_bound"]             # doctest: +SKIP
    True
    """
    from elevator_analysis.controllers.factory import controller

    p = params or ElevatorParams()
    if quick:
        e0 = np.logspace(-3, 2, 6) if initial_errors is None else initial_errors
        h = 2e-4 if h is None else h
        band = 2e-3 if band is None else band
        d0 = np.logspace(-1, 2, 3) if observer_errors is None else observer_errors
        pe = np.logspace(-1, 0.7, 3) if physical_errors is None else physical_errors
        physical_duration = min(physical_duration, 1.0)
    else:
        e0 = np.logspace(-3, 3, 13) if initial_errors is None else initial_errors
        h = 1e-4 if h is None else h
        band = 5e-4 if band is None else band
        d0 = np.logspace(-2, 2, 9) if observer_errors is None else observer_errors
        pe = np.logspace(-1, 0.7, 6) if physical_errors is None else physical_errors
    if laws is None:
        laws = {k: DEFAULT_LAWS[k] for k in ("fosmc-obs", "integer-order")}
    if "fosmc-obs" not in laws:
        raise ValueError("laws must include 'fosmc-obs', the law whose bound is checked")
    e0, d0, pe = (np.asarray(x, dtype=float) for x in (e0, d0, pe))
    for what, x in (("initial_errors", e0), ("observer_errors", d0),
                    ("physical_errors", pe)):
        if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x) & (x > 0)):
            raise ValueError(f"{what} must be a non-empty list of numbers > 0 (m/s or "
                             f"m/s²), got {x!r}")
        if x.size > MAX_POINTS:
            raise ValueError(f"{what} has {x.size} values; at most {MAX_POINTS}")
    from elevator_analysis.errors import check_range

    check_range("band", band, "m/s", 0.0, 1.0)
    main = controller("fosmc-obs", design=p)
    h = _check_h(h, float(e0.max()), float(main.gains.reaching_gain))
    b0 = settling_bounds(main, 0.0)
    bound = b0.total_time
    if duration is not None:
        check_range("duration", duration, "s", 0.0, 3600.0)
    horizon = bound if duration is None else max(float(duration), bound)
    if horizon / h > 5e7:
        raise ValueError(f"duration / h = {horizon / h:.3g} samples; at most 5e7")
    if progress is not None:
        progress(f"fixed-time experiment: ideal loop ({e0.size} points up to {e0.max():g} m/s, "
                 f"h = {h:g} s, at most {horizon:.3g} s), observer, physical plant")
    ideal = ideal_convergence(e0, laws=laws, h=h, duration=horizon, band=band, params=p,
                              until_settled=True)
    obs = observer_convergence(d0, h=h, duration=1.0, band=band, params=p)
    phys = physical_convergence(pe, h=1e-3, duration=physical_duration,
                                band=physical_band, params=p)
    dd = design_disturbance("fosmc-obs", p, main.observer.gains)
    return FixedTimeResult(
        b0, settling_bounds(main, dd["d_max"]), ideal, obs, phys,
        {"h": h, "duration": horizon, "horizon": ideal["fosmc-obs"].horizon,
         "requested_duration": duration, "horizon_extended": bool(
             duration is not None and duration < bound),
         "band": band, "min_dwell": MIN_DWELL, "dwell_fraction": DWELL_FRACTION,
         "physical_h": 1e-3, "physical_band": physical_band,
         "physical_duration": physical_duration, "observer_duration": 1.0,
         "quick": quick, "ideal_design": "J, H / 1000 (unsaturated equivalent)",
         "design_d_max": dd["d_max"], "laws": list(laws),
         "law_overrides": {k: dict(v[1]) for k, v in laws.items()}})


#: A growth exponent below this counts as "levels off": over the two decades of the fit the
#: time grows by less than 100^0.15 ≈ 2× while the initial error grows 100×.
FLAT_EXPONENT = 0.15
