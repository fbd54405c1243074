"""Report section "bounds": the fixed-time bounds against simulation and numerical checks.

Contents: the bounds of Eq. 52, 55 and 62 for the designed gains; the fixed-time
experiment (ideal loop, contrast laws, observer, physical plant); the cross-check of the CasADi
closed loop against the numpy simulator; the multistart Lyapunov checks; the worst case over
the uncertainty box; prose with the computed conservatism of the bounds.

Budget: about 20 s (quick: about 3 s). Results are put in ``ctx.cache["bounds"]``.

Examples
--------
>>> from elevator_analysis.report import ReportContext
>>> sec = build(ReportContext(quick=True))                 # doctest: +SKIP
>>> sec.metrics["reaching_time_bound"] > 0                 # doctest: +SKIP
True
"""

from __future__ import annotations

import math

import numpy as np

from ...bounds import design_disturbance, settling_bounds
from ...plots.bounds import plot_convergence_times, plot_observer_times, plot_physical_times
from ..document import Section

__all__ = ["build"]


def _fmt(x: float) -> str:
    return "not within the horizon" if not math.isfinite(x) else f"{x:.3g} s"


def _bounds_table(sec: Section, params) -> dict:
    from ...gains import designed_controllers

    rows, out = [], {}
    ctrls = designed_controllers(params, ("fosmc-obs", "fosmc"))
    for name in ("fosmc-obs", "fosmc"):
        c = ctrls[name]
        dd = design_disturbance(name, params,
                                c.observer.gains if c.observer is not None else None)
        b = settling_bounds(c, dd["d_max"])
        out[name] = (b, dd)
        rows.append([name, dd["d_max"], c.gains.switching_gain,
                     settling_bounds(c, 0.0).reaching_time, b.reaching_time,
                     b.sliding_time, b.sliding_time_integer,
                     "-" if b.observer_time is None else b.observer_time])
    sec.table("bounds_formulas",
              ["controller", "design d_max [m/s²]", "k4 [m/s²]", "T1 with d = 0 [s]",
               "T1 with the design d_max (Eq. 62) [s]", "T (Eq. 55) [s]",
               "T integer-order, tight [s]", "T_d (Eq. 52) [s]"], rows,
              "Fixed-time bounds for the designed gains. T1 is given for d = 0 (the ideal "
              "loop of the experiment below) and for the design d_max, the disturbance the "
              "design sized k4 on: the observer's residual Ḋ_max/α2 with the observer, "
              "max|D| without. T_d uses the splitting constant ρ = 0.5.")
    return out


#: Why Eq. 55 does not apply to the fractional surface (a proof sketch, not a result).
THEORY = (
    "### Why the sliding-phase bound (Eq. 55) does not apply to the fractional surface\n"
    "On s = 0 the error obeys the integral equation e = −ρ I^{α0} g(e). If e vanished "
    "identically from some finite T on, then ∫_0^T (t−τ)^{α0−1} g(e(τ)) dτ = 0 for every "
    "t > T. That function of t is analytic, so every moment of g(e) on [0, T] vanishes, "
    "which forces g(e) ≡ 0 and e(0) = 0. So for α0 < 1 the tracking error cannot converge "
    "in finite time, let alone in a fixed time (Shen & Lam, \"Non-existence of finite-time "
    "stable equilibria in fractional-order nonlinear systems\", Automatica 50 (2014) "
    "547–551; Muñoz-Vázquez, Martínez-Fuentes and Fernández-Anaya, \"Nonexistence of "
    "Finite-Time Stable Equilibria in a Class of Nonlinear Integral Equations\", Fractal "
    "Fract. 7 (2023) 320). The paper's derivation of Eq. 55 differentiates "
    "V = ½ I^{α0} e² as if it were of integer order; its bound holds neither ρ nor α0; and "
    "its Lemma 2 (|I^α f| ≤ γ|f|) fails for any f with compact support. What can hold is "
    "fixed-time *reaching* of the surface (Eq. 62, an integer-order reaching law, under "
    "k4 > d_max) and practical, band-limited convergence of the tracking error; the "
    "integer-order reduction α0 → 1, for which Eq. 55's fixed-time sliding phase does "
    "hold, is shown beside it. The experiment below measures which of these the loop shows.")


def build(ctx) -> Section:
    """Build the "bounds" section (reduced grids and searches when ``ctx.quick``)."""
    from ...cases import Case
    from ...fixed_time import (
        FLAT_EXPONENT,
        convergence_claims,
        fixed_time_experiment,
        growth_exponent,
        observer_residual,
    )
    from ...gains import designed_controllers
    from ...optimize.checks import lyapunov_check, worst_case_search
    from ...optimize.closed_loop import cross_check

    quick = ctx.quick
    params = ctx.params.with_payload(0.0)
    sec = Section("bounds", "Fixed-time bounds: formulas, simulation and numerical checks")
    sec.text(
        "The paper proves fixed-time convergence with three bounds: the reaching time T1 "
        "(Eq. 62), the time on the surface T (Eq. 55) and the observer's T_d (Eq. 52). Each "
        "is re-derived here from Lemma 3 (`elevator_analysis.bounds`). With ζ = 1 the "
        "reaching constant √2/(k4 − d_max) + 2^{3/4}/k3 is exactly Lemma 3 with "
        "a = 2^{5/4}k3, p = 5/4, b = √2(k4 − d_max), q = 1/2. Eq. 55 drops factors "
        "2^{(1+α)/2} ≥ 1 (and has no ρ). In the third form of Eq. 52 the paper prints L4 "
        "where the derivation gives L2.")
    bt = _bounds_table(sec, params)
    b_obs = bt["fosmc-obs"][0]
    sec.text(f"For the designed gains Eq. 55 gives {b_obs.sliding_time:.3g} s, "
             f"{b_obs.sliding_time / b_obs.sliding_time_integer:.2g}× the tight "
             f"integer-order value {b_obs.sliding_time_integer:.3g} s.")
    sec.text(THEORY)
    ctx.progress("bounds: fixed-time experiment")
    ft = fixed_time_experiment(params=params, quick=quick)
    ctx.progress("bounds: observer residual in the physical loop")
    resid = observer_residual(params)
    main = ft.ideal["fosmc-obs"]
    b0 = ft.bounds
    ts, tr = main.settling_time, main.reaching_time
    sec.figure("bounds_fixed_time", plot_convergence_times(ft),
               "Time to converge against the initial speed error on the ideal loop. Axes "
               "are log–log; the horizontal lines are the bounds for d = 0; open markers "
               "are runs that had not converged by the end of the horizon.")
    worst_ts = float(np.nanmax(ts)) if np.isfinite(ts).any() else math.nan
    worst_tr = float(np.nanmax(tr)) if np.isfinite(tr).any() else math.nan
    integer = ft.ideal.get("integer-order")
    wb = ft.within_bound()
    rows = []
    for i, e in enumerate(main.initial_errors):
        rows.append([e, ts[i], tr[i], bool(wb[i])]
                    + ([integer.settling_time[i]] if integer is not None else []))
    sec.table("bounds_fixed_time_points",
              ["e(0) [m/s]", "settling time [s]", "reaching time [s]",
               "within T1 + T (d = 0)"]
              + (["settling time, α0 = 0.999 [s]"] if integer is not None else []), rows,
              f"The ideal loop's points (h = {ft.settings['h']:g} s, band "
              f"{ft.settings['band']:g} m/s). The run lasted {ft.horizon:.3g} s: it stops "
              "once every point has settled (inside the band for good and for at least "
              f"max({ft.settings['min_dwell']:g} s, {ft.settings['dwell_fraction']:g}·t)), "
              f"and lasts at least the bound T1 + T = {ft.bound:.3g} s when one has not. "
              "An empty settling time is a point that did not settle: a violation.",
              float_format="{:.4g}")
    ge = ft.growth_exponents()
    sec.text("### Fixed-time experiment: what holds\n" + convergence_claims(ft, resid))
    sec.table("bounds_observer_residual",
              ["case", "peak |D̂ − D| [m/s²]", "RMS |D̂ − D| [m/s²]", "k4 [m/s²]",
               "peak < k4"],
              [[case, v["peak"], v["rms"], resid["k4"], v["peak"] < resid["k4"]]
               for case, v in resid["cases"].items()],
              f"The observer's residual in the physical loop (FOSMC + FASMO, designed gains, "
              f"the paper's cases, 1 ms), after the first {resid['skip']:g} s. It is the d "
              "of the reaching law ṡ = −k3|s|^{1/2}s − k4 sgn(s) + d, so k4 > d_max needs "
              "peak < k4.", float_format="{:.3g}")
    fo = ft.observer["fasmo"]
    sec.figure("bounds_observer", plot_observer_times(ft),
               "Observer settling time against the initial estimation error, with T_d.")
    sec.text(
        f"### Observer\nFASMO's settling time stays at or below "
        f"{np.nanmax(fo.settling_time):.3g} s for initial errors {fo.initial_errors[0]:g} … "
        f"{fo.initial_errors[-1]:g} m/s², and the linear observer's grows like ln d0. "
        f"T_d = {b0.observer_time:.3g} s is "
        f"{b0.observer_time / max(np.nanmax(fo.settling_time), 1e-9):.0f}× larger. "
        + _observer_constants_text(b0))
    sec.figure("bounds_physical", plot_physical_times(ft),
               "Settling time after a speed step at brake release in the physical plant.")
    phys_lines = []
    for name, cv in ft.physical.items():
        p_phys = growth_exponent(cv.initial_errors, cv.settling_time, decades=10.0)
        verdict = ("undecided (a step did not settle)" if not math.isfinite(p_phys) else
                   "levels off" if p_phys < FLAT_EXPONENT else "grows with the step")
        phys_lines.append(f"- {name}: " + ", ".join(
            f"{e:.3g} m/s → {_fmt(t)}" for e, t in zip(cv.initial_errors, cv.settling_time,
                                                      strict=True))
            + f"; the settling time {verdict}"
            + (f" (p = {p_phys:.2g} over the whole range)" if math.isfinite(p_phys) else "")
            + f"; final band {np.nanmax(cv.final_error):.2g} m/s.")
    sec.text(
        "### Physical plant\nThe physical plant is sampled at 1 ms, its torque saturates "
        "and its ropes are elastic. The bounds do not cover it (they assume none of the "
        f"three). Band used {ft.settings['physical_band']:g} m/s.\n" + "\n".join(phys_lines))

    # cross-check
    ctx.progress("bounds: CasADi cross-check")
    dur = 0.3 if quick else 2.0
    cc_rows = []
    ccs = {}
    for name in (("fosmc-obs",) if quick else ("fosmc-obs", "fosmc")):
        cc = cross_check(Case("cross-check", payload=325.0, profile="comfort", h=1e-3,
                              duration=dur, params=params), name)
        ccs[name] = cc
        for key, err in cc.errors.items():
            cc_rows.append([name, key, err["max"], err["rms"], cc.tolerance[key],
                            err["max"] <= cc.tolerance[key]])
    sec.table("bounds_cross_check",
              ["controller", "signal", "max |Δ|", "rms Δ", "tolerance", "within"], cc_rows,
              f"The CasADi symbolic closed loop (CVODES, ZOH torque, SOE fractional states) "
              f"against the numpy simulator, case 2 (325 kg, comfort), {dur:g} s. Units are "
              "m/s, m and N·m (torque as a 50 ms moving average). The tolerance is "
              "2.5·k4·h: two independently chattering sampled loops differ by up to 2·k4·h. "
              "The tests show the difference falls linearly with h.")

    # Lyapunov checks
    ctx.progress("bounds: Lyapunov multistart")
    starts = 1 if quick else 5
    c_obs = designed_controllers(params, ["fosmc-obs"])["fosmc-obs"]
    og = c_obs.observer.gains
    dd = bt["fosmc-obs"][1]
    kinds = ([("reaching", True), ("sliding-integer", True)] if quick else
             [("reaching", True), ("reaching", False), ("observer", True),
              ("observer", False), ("sliding-integer", True), ("sliding", True)])
    ly_rows, ly = [], []
    for kind, constrained in kinds:
        r = lyapunov_check(kind, c_obs.gains, og, d_max=dd["d_max"], theta_bound=dd["theta"],
                           constrained=constrained, n_starts=starts, params=params)
        ly.append(r.to_dict())
        ly_rows.append([kind, "imposed" if constrained else "whole box", r.worst,
                        r.worst_exact, r.holds, r.premise_name,
                        r.premise_value, r.premise_bound, r.premise_holds,
                        r.point["premise_holds_exact"], f"{r.n_solved}/{r.n_starts}"])
    sec.table("bounds_lyapunov",
              ["inequality", "premise", "max margin (smoothed)", "max margin (exact)",
               "holds (exact)", "premise", "value at worst", "bound", "premise holds",
               "premise holds (exact)", "IPOPT success"], ly_rows,
              "The maximum of V̇ + aV^p + bV^q (+ cV − ξ) over a box of states, references, "
              "parameters and disturbances, by IPOPT from seeded starting points, on the "
              "symbolic FOSMC + FASMO loop with no saturation. A value ≤ 0 means the "
              "inequality held everywhere searched. 'Smoothed' uses tanh(·/1e-4) for sgn; "
              "'exact' re-evaluates the worst point with ε → 0.", float_format="{:.3g}")
    sec.text(_lyapunov_text(ly))

    # worst case
    ctx.progress("bounds: worst-case search")
    wc = worst_case_search(n_samples=2 if quick else 10, refine_rounds=0 if quick else 1,
                           duration=1.0 if quick else 9.0, params=params)
    wc_rows = [[n, r.nominal_rmse, r.rmse, r.parameters["payload"],
                r.parameters["rope_axial_stiffness_factor"], r.parameters["sheave_inertia_factor"],
                r.parameters["friction_factor"], r.n_evaluations] for n, r in wc.items()]
    sec.table("bounds_worst_case",
              ["controller", "nominal RMSE [m/s]", "worst RMSE [m/s]", "payload [kg]",
               "EA factor", "J factor", "friction factor", "runs"], wc_rows,
              "Largest rim-speed RMSE over the uncertainty box (payload 0 … rated, EA ±30 %, "
              "J ±20 %, H and T_c ±50 %), fast profile. Seeded Latin-hypercube samples and "
              "one coordinate refinement, each evaluated in one batch of the numpy "
              "simulator. The gains stay those designed on the nominal elevator.")
    metrics = {
        "reaching_time_bound": bt["fosmc-obs"][0].reaching_time,
        "sliding_time_bound": bt["fosmc-obs"][0].sliding_time,
        "observer_time_bound": bt["fosmc-obs"][0].observer_time,
        "d_max": bt["fosmc-obs"][1]["d_max"],
        "ideal_bound_d0": b0.total_time,
        "ideal_max_reaching_time": worst_tr,
        "ideal_max_settling_time": worst_ts,
        "ideal_horizon": ft.horizon,
        "ideal_all_within_bound": bool(wb.all()),
        "settling_growth_exponent": ge["fosmc-obs"]["settling"],
        "reaching_growth_exponent": ge["fosmc-obs"]["reaching"],
        "integer_order_settling_growth_exponent": (
            ge["integer-order"]["settling"] if "integer-order" in ge else None),
        "reaching_time_bound_d0": b0.reaching_time,
        "observer_residual_peak": resid["peak"],
        "observer_residual_premise_holds": resid["premise_holds"],
        "observer_max_settling_time": float(np.nanmax(fo.settling_time)),
        "cross_check_passed": all(c.passed for c in ccs.values()),
        "lyapunov": ly,
        "worst_case": {n: r.to_dict() for n, r in wc.items()},
    }
    sec.metrics = metrics
    sec.settings = dict(ft.settings, lyapunov_starts=starts, quick=quick)
    ctx.cache["bounds"] = {"fixed_time": ft, "metrics": metrics, "residual": resid}
    return sec


def _observer_constants_text(b) -> str:
    """What L1..L3 of Eq. 43 and Θ̃ say about T_d, computed from the gains of ``b``."""
    g, L = b.gains, b.observer_constants
    raw = {"L1": (2.0 ** ((g["observer_phi2"] + 1) / 2) * g["observer_beta2"],
                  "2^{(ϕ2+1)/2}·β2"),
           "L2": (2.0 ** ((g["observer_varphi2"] + 1) / 2) * g["observer_gamma2"],
                  "2^{(φ2+1)/2}·γ2"),
           "L3": (2.0 * g["observer_alpha2"], "2·α2")}
    parts = [f"{k} = min{{{expr} = {v:.3g}, 1}} = {L[k]:.3g}" for k, (v, expr) in raw.items()]
    capped = [k for k, (v, _) in raw.items() if v >= 1.0]
    text = "The observer constants: " + "; ".join(parts) + ". "
    if len(capped) == 3:
        text += ("All three saturate at 1, so T_d depends only on the exponents ϕ2, φ2 and "
                 "the splitting constant ρ, not on the gains: larger gains cannot shrink it. ")
    elif capped:
        text += (f"{', '.join(capped)} saturate at 1: those gains no longer enter T_d. ")
    else:
        text += "None saturates: T_d shrinks with larger gains. "
    text += ("The adaptive gain's error Θ̃ = Θ − Θ̂ enters Eq. 44 as the residual ξ, so "
             "Lemma 3 only brings V to a residual set (ζ < 1): the observer's convergence "
             "is practical, not exact.")
    return text


def _lyapunov_text(checks: list[dict]) -> str:
    """One computed sentence per Lyapunov check that ran."""
    names = {"reaching": "the reaching inequality (Eq. 61)",
             "observer": "the observer inequality (Eq. 44)",
             "sliding-integer": "the sliding inequality, integer-order reduction",
             "sliding": "the sliding inequality on the fractional surface (Eq. 54)"}
    lines = []
    for r in checks:
        where = "with the premise imposed" if r["premise_constrained"] else "over the whole box"
        verdict = {True: "holds", False: "fails", None: "is undecided"}[r["holds"]]
        label = names.get(r["kind"], r["kind"])
        text = (f"- {label[0].upper() + label[1:]}, {where}: worst margin "
                f"{r['worst_exact']:.3g} (exact), so it {verdict} where searched")
        exact_premise = r.get("point", {}).get("premise_holds_exact", r["premise_holds"])
        if r["holds"] is False and not exact_premise:
            text += "; the premise fails at that worst point too"
        if r["kind"] == "sliding" and r["holds"] is False:
            text += (" — the paper's sliding inequality fails on the fractional surface, "
                     "as the argument above predicts")
        if r["n_solved"] < r["n_starts"]:
            text += (f"; IPOPT converged from {r['n_solved']}/{r['n_starts']} starts, so this "
                     "is the best point found, not a proven maximum")
        lines.append(text + ".")
    return "\n".join(lines)
