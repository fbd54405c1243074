"""Wall time of the default ``fixed-time`` run and of the default report's bounds section.

Run ``python benchmarks/bench_fixed_time.py [--json]``. The targets are absolute (each
within 60 s on this 2-core machine); because the machine is shared, each time is also
given as a ratio to a baseline measured in the same run: one 10 s FOSMC + observer run of
the physical plant at h = 1 ms (``simulate``), best of 3.

Each measurement runs in a fresh process, as a user's command does (imports, the fractional
kernels' SOE construction and numba's cache load are part of the cost).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

BASELINE = """
import time
from elevator_analysis.simulation.cases import Case
from elevator_analysis.controllers.factory import controller
from elevator_analysis.simulation.simulator import simulate
simulate(Case("b", h=1e-3, duration=1.0), controller("fosmc-obs"), ride=False)   # warm-up
best = 1e9
for _ in range(3):
    t0 = time.perf_counter()
    simulate(Case("b", h=1e-3, duration=10.0), controller("fosmc-obs"), ride=False)
    best = min(best, time.perf_counter() - t0)
print(best)
"""
SECTION = """
import time
t0 = time.perf_counter()
from elevator_analysis.report import ReportContext
from elevator_analysis.report.sections.bounds import build
build(ReportContext(quick={quick}))
print(time.perf_counter() - t0)
"""


def _py(code: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def _cli(*argv: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "elevator_analysis", *argv], env=env,
                   capture_output=True, check=True)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    base = _py(BASELINE)
    ft = _cli("fixed-time", "--json")
    ft_quick = _cli("fixed-time", "--quick", "--json")
    sec = _py(SECTION.format(quick=False))
    sec_quick = _py(SECTION.format(quick=True))
    out = {"baseline_sim_10s": base, "fixed_time_default": ft, "fixed_time_quick": ft_quick,
           "bounds_section_default": sec, "bounds_section_quick": sec_quick,
           "fixed_time_default / baseline": ft / base,
           "bounds_section_default / baseline": sec / base,
           "target_60s_fixed_time_met": ft <= 60.0, "target_60s_bounds_section_met": sec <= 60.0}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            print(f"{k:<36} {v!s:>10}" if isinstance(v, bool) else
                  f"{k:<36} {v:10.3f}{'' if '/' in k else ' s'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
