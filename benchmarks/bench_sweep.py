"""Benchmark: a Monte Carlo of 1000 FOSMC + observer runs (10 s, h = 1 ms).

Targets: the sweep takes <= 20 s (<= 20 ms per run) and has >= 10x the throughput of running
single simulations one after another. The baseline is measured in the same process on a
subset (``--baseline-runs``, default 20 single ``simulate`` calls on the same sampled cases)
and extrapolated linearly to the sweep's run count. Timings on a shared machine are noisy.

Usage::

    python benchmarks/bench_sweep.py [--runs 1000] [--workers N] [--chunk-size 250] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import time


def main(argv: list[str] | None = None) -> int:
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.robustness.distributions import sample_runs
    from elevator_analysis.robustness.sweep import SweepSpec, build_cases, run_sweep
    from elevator_analysis.simulation.simulator import simulate

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--baseline-runs", type=int, default=20)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--chunk-size", type=int, default=250)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    spec = SweepSpec(controllers=("fosmc-obs",), seed=1, chunk_size=args.chunk_size)
    # baseline: single runs one after another, on the first sampled cases
    cases = build_cases(spec, sample_runs(args.baseline_runs, spec.seed, spec.uncertainty))
    simulate(cases[0], controller("fosmc-obs"))   # load the compiled code outside the timing
    t0 = time.perf_counter()
    for case in cases:
        simulate(case, controller("fosmc-obs"))
    t_single = (time.perf_counter() - t0) / len(cases)

    t0 = time.perf_counter()
    res = run_sweep(args.runs, spec, workers=args.workers)
    t_sweep = time.perf_counter() - t0
    per_run = t_sweep / args.runs
    out = {
        "runs": args.runs, "workers": args.workers, "chunk_size": args.chunk_size,
        "sweep_seconds": round(t_sweep, 3), "ms_per_run": round(1e3 * per_run, 3),
        "single_ms_per_run": round(1e3 * t_single, 3),
        "single_extrapolated_seconds": round(t_single * args.runs, 2),
        "throughput_ratio": round(t_single / per_run, 2),
        "out_of_spec_rate": res.summary()["fosmc-obs"]["out_of_spec_rate"],
        "divergence_rate": res.summary()["fosmc-obs"]["divergence_rate"],
        "target_seconds": 20.0, "target_ratio": 10.0,
    }
    out["meets_time_target"] = t_sweep <= 20.0
    out["meets_ratio_target"] = out["throughput_ratio"] >= 10.0
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            print(f"{k:>30}: {v}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
