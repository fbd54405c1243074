"""Monte Carlo robustness study of the three controllers (thin wrapper over the library).

Usage::

    python studies/monte_carlo.py [--runs 300] [--seed 0] [--out reports/sweep.csv]
        [--scheduler tcp://host:8786 | --workers N] [--resume]

Writes the per-run CSV (one row per controller and run) and prints the per-controller
summary as JSON. Equivalent to ``elevator-analysis sweep``.
"""

from __future__ import annotations

import argparse

from elevator_analysis.cli._common import print_json
from elevator_analysis.robustness.sweep import SweepSpec, run_sweep


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="reports/sweep.csv")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--scheduler", default=None)
    ap.add_argument("--resume", action="store_true")
    args = ap.parse_args(argv)
    res = run_sweep(args.runs, SweepSpec(seed=args.seed), workers=args.workers,
                    scheduler=args.scheduler, out=args.out, resume=args.resume, progress=None)
    print_json(res.summary())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
