"""The fair comparison that leads the report's "comparison" section (docs: theory/laws,
equal freedoms).

Every controller tuned to its best by the same rule (:mod:`elevator_analysis.robustness.pareto`),
compared as Pareto fronts of held-out rim-speed RMSE against torque total variation: the
search-space table, the best point of each within a few torque-variation budgets, the
hypervolumes, the share of each front dominated by each other, and the log-log figure. It
reads the fronts shipped with the package
(:func:`elevator_analysis.robustness.pareto.shipped_fronts`)
and never reruns the tuning, so it costs well under a second. Every sentence that says who
wins is generated from those numbers.
"""

from __future__ import annotations

import math

from elevator_analysis.plots.pareto import plot_fronts
from elevator_analysis.report.fair_text import equal_effort_sentence, hypervolume_sentence
from elevator_analysis.report.findings import dominance_headline
from elevator_analysis.robustness.pareto import (
    SEARCH_FACTOR,
    dominance_shares,
    effort_budgets,
    equal_effort_table,
    hypervolumes,
    search_space_table,
    shipped_fronts,
)

__all__ = ["add_fair_comparison"]


class _Share(float):
    """A share in [0, 1], shown on the page as a percentage (the CSV keeps the fraction)."""

    def __format__(self, spec: str) -> str:
        return f"{100 * float(self):.0f} %" if self == self else "–"


def add_fair_comparison(ctx, sec) -> dict:
    """Append the fair comparison to section ``sec``; returns its metrics.

    Parameters
    ----------
    ctx : ReportContext
        Uses ``params`` (the shipped fronts are for the nominal elevator; another elevator
        gets a note).
    sec : Section

    Returns
    -------
    dict
        ``{"budgets", "equal_effort", "hypervolume", "reference_point", "dominance",
        "settings"}``.
    """
    from elevator_analysis.model.params import ElevatorParams

    fronts = shipped_fronts()
    st = fronts.get("settings", {})
    names = list(fronts["controllers"])
    sec.text(
        "### The fair comparison: every controller at its best, at equal effort\n"
        "Each controller is tuned by the same rule (pymoo's NSGA-II, seed "
        f"{st.get('seed')}, {st.get('budget')} evaluations each; every loop gain "
        f"log-uniform within {SEARCH_FACTOR:g}× its designed value, the boundary layer φ "
        "from sign switching to a soft layer) for two objectives at once, the mean rim-speed "
        "RMSE and the mean torque total variation over training cases with speed noise, "
        "starting at brake release. Every point of each Pareto front is then run on "
        f"held-out cases ({', '.join(st.get('heldout', []))}). The fronts ship with the "
        f"package (code revision {st.get('revision', 'unknown')}); "
        "`elevator-analysis tune --pareto` recomputes them."
        + ("" if ctx.params == ElevatorParams() else
           " *They were computed for the nominal elevator, not the configured one.*"))
    skipped = st.get("skipped", [])
    sec.table("comparison_search_space",
              ["controller", "gain", "symbol", "unit", "designed", "search range"],
              [[r["controller"], r["gain"], r["symbol"], r["unit"],
                "" if not math.isfinite(r["designed"]) else r["designed"], r["range"]]
               for r in search_space_table()],
              "The search space, one rule for every controller"
              " (elevator_analysis.robustness.pareto)."
              + (f" Skipped by the code that made the fronts: {'; '.join(skipped)}."
                 if skipped else ""))
    budgets = effort_budgets(fronts)
    rows = equal_effort_table(fronts, budgets)
    sec.table("comparison_equal_effort",
              ["torque-variation budget [N·m]", "controller", "front point",
               "held-out RMSE [m/s]", "held-out car RMSE [m/s]",
               "held-out torque variation [N·m]"],
              [[r["budget"], r["controller"], "" if r["point"] is None else r["point"],
                r["held_out_rmse"], r["held_out_car_rmse"], r["held_out_torque_variation"]]
               for r in rows],
              "Each controller's best held-out point within the budget: the smallest budget "
              "at which every controller has a point, and 2× and 5× that.")
    hv, ref = hypervolumes(fronts)
    shares = dominance_shares(fronts)
    sec.table("comparison_dominance",
              ["points of the front of", *[f"dominated by {b}" for b in names],
               "hypervolume [decades²]"],
              [[a, *["" if a == b else _Share(shares[a][b]) for b in names], hv[a]]
               for a in names],
              "Dominance: row A, column B is the share of A's held-out points that some "
              "held-out point of B dominates (no worse in RMSE and in torque variation, "
              "better in one). Last column: the hypervolume of A's held-out points in "
              f"(log10 RMSE, log10 torque variation), reference point ({10 ** ref[0]:.3g} m/s,"
              f" {10 ** ref[1]:.3g} N·m) for all.", float_format="{:.3g}")
    sec.figure("comparison_fronts", plot_fronts(fronts, budgets=budgets),
               "Pareto fronts: held-out rim-speed RMSE against held-out torque total "
               "variation (markers), training front (thin lines); dotted: the budgets.")
    lines = [equal_effort_sentence([r for r in rows if r["budget"] == b]) for b in budgets]
    lines.append(hypervolume_sentence(hv, ref))
    lines.append(dominance_headline(shares))
    sec.text("\n".join(f"- {s}" for s in lines if s))
    return {"budgets": budgets, "equal_effort": rows, "hypervolume": hv,
            "reference_point": list(ref), "dominance": shares,
            "settings": {k: st.get(k) for k in ("seed", "budget", "population", "h",
                                                  "duration", "revision", "heldout")}}
