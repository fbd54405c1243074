"""Identification of a hidden elevator from its own ride log (thin wrapper of
:func:`elevator_analysis.identification.study.identification_study`).

Usage::

    python studies/identification.py [--seed 2025] [--out reports/identification.json]

An elevator whose inertia, frictions and rope differ from the nominal by up to ±30 % is
logged on one comfort trip with the realistic drive (2^20-count encoder, 1 ms current loop,
one sample of delay, 1 mm/s noise), identified from the nominal elevator, and the
identified model's modes and the paper's comparison are set beside the true ones. Prints
the tables and the sentences generated from them; writes them as JSON.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from elevator_analysis.identification.study import identification_study
from elevator_analysis.io import atomic_write_text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=2025, help="seed of the hidden elevator")
    ap.add_argument("--out", default="reports/identification.json")
    args = ap.parse_args(argv)
    out = identification_study(args.seed)
    print(f"{'quantity':<28}{'true':>14}{'identified':>14}{'95 % interval':>30}  inside")
    for f in out["fields"]:
        ci = f"[{f['low']:.5g}, {f['high']:.5g}]"
        print(f"{f['field']:<28}{f['true']:>14.6g}{f['estimate']:>14.6g}{ci:>30}  "
              f"{'yes' if f['inside'] else 'NO'}")
    print(f"\n{'mode':<28}{'true [Hz]':>12}{'identified [Hz]':>18}")
    for m in out["modes"]:
        print(f"{m['mode']:<28}{m['true_hz']:>12.4f}{m['identified_hz']:>18.4f}")
    print(f"\n{'case':<10}{'controller':<12}{'RMSE true [m/s]':>18}{'identified':>14}")
    for r in out["comparison"]:
        print(f"{r['case']!s:<10}{r['controller']:<12}{r['true_rmse']:>18.4g}"
              f"{r['identified_rmse']:>14.4g}")
    print()
    for s in out["sentences"]:
        print(f"- {s}")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    data = {k: v for k, v in out.items() if k not in ("identification", "truth")}
    data["truth"] = out["truth"].to_dict()
    data["identified"] = out["identification"].params.to_dict()
    atomic_write_text(args.out, json.dumps(data, indent=1, default=float) + "\n")
    print(f"\nwritten to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
