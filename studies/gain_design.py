"""Gain-design study: the one procedure behind the three controllers' default gains.

A thin caller of :mod:`elevator_analysis.controllers.gains`. It prints and writes

* the lowest rope anti-resonance and the common bandwidth ``ω_c`` derived from it;
* the physical disturbance bound per paper case (gravity, friction, rope reactions);
* the designed gains (``gains.json``, loadable with ``controller(name, gains=path)``) and the
  gains table (``gains_table.csv``);
* a check of the bound against the simulator's true lumped disturbance ``d_true`` in the four
  paper cases for each controller (``disturbance_check.csv``), and the per-step cost of each
  controller at B = 1 and B = 1000 (noisy on a shared machine).

Usage
-----
.. code-block:: bash

    python studies/gain_design.py                  # into reports/studies/gains
    python studies/gain_design.py /tmp/gains --no-simulation
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys
import time
from pathlib import Path

import numpy as np

from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.gains import (
    design_gains,
    disturbance_bound,
    gains_table,
    rope_anti_resonance,
    save_gains,
)
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.io import atomic_write_text
from elevator_analysis.model.params import ElevatorParams


def _csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def step_cost(name: str, batch: int, steps: int = 2000) -> float:
    """Process time per ``step`` [µs] of controller ``name`` at batch size ``batch``."""
    ctrl = controller(name)
    ctrl.reset(batch, 1e-3)
    rng = np.random.default_rng(0)
    v = rng.normal(0.0, 0.01, (steps, batch))
    zeros = np.zeros(batch)
    t0 = time.process_time()
    for k in range(steps):
        ctrl.step(k * 1e-3, zeros, zeros, v[k])
    return (time.process_time() - t0) / steps * 1e6


def disturbance_check() -> list[dict]:
    """max |d_true| and max |d̂ − d_true| in the paper cases, per controller (simulator)."""
    from elevator_analysis.simulation.cases import paper_cases
    from elevator_analysis.simulation.simulator import compare

    rows = []
    for (case, name), res in compare(paper_cases(), ride=False).items():
        d = np.asarray(res.signals["d_true"][0], dtype=float)
        d_hat = np.asarray(res.signals["d_hat"][0], dtype=float)
        rows.append({"case": case, "controller": name,
                     "max_abs_d_true": float(np.max(np.abs(d))),
                     "max_abs_estimate_error_after_0.2s": (
                         float(np.max(np.abs(d_hat[200:] - d[200:])))
                         if name == "fosmc-obs" else float("nan"))})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default="reports/studies/gains", type=Path)
    ap.add_argument("--no-simulation", action="store_true",
                    help="skip the simulator check of the disturbance bound and the timing")
    args = ap.parse_args(argv)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    params = ElevatorParams()

    f_ar = rope_anti_resonance(params)
    bound = disturbance_bound(params)
    gain_set = design_gains(params)
    w_c = gain_set["pismc"]["gains"].integral_gain
    print(f"lowest rope anti-resonance: {f_ar:.3f} Hz = {2 * math.pi * f_ar:.3f} rad/s")
    print(f"common bandwidth w_c = {w_c:.4g} rad/s = {w_c / (2 * math.pi):.3f} Hz")
    print(f"d_max = {bound.d_max:.3f} m/s^2 (case {bound.worst_case}), "
          f"d_rate_max = {bound.d_rate_max:.3f} m/s^3")
    rows = [{"case": i + 1, **r} for i, r in enumerate(bound.per_case)]
    atomic_write_text(out / "disturbance_bound.csv", _csv(rows))
    save_gains(out / "gains.json", gain_set)
    table = gains_table(gain_set)
    atomic_write_text(out / "gains_table.csv", _csv(table))
    for r in table:
        print(f"  {r['controller']:>9} {r['block']:>10} {r['name']:<24} {r['symbol']:<6} "
              f"{r['value']:<10g} {r['unit']}")

    if not args.no_simulation:
        check = disturbance_check()
        atomic_write_text(out / "disturbance_check.csv", _csv(check))
        worst = max(r["max_abs_d_true"] for r in check)
        print(f"simulated max |d_true| = {worst:.3f} m/s^2 "
              f"(bound {bound.d_max:.3f}, switching gain {1.2 * bound.d_max:.3f})")
        cost = [{"controller": n, "batch": b, "us_per_step": step_cost(n, b)}
                for n in CONTROLLER_NAMES for b in (1, 1000)]
        atomic_write_text(out / "step_cost.csv", _csv(cost))
        for r in cost:
            print(f"  {r['controller']:>9} B={r['batch']:<5} {r['us_per_step']:7.1f} us/step")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
