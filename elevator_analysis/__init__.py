"""elevator-analysis: design and check elevator speed control.

Reproduces and extends Sun et al., "A Disturbance Observer-Based Fractional-Order Fixed-Time
Sliding Mode Control Approach for Elevators", Actuators 2024, 13, 438: models of a rope-elastic
traction elevator (``control.StateSpace``), fractional operators, reference profiles and their
CasADi optimisation, the FASMO observer, FOSMC and PISMC controllers, one sampled-data
simulator, fixed-time bounds, robustness sweeps (local or Dask) and reports.

Public names are imported lazily, so ``import elevator_analysis`` stays fast.

Examples
--------
>>> import elevator_analysis as ea
>>> sys = ea.coupled_model(ea.ElevatorParams().with_passengers(5), car_position=10.0)
>>> sys.ninputs, sys.noutputs
(2, 6)
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    # parameters and models
    "ElevatorParams": "params",
    "paper_model": "plant",
    "coupled_model": "plant",
    # errors
    "ElevatorAnalysisError": "errors",
    "SimulationDivergedError": "errors",
    "OptimizationError": "errors",
    # analysis
    "modal_table": "analysis",
    "rope_resonance_map": "analysis",
    "Mode": "analysis",
    "find_mode": "analysis",
    "resonance_pair": "analysis",
    "bandwidth_limit": "analysis",
    "frequency_comparison": "analysis",
    "pole_zero_data": "analysis",
    "RopeResonanceMap": "analysis",
    # fractional calculus
    "integral": "fractional",
    "derivative": "fractional",
    "FractionalOperator": "fractional",
    "oustaloup": "fractional",
    "refined_oustaloup": "fractional",
    "oustaloup_accuracy": "fractional",
    "oustaloup_state_space": "fractional",
    "OustaloupAccuracy": "_oustaloup",
    "mittag_leffler": "fractional",
    # profiles and ride quality
    "Profile": "profiles",
    "paper_profile": "profiles",
    "scurve": "profiles",
    "ride_quality": "profiles",
    "RideQuality": "profiles",
    "min_time": "profiles",
    "scurve_regime": "profiles",
    # CasADi optimisation
    "optimal_profile": "optimize.profiles",
    "min_jerk_profile": "optimize.profiles",
    "pareto_front": "optimize.profiles",
    "optimal_flexible_profile": "optimize.flexible",
    "car_response": "optimize.flexible",
    # observer, controllers, simulator
    "FASMO": "observer",
    "ObserverGains": "observer",
    "FOSMCGains": "controllers",
    "PISMCGains": "controllers",
    "PIGains": "controllers",
    "CONTROLLER_NAMES": "controllers",
    "design_gains": "gains",
    "default_gains": "gains",
    "disturbance_bound": "gains",
    "rope_anti_resonance": "gains",
    "gains_table": "gains",
    "load_gains": "gains",
    "save_gains": "gains",
    "gains_from_dict": "gains",
    "gain_set_to_dict": "gains",
    "designed_gain_set": "gains",
    "designed_controllers": "gains",
    "FOSMC": "controllers",
    "PISMC": "controllers",
    "PI": "controllers",
    "controller": "controllers",
    "Drive": "drive",
    "realistic_drive": "drive",
    "Case": "cases",
    "Disturbance": "cases",
    "Noise": "cases",
    "paper_cases": "cases",
    "load_cases": "cases",
    "PAPER_REDUCTIONS": "cases",
    "simulate": "simulator",
    "simulate_batch": "simulator",
    "compare": "simulator",
    "ControllerGroup": "simulator",
    "SimulationResult": "simulator",
    "BatchResult": "simulator",
    "ComparisonResult": "simulator",
    "comparison_rows": "simulator",
    "reductions": "simulator",
    "save_figure": "plots",
    "SampledPlant": "plant",
    "zoh_matrices": "plant",
    "mae": "metrics",
    "rmse": "metrics",
    "total_variation": "metrics",
    "reduction_percent": "metrics",
    # bounds
    "settling_bounds": "bounds",
    "SettlingBounds": "bounds",
    "design_disturbance": "bounds",
    "reaching_time_bound": "bounds",
    "sliding_time_bound": "bounds",
    "observer_time_bound": "bounds",
    "lemma3_time": "bounds",
    "fixed_time_experiment": "fixed_time",
    "FixedTimeResult": "fixed_time",
    "ideal_convergence": "fixed_time",
    "observer_convergence": "fixed_time",
    "physical_convergence": "fixed_time",
    "symbolic_loop": "optimize.closed_loop",
    "simulate_symbolic": "optimize.closed_loop",
    "cross_check": "optimize.closed_loop",
    "lyapunov_check": "optimize.checks",
    "lyapunov_checks": "optimize.checks",
    "worst_case_search": "optimize.checks",
    # robustness sweeps and tuning
    "Uncertainty": "distributions",
    "Distribution": "distributions",
    "parse_distribution": "distributions",
    "sample_runs": "distributions",
    "SweepSpec": "sweep",
    "SweepResult": "sweep",
    "run_sweep": "sweep",
    "evaluate_chunk": "sweep",
    "summarize": "sweep",
    "load_sweep_csv": "sweep",
    "tune": "tuning",
    "TuningResult": "tuning",
    "save_tuned_gains": "tuning",
    "load_tuned_gains": "tuning",
    "tune_pareto": "pareto",
    "shipped_fronts": "pareto",
    "shipped_fronts_path": "pareto",
    "save_fronts": "pareto",
    "load_fronts": "pareto",
    "search_space": "pareto",
    "equal_effort_table": "pareto",
    "hypervolumes": "pareto",
    "dominance_shares": "pareto",
    "open_executor": "executors",
    "run_chunks": "executors",
    "SerialExecutor": "executors",
    "ChunkFailedError": "executors",
    # report
    "build_report": "report",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'elevator_analysis' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
