"""Observer-gains study: which ``ea.Spec`` criterion rules out the observer variants' tuning
candidates, and whether searching the observer's own gains gives feasible ones.

For each level and observer variant it runs the Pareto tuner's problem (the shipped
training and robustness runs, NSGA-II with the shipped seed and population) twice: with the
search space without the estimate update's own gains (β2, γ2, ϑ: only α2 of the
observer), and with the registry's search space (those three added by the loop-gain rule).
It records the feasible count, the training violations by criterion, the robustness
failures and, for up to 40 candidates clean in training, which robustness runs (one more
sample of delay, or a stiffness × inertia corner) broke which criterion
(docs: theory/fair, the observer's gains).

Usage
-----
.. code-block:: bash

    nice python studies/observer_gains.py                       # 300 each, every level
    nice python studies/observer_gains.py --budget 100 --levels paper --out /tmp/obs.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import random
import time

import numpy as np


def run(budget: int, levels: list[str]) -> dict:
    """The experiment's records, ``{"LEVEL/NAME/VARIANT": {...}}``."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    from elevator_analysis.controllers import registry
    from elevator_analysis.robustness import pareto_tuner as T
    from elevator_analysis.robustness.pareto_cases import robustness_cases, training_cases
    from elevator_analysis.robustness.pareto_space import search_space
    from elevator_analysis.simulation.spec import Spec

    own = ("estimate_high_gain", "estimate_low_gain", "adaptation_rate")
    spec = Spec()
    train = training_cases(1e-3, 10.0)
    robust = robustness_cases(train)
    shipped = {n: registry.REGISTRY[n] for n in registry.OBSERVER_NAMES}
    out = {}
    try:
        for level in levels:
            for name in registry.OBSERVER_NAMES:
                for variant in ("without-own", "with-own"):
                    search = tuple(f for f in shipped[name].search
                                   if variant == "with-own" or f not in own)
                    registry.REGISTRY[name] = dataclasses.replace(shipped[name],
                                                                  search=search)
                    t0 = time.perf_counter()
                    sp = search_space(name, level)
                    prob = T.ParetoProblem(name, sp, train, robust, level, spec)
                    rng = np.random.default_rng([0, 12])
                    lo, hi = sp.bounds
                    init = rng.uniform(lo, hi, size=(50, len(sp.dims)))
                    init[0] = sp.designed_x()
                    state = np.random.get_state(), random.getstate()  # noqa: NPY002
                    minimize(prob, NSGA2(pop_size=50, sampling=init,
                                         eliminate_duplicates=True),
                             ("n_gen", budget // 50), seed=0, verbose=False)
                    np.random.set_state(state[0])  # noqa: NPY002
                    random.setstate(state[1])
                    feasible = [i for i, m in enumerate(prob.archive) if T._feasible(m)]
                    clean = [i for i, m in enumerate(prob.archive)
                             if m["out_of_spec"] == 0 and m["robust_out_of_spec"]]
                    breaks = {"delay+1": {}, "corner": {}}
                    if clean:
                        sets = sp.gains(np.array([prob.archive_x[i] for i in clean[:40]]))
                        for ms in T._evaluate(name, sets, robust, level):
                            for k, m in enumerate(ms):
                                kind = "delay+1" if k < len(train) else "corner"
                                for c in spec.check(m):
                                    breaks[kind][c] = breaks[kind].get(c, 0) + 1
                    rec = {"evaluations": len(prob.archive), "feasible": len(feasible),
                           **T._why(prob.archive), "robustness_breaks_of_40": breaks,
                           "seconds": round(time.perf_counter() - t0, 1)}
                    if feasible:
                        best = min(feasible, key=lambda i: prob.archive[i]["rmse"])
                        rec["best_rmse"] = prob.archive[best]["rmse"]
                        rec["best_gains"] = sp.gains(prob.archive_x[best][None])[0]
                    out[f"{level}/{name}/{variant}"] = rec
                    print(level, name, variant, rec["feasible"], "feasible of",
                          rec["evaluations"], rec["training_violations"],
                          rec["robustness_failures"], flush=True)
    finally:
        registry.REGISTRY.update(shipped)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=300, help="candidates per run (x50)")
    ap.add_argument("--levels", default="paper,nominal,weighing")
    ap.add_argument("--out", default="reports/studies/observer_gains.json")
    args = ap.parse_args()
    from elevator_analysis.io import atomic_write_text, check_output_path

    check_output_path(args.out, "--out")
    res = run(args.budget, args.levels.split(","))
    atomic_write_text(args.out, json.dumps(res, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
