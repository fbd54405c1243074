"""The comparison at equal effort: torque-variation budgets, each controller's best point
within them, hypervolumes and the dominance between fronts.

Examples
--------
>>> from elevator_analysis.controllers.fronts import shipped_fronts
>>> len(effort_budgets(shipped_fronts()))
3
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from elevator_analysis.controllers.fronts import _held, best_within

__all__ = ["HV_REFERENCE_RMSE", "effort_budgets", "equal_effort_table", "hypervolumes",
           "dominance_shares"]

def effort_budgets(fronts: Mapping[str, Any], factors: Sequence[float] = (1, 2, 5)
                   ) -> list[float]:
    """Torque-variation budgets [N·m]: the smallest at which every controller has a held-out
    point (the largest of the fronts' least efforts), times ``factors``."""
    least = []
    for entry in fronts["controllers"].values():
        pts = _held(entry["front"])
        if not len(pts):
            return []
        least.append(float(pts[:, 1].min()))
    if not least:
        return []
    return [float(f) * max(least) for f in factors]


def equal_effort_table(fronts: Mapping[str, Any], budgets: Sequence[float] | None = None
                       ) -> list[dict[str, Any]]:
    """Rows ``{"budget", "controller", "point", "held_out_rmse", "held_out_car_rmse",
    "held_out_torque_variation"}``: each controller's best held-out point within each budget.

    Parameters
    ----------
    fronts : mapping
        Fronts in the JSON contract, e.g.
        :func:`~elevator_analysis.controllers.fronts.shipped_fronts`.
    budgets : sequence of float, optional
        Held-out torque-variation budgets [N·m]; by default :func:`effort_budgets` (the
        least effort at which every controller has a point, times 1, 2 and 5).

    Returns
    -------
    list of dict
        One row per budget and controller (a controller with no point within a budget has
        ``point`` None and NaN metrics).

    Examples
    --------
    >>> from elevator_analysis.controllers.fronts import shipped_fronts
    >>> rows = equal_effort_table(shipped_fronts())
    >>> sorted(rows[0])[:3]
    ['budget', 'controller', 'held_out_car_rmse']
    """
    budgets = effort_budgets(fronts) if budgets is None else budgets
    rows = []
    for b in budgets:
        for name, entry in fronts["controllers"].items():
            p = best_within(entry["front"], b)
            k = None if p is None else entry["front"].index(p)
            rows.append({"budget": float(b), "controller": name, "point": k,
                         "held_out_rmse": math.nan if p is None else p["held_out_rmse"],
                         "held_out_car_rmse": math.nan if p is None else p["held_out_car_rmse"],
                         "held_out_torque_variation":
                             math.nan if p is None else p["held_out_torque_variation"]})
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
