"""Single-objective tuning: one optimiser, one objective, one budget.

It is not the fair comparison, which is :mod:`elevator_analysis.robustness.pareto`: its one
objective carries a torque-variation budget that no sign law whose switching gain covers the
disturbance can meet. It serves ``elevator-analysis tune`` without ``--pareto`` and its
gains files.


Every controller is tuned by the same procedure:

- **Decision variables**: the natural logarithms of the controller's positive gains listed in
  :data:`TUNABLE_GAINS` (exponents and fractional orders stay at their defaults), searched
  within a factor :data:`SEARCH_FACTOR` of the defaults.
- **Objective**: the mean rim-speed RMSE [m/s] over the training cases
  (:func:`training_cases`: payloads 160/800/1440 kg, comfort profile, nominal plant, 1 mm/s
  sensor noise), plus exterior penalties that act as constraints: the mean fraction of samples
  at the torque limit (peak torque within the limit) and the relative excess of the torque
  total variation over a budget :data:`TORQUE_VARIATION_BUDGET` [N·m], each weighted by
  :data:`PENALTY_WEIGHT` [m/s]; a diverged run costs :data:`DIVERGED_COST`.
- **Optimiser**: :func:`scipy.optimize.differential_evolution` with a seed, a fixed
  population of :data:`POPULATION` candidates (the defaults are one of them) and
  ``maxiter = budget // POPULATION - 1`` generations, no polishing, so every controller uses
  exactly the same number of candidate evaluations. Each generation is **one** batch
  simulation: the population × training cases run as ``B = P·M`` loops with per-run gains
  (``(B,)`` arrays).
- **Held-out check**: the tuned and default gains are compared on :func:`heldout_cases`
  (the paper's four cases: payloads 0/325/325/1300 kg on the comfort and fast profiles),
  none of which is in the training set.

Tuned gains are stored with :func:`save_tuned_gains` as JSON (``{controller: gains.to_dict()}``)
and read with :func:`load_tuned_gains`; no tuned gains ship with the package.

Examples
--------
>>> r = tune("fosmc", budget=20, duration=2.0, h=2e-3)    # doctest: +SKIP
>>> r.objective <= r.objective_before                     # doctest: +SKIP
True
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis.io import atomic_write_text

__all__ = [
    "TUNABLE_GAINS",
    "TuningResult",
    "tune",
    "evaluate_gains",
    "training_cases",
    "heldout_cases",
    "save_tuned_gains",
    "load_tuned_gains",
]

_FOSMC_TUNED = ("surface_weight", "low_power_gain", "high_power_gain", "reaching_gain",
                "switching_gain")
TUNABLE_GAINS: dict[str, tuple[str, ...]] = {
    "fosmc-obs": _FOSMC_TUNED,
    "fosmc": _FOSMC_TUNED,
    "pismc": ("integral_gain", "switching_gain"),
    "pismc-obs": ("integral_gain", "switching_gain"),
    "pi": ("proportional_gain", "integral_gain"),
}
"""Gains searched per controller (every name of
:data:`~elevator_analysis.controllers.speed.CONTROLLER_NAMES`), on a log scale: FOSMC's ρ, k1,
k2, k3, k4; PISMC's k_i and K (with or without the observer); the PI's k_p and k_i.
Exponents, the fractional order α0 and the boundary layer keep their defaults (the paper's
laws are compared); PISMC's k_p is left out because only k_i/k_p and the sign of s enter its
closed loop (scaling s by k_p changes nothing), and the observers of "fosmc-obs" and
"pismc-obs" keep their designed gains."""

SEARCH_FACTOR = 10.0
"""Each gain is searched in ``[g0 / SEARCH_FACTOR, g0 · SEARCH_FACTOR]`` around its default."""

POPULATION = 10
"""Candidates per generation of differential evolution (the same for every controller)."""

TORQUE_VARIATION_BUDGET = 1.0e7
"""Torque total variation allowed over a 10 s run [N·m] (scaled with the duration): a mean
torque slew of 1 MN·m/s, i.e. 1000 N·m per 1 ms sample, an eighth of the torque limit. The
project's choice; for scale, with their designed gains and 1 mm/s noise FOSMC + observer uses
about 1.3e6 N·m, FOSMC and PISMC (whose large switching gains chatter at 1 ms) 4e7–7e7."""

PENALTY_WEIGHT = 1.0
"""Weight of a unit constraint violation [m/s]; RMSEs are ~1e-3 m/s, so this acts as a
constraint."""

DIVERGED_COST = 10.0
"""Objective of a candidate with a diverged run [m/s]."""


def training_cases(h: float = 1e-3, duration: float = 10.0, params=None) -> list:
    """Training set: payloads 160, 800, 1440 kg on the comfort profile, 1 mm/s noise."""
    return _cases([(160.0, "comfort"), (800.0, "comfort"), (1440.0, "comfort")], h,
                  duration, params, "train")


def heldout_cases(h: float = 1e-3, duration: float = 10.0, params=None) -> list:
    """Held-out set: the paper's cases (0, 325 kg comfort; 325, 1300 kg fast), 1 mm/s noise."""
    return _cases([(0.0, "comfort"), (325.0, "comfort"), (325.0, "fast"), (1300.0, "fast")],
                  h, duration, params, "heldout")


def _cases(spec: Sequence[tuple[float, str]], h: float, duration: float, params, tag: str):
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.robustness.sweep import nominal_case

    base = params or ElevatorParams()
    out = []
    for i, (payload, profile) in enumerate(spec):
        # training and held-out cases draw different noise sequences
        case = nominal_case(base, payload, profile, h=h, duration=duration, noise_std=1e-3,
                            noise_seed=(1000 if tag == "train" else 2000) + i)
        out.append(_renamed(case, f"{tag}-{payload:g}kg-{profile}"))
    return out


def _renamed(case, name: str):
    import dataclasses

    try:
        return dataclasses.replace(case, name=name)
    except (TypeError, ValueError):
        return case


@dataclass
class TuningResult:
    """Outcome of :func:`tune` for one controller.

    Attributes
    ----------
    controller : str
        Controller name.
    gains : dict
        Tuned gains (``gains.to_dict()`` of the tuned controller).
    default_gains : dict
        The defaults the search started from.
    objective, objective_before : float
        Training objective [m/s] after and before tuning.
    train_before, train_after, heldout_before, heldout_after : dict
        Mean metrics (``rmse``, ``mae``, ``car_rmse``, ``peak_torque``, ``torque_variation``,
        ``saturated_fraction``, ``diverged``) over the training / held-out cases.
    evaluations : int
        Candidate gain sets evaluated (the budget actually used).
    seconds : float
        Wall time [s].
    history : list of float
        Best objective after each generation [m/s].
    settings : dict
        How it was tuned: ``budget``, ``seed``, ``h`` [s], ``duration`` [s], ``population``,
        ``search_factor``, the ``tuned`` fields, the torque-variation budget and the case
        names.

    Examples
    --------
    Minutes of simulation, so not run here:

    >>> res = tune("fosmc", budget=40)  # doctest: +SKIP
    >>> res.objective <= res.objective_before  # doctest: +SKIP
    True
    """

    controller: str
    gains: dict
    default_gains: dict
    objective: float
    objective_before: float
    train_before: dict
    train_after: dict
    heldout_before: dict
    heldout_after: dict
    evaluations: int
    seconds: float
    history: list[float] = field(default_factory=list)
    settings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-serialisable dictionary.

        Returns
        -------
        dict
            Every attribute, JSON-serialisable.
        """
        import dataclasses

        return dataclasses.asdict(self)


def _tv_budget(duration: float) -> float:
    return TORQUE_VARIATION_BUDGET * duration / 10.0


def _objective(metrics: Sequence[Mapping], n_candidates: int, n_cases: int, limit_tv: float
               ) -> np.ndarray:
    """Objective per candidate from the metrics of a (candidates × cases) batch."""
    cost = np.empty(n_candidates)
    for c in range(n_candidates):
        ms = metrics[c * n_cases:(c + 1) * n_cases]
        if any(bool(m.get("diverged", False)) or not math.isfinite(float(m["rmse"]))
               for m in ms):
            cost[c] = DIVERGED_COST
            continue
        rmse = np.mean([float(m["rmse"]) for m in ms])
        sat = np.mean([float(m.get("saturated_fraction", 0.0)) for m in ms])
        tv = np.mean([max(0.0, float(m["torque_variation"]) / limit_tv - 1.0) for m in ms])
        cost[c] = rmse + PENALTY_WEIGHT * (sat + tv)
    return cost


def _mean_metrics(metrics: Sequence[Mapping]) -> dict:
    keys = ("rmse", "mae", "car_rmse", "peak_torque", "torque_variation",
            "saturated_fraction")
    out = {k: float(np.mean([float(m.get(k, math.nan)) for m in metrics])) for k in keys}
    out["diverged"] = int(sum(bool(m.get("diverged", False)) for m in metrics))
    return out


def evaluate_gains(name: str, gain_sets: Sequence[Mapping[str, float]], cases: Sequence,
                   ) -> list[list[dict]]:
    """Simulate every gain set on every case in **one** batch simulation.

    Parameters
    ----------
    name : str
        Controller name.
    gain_sets : sequence of dict
        ``P`` gain overrides (same keys in each).
    cases : sequence of Case
        ``M`` cases.

    Returns
    -------
    list of list of dict
        ``metrics[p][m]`` of gain set ``p`` on case ``m``.
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.simulator import simulate_batch

    P, M = len(gain_sets), len(cases)
    keys = list(gain_sets[0]) if P else []
    per_run = {k: np.repeat(np.array([float(g[k]) for g in gain_sets]), M) for k in keys}
    from elevator_analysis.robustness.sweep import _batch_metrics

    ctrl = controller(name, **per_run)
    batch = simulate_batch(list(cases) * P, ctrl, on_divergence="mark", ride=False)
    metrics = _batch_metrics(batch)
    return [metrics[p * M:(p + 1) * M] for p in range(P)]


def tune(name: str, *, budget: int = 60, seed: int = 0, h: float = 1e-3,
         duration: float = 10.0, training: Sequence | None = None,
         heldout: Sequence | None = None, params=None, progress: bool = False,
         evaluate: Callable | None = None) -> TuningResult:
    """Tune one controller's gains (see the module docstring for the procedure).

    Parameters
    ----------
    name : str
        A controller of :data:`TUNABLE_GAINS` (each of the five).
    budget : int
        Candidate gain sets to evaluate, ≥ 2 × :data:`POPULATION` (one generation after
        the initial population). The same for every controller.
    seed : int
        Seed of the optimiser.
    h, duration : float
        Sample period [s] and run length [s] of the training and held-out cases.
    training, heldout : sequence of Case, optional
        Override :func:`training_cases` / :func:`heldout_cases`.
    params : ElevatorParams, optional
        Nominal elevator of the cases.
    progress : bool
        Print one line per generation on stderr.
    evaluate : callable, optional
        Replacement for :func:`evaluate_gains` (same signature), for tests.

    Returns
    -------
    TuningResult

    Raises
    ------
    ValueError
        Unknown controller or a budget below ``2 × POPULATION``.

    Examples
    --------
    Minutes of simulation, so not run here:

    >>> res = tune("fosmc", budget=40)  # doctest: +SKIP
    >>> sorted(res.gains) == sorted(res.default_gains)  # doctest: +SKIP
    True
    """
    from scipy.optimize import differential_evolution

    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.robustness.limits import MAX_BUDGET
    from elevator_analysis.robustness.sweep import check_controllers

    (name,) = check_controllers([name])
    if (isinstance(budget, bool) or not isinstance(budget, int | np.integer)
            or budget < 2 * POPULATION or budget % POPULATION or budget > MAX_BUDGET):
        raise ValueError(f"budget must be a multiple of {POPULATION} (one population per "
                         f"generation) in [{2 * POPULATION}, {MAX_BUDGET}], got {budget!r}")
    evaluate = evaluate or evaluate_gains
    train = list(training) if training is not None else training_cases(h, duration, params)
    held = list(heldout) if heldout is not None else heldout_cases(h, duration, params)
    defaults = controller(name).gains.to_dict()
    keys = [k for k in TUNABLE_GAINS[name] if k in defaults]
    x0 = np.log(np.array([float(defaults[k]) for k in keys]))
    bounds = [(x - math.log(SEARCH_FACTOR), x + math.log(SEARCH_FACTOR)) for x in x0]
    limit_tv = _tv_budget(duration)
    t0 = time.perf_counter()
    n_eval = 0
    history: list[float] = []

    def fun(X: np.ndarray) -> np.ndarray:
        nonlocal n_eval
        X = np.atleast_2d(X.T).T if X.ndim == 1 else X            # (N, S)
        sets = [dict(zip(keys, np.exp(X[:, s]).tolist(), strict=True))
                for s in range(X.shape[1])]
        n_eval += len(sets)
        metrics = evaluate(name, sets, train)
        flat = [m for ms in metrics for m in ms]
        cost = _objective(flat, len(sets), len(train), limit_tv)
        history.append(float(min(cost.min(), history[-1] if history else np.inf)))
        if progress:
            import sys

            print(f"  {name}: {n_eval}/{budget} evaluations, best {history[-1]:.4g}",
                  file=sys.stderr, flush=True)
        return cost

    rng = np.random.default_rng([int(seed), 7])
    init = rng.uniform([b[0] for b in bounds], [b[1] for b in bounds],
                       size=(POPULATION, len(keys)))
    init[0] = x0                                                   # the defaults compete
    res = differential_evolution(fun, bounds, init=init, maxiter=int(budget) // POPULATION - 1,
                                 seed=int(seed), polish=False, vectorized=True,
                                 updating="deferred", tol=0.0, atol=0.0)
    best = dict(zip(keys, np.exp(res.x).tolist(), strict=True))
    before_train, after_train = evaluate(name, [{k: defaults[k] for k in keys}, best], train)
    before_held, after_held = evaluate(name, [{k: defaults[k] for k in keys}, best], held)
    tuned = controller(name, **best).gains.to_dict()
    obj_before = float(_objective(before_train, 1, len(train), limit_tv)[0])
    obj_after = float(_objective(after_train, 1, len(train), limit_tv)[0])
    return TuningResult(
        controller=name, gains=tuned, default_gains=defaults, objective=obj_after,
        objective_before=obj_before, train_before=_mean_metrics(before_train),
        train_after=_mean_metrics(after_train), heldout_before=_mean_metrics(before_held),
        heldout_after=_mean_metrics(after_held), evaluations=n_eval,
        seconds=time.perf_counter() - t0, history=history,
        settings={"budget": int(budget), "seed": int(seed), "h": h, "duration": duration,
                  "population": POPULATION, "search_factor": SEARCH_FACTOR,
                  "tuned": keys, "torque_variation_budget": limit_tv,
                  "training": [getattr(c, "name", str(c)) for c in train],
                  "heldout": [getattr(c, "name", str(c)) for c in held]})


def save_tuned_gains(path: str | Path, results: Mapping[str, TuningResult | Mapping[str, Any]]
                     ) -> Path:
    """Write tuned gains as a gains file of :mod:`elevator_analysis.controllers.gains` (JSON,
    atomic).

    The file is a gain set (``{controller: {"gains": {...}, "observer": {...}}}``) that
    :func:`elevator_analysis.controllers.gains.load_gains`, ``controller(name, gains=path)`` and
    ``elevator-analysis sweep --gains`` read; untuned controllers are not written. The tuning
    record (objective before/after, evaluations, settings) goes next to it as
    ``<path stem>.tuning.json``.

    Parameters
    ----------
    path : str or Path
        Output file (``.json``).
    results : mapping
        ``{controller: TuningResult}`` or ``{controller: {gain: value}}``.

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile
    >>> path = save_tuned_gains(Path(tempfile.mkdtemp()) / "tuned.json",
    ...                         {"pismc": {"switching_gain": 30.0}})
    >>> path.name
    'tuned.json'
    """
    from elevator_analysis.controllers.gains import default_gains, save_gains

    defaults = default_gains()
    gain_set, record = {}, {}
    for name, r in results.items():
        g = r.gains if isinstance(r, TuningResult) else r
        entry = dict(defaults[name])
        entry["gains"] = entry["gains"].replace(**{k: v for k, v in g.items()
                                                   if k in entry["gains"].field_names()})
        gain_set[name] = entry
        if isinstance(r, TuningResult):
            record[name] = {k: v for k, v in r.to_dict().items() if k != "history"}
    path = save_gains(path, gain_set)
    if record:
        from elevator_analysis.io import to_jsonable

        atomic_write_text(Path(path).with_suffix(".tuning.json"),
                          json.dumps(to_jsonable(record), indent=2) + "\n")
    return Path(path)


def load_tuned_gains(path: str | Path) -> dict[str, dict]:
    """Read a gains file into per-controller overrides ``{controller: {field: value}}``.

    The overrides (controller and observer fields together; their names are unique) are what
    :class:`~elevator_analysis.robustness.sweep.SweepSpec` ``gains`` and ``controller(name,
    **overrides)``
    take.

    Parameters
    ----------
    path : str or pathlib.Path
        A gains file (e.g. written by :func:`save_tuned_gains`).

    Returns
    -------
    dict of str to dict
        ``{controller: {field: value}}``.

    Raises
    ------
    ValueError
        Not a valid gains file (the message names the file).
    OSError
        The file cannot be read.

    Examples
    --------
    >>> import tempfile
    >>> path = save_tuned_gains(Path(tempfile.mkdtemp()) / "tuned.json",
    ...                         {"pismc": {"switching_gain": 30.0}})
    >>> load_tuned_gains(path)["pismc"]["switching_gain"]
    30.0
    """
    from elevator_analysis.controllers.gains import load_gains

    out = {}
    for name, entry in load_gains(path).items():
        merged: dict[str, Any] = {}
        for block in ("gains", "observer"):
            if entry.get(block) is not None:
                merged.update(entry[block].to_dict())
        out[name] = merged
    return out
