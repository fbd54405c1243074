"""Benchmark: the full ``tune --pareto --information all`` and the time the fair comparison
adds to the report.

Targets: ``tune --pareto --information all`` (three levels, five controllers, 1000
evaluations each) in ≤ 20 min on a quiet 2-core machine; the default report ≤ 90 s.

Measured in one run:

- ``tune_pareto`` with the default settings (1000 evaluations per controller, population 50,
  eight 10 s training runs on the realistic drive at h = 1 ms, the robustness runs of the
  candidates clean in training, the held-out runs on both drives and the Monte Carlo of the
  chosen points) for every controller and every level asked, per controller and in total.
- Baseline, in the same run: one bare ``simulate_batch`` of one generation's training runs
  (population × training draws) per controller; ``overhead`` is the tuning time over
  generations × that batch, i.e. what the robustness runs, NSGA-II, the archive and the
  held-out and Monte Carlo runs cost beyond the training batches themselves.
- The report: :func:`elevator_analysis.report.sections.fair.add_fair_comparison` (reading
  the shipped fronts, the tables, the figure and its rendering to PNG), against the whole
  default "comparison" section measured in the same run.

Usage::

    python benchmarks/bench_tune.py [--budget 1000] [--controllers fosmc pismc]
        [--information paper nominal weighing] [--json]
"""

from __future__ import annotations

import argparse
import io
import json
import time


def _bare_generation(name: str, population: int, h: float, duration: float) -> float:
    import elevator_analysis.robustness.pareto as pareto
    import elevator_analysis.robustness.pareto_tuner as tuner

    sp = pareto.search_space(name)
    train = pareto.training_cases(h, duration)          # the eight drawn elevators
    x = sp.designed_x()[None, :].repeat(population, axis=0)
    sets = sp.gains(x)
    t0 = time.perf_counter()
    tuner._evaluate(name, sets, train)
    return time.perf_counter() - t0


def _report_times() -> dict:
    import elevator_analysis.report.sections.comparison as comparison
    from elevator_analysis.report import ReportContext
    from elevator_analysis.report.document import Section
    from elevator_analysis.report.sections.fair import add_fair_comparison

    ctx = ReportContext()
    t0 = time.perf_counter()
    sec = Section("fair", "fair")
    add_fair_comparison(ctx, sec)
    for block in sec.blocks:                 # render the figure as the report does
        fig = getattr(block, "figure", None)
        if fig is not None:
            fig.savefig(io.BytesIO(), format="png", dpi=110)
    t_fair = time.perf_counter() - t0
    t0 = time.perf_counter()
    comparison.build(ReportContext())
    t_section = time.perf_counter() - t0
    return {"fair_comparison_seconds": round(t_fair, 3),
            "comparison_section_seconds": round(t_section, 3),
            "fair_share_of_section": round(t_fair / t_section, 4)}


def main(argv: list[str] | None = None) -> int:
    import elevator_analysis.robustness.pareto as pareto

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=pareto.DEFAULT_BUDGET)
    ap.add_argument("--population", type=int, default=pareto.POPULATION)
    ap.add_argument("--controllers", nargs="*", default=None)
    ap.add_argument("--information", nargs="*", default=["paper", "nominal", "weighing"])
    ap.add_argument("--h", type=float, default=1e-3)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--skip-report", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    names = args.controllers or list(pareto.SEARCH_SPACE)
    _bare_generation(names[0], 2, args.h, min(args.duration, 0.5))   # warm up (numba)
    bare = {n: _bare_generation(n, args.population, args.h, args.duration) for n in names}
    t0 = time.perf_counter()
    per: dict[str, dict] = {}
    points: dict[str, dict] = {}
    for level in args.information:
        fronts = pareto.tune_pareto(names, budget=args.budget, population=args.population,
                                    h=args.h, duration=args.duration, information=level)
        per[level] = fronts["settings"]["seconds"]
        points[level] = {n: len(e["front"]) for n, e in fronts["controllers"].items()}
    total = time.perf_counter() - t0
    n_gen = args.budget // args.population
    out = {
        "budget": args.budget, "population": args.population, "h": args.h,
        "duration": args.duration, "controllers": names, "information": args.information,
        "tune_seconds": round(total, 2), "per_controller_seconds": per,
        "bare_generation_seconds": {n: round(v, 3) for n, v in bare.items()},
        "overhead_vs_bare_batches": {lv: {n: round(per[lv][n] / (n_gen * bare[n]), 3)
                                          for n in names} for lv in per},
        "front_points": points,
        "target_seconds": 1200,
    }
    if not args.skip_report:
        out.update(_report_times())
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"tune --pareto, {args.budget} evaluations each: {total:.1f} s for "
          f"{len(names)} controllers at {len(per)} level(s) (target <= 1200 s for five at "
          "three)")
    for lv in per:
        for n in names:
            print(f"  {lv:<9} {n:<10} {per[lv][n]:7.1f} s, {points[lv][n]} front points; "
                  f"bare generation {bare[n]:.3f} s, overhead "
                  f"×{out['overhead_vs_bare_batches'][lv][n]}")
    if not args.skip_report:
        print(f"report: fair comparison {out['fair_comparison_seconds']} s of the comparison "
              f"section's {out['comparison_section_seconds']} s (target <= 10 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
