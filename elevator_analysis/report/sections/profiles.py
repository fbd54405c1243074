"""Report section "profiles": the paper's reference profiles and their optimisation.

Contents: the paper's Fig. 2 (both literal profiles, velocity and acceleration) and the
velocity jumps their rounded constants leave; the minimum-time profiles for the same travel
(IPOPT, checked against the closed form) with the trip time saved, with the paper's limits
and under the 1.5 m/s² comfort limit; a ride-quality table; the rope-flexible optimum
against the rigid one on the elastic car; and the trip-time / comfort Pareto front.

Key numbers go to ``section.metrics`` and ``ctx.cache["profiles"]``.

Examples
--------
>>> from elevator_analysis.report import ReportContext
>>> sec = build(ReportContext(quick=True))                       # doctest: +SKIP
>>> sec.metrics["max_velocity_jump"] < 1e-3                       # doctest: +SKIP
True
"""

from __future__ import annotations

import time

import numpy as np

from elevator_analysis.plots.profiles import plot_flexible_comparison, plot_pareto, plot_profiles
from elevator_analysis.profiles.flexible import car_response, optimal_flexible_profile
from elevator_analysis.profiles.optimal import min_jerk_profile, optimal_profile, pareto_front
from elevator_analysis.profiles.reference import min_time, paper_profile, ride_quality
from elevator_analysis.report.document import Section
from elevator_analysis.report.findings import profile_finding

__all__ = ["build"]

COMFORT_LIMIT = 1.5
"""Passenger comfort limit on |a| [m/s²] (docs: theory/profiles, the comfort limit)."""

PAPER_LIMITS = {"comfort": (2.5, 1.2, 1.0), "fast": (4.0, 1.5, 1.3)}
"""(v_max [m/s], a_max [m/s²], jerk [m/s³]) of the paper's profiles (docs: theory/profiles)."""


def _jerk_energy(prof) -> float:
    """∫ j² dt [m²/s⁵] of a piecewise-polynomial profile (exact for quadratic segments)."""
    w = np.diff(prof.breakpoints)
    j = 2.0 * prof.coefficients[:, 2] if prof.coefficients.shape[1] > 2 else 0.0 * w
    return float(np.sum(j**2 * w))


def _rq_row(label: str, t, a, v, arrival: float) -> list:
    rq = ride_quality(t, a, v, arrival_time=arrival)
    return [label, rq.max_acceleration, rq.max_jerk, rq.a95, rq.vibration_pp,
            rq.residual_vibration_pp, rq.max_velocity, rq.flight_time]


def _configured_trips(sec: Section, trip, metrics: dict) -> None:
    """The configuration's trips (docs: theory/profiles, Your elevator's trip): a table of
    their limits and arrival times, and the run duration the cases use."""
    rows = []
    for name in ("comfort", "fast"):
        lim, prof = trip.limits(name), trip.profile(name)
        rows.append([name, lim["distance"], lim["v_max"], lim["a_max"], lim["j_max"],
                     prof.duration])
        metrics[f"trip_arrival_{name}"] = prof.duration
    metrics["trip_run_duration"] = trip.run_duration
    sec.text(
        "**The configured trips.** This report's cases, comparison and Monte Carlo runs "
        "follow the configuration's trips, the minimum-time S-curves of their limits, in "
        f"runs of {trip.run_duration:g} s; the paper's profiles above and the optimised "
        "trips below are the paper's, for reference.")
    sec.table("profiles_configured_trips",
              ["trip", "travel [m]", "v_max [m/s]", "a_max [m/s²]", "jerk [m/s³]",
               "arrival [s]"], rows,
              caption="The configured trips ([trip] table) and their arrival times",
              float_format="{:.4g}")


def build(ctx) -> Section:
    """Build the "profiles" section (``ctx.quick``: 5 Pareto points, coarse flexible problem).

    Parameters
    ----------
    ctx : ReportContext
        Uses ``params`` (car mass, ropes; the flexible problem), ``trip`` (a table of the
        configured trips when they are not the paper's), ``quick`` and ``cache``.

    Returns
    -------
    Section
    """
    quick = bool(ctx.quick)
    params = ctx.params
    n_flex, passes = (80, 1) if quick else (150, 2)
    a_limits = np.linspace(0.6, 2.0, 5 if quick else 15)
    sec = Section("profiles", "Reference profiles: the paper's, optimised, and rope-aware")
    sec.settings = {"comfort_limit_m_s2": COMFORT_LIMIT, "flexible_intervals": n_flex,
                    "flexible_passes": passes,
                    "pareto_a_limits": [round(a, 4) for a in a_limits.tolist()],
                    "residual_tol_m_s2": 0.01}
    metrics: dict = {}

    # ---------------------------------------------------------------- paper profiles
    paper = {name: paper_profile(name) for name in ("comfort", "fast")}
    sec.text(
        "The paper drives its four cases with two speed profiles, Eq. (68) (*comfort*, "
        "p = 0.5) and Eq. (69) (*fast*, q = 0.65), both arriving at 8.566 s and simulated for "
        "10 s. They are reproduced literally, piece by piece, rounded constants included "
        "(the paper's extracted text garbles some of them; the documentation's theory notes "
        "give the tables).")
    fig = plot_profiles(list(paper.values()), title="Paper profiles (Fig. 2)")
    sec.figure("profiles_paper", fig, "The paper's reference profiles, Eq. (68) and (69): "
               "velocity and acceleration (the equivalent of its Fig. 2).", fold=True)
    jump_rows = []
    for name, prof in paper.items():
        for t_b, jump in prof.velocity_jumps():
            jump_rows.append([name, float(t_b), float(jump)])
    max_jump = max(abs(r[2]) for r in jump_rows)
    worst = max(jump_rows, key=lambda r: abs(r[2]))
    metrics["max_velocity_jump"] = max_jump
    metrics["paper_distance_comfort"] = paper["comfort"].distance
    metrics["paper_distance_fast"] = paper["fast"].distance
    sec.text(
        "**Rounding jumps.** Because the paper's constants are rounded (e.g. 0.72 + 1.2·0.883 "
        "= 1.7796 against 2.5 − 0.5·1.2² = 1.78), the literal velocity jumps at some "
        f"breakpoints; the largest jump is {worst[2]:+.3g} m/s at {worst[1]:g} s ({worst[0]}), "
        "where the fast profile's deceleration parabola spans 1.153 s instead of 1.154 s. "
        "The position (the exact integral) stays continuous; the acceleration has "
        "correspondingly small steps. The travel is "
        f"{paper['comfort'].distance:.4f} m (comfort) and {paper['fast'].distance:.4f} m "
        "(fast).")
    sec.table("profiles_jumps", ["profile", "breakpoint [s]", "velocity jump [m/s]"],
              [r for r in jump_rows if abs(r[2]) > 1e-12] or jump_rows,
              caption="Velocity jumps v(t⁺) − v(t⁻) of the literal profiles (nonzero ones)",
              float_format="{:.4g}", fold=True)

    if not ctx.trip.is_paper:
        _configured_trips(sec, ctx.trip, metrics)

    # ------------------------------------------------------------ optimised profiles
    trip_rows, optimised = [], {}
    t0 = time.perf_counter()
    solve_times = []
    for name, prof in paper.items():
        V, A, J = PAPER_LIMITS[name]
        D = prof.distance
        same = optimal_profile(D, V, A, J, t_end=10.0)
        comfort = optimal_profile(D, V, COMFORT_LIMIT, J, t_end=10.0)
        solve_times += [same.info["solve_time"], comfort.info["solve_time"]]
        same_cf = min_time(D, V, A, J)
        trip_rows.append([name, D, V, A, J, prof.duration, same.duration, same_cf,
                          prof.duration - same.duration, comfort.duration,
                          prof.duration - comfort.duration])
        optimised[name] = (same, comfort)
        metrics[f"min_time_{name}_paper_limits"] = same.duration
        metrics[f"min_time_{name}_comfort_limit"] = comfort.duration
        metrics[f"time_saved_{name}_comfort_limit"] = prof.duration - comfort.duration
        metrics[f"relative_error_{name}"] = abs(same.duration / same_cf - 1)
    metrics["rigid_solve_time_max"] = max(solve_times)
    same_c, comfort_c = optimised["comfort"]
    same_c = same_c.renamed("minimum time, paper limits")
    comfort_c = comfort_c.renamed(f"minimum time, a ≤ {COMFORT_LIMIT}")
    mj = min_jerk_profile(paper["comfort"].distance, paper["comfort"].duration, 2.5,
                          COMFORT_LIMIT, 1.0, t_end=10.0).renamed("minimum jerk energy in 8.566 s")
    metrics["jerk_energy_paper_comfort"] = _jerk_energy(paper["comfort"])
    metrics["jerk_energy_min_jerk"] = mj.info["jerk_energy"]
    sec.text(
        "**Minimum-time profiles.** For the same travel, IPOPT solves the minimum-time "
        "rest-to-rest problem (an NLP over the seven phase durations of a jerk-limited move, "
        "integrated exactly; see `elevator_analysis.profiles.optimal`); the closed form "
        "of `profiles.min_time` agrees to "
        f"{max(metrics['relative_error_comfort'], metrics['relative_error_fast']):.1e} "
        f"(relative), each solve taking at most {metrics['rigid_solve_time_max'] * 1e3:.0f} "
        "ms. With the paper's own limits there is nothing to gain: the comfort profile is "
        f"even {abs(trip_rows[0][8]) * 1e3:.2f} ms *shorter* than the minimum time "
        f"{trip_rows[0][6]:.5f} s, which its +4e-4 m/s rounding jump makes possible. Raising "
        f"the comfort profile's acceleration to the {COMFORT_LIMIT} m/s² comfort limit saves "
        f"{trip_rows[0][10]:.3f} s; the fast profile already uses 1.5 m/s² and its limits are "
        f"met to within {abs(trip_rows[1][8]) * 1e3:.2f} ms.")
    sec.table("profiles_trip_times",
              ["profile", "travel [m]", "v_max [m/s]", "a_max [m/s²]", "jerk [m/s³]",
               "paper T [s]", "min T, paper limits [s]", "closed form [s]",
               "saved [s]", f"min T, a ≤ {COMFORT_LIMIT} [s]", "saved [s] "],
              trip_rows, caption="Trip times of the paper's profiles and the optimum for "
                                 "the same travel", float_format="{:.5g}")
    fig = plot_profiles([paper["comfort"], same_c, comfort_c, mj],
                        styles=[{"color": "k", "lw": 2.0, "alpha": 0.5},
                                {"color": "tab:blue", "ls": "--"}, {"color": "tab:red"},
                                {"color": "tab:green", "ls": "-."}],
                        title="Comfort travel (13.2075 m): paper against optimised")
    sec.figure("profiles_optimised", fig,
               "The paper's comfort profile against the minimum-time profiles for the same "
               "travel (paper limits; 1.5 m/s² comfort limit) and the minimum-jerk-energy "
               f"profile in the paper's 8.566 s under a ≤ {COMFORT_LIMIT} m/s² "
               f"(∫j²dt = {mj.info['jerk_energy']:.3g} against "
               f"{metrics['jerk_energy_paper_comfort']:.3g} m²/s⁵ for the paper's).")

    # ---------------------------------------------------------- flexible vs rigid
    D = paper["comfort"].distance
    rigid = comfort_c
    tf = time.perf_counter()
    flex = optimal_flexible_profile(D, 2.5, COMFORT_LIMIT, 1.0, residual_tol=0.01,
                                    params=params, n=n_flex, passes=passes, t_end=10.0)
    flex_time = time.perf_counter() - tf
    r_rigid = car_response(rigid, params, dwell=2.0)
    r_flex = car_response(flex.profile, params, dwell=2.0)
    r_paper = car_response(paper["comfort"], params, dwell=10.0 - paper["comfort"].duration)
    metrics.update(
        flexible_duration=flex.duration, rigid_duration=rigid.duration,
        flexible_time_cost=flex.duration - rigid.duration,
        flexible_solve_time=flex.stats["solve_time"], flexible_wall_time=flex_time,
        rigid_max_car_acceleration=r_rigid["max_car_acceleration"],
        rigid_residual_vibration=r_rigid["residual_vibration"],
        flexible_max_car_acceleration=r_flex["max_car_acceleration"],
        flexible_residual_vibration=r_flex["residual_vibration"],
        paper_comfort_residual_vibration=r_paper["residual_vibration"],
        # how closely the NLP's transcription (piecewise-constant rope stiffness, RK4
        # substeps) reproduces the simulated car: max |ẍ2| difference at the substeps
        # [m/s²]; the car-acceleration limit the solver met holds in the simulation only to
        # this accuracy
        flexible_model_accuracy=float(np.max(np.abs(
            np.interp(flex.t, r_flex["t"], r_flex["car_acceleration"])
            - flex.car_acceleration))))
    sec.text(
        "**The car on its elastic rope.** The rigid optimum's jerk steps excite the car-side "
        "rope mode. Driven by the rigid optimum (sheave kinematically on the profile, car "
        "through the rope: `optimize.flexible.car_response`), the car feels up to "
        f"{r_rigid['max_car_acceleration']:.4f} m/s², above the {COMFORT_LIMIT} m/s² limit, "
        f"and keeps vibrating at ±{r_rigid['residual_vibration']:.3f} m/s² after arrival. "
        "The rope-flexible optimum (direct multiple shooting, "
        f"{n_flex} intervals, car acceleration ≤ {COMFORT_LIMIT} m/s², residual vibration "
        "≤ 0.01 m/s², and a small penalty on the rope oscillation during the trip) gives "
        f"{r_flex['max_car_acceleration']:.4f} m/s² and "
        f"±{r_flex['residual_vibration']:.4f} m/s² in the same simulation, at a cost of "
        f"{(flex.duration - rigid.duration) * 1e3:.1f} ms of trip time "
        f"(solved in {flex.stats['solve_time']:.2f} s).")
    sec.table("profiles_flexible",
              ["drive profile", "trip time [s]", "max car acceleration [m/s²]",
               "residual vibration [m/s²]"],
              [["paper comfort", paper["comfort"].duration, r_paper["max_car_acceleration"],
                r_paper["residual_vibration"]],
               ["rigid optimum (a ≤ 1.5)", rigid.duration, r_rigid["max_car_acceleration"],
                r_rigid["residual_vibration"]],
               ["flexible optimum", flex.duration, r_flex["max_car_acceleration"],
                r_flex["residual_vibration"]]],
              caption="Acceleration felt in the car (simulated, elastic rope) and its "
                      "residual vibration (max |ẍ2| after arrival)", float_format="{:.5g}")
    fig = plot_flexible_comparison(r_rigid, r_flex, a_limit=COMFORT_LIMIT,
                                   rigid_duration=rigid.duration,
                                   flexible_duration=flex.duration, residual_tol=0.01)
    sec.figure("profiles_flexible", fig, "Car acceleration on the elastic rope when the rigid "
               "and the rope-flexible minimum-time profiles drive the sheave.")

    # --------------------------------------------------------------- ride quality
    rq_rows = []
    for name, prof in paper.items():
        s = prof.sample(1e-3)
        rq_rows.append(_rq_row(f"paper {name} (profile)", s["t"], s["acceleration"],
                               s["velocity"], prof.duration))
    rq_rows.append(_rq_row("paper comfort (car)", r_paper["t"], r_paper["car_acceleration"],
                           r_paper["car_velocity"], paper["comfort"].duration))
    rq_rows.append(_rq_row("rigid optimum (car)", r_rigid["t"], r_rigid["car_acceleration"],
                           r_rigid["car_velocity"], rigid.duration))
    rq_rows.append(_rq_row("flexible optimum (car)", r_flex["t"], r_flex["car_acceleration"],
                           r_flex["car_velocity"], flex.duration))
    sec.text(
        "**Ride quality** in the manner of ISO 18738-1 (`profiles.ride_quality`): max |a| "
        "and A95 after a 10 Hz low-pass, max jerk after a 5 Hz low-pass, A95 over the "
        "constant-acceleration regions (|a| ≥ 90 % of max), peak-to-peak vibration over the "
        "constant-speed region (linear trend removed), the residual peak-to-peak after "
        "arrival, and the flight time between the instants the speed passes 0.01 m/s.")
    sec.table("profiles_ride_quality",
              ["signal", "max |a| [m/s²]", "max |jerk| [m/s³]", "A95 [m/s²]",
               "vibration p-p [m/s²]", "residual p-p [m/s²]", "V_max [m/s]",
               "flight time [s]"], rq_rows, caption="Ride-quality measures",
              float_format="{:.4g}")

    # ------------------------------------------------------------------- Pareto
    front = pareto_front(D, a_limits, v_max=2.5, j_max=1.0)
    metrics["pareto"] = front[:, :2].tolist()
    fig = plot_pareto(front, paper_points=[(1.2, paper["comfort"].duration,
                                            "paper comfort (a = 1.2)")],
                      title=f"Trip time against the comfort limit ({D:g} m, v ≤ 2.5 m/s, "
                            "j ≤ 1 m/s³)")
    a_reach = float(np.sqrt(2.5 * 1.0))
    metrics["pareto_a_saturation"] = a_reach
    sec.figure("profiles_pareto", fig, "Minimum trip time for the comfort travel as the "
               "acceleration limit varies (IPOPT, with the closed form dotted). Beyond "
               f"√(v_max j_max) = {a_reach:.3f} m/s² the acceleration limit is never reached "
               "(the jerk limit sets the time), so the curve is flat.", fold=True)
    metrics["section_seconds_optimisation"] = time.perf_counter() - t0
    sec.metrics = metrics
    # the same three drives, trip times and car accelerations as the table above
    sec.finding(profile_finding(paper["comfort"].duration, [
        ("paper's comfort profile", paper["comfort"].duration,
         r_paper["max_car_acceleration"]),
        (f"rigid minimum-time profile at a ≤ {COMFORT_LIMIT:g} m/s²", rigid.duration,
         r_rigid["max_car_acceleration"]),
        ("rope-aware minimum-time profile", flex.duration, r_flex["max_car_acceleration"],
         metrics["flexible_model_accuracy"])], COMFORT_LIMIT))
    ctx.cache["profiles"] = {"paper": paper, "optimal_comfort": comfort_c,
                             "flexible": flex, **{k: v for k, v in metrics.items()
                                                  if not isinstance(v, list)}}
    return sec
