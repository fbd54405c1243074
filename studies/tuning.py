"""Fair tuning of the three controllers, before/after on held-out cases (thin wrapper).

Usage::

    python studies/tuning.py [--budget 60] [--seed 0] [--out reports/tuned_gains.json]

Every controller gets the same optimiser, objective and budget (see
:mod:`elevator_analysis.robustness.tuning`). Equivalent to ``elevator-analysis tune --controller
all``.
"""

from __future__ import annotations

import argparse

from elevator_analysis.cli._common import print_json
from elevator_analysis.robustness.tuning import save_tuned_gains, tune


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=60)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="reports/tuned_gains.json")
    args = ap.parse_args(argv)
    results = {name: tune(name, budget=args.budget, seed=args.seed, progress=True)
               for name in ("fosmc-obs", "fosmc", "pismc")}
    save_tuned_gains(args.out, results)
    print_json({name: {"heldout_before": r.heldout_before, "heldout_after": r.heldout_after,
                       "gains": r.gains} for name, r in results.items()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
