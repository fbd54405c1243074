"""Comparisons: every case with every controller in one time loop, and their tables.

Examples
--------
>>> from elevator_analysis.simulation.cases import paper_cases
>>> res = compare({1: paper_cases(h=5e-3, duration=1.0)[1]}, ["fosmc", "pi"], ride=False)
>>> sorted(name for _, name in res)
['fosmc', 'pi']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from elevator_analysis._quantities import METRICS
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.simulation.cases import Case, paper_cases
from elevator_analysis.simulation.groups import ControllerGroup
from elevator_analysis.simulation.loop import simulate_batch
from elevator_analysis.simulation.results import ComparisonResult, SimulationResult

__all__ = ["compare", "comparison_rows", "reductions", "TABLE_METRICS"]

TABLE_METRICS = tuple(m.name for m in METRICS if m.table)
"""The metrics of a comparison table's row (the one list of metrics' ``table`` ones)."""


def compare(cases: Mapping | Sequence[Case] | None = None,
            names: Sequence[str] = CONTROLLER_NAMES, *,
            controllers: Mapping[str, object] | None = None, information: str | None = None,
            **kwargs) -> ComparisonResult:
    """Run every case with every controller in **one** time loop.

    Parameters
    ----------
    cases : mapping or sequence of Case, optional
        Default :func:`paper_cases`. The keys of a mapping (else the case names) label the
        results.
    names : sequence of str
        Controllers by name (:func:`elevator_analysis.controllers.factory.controller`).
    controllers : mapping name → controller, optional
        Use these controller objects instead of building them by name.
    information : {"paper", "nominal", "weighing"}, optional
        The information level of the controllers built by name (default ``"paper"``;
        :mod:`~elevator_analysis.controllers.information`).
    **kwargs
        Passed to :func:`simulate_batch`.

    Returns
    -------
    ComparisonResult
        A ``dict`` ``{(case_key, controller_name): SimulationResult}`` in case-major order,
        with ``.plot()``, ``.to_pandas()`` and ``.to_csv()``.

    Examples
    --------
    >>> res = compare(paper_cases(h=5e-3, duration=2.0), ride=False)
    >>> sorted({name for _, name in res})
    ['fosmc', 'fosmc-obs', 'pi', 'pismc', 'pismc-obs']
    """
    if cases is None:
        cases = paper_cases()
    if isinstance(cases, Mapping):
        keys, case_list = list(cases), list(cases.values())
    else:
        case_list = list(cases)
        keys = [c.name for c in case_list]
    if controllers is None:
        from elevator_analysis.controllers.factory import controller as make

        controllers = {n: make(n, information=information) for n in names}
    else:
        if information is not None:
            raise ValueError("information applies to the controllers compare builds by name; "
                             "give the controller objects their own information")
        names = list(controllers)
    n = len(case_list)
    group = ControllerGroup([(controllers[name], n) for name in names])
    batch = simulate_batch(case_list * len(names), group, **kwargs)
    out = ComparisonResult()
    for ci, key in enumerate(keys):
        for ni, name in enumerate(names):
            out[(key, name)] = batch[ni * n + ci]
    return out


def comparison_rows(results: Mapping[tuple, SimulationResult]) -> list[dict]:
    """``[{"case", "controller", "mae", "rmse", "car_mae", "car_rmse", "peak_torque", …}]``.

    Errors in m/s, torques in N·m, ``rollback`` and ``stop_error`` in m, ``start_jerk`` in
    m/s³; one row per ``(case, controller)`` of :func:`compare`.

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}``, as :func:`compare` returns.

    Returns
    -------
    list of dict
        One row per ``(case, controller)``, in the order of ``results``.

    Examples
    --------
    >>> res = compare({1: paper_cases(h=5e-3, duration=1.0)[1]}, ["fosmc", "pi"], ride=False)
    >>> [(r["case"], r["controller"]) for r in comparison_rows(res)]
    [(1, 'fosmc'), (1, 'pi')]
    """
    rows = []
    for (case, name), r in results.items():
        m = r.metrics
        rows.append({"case": case, "controller": name,
                     **{k: m[k] for k in TABLE_METRICS},
                     "diverged": r.diverged})
    return rows


def reductions(results: Mapping[tuple, SimulationResult], ours: str = "fosmc-obs",
               benchmarks: Sequence[str] = ("fosmc", "pismc")) -> list[dict]:
    """Our reductions [%] of MAE and RMSE of ``ours`` against each benchmark, per case.

    Rows ``{"case", "metric", "versus", "ours", "paper"}`` with ``paper`` the paper's value
    (:data:`~elevator_analysis.simulation.cases.PAPER_REDUCTIONS`) for the paper's cases 1–4, else
    None.

    Parameters
    ----------
    results : mapping
        ``{(case, controller): SimulationResult}``, as :func:`compare` returns.
    ours : str
        The controller whose reductions are reported.
    benchmarks : sequence of str
        The controllers it is compared against.

    Returns
    -------
    list of dict
        One row per case, metric and benchmark.

    Examples
    --------
    >>> res = compare(paper_cases(h=5e-3, duration=2.0), ride=False)
    >>> rows = reductions(res)
    >>> rows[0]["case"], rows[0]["metric"], rows[0]["versus"], rows[0]["paper"]
    (1, 'mae', 'fosmc', 32.71)
    """
    from elevator_analysis.simulation.cases import PAPER_REDUCTIONS
    from elevator_analysis.simulation.metrics import reduction_percent

    cases = list(dict.fromkeys(case for case, _ in results))
    rows = []
    for case in cases:
        if (case, ours) not in results:
            continue
        for metric in ("mae", "rmse"):
            for other in benchmarks:
                if (case, other) not in results:
                    continue
                value = reduction_percent(results[(case, ours)].metrics[metric],
                                          results[(case, other)].metrics[metric])
                paper = PAPER_REDUCTIONS.get(case, {}).get((metric, other))
                rows.append({"case": case, "metric": metric, "versus": other,
                             "ours": value, "paper": paper})
    return rows
