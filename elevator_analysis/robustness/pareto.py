"""Pareto-front tuning of every controller, and their comparison at equal effort.

The names of the fair comparison in one place, from the modules that hold them: the search
space (:mod:`~elevator_analysis.robustness.pareto_space`), the tuning cases
(:mod:`~elevator_analysis.robustness.pareto_cases`), the tuner
(:mod:`~elevator_analysis.robustness.pareto_tuner`), the equal-effort analysis
(:mod:`~elevator_analysis.robustness.pareto_effort`) and the front files
(:mod:`~elevator_analysis.controllers.fronts`). The sentences generated from the fronts
are in :mod:`elevator_analysis.report.fair_text`.

Examples
--------
>>> [d.name for d in search_space("pismc").dims][:2]
['integral_gain', 'reaching_gain']
"""

from __future__ import annotations

from elevator_analysis.controllers.fronts import (
    Fronts,
    best_within,
    front_gains,
    front_point,
    gains_from_front_argument,
    is_front_file,
    load_fronts,
    shipped_fronts,
    shipped_fronts_path,
)
from elevator_analysis.robustness.pareto_cases import (
    BUDGET_FACTORS,
    TRAINING_DRAWS,
    heldout_cases,
    monte_carlo_cases,
    robustness_cases,
    torque_budgets,
    training_cases,
)
from elevator_analysis.robustness.pareto_effort import (
    HV_REFERENCE_RMSE,
    chosen_points,
    dominance_shares,
    effort_budgets,
    equal_effort_table,
    hypervolumes,
    seed_spread,
)
from elevator_analysis.robustness.pareto_space import (
    BOUNDARY_LAYER_RANGE,
    SEARCH_FACTOR,
    SEARCH_SPACE,
    SearchDim,
    SearchSpace,
    inertia_ratio,
    search_space,
    search_space_table,
)
from elevator_analysis.robustness.pareto_tuner import (
    DEFAULT_BUDGET,
    MONTE_CARLO_RUNS,
    POPULATION,
    save_fronts,
    tune_pareto,
)

__all__ = [
    "SEARCH_SPACE", "SEARCH_FACTOR", "BOUNDARY_LAYER_RANGE", "POPULATION", "DEFAULT_BUDGET",
    "MONTE_CARLO_RUNS", "HV_REFERENCE_RMSE", "SearchDim", "SearchSpace", "search_space",
    "inertia_ratio",
    "search_space_table", "training_cases", "heldout_cases", "robustness_cases",
    "monte_carlo_cases", "torque_budgets", "BUDGET_FACTORS", "TRAINING_DRAWS", "tune_pareto",
    "save_fronts", "load_fronts", "is_front_file", "front_point", "front_gains",
    "shipped_fronts", "shipped_fronts_path", "effort_budgets", "best_within",
    "equal_effort_table", "hypervolumes", "dominance_shares", "gains_from_front_argument",
    "Fronts", "chosen_points", "seed_spread",
]
