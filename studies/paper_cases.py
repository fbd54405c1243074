"""The paper's comparison (§5.2): 4 cases × 3 controllers, CSVs, figures, JSON (thin caller).

Runs :func:`elevator_analysis.simulation.simulator.compare` on
:func:`elevator_analysis.simulation.cases.paper_cases`
(one batched time loop) and writes, into a directory:

* ``case{N}_{controller}.csv``: the signals of every run (``t, v_ref, v_sheave, v_car, a_car,
  torque, d_hat, d_true, s, ...``);
* ``case{N}.png`` (Figs. 3/5/7/9), ``error_bars.png`` (Figs. 4/6/8/10), ``reductions.png``,
  ``disturbance.png``, ``car_vs_sheave.png``;
* ``summary.json``: the metrics of every run and our reductions beside the paper's.

Usage
-----
.. code-block:: bash

    python studies/paper_cases.py                       # into reports/studies/paper_cases
    python studies/paper_cases.py /tmp/pc --h 0.002 --variant disturbed
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from elevator_analysis.cli._common import to_jsonable  # noqa: E402
from elevator_analysis.io import atomic_path, atomic_write_text  # noqa: E402
from elevator_analysis.plots.simulation import (  # noqa: E402
    plot_car_vs_sheave,
    plot_case,
    plot_disturbance_estimate,
    plot_error_bars,
    plot_reductions,
)
from elevator_analysis.simulation.cases import paper_cases  # noqa: E402
from elevator_analysis.simulation.simulator import compare, comparison_rows, reductions  # noqa: E402


def _save(fig, path: Path) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="reports/studies/paper_cases",
                    help="output directory")
    ap.add_argument("--h", type=float, default=1e-3, help="sample period [s] (default 1e-3)")
    ap.add_argument("--variant", choices=["clean", "disturbed"], default="clean",
                    help="paper cases without (default) or with external torque and noise")
    args = ap.parse_args(argv)
    out = Path(args.out)
    cases = paper_cases(h=args.h, variant=args.variant)
    results = compare(cases)
    rows = comparison_rows(results)
    red = reductions(results)
    for (case, name), r in results.items():
        r.to_csv(out / f"case{case}_{name}.csv")
    for case in cases:
        _save(plot_case(results, case), out / f"case{case}.png")
    _save(plot_error_bars(rows), out / "error_bars.png")
    _save(plot_reductions(red), out / "reductions.png")
    _save(plot_disturbance_estimate(results), out / "disturbance.png")
    _save(plot_car_vs_sheave(results, 4), out / "car_vs_sheave.png")
    summary = {"h": args.h, "variant": args.variant, "results": rows, "reductions": red}
    atomic_write_text(out / "summary.json", json.dumps(to_jsonable(summary), indent=2) + "\n")
    for r in red:
        paper = "" if r["paper"] is None else f"(paper {r['paper']:.2f} %)"
        print(f"case {r['case']} {r['metric']:>4} vs {r['versus']:<6} {r['ours']:6.2f} % {paper}")
    print(f"written to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
