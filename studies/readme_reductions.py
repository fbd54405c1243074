"""Regenerate the README's reductions table (between its ``reductions-table`` markers).

Usage::

    python studies/readme_reductions.py            # rewrites README.md in place

The numbers are those ``tests/test_readme.py`` recomputes: our reductions of MAE and RMSE by
FOSMC + observer against FOSMC and PISMC on the paper's four cases, with the paper's sign
switching (*sgn*) and with a boundary layer φ = k4·h on every controller (*φ*).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from elevator_analysis.controllers.factory import controller  # noqa: E402
from elevator_analysis.io import atomic_write_text  # noqa: E402
from elevator_analysis.simulation.cases import PAPER_REDUCTIONS, paper_cases  # noqa: E402
from elevator_analysis.simulation.simulator import compare, reductions  # noqa: E402

NAMES = ("fosmc-obs", "fosmc", "pismc")
COLUMNS = [("mae", "fosmc"), ("mae", "pismc"), ("rmse", "fosmc"), ("rmse", "pismc")]


def table() -> str:
    cases = paper_cases()
    h = cases[1].h
    sgn = {(r["case"], r["metric"], r["versus"]): r["ours"]
           for r in reductions(compare(cases, NAMES, ride=False))}
    smooth = {n: controller(n, boundary_layer=controller(n).gains.switching_gain * h)
              for n in NAMES}
    phi = {(r["case"], r["metric"], r["versus"]): r["ours"]
           for r in reductions(compare(cases, controllers=smooth, ride=False))}
    lines = ["| case | MAE vs FOSMC: paper / sgn / φ | MAE vs PISMC: paper / sgn / φ | "
             "RMSE vs FOSMC: paper / sgn / φ | RMSE vs PISMC: paper / sgn / φ |",
             "|---|---|---|---|---|"]
    for case in sorted(PAPER_REDUCTIONS):
        cells = [f"{PAPER_REDUCTIONS[case][(m, o)]:.2f} / {sgn[(case, m, o)]:.1f} / "
                 f"{phi[(case, m, o)]:.1f}" for m, o in COLUMNS]
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> int:
    path = ROOT / "README.md"
    text = path.read_text()
    new = re.sub(r"(<!-- reductions-table:start -->\n).*?(\n<!-- reductions-table:end -->)",
                 lambda m: m.group(1) + table() + m.group(2), text, flags=re.S)
    atomic_write_text(path, new)
    print(table())
    return 0


if __name__ == "__main__":
    sys.exit(main())
