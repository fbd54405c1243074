"""Benchmark: the full ``tune --pareto`` and the time the fair comparison adds to the report.

Targets (issue 12): the default ``tune --pareto`` for all five controllers in ≤ 10 min on
the 2-core machine; the shipped fronts add ≤ 10 s to the default report.

Measured in one run:

- ``tune_pareto`` with the default settings (1000 evaluations per controller, population 50,
  10 s cases at h = 1 ms) for every controller the running code has, per controller and in
  total. The controllers the code does not have yet are listed, and the total for five is
  **extrapolated** from the mean per controller (it says so in the output).
- Baseline, in the same run: one bare ``simulate_batch`` of one generation (population ×
  training cases) per controller; ``overhead`` is the tuning time over (generations + 1) ×
  that batch (the + 1 stands for the held-out evaluation), i.e. what NSGA-II, the archive
  and the held-out runs cost beyond the generation batches themselves.
- The report: :func:`elevator_analysis.report.sections.fair.add_fair_comparison` (reading
  the shipped fronts, the tables, the figure and its rendering to PNG), against the whole
  default "comparison" section measured in the same run.

Usage::

    python benchmarks/bench_tune.py [--budget 1000] [--controllers fosmc pismc] [--json]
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
    train = pareto.training_cases(h, duration)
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
    ap.add_argument("--h", type=float, default=1e-3)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--skip-report", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    names = args.controllers or list(pareto.SEARCH_SPACE)
    _bare_generation(names[0], 2, args.h, min(args.duration, 0.5))   # warm up (numba)
    bare = {n: _bare_generation(n, args.population, args.h, args.duration) for n in names}
    t0 = time.perf_counter()
    fronts = pareto.tune_pareto(names, budget=args.budget, population=args.population,
                                h=args.h, duration=args.duration)
    total = time.perf_counter() - t0
    per = fronts["settings"]["seconds"]
    n_gen = args.budget // args.population
    out = {
        "budget": args.budget, "population": args.population, "h": args.h,
        "duration": args.duration, "controllers": names,
        "tune_seconds": round(total, 2), "per_controller_seconds": per,
        "bare_generation_seconds": {n: round(v, 3) for n, v in bare.items()},
        "overhead_vs_bare_batches": {n: round(per[n] / ((n_gen + 1) * bare[n]), 3)
                                     for n in names},
        "front_points": {n: len(e["front"]) for n, e in fronts["controllers"].items()},
        "five_controllers_seconds_extrapolated": round(5 * total / len(names), 1),
        "target_seconds": 600,
    }
    if not args.skip_report:
        out.update(_report_times())
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"tune --pareto, {args.budget} evaluations each: "
          f"{total:.1f} s for {len(names)} controllers ({', '.join(names)})")
    for n in names:
        print(f"  {n:<10} {per[n]:7.1f} s, {out['front_points'][n]} front points; bare "
              f"generation {bare[n]:.3f} s, overhead ×{out['overhead_vs_bare_batches'][n]}")
    print(f"five controllers, EXTRAPOLATED from the mean of these {len(names)}: "
          f"{out['five_controllers_seconds_extrapolated']} s (target <= 600 s)")
    if not args.skip_report:
        print(f"report: fair comparison {out['fair_comparison_seconds']} s of the comparison "
              f"section's {out['comparison_section_seconds']} s (target <= 10 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
