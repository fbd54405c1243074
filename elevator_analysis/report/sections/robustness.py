"""Report section "robustness": Monte Carlo distributions and out-of-spec rates (divergence
their part; docs: theory/spec), with the designed gains and at the fair comparison's front
points.

Full report: :data:`FULL`: 200 runs per controller of the 10 s comfort ride at h = 1 ms with
the designed gains; then the first 100 of the same draws with each controller at its best
point of the shipped Pareto fronts (:func:`~elevator_analysis.robustness.pareto.
shipped_fronts`) within the smallest of the fair comparison's torque-variation budgets at
which every controller with a front has a point
(:func:`~elevator_analysis.robustness.pareto_effort.shared_budget`, by training values).
No tuning is run here (the fronts ship with the package: a short tuning of a few evaluations
would not be fair).
Quick report: :data:`QUICK`: 20 runs, and the same 20 draws at the front points, at h = 2 ms.
A ``ctx.config["robustness"]`` mapping overrides these keys (the ``[robustness]`` table of the
TOML configuration; ``tuned_runs`` is the number of draws run at the front points, 0 for
none; ``tuning_budget`` is accepted and not used). The limits of a run in spec are
``ctx.config["spec"]`` (the ``[spec]`` table; :class:`~elevator_analysis.simulation.spec.Spec`'s
defaults without it). The settings used are shown in the section.
"""

from __future__ import annotations

import dataclasses
import os
import time

from elevator_analysis.report.document import Section

__all__ = ["build", "FULL", "QUICK"]

FULL = {"runs": 200, "seed": 2024, "h": 1e-3, "duration": 10.0, "chunk_size": 100,
        "tuned_runs": 100}
QUICK = {"runs": 20, "seed": 2024, "h": 2e-3, "duration": 10.0, "chunk_size": 10,
         "tuned_runs": 20}

_TABLE_METRICS = [("rmse", "RMSE [m/s]"), ("mae", "MAE [m/s]"), ("car_rmse", "car RMSE [m/s]"),
                  ("peak_torque", "peak torque [N·m]"),
                  ("torque_variation", "torque TV [N·m]"),
                  ("ride_peak_jerk", "car peak jerk [m/s³]"),
                  ("oscillation", "oscillation [m/s]")]

_CRITERIA = [("diverged", "diverged"), ("rmse", "rim RMSE"),
             ("saturated_fraction", "at the torque limit"), ("oscillation", "oscillation"),
             ("stop_error", "stopping error"), ("rollback", "rollback")]
"""The columns of the out-of-spec table: each criterion of the spec (docs: theory/spec)."""


def _limits(ctx):
    from elevator_analysis.simulation.spec import Spec

    spec = (ctx.config or {}).get("spec")
    return spec if isinstance(spec, Spec) else Spec()


def _settings(ctx) -> dict:
    base = dict(QUICK if ctx.quick else FULL)
    cfg = (ctx.config or {}).get("robustness", {})
    if isinstance(cfg, dict):
        base.update({k: v for k, v in cfg.items() if k in base})
    return base


def _monte_carlo(ctx, st: dict, runs: int, gains=None, controllers=None, information="paper"):
    from elevator_analysis.robustness.distributions import Uncertainty
    from elevator_analysis.robustness.sweep import CONTROLLERS, SweepSpec, run_sweep

    duration = st["duration"]
    if "duration" not in (ctx.config or {}).get("robustness", {}):   # the trip's whole run
        duration = max(duration, ctx.trip.run_duration)
    spec = SweepSpec(seed=st["seed"], h=st["h"], duration=duration, trip=ctx.trip,
                     chunk_size=st["chunk_size"], params=ctx.params, gains=gains or {},
                     uncertainty=Uncertainty.around(ctx.params),
                     controllers=tuple(controllers or CONTROLLERS), information=information,
                     limits=_limits(ctx))
    workers = max(1, min(2, os.cpu_count() or 1))
    return run_sweep(runs, spec, workers=workers)


def _summary_rows(summary: dict) -> list[list]:
    rows = []
    for name, s in summary.items():
        row = [name, s["runs"], s["out_of_spec_rate"], s["divergence_rate"]]
        for key, _ in _TABLE_METRICS:
            row += [s[key]["median"], s[key]["p95"]]
        row.append(s["saturated_fraction"]["mean"])
        rows.append(row)
    return rows


def _summary_columns() -> list[str]:
    cols = ["controller", "runs", "out of spec [-]", "of which diverged [-]"]
    for _, label in _TABLE_METRICS:
        cols += [f"{label} median", f"{label} p95"]
    return cols + ["time saturated [-] mean"]


def _spec_rows(summary: dict) -> list[list]:
    return [[name, s["out_of_spec_rate"], *[s["out_of_spec"].get(k, float("nan"))
                                           for k, _ in _CRITERIA]]
            for name, s in summary.items()]


def _spec_columns() -> list[str]:
    return ["controller", "out of spec [-]", *[f"{label} [-]" for _, label in _CRITERIA]]


def _rates(summary: dict) -> dict:
    return {k: {"out_of_spec_rate": v["out_of_spec_rate"],
                "divergence_rate": v["divergence_rate"], "out_of_spec": v["out_of_spec"],
                "rmse_median": v["rmse"]["median"], "rmse_p95": v["rmse"]["p95"]}
            for k, v in summary.items()}


def build(ctx) -> Section:
    """Build the robustness section (see the module docstring for its budget).

    Parameters
    ----------
    ctx : ReportContext
        Uses ``params``, ``quick``, ``config["robustness"]`` and ``cache`` (writes
        ``cache["robustness_sweep"]``).

    Returns
    -------
    Section
    """
    from elevator_analysis.plots.robustness import box_plots, ecdf_plot, sensitivity_plot
    from elevator_analysis.report.findings import robustness_finding
    from elevator_analysis.robustness.distributions import Uncertainty
    from elevator_analysis.robustness.sweep import CONTROLLERS

    st = _settings(ctx)
    limits = _limits(ctx)
    sec = Section("robustness", "Robustness: Monte Carlo with the designed gains and at the "
                                "fair comparison's front points", settings=dict(st))
    unc = Uncertainty.around(ctx.params)
    cfg = (ctx.config or {}).get("robustness", {})
    if isinstance(cfg, dict) and "tuning_budget" in cfg:
        # a key this section does not use: say so instead of ignoring it silently
        sec.text(f"*The configuration's `tuning_budget = {cfg['tuning_budget']}` is not "
                 "used: this section runs no tuning; it uses the fair comparison's shipped "
                 "fronts (`elevator-analysis tune --pareto` recomputes them).*")
    sec.text(
        "Each Monte Carlo run draws one elevator and one disturbance from the distributions "
        "below (seeded per run index, so every controller meets the **same** draws). The "
        "controllers keep their nominal design model, so every deviation is a disturbance "
        "to reject. A run is *out of spec* when it diverges or breaks one of "
        f"{limits.describe()} (`ea.Spec`); divergence is one part of being out of spec, "
        "not the whole of it. Metric statistics are over the runs that did not diverge. "
        "Runs are simulated in chunks, each one batch simulation.")
    sec.table("robustness_distributions", ["parameter", "distribution", "unit", "meaning"],
              [[r["name"], r["distribution"], r["unit"], r["meaning"]]
               for r in unc.describe()], caption="Uncertain parameters", fold=True)
    ctx.progress(f"robustness: Monte Carlo, {st['runs']} runs x {len(CONTROLLERS)} "
                 "controllers")
    t0 = time.perf_counter()
    res = _monte_carlo(ctx, st, st["runs"])
    mc_seconds = time.perf_counter() - t0
    summary = res.summary()
    ctx.cache["robustness_sweep"] = res
    sec.table("robustness_summary", _summary_columns(), _summary_rows(summary),
              caption=f"Monte Carlo summary with the designed gains, {st['runs']} runs per "
                      f"controller (comfort profile, h = {st['h'] * 1e3:g} ms, "
                      f"{st['duration']:g} s); out of spec: diverged, or a limit broken")
    sec.table("robustness_out_of_spec", _spec_columns(), _spec_rows(summary),
              caption="Share of the runs out of spec with the designed gains, and by each "
                      f"criterion ({limits.describe()}; a diverged run counts under "
                      "diverged only)", fold=True)
    sec.figure("robustness_boxplots", box_plots(res.rows),
               "Distributions over the Monte Carlo runs (whiskers 5th–95th percentile; the "
               "summary table gives their medians and 95th percentiles).", fold=True)
    sec.figure("robustness_ecdf_rmse", ecdf_plot(res.rows, "rmse", limit=limits.max_rmse),
               "Empirical CDF of the rim-speed RMSE; a curve ending below 1 shows diverged "
               f"runs, the dashed line the limit of {limits.max_rmse * 1e3:g} mm/s (runs to its "
               "right are out of spec).")
    sec.figure("robustness_ecdf_car_rmse", ecdf_plot(res.rows, "car_rmse"),
               "Empirical CDF of the car-speed RMSE (what passengers feel).", fold=True)
    sec.figure("robustness_payload", sensitivity_plot(res.rows, "payload", "rmse"),
               "Rim-speed RMSE against the sampled payload.", fold=True)
    metrics = {"runs": st["runs"], "seconds": round(mc_seconds, 2),
               "spec": dataclasses.asdict(limits),
               "controllers": {k: {**r, "mae_median": summary[k]["mae"]["median"],
                                   "saturated_fraction_mean":
                                       summary[k]["saturated_fraction"]["mean"]}
                               for k, r in _rates(summary).items()}}
    front = {}
    if st["tuned_runs"] > 0:
        front = _front_points(ctx, sec, st, res)
        if front:
            metrics["front_points"] = front
    else:
        sec.text("The Monte Carlo at the fair comparison's front points is switched off "
                 "(`tuned_runs = 0`); the comparison section has the fronts.")
    fr = front.get("controllers", {})
    sec.finding(robustness_finding(
        st["runs"], {k: v["out_of_spec_rate"] for k, v in summary.items()},
        {k: v["divergence_rate"] for k, v in summary.items()}, limits.describe(),
        front.get("runs", 0), {k: v["out_of_spec_rate"] for k, v in fr.items()},
        {k: v["divergence_rate"] for k, v in fr.items()},
        {k: v["rmse_median"] for k, v in fr.items()}))
    sec.metrics = metrics
    return sec


def _front_points(ctx, sec: Section, st: dict, default) -> dict:
    """Monte Carlo with each controller at its shipped front point chosen within the
    shared budget (:func:`~elevator_analysis.robustness.pareto_effort.shared_budget`; a
    controller without a point there is left out), on the first draws of ``default``."""
    from elevator_analysis.controllers.fronts import front_information
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.plots.robustness import before_after_ecdf
    from elevator_analysis.robustness.pareto import equal_effort_table, shipped_fronts
    from elevator_analysis.robustness.pareto_effort import shared_budget

    fronts = shipped_fronts()
    budget = shared_budget(fronts)          # a file without budgets is refused there
    rows = [r for r in equal_effort_table(fronts, [budget]) if r["point"] is not None
            and r["controller"] in default.spec.controllers]
    gains = {r["controller"]: dict(fronts["controllers"][r["controller"]]["front"]
                                   [r["point"]]["gains"]) for r in rows}
    names = [n for n in default.spec.controllers if n in gains]
    n = min(st["tuned_runs"], st["runs"])
    ctx.progress(f"robustness: Monte Carlo at the front points, {n} runs x {len(names)} "
                 "controllers")
    t0 = time.perf_counter()
    # each controller at the information level its front was tuned at
    levels = {name: front_information(fronts, name) or "paper" for name in names}
    tuned = _monte_carlo(ctx, st, n, gains, names, levels)
    seconds = time.perf_counter() - t0
    summary = tuned.summary()
    first = [r for r in default.rows if r["run"] < n]
    sec.text(
        "### At the fair comparison's front points\n"
        "The fair comparison (comparison section) tunes every controller by one rule and "
        "compares the Pareto fronts shipped with the package. Here each controller runs at "
        "the point the comparison chooses within the smallest torque-variation budget "
        "that holds a point of every front (the lowest training rim-speed RMSE within the "
        "training torque variation; the "
        f"budgets are fixed before tuning), {budget:.3g} N·m, at the information level "
        f"`{fronts.get('settings', {}).get('information', 'paper')}`, on the first {n} "
        "draws of the sweep above. No tuning is run here."
        + ("" if ctx.params == ElevatorParams() else
           " *The fronts were computed for the nominal elevator, not the configured one.*")
        + (f" *The fronts were tuned at h = {fronts.get('settings', {}).get('h', 1e-3):g} s;"
           f" this sweep runs at h = {st['h']:g} s.*"
           if st["h"] != fronts.get("settings", {}).get("h", st["h"]) else ""))
    sec.table("robustness_front_points",
              ["controller", "front point", "held-out RMSE [m/s]",
               "held-out torque variation [N·m]", "gains"],
              [[r["controller"], r["point"], r["held_out_rmse"],
                r["held_out_torque_variation"],
                ", ".join(f"{k} = {v:.4g}" for k, v in gains[r["controller"]].items())]
               for r in rows if r["controller"] in names],
              caption=f"The front points used: chosen by their training values within "
                      f"{budget:.3g} N·m",
              fold=True)
    sec.table("robustness_front_summary", _summary_columns(), _summary_rows(summary),
              caption=f"Monte Carlo at the front points: the first {n} draws of the sweep "
                      "above")
    sec.table("robustness_front_out_of_spec", _spec_columns(), _spec_rows(summary),
              caption="Share of the runs out of spec at the front points, and by each "
                      "criterion", fold=True)
    sec.figure("robustness_before_after", before_after_ecdf(first, tuned.rows),
               f"RMSE and torque total variation over the same {n} draws with the designed "
               "gains (dashed) and at the front points, tuned by NSGA-II (solid); the two "
               "summary tables give their medians and 95th percentiles.", fold=True)
    return {"budget": budget, "runs": n, "seconds": round(seconds, 2),
            "points": {r["controller"]: r["point"] for r in rows if r["controller"] in names},
            "controllers": _rates(summary)}
