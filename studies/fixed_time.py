"""Fixed-time study: convergence time against the initial error, bounds, checks (thin caller).

Runs :func:`elevator_analysis.verification.fixed_time.fixed_time_experiment`, the CasADi
cross-check and
the Lyapunov checks, and writes the figures (PNG) and a JSON summary into a directory.

Usage
-----
.. code-block:: bash

    python studies/fixed_time.py                  # into reports/studies/fixed_time
    python studies/fixed_time.py /tmp/ft --quick
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from elevator_analysis.cli._common import to_jsonable  # noqa: E402
from elevator_analysis.controllers.factory import controller  # noqa: E402
from elevator_analysis.io import atomic_path, atomic_write_text  # noqa: E402
from elevator_analysis.plots.bounds import (  # noqa: E402
    plot_convergence_times,
    plot_observer_times,
    plot_physical_times,
)
from elevator_analysis.simulation.cases import Case  # noqa: E402
from elevator_analysis.verification.checks import lyapunov_checks  # noqa: E402
from elevator_analysis.verification.closed_loop import cross_check  # noqa: E402
from elevator_analysis.verification.fixed_time import fixed_time_experiment  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="reports/studies/fixed_time")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res = fixed_time_experiment(quick=args.quick)
    for name, plot in (("fixed_time", plot_convergence_times),
                       ("observer", plot_observer_times), ("physical", plot_physical_times)):
        with atomic_path(out / f"bounds_{name}.png") as tmp:
            plot(res).savefig(tmp, dpi=120, format="png")
    c = controller("fosmc-obs")
    cc = cross_check(Case("cc", payload=325.0, h=1e-3, duration=0.5 if args.quick else 2.0))
    checks = lyapunov_checks(c.gains, c.observer.gains, d_max=res.design_bounds.d_max,
                             n_starts=2 if args.quick else 8)
    summary = {"fixed_time": res.to_dict(), "design_bounds": res.design_bounds.to_dict(),
               "cross_check": cc.to_dict(), "lyapunov": [r.to_dict() for r in checks]}
    atomic_write_text(out / "fixed_time.json", json.dumps(to_jsonable(summary), indent=2))
    print(f"bound T1 + T = {res.bound:.3g} s; longest ideal settling time "
          f"{max(p['settling_time'] for p in summary['fixed_time']['points']):.3g} s; "
          f"written to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
