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
from elevator_analysis.robustness.pareto_effort import equal_effort_table, seed_spread
from elevator_analysis.robustness.pareto_space import search_space_table
from elevator_analysis.robustness.pareto_tuner import and_list

__all__ = ["DRIVES", "MODULUS_MARGIN_FLAG", "label", "held_key", "equal_effort_sentence",
           "winners_table", "level_sentence", "paper_method_sentence",
           "empty_fronts_sentence", "ruling_criterion", "boundary_layer_sentence",
           "margins_sentence",
           "dominance_sentence", "hypervolume_sentence", "fair_comparison_markdown",
           "winners_markdown", "paper_setup_sentence", "search_space_markdown"]


def label(name: str) -> str:
    """The controller's phrase in sentences (its registry entry's ``phrase``), or ``name``."""
    entry = registry.REGISTRY.get(name)
    return name if entry is None else entry.phrase


DRIVES = ("ideal", "realistic")
"""The drives the held-out cases run on."""

MODULUS_MARGIN_FLAG = 0.5
"""A loop whose modulus margin (the least distance of its Nyquist curve to −1) is below this
is flagged: a sensitivity peak above 2 (6 dB)."""

_WHAT = {"rmse": "rim-speed", "car_rmse": "car-speed"}


def held_key(metric: str = "rmse", drive: str = "ideal") -> str:
    """The row key of a held-out metric on a drive, e.g. ``held_out_realistic_car_rmse``.

    Examples
    --------
    >>> held_key("car_rmse", "realistic")
    'held_out_realistic_car_rmse'
    """
    if metric not in _WHAT or drive not in DRIVES:
        raise ValueError(f"metric must be one of {list(_WHAT)} and drive one of "
                         f"{list(DRIVES)}, got {metric!r}, {drive!r}")
    return f"held_out_{'' if drive == 'ideal' else 'realistic_'}{metric}"


def _finite(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def equal_effort_sentence(rows: Sequence[Mapping[str, Any]], metric: str = "rmse",
                          drive: str = "ideal") -> str:
    """Who has the lowest held-out rim (or car) RMSE at one budget, and by how much
    (computed).

    Parameters
    ----------
    rows : sequence of dict
        The rows of :func:`equal_effort_table` for one budget.
    metric : {"rmse", "car_rmse"}
        Rim-speed or car-speed RMSE.
    drive : {"ideal", "realistic"}
        The drive of the held-out runs.

    Examples
    --------
    >>> s = equal_effort_sentence([
    ...     {"budget": 1e6, "controller": "a", "held_out_rmse": 1e-3},
    ...     {"budget": 1e6, "controller": "b", "held_out_rmse": 2e-3}])
    >>> s.startswith("Within 1e+06 N·m, a has the lowest"), "50.0 % below" in s
    (True, True)
    >>> equal_effort_sentence([
    ...     {"budget": 1e5, "controller": "a", "held_out_realistic_car_rmse": 3e-3},
    ...     {"budget": 1e5, "controller": "b", "held_out_realistic_car_rmse": 2e-3}],
    ...     "car_rmse", "realistic")[:75]
    'Within 1e+05 N·m, b has the lowest held-out car-speed RMSE on the realistic'
    """
    key = held_key(metric, drive)
    what = _WHAT[metric]
    where = "" if drive == "ideal" and metric == "rmse" else f" on the {drive} drive"
    if not rows:
        return ""
    ok = sorted((r for r in rows if _finite(r.get(key))), key=lambda r: r[key])
    b = rows[0]["budget"]
    missing = [label(r["controller"]) for r in rows if not _finite(r.get(key))]
    tail = (f" {', '.join(missing)} has no point within it." if missing else "")
    if not ok:
        return f"Within {b:.3g} N·m, no controller has a held-out point.{tail}"
    first = ok[0]
    if len(ok) == 1:
        return (f"Within {b:.3g} N·m, only {label(first['controller'])} has a point "
                f"({what} RMSE {first[key]:.3g} m/s{where}).{tail}")
    second = ok[1]
    gap = 100.0 * (second[key] - first[key]) / second[key]
    if gap < 0.05:                  # a gap the sentence's "{gap:.1f} %" would print as 0.0
        return (f"Within {b:.3g} N·m, {label(first['controller'])} and "
                f"{label(second['controller'])} tie on held-out {what} RMSE{where} "
                f"({first[key]:.3g} m/s).{tail}")
    return (f"Within {b:.3g} N·m, {label(first['controller'])} has the lowest held-out "
            f"{what} RMSE{where} ({first[key]:.3g} m/s), {gap:.1f} % below the next "
            f"best, {label(second['controller'])} ({second[key]:.3g} m/s).{tail}")


def winners_table(fronts_by_level: Mapping[str, Mapping[str, Any]]
                  ) -> list[dict[str, Any]]:
    """Level × drive × budget → the best controller by held-out rim and by car RMSE.

    Each controller's point is the one chosen within the budget by its training values
    (:func:`~elevator_analysis.robustness.pareto_effort.equal_effort_table`); the held-out
    values only rank the chosen points.

    Parameters
    ----------
    fronts_by_level : mapping
        ``{level: fronts}`` (e.g. ``{lv: shipped_fronts(lv) for lv in SHIPPED_LEVELS}``).

    Returns
    -------
    list of dict
        ``level``, ``drive``, ``budget``, ``rim`` and ``car`` (the winners' names, None
        where no controller has a point), ``rim_rmse``, ``car_rmse`` [m/s], ``rim_next``,
        ``rim_next_rmse``, ``car_next``, ``car_next_rmse``, and the winners' Monte Carlo
        ``rim_out_of_spec_rate`` and ``car_out_of_spec_rate`` (NaN where not run).

    Examples
    --------
    >>> fr = {"controllers": {n: {"front": [{"gains": {}, "rmse": r, "torque_variation": 1.0,
    ...       "held_out_rmse": r, "held_out_car_rmse": c, "held_out_torque_variation": 1.0}]}
    ...       for n, r, c in (("a", 1e-3, 5e-3), ("b", 2e-3, 4e-3))}, "settings": {"budgets": [2.0]}}
    >>> w = winners_table({"paper": fr})[0]
    >>> w["level"], w["drive"], w["rim"], w["car"]
    ('paper', 'ideal', 'a', 'b')
    """  # noqa: E501
    out = []
    for level, fronts in fronts_by_level.items():
        rows = equal_effort_table(fronts)
        for drive in DRIVES:
            for b in dict.fromkeys(r["budget"] for r in rows):
                at = [r for r in rows if r["budget"] == b]
                row = {"level": level, "drive": drive, "budget": b}
                for metric, tag in (("rmse", "rim"), ("car_rmse", "car")):
                    key = held_key(metric, drive)
                    ok = sorted((r for r in at if _finite(r.get(key))), key=lambda r: r[key])
                    first = ok[0] if ok else None
                    second = ok[1] if len(ok) > 1 else None
                    row[tag] = first and first["controller"]
                    row[f"{tag}_rmse"] = first[key] if first else math.nan
                    row[f"{tag}_next"] = second and second["controller"]
                    row[f"{tag}_next_rmse"] = second[key] if second else math.nan
                    row[f"{tag}_out_of_spec_rate"] = (first["out_of_spec_rate"] if first
                                                      else math.nan)
                out.append(row)
    return out


def _rate(r: float) -> str:
    return "not run" if not _finite(r) else f"{100 * r:.0f} %"


def _budget_list(bs: Sequence[float], every: bool) -> str:
    if every:
        return "within every budget"
    return f"within {and_list(f'{b:.3g}' for b in bs)} N·m"


def level_sentence(rows: Sequence[Mapping[str, Any]], level: str, drive: str) -> str:
    """Who wins on rim and on car speed at one level and drive, over the budgets, and how
    robust the rim-speed winner is (computed from :func:`winners_table`).

    Examples
    --------
    >>> rows = [{"level": "paper", "drive": "ideal", "budget": b, "rim": "a", "car": c,
    ...          "rim_out_of_spec_rate": 0.25, "car_out_of_spec_rate": 0.0}
    ...         for b, c in ((1e5, "a"), (3e5, "b"))]
    >>> level_sentence(rows, "paper", "ideal")
    "At level 'paper' on the ideal drive, a has the lowest held-out rim-speed RMSE within every budget (out of spec in 25 % of its Monte Carlo runs); on car speed a within 1e+05 N·m, b within 3e+05 N·m."
    """  # noqa: E501
    at = [r for r in rows if r["level"] == level and r["drive"] == drive]
    if not at:
        return ""

    def who(name):
        return "no controller" if name is None else label(name)

    rim = list(dict.fromkeys(r["rim"] for r in at))
    car = list(dict.fromkeys(r["car"] for r in at))
    each = [_rate(r["rim_out_of_spec_rate"]) for r in at if r["rim"]]
    rates = each[0] if len(set(each)) == 1 else ", ".join(each)
    if rim == [None]:
        text = "no controller has a point within any budget"
    elif len(rim) == 1:
        text = (f"{who(rim[0])} has the lowest held-out rim-speed RMSE within every budget "
                f"(out of spec in {rates} of its Monte Carlo runs)")
    else:
        text = ("the lowest held-out rim-speed RMSE goes to "
                + ", ".join(f"{who(r['rim'])} within {r['budget']:.3g} N·m" for r in at)
                + f" (out of spec in {rates} of their Monte Carlo runs)")
    if car != [None]:
        text += ("; on car speed " + (f"{who(car[0])} within every budget" if len(car) == 1
                 else ", ".join(f"{who(r['car'])} within {r['budget']:.3g} N·m"
                                for r in at)))
    return f"At level {level!r} on the {drive} drive, {text}."


_CRITERION_PHRASE = {"diverged": "divergence", "rmse": "the rim-RMSE limit",
                     "saturated_fraction": "the torque-limit time limit",
                     "oscillation": "the oscillation limit",
                     "stop_error": "the stopping-error limit", "rollback": "the rollback limit",
                     "robustness": "the robustness runs (clean in training)"}


def ruling_criterion(entry: Mapping[str, Any]) -> tuple[str, int] | None:
    """The criterion that rules out the most candidates of a controller's tuning, and how
    many: a training criterion of ``training_violations`` or ``"robustness"`` (the
    candidates clean in training that failed a robustness run, ``robustness_failures``);
    None when nothing is recorded. Ties go to the criterion named first in the file.

    Examples
    --------
    >>> ruling_criterion({"training_violations": {"oscillation": 455, "rmse": 132},
    ...                   "robustness_failures": 539})
    ('robustness', 539)
    """
    counts = dict(entry.get("training_violations") or {})
    if entry.get("robustness_failures"):
        counts["robustness"] = int(entry["robustness_failures"])
    if not counts:
        return None
    name = max(counts, key=lambda c: counts[c])
    return name, int(counts[name])


def empty_fronts_sentence(fronts_by_level: Mapping[str, Mapping[str, Any]]) -> str:
    """Which controllers have no feasible candidate at which level, and the criterion that
    rules out most of their candidates (computed from each controller's recorded counts,
    :func:`ruling_criterion`).

    Examples
    --------
    >>> empty_fronts_sentence({"paper": {"controllers": {
    ...     "pi": {"evaluations": 8, "feasible": 3, "front": [{}]},
    ...     "fosmc": {"evaluations": 8, "feasible": 0, "front": [],
    ...               "training_violations": {"oscillation": 8, "rmse": 2}}}}})
    "No candidate of FOSMC (of 8) kept every training and robustness run in spec at level 'paper', so it has no front there; what rules them out: FOSMC: the oscillation limit, broken by every candidate on a training run (then rmse in 2)."
    """  # noqa: E501
    parts = []
    for level, fronts in fronts_by_level.items():
        empty = [(n, e.get("evaluations", 0)) for n, e in fronts["controllers"].items()
                 if not e["front"]]
        if not empty:
            continue
        who = ", ".join(label(n) for n, _ in empty)
        evals = sorted({k for _, k in empty})
        of = "/".join(str(k) for k in evals)
        text = (f"No candidate of {who} (of {of}{' each' if len(empty) > 1 else ''}) "
                f"kept every training and robustness run in spec at level {level!r}, "
                f"so {'they have' if len(empty) > 1 else 'it has'} no front there")
        why = []
        for n, evaluations in empty:
            e = fronts["controllers"][n]
            ruling = ruling_criterion(e)
            if ruling is None:
                continue
            crit, k = ruling
            phrase = _CRITERION_PHRASE.get(crit, crit)
            where = "a robustness run" if crit == "robustness" else "a training run"
            if crit == "robustness":
                head = f"{phrase}, failed by {k} of its {evaluations} candidates"
            elif k == evaluations:
                head = f"{phrase}, broken by every candidate on {where}"
            else:
                head = f"{phrase}, broken by {k} of its {evaluations} candidates on {where}"
            rest = [f"{c} in {v}" for c, v in sorted(
                (e.get("training_violations") or {}).items(), key=lambda kv: -kv[1])
                if c != crit][:2]
            if crit != "robustness" and e.get("robustness_failures"):
                rest.append(f"{e['robustness_failures']} clean in training failed a "
                            "robustness run")
            why.append(f"{label(n)}: {head}" + (f" (then {', '.join(rest)})" if rest else ""))
        parts.append(text + ("; what rules them out: " + "; ".join(why) if why else "") + ".")
    return " ".join(parts)


def paper_method_sentence(rows: Sequence[Mapping[str, Any]], ours: str = "fosmc-obs") -> str:
    """In how many of the level × drive × budget cells of :func:`winners_table` the paper's
    method has the lowest held-out rim-speed RMSE (computed).

    Examples
    --------
    >>> paper_method_sentence([{"rim": "pi"}, {"rim": "fosmc-obs"}])
    "The paper's FOSMC + observer has the lowest rim-speed RMSE in 1 of the 2 level × drive × budget cells."
    """  # noqa: E501
    if not rows:
        return ""
    won = sum(r["rim"] == ours for r in rows)
    return (f"The paper's {label(ours)} has the lowest rim-speed RMSE in "
            + ("none" if not won else f"{won}") + f" of the {len(rows)} level × drive × "
            "budget cells.")


def seed_check_sentence(fronts_by_level: Mapping[str, Mapping[str, Any]],
                        check_by_level: Mapping[str, Mapping[str, Any]]) -> str:
    """How far the points chosen within each budget move, and which winners change, when the
    same tuning runs with another seed (computed from both; :func:`seed_spread` and
    :func:`winners_table`).

    Parameters
    ----------
    fronts_by_level, check_by_level : mapping
        ``{level: fronts}`` of the two tunings (the second may hold only the chosen
        points, :func:`~elevator_analysis.robustness.pareto_effort.chosen_points`).

    Examples
    --------
    >>> def fr(seed, r):
    ...     return {"settings": {"budgets": [2.0], "seed": seed}, "controllers": {
    ...         n: {"front": [{"gains": {}, "rmse": x, "torque_variation": 1.0,
    ...                        "held_out_rmse": x, "held_out_car_rmse": x,
    ...                        "held_out_realistic_rmse": x, "held_out_realistic_car_rmse": x}]}
    ...         for n, x in r.items()}}
    >>> seed_check_sentence({"paper": fr(0, {"pi": 1e-3, "pismc": 2e-3})},
    ...                     {"paper": fr(1, {"pi": 1e-3, "pismc": 0.5e-3})})[:86]
    'Tuned again with seed 1 (everything else the same), the training rim-speed RMSE of the'
    """
    spread = seed_spread(fronts_by_level, check_by_level)
    both = [r for r in spread if _finite(r["change"])]
    one = sum(_finite(r["rmse"]) != _finite(r["other_rmse"]) for r in spread)
    seed = next(iter(check_by_level.values()))["settings"].get("seed", "?")
    if not both:
        return (f"Tuned again with seed {seed}, no controller has a point within a budget "
                "with both seeds.")
    changes = sorted(abs(r["change"]) for r in both)
    worst = max(both, key=lambda r: abs(r["change"]))
    median = changes[len(changes) // 2] if len(changes) % 2 else 0.5 * (
        changes[len(changes) // 2 - 1] + changes[len(changes) // 2])
    text = (f"Tuned again with seed {seed} (everything else the same), the training "
            "rim-speed RMSE of the points chosen within each budget changes by a median of "
            f"{100 * median:.2g} % and at most {100 * worst['change']:+.2g} % "
            f"({label(worst['controller'])} at level {worst['level']!r} within "
            f"{worst['budget']:.3g} N·m)")
    if one:
        text += (f"; {one} of the {len(spread)} level × budget × controller choices have a "
                 "point with one seed only")
    a, b = winners_table(fronts_by_level), winners_table(check_by_level)
    parts = []
    for tag, what in (("rim", "rim-speed"), ("car", "car-speed")):
        moved = [f"{x['level']}, {x['drive']} drive, {x['budget']:.3g} N·m: "
                 f"{label(y[tag]) if y[tag] else 'none'} instead of "
                 f"{label(x[tag]) if x[tag] else 'none'}"
                 for x, y in zip(a, b, strict=True) if x[tag] != y[tag]]
        parts.append(f"the best held-out {what} RMSE goes to another controller in "
                     f"{len(moved)} of the {len(a)} level × drive × budget cells"
                     + (f" ({'; '.join(moved)})" if moved else ""))
    return text + ". With it, " + " and ".join(parts) + "."


def boundary_layer_sentence(rows: Sequence[Mapping[str, Any]]) -> str:
    """Where the compared points have a boundary layer φ > 0, say what the law gives up
    inside it (computed from the rows of :func:`equal_effort_table`).

    Examples
    --------
    >>> boundary_layer_sentence([{"controller": "pismc", "budget": 1e5,
    ...                           "boundary_layer": 2e-3}])[:62]
    'The points of PISMC (φ = 0.002 m/s within 1e+05 N·m) have a bo'
    >>> boundary_layer_sentence([{"controller": "pi", "budget": 1e5,
    ...                           "boundary_layer": float("nan")}])
    ''
    """
    soft: dict[str, list[str]] = {}
    for r in rows:
        phi = r.get("boundary_layer", math.nan)
        if _finite(phi) and phi > 0 and r.get("point", 0) is not None:
            soft.setdefault(r["controller"], []).append(
                f"φ = {phi:.3g} m/s within {r['budget']:.3g} N·m")
    if not soft:
        return ""
    who = "; ".join(f"{label(n)} ({', '.join(v)})" for n, v in soft.items())
    return (f"The points of {who} have a boundary layer φ > 0: inside the layer the law "
            "is a linear one and forfeits finite-time reaching (the sliding variable "
            "reaches the layer in finite time, then decays only asymptotically).")


def margins_sentence(rows: Sequence[Mapping[str, Any]]) -> str:
    """The loop margins of the chosen linear points, a modulus margin below
    :data:`MODULUS_MARGIN_FLAG` flagged, and which chosen points have none (stored as none:
    the tuner stores margins only where the law is linear at e = 0).

    Examples
    --------
    >>> margins_sentence([{"controller": "pi", "budget": 1e5, "point": 0,
    ...                    "margins": {"modulus_margin": 0.4, "phase_margin": 20.0,
    ...                                "gain_margin": 2.0}}])[:60]
    'Worst loop margins of the chosen points (python-control, cou'
    """
    parts, flagged = [], []
    nonlinear = sorted({r["controller"] for r in rows if r.get("point") is not None
                        and not isinstance(r.get("margins"), Mapping)})
    for r in rows:
        m = r.get("margins")
        if not isinstance(m, Mapping) or m.get("modulus_margin") is None:
            continue
        mm = float(m["modulus_margin"])
        pm = math.inf if m.get("phase_margin") is None else m["phase_margin"]
        gm = math.inf if m.get("gain_margin") is None else m["gain_margin"]
        parts.append(f"{label(r['controller'])} within {r['budget']:.3g} N·m: gain "
                     f"{_num(gm, '')}, phase {_num(pm, '°')}, modulus {mm:.2f}")
        if mm < MODULUS_MARGIN_FLAG:
            flagged.append(f"{label(r['controller'])} within {r['budget']:.3g} N·m")
    text = ""
    if parts:
        text = ("Worst loop margins of the chosen points (python-control, coupled model, "
                "realistic drive, payload 0, half and rated × car at the bottom and the "
                "top; gain margin a factor): "
                + "; ".join(parts) + ".")
        if flagged:
            text += (f" **Modulus margin below {MODULUS_MARGIN_FLAG:g}:** "
                     + ", ".join(flagged) + ".")
    if nonlinear:
        text += ((" " if text else "") + and_list(label(n) for n in nonlinear)
                 + (" has no margins: the law is" if len(nonlinear) == 1 else
                    " have no margins: their laws are")
                 + " not linear at e = 0 (fractional powers of the error, or a relay where "
                 "φ = 0).")
    return text


def _num(v: Any, unit: str) -> str:
    if not _finite(v):
        return "∞" if v == math.inf else "–"
    return f"{v:.3g}{unit}"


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
    # a tie: closer than half a unit of the ranking's last printed digit (0.01 decades²)
    tie = len(order) > 1 and abs(hv[order[0]] - hv[order[1]]) < 5e-3
    verdict = (f"{label(order[0])} and {label(order[1])} tie" if tie
               else f"{label(top)} covers the most")
    return (f"Hypervolume (held-out, log10 RMSE × log10 torque variation, {ref}): {ranks} "
            f"decades²; {verdict}.")


def _by_level(fronts: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    """``{level: fronts}`` of a mapping of levels, or of one fronts file (its level)."""
    if "controllers" in fronts:
        level = fronts.get("settings", {}).get("information")
        return {level if isinstance(level, str) else "unstated": fronts}
    return dict(fronts)


def winners_markdown(rows: Sequence[Mapping[str, Any]]) -> str:
    """:func:`winners_table` as a Markdown table: level × drive × budget → the best
    controller by held-out rim and by car RMSE [m/s].

    Examples
    --------
    >>> print(winners_markdown([{"level": "paper", "drive": "ideal", "budget": 1e5,
    ...     "rim": "pi", "rim_rmse": 1e-3, "car": "pismc", "car_rmse": 2e-3}]))
    | level | drive | budget [N·m] | best rim-speed RMSE [m/s] | best car-speed RMSE [m/s] |
    |---|---|---|---|---|
    | paper | ideal | 1e+05 | PI 0.001 | PISMC 0.002 |
    """
    lines = ["| level | drive | budget [N·m] | best rim-speed RMSE [m/s] | "
             "best car-speed RMSE [m/s] |", "|---|---|---|---|---|"]
    for r in rows:
        cells = ["—" if r[t] is None else f"{label(r[t])} {r[f'{t}_rmse']:.3g}"
                 for t in ("rim", "car")]
        lines.append(f"| {r['level']} | {r['drive']} | {r['budget']:.3g} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def fair_comparison_markdown(fronts: Mapping[str, Any],
                             check: Mapping[str, Any] | None = None) -> str:
    """The fair comparison as Markdown (the README block and the report text): the table of
    level × drive × budget → winners, then per level and drive who wins on rim and on car
    speed and how robust the rim winner is, every claim computed from ``fronts`` (one fronts
    file, or ``{level: fronts}``), and with ``check`` (the same tuning with another seed,
    ``{level: fronts}``) how much of it the seed moves (:func:`seed_check_sentence`).

    Examples
    --------
    >>> from elevator_analysis.controllers.fronts import shipped_fronts
    >>> fair_comparison_markdown(shipped_fronts("nominal")).count("| nominal |")
    6
    """
    levels = _by_level(fronts)
    win = winners_table(levels)
    st = next(iter(levels.values())).get("settings", {}) if levels else {}
    train = st.get("training", {})
    n_train = len(train.get("runs", [])) if isinstance(train, Mapping) else len(train)
    mc = st.get("monte_carlo", {})
    lines = [
        f"Each controller tuned at each information level by NSGA-II ({st.get('budget', '?')} "
        f"evaluations each, seed {st.get('seed', '?')}, the same search-space rule) on "
        f"{n_train} elevators drawn from the uncertainty, on the drive as built; a candidate "
        "with a run out of spec, or out of spec with one more sample of delay or at the "
        "corners of rope stiffness and inertia, is infeasible. Within each torque-variation "
        "budget (fixed before tuning) each controller's point is chosen by its training "
        f"values, then run on the {len(st.get('heldout', [])) or 'held-out'} held-out cases "
        "on the ideal and on the realistic drive, and on "
        f"{mc.get('runs', '?')} fresh Monte Carlo elevators. Best held-out RMSE:",
        "",
        winners_markdown(win),
        "",
    ]
    for level in levels:
        for drive in DRIVES:
            text = level_sentence(win, level, drive)
            if text:
                lines.append("- " + text)
    if win:
        lines.append("- " + paper_method_sentence(win))
    if check is not None:
        lines.append("- " + seed_check_sentence(levels, _by_level(check)))
    empty = empty_fronts_sentence(levels)
    if empty:
        lines.append("- " + empty)
    for level, fr in levels.items():
        rows = equal_effort_table(fr)
        for text in (boundary_layer_sentence(rows), margins_sentence(rows)):
            if text:
                lines.append(f"- At level {level!r}: {text}")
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
