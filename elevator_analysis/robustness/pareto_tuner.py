r"""The Pareto tuner: NSGA-II over one controller's search space, a generation one batch
simulation, and the fronts file it writes.

- **Objectives** (both minimised, over :func:`training_cases`: four cases with 1–2 mm/s
  speed noise, all starting from rest at brake release with no pre-torque): the mean
  rim-speed RMSE [m/s] and the mean torque total variation [N·m]. Each point also records
  its mean car-speed RMSE.
- **Constraints**, the same for all: no diverged run, and at most
  :data:`SATURATION_LIMIT` of the samples of any case at the torque limit (the effort limit).
  A violating candidate is infeasible and ranks behind every feasible one (pymoo's
  constraint domination).
- **Optimiser**: pymoo's NSGA-II with the same seed, the same population
  :data:`POPULATION` and the same number of generations ``budget // population`` for every
  controller. Each generation (population × training cases) is **one** batched
  :func:`~elevator_analysis.simulation.simulator.simulate_batch` call with per-run ``(B,)`` gains.
- **Front**: the feasible, non-dominated set of *all* evaluated candidates.
- **Held out**: every front point is then evaluated on :func:`heldout_cases`: the paper's
  four cases plus a step external torque and a noisier sensor (see there), with noise.

Examples

Examples
--------
>>> r = tune_pareto(["fosmc"], budget=8, population=4, duration=0.5, h=2e-3)  # doctest: +SKIP
"""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis.controllers import registry
from elevator_analysis.controllers.fronts import Fronts
from elevator_analysis.io import atomic_write_text, to_jsonable
from elevator_analysis.robustness.pareto_cases import heldout_cases, training_cases
from elevator_analysis.robustness.pareto_space import (
    BOUNDARY_LAYER_RANGE,
    SEARCH_FACTOR,
    SEARCH_SPACE,
    search_space,
)

__all__ = ["POPULATION", "DEFAULT_BUDGET", "SATURATION_LIMIT", "tune_pareto", "save_fronts"]

POPULATION = 50
"""NSGA-II population (and offspring per generation), the same for every controller."""

DEFAULT_BUDGET = 1000
"""Candidate gain sets evaluated per controller by default (20 generations of 50)."""

SATURATION_LIMIT = 0.01
"""Largest allowed share of any case's samples at the torque limit [-] (100 ms of a 10 s
ride): the effort-limit constraint."""

DIVERGED_OBJECTIVES = (10.0, 1e12)
"""Objectives [m/s, N·m] given to a candidate with a diverged run (it is infeasible anyway;
pymoo needs finite objectives)."""

# ----------------------------------------------------------------- evaluation
def _evaluate(name: str, gain_sets: Sequence[Mapping[str, float]], cases: Sequence,
              information: str = "paper") -> list[list[dict]]:
    """``metrics[p][m]`` of gain set ``p`` on case ``m`` at an information level: ONE batch
    simulation."""
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.robustness.sweep import _batch_metrics
    from elevator_analysis.simulation.simulator import simulate_batch

    P, M = len(gain_sets), len(cases)
    keys = list(gain_sets[0])
    per_run = {k: np.repeat(np.array([float(g[k]) for g in gain_sets]), M) for k in keys}
    fixed = {k: v[0] for k, v in per_run.items() if np.all(v == v[0])}
    # scalar where every run agrees (α0 must be a scalar; the rest may be (B,) arrays)
    args = {k: (fixed[k] if k in fixed else v) for k, v in per_run.items()}
    ctrl = controller(name, information=information, **args)
    batch = simulate_batch(list(cases) * P, ctrl, on_divergence="mark", ride=False,
                           store_signals=False)
    metrics = _batch_metrics(batch)
    return [metrics[p * M:(p + 1) * M] for p in range(P)]


def _summarise(ms: Sequence[Mapping]) -> dict[str, float]:
    """Mean metrics of one gain set over cases, and its constraint values."""
    diverged = sum(bool(m.get("diverged", False)) or not math.isfinite(float(m["rmse"]))
                   for m in ms)
    if diverged:
        rmse, tv = DIVERGED_OBJECTIVES
        return {"rmse": rmse, "torque_variation": tv, "car_rmse": rmse,
                "diverged": int(diverged), "saturated_fraction": 1.0}
    return {"rmse": float(np.mean([float(m["rmse"]) for m in ms])),
            "torque_variation": float(np.mean([float(m["torque_variation"]) for m in ms])),
            "car_rmse": float(np.mean([float(m["car_rmse"]) for m in ms])),
            "diverged": 0,
            "saturated_fraction": float(max(float(m.get("saturated_fraction", 0.0))
                                            for m in ms))}


def _non_dominated(F: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of ``F`` (minimisation), duplicates once."""
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    if len(F) == 0:
        return np.array([], dtype=int)
    _, first = np.unique(F, axis=0, return_index=True)
    first = np.sort(first)
    front = NonDominatedSorting().do(F[first], only_non_dominated_front=True)
    return first[np.sort(front)]


def _revision() -> str:
    try:
        root = Path(__file__).resolve().parents[1]
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                             capture_output=True, text=True, timeout=5, check=False)
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--",
                                "elevator_analysis"], capture_output=True, text=True,
                               timeout=5, check=False)
        if rev.returncode == 0:
            return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def _problem(name, sp, train, budget, progress, archive_x, archive_m):
    """The pymoo problem of one controller: a generation is ONE batch simulation."""
    from pymoo.core.problem import Problem

    class _Problem(Problem):
        def __init__(self):
            lo, hi = sp.bounds
            super().__init__(n_var=len(sp.dims), n_obj=2, n_ieq_constr=2, xl=lo, xu=hi)

        def _evaluate(self, X, out, *args, **kwargs):
            sets = sp.gains(X)
            ms = [_summarise(m) for m in _evaluate(name, sets, train)]
            archive_x.extend(np.asarray(X, dtype=float))
            archive_m.extend(ms)
            out["F"] = np.array([[m["rmse"], m["torque_variation"]] for m in ms])
            # G <= 0 is feasible: no diverged run; saturation within the effort limit
            out["G"] = np.array([[m["diverged"] - 0.5,
                                  m["saturated_fraction"] - SATURATION_LIMIT] for m in ms])
            if progress:
                feas = [m for m in archive_m if not m["diverged"]
                        and m["saturated_fraction"] <= SATURATION_LIMIT]
                best = min((m["rmse"] for m in feas), default=math.nan)
                progress(f"{name}: {len(archive_m)}/{budget} evaluations, "
                         f"{len(feas)} feasible, best RMSE {best:.4g} m/s")

    return _Problem()


def tune_pareto(names: Sequence[str] | None = None, *, budget: int = DEFAULT_BUDGET,
                seed: int = 0, population: int = POPULATION, h: float = 1e-3,
                duration: float = 10.0, params=None, progress=None) -> dict[str, Any]:
    """Pareto fronts of (rim-speed RMSE, torque total variation) per controller.

    Parameters
    ----------
    names : sequence of str, optional
        Controllers (default every registered one).
    budget : int
        Candidate gain sets per controller, a multiple of ``population`` and at least twice
        it; the same for every controller.
    seed : int
        Seed of NSGA-II and of its initial population (the same for every controller).
    population : int
        NSGA-II population, ≥ 4.
    h, duration : float
        Sample period [s] and run length [s] of the training and held-out cases.
    params : ElevatorParams, optional
        Nominal elevator of the cases.
    progress : callable, optional
        Called with one line per generation.

    Returns
    -------
    dict
        The JSON contract: ``{"controllers": {name: {"evaluations", "front": [{"gains",
        "rmse", "torque_variation", "car_rmse", "held_out_rmse",
        "held_out_torque_variation", "held_out_car_rmse"}, ...]}}, "settings": {...}}``,
        front points sorted by training torque variation.

    Raises
    ------
    ValueError
        Unknown controller, bad budget or population.

    Examples
    --------
    Minutes of simulation, so not run here:

    >>> fronts = tune_pareto(["pi"], budget=64, population=32)  # doctest: +SKIP
    >>> len(fronts["controllers"]["pi"]["front"]) >= 1  # doctest: +SKIP
    True
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    from elevator_analysis.errors import check_range

    names = list(dict.fromkeys(SEARCH_SPACE if names is None else names))
    for n in names:
        registry.spec(n)
    if not names:
        raise ValueError(f"give at least one controller to tune; registered: "
                         f"{list(SEARCH_SPACE)}")
    if int(population) != population or population < 4:
        raise ValueError(f"population must be a whole number >= 4, got {population!r}")
    if int(budget) != budget or budget < 2 * population or budget % population:
        raise ValueError(f"budget must be a multiple of the population ({population}) and at "
                         f"least {2 * population} evaluations, got {budget!r}")
    check_range("h", h, "s", 0.0, 0.1)
    check_range("duration", duration, "s", 0.0, 3600.0)
    revision = _revision()                # the code that makes the fronts, before it runs
    n_gen = int(budget) // int(population)
    train = training_cases(h, duration, params)
    held = heldout_cases(h, duration, params)
    out: dict[str, Any] = {"controllers": {}}
    timings = {}
    spaces = {}
    for name in names:
        t0 = time.perf_counter()
        sp = search_space(name)
        spaces[name] = sp
        archive_x: list[np.ndarray] = []
        archive_m: list[dict] = []

        problem = _problem(name, sp, train, budget, progress, archive_x, archive_m)
        rng = np.random.default_rng([int(seed), 12])
        lo, hi = sp.bounds
        init = rng.uniform(lo, hi, size=(int(population), len(sp.dims)))
        init[0] = sp.designed_x()                       # the designed gains compete
        algorithm = NSGA2(pop_size=int(population), sampling=init, eliminate_duplicates=True)
        # pymoo seeds the global random generators: keep the caller's streams untouched
        np_state, py_state = np.random.get_state(), random.getstate()  # noqa: NPY002
        try:
            minimize(problem, algorithm, ("n_gen", n_gen), seed=int(seed), verbose=False)
        finally:
            np.random.set_state(np_state)  # noqa: NPY002
            random.setstate(py_state)
        feasible = [i for i, m in enumerate(archive_m) if not m["diverged"]
                    and m["saturated_fraction"] <= SATURATION_LIMIT]
        F = np.array([[archive_m[i]["rmse"], archive_m[i]["torque_variation"]]
                      for i in feasible]).reshape(-1, 2)
        idx = [feasible[j] for j in _non_dominated(F)]
        idx.sort(key=lambda i: archive_m[i]["torque_variation"])
        gains = sp.gains(np.array([archive_x[i] for i in idx])) if idx else []
        held_m = ([_summarise(m) for m in _evaluate(name, gains, held)]
                  if gains else [])
        front = []
        for i, g, hm in zip(idx, gains, held_m, strict=True):
            m = archive_m[i]
            front.append({"gains": g, "rmse": m["rmse"],
                          "torque_variation": m["torque_variation"], "car_rmse": m["car_rmse"],
                          "held_out_rmse": hm["rmse"],
                          "held_out_torque_variation": hm["torque_variation"],
                          "held_out_car_rmse": hm["car_rmse"],
                          "held_out_diverged": hm["diverged"]})
        out["controllers"][name] = {"evaluations": len(archive_m), "feasible": len(feasible),
                                    "front": front}
        timings[name] = round(time.perf_counter() - t0, 2)
    import numpy
    import pymoo

    out["settings"] = {
        "optimiser": "pymoo NSGA2", "seed": int(seed), "budget": int(budget),
        "population": int(population), "generations": n_gen, "h": float(h),
        "duration": float(duration),
        # every controller is tuned at the default information level
        "information": {n: "paper" for n in out["controllers"]},
        "search_factor": SEARCH_FACTOR, "boundary_layer_range": list(BOUNDARY_LAYER_RANGE),
        "saturation_limit": SATURATION_LIMIT,
        "objectives": ["mean rim-speed RMSE [m/s]", "mean torque total variation [N·m]"],
        "constraints": ["no diverged run", f"saturated fraction <= {SATURATION_LIMIT:g} "
                                           "in every training case"],
        "search_space": {n: [{"gain": d.name, "kind": d.kind, "designed": d.designed,
                              "low": d.low, "high": d.high} for d in sp.dims]
                         for n, sp in spaces.items()},
        "training": [c.name for c in train], "heldout": [c.name for c in held],
        "seconds": timings,
        "versions": {"elevator_analysis": _package_version(), "numpy": numpy.__version__,
                     "pymoo": pymoo.__version__},
        "revision": revision,
        "command": (f"elevator-analysis tune --pareto --budget {int(budget)} --seed {int(seed)}"
                    f" --h {h:g} --duration {duration:g} --out FILE"),
    }
    return Fronts(out)


def _package_version() -> str:
    from elevator_analysis import __version__

    return __version__


# ----------------------------------------------------------------- files


def save_fronts(path: str | os.PathLike, fronts: Mapping[str, Any]) -> Path:
    """Write fronts (the JSON contract) atomically; floats round-trip exactly.

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file to write.
    fronts : mapping
        Fronts in the JSON contract (:func:`tune_pareto`'s result).

    Returns
    -------
    pathlib.Path
        The path written.

    Examples
    --------
    >>> import tempfile
    >>> from elevator_analysis.controllers.fronts import load_fronts, shipped_fronts
    >>> path = save_fronts(Path(tempfile.mkdtemp()) / "fronts.json", shipped_fronts())
    >>> load_fronts(path) == shipped_fronts()
    True
    """
    path = Path(path)
    atomic_write_text(path, json.dumps(to_jsonable(fronts), indent=None, separators=(",", ":"))
                      + "\n")
    return path
