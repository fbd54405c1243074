r"""The Pareto tuner: NSGA-II over one controller's search space on the drive as built, over
the elevators it may meet, and the fronts file it writes (docs: theory/laws, the fair
comparison).

- **Information.** Every controller is tuned at one information level
  (:mod:`~elevator_analysis.controllers.information`), the same for all of them.
- **Training runs** (:func:`~elevator_analysis.robustness.pareto_cases.training_cases`):
  eight elevators drawn from the uncertainty, on the realistic drive with a drawn
  load-weighing error, the same draws and noise for every controller and candidate.
- **Objectives** (both minimised): the mean over the training runs of the rim-speed RMSE
  [m/s] and of the torque total variation [N·m]. Each point also records its mean
  car-speed RMSE.
- **Constraints**, the same for all: a candidate is infeasible if any training run is out
  of :class:`~elevator_analysis.simulation.spec.Spec`, or if any robustness run
  (:func:`~elevator_analysis.robustness.pareto_cases.robustness_cases`: one more sample of
  delay; rope EA and sheave inertia at the corners of their ranges) is. The robustness runs
  are made only for candidates whose training runs are all in spec (cheaper); a candidate
  without them counts one robustness violation. Infeasible candidates rank behind every
  feasible one (pymoo's constraint domination).
- **Optimiser**: pymoo's NSGA-II with the same seed, the same population
  :data:`POPULATION` and the same number of generations ``budget // population`` for every
  controller. Each generation's training runs (population × draws) are **one** batched
  :func:`~elevator_analysis.simulation.simulator.simulate_batch` call with per-run ``(B,)``
  gains, its robustness runs one more.
- **Front**: the feasible, non-dominated set of *all* evaluated candidates.
- **Held out**: every front point is then run on the held-out cases on the ideal and on the
  realistic drive (reported, never used to choose); the PI's points and PISMC's with a
  boundary layer carry their loop margins; the point chosen within each budget (by the
  training objective, :func:`~elevator_analysis.controllers.fronts.best_within`) carries
  its out-of-spec rate over fresh Monte Carlo draws.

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
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from pymoo.core.callback import Callback
from pymoo.core.problem import Problem

from elevator_analysis.controllers import registry
from elevator_analysis.controllers.fronts import Fronts, best_within
from elevator_analysis.controllers.information import check_level
from elevator_analysis.io import atomic_write_text, to_jsonable
from elevator_analysis.robustness.pareto_cases import (
    BUDGET_FACTORS,
    MONTE_CARLO_SEED,
    TRAINING_DRAWS,
    TRAINING_SEED,
    WEIGHING_ERROR,
    heldout_cases,
    monte_carlo_cases,
    robustness_cases,
    torque_budgets,
    training_cases,
)
from elevator_analysis.robustness.pareto_space import (
    BOUNDARY_LAYER_RANGE,
    SEARCH_FACTOR,
    SEARCH_SPACE,
    SearchSpace,
    inertia_ratio,
    search_space,
)
from elevator_analysis.simulation.spec import Spec, out_of_spec_rate

__all__ = ["POPULATION", "DEFAULT_BUDGET", "MONTE_CARLO_RUNS", "MARGIN_DRIVE", "ParetoProblem",
           "ProgressCallback", "tune_pareto", "save_fronts", "add_margins"]

POPULATION = 50
"""NSGA-II population (and offspring per generation), the same for every controller."""

DEFAULT_BUDGET = 1000
"""Candidate gain sets evaluated per controller by default (20 generations of 50)."""

MONTE_CARLO_RUNS = 64
"""Fresh elevators a chosen point is run on for its out-of-spec rate."""

DIVERGED_OBJECTIVES = (10.0, 1e12)
"""Objectives [m/s, N·m] given to a candidate with a diverged run (it is infeasible anyway;
pymoo needs finite objectives)."""


# ----------------------------------------------------------------- evaluation
def _evaluate(name: str, gain_sets: Sequence[Mapping[str, float]], cases: Sequence,
              information: str = "paper", design=None) -> list[list[dict]]:
    """``metrics[p][m]`` of gain set ``p`` on case ``m`` at an information level, the laws'
    nominal elevator ``design`` (None: the nominal one): ONE batch simulation."""
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.robustness.sweep import _batch_metrics
    from elevator_analysis.simulation.simulator import simulate_batch

    P, M = len(gain_sets), len(cases)
    keys = list(gain_sets[0])
    per_run = {k: np.repeat(np.array([float(g[k]) for g in gain_sets]), M) for k in keys}
    fixed = {k: v[0] for k, v in per_run.items() if np.all(v == v[0])}
    # scalar where every run agrees (α0 must be a scalar; the rest may be (B,) arrays)
    args = {k: (fixed[k] if k in fixed else v) for k, v in per_run.items()}
    ctrl = controller(name, information=information, design=design, **args)
    batch = simulate_batch(list(cases) * P, ctrl, on_divergence="mark", ride=False,
                           store_signals=False)
    metrics = _batch_metrics(batch)
    return [metrics[p * M:(p + 1) * M] for p in range(P)]


def _summarise(ms: Sequence[Mapping], spec: Spec | None = None) -> dict[str, Any]:
    """Mean metrics of one gain set over its runs, and how many of them are out of spec."""
    spec = spec or Spec()
    violated = [spec.check(m) for m in ms]
    out_of_spec = sum(bool(v) for v in violated)
    criteria = sorted({c for v in violated for c in v})
    diverged = sum("diverged" in v for v in violated)
    if diverged:
        rmse, tv = DIVERGED_OBJECTIVES
        return {"rmse": rmse, "torque_variation": tv, "car_rmse": rmse,
                "diverged": int(diverged), "out_of_spec": int(out_of_spec),
                "violations": criteria}
    return {"rmse": float(np.mean([float(m["rmse"]) for m in ms])),
            "torque_variation": float(np.mean([float(m["torque_variation"]) for m in ms])),
            "car_rmse": float(np.mean([float(m["car_rmse"]) for m in ms])),
            "diverged": 0, "out_of_spec": int(out_of_spec), "violations": criteria}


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


# ----------------------------------------------------------------- the pymoo problem
class ParetoProblem(Problem):
    """One controller's tuning problem: a generation is one batch of its training runs and
    one of the robustness runs of the candidates whose training runs are all in spec.

    Every evaluated candidate is appended to :attr:`archive_x` (decision vectors) and
    :attr:`archive` (its training summary, with ``"robust_out_of_spec"``, the number of
    robustness runs out of spec, or None when they were not run).

    Parameters
    ----------
    name : str
        The controller.
    space : SearchSpace
        Its decision variables.
    train, robust : sequence of Case
        Training runs and robustness runs (the same for every candidate).
    information : str
        The information level.
    spec : Spec
        What a run in spec is.
    design : ElevatorParams, optional
        The elevator the laws' nominal model knows (None: the nominal one).
    """

    def __init__(self, name: str, space: SearchSpace, train: Sequence, robust: Sequence,
                 information: str, spec: Spec, design=None):
        lo, hi = space.bounds
        super().__init__(n_var=len(space.dims), n_obj=2, n_ieq_constr=2, xl=lo, xu=hi)
        self.name, self.space, self.train, self.robust = name, space, list(train), list(robust)
        self.information, self.spec, self.design = information, spec, design
        self.archive_x: list[np.ndarray] = []
        self.archive: list[dict[str, Any]] = []

    def _evaluate(self, X, out, *args, **kwargs):
        sets = self.space.gains(X)
        ms = [_summarise(m, self.spec)
              for m in _evaluate(self.name, sets, self.train, self.information, self.design)]
        clean = [i for i, m in enumerate(ms) if m["out_of_spec"] == 0]
        for m in ms:
            m["robust_out_of_spec"] = None
        if clean and self.robust:
            runs = _evaluate(self.name, [sets[i] for i in clean], self.robust, self.information,
                             self.design)
            for i, rm in zip(clean, runs, strict=True):
                ms[i]["robust_out_of_spec"] = sum(bool(self.spec.check(m)) for m in rm)
        elif clean:
            for i in clean:
                ms[i]["robust_out_of_spec"] = 0
        self.archive_x.extend(np.asarray(X, dtype=float))
        self.archive.extend(ms)
        out["F"] = np.array([[m["rmse"], m["torque_variation"]] for m in ms])
        # G <= 0 is feasible: no training run out of spec; no robustness run out of spec
        # (a candidate whose robustness runs were not made counts one)
        out["G"] = np.array([[m["out_of_spec"] - 0.5,
                              (1 if m["robust_out_of_spec"] is None
                               else m["robust_out_of_spec"]) - 0.5] for m in ms])


def _feasible(m: Mapping[str, Any]) -> bool:
    return m["out_of_spec"] == 0 and m["robust_out_of_spec"] == 0


class ProgressCallback(Callback):
    """Reports one line per generation from the problem's archive.

    Parameters
    ----------
    budget : int
        The evaluations the tuning will make (for the "k/budget" count).
    progress : callable or None
        Called with each line (None: nothing is reported).
    """

    def __init__(self, budget: int, progress: Callable[[str], Any] | None):
        super().__init__()
        self.budget, self.report = int(budget), progress

    def notify(self, algorithm):
        """Report the archive of ``algorithm.problem`` after a generation."""
        if self.report is None:
            return
        p = algorithm.problem
        feas = [m for m in p.archive if _feasible(m)]
        best = min((m["rmse"] for m in feas), default=math.nan)
        self.report(f"{p.name} ({p.information}): {len(p.archive)}/{self.budget} evaluations, "
                    f"{len(feas)} feasible, best RMSE {best:.4g} m/s")


# ----------------------------------------------------------------- a front's points
def _held_out_fields(ms: Sequence[Mapping], spec: Spec, prefix: str) -> dict[str, Any]:
    s = _summarise(ms, spec)
    return {f"{prefix}rmse": s["rmse"], f"{prefix}torque_variation": s["torque_variation"],
            f"{prefix}car_rmse": s["car_rmse"], f"{prefix}diverged": s["diverged"],
            f"{prefix}out_of_spec": s["out_of_spec"]}


MARGIN_DRIVE = "realistic"
"""The drive of the stored loop margins: the one the fronts are trained on."""


def _margins(name: str, gains: Mapping[str, float], information: str, params, h: float
             ) -> dict[str, Any] | None:
    """The worst loop margins of a linear point (the PI; PISMC with φ > 0) over payload
    {0, half, rated} × car position {bottom, top} on the realistic drive, else None (the
    margins' own rule of which laws are linear at e = 0)."""
    from elevator_analysis.simulation.drive import drive_by_name
    from elevator_analysis.verification.margins import loop_margins

    m = loop_margins(name, dict(gains), params=params, information=information, h=h,
                     drive=drive_by_name(MARGIN_DRIVE))
    if not m.applicable:
        return None

    def finite(v):                 # JSON has no infinity: a margin without a crossing is null
        return float(v) if isinstance(v, int | float) and math.isfinite(v) else None

    worst = {k: {kk: finite(vv) for kk, vv in w.items()} for k, w in m.worst.items()}
    return {"gain_margin": finite(m.gain_margin), "phase_margin": finite(m.phase_margin),
            "modulus_margin": finite(m.modulus_margin), "stable": bool(m.stable),
            "worst": worst, "drive": MARGIN_DRIVE}


def add_margins(fronts: Mapping[str, Any], params=None) -> int:
    """Store the loop margins of every linear front point of ``fronts`` (in place), as
    :func:`tune_pareto` does; returns how many points got them.

    Examples
    --------
    >>> add_margins({"controllers": {"fosmc": {"front": [{"gains": {}}]}},
    ...              "settings": {"information": "paper", "h": 1e-3}})
    0
    """
    st = fronts.get("settings", {})
    level, h = st.get("information", "paper"), float(st.get("h", 1e-3))
    n = 0
    for name, entry in fronts["controllers"].items():
        for p in entry["front"]:
            m = _margins(name, p["gains"], level, params, h)
            if m is not None:
                p["margins"] = m
                n += 1
    if n and isinstance(fronts.get("settings"), dict):
        fronts["settings"]["margins"] = (
            "python-control (elevator_analysis.verification.margins.loop_margins): worst "
            "gain, phase and modulus margins over payload 0, half and rated × car at the "
            f"bottom and the top, coupled model, {MARGIN_DRIVE} drive; for the PI and PISMC "
            f"with φ > 0; code revision {_revision()}")
    return n


def _monte_carlo(name: str, gains: Mapping[str, float], cases: Sequence, information: str,
                 spec: Spec, design=None) -> dict[str, Any]:
    """Out-of-spec rate (divergence as its part, and per criterion) over ``cases``."""
    ms = _evaluate(name, [dict(gains)], cases, information, design)[0]
    rate = out_of_spec_rate(ms, spec)
    crit = {c: rate[c] for c in ("diverged", *spec.limits) if rate[c] > 0}
    return {"runs": rate["runs"], "out_of_spec_rate": rate["out_of_spec"],
            "diverged_rate": rate["diverged"], "criteria": crit,
            "rmse_median": float(np.nanmedian([float(m["rmse"]) for m in ms])),
            "car_rmse_median": float(np.nanmedian([float(m["car_rmse"]) for m in ms]))}


def _front(problem: ParetoProblem, held: Sequence, held_real: Sequence, mc: Sequence,
           budgets: Sequence[float], params, h: float) -> tuple[list[dict], int]:
    """The front points of a finished tuning, with held-out results, margins and, at the
    point chosen within each budget, the Monte Carlo out-of-spec rate."""
    name, level, spec = problem.name, problem.information, problem.spec
    arch = problem.archive
    feasible = [i for i, m in enumerate(arch) if _feasible(m)]
    F = np.array([[arch[i]["rmse"], arch[i]["torque_variation"]]
                  for i in feasible]).reshape(-1, 2)
    idx = [feasible[j] for j in _non_dominated(F)]
    idx.sort(key=lambda i: arch[i]["torque_variation"])
    gains = problem.space.gains(np.array([problem.archive_x[i] for i in idx])) if idx else []
    both = list(held) + list(held_real)
    runs = _evaluate(name, gains, both, level, problem.design) if gains else []
    front = []
    for i, g, ms in zip(idx, gains, runs, strict=True):
        m = arch[i]
        point = {"gains": g, "rmse": m["rmse"], "torque_variation": m["torque_variation"],
                 "car_rmse": m["car_rmse"],
                 **_held_out_fields(ms[:len(held)], spec, "held_out_"),
                 **_held_out_fields(ms[len(held):], spec, "held_out_realistic_")}
        margins = _margins(name, g, level, params, h)
        if margins is not None:
            point["margins"] = margins
        front.append(point)
    for b in budgets:
        chosen = best_within(front, b)
        if chosen is not None and "monte_carlo" not in chosen:
            chosen["monte_carlo"] = _monte_carlo(name, chosen["gains"], mc, level, spec,
                                                 problem.design)
    return front, len(feasible)


def _why(archive: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """How many candidates broke each criterion on a training run, and how many clean in
    training failed a robustness run: why a front is small or empty."""
    crit: dict[str, int] = {}
    for m in archive:
        for c in m["violations"]:
            crit[c] = crit.get(c, 0) + 1
    return {"training_violations": dict(sorted(crit.items(), key=lambda kv: -kv[1])),
            "robustness_failures": sum(bool(m["robust_out_of_spec"]) for m in archive
                                       if m["out_of_spec"] == 0)}


# ----------------------------------------------------------------- the tuning
def tune_pareto(names: Sequence[str] | None = None, *, budget: int = DEFAULT_BUDGET,
                seed: int = 0, population: int = POPULATION, h: float = 1e-3,
                duration: float | None = None, params=None,
                information: str | Sequence[str] = "paper", draws: int = TRAINING_DRAWS,
                monte_carlo_runs: int = MONTE_CARLO_RUNS, spec: Spec | None = None,
                progress=None, trip=None) -> Fronts | dict[str, Fronts]:
    """Pareto fronts of (rim-speed RMSE, torque total variation) per controller, at one
    information level (module docstring).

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
        Sample period [s] and run length [s] of every run (default duration: the trip's
        :attr:`~elevator_analysis.Trip.run_duration`, 10 s on the paper's trip).
    params : ElevatorParams, optional
        Nominal elevator the runs are drawn around (recorded as ``settings["params"]``).
    information : {"paper", "nominal", "weighing", "all"} or sequence of them
        The information level of every controller; ``"all"`` (every level) or a sequence of
        levels tunes at each in turn, as ``tune --pareto --information all`` does.
    draws : int
        Training elevators per candidate, ≥ 8 for a comparison (fewer only for tests).
    monte_carlo_runs : int
        Fresh elevators the point chosen within each budget is run on, ≥ 1.
    spec : Spec, optional
        What a run in spec is (default ``Spec()``).
    progress : callable, optional
        Called with one line per generation.
    trip : Trip, optional
        The trips every training, robustness, held-out and Monte Carlo run rides (default
        the paper's profiles; recorded as ``settings["trip"]``).

    Returns
    -------
    Fronts
        The JSON contract: ``{"controllers": {name: {"evaluations", "feasible", "front":
        [{"gains", "rmse", "torque_variation", "car_rmse", "held_out_rmse",
        "held_out_torque_variation", "held_out_car_rmse", "held_out_realistic_rmse", ...,
        "margins"?, "monte_carlo"?}, ...]}}, "settings": {...}}`` with
        ``settings["information"] == information``, ``settings["budgets"]``, the elevator
        ``settings["params"]`` and the trip ``settings["trip"]``; front points sorted by
        training torque variation. For ``"all"`` or a sequence of levels, ``{level:
        Fronts}`` in that order.

    Raises
    ------
    ValueError
        Unknown controller or level, bad budget, population, draws or Monte Carlo runs.

    Examples
    --------
    Minutes of simulation, so not run here:

    >>> fronts = tune_pareto(["pi"], budget=64, population=32)  # doctest: +SKIP
    >>> fronts["settings"]["information"]  # doctest: +SKIP
    'paper'
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    from elevator_analysis.controllers.information import LEVELS
    from elevator_analysis.errors import check_range
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.profiles.trip import Trip

    if information == "all" or (isinstance(information, Sequence)
                                and not isinstance(information, str)):
        levels = list(LEVELS) if information == "all" else list(dict.fromkeys(information))
        if not levels:
            raise ValueError(f"information: give at least one level of {list(LEVELS)}")
        for lv in levels:
            check_level(lv)
        return {lv: tune_pareto(names, budget=budget, seed=seed, population=population, h=h,
                                duration=duration, params=params, information=lv,
                                draws=draws, monte_carlo_runs=monte_carlo_runs, spec=spec,
                                progress=progress, trip=trip) for lv in levels}
    names = list(dict.fromkeys(SEARCH_SPACE if names is None else names))
    for n in names:
        registry.spec(n)
    if not names:
        raise ValueError(f"give at least one controller to tune; registered: "
                         f"{list(SEARCH_SPACE)}")
    check_level(information)
    if int(population) != population or population < 4:
        raise ValueError(f"population must be a whole number >= 4, got {population!r}")
    if int(budget) != budget or budget < 2 * population or budget % population:
        raise ValueError(f"budget must be a multiple of the population ({population}) and at "
                         f"least {2 * population} evaluations, got {budget!r}")
    if int(monte_carlo_runs) != monte_carlo_runs or monte_carlo_runs < 1:
        raise ValueError(f"monte_carlo_runs must be a whole number >= 1, got "
                         f"{monte_carlo_runs!r}")
    params = ElevatorParams() if params is None else params
    trip = Trip() if trip is None else trip
    if not isinstance(params, ElevatorParams):
        raise ValueError(f"params must be ElevatorParams, got {type(params).__name__}")
    if not isinstance(trip, Trip):
        raise ValueError(f"trip must be a Trip, got {type(trip).__name__}")
    duration = trip.run_duration if duration is None else duration
    check_range("h", h, "s", 0.0, 0.1)
    check_range("duration", duration, "s", 0.0, 3600.0)
    spec = spec or Spec()
    revision = _revision()                # the code that makes the fronts, before it runs
    n_gen = int(budget) // int(population)
    train = training_cases(h, duration, params, draws, trip)
    robust = robustness_cases(train, params)
    held = heldout_cases(h, duration, params, "ideal", trip)
    held_real = heldout_cases(h, duration, params, "realistic", trip)
    mc = monte_carlo_cases(int(monte_carlo_runs), h, duration, params, trip)
    budgets = torque_budgets(train)       # fixed here, before any candidate runs
    out: dict[str, Any] = {"controllers": {}}
    timings, spaces = {}, {}
    for name in names:
        t0 = time.perf_counter()
        sp = search_space(name, information, params, trip)
        spaces[name] = sp
        problem = ParetoProblem(name, sp, train, robust, information, spec,
                                None if params == ElevatorParams() else params)
        rng = np.random.default_rng([int(seed), 12])
        lo, hi = sp.bounds
        init = rng.uniform(lo, hi, size=(int(population), len(sp.dims)))
        init[0] = sp.designed_x()                       # the designed gains compete
        algorithm = NSGA2(pop_size=int(population), sampling=init, eliminate_duplicates=True)
        callback = ProgressCallback(budget, progress)
        # pymoo seeds the global random generators: keep the caller's streams untouched
        np_state, py_state = np.random.get_state(), random.getstate()  # noqa: NPY002
        try:
            minimize(problem, algorithm, ("n_gen", n_gen), seed=int(seed), verbose=False,
                     callback=callback)
        finally:
            np.random.set_state(np_state)  # noqa: NPY002
            random.setstate(py_state)
        front, n_feasible = _front(problem, held, held_real, mc, budgets, params, h)
        out["controllers"][name] = {"evaluations": len(problem.archive),
                                    "feasible": n_feasible, **_why(problem.archive),
                                    "front": front}
        timings[name] = round(time.perf_counter() - t0, 2)
    out["settings"] = _settings(locals_=dict(
        seed=seed, budget=budget, population=population, n_gen=n_gen, h=h,
        duration=duration, information=information, spec=spec, spaces=spaces, train=train,
        robust=robust, held=held, held_real=held_real, mc=mc, budgets=budgets,
        timings=timings, revision=revision, draws=draws, params=params, trip=trip))
    return Fronts(out)


def _settings(locals_: Mapping[str, Any]) -> dict[str, Any]:
    import numpy
    import pymoo

    v = locals_
    spec = v["spec"]
    n_train = len(v["train"])
    cmd_level = f" --information {v['information']}"
    from elevator_analysis.model.params import ElevatorParams

    if v["params"] != ElevatorParams() or not v["trip"].is_paper:
        cmd_level += " --config CONFIG"
    return {
        "optimiser": "pymoo NSGA2", "seed": int(v["seed"]), "budget": int(v["budget"]),
        "population": int(v["population"]), "generations": v["n_gen"], "h": float(v["h"]),
        "duration": float(v["duration"]),
        "information": v["information"],
        "params": v["params"].to_dict(),
        "trip": v["trip"].to_dict(),
        "search_factor": SEARCH_FACTOR, "boundary_layer_range": list(BOUNDARY_LAYER_RANGE),
        "search_rule": ("every loop gain log-uniform in [g0 / (search_factor · r), "
                        "search_factor · g0], g0 its designed value, r = J_n/J of the level "
                        f"({inertia_ratio(v['information'], v['params']):.4g})"),
        "objectives": [f"mean rim-speed RMSE over the {n_train} training runs [m/s]",
                       f"mean torque total variation over the {n_train} training runs [N·m]"],
        "constraints": [
            f"every training run in spec ({spec.describe()}; diverged runs out of spec)",
            "every robustness run in spec: each training run with one more sample of delay, "
            "and each with rope EA and sheave inertia at a corner of their ranges (corner "
            "i mod 4); checked only for candidates whose training runs are all in spec"],
        "spec": {"limits": spec.limits, "text": spec.describe()},
        "training": {"runs": [c.name for c in v["train"]], "seed": TRAINING_SEED,
                     "draws": int(v["draws"]),
                     "drive": "realistic_drive(), load_weighing_error uniform in "
                              f"±{WEIGHING_ERROR:g} of the rated load",
                     "sampling": "Latin hypercube of Uncertainty.around(params); comfort "
                                 "profile for even draws, fast for odd"},
        "robustness": [c.name for c in v["robust"]],
        "heldout": [c.name for c in v["held"]],
        "heldout_realistic": [c.name for c in v["held_real"]],
        "monte_carlo": {"runs": len(v["mc"]), "seed": MONTE_CARLO_SEED,
                        "where": "the point chosen within each budget"},
        "budgets": [float(b) for b in v["budgets"]],
        "budget_rule": (f"{and_list(f'{f:g}' for f in BUDGET_FACTORS)} times the mean torque "
                        "total variation of the ideal feed-forward torque of the reference "
                        "on the training runs, fixed before tuning"),
        "selection": "within a budget on the training torque variation, the lowest training "
                     "rim-speed RMSE; held-out values are reported only",
        "search_space": {n: [{"gain": d.name, "kind": d.kind, "designed": d.designed,
                              "low": d.low, "high": d.high} for d in sp.dims]
                         for n, sp in v["spaces"].items()},
        "seconds": v["timings"],
        "versions": {"elevator_analysis": _package_version(), "numpy": numpy.__version__,
                     "pymoo": pymoo.__version__},
        "revision": v["revision"],
        "command": (f"elevator-analysis tune --pareto --budget {int(v['budget'])} --seed "
                    f"{int(v['seed'])} --h {v['h']:g} --duration {v['duration']:g}"
                    f"{cmd_level} --out FILE"),
    }


def and_list(words) -> str:
    """``"a, b and c"`` of ``words`` (for generated sentences).

    Examples
    --------
    >>> and_list(["PI", "PISMC", "FOSMC"])
    'PI, PISMC and FOSMC'
    """
    w = list(words)
    return w[0] if len(w) == 1 else ", ".join(w[:-1]) + " and " + w[-1]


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
