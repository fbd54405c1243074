"""The sentences and Markdown of the fair comparison, generated from the fronts' numbers.

Every sentence that says who wins is computed from the rows it is given. The report's
comparison section, its Findings block, the README blocks and the command line use them.

Examples
--------
>>> label("fosmc-obs")
'FOSMC + observer'
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from elevator_analysis.controllers import registry
from elevator_analysis.robustness.pareto_effort import (
    dominance_shares,
    equal_effort_table,
    hypervolumes,
)
from elevator_analysis.robustness.pareto_space import search_space_table

__all__ = ["label", "equal_effort_sentence", "dominance_sentence", "hypervolume_sentence",
           "fair_comparison_markdown", "paper_setup_sentence", "search_space_markdown"]


def label(name: str) -> str:
    """The controller's phrase in sentences (its registry entry's ``phrase``), or ``name``."""
    entry = registry.REGISTRY.get(name)
    return name if entry is None else entry.phrase


def equal_effort_sentence(rows: Sequence[Mapping[str, Any]]) -> str:
    """Who has the lowest held-out rim RMSE at one budget, and by how much (computed).

    Parameters
    ----------
    rows : sequence of dict
        The rows of :func:`equal_effort_table` for one budget.

    Examples
    --------
    >>> s = equal_effort_sentence([
    ...     {"budget": 1e6, "controller": "a", "held_out_rmse": 1e-3},
    ...     {"budget": 1e6, "controller": "b", "held_out_rmse": 2e-3}])
    >>> s.startswith("Within 1e+06 N·m, a has the lowest"), "50.0 % below" in s
    (True, True)
    """
    ok = sorted((r for r in rows if math.isfinite(r["held_out_rmse"])),
                key=lambda r: r["held_out_rmse"])
    if not rows:
        return ""
    b = rows[0]["budget"]
    missing = [label(r["controller"]) for r in rows if not math.isfinite(r["held_out_rmse"])]
    tail = (f" {', '.join(missing)} has no point within it." if missing else "")
    if not ok:
        return f"Within {b:.3g} N·m, no controller has a held-out point.{tail}"
    first = ok[0]
    if len(ok) == 1:
        return (f"Within {b:.3g} N·m, only {label(first['controller'])} has a point "
                f"({first['held_out_rmse']:.3g} m/s).{tail}")
    second = ok[1]
    gap = 100.0 * (second["held_out_rmse"] - first["held_out_rmse"]) / second["held_out_rmse"]
    if gap < 0.05:
        return (f"Within {b:.3g} N·m, {label(first['controller'])} and "
                f"{label(second['controller'])} tie on held-out rim-speed RMSE "
                f"({first['held_out_rmse']:.3g} m/s).{tail}")
    return (f"Within {b:.3g} N·m, {label(first['controller'])} has the lowest held-out "
            f"rim-speed RMSE ({first['held_out_rmse']:.3g} m/s), {gap:.1f} % below the next "
            f"best, {label(second['controller'])} ({second['held_out_rmse']:.3g} m/s).{tail}")


def dominance_sentence(shares: Mapping[str, Mapping[str, float]]) -> str:
    """Which front dominates which, from :func:`dominance_shares` (computed).

    Examples
    --------
    >>> dominance_sentence({"a": {"b": 0.0}, "b": {"a": 1.0}})
    "a's front dominates all of b's points; b's dominates none of a's."
    >>> dominance_sentence({"a": {"b": 0.25}, "b": {"a": 0.5}}).split(": ")[0]
    'No front dominates another entirely'
    """
    pairs = []
    for a, row in shares.items():
        for b, s in row.items():
            if a < b or b not in shares:
                pairs.append((a, b, s, shares.get(b, {}).get(a, math.nan)))
    whole = [(b, a) for a, row in shares.items() for b, s in row.items() if s == 1.0]
    parts = []
    for a, b, s_ab, s_ba in pairs:            # s_ab: share of a dominated by b
        if s_ab == 1.0:
            parts.append(f"{label(b)}'s front dominates all of {label(a)}'s points; "
                         f"{label(a)}'s dominates {_share(s_ba)} of {label(b)}'s")
        elif s_ba == 1.0:
            parts.append(f"{label(a)}'s front dominates all of {label(b)}'s points; "
                         f"{label(b)}'s dominates {_share(s_ab)} of {label(a)}'s")
        else:
            parts.append(f"{label(b)}'s front dominates {_share(s_ab)} of {label(a)}'s "
                         f"points, {label(a)}'s dominates {_share(s_ba)} of {label(b)}'s")
    if not parts:
        return ""
    head = "" if whole else "No front dominates another entirely: "
    return head + "; ".join(parts) + "."


def _share(s: float) -> str:
    if not math.isfinite(s):
        return "an undefined share"
    if s == 0.0:
        return "none"
    if s == 1.0:
        return "all"
    return f"{100 * s:.0f} %"


def hypervolume_sentence(hv: Mapping[str, float], reference: tuple[float, float]) -> str:
    """The hypervolume ranking (computed).

    Examples
    --------
    >>> hypervolume_sentence({"a": 1.0, "b": 3.0}, (-1.0, 8.0)).split("; ")[-1]
    'b covers the most.'
    """
    order = sorted(hv, key=lambda n: -hv[n])
    if not order:
        return ""
    ref = (f"reference point {10 ** reference[0]:.3g} m/s, {10 ** reference[1]:.3g} N·m")
    ranks = ", ".join(f"{label(n)} {hv[n]:.2f}" for n in order)
    top = order[0]
    tie = len(order) > 1 and abs(hv[order[0]] - hv[order[1]]) < 5e-3
    verdict = (f"{label(order[0])} and {label(order[1])} tie" if tie
               else f"{label(top)} covers the most")
    return (f"Hypervolume (held-out, log10 RMSE × log10 torque variation, {ref}): {ranks} "
            f"decades²; {verdict}.")


def fair_comparison_markdown(fronts: Mapping[str, Any]) -> str:
    """The fair comparison as Markdown (the README block and the report text): the table at
    equal effort, then the sentences, every claim computed from ``fronts``."""
    rows = equal_effort_table(fronts)
    budgets = list(dict.fromkeys(r["budget"] for r in rows))
    st = fronts.get("settings", {})
    lines = [
        f"Each controller tuned by NSGA-II ({st.get('budget', '?')} evaluations each, seed "
        f"{st.get('seed', '?')}, the same search-space rule), then every front point run on "
        f"the {len(st.get('heldout', [])) or 'held-out'} held-out cases. Best held-out "
        "rim-speed and car-speed RMSE [m/s] within each torque-variation budget [N·m]:",
        "",
        "| budget [N·m] | " + " | ".join(label(n) for n in fronts["controllers"]) + " |",
        "|---|" + "---|" * len(fronts["controllers"]),
    ]
    for b in budgets:
        cells = []
        for r in (r for r in rows if r["budget"] == b):
            cells.append("—" if not math.isfinite(r["held_out_rmse"]) else
                         f"{r['held_out_rmse']:.3g} / car {r['held_out_car_rmse']:.3g}")
        lines.append(f"| {b:.3g} | " + " | ".join(cells) + " |")
    lines.append("")
    for b in budgets:
        lines.append("- " + equal_effort_sentence([r for r in rows if r["budget"] == b]))
    hv, ref = hypervolumes(fronts)
    lines.append("- " + hypervolume_sentence(hv, ref))
    dom = dominance_sentence(dominance_shares(fronts))
    if dom:
        lines.append("- " + dom)
    return "\n".join(lines)


def paper_setup_sentence(rows: Sequence[Mapping[str, Any]], setup: str,
                         ours: str = "fosmc-obs") -> str:
    """Where ``ours`` has the smallest rim-speed MAE and RMSE, and the smallest car-speed
    RMSE, in a per-case comparison (computed from ``rows``).

    Parameters
    ----------
    rows : sequence of dict
        :func:`~elevator_analysis.simulation.simulator.comparison_rows` (``case``, ``controller``,
        ``mae``, ``rmse``, ``car_rmse``).
    setup : str
        Name of the setup, e.g. ``"With sign switching"``.

    Examples
    --------
    >>> rows = [{"case": c, "controller": n, "mae": m, "rmse": m, "car_rmse": k}
    ...         for c, n, m, k in [(1, "fosmc-obs", 1, 2), (1, "pismc", 2, 1),
    ...                            (2, "fosmc-obs", 3, 1), (2, "pismc", 2, 2)]]
    >>> paper_setup_sentence(rows, "Here")
    'Here, FOSMC + observer has the smallest rim-speed MAE and RMSE in case 1 only (of 1–2), and the smallest car-speed RMSE in case 2 only.'
    """  # noqa: E501
    cases = list(dict.fromkeys(r["case"] for r in rows))
    by = {(r["case"], r["controller"]): r for r in rows}
    others = [n for n in dict.fromkeys(r["controller"] for r in rows) if n != ours]

    def best(c, keys):
        return all(by[(c, ours)][k] <= by[(c, o)][k] for o in others if (c, o) in by
                   for k in keys)

    rim = [c for c in cases if (c, ours) in by and best(c, ("mae", "rmse"))]
    car = [c for c in cases if (c, ours) in by and best(c, ("car_rmse",))]

    def where(cs):
        if len(cs) == len(cases):
            return "in every case"
        if not cs:
            return "in no case"
        return (f"in case{'s' if len(cs) > 1 else ''} {', '.join(str(c) for c in cs)} only")

    span = f" (of {cases[0]}–{cases[-1]})" if 0 < len(rim) < len(cases) else ""
    return (f"{setup}, {label(ours)} has the smallest rim-speed MAE and RMSE {where(rim)}"
            f"{span}, and the smallest car-speed RMSE {where(car)}.")


def search_space_markdown() -> str:
    """The search-space table (:func:`search_space_table`) as Markdown, for the docs."""
    lines = ["| controller | gain | symbol | unit | designed | search range |",
             "|---|---|---|---|---|---|"]
    for r in search_space_table():
        d = "" if not math.isfinite(r["designed"]) else f"{r['designed']:.4g}"
        lines.append(f"| {r['controller']} | {r['gain']} | {r['symbol']} | {r['unit']} | "
                     f"{d} | {r['range']} |")
    return "\n".join(lines)
