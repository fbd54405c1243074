"""Benchmark of the profile optimisation (``elevator_analysis.optimize``).

Run ``python benchmarks/bench_profiles.py`` (a few seconds) for a table, ``--json`` for
machine-readable output. Timings on a shared 2-core machine are noisy.

What is measured
----------------
* Rigid minimum time (:func:`optimal_profile`) over a set of trips covering the four S-curve
  regimes: the cold build of the parametrised problem, then the median and worst warm solve
  (target <= 0.3 s) and the worst relative disagreement with the closed form
  :func:`min_time` (target <= 1e-4). The baseline is the closed form itself
  (:func:`scurve`, same trips, same process): the ratio says how many closed-form evaluations
  one IPOPT solve costs.
* Rope-flexible minimum time (:func:`optimal_flexible_profile`, N = 150): the first call
  (build, expand to SX and solve) and a warm call (target <= 5 s), and the independent check
  (:func:`car_response`) of the car acceleration and residual vibration, compared with the
  rigid optimum driving the same elastic car.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from elevator_analysis.profiles.flexible import (  # noqa: E402
    FlexibleProblem,
    car_response,
    optimal_flexible_profile,
)
from elevator_analysis.profiles.optimal import MinimumTimeProblem, optimal_profile  # noqa: E402
from elevator_analysis.profiles.reference import min_time, scurve  # noqa: E402

TRIPS = [
    (13.2075, 2.5, 1.2, 1.0), (18.98, 4.0, 1.5, 1.3), (13.2075, 2.5, 1.5, 1.0),
    (20.0, 1.0, 1.5, 1.0), (6.0, 4.0, 1.0, 2.0), (1.0, 2.5, 1.5, 1.0), (0.01, 2.5, 1.5, 1.0),
    (60.0, 2.5, 1.5, 1.0), (3.0, 6.0, 2.0, 5.0), (45.0, 4.0, 1.2, 0.8),
]


def bench_rigid(repeat: int = 3) -> dict:
    t0 = time.perf_counter()
    MinimumTimeProblem()            # a cold build (the cached one may exist already)
    build = time.perf_counter() - t0
    solves, errs = [], []
    for _ in range(repeat):
        for trip in TRIPS:
            t0 = time.perf_counter()
            prof = optimal_profile(*trip)
            solves.append(time.perf_counter() - t0)
            errs.append(abs(prof.duration / min_time(*trip) - 1))
    t0 = time.perf_counter()
    n_cf = 0
    while time.perf_counter() - t0 < 0.2:
        for trip in TRIPS:
            scurve(*trip)
            n_cf += 1
    closed = (time.perf_counter() - t0) / n_cf
    med = statistics.median(solves)
    return {"build_s": build, "solve_median_s": med, "solve_max_s": max(solves),
            "max_relative_error": max(errs), "closed_form_s": closed,
            "solve_over_closed_form": med / closed, "solve_over_build": med / build,
            "target_solve_s": 0.3, "target_relative_error": 1e-4,
            "pass": max(solves) <= 0.3 and max(errs) <= 1e-4}


def bench_flexible(n: int = 150) -> dict:
    key = ("flexible", n, False)
    from elevator_analysis.profiles.optimal import _CACHE

    _CACHE.pop(key, None)
    t0 = time.perf_counter()
    res = optimal_flexible_profile(13.2075, 2.5, 1.5, 1.0, n=n)
    cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    res = optimal_flexible_profile(13.2075, 2.5, 1.5, 1.0, n=n)
    warm = time.perf_counter() - t0
    assert isinstance(_CACHE[key], FlexibleProblem)
    rigid = optimal_profile(13.2075, 2.5, 1.5, 1.0)
    rf, rr = car_response(res.profile), car_response(rigid)
    return {"intervals": n, "cold_s": cold, "warm_s": warm, "ipopt_s": res.stats["solve_time"],
            "iterations": res.stats["iterations"], "duration_s": res.duration,
            "rigid_duration_s": rigid.duration,
            "flexible_max_car_acceleration": rf["max_car_acceleration"],
            "flexible_residual_vibration": rf["residual_vibration"],
            "rigid_max_car_acceleration": rr["max_car_acceleration"],
            "rigid_residual_vibration": rr["residual_vibration"],
            "warm_over_cold": warm / cold, "target_s": 5.0, "pass": warm <= 5.0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--intervals", type=int, default=150, help="flexible intervals")
    args = ap.parse_args(argv)
    out = {"rigid": bench_rigid(), "flexible": bench_flexible(args.intervals)}
    if args.json:
        json.dump(out, sys.stdout, indent=2)
        print()
        return 0
    r, f = out["rigid"], out["flexible"]
    print(f"rigid minimum time (IPOPT, 7-phase NLP), {len(TRIPS)} trips x 3")
    print(f"  cold build              {r['build_s'] * 1e3:9.2f} ms")
    print(f"  solve median / max      {r['solve_median_s'] * 1e3:9.2f} / "
          f"{r['solve_max_s'] * 1e3:.2f} ms   (target <= 300 ms)")
    print(f"  closed form (baseline)  {r['closed_form_s'] * 1e6:9.2f} us   "
          f"solve = {r['solve_over_closed_form']:.0f} x closed form")
    print(f"  max |T/T_cf - 1|        {r['max_relative_error']:9.2e}      (target <= 1e-4)")
    print(f"rope-flexible minimum time (N = {f['intervals']})")
    print(f"  first call / warm call  {f['cold_s']:9.2f} / {f['warm_s']:.2f} s "
          f"(target <= 5 s; warm = {f['warm_over_cold']:.2f} x first)")
    print(f"  trip time flex / rigid  {f['duration_s']:9.4f} / {f['rigid_duration_s']:.4f} s")
    print(f"  max car accel flex/rigid {f['flexible_max_car_acceleration']:8.4f} / "
          f"{f['rigid_max_car_acceleration']:.4f} m/s^2 (limit 1.5)")
    print(f"  residual vib. flex/rigid {f['flexible_residual_vibration']:8.4f} / "
          f"{f['rigid_residual_vibration']:.4f} m/s^2 (tolerance 0.01)")
    print("PASS" if r["pass"] and f["pass"] else "FAIL")
    return 0


if __name__ == "__main__":
    sys.exit(main())
