"""The sentences on what the fixed-time experiment shows, each generated from its numbers
(:class:`~elevator_analysis.verification.fixed_time.FixedTimeResult`; docs:
theory/fixed_time).

Used verbatim by the report's bounds section, the ``fixed-time`` command's text output and
the README's paragraph between the ``fixed-time-claims`` markers (a test regenerates it).
"""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis.verification.fixed_time import FLAT_EXPONENT, FixedTimeResult

__all__ = ["convergence_claims"]


def _levels_off(p: float) -> bool | None:
    return None if not math.isfinite(p) else bool(p < FLAT_EXPONENT)


def _g(x: float, digits: int = 2) -> str:
    """A number to ``digits`` significant digits (``nan`` for a missing one)."""
    return "nan" if not math.isfinite(x) else f"{x:.{digits}g}"


def _law_alpha0(result: FixedTimeResult, label: str) -> str:
    """α0 of a law of the experiment (its override, else the designed one)."""
    laws = result.settings.get("law_overrides", {})
    a0 = laws.get(label, {}).get("surface_order", result.bounds.gains["alpha0"])
    return f"{float(a0):g}"


def convergence_claims(result: FixedTimeResult, residual: dict | None = None) -> str:
    """The sentences about convergence, each generated from ``result`` (and ``residual``).

    Used verbatim by the report's bounds section, the ``fixed-time`` text output and the
    README's paragraph between the ``fixed-time-claims`` markers (a test regenerates it).

    Parameters
    ----------
    result : FixedTimeResult
    residual : dict, optional
        :func:`~elevator_analysis.verification.convergence.observer_residual`: adds the
        sentence on the premise ``k4 > d_max`` in the physical loop.

    Returns
    -------
    str
        Markdown, one bullet per claim.

    Examples
    --------
    >>> text = convergence_claims(fixed_time_experiment(quick=True))   # doctest: +SKIP
    >>> "growth exponent" in text                                      # doctest: +SKIP
    True
    """
    b0, bd = result.bounds, result.design_bounds
    main = result.ideal["fosmc-obs"]
    e0 = main.initial_errors
    ge = result.growth_exponents()
    band = result.settings.get("band", math.nan)
    wb = result.within_bound()
    lines = []
    tr = main.reaching_time
    p_r = ge["fosmc-obs"]["reaching"]
    flat_r = _levels_off(p_r)
    reach_in = bool(np.all(np.isfinite(tr) & (tr <= b0.reaching_time)))
    lines.append(
        f"- **Reaching the surface** (|s| ≤ {band:g} m/s, ideal loop, D = 0): over "
        f"e(0) = {e0.min():g} … {e0.max():g} m/s the reaching time "
        + {True: "levels off", False: "keeps growing", None: "is undecided"}[flat_r]
        + f" (growth exponent p = {_g(p_r)} over the top two decades) at no more than "
        f"{_g(float(np.nanmax(tr)))} s, "
        + ("within" if reach_in else "NOT within")
        + f" T1 = {_g(b0.reaching_time, 3)} s (Eq. 62 with d = 0). With the design "
        f"d_max = {_g(bd.d_max, 3)} m/s² the bound is T1 = {_g(bd.reaching_time, 3)} s. "
        + ("The measured times are consistent with fixed-time reaching, which Eq. 62 proves "
           "under its premise k4 > d_max." if flat_r and reach_in else
           "The measured times are not consistent with fixed-time reaching."))
    ts = main.settling_time
    p_s = ge["fosmc-obs"]["settling"]
    flat_s = _levels_off(p_s)
    fin = np.isfinite(ts)
    span = (f"from {_g(float(np.nanmin(ts[e0 >= e0.max() / 100])))} s at "
            f"e(0) = {e0[e0 >= e0.max() / 100].min():g} m/s to {_g(float(ts[-1]))} s at "
            f"{e0[-1]:g} m/s" if fin[-1] and fin[e0 >= e0.max() / 100].all() else
            "with points that did not settle")
    n_out = int((~wb).sum())
    lines.append(
        f"- **The tracking error** (|e| ≤ {band:g} m/s, fractional surface α0 = "
        f"{_g(b0.gains['alpha0'])}): its settling time "
        + ({True: "levels off", False: "keeps growing with e(0)", None: "is undecided"}[
            flat_s])
        + f", as e(0)^{_g(p_s)} over the top two decades ({span}). "
        + ("This is practical, band-limited convergence, not fixed-time convergence. "
           if flat_s is False else "")
        + (f"Every point settled within T1 + T = {_g(result.bound, 3)} s (d = 0), but this "
           "bound rests on Eq. 55, which does not apply to the fractional surface."
           if n_out == 0 else
           f"{n_out} of {e0.size} points did not settle within T1 + T = "
           f"{_g(result.bound, 3)} s (d = 0): violations."))
    integer = result.ideal.get("integer-order")
    if integer is not None:
        p_i = ge["integer-order"]["settling"]
        flat_i = _levels_off(p_i)
        a0 = _law_alpha0(result, "integer-order")
        what = ("the integer-order law, for which Eq. 55 is proved; the nonexistence "
                "theorem applies to every α0 < 1, however close to 1"
                if float(a0) == 1.0 else
                "below 1, so the nonexistence theorem applies to it too; the integer-order "
                "law Eq. 55 is proved for is α0 = 1")
        lines.append(
            f"- **The contrast at α0 = {a0}** ({what}): its settling time "
            + {True: "levels off", False: "keeps growing", None: "is undecided"}[flat_i]
            + f" (p = {_g(p_i)}) at no more than "
            f"{_g(float(np.nanmax(integer.settling_time)))} s"
            + (", as a fixed-time sliding phase should." if flat_i and float(a0) == 1.0
               else "."))
    if residual is not None:
        holds = residual["premise_holds"]
        lines.append(
            f"- **The physical loop** (paper cases 1–4, after the first "
            f"{residual['skip']:g} s): the residual |D̂ − D| peaks at "
            f"{_g(residual['peak'], 3)} m/s², "
            + ("below" if holds else "above")
            + f" k4 = {_g(residual['k4'])} m/s², so the premise k4 > d_max of the reaching "
            "bound " + ("holds" if holds else "does not hold") + " there.")
    return "\n".join(lines)
