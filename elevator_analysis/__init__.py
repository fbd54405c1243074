"""elevator-analysis: design and check elevator speed control.

Reproduces and extends Sun et al., "A Disturbance Observer-Based Fractional-Order Fixed-Time
Sliding Mode Control Approach for Elevators", Actuators 2024, 13, 438: models of a rope-elastic
traction elevator (``control.StateSpace``), fractional operators, reference profiles and their
CasADi optimisation, the FASMO observer, FOSMC and PISMC controllers, one sampled-data
simulator, fixed-time bounds, robustness sweeps (local or Dask) and reports.

Public names are imported lazily, so ``import elevator_analysis`` stays fast; the figures are
in :mod:`elevator_analysis.plots` (``ea.plots``).

Examples
--------
>>> import elevator_analysis as ea
>>> sys = ea.coupled_model(ea.ElevatorParams().with_passengers(5), car_position=10.0)
>>> sys.ninputs, sys.noutputs
(2, 6)
"""

from __future__ import annotations

from elevator_analysis._lazy import lazy_exports

__version__ = "0.1.0"

_EXPORTS = {
    # parameters and models
    "ElevatorParams": "model.params",
    "paper_model": "model.plant",
    "coupled_model": "model.plant",
    # errors
    "ElevatorAnalysisError": "errors",
    "SimulationDivergedError": "errors",
    "OptimizationError": "errors",
    # analysis
    "modal_table": "model.analysis",
    "rope_resonance_map": "model.analysis",
    "Mode": "model.analysis",
    "find_mode": "model.analysis",
    "resonance_pair": "model.analysis",
    "bandwidth_limit": "model.analysis",
    "frequency_comparison": "model.analysis",
    "pole_zero_data": "model.analysis",
    "RopeResonanceMap": "model.analysis",
    "ModalTable": "model.analysis",
    "ResonancePair": "model.analysis",
    "BandwidthLimit": "model.analysis",
    "FrequencyComparison": "model.analysis",
    "PoleZeroData": "model.analysis",
    # fractional calculus
    "integral": "fractional.operators",
    "derivative": "fractional.operators",
    "FractionalOperator": "fractional.operators",
    "oustaloup": "fractional.operators",
    "refined_oustaloup": "fractional.operators",
    "oustaloup_accuracy": "fractional.operators",
    "oustaloup_state_space": "fractional.operators",
    "OustaloupAccuracy": "fractional.oustaloup",
    "mittag_leffler": "fractional.operators",
    # profiles and ride quality
    "Profile": "profiles.reference",
    "paper_profile": "profiles.reference",
    "scurve": "profiles.reference",
    "ride_quality": "profiles.reference",
    "RideQuality": "profiles.reference",
    "min_time": "profiles.reference",
    "scurve_regime": "profiles.reference",
    "Trip": "profiles.trip",
    # CasADi optimisation
    "optimal_profile": "profiles.optimal",
    "min_jerk_profile": "profiles.optimal",
    "pareto_front": "profiles.optimal",
    "optimal_flexible_profile": "profiles.flexible",
    "FlexibleOptimum": "profiles.flexible",
    "car_response": "profiles.flexible",
    # observer, controllers, simulator
    "FASMO": "controllers.observer",
    "ObserverGains": "controllers.gain_classes",
    "FOSMCGains": "controllers.gain_classes",
    "PISMCGains": "controllers.gain_classes",
    "PIGains": "controllers.gain_classes",
    "CONTROLLER_NAMES": "controllers.registry",
    "design_gains": "controllers.gains",
    "default_gains": "controllers.gain_files",
    "disturbance_bound": "controllers.gains",
    "case_limits": "controllers.gains",
    "rope_anti_resonance": "controllers.gains",
    "gains_table": "controllers.gain_files",
    "load_gains": "controllers.gain_files",
    "save_gains": "controllers.gain_files",
    "gains_from_dict": "controllers.gain_files",
    "gain_set_to_dict": "controllers.gain_files",
    "designed_gain_set": "controllers.gains",
    "designed_controllers": "controllers.factory",
    "FOSMC": "controllers.speed",
    "PISMC": "controllers.speed",
    "PI": "controllers.speed",
    "controller": "controllers.factory",
    "Case": "simulation.cases",
    "Disturbance": "simulation.cases",
    "Noise": "simulation.cases",
    "paper_cases": "simulation.cases",
    "Drive": "simulation.drive",
    "realistic_drive": "simulation.drive",
    "load_cases": "config",
    "PAPER_REDUCTIONS": "simulation.cases",
    "simulate": "simulation.simulator",
    "simulate_batch": "simulation.simulator",
    "compare": "simulation.simulator",
    "ControllerGroup": "simulation.simulator",
    "SimulationResult": "simulation.simulator",
    "BatchResult": "simulation.simulator",
    "ComparisonResult": "simulation.simulator",
    "comparison_rows": "simulation.simulator",
    "reductions": "simulation.simulator",
    "save_figure": "plots",
    "SampledPlant": "model.plant",
    "zoh_matrices": "model.plant",
    "mae": "simulation.metrics",
    "rmse": "simulation.metrics",
    "total_variation": "simulation.metrics",
    "reduction_percent": "simulation.metrics",
    "Spec": "simulation.spec",
    "out_of_spec_rate": "simulation.spec",
    # bounds
    "settling_bounds": "verification.bounds",
    "SettlingBounds": "verification.bounds",
    "design_disturbance": "verification.bounds",
    "reaching_time_bound": "verification.bounds",
    "sliding_time_bound": "verification.bounds",
    "observer_time_bound": "verification.bounds",
    "lemma3_time": "verification.bounds",
    "fixed_time_experiment": "verification.fixed_time",
    "FixedTimeResult": "verification.fixed_time",
    "ideal_convergence": "verification.fixed_time",
    "observer_convergence": "verification.fixed_time",
    "physical_convergence": "verification.fixed_time",
    "symbolic_loop": "verification.closed_loop",
    "simulate_symbolic": "verification.closed_loop",
    "cross_check": "verification.closed_loop",
    "lyapunov_check": "verification.checks",
    "lyapunov_checks": "verification.checks",
    "worst_case_search": "verification.checks",
    "loop_margins": "verification.margins",
    "LoopMargins": "verification.margins",
    # robustness sweeps and tuning
    "Uncertainty": "robustness.distributions",
    "Distribution": "robustness.distributions",
    "parse_distribution": "robustness.distributions",
    "sample_runs": "robustness.distributions",
    "SweepSpec": "robustness.sweep",
    "SweepResult": "robustness.sweep",
    "run_sweep": "robustness.sweep",
    "evaluate_chunk": "robustness.sweep",
    "summarize": "robustness.sweep",
    "load_sweep_csv": "robustness.sweep",
    "tune": "robustness.tuning",
    "TuningResult": "robustness.tuning",
    "save_tuned_gains": "robustness.tuning",
    "load_tuned_gains": "robustness.tuning",
    "tune_pareto": "robustness.pareto",
    "shipped_fronts": "controllers.fronts",
    "shipped_fronts_path": "controllers.fronts",
    "shipped_seed_check": "controllers.fronts",
    "Fronts": "controllers.fronts",
    "save_fronts": "robustness.pareto",
    "load_fronts": "controllers.fronts",
    "fronts_by_level": "controllers.fronts",
    "search_space": "robustness.pareto",
    "equal_effort_table": "robustness.pareto",
    "hypervolumes": "robustness.pareto",
    "dominance_shares": "robustness.pareto",
    "chosen_points": "robustness.pareto",
    "seed_spread": "robustness.pareto",
    "open_executor": "robustness.executors",
    "run_chunks": "robustness.executors",
    "SerialExecutor": "robustness.executors",
    "ChunkFailedError": "robustness.executors",
    # identification from ride logs
    "identify": "identification.fit",
    "Identification": "identification.result",
    "identify_frequency": "identification.frequency",
    "FrequencyIdentification": "identification.frequency",
    "RideLog": "identification.logs",
    "read_log": "identification.logs",
    "excitation": "simulation.excitation",
    "Excitation": "simulation.excitation",
    # report
    "build_report": "report",
}

_SUBPACKAGES = ("plots",)
"""Public subpackages, imported on first use: ``ea.plots`` holds every figure function."""

__all__ = sorted([*_EXPORTS, *_SUBPACKAGES]) + ["__version__"]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, _SUBPACKAGES)
