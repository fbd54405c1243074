"""Study: how much trip time the paper's profiles leave, and what the elastic rope costs.

A thin caller of the library: for the paper's comfort travel it computes the minimum-time
profile under the paper's limits and under the 1.5 m/s² comfort limit, the rope-flexible
optimum, the car's response to each, the minimum-jerk profile in the paper's time, and the
Pareto front; it prints a summary and writes the figures to ``--out`` (default
``studies/out/profile_optimisation``).

Run: ``python studies/profile_optimisation.py [--out DIR] [--jerk 1.0]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from elevator_analysis.io import atomic_path
from elevator_analysis.plots.profiles import plot_flexible_comparison, plot_pareto, plot_profiles
from elevator_analysis.profiles.flexible import car_response, optimal_flexible_profile
from elevator_analysis.profiles.optimal import min_jerk_profile, optimal_profile, pareto_front
from elevator_analysis.profiles.reference import paper_profile, ride_quality


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="studies/out/profile_optimisation")
    ap.add_argument("--jerk", type=float, default=1.0, help="jerk limit [m/s^3]")
    ap.add_argument("--a-comfort", type=float, default=1.5, help="comfort limit [m/s^2]")
    args = ap.parse_args(argv)
    out = Path(args.out)
    paper = paper_profile("comfort")
    D, J, A = paper.distance, args.jerk, args.a_comfort
    rigid = optimal_profile(D, 2.5, A, J, t_end=10.0).renamed(f"minimum time, a <= {A}")
    flex = optimal_flexible_profile(D, 2.5, A, J, t_end=10.0)
    mj = min_jerk_profile(D, paper.duration, 2.5, A, J, t_end=10.0).renamed("minimum jerk")
    r_rigid, r_flex = car_response(rigid), car_response(flex.profile)
    print(f"travel {D:.4f} m; paper comfort arrives at {paper.duration} s")
    print(f"rigid minimum time (a <= {A}, j <= {J}): {rigid.duration:.4f} s "
          f"(saves {paper.duration - rigid.duration:.3f} s); car feels "
          f"{r_rigid['max_car_acceleration']:.4f} m/s^2, residual "
          f"{r_rigid['residual_vibration']:.4f} m/s^2")
    print(f"flexible optimum: {flex.duration:.4f} s; car feels "
          f"{r_flex['max_car_acceleration']:.4f} m/s^2, residual "
          f"{r_flex['residual_vibration']:.4f} m/s^2 (IPOPT {flex.stats['solve_time']:.2f} s)")
    for name, r in (("rigid", r_rigid), ("flexible", r_flex)):
        rq = ride_quality(r["t"], r["car_acceleration"], r["car_velocity"])
        print(f"  ride quality ({name} on the elastic car): A95 {rq.a95:.3f} m/s^2, "
              f"vibration p-p {rq.vibration_pp:.4f} m/s^2")
    front = pareto_front(D, np.linspace(0.6, 2.0, 15), v_max=2.5, j_max=J)
    figs = {
        "profiles": plot_profiles([paper, rigid, flex.profile, mj]),
        "flexible": plot_flexible_comparison(r_rigid, r_flex, a_limit=A,
                                             rigid_duration=rigid.duration,
                                             flexible_duration=flex.duration,
                                             residual_tol=0.01),
        "pareto": plot_pareto(front, paper_points=[(1.2, paper.duration, "paper comfort")]),
    }
    for name, fig in figs.items():
        with atomic_path(out / f"{name}.png") as tmp:
            fig.savefig(tmp, format="png", dpi=120)
    print(f"figures written to {out}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
