"""The drive as built (docs: theory/drive): all five controllers on the paper's four cases with the
realistic drive and each of its effects alone, at default gains and at their fair-tuned
points (thin wrapper of :func:`elevator_analysis.robustness.drive_study.drive_as_built`).

Usage::

    python studies/drive_as_built.py [--h 0.001] [--out reports/drive_as_built.json]

Prints the table of how each effect moves each metric (means over the four cases; rollback
the largest) and the generated ranking sentences, and writes every run's metrics as JSON.
The same study is the report's section "The drive as built" (``elevator-analysis report
--section drive``).
"""

from __future__ import annotations

import argparse
import json

from elevator_analysis.io import atomic_write_text
from elevator_analysis.robustness.drive_study import STUDY_METRICS, drive_as_built, effect_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=1e-3, help="sample period [s]")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    ap.add_argument("--out", default="reports/drive_as_built.json")
    args = ap.parse_args(argv)
    out = drive_as_built(h=args.h, duration=args.duration)
    for gains in ("default", "tuned"):
        table = effect_table(out["rows"], gains)
        if not table:
            continue
        print(f"\n{gains} gains: {'effect':<20} {'controller':<10} "
              + " ".join(f"{m:>16}" for m in STUDY_METRICS))
        for r in table:
            print(f"{'':15}{r['effect']:<20} {r['controller']:<10} "
                  + " ".join(f"{r[m]:16.4g}" for m in STUDY_METRICS))
    if out["untuned"]:
        print("\nnot tuned: " + "; ".join(out["untuned"]))
    print()
    for s in out["sentences"]:
        print(f"- {s}")
    from pathlib import Path

    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out, json.dumps(out, indent=1, default=float) + "\n")
    print(f"\nwritten to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
