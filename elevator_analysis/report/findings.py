"""The report's opening *Findings* block, and the sentence generators its bullets come from.

Every bullet is contributed by a section: its builder calls
:meth:`~elevator_analysis.report.document.Section.finding` with a sentence that one of the
generators below (or the section's own code) makes from the section's computed results.
:func:`findings_section` collects the bullets of the sections built in this run, in report
order, links each to its section, and says which sections it summarises; a section not
built contributes nothing. Nothing in the block is typed: the generators take numbers and
return the sentence, and every number in a sentence is formatted exactly as the section
shows it, so a reader finds it there (``tests/test_findings.py`` checks both).

To add a section's findings (a new section, say), call ``sec.finding(text)`` in its
``build(ctx)``; nothing here needs to change.

Examples
--------
>>> from elevator_analysis.report.document import Section
>>> sec = Section("model", "The model").finding(model_finding(4.53, 3.91, 5.2, 3.8, 1.27))
>>> findings_section([sec]).id
'summary'
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from elevator_analysis.report.document import Finding, Section

__all__ = ["SUMMARY_ID", "findings_section", "model_finding", "fair_finding", "fronts_caveat",
           "paper_setup_finding", "fixed_time_finding", "premise_finding",
           "profile_finding", "robustness_finding", "dominance_headline"]

SUMMARY_ID = "summary"
"""Anchor of the Findings block (``<section id="summary">``)."""

FLAT_EXPONENT = 0.15
"""A growth exponent below this "levels off" (the fixed-time experiment's own threshold,
:data:`elevator_analysis.verification.fixed_time.FLAT_EXPONENT`, restated here so the
generators stay pure functions of numbers; a test checks the two agree)."""

def _label(name: str) -> str:
    from elevator_analysis.report.fair_text import label

    return label(name)


def _g(x: float, digits: int = 2) -> str:
    """As the fixed-time claims format their numbers (``nan`` for a missing one)."""
    return "nan" if not math.isfinite(x) else f"{x:.{digits}g}"


# ------------------------------------------------------------------ generators
def model_finding(car_mode_hz: float, antiresonance_hz: float, resonance_hz: float,
                  worst_antiresonance_hz: float, max_bandwidth_hz: float) -> str:
    """The headline model numbers [Hz], formatted as the model section shows them.

    Examples
    --------
    >>> model_finding(4.531, 3.9, 5.2, 3.8, 1.27).split(";")[0]
    "The empty car's car-side rope mode at the bottom landing is at **4.53 Hz**"
    """
    return (f"The empty car's car-side rope mode at the bottom landing is at "
            f"**{car_mode_hz:.2f} Hz**; the rim-speed response to the torque has its rope "
            f"anti-resonance at {antiresonance_hz:.2f} Hz and resonance at "
            f"{resonance_hz:.2f} Hz. Over every payload and the whole travel the lowest "
            f"anti-resonance is {worst_antiresonance_hz:.2f} Hz, so a speed loop closed on "
            f"the sheave should stay below **{max_bandwidth_hz:.2f} Hz**.")


def fair_finding(winners: Sequence[Mapping[str, Any]], ours: str = "fosmc-obs") -> str:
    """Per information level and drive, who wins on rim and on car speed at equal effort and
    how robust the rim-speed winner is; and how often the paper's method wins.

    Parameters
    ----------
    winners : sequence of dict
        :func:`~elevator_analysis.report.fair_text.winners_table` (every level, drive and
        budget).
    ours : str
        The paper's method, counted over the level × drive × budget cells.

    Examples
    --------
    >>> rows = [{"level": "paper", "drive": d, "budget": 1e5, "rim": "pi", "car": "pi",
    ...          "rim_out_of_spec_rate": 0.0, "car_out_of_spec_rate": 0.0}
    ...         for d in ("ideal", "realistic")]
    >>> fair_finding(rows).split(": ")[0]
    '**At equal information and equal effort**'
    >>> fair_finding(rows).endswith("lowest rim-speed RMSE in none of the 2 level × drive × budget cells.")
    True
    """  # noqa: E501
    from elevator_analysis.report.fair_text import level_sentence, paper_method_sentence

    cells = [r for r in winners if r["rim"] is not None]
    if not cells:
        return ""
    levels = list(dict.fromkeys(r["level"] for r in winners))
    parts = [level_sentence(winners, lv, d) for lv in levels
             for d in ("ideal", "realistic")]
    return ("**At equal information and equal effort**: " + " ".join(p for p in parts if p)
            + " " + paper_method_sentence(winners, ours))


def fronts_caveat(params, fronts_params: Mapping[str, float] | None = None,
                  source: str | None = None, shown: int = 3, trip=None,
                  fronts_trip: Mapping[str, float] | None = None) -> str:
    """The sentence a fair-comparison bullet ends with when its fronts are not the
    configured elevator's and trip's ("" when they are).

    Parameters
    ----------
    params : ElevatorParams
        The elevator the report analyses.
    fronts_params : mapping, optional
        The :class:`~elevator_analysis.model.params.ElevatorParams` fields of the elevator
        the fronts were tuned on (a fronts file's ``settings["params"]``); ``None`` for a
        file that records none: the nominal elevator.
    source : str, optional
        The configuration file, named in the command to run.
    shown : int
        How many differing fields to name ("and more" after them).
    trip : Trip, optional
        The trips the report analyses (default the paper's).
    fronts_trip : mapping, optional
        The :class:`~elevator_analysis.profiles.trip.Trip` fields the fronts were tuned on
        (``settings["trip"]``); ``None`` for a file that records none: the paper's trip.

    Returns
    -------
    str
        ``""``, or the caveat naming the differing fields (no numbers: every number of a
        bullet must appear in its section) and the command that tunes for the configured
        elevator.

    Examples
    --------
    >>> from elevator_analysis.model.params import ElevatorParams
    >>> fronts_caveat(ElevatorParams())
    ''
    >>> print(fronts_caveat(ElevatorParams(sheave_radius=0.2), source="my.toml"))
     These fronts are the nominal elevator's, not the configured one's (it differs in \
sheave_radius): `elevator-analysis tune --pareto --config my.toml` computes yours.
    """
    import dataclasses

    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.profiles.trip import Trip

    fronts = ElevatorParams(**dict(fronts_params)) if fronts_params else ElevatorParams()
    mine = dataclasses.replace(params, payload=fronts.payload)      # the payload varies
    their_trip = Trip(**dict(fronts_trip)) if fronts_trip else Trip()
    my_trip = Trip() if trip is None else trip
    if mine == fronts and my_trip == their_trip:
        return ""
    diff = [f.name for f in dataclasses.fields(ElevatorParams)
            if getattr(fronts, f.name) != getattr(mine, f.name)]
    if my_trip != their_trip:
        diff.append("the trip")
    named = ", ".join(diff[:shown]) + (" and more" if len(diff) > shown else "")
    nominal = fronts == ElevatorParams() and their_trip.is_paper
    whose = "the nominal elevator's" if nominal else "another elevator's"
    return (f" These fronts are {whose}, not the configured one's (it differs in {named}): "
            f"`elevator-analysis tune --pareto --config {source or 'FILE'}` computes yours.")


def dominance_headline(shares: Mapping[str, Mapping[str, float]]) -> str:
    """The one line under the dominance matrix: which fronts dominate another entirely.

    Parameters
    ----------
    shares : mapping
        ``shares[a][b]``, the share of front ``a``'s points that front ``b`` dominates
        (:func:`~elevator_analysis.robustness.pareto.dominance_shares`).

    Returns
    -------
    str
        One sentence, computed from ``shares``.

    Examples
    --------
    >>> dominance_headline({"a": {"b": 1.0}, "b": {"a": 0.0}})
    "Fronts that dominate all of another's points: b's over a's."
    >>> dominance_headline({"a": {"b": 0.5}, "b": {"a": 0.25}})
    "No front dominates all of another's points; the matrix gives each pair's share."
    """
    whole: dict[str, list[str]] = {}
    for a, row in shares.items():
        for b, share in row.items():
            if share == 1.0:
                whole.setdefault(b, []).append(a)
    if not whole:
        return "No front dominates all of another's points; the matrix gives each pair's share."
    parts = [f"{_label(b)}'s over " + ", ".join(f"{_label(a)}'s" for a in losers)
             for b, losers in whole.items()]
    return "Fronts that dominate all of another's points: " + "; ".join(parts) + "."


def paper_setup_finding(rows: Sequence[Mapping[str, Any]], mae_reductions: Sequence[float],
                        paper_mae_reductions: Sequence[float], ours: str = "fosmc-obs",
                        paper_controllers: Sequence[str] = ("fosmc-obs", "fosmc", "pismc")
                        ) -> str:
    """The paper's setup in one bullet: the ranking among the paper's three controllers
    (:func:`~elevator_analysis.report.fair_text.paper_setup_sentence`), which of the
    toolkit's other controllers beat ``ours`` on rim-speed RMSE, and the range of MAE
    reductions [%], ours beside the paper's, as the comparison section prints them.

    Parameters
    ----------
    rows : sequence of dict
        :func:`~elevator_analysis.simulation.simulator.comparison_rows` (``case``,
        ``controller``, ``mae``, ``rmse``, ``car_rmse``).
    mae_reductions, paper_mae_reductions : sequence of float
        Our and the paper's MAE reductions against FOSMC and PISMC [%].

    Examples
    --------
    >>> rows = [{"case": 1, "controller": n, "mae": m, "rmse": m, "car_rmse": m}
    ...         for n, m in [("fosmc-obs", 1.0), ("fosmc", 2.0), ("pismc", 3.0), ("pi", 0.5)]]
    >>> paper_setup_finding(rows, [50.0, 66.7], [31.65, 89.99]).split(". ")[1]
    "The toolkit's PI, with designed gains too, has a lower rim-speed RMSE in every case"
    """
    from elevator_analysis.report.fair_text import paper_setup_sentence

    three = [r for r in rows if r["controller"] in paper_controllers]
    text = paper_setup_sentence(three, "In the paper's setup (sign switching, designed "
                                       "gains, the paper's three controllers)", ours)
    by = {(r["case"], r["controller"]): r for r in rows}
    cases = list(dict.fromkeys(r["case"] for r in rows))
    extra = [n for n in dict.fromkeys(r["controller"] for r in rows)
             if n not in paper_controllers]
    for o in extra:
        lower = [c for c in cases if (c, o) in by and (c, ours) in by
                 and by[(c, o)]["rmse"] < by[(c, ours)]["rmse"]]
        if lower:
            where = ("in every case" if len(lower) == len(cases) else
                     f"in case{'s' if len(lower) > 1 else ''} "
                     + ", ".join(str(c) for c in lower))
            text += (f" The toolkit's {_label(o)}, with designed gains too, has a lower "
                     f"rim-speed RMSE {where}.")
    if mae_reductions:
        text += (f" Against the paper's two benchmarks (FOSMC and PISMC), {_label(ours)}'s "
                 f"rim-speed MAE is {min(mae_reductions):.1f}–{max(mae_reductions):.1f} % "
                 "lower")
        if paper_mae_reductions:
            text += (f"; the paper reports {min(paper_mae_reductions):.1f}–"
                     f"{max(paper_mae_reductions):.1f} %")
        text += "."
    return text


def fixed_time_finding(reaching_exponent: float, max_reaching_time: float,
                       reaching_bound: float, settling_exponent: float,
                       settling_span: tuple[float, float, float, float] | None,
                       integer_exponent: float | None = None) -> str:
    """What the fixed-time experiment found on the ideal loop.

    Parameters
    ----------
    reaching_exponent, settling_exponent : float
        Growth exponents p of the reaching and the tracking-error settling time
        (time ≈ c·e0^p over the top two decades; nan when undecided).
    max_reaching_time, reaching_bound : float
        The longest measured reaching time and T1 for d = 0 [s].
    settling_span : tuple or None
        ``(e_low [m/s], t_low [s], e_high [m/s], t_high [s])`` of the settling time over the
        top two decades, as the bounds section prints it; None if a point did not settle.
    integer_exponent : float, optional
        p of the integer-order law's settling time (the contrast at α0 = 1).

    Examples
    --------
    >>> fixed_time_finding(0.04, 0.056, 1.63, 0.3, (10, 1.4, 1000, 6.1), 0.03).split(" (")[0]
    'On the ideal loop the **reaching time levels off**'
    """
    def verdict(p, yes, no):
        return "is undecided" if not math.isfinite(p) else (yes if p < FLAT_EXPONENT else no)

    within = math.isfinite(max_reaching_time) and max_reaching_time <= reaching_bound
    text = (f"On the ideal loop the **reaching time {verdict(reaching_exponent, 'levels off', 'keeps growing')}** "  # noqa: E501
            f"(p = {_g(reaching_exponent)}, at most {_g(max_reaching_time)} s, "
            + ("within" if within else "NOT within")
            + f" T1 = {_g(reaching_bound, 3)} s for d = 0), but the **tracking error's "
              f"settling time "
            + verdict(settling_exponent, "levels off", "keeps growing") + "**"
            + (f" as e(0)^{_g(settling_exponent)}" if math.isfinite(settling_exponent) else ""))
    if settling_span is not None:
        e_lo, t_lo, e_hi, t_hi = settling_span
        text += f" (from {_g(t_lo)} s at {e_lo:g} m/s to {_g(t_hi)} s at {e_hi:g} m/s)"
    if math.isfinite(settling_exponent) and settling_exponent >= FLAT_EXPONENT:
        text += ": practical, band-limited convergence, not fixed-time convergence"
    if math.isfinite(settling_exponent) and settling_exponent < FLAT_EXPONENT:
        text = text.replace(", but the **", ", and the **")
    if integer_exponent is not None:
        text += (". The integer-order law's (α0 = 1) settling time "
                 + verdict(integer_exponent, "levels off", "keeps growing")
                 + f" (p = {_g(integer_exponent)})")
    return text + "."


def premise_finding(peak: float, k4: float) -> str:
    """Whether the premise k4 > d_max holds in the physical loop (peak |D̂ − D| [m/s²]
    against the switching gain k4 [m/s²]).

    Examples
    --------
    >>> "above k4 = 0.87 m/s²" in premise_finding(1.01, 0.87)
    True
    """
    holds = peak < k4
    return (f"In the physical loop the observer's residual |D̂ − D| peaks at "
            f"{_g(peak, 3)} m/s², " + ("below" if holds else "above")
            + f" k4 = {_g(k4)} m/s²: the premise k4 > d_max of the fixed-time reaching bound "
            + ("holds" if holds else "**does not hold**") + " there.")


def profile_finding(paper_time: float, candidates: Sequence[tuple[str, float, float]],
                    limit: float) -> str:
    """The best drive profile for the paper's comfort travel.

    Parameters
    ----------
    paper_time : float
        The paper's comfort profile's trip time [s].
    candidates : sequence of (label, trip time [s], max car acceleration [m/s²][, tolerance])
        The drives compared on the elastic car (the profiles section's table), the paper's
        included. The optional tolerance [m/s²] of a drive whose profile a solver planned
        under the limit: how closely the solver's model reproduces the simulated car (0
        without); within it, the limit counts as met, and the sentence says to what
        tolerance.
    limit : float
        Comfort limit on the car's acceleration [m/s²].

    Examples
    --------
    >>> profile_finding(8.566, [("paper", 8.566, 1.2), ("fast", 7.9, 1.7),
    ...                         ("rope-aware", 8.0, 1.49)], 1.5).split(":")[0]
    'The best drive for the comfort travel is **the rope-aware**'
    >>> print(profile_finding(8.566, [("paper", 8.566, 1.2),
    ...                               ("rope-aware", 8.0, 1.501, 0.0012)], 1.5).split(": ")[1])
    8 s, the fastest that keeps the acceleration felt in the car within 1.5 m/s² (1.501 m/s², within the limit to the solver model's accuracy of 0.0012 m/s²), against the paper's 8.566 s.
    """  # noqa: E501
    def tol(c):
        return float(c[3]) if len(c) > 3 else 0.0

    ok = [c for c in candidates if c[2] <= limit + tol(c)]
    if not ok:
        return (f"None of the drives compared keeps the car's acceleration within "
                f"{limit:g} m/s².")
    best = min(ok, key=lambda c: c[1])
    within = (f", within the limit to the solver model's accuracy of {tol(best):.2g} m/s²"
              if best[2] > limit else "")
    text = (f"The best drive for the comfort travel is **the {best[0]}**: {best[1]:.5g} s, the "
            f"fastest that keeps the acceleration felt in the car within {limit:g} m/s² "
            f"({best[2]:.5g} m/s²{within})")
    if best[1] < paper_time:
        text += f", against the paper's {paper_time:.5g} s"
    elif best[1] > paper_time:
        text += f", slower than the paper's {paper_time:.5g} s"
    faster = sorted((c for c in candidates if c[1] < best[1] and c[2] > limit + tol(c)),
                    key=lambda c: c[1])
    if faster:
        text += (". Faster, but above the limit in the car: "
                 + "; ".join(f"the {c[0]} ({c[1]:.5g} s, {c[2]:.5g} m/s²)" for c in faster))
    return text + "."


def robustness_finding(runs: int, out_of_spec: Mapping[str, float],
                       diverged: Mapping[str, float], limits: str, front_runs: int = 0,
                       front_out_of_spec: Mapping[str, float] | None = None,
                       front_diverged: Mapping[str, float] | None = None,
                       front_median_rmse: Mapping[str, float] | None = None) -> str:
    """The Monte Carlo out-of-spec rates, with divergence as their part (fractions of the
    runs, as the tables print them), with the designed gains and at the fair comparison's
    front points.

    Parameters
    ----------
    runs : int
        Runs per controller with the designed gains.
    out_of_spec, diverged : Mapping[str, float]
        ``{controller: share}`` of the runs out of spec and of those that diverged [-].
    limits : str
        The limits of a run in spec, in words (:meth:`~elevator_analysis.simulation.spec.Spec.describe`).
    front_runs : int
        Runs per controller at the front points (0: none).
    front_out_of_spec, front_diverged, front_median_rmse : Mapping[str, float], optional
        The same shares, and the median rim-speed RMSE [m/s], at the front points.

    Examples
    --------
    >>> robustness_finding(200, {"a": 1.0, "b": 1.0}, {"a": 0.0, "b": 0.0}, "rim RMSE ≤ 5 mm/s")
    'Over 200 Monte Carlo elevators per controller, with the designed gains the out-of-spec rate (the share of runs that diverged or broke one of rim RMSE ≤ 5 mm/s) is 1 for every controller, of which diverged 0 for every controller.'
    """  # noqa: E501
    def rates(fr):
        vals = set(fr.values())
        if not vals:
            return "not recorded"
        if len(vals) == 1:
            return f"{next(iter(vals)):.4g} for every controller"
        return ", ".join(f"{fr[n]:.4g} for {_label(n)}" for n in fr)

    def lowest(fr):
        vals = {n: v for n, v in fr.items() if math.isfinite(v)}
        if len(vals) < 2 or len(set(vals.values())) == 1:
            return ""
        least = min(vals.values())
        who = [n for n, v in vals.items() if v == least]
        return (f"; {_label(who[0])} has the lowest out-of-spec rate" if len(who) == 1 else
                "; the lowest out-of-spec rate is shared by "
                + ", ".join(_label(n) for n in who))

    if not out_of_spec:
        return ""
    text = (f"Over {runs} Monte Carlo elevators per controller, with the designed gains the "
            f"out-of-spec rate (the share of runs that diverged or broke one of {limits}) "
            f"is {rates(out_of_spec)}, of which diverged {rates(diverged)}"
            + lowest(out_of_spec))
    if front_runs and front_out_of_spec:
        text += (f". At the fair comparison's front points (the first {front_runs} draws) it "
                 f"is {rates(front_out_of_spec)}, of which diverged "
                 f"{rates(front_diverged or {})}" + lowest(front_out_of_spec))
        med = {n: v for n, v in (front_median_rmse or {}).items() if math.isfinite(v)}
        if med:
            best = min(med, key=med.get)
            who = ("" if text.endswith(f"; {_label(best)} has the lowest out-of-spec rate")
                   else f" {_label(best)} has")
            text += (f", and{who} the lowest median rim-speed RMSE there "
                     f"({med[best]:.4g} m/s)")
    return text + "."


# ------------------------------------------------------------------ the block
def findings_section(sections: Sequence[Section]) -> Section:
    """The Findings block: the ``findings`` of ``sections``, in order, each linked to its
    section.

    Parameters
    ----------
    sections : sequence of Section
        The sections built in this run.

    Returns
    -------
    Section
        Id :data:`SUMMARY_ID`; its ``metrics`` hold ``findings`` (text and section of each
        bullet) and ``sections`` (the ids summarised).
    """
    titles = {s.id: s.title for s in sections}
    short = {k: v.split(":")[0] for k, v in titles.items()}     # the link text
    items: list[Finding] = [f for s in sections for f in s.findings]
    summarised = [s.id for s in sections if s.findings]
    sec = Section(SUMMARY_ID, "Findings")
    if summarised:
        sec.text("The main results of this run, each generated from the section it links "
                 "to. This block summarises: "
                 + ", ".join(f"[{short[s]}](#{s})" for s in summarised) + ".")
        sec.text("\n".join(f"- {f.text} ([{short.get(f.section, f.section)}]"
                           f"(#{f.section}))" for f in items))
    else:
        sec.text("None of the sections built in this run contributes a finding.")
    sec.metrics = {"findings": [f.to_dict() for f in items], "sections": summarised}
    return sec
