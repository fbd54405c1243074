"""Pareto-front files: the fronts of `elevator-analysis tune --pareto`, and the gains of one point.

A front file holds, for each controller, its front points with their gains and metrics (the
JSON contract of ``tune --pareto``). The fronts shipped with the package are
:func:`shipped_fronts`. The tuning that makes them is :mod:`elevator_analysis.robustness.pareto`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis.controllers.gain_files import gains_from_dict

__all__ = ["Fronts", "FRONT_METRICS", "SHIPPED_LEVELS", "is_front_file", "check_fronts",
           "load_fronts", "fronts_level", "fronts_by_level", "shipped_fronts",
           "shipped_fronts_path", "shipped_seed_check", "front_point", "front_gains",
           "front_information", "gains_from_front_argument", "best_within"]


def is_front_file(data: Any) -> bool:
    """Whether parsed JSON ``data`` has the structure of a fronts file."""
    return (isinstance(data, Mapping) and isinstance(data.get("controllers"), Mapping)
            and all(isinstance(v, Mapping) and isinstance(v.get("front"), list)
                    for v in data["controllers"].values()))


FRONT_METRICS = ("rmse", "torque_variation", "car_rmse", "held_out_rmse",
                 "held_out_torque_variation", "held_out_car_rmse", "held_out_realistic_rmse",
                 "held_out_realistic_torque_variation", "held_out_realistic_car_rmse")
"""The metrics of a front point, as the JSON contract names them: the training means, the
held-out means on the ideal drive and on the realistic drive."""

_REQUIRED = FRONT_METRICS[:6]            # a file may lack the realistic drive's (null)

_METRIC_UNITS = {"rmse": "m/s", "torque_variation": "N·m", "car_rmse": "m/s",
                 "held_out_rmse": "m/s", "held_out_torque_variation": "N·m",
                 "held_out_car_rmse": "m/s", "held_out_realistic_rmse": "m/s",
                 "held_out_realistic_torque_variation": "N·m",
                 "held_out_realistic_car_rmse": "m/s"}


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)


def check_fronts(data: Mapping[str, Any], source: str = "fronts") -> None:
    """Check that every point of every front has its ``gains`` (a mapping of gain names to
    numbers) and each metric of :data:`FRONT_METRICS` (a number, or null for none).

    Raises
    ------
    ValueError
        Naming ``source``, the controller, the point and what is missing or wrong.

    Examples
    --------
    >>> check_fronts({"controllers": {"pi": {"front": [{"rmse": 1.0}]}}}, "f.json")
    Traceback (most recent call last):
    ...
    ValueError: f.json: front of 'pi', point 0: no 'gains' (a mapping of gain names to numbers)
    """
    for name, entry in data["controllers"].items():
        for k, pt in enumerate(entry["front"]):
            where = f"{source}: front of {name!r}, point {k}"
            if not isinstance(pt, Mapping):
                raise ValueError(f"{where} is a value of type {type(pt).__name__}, not a mapping")
            gains = pt.get("gains")
            if not isinstance(gains, Mapping) or not all(
                    isinstance(g, str) and _is_number(v) for g, v in gains.items()):
                raise ValueError(f"{where}: no 'gains' (a mapping of gain names to numbers)"
                                 if gains is None else
                                 f"{where}: 'gains' must map gain names to numbers, got "
                                 f"{gains!r:.60}")
            for m in FRONT_METRICS:
                if m not in pt and m in _REQUIRED:
                    raise ValueError(f"{where}: no {m!r} ({_METRIC_UNITS[m]})")
                if pt.get(m) is not None and not _is_number(pt[m]):
                    raise ValueError(f"{where}: {m!r} must be a number [{_METRIC_UNITS[m]}] "
                                     f"or null, got {pt[m]!r:.40}")


class Fronts(dict):
    """Pareto fronts in the JSON-contract structure: a plain ``dict`` that draws itself.

    ``{"controllers": {NAME: {"evaluations", "feasible", "front": [point, ...]}},
    "settings": {"information", "budgets", ...}}``, each point ``{"gains": {...}, "rmse",
    "torque_variation", "car_rmse"`` (the training means), ``"held_out_rmse",
    "held_out_torque_variation", "held_out_car_rmse"`` (ideal drive),
    ``"held_out_realistic_..."`` (realistic drive), and where they apply ``"margins"`` (the
    loop margins of a linear point) and ``"monte_carlo"`` (the out-of-spec rate of a point
    chosen within a budget)``}`` (errors in m/s, torque variations in N·m). Everything a
    dict does works as before.

    Examples
    --------
    >>> fr = shipped_fronts()
    >>> isinstance(fr, dict), "pismc" in fr["controllers"]
    (True, True)
    """

    def rows(self) -> list[dict[str, Any]]:
        """One row per front point: ``controller``, ``point`` (its index), the metrics.

        Returns
        -------
        list of dict
            The rows, controllers in file order, points in front order.

        Examples
        --------
        >>> r = shipped_fronts().rows()[0]
        >>> sorted(r)[:3], r["point"]
        (['car_rmse', 'controller', 'held_out_car_rmse'], 0)
        """
        return [{"controller": name, "point": k, **{m: p.get(m) for m in FRONT_METRICS}}
                for name, c in self["controllers"].items()
                for k, p in enumerate(c["front"])]

    def to_pandas(self):
        """The front points as a :class:`pandas.DataFrame`, one row per point.

        Columns are those of :meth:`to_csv`; ``attrs["units"]`` gives each metric's unit.

        Returns
        -------
        pandas.DataFrame
            Columns ``controller, point`` and the metrics.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install 'elevator-analysis[pandas]'``).

        Examples
        --------
        >>> df = shipped_fronts().to_pandas()
        >>> df.attrs["units"]["held_out_rmse"]
        'm/s'
        """
        from elevator_analysis._tabular import require_pandas, rows_frame

        require_pandas()
        return rows_frame(self.rows(), ["controller", "point", *FRONT_METRICS],
                          _METRIC_UNITS, {"settings": self.get("settings", {})})

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV text of :meth:`rows` (header ``controller, point`` and the metrics).

        Parameters
        ----------
        path : str or Path, optional
            Written atomically when given.

        Returns
        -------
        str
            The CSV text.

        Examples
        --------
        >>> shipped_fronts().to_csv().splitlines()[0].split(",")[:4]
        ['controller', 'point', 'rmse', 'torque_variation']
        """
        from elevator_analysis._tabular import rows_csv

        return rows_csv(self.rows(), ["controller", "point", *FRONT_METRICS], path)

    def plot(self, *, budgets: Sequence[float] = (), title: str | None = None,
             metric: str = "rmse", drive: str = "ideal"):
        """Held-out rim-speed (or car-speed) RMSE of every front against its training torque
        variation, log-log.

        The report's figure (:func:`elevator_analysis.plots.pareto.plot_fronts`).

        Parameters
        ----------
        budgets : sequence of float
            Torque-variation budgets [N·m] drawn as vertical lines.
        title : str, optional
            Figure title.
        metric : {"rmse", "car_rmse"}
            Rim-speed or car-speed RMSE.
        drive : {"ideal", "realistic"}
            The drive of the held-out values drawn.

        Returns
        -------
        matplotlib.figure.Figure
            Not shown.

        Examples
        --------
        >>> fig = shipped_fronts("weighing").plot(metric="car_rmse")
        >>> fig.axes[0].get_xscale(), fig.axes[0].get_yscale()
        ('log', 'log')
        """
        from elevator_analysis.plots.pareto import plot_fronts

        return plot_fronts(self, budgets=budgets, title=title, metric=metric, drive=drive)


def load_fronts(path: str | os.PathLike) -> Fronts:
    """Read a fronts file.

    Parameters
    ----------
    path : str or os.PathLike
        A JSON file written by ``elevator-analysis tune --pareto --out``.

    Returns
    -------
    dict
        ``{"settings", "controllers"}``, the JSON-contract structure of the file.

    Raises
    ------
    ValueError
        Not JSON, or not a fronts file (the message names the file).

    Examples
    --------
    >>> fr = load_fronts(shipped_fronts_path())
    >>> "fosmc-obs" in fr["controllers"]
    True
    """
    from elevator_analysis.io import read_json

    path = Path(path)
    data = read_json(path, "fronts")          # bounded, named errors
    if not is_front_file(data):
        raise ValueError(f"{path}: not a Pareto-front file (expected {{'controllers': "
                         "{NAME: {'front': [...]}}, 'settings': {...}})")
    check_fronts(data, str(path))
    return Fronts(data)


SHIPPED_LEVELS = ("paper", "nominal", "weighing")
"""The information levels whose fronts ship with the package, one file each."""


def _check_shipped_level(information) -> str:
    if not isinstance(information, str) or information not in SHIPPED_LEVELS:
        raise ValueError(f"information must be one of {list(SHIPPED_LEVELS)} (the levels whose "
                         f"fronts ship), got {information!r}")
    return information


def shipped_fronts_path(information: str = "paper") -> Path:
    """Path of the fronts shipped with the package for an information level.

    Parameters
    ----------
    information : {"paper", "nominal", "weighing"}
        The level every controller was tuned at (default ``"paper"``).

    Returns
    -------
    pathlib.Path
        The installed ``elevator_analysis/data/fronts-LEVEL.json``.

    Raises
    ------
    ValueError
        An unknown level.

    Examples
    --------
    >>> shipped_fronts_path().name, shipped_fronts_path("weighing").name
    ('fronts-paper.json', 'fronts-weighing.json')
    """
    level = _check_shipped_level(information)
    return Path(__file__).parent.parent / "data" / f"fronts-{level}.json"


def fronts_level(fronts: Mapping[str, Any], information: str, source: str = "fronts"
                 ) -> Mapping[str, Any]:
    """``fronts`` if every controller in it was tuned at ``information``, else
    ``ValueError`` naming the file and the level(s) it has.

    Examples
    --------
    >>> fronts_level(shipped_fronts("nominal"), "nominal")["settings"]["information"]
    'nominal'
    >>> fronts_level(shipped_fronts(), "weighing", "f.json")
    Traceback (most recent call last):
    ...
    ValueError: f.json has no fronts at information level 'weighing'; it has ['paper']
    """
    from elevator_analysis.controllers.information import check_level

    check_level(information)
    have = sorted({front_information(fronts, n) or "unstated" for n in fronts["controllers"]})
    if have != [information]:
        raise ValueError(f"{source} has no fronts at information level {information!r}; it "
                         f"has {have}")
    return fronts


def fronts_by_level(path: str | os.PathLike) -> dict[str, Fronts]:
    """The fronts ``elevator-analysis tune --pareto --out PATH`` wrote, by level.

    Parameters
    ----------
    path : str or os.PathLike
        A fronts file (one level, the one its ``settings["information"]`` states), or the
        ``--out`` name of ``--information all``, whose files are ``STEM-LEVEL.SUFFIX``
        beside it (each level found is read).

    Returns
    -------
    dict of str to Fronts
        ``{level: fronts}`` in the order of :data:`SHIPPED_LEVELS`.

    Raises
    ------
    ValueError
        No such file and no level's file beside it, a file that is not a fronts file, or
        one that does not state its level or is not of the level its name says.

    Examples
    --------
    >>> list(fronts_by_level(shipped_fronts_path("nominal")))
    ['nominal']
    >>> list(fronts_by_level(shipped_fronts_path().parent / "fronts.json"))
    ['paper', 'nominal', 'weighing']
    """
    from elevator_analysis.controllers.information import check_level

    path = Path(path)
    if path.is_file():
        fronts = load_fronts(path)
        level = fronts.get("settings", {}).get("information")
        if not isinstance(level, str):
            raise ValueError(f"{path} does not state the information level it was tuned at "
                             "(settings['information'])")
        return {check_level(level): fronts_level(fronts, level, str(path))}
    found = {}
    for level in SHIPPED_LEVELS:
        one = path.with_name(f"{path.stem}-{level}{path.suffix}")
        if one.is_file():
            found[level] = fronts_level(load_fronts(one), level, str(one))
    if not found:
        raise ValueError(f"{path}: no fronts file, nor any of "
                         f"{[f'{path.stem}-{lv}{path.suffix}' for lv in SHIPPED_LEVELS]} "
                         "beside it (`elevator-analysis tune --pareto --information all "
                         f"--out {path}` writes them)")
    return found


def shipped_fronts(information: str = "paper") -> Fronts:
    """The Pareto fronts shipped as package data for an information level, in the
    JSON-contract structure, with ``settings["information"] == information``.

    Computed by ``settings["command"]`` at ``settings["revision"]``; recompute with
    ``elevator-analysis tune --pareto --information all --out
    elevator_analysis/data/fronts.json`` (one file per level).

    Parameters
    ----------
    information : {"paper", "nominal", "weighing"}
        The level every controller was tuned at (default ``"paper"``).

    Returns
    -------
    Fronts
        ``{"settings", "controllers"}``, as :func:`load_fronts` reads it.

    Raises
    ------
    ValueError
        An unknown level, or a shipped file that is not of its level.

    Examples
    --------
    >>> fr = shipped_fronts("weighing")
    >>> sorted(fr) == ["controllers", "settings"], fr["settings"]["information"]
    (True, 'weighing')
    """
    path = shipped_fronts_path(information)
    return fronts_level(load_fronts(path), information, str(path))


def shipped_seed_check(information: str = "paper") -> Fronts:
    """The shipped fronts' tuning run again with another seed, everything else the same:
    each controller's points chosen within the budgets
    (:func:`~elevator_analysis.robustness.pareto_effort.chosen_points`), for
    :func:`~elevator_analysis.robustness.pareto_effort.seed_spread`.

    Written by ``studies/seed_check.py`` (``settings["command"]`` and ``settings["seed"]``
    say how), at the revision of the shipped fronts.

    Parameters
    ----------
    information : {"paper", "nominal", "weighing"}
        The level (default ``"paper"``).

    Returns
    -------
    Fronts
        ``{"settings", "controllers"}``; ``settings["chosen_only"]`` the budgets.

    Examples
    --------
    >>> check = shipped_seed_check("weighing")
    >>> check["settings"]["seed"] != shipped_fronts("weighing")["settings"]["seed"]
    True
    """
    path = shipped_fronts_path(information).with_name(f"seed-check-{information}.json")
    return fronts_level(load_fronts(path), information, str(path))


def front_point(fronts: Mapping[str, Any], name: str, *, point: int | None = None,
                max_torque_variation: float | None = None) -> dict[str, Any]:
    """One point of controller ``name``'s front: number ``point``, or the one chosen within a
    budget, :func:`best_within` ``max_torque_variation`` [N·m] (the lowest training rim RMSE
    among the points whose training torque variation is within it).

    Raises
    ------
    ValueError
        No front for ``name``, neither or both selectors, a bad ``point``, or no point
        within ``max_torque_variation``.
    """
    ctrls = fronts.get("controllers", {})
    if name not in ctrls:
        raise ValueError(f"the front file has no front for {name!r}; it has {sorted(ctrls)}")
    front = ctrls[name]["front"]
    if (point is None) == (max_torque_variation is None):
        raise ValueError("give exactly one of point (a front index) or max_torque_variation "
                         "[N·m] to pick a point of a front file")
    if point is not None:
        whole = (_is_number(point) and math.isfinite(point) and int(point) == point)
        if not whole or not 0 <= point < len(front):
            raise ValueError(f"point must be a whole number in [0, {len(front) - 1}] for "
                             f"{name!r} ({len(front)} front points), got {point!r}")
        chosen = front[int(point)]
        if not isinstance(chosen, Mapping) or not isinstance(chosen.get("gains"), Mapping):
            raise ValueError(f"point {int(point)} of the {name!r} front has no 'gains'")
        return chosen
    tv = float(max_torque_variation)
    if not (math.isfinite(tv) and tv > 0):
        raise ValueError(f"max_torque_variation must be in (0, inf) N·m, got "
                         f"{max_torque_variation!r}")
    best = best_within(front, tv)
    if best is None:
        least = min((p["torque_variation"] for p in front
                     if _finite(p.get("torque_variation"))), default=math.nan)
        raise ValueError(f"no point of the {name!r} front has a training torque variation "
                         f"within {tv:.4g} N·m; the smallest is {least:.4g} N·m")
    return best


def front_gains(path: str | os.PathLike, name: str, *, point: int | None = None,
                max_torque_variation: float | None = None) -> dict[str, float]:
    """The gains of one front point of a fronts file (see :func:`front_point`).

    Examples
    --------
    >>> from elevator_analysis.controllers.factory import controller
    >>> g = front_gains(shipped_fronts_path(), "pismc", max_torque_variation=1e6)
    >>> controller("pismc", gains=shipped_fronts_path(), max_torque_variation=1e6
    ...            ).gains.integral_gain == g["integral_gain"]
    True
    """
    p = front_point(load_fronts(path), name, point=point,
                    max_torque_variation=max_torque_variation)
    return dict(p["gains"])


# ----------------------------------------------------------------- equal effort
def _finite(v: Any) -> bool:
    return _is_number(v) and math.isfinite(v)


def _usable(front: Sequence[Mapping]) -> list[Mapping]:
    """The points with a result on the held-out cases: finite held-out RMSE and torque
    variation, not diverged (a NaN or a null is no result and is never chosen)."""
    out = []
    for k, p in enumerate(front):
        missing = [m for m in ("held_out_rmse", "held_out_torque_variation")
                   if not isinstance(p, Mapping) or m not in p]
        if missing:
            raise ValueError(f"front point {k} has no {missing[0]!r}")
        if (not p.get("held_out_diverged") and _finite(p["held_out_rmse"])
                and _finite(p["held_out_torque_variation"])):
            out.append(p)
    return out


def _trained(front: Sequence[Mapping]) -> list[Mapping]:
    """The points with a finite training result (rim RMSE and torque variation)."""
    out = []
    for k, p in enumerate(front):
        missing = [m for m in ("rmse", "torque_variation")
                   if not isinstance(p, Mapping) or m not in p]
        if missing:
            raise ValueError(f"front point {k} has no {missing[0]!r}")
        if _finite(p["rmse"]) and _finite(p["torque_variation"]):
            out.append(p)
    return out


def _held(front: Sequence[Mapping]) -> np.ndarray:
    pts = [(p["held_out_rmse"], p["held_out_torque_variation"]) for p in _usable(front)]
    return np.array(pts, dtype=float).reshape(-1, 2)


def front_information(fronts: Mapping[str, Any], name: str) -> str | None:
    """The information level the fronts file says controller ``name`` was tuned at
    (``settings["information"]``: one level, or one per controller), or None if it does
    not say."""
    info = fronts.get("settings", {}).get("information")
    if isinstance(info, Mapping):
        info = info.get(name)
    return info if isinstance(info, str) else None


def gains_from_front_argument(name: str, gains, point, max_torque_variation
                              ) -> tuple[dict[str, float], str | None] | None:
    """What :func:`~elevator_analysis.controllers.factory.controller` loads from ``gains=FILE``:
    the gains of the chosen front point and the information level the file states for
    ``name`` (:func:`front_information`) if ``FILE`` is a front file, ``None`` if it is a
    gains file (and no point was asked for).

    Raises
    ------
    ValueError
        ``point``/``max_torque_variation`` without a front file, or a file that is neither a
        gains file nor a front file, or a bad choice of point (:func:`front_point`).
    """
    asked = point is not None or max_torque_variation is not None
    if isinstance(gains, (str, os.PathLike)) and Path(gains).suffix.lower() == ".toml":
        if asked:
            raise ValueError(f"{os.fspath(gains)} is a TOML gains file, not a Pareto-front "
                             "file: point and max_torque_variation apply to front files only")
        return None
    if not isinstance(gains, (str, os.PathLike)):
        if asked:
            raise ValueError("point and max_torque_variation pick a point of a Pareto-front "
                             "file: give gains=FILE (from 'elevator-analysis tune --pareto')")
        return None
    from elevator_analysis.io import read_json

    path = Path(gains)
    data = read_json(path, "gains")           # bounded, named errors
    if is_front_file(data):
        check_fronts(data, str(path))
        if not asked:
            raise ValueError(f"{path} is a Pareto-front file: give point=K (0 to "
                             f"{len(data['controllers'].get(name, {}).get('front', [])) - 1}) "
                             "or max_torque_variation=TV [N·m] to pick one of its points")
        return (dict(front_point(data, name, point=point,
                                 max_torque_variation=max_torque_variation)["gains"]),
                front_information(data, name))
    try:
        gains_from_dict(data)
        is_gains = isinstance(data, Mapping)
    except ValueError:
        is_gains = False
    if not is_gains:
        raise ValueError(f"{path} is neither a gains file ({{controller: {{'gains': ...}}}}) "
                         "nor a Pareto-front file ({'controllers': {NAME: {'front': [...]}}})")
    if asked:
        raise ValueError(f"{path} is a gains file, not a Pareto-front file: point and "
                         "max_torque_variation apply to front files only")
    return None


def best_within(front: Sequence[Mapping], budget: float) -> dict | None:
    """The point chosen within a budget: the lowest **training** rim RMSE (``rmse``) among
    the points whose training torque variation (``torque_variation``) is ≤ ``budget``
    [N·m]; ``None`` if there is none.

    Held-out values never enter the choice (they are reported only), so the choice is
    reproducible from the training values alone. Points without a finite training result
    (NaN, null) are never chosen.

    Raises
    ------
    ValueError
        A point without ``rmse`` or ``torque_variation``.

    Examples
    --------
    >>> front = [{"rmse": float("nan"), "torque_variation": 1.0, "held_out_rmse": 0.1},
    ...          {"rmse": 0.2, "torque_variation": 2.0, "held_out_rmse": 0.9}]
    >>> best_within(front, 5.0)["rmse"]
    0.2
    """
    ok = [p for p in _trained(front) if p["torque_variation"] <= budget]
    return min(ok, key=lambda p: p["rmse"]) if ok else None
