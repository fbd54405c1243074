"""The comparison at equal effort: the torque-variation budgets fixed before tuning, each
controller's point chosen within them by its training values, what it does held out on the
ideal and on the realistic drive, hypervolumes and the dominance between the held-out fronts.

Examples
--------
>>> from elevator_analysis.controllers.fronts import shipped_fronts
>>> len(effort_budgets(shipped_fronts("weighing")))
3
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from elevator_analysis.controllers.fronts import _held, best_within

__all__ = ["HV_REFERENCE_RMSE", "effort_budgets", "equal_effort_table", "hypervolumes",
           "dominance_shares", "chosen_points", "seed_spread"]

_ROW_METRICS = ("rmse", "torque_variation", "car_rmse", "held_out_rmse",
                "held_out_torque_variation", "held_out_car_rmse", "held_out_out_of_spec",
                "held_out_realistic_rmse", "held_out_realistic_torque_variation",
                "held_out_realistic_car_rmse", "held_out_realistic_out_of_spec")


def effort_budgets(fronts: Mapping[str, Any]) -> list[float]:
    """The torque-variation budgets [N·m] the fronts file states, ``settings["budgets"]``:
    fixed before the tuning ran
    (:func:`~elevator_analysis.robustness.pareto_cases.torque_budgets`), so no front moves
    them.

    Raises
    ------
    ValueError
        The file states no budgets.

    Examples
    --------
    >>> effort_budgets({"controllers": {}, "settings": {"budgets": [1e5, 3e5, 1e6]}})
    [100000.0, 300000.0, 1000000.0]
    """
    budgets = fronts.get("settings", {}).get("budgets")
    if not isinstance(budgets, Sequence) or not budgets or not all(
            isinstance(b, int | float) and not isinstance(b, bool) and math.isfinite(b)
            and b > 0 for b in budgets):
        raise ValueError("the fronts state no torque-variation budgets (settings['budgets']: "
                         "positive numbers in N·m, fixed before tuning); retune with "
                         "'elevator-analysis tune --pareto'")
    return [float(b) for b in budgets]


def shared_budget(fronts: Mapping[str, Any]) -> float:
    """The smallest of the fixed budgets [N·m] within which every controller that has a front
    has a point (by training torque variation), or the largest budget when no budget holds a
    point of every front: the budget at which the fronts' controllers are compared side by
    side (the robustness Monte Carlo, the drive study). Held-out values do not enter.

    Raises
    ------
    ValueError
        The file states no budgets.

    Examples
    --------
    >>> fronts = {"settings": {"budgets": [1.0, 3.0, 10.0]}, "controllers": {
    ...     "a": {"front": [{"rmse": 0.2, "torque_variation": 0.5}]},
    ...     "b": {"front": [{"rmse": 0.1, "torque_variation": 2.0}]},
    ...     "c": {"front": []}}}
    >>> shared_budget(fronts)
    3.0
    """
    from elevator_analysis.controllers.fronts import best_within

    budgets = effort_budgets(fronts)
    fronts_ = [e["front"] for e in fronts["controllers"].values() if e.get("front")]
    for b in budgets:
        if all(best_within(f, b) is not None for f in fronts_):
            return b
    return budgets[-1]


def _nan(p: Mapping | None, key: str) -> float:
    if p is None or p.get(key) is None:
        return math.nan
    return float(p[key])


def equal_effort_table(fronts: Mapping[str, Any], budgets: Sequence[float] | None = None
                       ) -> list[dict[str, Any]]:
    """Each controller's point chosen within each budget (by its training values,
    :func:`~elevator_analysis.controllers.fronts.best_within`), with what it does held out.

    Parameters
    ----------
    fronts : mapping
        Fronts in the JSON contract, e.g.
        :func:`~elevator_analysis.controllers.fronts.shipped_fronts`.
    budgets : sequence of float, optional
        Training torque-variation budgets [N·m]; by default :func:`effort_budgets` (the
        file's, fixed before tuning).

    Returns
    -------
    list of dict
        One row per budget and controller: ``budget``, ``controller``, ``point`` (its
        index, None if no point is within the budget, its metrics NaN), the training
        ``rmse``, ``torque_variation``, ``car_rmse``, the held-out ``held_out_*`` (ideal
        drive) and ``held_out_realistic_*`` (realistic drive) RMSE, car RMSE, torque
        variation and runs out of spec, ``out_of_spec_rate`` and ``diverged_rate`` over the
        Monte Carlo draws (NaN where the point has none), ``margins`` (a mapping, or None)
        and ``boundary_layer`` (φ [m/s], NaN for the PI).

    Examples
    --------
    >>> from elevator_analysis.controllers.fronts import shipped_fronts
    >>> rows = equal_effort_table(shipped_fronts())
    >>> sorted(rows[0])[:3]
    ['boundary_layer', 'budget', 'car_rmse']
    """
    budgets = effort_budgets(fronts) if budgets is None else budgets
    rows = []
    for b in budgets:
        for name, entry in fronts["controllers"].items():
            p = best_within(entry["front"], b)
            k = None if p is None else entry["front"].index(p)
            mc = (p or {}).get("monte_carlo") or {}
            row = {"budget": float(b), "controller": name, "point": k,
                   **{m: _nan(p, m) for m in _ROW_METRICS},
                   "out_of_spec_rate": _nan(mc, "out_of_spec_rate"),
                   "diverged_rate": _nan(mc, "diverged_rate"),
                   "monte_carlo_runs": int(mc.get("runs", 0)),
                   "margins": None if p is None else p.get("margins"),
                   "boundary_layer": (math.nan if p is None else
                                      float(p["gains"].get("boundary_layer", math.nan)))}
            rows.append(row)
    return rows


def chosen_points(fronts: Mapping[str, Any], budgets: Sequence[float] | None = None
                  ) -> dict[str, Any]:
    """The fronts reduced to each controller's points chosen within the budgets.

    A fronts file of its own (the same settings, ``settings["chosen_only"]`` the budgets):
    :func:`equal_effort_table` chooses the same points from it as from the whole fronts,
    since each chosen point is the best of a set that contains it.

    Parameters
    ----------
    fronts : mapping
        Fronts in the JSON contract.
    budgets : sequence of float, optional
        Training torque-variation budgets [N·m]; by default :func:`effort_budgets`.

    Returns
    -------
    dict
        ``{"settings", "controllers"}`` with each front the chosen points, in front order.

    Examples
    --------
    >>> from elevator_analysis.controllers.fronts import shipped_fronts
    >>> fr = shipped_fronts("weighing")
    >>> small = chosen_points(fr)
    >>> [r["rmse"] for r in equal_effort_table(small)] == [
    ...     r["rmse"] for r in equal_effort_table(fr)]
    True
    """
    budgets = effort_budgets(fronts) if budgets is None else [float(b) for b in budgets]
    controllers = {}
    for name, entry in fronts["controllers"].items():
        chosen = [best_within(entry["front"], b) for b in budgets]
        keep = [p for p in entry["front"] if any(p is c for c in chosen)]
        controllers[name] = {**entry, "front": keep}
    settings = {**fronts.get("settings", {}), "chosen_only": budgets}
    return {"settings": settings, "controllers": controllers}


def seed_spread(first: Mapping[str, Mapping[str, Any]],
                second: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The points chosen within each budget by two tunings that differ only in their seed.

    Parameters
    ----------
    first, second : mapping
        ``{level: fronts}`` of the two seeds, at the same budgets.

    Returns
    -------
    list of dict
        One row per level, budget and controller: ``level``, ``budget``, ``controller``,
        the training rim-speed RMSE of each seed's chosen point, ``rmse`` and
        ``other_rmse`` [m/s] (NaN where that seed has no point), and ``change``, the
        relative change ``other_rmse / rmse − 1`` [-] (NaN unless both have a point).

    Raises
    ------
    ValueError
        Two tunings at other budgets, levels or controllers.

    Examples
    --------
    >>> def one(rmse, tv):
    ...     return {"controllers": {"a": {"front": [{"gains": {}, "rmse": rmse,
    ...             "torque_variation": tv}]}}, "settings": {"budgets": [2.0]}}
    >>> fr, other = one(2e-3, 1.0), one(3e-3, 1.5)
    >>> round(seed_spread({"paper": fr}, {"paper": other})[0]["change"], 3)
    0.5
    """
    if list(first) != list(second):
        raise ValueError(f"the two tunings have other levels: {list(first)} and "
                         f"{list(second)}")
    rows = []
    for level, fronts in first.items():
        other = second[level]
        if effort_budgets(fronts) != effort_budgets(other):
            raise ValueError(f"level {level!r}: the two tunings have other budgets")
        if list(fronts["controllers"]) != list(other["controllers"]):
            raise ValueError(f"level {level!r}: the two tunings have other controllers")
        a, b = equal_effort_table(fronts), equal_effort_table(other)
        for ra, rb in zip(a, b, strict=True):
            x, y = ra["rmse"], rb["rmse"]
            rows.append({"level": level, "budget": ra["budget"],
                         "controller": ra["controller"], "rmse": x, "other_rmse": y,
                         "change": y / x - 1.0 if math.isfinite(x) and math.isfinite(y)
                         else math.nan})
    return rows


HV_REFERENCE_RMSE = 0.01
"""Rim-speed RMSE of the hypervolume's reference point [m/s]: 1 cm/s, 0.4 % of the nominal
rated speed (2.5 m/s). A point worse than that is not a useful tuning, so it adds no volume;
with the worst point of all fronts as the reference instead, a front would gain volume for
reaching low effort with rides that fail."""


def hypervolumes(fronts: Mapping[str, Any]) -> tuple[dict[str, float], tuple[float, float]]:
    """Hypervolume of each front's held-out points in ``(log10 RMSE, log10 TV)``.

    The reference point, the same for all, is (:data:`HV_REFERENCE_RMSE`, twice the largest
    held-out torque variation over all fronts). Larger is better; the units are decades².

    Parameters
    ----------
    fronts : mapping
        Fronts in the JSON contract, e.g.
        :func:`~elevator_analysis.controllers.fronts.shipped_fronts`.

    Returns
    -------
    (dict, tuple)
        ``{controller: hypervolume}`` and the reference point (log10 m/s, log10 N·m).

    Examples
    --------
    >>> from elevator_analysis.controllers.fronts import shipped_fronts
    >>> hv, ref = hypervolumes(shipped_fronts())
    >>> all(v >= 0.0 for v in hv.values())
    True
    """
    from pymoo.indicators.hv import HV

    pts = {n: np.log10(_held(e["front"])) for n, e in fronts["controllers"].items()}
    allp = np.vstack([p for p in pts.values() if len(p)] or [np.zeros((0, 2))])
    if not len(allp):
        return {n: 0.0 for n in pts}, (math.nan, math.nan)
    ref = np.array([math.log10(HV_REFERENCE_RMSE), allp[:, 1].max() + math.log10(2.0)])
    hv = HV(ref_point=ref)
    return ({n: float(hv(p)) if len(p) else 0.0 for n, p in pts.items()},
            (float(ref[0]), float(ref[1])))


def dominance_shares(fronts: Mapping[str, Any]) -> dict[str, dict[str, float]]:
    """``shares[a][b]``: the share of front ``a``'s held-out points that some held-out point
    of front ``b`` dominates (no worse in both RMSE and TV, better in one).

    Parameters
    ----------
    fronts : mapping
        Fronts in the JSON contract, e.g.
        :func:`~elevator_analysis.controllers.fronts.shipped_fronts`.

    Returns
    -------
    dict of str to dict of str to float
        ``shares[a][b]`` in [0, 1] for every ordered pair of distinct controllers (NaN when
        front ``a`` has no held-out point).

    Examples
    --------
    >>> from elevator_analysis.controllers.fronts import shipped_fronts
    >>> shares = dominance_shares(shipped_fronts())
    >>> all(0.0 <= s <= 1.0 for row in shares.values() for s in row.values() if s == s)
    True
    """
    pts = {n: _held(e["front"]) for n, e in fronts["controllers"].items()}
    out: dict[str, dict[str, float]] = {}
    for a, pa in pts.items():
        out[a] = {}
        for b, pb in pts.items():
            if a == b:
                continue
            if not len(pa):
                out[a][b] = math.nan
                continue
            if not len(pb):
                out[a][b] = 0.0
                continue
            le = np.all(pb[None, :, :] <= pa[:, None, :], axis=2)
            lt = np.any(pb[None, :, :] < pa[:, None, :], axis=2)
            out[a][b] = float(np.mean(np.any(le & lt, axis=1)))
    return out
