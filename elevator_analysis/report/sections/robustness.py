"""Report section "robustness": Monte Carlo distributions, failure rates, fair tuning.

Full report: :data:`FULL`: 200 runs per controller of the 10 s comfort ride at h = 1 ms; the
tuning of the three controllers computed here with a deliberately small budget (20 candidate
gain sets each, training and held-out cases at h = 2 ms); then 100 Monte Carlo runs with the
tuned gains on the same draws. About 12-20 s on 2 cores. Quick report: :data:`QUICK`: 20 runs
at h = 2 ms, no tuning, about 2 s. A ``ctx.config["robustness"]`` mapping overrides these keys
(the ``[robustness]`` table of the TOML configuration). The settings used
are shown in the section.
"""

from __future__ import annotations

import os
import time

import numpy as np

from elevator_analysis.report.document import Section

__all__ = ["build", "FULL", "QUICK"]

FULL = {"runs": 200, "seed": 2024, "h": 1e-3, "duration": 10.0, "chunk_size": 100,
        "tuning_budget": 20, "tuning_duration": 10.0, "tuning_h": 2e-3, "tuned_runs": 100}
QUICK = {"runs": 20, "seed": 2024, "h": 2e-3, "duration": 10.0, "chunk_size": 10,
         "tuning_budget": 0, "tuning_duration": 10.0, "tuning_h": 2e-3, "tuned_runs": 0}

_TABLE_METRICS = [("rmse", "RMSE [m/s]"), ("mae", "MAE [m/s]"), ("car_rmse", "car RMSE [m/s]"),
                  ("peak_torque", "peak torque [N·m]"),
                  ("torque_variation", "torque TV [N·m]"),
                  ("ride_peak_jerk", "car peak jerk [m/s³]")]


def _settings(ctx) -> dict:
    base = dict(QUICK if ctx.quick else FULL)
    cfg = (ctx.config or {}).get("robustness", {})
    if isinstance(cfg, dict):
        base.update({k: v for k, v in cfg.items() if k in base})
    return base


def _monte_carlo(ctx, st: dict, runs: int, gains=None):
    from elevator_analysis.robustness.distributions import Uncertainty
    from elevator_analysis.robustness.sweep import SweepSpec, run_sweep

    spec = SweepSpec(seed=st["seed"], h=st["h"], duration=st["duration"],
                     chunk_size=st["chunk_size"], params=ctx.params, gains=gains or {},
                     uncertainty=Uncertainty.around(ctx.params))
    workers = max(1, min(2, os.cpu_count() or 1))
    return run_sweep(runs, spec, workers=workers)


def _summary_rows(summary: dict) -> list[list]:
    rows = []
    for name, s in summary.items():
        row = [name, s["runs"], s["failure_rate"]]
        for key, _ in _TABLE_METRICS:
            row += [s[key]["median"], s[key]["p95"]]
        row.append(s["saturated_fraction"]["mean"])
        rows.append(row)
    return rows


def _summary_columns() -> list[str]:
    cols = ["controller", "runs", "failure rate [-]"]
    for _, label in _TABLE_METRICS:
        cols += [f"{label} median", f"{label} p95"]
    return cols + ["time saturated [-] mean"]


def build(ctx) -> Section:
    """Build the robustness section (see the module docstring for its budget)."""
    from elevator_analysis.plots.robustness import (
        box_plots,
        ecdf_plot,
        sensitivity_plot,
        tuning_plot,
    )
    from elevator_analysis.robustness.distributions import Uncertainty

    st = _settings(ctx)
    sec = Section("robustness", "Robustness: Monte Carlo and fair tuning", settings=dict(st))
    unc = Uncertainty.around(ctx.params)
    sec.text(
        "Each Monte Carlo run draws one elevator and one disturbance from the distributions "
        "below (seeded per run index, so every controller meets the **same** draws). The "
        "controllers keep their nominal design model, so every deviation is a disturbance "
        "to reject. A run *fails* when the simulation diverges; metric statistics are over "
        "the runs that did not. Runs are simulated in chunks, each one batch simulation.")
    sec.table("robustness_distributions", ["parameter", "distribution", "unit", "meaning"],
              [[r["name"], r["distribution"], r["unit"], r["meaning"]]
               for r in unc.describe()], caption="Uncertain parameters")
    ctx.progress(f"robustness: Monte Carlo, {st['runs']} runs x 3 controllers")
    t0 = time.perf_counter()
    res = _monte_carlo(ctx, st, st["runs"])
    mc_seconds = time.perf_counter() - t0
    summary = res.summary()
    ctx.cache["robustness_sweep"] = res
    sec.table("robustness_summary", _summary_columns(), _summary_rows(summary),
              caption=f"Monte Carlo summary, {st['runs']} runs per controller "
                      f"(comfort profile, h = {st['h'] * 1e3:g} ms, {st['duration']:g} s)")
    sec.figure("robustness_boxplots", box_plots(res.rows),
               "Distributions over the Monte Carlo runs (whiskers 5th–95th percentile).")
    sec.figure("robustness_ecdf_rmse", ecdf_plot(res.rows, "rmse"),
               "Empirical CDF of the rim-speed RMSE; a curve ending below 1 shows failures.")
    sec.figure("robustness_ecdf_car_rmse", ecdf_plot(res.rows, "car_rmse"),
               "Empirical CDF of the car-speed RMSE (what passengers feel).")
    sec.figure("robustness_payload", sensitivity_plot(res.rows, "payload", "rmse"),
               "Rim-speed RMSE against the sampled payload.")
    metrics = {"runs": st["runs"], "seconds": round(mc_seconds, 2),
               "controllers": {k: {"failure_rate": v["failure_rate"],
                                   "rmse_median": v["rmse"]["median"],
                                   "rmse_p95": v["rmse"]["p95"],
                                   "mae_median": v["mae"]["median"],
                                   "saturated_fraction_mean": v["saturated_fraction"]["mean"]}
                               for k, v in summary.items()}}
    if st["tuning_budget"] > 0:
        metrics["tuning"] = _tuning(ctx, sec, st, tuning_plot)
        if st["tuned_runs"] > 0:
            metrics["tuned_monte_carlo"] = _tuned_monte_carlo(ctx, sec, st, res)
    else:
        sec.text("The quick report skips the tuning comparison (run the full report, or "
                 "`elevator-analysis tune`).")
    sec.metrics = metrics
    return sec


def _tuning(ctx, sec: Section, st: dict, tuning_plot) -> dict:
    from elevator_analysis.robustness.tuning import POPULATION, tune

    ctx.progress(f"robustness: tuning, budget {st['tuning_budget']} per controller")
    results = {}
    for name in ("fosmc-obs", "fosmc", "pismc"):
        results[name] = tune(name, budget=st["tuning_budget"], seed=st["seed"],
                             h=st["tuning_h"], duration=st["tuning_duration"],
                             params=ctx.params)
    ctx.cache["robustness_tuning"] = results
    sec.text(
        "### Fair tuning\n"
        "All three controllers are tuned by one procedure: differential evolution over the "
        "logarithms of their gains (each within a factor 10 of its default), the same seed, "
        f"the same population ({POPULATION}) and the same budget of "
        f"{st['tuning_budget']} candidate gain sets, minimising the mean rim-speed RMSE over "
        "three training cases (160, 800, 1440 kg, comfort profile) with penalties on time at "
        "the torque limit and on torque total variation above a budget. The tuned gains are "
        "then checked on held-out cases (the paper's four cases: other payloads and the fast "
        "profile). The report computes this with a deliberately **small** budget, at "
        f"h = {st['tuning_h'] * 1e3:g} ms, to stay within its time budget; "
        "`elevator-analysis tune --budget N` runs a larger one.")
    rows = []
    for name, r in results.items():
        rows.append([name, r.evaluations, r.objective_before, r.objective,
                     r.train_before["rmse"], r.train_after["rmse"],
                     r.heldout_before["rmse"], r.heldout_after["rmse"],
                     r.heldout_before["mae"], r.heldout_after["mae"],
                     r.heldout_before["torque_variation"], r.heldout_after["torque_variation"],
                     r.heldout_after["peak_torque"], r.heldout_after["diverged"]])
    sec.table("robustness_tuning", [
        "controller", "evaluations", "train objective before [m/s]",
        "train objective after [m/s]", "train RMSE before [m/s]", "train RMSE after [m/s]",
        "held-out RMSE before [m/s]", "held-out RMSE after [m/s]",
        "held-out MAE before [m/s]", "held-out MAE after [m/s]",
        "held-out torque TV before [N·m]", "held-out torque TV after [N·m]",
        "held-out peak torque after [N·m]", "held-out diverged after"], rows,
        caption="Before and after tuning (mean over the cases)")
    tv = results[next(iter(results))].settings["torque_variation_budget"]
    sec.text(
        f"The objective is the RMSE **plus** the penalties: with a torque-variation budget of "
        f"{tv:.3g} N·m per run, gains that chatter more than that pay for it. Where a "
        "controller's RMSE rises after tuning, its default gains broke the budget, and the "
        "tuner traded tracking for a smoother torque: that is the price of meeting the same "
        "effort constraint as the others.")
    gain_rows = []
    for name, r in results.items():
        for k in r.settings["tuned"]:
            gain_rows.append([name, k, float(np.asarray(r.default_gains[k])),
                              float(np.asarray(r.gains[k]))])
    sec.table("robustness_tuned_gains", ["controller", "gain", "default", "tuned"], gain_rows,
              caption="Tuned gains (the others keep their defaults)")
    sec.figure("robustness_tuning", tuning_plot(results),
               "Mean rim-speed RMSE with default and tuned gains, training and held-out cases.")
    return {name: {"heldout_rmse_before": r.heldout_before["rmse"],
                   "heldout_rmse_after": r.heldout_after["rmse"],
                   "train_objective_before": r.objective_before,
                   "train_objective_after": r.objective, "evaluations": r.evaluations,
                   "seconds": round(r.seconds, 2)} for name, r in results.items()}


def _tuned_monte_carlo(ctx, sec: Section, st: dict, default) -> dict:
    from elevator_analysis.plots.robustness import before_after_ecdf

    results = ctx.cache["robustness_tuning"]
    gains = {name: r.gains for name, r in results.items()}
    n = min(st["tuned_runs"], st["runs"])
    ctx.progress(f"robustness: Monte Carlo with the tuned gains, {n} runs x 3 controllers")
    tuned = _monte_carlo(ctx, st, n, gains)
    summary = tuned.summary()
    first = [r for r in default.rows if r["run"] < n]
    sec.table("robustness_tuned_summary", _summary_columns(), _summary_rows(summary),
              caption=f"Monte Carlo with the tuned gains: the first {n} draws of the sweep "
                      "above")
    sec.figure("robustness_before_after", before_after_ecdf(first, tuned.rows),
               f"RMSE and torque total variation over the same {n} draws with default "
               "(dashed) and tuned (solid) gains.")
    return {k: {"failure_rate": v["failure_rate"], "rmse_median": v["rmse"]["median"],
                "rmse_p95": v["rmse"]["p95"]} for k, v in summary.items()}
