r"""Pareto-front tuning of every controller, and their comparison at equal effort.

Each controller is tuned by **one** rule, so that the comparison tests the paper's ranking
instead of assuming it (issue 12, spec §6 "Equal freedoms").

The search space (:data:`SEARCH_SPACE`, one table for every controller)
-----------------------------------------------------------------------
- **Loop gains.** Every positive loop gain listed for a controller is searched log-uniformly
  within a factor :data:`SEARCH_FACTOR` (30) of its designed value
  (:func:`elevator_analysis.controllers.gains.design_gains`): ``ln g ∈ [ln(g0/30), ln(30·g0)]``. A
  gain
  whose designed value is 0 (a term the design procedure leaves off) is centred instead on
  the design's fast rate ``N·ω_c`` (:data:`elevator_analysis.controllers.gains.SEPARATION` times the
  design bandwidth), the rate the procedure gives FOSMC's reaching law and the observer.
- **Boundary layer.** Every sliding-mode law's ``boundary_layer`` φ [m/s] is searched by one
  decision variable ``x = log10 φ`` uniform on ``[log10 φ_lo − 1, log10 φ_hi]`` with
  ``(φ_lo, φ_hi) =`` :data:`BOUNDARY_LAYER_RANGE` ``= (1e-5, 0.3)`` m/s; below
  ``log10 φ_lo`` the layer **snaps to 0**, the paper's sign switching. So one decade of the
  variable (about 18 % of its range) is pure ``sgn``, the rest soft layers from 10 µm/s
  (narrower than any sampled chattering band here) to 0.3 m/s (wider than the largest).
- **Observer.** For the observer variants (``"fosmc-obs"``, ``"pismc-obs"``) the observer's
  two bandwidth gains, the linear gains α1 (``error_linear_gain``) and α2
  (``estimate_linear_gain``), are tuned by the same loop-gain rule, the same for both.
- **Fixed.** Exponents, the fractional order α0, the observer's power-law gains (β, γ), its
  adaptation rate ϑ and Θ̂(0) keep their designed values. A gain that only rescales the
  sliding variable is fixed, because it adds no freedom once the others are free: FOSMC's
  ρ (``ρ g = ρ k1 sig + ρ k2 sig``) and PISMC's ``k_p`` (``s`` scaled by ``k_p`` is the
  same law with φ and λ rescaled).

The searched fields are each controller's registry entry
(:data:`~elevator_analysis.controllers.registry.REGISTRY`, ``search``); the registry checks
that they are fields of its gains.

The procedure (:func:`tune_pareto`)
-----------------------------------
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
--------
>>> [d.name for d in search_space("pismc").dims][:2]
['integral_gain', 'reaching_gain']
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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from elevator_analysis.controllers import registry
from elevator_analysis.controllers.fronts import (  # noqa: F401 - re-exported
    Fronts,
    _held,
    best_within,
    front_gains,
    front_point,
    gains_from_front_argument,
    is_front_file,
    load_fronts,
    shipped_fronts,
    shipped_fronts_path,
)
from elevator_analysis.io import atomic_write_text, to_jsonable

__all__ = [
    "SEARCH_SPACE", "SEARCH_FACTOR", "BOUNDARY_LAYER_RANGE", "POPULATION", "DEFAULT_BUDGET",
    "SATURATION_LIMIT", "HV_REFERENCE_RMSE", "SearchDim", "SearchSpace", "search_space",
    "search_space_table", "training_cases", "heldout_cases", "tune_pareto",
    "save_fronts", "load_fronts", "is_front_file", "front_point", "front_gains",
    "shipped_fronts", "shipped_fronts_path", "effort_budgets", "best_within",
    "equal_effort_table", "hypervolumes", "dominance_shares", "equal_effort_sentence",
    "dominance_sentence", "hypervolume_sentence", "fair_comparison_markdown",
    "gains_from_front_argument", "paper_setup_sentence", "search_space_markdown",
]

SEARCH_FACTOR = 30.0
"""Every tuned loop gain is searched in ``[g0 / 30, 30 · g0]`` (log-uniform) around its
designed value ``g0``."""

BOUNDARY_LAYER_RANGE = (1e-5, 0.3)
"""``(φ_lo, φ_hi)`` [m/s] of the soft boundary layers searched; one more decade below φ_lo
snaps to φ = 0 (sign switching)."""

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

# ----------------------------------------------------------------- the declared table
# kind: "loop" (log-uniform within SEARCH_FACTOR of the designed value) or "layer" (φ rule)
SEARCH_SPACE: Mapping[str, tuple[str, ...]] = registry.by_name("search")
"""Fields searched per controller (the registry's ``search``; names as
:func:`~elevator_analysis.controllers.factory.controller` accepts them). ``boundary_layer``
follows the φ rule, every other field the loop-gain rule (module docstring)."""


@dataclass(frozen=True)
class SearchDim:
    """One decision variable.

    Attributes
    ----------
    name, symbol, unit : str
        Gain field, its paper symbol and unit.
    designed : float
        Designed value (the default of ``controller(name)``).
    kind : {"loop", "layer"}
        Loop-gain rule or boundary-layer rule.
    low, high : float
        Bounds of the decision variable (``ln g`` for "loop", ``log10 φ`` for "layer").
    centre : float
        The value the loop-gain range is centred on (``designed`` unless that is 0).
    """

    name: str
    symbol: str
    unit: str
    designed: float
    kind: str
    low: float
    high: float
    centre: float

    def value(self, x: np.ndarray) -> np.ndarray:
        """Gain value(s) of decision variable value(s) ``x``."""
        x = np.asarray(x, dtype=float)
        if self.kind == "layer":
            return np.where(x < math.log10(BOUNDARY_LAYER_RANGE[0]), 0.0, 10.0 ** x)
        return np.exp(x)

    def encode(self, value: float) -> float:
        """Decision variable of a gain value (φ = 0, or a loop gain designed as 0, maps to
        the bottom of the range)."""
        if value <= 0:
            return self.low
        if self.kind == "layer":
            return float(np.clip(math.log10(value), self.low, self.high))
        return float(np.clip(math.log(value), self.low, self.high))

    def range_text(self) -> str:
        """The search range in words, with units."""
        if self.kind == "layer":
            lo, hi = BOUNDARY_LAYER_RANGE
            return f"0 (sgn) or {lo:g}–{hi:g} {self.unit}, log-uniform"
        return f"{math.exp(self.low):.4g}–{math.exp(self.high):.4g} {self.unit}, log-uniform"


@dataclass(frozen=True)
class SearchSpace:
    """A controller's decision variables (:func:`search_space`).

    Attributes
    ----------
    controller : str
    dims : tuple of SearchDim
    defaults : dict
        Every gain ``controller(name)`` accepts, at its designed value.
    """

    controller: str
    dims: tuple[SearchDim, ...]
    defaults: dict

    def gains(self, x: np.ndarray) -> list[dict[str, float]]:
        """Full gain dicts (defaults with the searched fields set) of rows of ``x``."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        vals = [d.value(x[:, i]) for i, d in enumerate(self.dims)]
        out = []
        for r in range(x.shape[0]):
            g = dict(self.defaults)
            g.update({d.name: float(v[r]) for d, v in zip(self.dims, vals, strict=True)})
            out.append(g)
        return out

    def designed_x(self) -> np.ndarray:
        """Decision vector of the designed gains."""
        return np.array([d.encode(d.designed) for d in self.dims])

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the decision vector."""
        return (np.array([d.low for d in self.dims]), np.array([d.high for d in self.dims]))


def _accepted_gains(name: str) -> tuple[dict, dict]:
    """Every gain ``controller(name)`` accepts at its designed value, and their metadata."""
    import dataclasses

    from elevator_analysis.controllers.factory import controller

    ctrl = controller(name)
    values: dict[str, float] = {}
    meta: dict[str, Mapping] = {}
    blocks = [ctrl.gains]
    obs = getattr(ctrl, "observer", None)
    if obs is not None and getattr(obs, "gains", None) is not None:
        blocks.append(obs.gains)
    for block in blocks:
        for f in dataclasses.fields(block):
            v = getattr(block, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)):
                continue                    # only numeric gains are searched and stored
            values[f.name] = float(v)
            meta[f.name] = f.metadata
    return values, meta


def _fast_rate() -> float:
    """``N·ω_c`` [s⁻¹] of the design procedure (the centre of a gain designed as 0)."""
    from elevator_analysis.controllers.gains import SEPARATION, default_gains

    return SEPARATION * float(default_gains()["pismc"]["gains"].integral_gain)


def search_space(name: str) -> SearchSpace:
    """The decision variables of controller ``name`` by the one rule (module docstring).

    Parameters
    ----------
    name : str
        A controller name of :data:`SEARCH_SPACE`.

    Returns
    -------
    SearchSpace
        Its dimensions (log-scaled bounds around the designed gains).

    Raises
    ------
    ValueError
        ``name`` is not a registered controller.

    Examples
    --------
    >>> sp = search_space("fosmc")
    >>> d = sp.dims[0]; d.name, round(math.exp(d.high) / d.designed, 6)
    ('low_power_gain', 30.0)
    """
    registry.spec(name)
    values, meta = _accepted_gains(name)
    dims = []
    for field_name in SEARCH_SPACE[name]:
        md = meta[field_name]
        g0 = values[field_name]
        if field_name == "boundary_layer":
            lo, hi = BOUNDARY_LAYER_RANGE
            dims.append(SearchDim(field_name, md.get("symbol", "φ"), md.get("unit", "m/s"),
                                  g0, "layer", math.log10(lo) - 1.0, math.log10(hi), g0))
            continue
        centre = g0 if g0 > 0 else _fast_rate()
        c = math.log(centre)
        dims.append(SearchDim(field_name, md.get("symbol", ""), md.get("unit", ""), g0,
                              "loop", c - math.log(SEARCH_FACTOR), c + math.log(SEARCH_FACTOR),
                              centre))
    return SearchSpace(name, tuple(dims), values)


def search_space_table(names: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Rows ``{"controller", "gain", "symbol", "unit", "designed", "range"}`` of the search
    spaces (for the docs and the report).

    Examples
    --------
    >>> rows = search_space_table(["pismc"])
    >>> rows[0]["gain"], rows[0]["designed"]
    ('integral_gain', 7.972)
    """
    rows = []
    for name in (names or SEARCH_SPACE):
        for d in search_space(name).dims:
            rows.append({"controller": name, "gain": d.name, "symbol": d.symbol,
                         "unit": d.unit, "designed": d.designed, "range": d.range_text()})
    return rows


# ----------------------------------------------------------------- cases
_TRAINING = (  # payload [kg], profile, noise sd [m/s], external step torque [N·m]
    (160.0, "comfort", 1e-3, 0.0),
    (800.0, "comfort", 2e-3, 0.0),
    (1440.0, "comfort", 1e-3, 0.0),
    (800.0, "fast", 2e-3, 0.0),
)
_HELDOUT = (
    (0.0, "comfort", 1e-3, 0.0),        # the paper's case 1
    (325.0, "comfort", 1e-3, 0.0),      # case 2
    (325.0, "fast", 1e-3, 0.0),         # case 3
    (1300.0, "fast", 1e-3, 0.0),        # case 4
    # a step external torque of 300 N·m (3 sd of the sweep's distribution) from mid-ride:
    # disturbance rejection, what an observer is for, on a payload the training never saw
    (1000.0, "fast", 1e-3, 300.0),
    # a 3 mm/s sensor, noisier than any training case: what soft layers and high gains do
    # with noise
    (650.0, "comfort", 3e-3, 0.0),
)


def _cases(spec, h: float, duration: float, params, tag: str, seed0: int) -> list:
    import dataclasses

    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.robustness.sweep import nominal_case

    base = params or ElevatorParams()
    out = []
    for i, (payload, profile, noise, ext) in enumerate(spec):
        case = nominal_case(base, payload, profile, h=h, duration=duration, noise_std=noise,
                            noise_seed=seed0 + i, external_torque=ext)
        name = f"{tag}-{payload:g}kg-{profile}-noise{noise * 1e3:g}mm" + (
            f"-step{ext:g}Nm" if ext else "")
        out.append(dataclasses.replace(case, name=name))
    return out


def training_cases(h: float = 1e-3, duration: float = 10.0, params=None) -> list:
    """Training set: 160, 800, 1440 kg comfort and 800 kg fast, noise 1 or 2 mm/s.

    All start from rest at brake release (no pre-torque), so the gravity imbalance hits the
    loop at the first sample.
    """
    return _cases(_TRAINING, h, duration, params, "train", 3000)


def heldout_cases(h: float = 1e-3, duration: float = 10.0, params=None) -> list:
    """Held-out set: the paper's four cases (0, 325 kg comfort; 325, 1300 kg fast) with
    1 mm/s noise, plus 1000 kg fast with a 300 N·m step external torque from mid-ride
    (disturbance rejection) and 650 kg comfort with a 3 mm/s sensor (noise sensitivity).
    Their noise sequences differ from the training cases'."""
    return _cases(_HELDOUT, h, duration, params, "heldout", 4000)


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


# ----------------------------------------------------------------- sentences
def _label(name: str) -> str:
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
    missing = [_label(r["controller"]) for r in rows if not math.isfinite(r["held_out_rmse"])]
    tail = (f" {', '.join(missing)} has no point within it." if missing else "")
    if not ok:
        return f"Within {b:.3g} N·m, no controller has a held-out point.{tail}"
    first = ok[0]
    if len(ok) == 1:
        return (f"Within {b:.3g} N·m, only {_label(first['controller'])} has a point "
                f"({first['held_out_rmse']:.3g} m/s).{tail}")
    second = ok[1]
    gap = 100.0 * (second["held_out_rmse"] - first["held_out_rmse"]) / second["held_out_rmse"]
    if gap < 0.05:
        return (f"Within {b:.3g} N·m, {_label(first['controller'])} and "
                f"{_label(second['controller'])} tie on held-out rim-speed RMSE "
                f"({first['held_out_rmse']:.3g} m/s).{tail}")
    return (f"Within {b:.3g} N·m, {_label(first['controller'])} has the lowest held-out "
            f"rim-speed RMSE ({first['held_out_rmse']:.3g} m/s), {gap:.1f} % below the next "
            f"best, {_label(second['controller'])} ({second['held_out_rmse']:.3g} m/s).{tail}")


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
            parts.append(f"{_label(b)}'s front dominates all of {_label(a)}'s points; "
                         f"{_label(a)}'s dominates {_share(s_ba)} of {_label(b)}'s")
        elif s_ba == 1.0:
            parts.append(f"{_label(a)}'s front dominates all of {_label(b)}'s points; "
                         f"{_label(b)}'s dominates {_share(s_ab)} of {_label(a)}'s")
        else:
            parts.append(f"{_label(b)}'s front dominates {_share(s_ab)} of {_label(a)}'s "
                         f"points, {_label(a)}'s dominates {_share(s_ba)} of {_label(b)}'s")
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
    ranks = ", ".join(f"{_label(n)} {hv[n]:.2f}" for n in order)
    top = order[0]
    tie = len(order) > 1 and abs(hv[order[0]] - hv[order[1]]) < 5e-3
    verdict = (f"{_label(order[0])} and {_label(order[1])} tie" if tie
               else f"{_label(top)} covers the most")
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
        "| budget [N·m] | " + " | ".join(_label(n) for n in fronts["controllers"]) + " |",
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
    return (f"{setup}, {_label(ours)} has the smallest rim-speed MAE and RMSE {where(rim)}"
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
