"""Report section "comparison": the fair comparison, then the paper's setup (paper §5.2).

It leads with the fair comparison (:mod:`.fair`): every controller tuned to its best by one
rule, compared as Pareto fronts at equal effort, from the fronts shipped with the package
(no tuning is rerun). Then the paper's setup (sign switching, designed gains). Its contents:
the equivalents of the paper's Figs. 3–10 (per case: speed tracking, tracking
errors, torques; MAE/RMSE bars), the table of MAE/RMSE of all 4 × 5 runs, our reductions
next to the paper's (:data:`~elevator_analysis.simulation.cases.PAPER_REDUCTIONS`, reference data
of the
paper; everything else is computed here) with a discussion of why they differ, the
observer's estimate against the true disturbance, car speed against sheave speed, and the
gains of all five controllers.

All twelve runs are one batched time loop (:func:`~elevator_analysis.simulation.simulator.compare`).
The results are cached in ``ctx.cache["comparison"]`` (``results``, ``rows``,
``reductions``, ``h``) for the bounds and robustness sections.

Budget: about 5 s at h = 1 ms (4 case figures). Quick: h = 2 ms and the case figures of
cases 1 and 4 only (about 1.5 s); the tables and the other figures are kept.
"""

from __future__ import annotations

import time

import numpy as np

from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.plots.simulation import (
    plot_car_vs_sheave,
    plot_case,
    plot_disturbance_estimate,
    plot_error_bars,
    plot_reductions,
)
from elevator_analysis.report.document import Section
from elevator_analysis.simulation.cases import PAPER_REDUCTIONS, paper_cases
from elevator_analysis.simulation.simulator import compare, comparison_rows, reductions

__all__ = ["build", "SECTION_ID"]

SECTION_ID = "comparison"

NAMES = CONTROLLER_NAMES
OTHERS = tuple(n for n in NAMES if n != "fosmc-obs")


def _gain_rows(params: ElevatorParams, trip=None):
    """Rows of the gains table: the stored defaults, or the gains designed for ``params``
    and ``trip``."""
    from elevator_analysis.controllers.gains import designed_gain_set, gains_table

    table = gains_table(designed_gain_set(params, trip))
    return [[r["controller"], r["block"], r["name"], r["symbol"], r["value"], r["unit"]]
            for r in table]


def _discussion(rows, red, h: float, d_max: float, params=None) -> str:
    """The honest comparison with the paper, every number and claim computed."""
    by = {(r["case"], r["controller"]): r for r in rows}
    cases = list(dict.fromkeys(r["case"] for r in rows))
    ours_mae = [r["ours"] for r in red if r["metric"] == "mae"]
    paper_mae = [r["paper"] for r in red if r["metric"] == "mae" and r["paper"] is not None]
    best = [c for c in cases if (c, "fosmc-obs") in by and all(
        by[(c, "fosmc-obs")][m] <= by[(c, o)][m] for o in OTHERS
        if (c, o) in by for m in ("mae", "rmse"))]
    obs_rmse = [by[(c, "fosmc-obs")]["rmse"] for c in cases if (c, "fosmc-obs") in by]
    bench_rmse = [by[(c, o)]["rmse"] for c in cases for o in ("fosmc", "pismc")
                  if (c, o) in by]
    obs_car = [by[(c, "fosmc-obs")]["car_rmse"] for c in cases if (c, "fosmc-obs") in by]
    car_ratio = [by[(c, "fosmc-obs")]["car_rmse"] / by[(c, "fosmc-obs")]["rmse"]
                 for c in cases if (c, "fosmc-obs") in by]
    ours_by_case = {c: np.mean([r["ours"] for r in red if r["case"] == c]) for c in cases}
    paper_by_case = {c: np.mean([r["paper"] for r in red if r["case"] == c
                                 and r["paper"] is not None] or [np.nan]) for c in cases}
    spread = float(np.ptp(list(ours_by_case.values())))
    theirs = [paper_by_case[c] for c in cases]
    paper_trend = (f"grow from case {cases[0]} to {cases[-1]}"
                   if all(b > a for a, b in zip(theirs, theirs[1:], strict=False))
                   else "do not grow steadily from case to case")
    compared = len({r["controller"] for r in rows})
    ranking = (f"FOSMC + observer has the smallest MAE and RMSE of the {compared} "
               "controllers in every case" if len(best) == len(cases) else
               f"FOSMC + observer has the smallest MAE and RMSE of the {compared} "
               f"controllers in cases {best} only")
    trend = ", ".join(f"case {c}: {ours_by_case[c]:.1f} % (paper {paper_by_case[c]:.1f} %)"
                      for c in cases)
    if not paper_mae:
        paper_mae = [np.nan]
    lines = [
        "### Why our reductions differ from the paper's",
        f"Our FOSMC + observer reduces the rim-speed MAE by {min(ours_mae):.1f}–"
        f"{max(ours_mae):.1f} % against the two benchmarks; the paper reports "
        f"{min(paper_mae):.1f}–{max(paper_mae):.1f} %. {ranking}"
        f"{', as in the paper' if len(best) == len(cases) else ', unlike the paper'}; the size "
        "differs, and it is not meant to match:",
        "- **Different plant.** The paper publishes no plant values; ours is "
        + ("the toolkit's illustrative 1600 kg, 2.5 m/s elevator" if params is None
           or params == ElevatorParams() else
           f"the configured elevator (rated load {params.rated_load:g} kg)")
        + ". The simulated plant is the *physical* "
        "coupled plant (rope reactions on the sheave, stiffness following the car, gravity "
        "imbalance, Coulomb friction), not the paper's model with a lumped input.",
        "- **Different gains.** The paper's gains are unpublished; ours come from one "
        "documented procedure for all five controllers (gains table below). Without an "
        "observer a sliding-mode controller needs a switching gain above the whole "
        f"disturbance (here up to {d_max:.0f} m/s² in |D|), and with a pure sign "
        "function sampled at h that gain chatters: the benchmarks' rim-speed RMSE is "
        f"{min(bench_rmse):.3g}–{max(bench_rmse):.3g} m/s against {min(obs_rmse):.3g}–"
        f"{max(obs_rmse):.3g} m/s with the observer, which only has to switch against the "
        "estimation error.",
        f"- **Trend with load and speed.** The mean reduction per case is {trend}. "
        + ((f"The paper's {paper_trend}; ours are flat (within "
            f"{spread:.1f} points), because the benchmarks' error here is the chattering band "
            "set by the switching gain and h, which does not depend on the payload or the "
            "profile.") if spread < 5.0 else
           f"Ours vary by {spread:.1f} points across the cases."),
        f"- **Sampled loop.** Ours is a sampled-data loop (h = {h * 1e3:g} ms, ZOH torque, "
        "speed measured at the sheave, the observer fed by the measured speed only); the "
        "sliding modes converge to bands whose width grows with h, which penalises the "
        "sign-switching benchmarks most.",
        "- **What passengers feel.** The controllers regulate the rim speed; the car follows "
        "through the elastic rope. With the observer the car-speed RMSE is "
        f"{min(obs_car):.3g}–{max(obs_car):.3g} m/s, {min(car_ratio):.1f}–"
        f"{max(car_ratio):.1f}× its rim-speed RMSE: the rope mode, which none of the three "
        "rim-speed controllers damps, limits what they give the car.",
    ]
    return "\n".join(lines)


def _panels(fig) -> str:
    """The panels of a figure as its axes' titles say them: "(a) speed tracking, ..."."""
    return ", ".join(ax.get_title().split("\n")[-1] for ax in fig.axes if ax.get_title())


def _boundary_layer_variant(ctx, sec: Section, cases, h: float, rows) -> dict:
    """The same comparison with a boundary layer φ = k4·h on every switching function.

    The paper's laws switch with ``sgn``; sampled at h, a switching gain k4 leaves a chattering
    band of about k4·h in s. Smoothing every controller's switch the same way (φ equal to the
    band the sampling leaves anyway) shows what remains of the observer's advantage once no
    controller is penalised for chattering.
    """
    from elevator_analysis.controllers.factory import designed_controllers

    # the PI has no switching function: it runs as it is
    designed = designed_controllers(ctx.params, trip=ctx.trip)
    k4 = {n: float(getattr(c.gains, "switching_gain", 0.0)) for n, c in designed.items()}
    ctrls = {n: (designed_controllers(ctx.params, [n], trip=ctx.trip, boundary_layer=k4[n] * h)[n]
                 if "boundary_layer" in type(designed[n].gains).field_names() else designed[n])
             for n in NAMES}
    ctx.progress(f"comparison: the same {len(cases) * len(NAMES)} runs with a boundary "
                 "layer phi = k4 h")
    bl_results = compare(cases, controllers=ctrls, ride=False)
    bl_rows = comparison_rows(bl_results)
    bl_red = reductions(bl_results)
    sgn = {(r["case"], r["controller"]): r for r in rows}
    sec.text(
        "### The same comparison with a boundary layer on every switch\n"
        "A sign function sampled at h leaves a chattering band of about k4·h in s, so the "
        "benchmarks, whose k4 must dominate the whole disturbance, are penalised most. Here "
        "every controller's `sgn(s)` is replaced by a saturation of width φ = k4·h (its own "
        "k4), the band the sampling leaves anyway, and nothing else changes.")
    sec.table("comparison_boundary_layer",
              ["case", "controller", "φ [m/s]", "MAE [m/s]", "RMSE [m/s]", "car RMSE [m/s]",
               "torque variation [N·m]", "torque variation with sgn [N·m]"],
              [[r["case"], r["controller"], k4[r["controller"]] * h, r["mae"],
                r["rmse"], r["car_rmse"], r["torque_variation"],
                sgn[(r["case"], r["controller"])]["torque_variation"]] for r in bl_rows],
              "Rim-speed and car-speed errors with a boundary layer φ = k4·h on every "
              "controller, and the torque total variation with and without it.")
    last = list(cases)[-1]
    fig = plot_case(bl_results, last, title=f"case {last} with a boundary layer φ = k4·h, "
                                            f"h = {h * 1e3:g} ms")
    sec.figure(f"comparison_case{last}_boundary_layer", fig,
               f"Case {last} with the boundary layer on every controller: {_panels(fig)}. "
               "Compare with the sign-switching figure above.", fold=True)
    sec.table("comparison_boundary_layer_reductions",
              ["case", "metric", "FOSMC + Obs versus", "ours with φ [%]", "paper [%]"],
              [[r["case"], r["metric"].upper(), r["versus"], r["ours"],
                "" if r["paper"] is None else r["paper"]] for r in bl_red],
              "Reductions by FOSMC + observer when every controller has the boundary layer.",
              float_format="{:.2f}")
    by = {(r["case"], r["controller"]): r for r in bl_rows}
    mae = [r["ours"] for r in bl_red if r["metric"] == "mae"]
    rms = [r["ours"] for r in bl_red if r["metric"] == "rmse"]
    car_worse = [c for c in dict.fromkeys(r["case"] for r in bl_rows)
                 if by[(c, "fosmc-obs")]["car_rmse"] > min(by[(c, o)]["car_rmse"]
                                                           for o in OTHERS if (c, o) in by)]
    tv_cut = [sgn[k]["torque_variation"] / by[k]["torque_variation"] for k in by]
    from elevator_analysis.report.fair_text import paper_setup_sentence

    # the ranking is generated from the rows (it may flip); only the mechanism is typed
    sec.text(
        f"With the boundary layer the torque total variation falls by {min(tv_cut):.0f}–"
        f"{max(tv_cut):.0f}×. " + paper_setup_sentence(bl_rows, "With it") + " "
        f"The reductions by FOSMC + observer against the benchmarks are {min(mae):.1f}–"
        f"{max(mae):.1f} % on the MAE and {min(rms):.1f}–{max(rms):.1f} % on the RMSE. "
        + (f"On the **car** speed another controller is better in case(s) {car_worse}: the "
           "observer cancels the rope reactions at the sheave quickly, which holds the rim "
           "speed but does not damp the car on its rope." if car_worse else ""))
    ctx.cache.setdefault("comparison", {})["boundary_layer_rows"] = bl_rows
    return {"errors": bl_rows, "reductions": bl_red}


def _bandwidth_note(ctx) -> str:
    """The controllers' common bandwidth set against the model section's advice."""
    from elevator_analysis.controllers.gains import BANDWIDTH_FRACTION, rope_anti_resonance

    f_ar = rope_anti_resonance(ctx.params)
    text = (f"All five controllers share the design bandwidth f_c = "
            f"{BANDWIDTH_FRACTION * f_ar:.2f} Hz, {BANDWIDTH_FRACTION:g} × the lowest rope "
            f"anti-resonance over the paper's payloads ({f_ar:.2f} Hz).")
    model = ctx.cache.get("model")
    if model and "max_recommended_bandwidth_hz" in model:
        advice = model["max_recommended_bandwidth_hz"]
        where = ("closer to the rope mode than that" if BANDWIDTH_FRACTION * f_ar > advice
                 else "within it")
        text += (" The model section's conservative advice, a factor 3 below the lowest "
                 f"anti-resonance up to the rated load, would be {advice:.2f} Hz; the "
                 f"designed loops sit {where}.")
    return text


def _user_cases(ctx, sec: Section) -> list[dict]:
    """Run the configuration's own cases (``[cases]`` of ``--config``), if any."""
    user = (ctx.config or {}).get("cases")
    if not user:
        return []
    ctx.progress(f"comparison: {len(user)} configured case(s) x {len(NAMES)} controllers")
    groups: dict = {}
    for key, case in user.items():  # one batched loop per (h, duration)
        groups.setdefault((case.h, case.duration), {})[key] = case
    from elevator_analysis.controllers.factory import designed_controllers

    rows = []
    for group in groups.values():
        rows += comparison_rows(compare(
            group, controllers=designed_controllers(ctx.params, trip=ctx.trip)))
    sec.text("### The configured cases\nThe cases of the configuration file, run with the "
             "same five controllers on the configured elevator.")
    sec.table("comparison_user_cases",
              ["case", "controller", "MAE [m/s]", "RMSE [m/s]", "car RMSE [m/s]",
               "peak torque [N·m]", "saturated [-]"],
              [[r["case"], r["controller"], r["mae"], r["rmse"], r["car_rmse"],
                r["peak_torque"], r["saturated_fraction"]] for r in rows],
              "Tracking errors on the configured cases.")
    return rows


def build(ctx) -> Section:
    """Build the "comparison" section.

    Parameters
    ----------
    ctx : ReportContext
        Uses ``params`` (the elevator), ``quick`` (h = 2 ms, two case figures) and
        ``cache`` (writes ``cache["comparison"]``).

    Returns
    -------
    Section
    """
    t0 = time.perf_counter()
    h = 2e-3 if ctx.quick else 1e-3
    sec = Section(SECTION_ID, "Comparison of the controllers: at equal information and "
                              "equal effort, then the "
                              "paper's setup (§5.2)")
    from elevator_analysis.report.sections.fair import add_fair_comparison

    fair = add_fair_comparison(ctx, sec)
    cases = paper_cases(h=h, params=ctx.params, trip=ctx.trip)
    ctx.progress(f"comparison: 4 cases x {len(NAMES)} controllers at h = {h * 1e3:g} ms (one loop)")
    from elevator_analysis.controllers.factory import designed_controllers

    results = compare(cases, controllers=designed_controllers(ctx.params, trip=ctx.trip))
    rows = comparison_rows(results)
    red = reductions(results)
    ctx.cache["comparison"] = {"results": results, "rows": rows, "reductions": red, "h": h}

    sec.settings = {"h": h, "duration": cases[1].duration, "controllers": list(NAMES),
                    "cases": {k: c.to_dict() for k, c in cases.items()},
                    "plant": "physical coupled plant, exact ZOH, stiffness following the car"}
    sec.text(
        "### The paper's setup: sign switching, designed gains\n"
        f"The paper's four cases (empty car and {cases[2].payload:g} kg on the comfort "
        f"profile, {cases[3].payload:g} kg and {cases[4].payload:g} kg on the fast profile), "
        "each run with FOSMC + FASMO observer, "
        "FOSMC alone and PISMC, all twelve in one batched simulation of the physical "
        f"rope-elastic plant, sampled at h = {h * 1e3:g} ms with a zero-order-hold torque, "
        "from rest at brake release (δ = 0, no pre-torque). Errors are over all sample "
        f"instants of the {cases[1].duration:g} s runs (Eq. 70/71). The PISMC form (PI "
        "sliding surface with equivalent control) is the project's choice; the paper does "
        "not give it. "
        + ("*Quick report: h = 2 ms and the case figures of cases 1 and 4 only.*"
           if ctx.quick else ""))

    # figures per case (paper Figs. 3, 5, 7, 9)
    fig_cases = (1, 4) if ctx.quick else (1, 2, 3, 4)
    paper_fig = {1: 3, 2: 5, 3: 7, 4: 9}
    for c in fig_cases:
        fig = plot_case(results, c)
        sec.figure(f"comparison_case{c}", fig,
                   f"Case {c} (the paper's Fig. {paper_fig[c]}): {_panels(fig)}. A shaded band "
                   "is the min–max of a chattering signal over a few samples, its line the "
                   "mean.", fold=c != fig_cases[-1])
    sec.figure("comparison_error_bars", plot_error_bars(rows),
               "MAE and RMSE of the rim-speed error per case (the paper's Figs. 4, 6, 8, 10; "
               "log scale).")
    sec.table("comparison_errors",
              ["case", "controller", "MAE [m/s]", "RMSE [m/s]", "car MAE [m/s]",
               "car RMSE [m/s]", "peak torque [N·m]", "torque variation [N·m]",
               "saturated [-]"],
              [[r["case"], r["controller"], r["mae"], r["rmse"], r["car_mae"], r["car_rmse"],
                r["peak_torque"], r["torque_variation"], r["saturated_fraction"]]
               for r in rows],
              "Tracking errors of the rim speed (the paper's metric) and of the car speed, "
              "peak torque, total variation of the torque (a chattering measure) and the "
              "share of samples at the torque limit.")

    sec.table("comparison_reductions",
              ["case", "metric", "FOSMC + Obs versus", "ours [%]", "paper [%]"],
              [[r["case"], r["metric"].upper(), r["versus"], r["ours"],
                "" if r["paper"] is None else r["paper"]] for r in red],
              "Reduction of MAE/RMSE by FOSMC + observer, 100 (theirs − ours)/theirs. Ours are "
              "computed; the paper's are its reported values (Sun et al. 2024, §5.2), "
              "reference data, not a target.", float_format="{:.2f}")
    sec.figure("comparison_reductions", plot_reductions(red),
               "Our reductions (computed) beside the paper's (reported), the table's values.",
               fold=True)
    d_max = max(float(np.nanmax(np.abs(r.d_true))) for r in results.values())
    headline, reasons = _discussion(rows, red, h, d_max, ctx.params).split("\n- ", 1)
    sec.text(headline)
    sec.text("- " + reasons, fold="The reasons: plant, gains, trend with load and speed, "
                                  "sampled loop, what passengers feel")

    boundary_layer = _boundary_layer_variant(ctx, sec, cases, h, rows)
    user_rows = _user_cases(ctx, sec)

    sec.figure("comparison_disturbance", plot_disturbance_estimate(results),
               "The FASMO estimate D̂ against the true lumped disturbance D = a_sheave − "
               "(−(H/J) v + (R/J) u) of the simulated plant, in m/s².", fold=True)
    sec.figure("comparison_car_vs_sheave", plot_car_vs_sheave(results, 4),
               f"Case 4 ({cases[4].payload:g} kg, fast): the car-speed error and the rope "
               "speed difference "
               "v_sheave − v_car: the elastic rope between the controlled sheave and the car.",
               fold=True)
    gains = _gain_rows(ctx.params, ctx.trip)
    sec.text(_bandwidth_note(ctx))
    if gains:
        sec.table("comparison_gains", ["controller", "block", "name", "symbol", "value",
                                       "unit"], gains,
                  "Gains of the five controllers (designed by one procedure, see the "
                  "control-laws documentation).")

    from elevator_analysis.report.findings import fair_finding, fronts_caveat, paper_setup_finding

    sec.finding(fair_finding(fair["winners"]) + fronts_caveat(
        ctx.params, fair["settings"].get("params"), ctx.config.get("source"),
        trip=ctx.trip, fronts_trip=fair["settings"].get("trip")))
    sec.finding(paper_setup_finding(
        rows, [r["ours"] for r in red if r["metric"] == "mae"],
        [r["paper"] for r in red if r["metric"] == "mae" and r["paper"] is not None]))
    obs = {c: results[(c, "fosmc-obs")] for c in cases}
    sec.metrics = {
        "h": h,
        "errors": [{k: v for k, v in r.items()} for r in rows],
        "reductions": red,
        "paper_reductions": {str(c): {f"{m}_vs_{o}": v for (m, o), v in d.items()}
                             for c, d in PAPER_REDUCTIONS.items()},
        "observer_rmse": {str(c): r.metrics["disturbance_rmse"] for c, r in obs.items()},
        "max_rmse_fosmc_obs": float(np.max([r.metrics["rmse"] for r in obs.values()])),
        "boundary_layer": boundary_layer,
        "user_cases": user_rows,
        "fair": fair,
        "seconds": round(time.perf_counter() - t0, 2),
    }
    return sec
