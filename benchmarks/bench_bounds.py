"""Cost of the bounds machinery: Lyapunov multistart and worst-case search.

Run ``python benchmarks/bench_bounds.py [--json]``. Timings on the shared 2-core machine are
noisy (other jobs run); each target is a *ratio* against a baseline measured in the same run:

* one IPOPT start of the reaching check, relative to one evaluation batch of the numpy
  simulator with B = 1 over the same 1 s (``ipopt_start / sim_1s``);
* the worst-case search (16 samples + 1 refinement round, three controllers), relative to
  one 9 s run of one controller (``worst_case / sim_9s``) — one batch costs about one run,
  so the target is < 10.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from elevator_analysis.controllers.factory import controller  # noqa: E402
from elevator_analysis.simulation.cases import Case  # noqa: E402
from elevator_analysis.simulation.simulator import simulate  # noqa: E402
from elevator_analysis.verification.checks import lyapunov_check, worst_case_search  # noqa: E402


def _time(fn, repeat: int = 1) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    c = controller("fosmc-obs")
    # warm-up: builds (and caches) the symbolic loop and the NLP
    lyapunov_check("reaching", c.gains, c.observer.gains, d_max=0.72, n_starts=1)
    sim_1s = _time(lambda: simulate(Case("b", h=1e-3, duration=1.0), controller("fosmc-obs"),
                                    ride=False), 3)
    sim_9s = _time(lambda: simulate(Case("b", profile="fast", h=1e-3, duration=9.0),
                                    controller("fosmc-obs"), ride=False))
    n = 10
    t_ly = _time(lambda: lyapunov_check("reaching", c.gains, c.observer.gains, d_max=0.72,
                                        n_starts=n))
    t_wc = _time(lambda: worst_case_search(n_samples=16, refine_rounds=1))
    out = {"sim_1s": sim_1s, "sim_9s": sim_9s, "lyapunov_10_starts": t_ly,
           "worst_case": t_wc, "ipopt_start / sim_1s": t_ly / n / sim_1s,
           "worst_case / sim_9s": t_wc / sim_9s}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            print(f"{k:<24} {v:10.3f}{' s' if '/' not in k else ''}")
        print("(shared 2-core machine: absolute times are noisy; compare the ratios)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
