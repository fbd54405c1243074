"""The fair comparison that leads the report's "comparison" section (docs: theory/laws,
the fair comparison).

Every controller tuned to its best by the same rule (:mod:`elevator_analysis.robustness.pareto`)
at each information level, on the drive as built over drawn elevators, compared within
torque-variation budgets fixed before tuning: the opening table of level × drive × budget →
the best controller by rim and by car RMSE, then per level the points chosen within each
budget (by their training values) with what they do held out on the ideal and the realistic
drive, their Monte Carlo out-of-spec rate and loop margins, the rim- and car-speed fronts,
the hypervolumes and the dominance shares. It reads the fronts shipped with the package
(:func:`elevator_analysis.controllers.fronts.shipped_fronts`) and never reruns the tuning.
Every sentence that says who wins is generated from those numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from elevator_analysis.controllers.fronts import SHIPPED_LEVELS, shipped_fronts
from elevator_analysis.plots import legend_outside, new_figure
from elevator_analysis.plots.pareto import plot_fronts
from elevator_analysis.report.fair_text import (
    DRIVES,
    MODULUS_MARGIN_FLAG,
    boundary_layer_sentence,
    empty_fronts_sentence,
    equal_effort_sentence,
    hypervolume_sentence,
    label,
    level_sentence,
    margins_sentence,
    paper_method_sentence,
    seed_check_sentence,
    winners_table,
)
from elevator_analysis.report.findings import dominance_headline
from elevator_analysis.robustness.pareto import (
    SEARCH_FACTOR,
    dominance_shares,
    effort_budgets,
    equal_effort_table,
    hypervolumes,
    search_space_table,
)

__all__ = ["add_fair_comparison", "shipped_levels", "report_levels"]


class _Share(float):
    """A share in [0, 1], shown on the page as a percentage (the CSV keeps the fraction)."""

    def __format__(self, spec: str) -> str:
        return f"{100 * float(self):.0f} %" if self == self else "–"


def shipped_levels() -> dict:
    """``{level: shipped_fronts(level)}`` of every level whose fronts ship."""
    return {lv: shipped_fronts(lv) for lv in SHIPPED_LEVELS}


def report_levels(ctx) -> dict:
    """The fronts the report compares, ``{level: fronts}``: the configuration's
    ``[report] fronts`` (:func:`~elevator_analysis.controllers.fronts.fronts_by_level`),
    else the shipped ones."""
    from elevator_analysis.controllers.fronts import fronts_by_level

    path = (ctx.config.get("report") or {}).get("fronts")
    return shipped_levels() if path is None else fronts_by_level(path)


def _margin_cells(m) -> list:
    if not isinstance(m, Mapping) or m.get("modulus_margin") is None:
        return [math.nan, math.nan, math.nan, ""]

    def num(k):                    # null: no crossing (an infinite margin)
        return math.inf if m.get(k) is None else float(m[k])

    mm = float(m["modulus_margin"])
    return [num("gain_margin"), num("phase_margin"), mm,
            f"below {MODULUS_MARGIN_FLAG:g}" if mm < MODULUS_MARGIN_FLAG else ""]


def _level(sec, level: str, fronts, *, folded: bool = False) -> dict:
    """One level's tables, figure and sentences; ``folded`` folds its figure and sentences
    on the page (the winners table above already names every level's best)."""
    names = list(fronts["controllers"])
    budgets = effort_budgets(fronts)
    rows = equal_effort_table(fronts, budgets)
    sec.text(f"#### Information level `{level}`")
    sec.table(f"comparison_equal_effort_{level}",
              ["budget [N·m]", "controller", "front point", "φ [m/s]", "training RMSE [m/s]",
               "training torque variation [N·m]", "held-out RMSE, ideal [m/s]",
               "held-out car RMSE, ideal [m/s]", "held-out RMSE, realistic [m/s]",
               "held-out car RMSE, realistic [m/s]", "Monte Carlo out of spec [-]",
               "gain margin [-]", "phase margin [°]", "modulus margin [-]", "flag"],
              [[r["budget"], r["controller"], "" if r["point"] is None else r["point"],
                r["boundary_layer"], r["rmse"], r["torque_variation"], r["held_out_rmse"],
                r["held_out_car_rmse"], r["held_out_realistic_rmse"],
                r["held_out_realistic_car_rmse"], _Share(r["out_of_spec_rate"]),
                *_margin_cells(r["margins"])] for r in rows],
              f"Level `{level}`: each controller's point chosen within each budget by its "
              "training values (lowest training rim RMSE within the training torque "
              "variation), and what it does held out on the ideal and on the realistic drive "
              "(reported, never used to choose); its out-of-spec rate over the Monte Carlo "
              "elevators; the worst loop margins of the linear points (python-control, the "
              f"coupled model), a modulus margin below {MODULUS_MARGIN_FLAG:g} flagged. A "
              "controller without a point within a budget has none in spec there.",
              float_format="{:.3g}")
    fig, axes = new_figure(1, 2, figsize=(11.0, 4.4))
    for ax, metric in zip(axes, ("rmse", "car_rmse"), strict=True):
        plot_fronts(fronts, budgets=budgets, metric=metric, ax=ax,
                    title=f"{'rim' if metric == 'rmse' else 'car'} speed, level {level}")
        if ax.get_legend() is not None:          # one legend for both panels, outside
            ax.get_legend().remove()
    legend_outside(fig, where="right upper", title="held out, ideal drive (markers);\n"
                   "training (thin)", title_fontsize=8)
    sec.figure(f"comparison_fronts_{level}", fig,
               f"Level `{level}`: held-out rim-speed (left) and car-speed (right) RMSE on the "
               "ideal drive (markers) and the training front (thin lines) against the "
               "training torque variation; dotted: the budgets.", fold=folded)
    hv, ref = hypervolumes(fronts)
    shares = dominance_shares(fronts)
    sec.table(f"comparison_dominance_{level}",
              ["points of the front of", *[f"dominated by {b}" for b in names],
               "hypervolume [decades²]"],
              [[a, *["" if a == b else _Share(shares[a][b]) for b in names], hv[a]]
               for a in names],
              f"Level `{level}`, dominance: row A, column B is the share of A's held-out "
              "points (ideal drive) that some held-out point of B dominates (no worse in RMSE "
              "and in torque variation, better in one). Last column: the hypervolume of A's "
              "held-out points in (log10 RMSE, log10 torque variation), reference point "
              f"({_ref(ref)}) for all.", float_format="{:.3g}", fold=True)
    per_budget = []
    for b in budgets:
        at = [r for r in rows if r["budget"] == b]
        for drive in DRIVES:
            per_budget += [equal_effort_sentence(at, "rmse", drive),
                           equal_effort_sentence(at, "car_rmse", drive)]
    sec.text("\n".join(f"- {s}" for s in per_budget if s),
             fold=f"Level {level}: who is best within each budget, on rim and car speed, "
                  "on each drive")
    lines = [boundary_layer_sentence(rows), margins_sentence(rows),
             hypervolume_sentence(hv, ref), dominance_headline(shares)]
    sec.text("\n".join(f"- {s}" for s in lines if s),
             fold=f"Level {level}: boundary layers, margins, hypervolume and dominance"
             if folded else "")
    st = fronts.get("settings", {})
    return {"budgets": budgets, "equal_effort": rows, "hypervolume": hv,
            "reference_point": list(ref), "dominance": shares,
            "settings": {k: st.get(k) for k in ("seed", "budget", "population", "h",
                                                  "duration", "revision", "heldout",
                                                  "information", "budgets")}}


def _ref(ref) -> str:
    if not all(math.isfinite(x) for x in ref):
        return "none: no held-out point"
    return f"{10 ** ref[0]:.3g} m/s, {10 ** ref[1]:.3g} N·m"


def _seed_check(sec, levels) -> None:
    """The shipped tuning run again with another seed: how far the chosen points move."""
    from elevator_analysis.controllers.fronts import shipped_seed_check
    from elevator_analysis.robustness.pareto_effort import seed_spread

    check = {lv: shipped_seed_check(lv) for lv in levels}
    seed = next(iter(check.values()))["settings"].get("seed")
    sec.text("- " + seed_check_sentence(levels, check))
    sec.table("comparison_seed_check",
              ["level", "budget [N·m]", "controller", "training RMSE [m/s]",
               f"training RMSE, seed {seed} [m/s]", "change [-]"],
              [[r["level"], r["budget"], r["controller"], r["rmse"], r["other_rmse"],
                r["change"]] for r in seed_spread(levels, check)],
              f"The point each controller chose within each budget, with the shipped seed and "
              f"with seed {seed} (the same tuning otherwise; studies/seed_check.py): its "
              "training rim-speed RMSE and the relative change. Empty: no point within the "
              "budget with that seed.", float_format="{:.3g}", fold=True)


def add_fair_comparison(ctx, sec) -> dict:
    """Append the fair comparison to section ``sec``; returns its metrics.

    Parameters
    ----------
    ctx : ReportContext
        Uses ``params``, ``trip`` and the configuration's ``[report] fronts`` (default the
        shipped fronts, the nominal elevator's; fronts of another elevator or trip than
        the configured one get a note).
    sec : Section

    Returns
    -------
    dict
        ``{"winners", "levels": {level: {"budgets", "equal_effort", "hypervolume",
        "reference_point", "dominance", "settings"}}, "labels", "settings"}`` (the last the
        settings the levels share).
    """
    from elevator_analysis.report.findings import fronts_caveat

    levels = report_levels(ctx)
    first = next(iter(levels))
    st = levels[first].get("settings", {})
    path = (ctx.config.get("report") or {}).get("fronts")
    where = ("The fronts ship with the package" if path is None else
             f"The fronts are read from {path}")
    other = fronts_caveat(ctx.params, st.get("params"), trip=ctx.trip,
                          fronts_trip=st.get("trip"))
    train = st.get("training", {})
    spec = st.get("spec", {})
    win = winners_table(levels)
    sec.text(
        "### The fair comparison: every controller at its best, at equal information and "
        "equal effort\n"
        "At each information level every controller gets the same knowledge of the elevator "
        "and the same feed-forward, and is tuned by the same rule (pymoo's NSGA-II, seed "
        f"{st.get('seed')}, {st.get('budget')} evaluations each; every loop gain "
        f"log-uniform within {SEARCH_FACTOR:g}× its designed value, the boundary layer φ "
        "from sign switching to a soft layer) for two objectives at once, the mean rim-speed "
        "RMSE and the mean torque total variation over "
        f"{len(train.get('runs', []))} elevators drawn from the uncertainty on the drive as "
        f"built ({train.get('drive', 'realistic drive')}), the same draws and noise for "
        "every controller and candidate. A candidate is infeasible if any of those runs is "
        f"out of spec ({spec.get('text', 'ea.Spec()')}), or goes out of spec with one more "
        "sample of delay or with rope stiffness and sheave inertia at the corners of their "
        "ranges. The torque-variation budgets are fixed before tuning ("
        f"{st.get('budget_rule', 'settings budgets')}); within each, each controller's point "
        "is the one with the lowest training RMSE, then run on held-out cases on the ideal "
        f"and on the realistic drive and on {st.get('monte_carlo', {}).get('runs', '?')} fresh "
        f"Monte Carlo elevators. {where} (code revision "
        f"{st.get('revision', 'unknown')}); `elevator-analysis tune --pareto --information "
        "all` recomputes them."
        + ("" if not other else
           " *They were computed for another elevator or trip than the configured one.*"))
    sec.table("comparison_winners",
              ["level", "drive", "budget [N·m]", "best by rim RMSE", "rim RMSE [m/s]",
               "its Monte Carlo out of spec [-]", "best by car RMSE", "car RMSE [m/s]"],
              [[r["level"], r["drive"], r["budget"], "—" if r["rim"] is None else r["rim"],
                r["rim_rmse"], _Share(r["rim_out_of_spec_rate"]),
                "—" if r["car"] is None else r["car"], r["car_rmse"]] for r in win],
              "Level × drive × budget: the controller with the lowest held-out rim-speed and "
              "car-speed RMSE among the points chosen within the budget by their training "
              "values.", float_format="{:.3g}")
    sec.text("\n".join(f"- {s}" for s in [*(level_sentence(win, lv, d) for lv in levels
                                            for d in DRIVES), paper_method_sentence(win),
                                          empty_fronts_sentence(levels)]
                       if s))
    if path is None:
        _seed_check(sec, levels)
    skipped = st.get("skipped", [])
    sec.table("comparison_search_space",
              ["controller", "gain", "symbol", "unit", "designed", "search range"],
              [[r["controller"], r["gain"], r["symbol"], r["unit"],
                "" if not math.isfinite(r["designed"]) else r["designed"], r["range"]]
               for r in search_space_table()],
              "The search space, one rule for every controller"
              " (elevator_analysis.robustness.pareto)."
              + (f" Skipped by the code that made the fronts: {'; '.join(skipped)}."
                 if skipped else ""), fold=True)
    out = {lv: _level(sec, lv, fr, folded=lv != first) for lv, fr in levels.items()}
    return {"winners": win, "levels": out,
            "labels": {n: label(n) for n in levels[first]["controllers"]},
            "settings": {k: st.get(k) for k in ("seed", "budget", "population", "h",
                                                  "duration", "revision", "params",
                                                  "trip")}}
