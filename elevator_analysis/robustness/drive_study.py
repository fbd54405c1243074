"""The drive as built, studied: every controller on the paper's cases with the
realistic drive, at its default gains and at its fair-tuned point, and each drive effect
alone.

:func:`drive_as_built` runs everything in **one** batched time loop
(:func:`~elevator_analysis.simulation.simulator.compare` over the cases × drives and the
controllers):
the paper's four cases under the ideal drive, each effect of :func:`realistic_drive` alone
(encoder, current-loop lag, computation delay, load weighing) and all together, for the five
controllers at their default gains and, where the shipped Pareto fronts
(:func:`elevator_analysis.robustness.pareto.shipped_fronts`) hold a front for them, at their
fair-tuned point: the point the comparison chooses, by its training values, within the
smallest of the budgets fixed before tuning that holds a point of every front
(:func:`~elevator_analysis.robustness.pareto_effort.shared_budget`). Every run is judged against a
:class:`~elevator_analysis.simulation.spec.Spec` (docs: theory/spec): out of spec when it
diverged or broke a limit. Every sentence it returns is generated from the numbers it
computed.

Examples
--------
>>> out = drive_as_built(h=5e-3, duration=10.0, tuned=False)   # doctest: +SKIP
>>> sorted(out)                                                # doctest: +SKIP
['budget', 'effects', 'h', 'ranking', 'rows', 'sentences', 'spec', 'spec_sentences', 'tuned',
 'untuned']
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.registry import CONTROLLER_NAMES, REGISTRY
from elevator_analysis.simulation.cases import paper_cases
from elevator_analysis.simulation.drive import Drive, realistic_drive
from elevator_analysis.simulation.spec import Spec

__all__ = ["EFFECTS", "STUDY_METRICS", "PAPER_THREE", "drive_effects", "drive_as_built",
           "ranking_sentence", "effect_table", "spec_sentence"]

EFFECTS = ("ideal", "encoder alone", "lag alone", "delay alone", "load weighing alone",
           "all together", "all + observer preset")
"""The drives of the study, in table order (:func:`drive_effects`)."""

STUDY_METRICS = ("rmse", "car_rmse", "torque_variation", "rollback", "stop_error")
"""The metrics of the effects table: rim RMSE [m/s], car RMSE [m/s], torque variation
[N·m], rollback [m] and stop error [m]."""

PAPER_THREE = ("fosmc-obs", "fosmc", "pismc")
"""The paper's controllers: its ranking is FOSMC + observer best on rim RMSE."""


def drive_effects() -> dict[str, Drive]:
    """``{effect: Drive}``: the ideal drive, each effect of :func:`realistic_drive` alone,
    all together (the realistic drive itself), and all together with the observers preset
    from the weighed load (``observer_pre_torque``).

    Examples
    --------
    >>> drive_effects()["delay alone"].delay_samples
    1
    """
    r = realistic_drive()
    return {
        "ideal": Drive(),
        "encoder alone": Drive(encoder_counts_per_rev=r.encoder_counts_per_rev,
                               speed_estimator=r.speed_estimator),
        "lag alone": Drive(torque_time_constant=r.torque_time_constant),
        "delay alone": Drive(delay_samples=r.delay_samples),
        "load weighing alone": Drive(load_weighing_error=r.load_weighing_error),
        "all together": r,
        "all + observer preset": dataclasses.replace(r, observer_pre_torque=True),
    }


def _tuned_controllers(names: Sequence[str]) -> tuple[dict, float | None, list[str]]:
    """The fair-tuned controllers from the shipped fronts, the budget and notes."""
    from elevator_analysis.controllers.fronts import (
        front_information,
        front_point,
        shipped_fronts,
    )
    from elevator_analysis.robustness.pareto_effort import shared_budget

    if not shipped_fronts_path_exists():
        return {}, None, ["the shipped fronts file is absent"]
    fronts = shipped_fronts()
    budget = shared_budget(fronts)          # a file without budgets is refused there
    out, notes = {}, []
    for name in names:
        if name not in fronts.get("controllers", {}):
            notes.append(f"{name}: no front in the shipped fronts file")
            continue
        try:
            gains = dict(front_point(fronts, name, max_torque_variation=budget)["gains"])
        except ValueError:                  # no point of its front within the budget
            notes.append(f"{name}: no front point within {budget:.3g} N·m")
            continue
        # at the information level the front was tuned at
        out[name] = controller(name, information=front_information(fronts, name), **gains)
    return out, budget, notes


def shipped_fronts_path_exists() -> bool:
    """Whether the package ships its Pareto fronts (``data/fronts-paper.json``)."""
    from elevator_analysis.controllers.fronts import shipped_fronts_path

    return shipped_fronts_path().is_file()


def _label(name: str) -> str:
    entry = REGISTRY.get(name)
    return name if entry is None else entry.phrase


def _best(rows: Sequence[Mapping], effect: str, gains: str, names: Sequence[str], case
          ) -> str | None:
    """The controller of ``names`` with the lowest rim RMSE in one case (None if any is
    missing or diverged)."""
    sel = {r["controller"]: r["rmse"] for r in rows
           if r["effect"] == effect and r["gains"] == gains and r["case"] == case}
    if any(n not in sel or not math.isfinite(sel[n]) for n in names):
        return None
    return min(names, key=lambda n: sel[n])


def _ranking(rows, cases, gains: str, names) -> dict[str, dict[str, Any]]:
    """Per drive effect: the rim-RMSE winner of ``names`` in each case."""
    out = {}
    for effect in EFFECTS:
        winners = [_best(rows, effect, gains, names, c) for c in cases]
        if all(w is None for w in winners):
            continue
        out[effect] = {"winners": winners, "fosmc_obs_wins": sum(w == "fosmc-obs"
                                                                 for w in winners)}
    return out


def ranking_sentence(ranking: Mapping[str, Mapping[str, Any]], what: str, n_cases: int
                     ) -> str:
    """One sentence, from the winners, on whether FOSMC + observer keeps the lowest rim
    RMSE with the realistic drive (``"all together"``) where it had it with the ideal one.

    Examples
    --------
    >>> r = {"ideal": {"winners": ["fosmc-obs"] * 4, "fosmc_obs_wins": 4},
    ...      "all together": {"winners": ["fosmc-obs"] * 3 + ["pismc"], "fosmc_obs_wins": 3}}
    >>> print(ranking_sentence(r, "of the paper's controllers", 4))
    ... # doctest: +NORMALIZE_WHITESPACE
    Of the paper's controllers, FOSMC + observer has the lowest rim RMSE in 4 of 4 cases
    with the ideal drive and in 3 of 4 with the realistic drive (the lowest otherwise:
    PISMC): the paper's ranking survives the drive as built only in part.
    """
    if "ideal" not in ranking or "all together" not in ranking:
        return ""
    ideal = ranking["ideal"]["fosmc_obs_wins"]
    real = ranking["all together"]["winners"]
    wins = ranking["all together"]["fosmc_obs_wins"]
    others = sorted({_label(w) for w in real if w not in (None, "fosmc-obs")})
    if ideal < n_cases:
        if wins == n_cases:
            verdict = ("the paper's ranking does not hold here with the ideal drive, yet it "
                       "holds with the drive as built")
        elif wins > ideal:
            verdict = ("the paper's ranking does not hold here; the drive as built moves "
                       "FOSMC + observer up")
        elif wins < ideal:
            verdict = ("the paper's ranking does not hold here; the drive as built moves "
                       "FOSMC + observer down")
        elif wins == 0:
            verdict = "the paper's ranking does not hold here with either drive"
        else:
            verdict = "the paper's ranking holds here only in part, with either drive"
    elif wins == n_cases:
        verdict = "the paper's ranking survives the drive as built"
    elif wins == 0:
        verdict = "the paper's ranking does not survive the drive as built"
    else:
        verdict = "the paper's ranking survives the drive as built only in part"
    lead = what[0].upper() + what[1:]
    tail = f" (the lowest otherwise: {', '.join(others)})" if others else ""
    return (f"{lead}, FOSMC + observer has the lowest rim RMSE in {ideal} of {n_cases} "
            f"cases with the ideal drive and in {wins} of {n_cases} with the realistic drive"
            f"{tail}: {verdict}.")


def spec_sentence(rows: Sequence[Mapping], gains: str, effect: str = "all together",
                  limits: str = "") -> str:
    """One sentence, from the rows, on how many runs of one drive are out of spec, how many
    of them diverged, and which controllers stay in spec in every case.

    Examples
    --------
    >>> rows = [{"effect": "all together", "gains": "default", "controller": c, "case": k,
    ...          "out_of_spec": bad, "diverged": False}
    ...         for c, bad in (("pi", ["rmse"]), ("fosmc-obs", [])) for k in (1, 2)]
    >>> spec_sentence(rows, "default", limits="rim RMSE ≤ 5 mm/s")
    'With the realistic drive at default gains, 2 of 4 runs are out of spec (diverged, or broke one of rim RMSE ≤ 5 mm/s), 0 of them diverged; in spec in every case: FOSMC + observer.'
    """  # noqa: E501
    sel = [r for r in rows if r["gains"] == gains and r["effect"] == effect]
    if not sel:
        return ""
    bad = [r for r in sel if r["out_of_spec"]]
    names = list(dict.fromkeys(r["controller"] for r in sel))
    clean = [n for n in names if not any(r["out_of_spec"] for r in sel
                                         if r["controller"] == n)]
    where = "the realistic drive" if effect == "all together" else f"the drive '{effect}'"
    what = "default gains" if gains == "default" else "the fair-tuned points"
    rule = f" (diverged, or broke one of {limits})" if limits else ""
    return (f"With {where} at {what}, {len(bad)} of {len(sel)} runs are out of spec{rule}, "
            f"{sum(bool(r['diverged']) for r in bad)} of them diverged; in spec in every "
            "case: " + (", ".join(_label(n) for n in clean) if clean else "no controller")
            + ".")


def drive_as_built(*, h: float = 1e-3, duration: float = 10.0, tuned: bool = True,
                   names: Sequence[str] = CONTROLLER_NAMES, params=None, progress=None,
                   limits: Spec | None = None) -> dict[str, Any]:
    """Run the study in one batched time loop and return its rows and sentences.

    Parameters
    ----------
    h : float
        Sample period [s] (the paper's 1 ms by default).
    duration : float
        Simulated time per run [s].
    tuned : bool
        Also run each controller at its fair-tuned point from the shipped fronts.
    names : sequence of str
        The controllers (default all five).
    params : ElevatorParams, optional
        The elevator (nominal by default; the shipped fronts were tuned for the nominal one).
    progress : callable, optional
        ``progress(message)``.
    limits : Spec, optional
        What counts as a run in spec (default ``Spec()``).

    Returns
    -------
    dict
        ``rows``: one per (effect, gains, controller, case) with :data:`STUDY_METRICS`
        (``stop_error`` NaN when the reference has not stopped), ``diverged`` and
        ``out_of_spec`` (the criteria of ``limits`` the run broke); ``effects``: the drives;
        ``tuned``: the tuned controllers and their front points; ``budget``: the
        torque-variation budget [N·m] of the tuned points (None without);
        ``untuned``: notes on controllers without a front; ``ranking``: the rim-RMSE
        winners; ``sentences``: the generated conclusions on the ranking;
        ``spec_sentences``: on the runs out of spec with the realistic drive, default gains
        then fair-tuned; ``spec``: ``limits``; ``h``.
    """
    progress = progress or (lambda message: None)
    limits = Spec() if limits is None else limits
    effects = drive_effects()
    base = paper_cases(h=h, duration=duration, params=params)
    cases = {(effect, k): dataclasses.replace(c, drive=d)
             for effect, d in effects.items() for k, c in base.items()}
    ctrls = {("default", n): controller(n) for n in names}
    budget, notes = None, []
    if tuned:
        tuned_ctrls, budget, notes = _tuned_controllers(names)
        ctrls.update({("tuned", n): c for n, c in tuned_ctrls.items()})
    labels = {f"{g}/{n}": c for (g, n), c in ctrls.items()}
    from elevator_analysis.simulation.simulator import compare

    progress(f"drive as built: {len(cases)} cases x {len(labels)} controllers in one loop")
    res = compare(cases, controllers=labels, on_divergence="mark", ride=False,
                  store_signals=False)
    rows = []
    for ((effect, case), label), r in res.items():
        gains, name = label.split("/", 1)
        rows.append({"effect": effect, "gains": gains, "controller": name, "case": case,
                     **{m: float(r.metrics[m]) for m in STUDY_METRICS},
                     "diverged": bool(r.diverged),
                     "out_of_spec": list(limits.check(r.metrics))})
    case_ids = list(base)
    ranking = {}
    sentences, spec_sentences = [], []
    for gains in ("default", "tuned"):
        if not any(r["gains"] == gains for r in rows):
            continue
        present = [n for n in PAPER_THREE if any(r["gains"] == gains and r["controller"] == n
                                                 for r in rows)]
        everyone = [n for n in names if any(r["gains"] == gains and r["controller"] == n
                                            for r in rows)]
        groups = [("paper", present)]
        if everyone != present:
            groups.append(("all", everyone))
        for scope, group in groups:
            if "fosmc-obs" not in group or len(group) < 2:
                continue
            key = f"{gains}/{scope}"
            ranking[key] = _ranking(rows, case_ids, gains, group)
            who = ", ".join(_label(n) for n in group)
            what = (f"of the paper's controllers ({who})" if scope == "paper"
                    else f"of all {len(group)} controllers ({who})")
            what += (" at default gains" if gains == "default"
                     else " at their fair-tuned points")
            s = ranking_sentence(ranking[key], what, len(case_ids))
            if s:
                sentences.append(s)
        s = spec_sentence(rows, gains, limits=limits.describe())
        if s:
            spec_sentences.append(s)
    tuned_info = {n: {"budget": budget} for (g, n) in ctrls if g == "tuned"}
    return {"rows": rows, "effects": {k: v.to_dict() for k, v in effects.items()},
            "tuned": tuned_info, "budget": budget, "untuned": notes, "ranking": ranking,
            "sentences": sentences, "spec_sentences": spec_sentences,
            "spec": dataclasses.asdict(limits), "h": h}


def effect_table(rows: Sequence[Mapping], gains: str = "default") -> list[dict[str, Any]]:
    """Rows ``{"effect", "controller", <metric>: mean over the cases, "out_of_spec": share
    of the cases out of spec, "diverged": share that diverged}`` of :data:`STUDY_METRICS`
    (``rollback``: the largest over the cases; a metric is NaN when a case diverged or, for
    ``stop_error``, did not stop).

    Examples
    --------
    >>> effect_table([{"effect": "ideal", "gains": "default", "controller": "pi",
    ...                "case": 1, "rmse": 1.0, "car_rmse": 2.0, "torque_variation": 3.0,
    ...                "rollback": 0.0, "stop_error": 1e-3}])[0]["rmse"]
    1.0
    """
    out = []
    keys = list(dict.fromkeys((r["effect"], r["controller"]) for r in rows
                              if r["gains"] == gains))
    for effect, name in keys:
        sel = [r for r in rows if r["gains"] == gains and r["effect"] == effect
               and r["controller"] == name]
        row: dict[str, Any] = {"effect": effect, "controller": name}
        for m in STUDY_METRICS:
            vals = np.array([r[m] for r in sel], dtype=float)
            if m == "rollback":
                row[m] = float(np.max(vals))
            else:
                row[m] = float(np.mean(vals))
        row["out_of_spec"] = float(np.mean([bool(r.get("out_of_spec")) for r in sel]))
        row["diverged"] = float(np.mean([bool(r.get("diverged")) for r in sel]))
        out.append(row)
    return out
