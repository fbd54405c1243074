"""Speed of the sampled-data simulator (the compiled per-run kernels), against python-control.

Usage::

    python benchmarks/bench_simulate.py [--repeat R] [--batch B] [--json]

Measured in one run (best of ``--repeat`` wall times; on a shared machine only the ratios
of the same run mean much):

* ``single_fosmc_obs_s``: one 10 s FOSMC + FASMO run at h = 1 ms, the whole
  ``simulate(..., ride=False)`` call (reference, tables, loop, metrics), the case's profile
  object reused (its sampled grid is kept with it); ``single_fresh_profile_s``: the same
  run with a new profile object every time (the reference sampled in the call);
  ``loop_only_s``: the compiled time loop of that run alone (``_kernels.run_serial`` on
  prepared records), and ``call_over_loop``, the whole call over the loop;
* the two python-control baselines of the same 10 s run with the PISMC law: an
  ``interconnect`` of a plant ``nlsys`` and a law ``nlsys``, and the stricter single fused
  ``nlsys``; and their ratios to the run above;
* ``batch_s``: ``simulate_batch`` of ``--batch`` (default 1000) FOSMC + FASMO runs with as
  many distinct payloads (0–1600 kg) and rope stiffnesses (±10 %), metrics only
  (``store_signals=False``), without and with the ride quality (``batch_with_ride_s``);
* ``sweep_s``: ``run_sweep`` of ``--batch`` FOSMC + FASMO runs (2 local workers), i.e.
  ``elevator-analysis sweep --runs N --controller fosmc-obs``, in this process after the
  batches (which started numba's threads, so the workers come from a fork server);
  ``sweep_fresh_process_s``: the same ``run_sweep`` call timed inside a fresh process, as
  the CLI runs it (forked workers);
* ``compare_s``: the paper's 4 cases × 5 controllers in one loop;
* ``drive_ratio_single`` and ``drive_ratio_batch``: the realistic drive
  (:func:`~elevator_analysis.simulation.drive.realistic_drive`: encoder, lag, delay, load weighing)
  against the ideal one, the same 10 s FOSMC + FASMO run and the same batch, timed
  alternately in this run (``--drive-only`` measures just these);
* in fresh processes: ``cold_compile_s``, a first 1 s ``simulate`` with an empty
  ``NUMBA_CACHE_DIR``, from the process's start (everything ``simulate(..., ride=False)``
  needs compiled; then the ``prange`` batch entry point and the ride-quality kernel, each
  in addition), and ``cli_warm_s``,
  ``elevator-analysis simulate --case 1 --controller fosmc-obs --json`` with a warm cache,
  from before the process starts to its exit.

``load_average`` records the 1-minute load at the start and at the end of the run, and
``cpu_s`` the CPU time this process used for each single-run and batch measurement (the
machine is shared: a wall time far above its CPU time was waiting for a core).

Targets: single run ≤ 2 ms and ≥ 400× the interconnect baseline; 1000 runs with 1000
distinct payloads, metrics and ride quality ≤ 1.0 s; cold compile of the loop ≤ 5 s; warm
CLI ≤ 0.8 s; the realistic drive costs ≤ 20 % more per run than the ideal one.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import control  # noqa: E402

from elevator_analysis.controllers.factory import controller  # noqa: E402
from elevator_analysis.model.plant import zoh_matrices  # noqa: E402
from elevator_analysis.simulation.cases import Case, paper_cases  # noqa: E402
from elevator_analysis.simulation.simulator import compare, simulate, simulate_batch  # noqa: E402

_COLD = """import time, sys
t0 = time.time()
sys.path.insert(0, {root!r})
from elevator_analysis.simulation.cases import paper_cases
from elevator_analysis.controllers.factory import controller
from elevator_analysis.simulation.simulator import simulate, simulate_batch
simulate(paper_cases(duration=1.0)[1], controller("fosmc-obs"), ride=False)
t1 = time.time()
simulate_batch([paper_cases(duration=1.0)[k] for k in (1, 2)], controller("fosmc-obs"),
               ride=False)
t2 = time.time()
simulate(paper_cases(duration=1.0)[1], controller("fosmc-obs"), ride=True)
print(t1 - t0, t2 - t1, time.time() - t2)
"""


_SWEEP = """import time, sys, tempfile
sys.path.insert(0, {root!r})
from pathlib import Path
from elevator_analysis.robustness.sweep import SweepSpec, run_sweep
spec = SweepSpec(controllers=("fosmc-obs",), seed=1)
with tempfile.TemporaryDirectory() as d:
    t0 = time.perf_counter()
    run_sweep({runs}, spec, out=Path(d) / "s.csv", workers=2)
    print(time.perf_counter() - t0)
"""


_CPU: dict = {}


def _best(fn, repeat, name=None):
    """Best wall time of ``repeat`` calls (and, under ``name``, the CPU time of that call)."""
    times, out = [], None
    for _ in range(repeat):
        c0 = time.process_time()
        t0 = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t0, time.process_time() - c0))
    best = min(times)
    if name is not None:
        _CPU[name] = round(best[1], 5)
    return best[0], out


def _loop_only(case, repeat):
    """The compiled time loop of one prepared run (no preparation, no assembly)."""
    import elevator_analysis._kernels as K
    from elevator_analysis.simulation.loop import _prepare

    best = float("inf")
    for _ in range(repeat):
        L = _prepare([case], controller("fosmc-obs"), 0.02, False, True)
        t0 = time.perf_counter()
        K.run_serial(0, L.t.size, L.runs, L.ops, L.tables, L.reference, L.inputs, L.logs,
                     L.slot)
        best = min(best, time.perf_counter() - t0)
    return best


def _baseline_systems(case: Case):
    """The python-control closed loop (interconnected and monolithic) of the PISMC law."""
    p = case.params
    h = case.h
    Phi, Gamma = zoh_matrices(p, h, 0.0)
    R, Tg, Tc, ws = p.sheave_radius, p.gravity_torque, p.coulomb_friction, \
        p.friction_smoothing_speed
    ctl = controller("pismc")
    g, d = ctl.gains, ctl.design
    a_nom, b_nom, tmax = d.viscous_friction / d.sheave_inertia, d.control_gain, d.torque_limit
    kp, ki, K, lam = g.proportional_gain, g.integral_gain, g.switching_gain, g.reaching_gain

    def plant_update(t, x, u, params):
        load = Tg + Tc * np.tanh(x[5] / ws)
        return Phi @ x + Gamma * (u[0] - load)

    def plant_output(t, x, u, params):
        return np.array([R * x[5]])

    def law(z, v_ref, a_ref, v):
        e = v_ref - v
        s = kp * e + ki * z
        u = (a_nom * v + a_ref + (ki / kp) * e + K * np.sign(s) + lam * s) / b_nom
        return float(np.clip(u, -tmax, tmax)), e

    def ctrl_update(t, x, u, params):
        _, e = law(x[0], u[0], u[1], u[2])
        return np.array([x[0] + h * e])

    def ctrl_output(t, x, u, params):
        return np.array([law(x[0], u[0], u[1], u[2])[0]])

    plant = control.nlsys(plant_update, plant_output, inputs=["T_e"], outputs=["v_s"],
                          states=6, dt=h, name="plant")
    ctrl = control.nlsys(ctrl_update, ctrl_output, inputs=["v_ref", "a_ref", "v_s"],
                         outputs=["T_e"], states=1, dt=h, name="pismc")
    loop = control.interconnect([plant, ctrl], inplist=["v_ref", "a_ref"],
                                inputs=["v_ref", "a_ref"], outlist=["v_s", "T_e"],
                                outputs=["v_s", "T_e"])

    def mono_update(t, x, u, params):
        v = R * x[5]
        torque, e = law(x[6], u[0], u[1], v)
        load = Tg + Tc * np.tanh(x[5] / ws)
        return np.concatenate([Phi @ x[:6] + Gamma * (torque - load), [x[6] + h * e]])

    def mono_output(t, x, u, params):
        v = R * x[5]
        return np.array([v, law(x[6], u[0], u[1], v)[0]])

    mono = control.nlsys(mono_update, mono_output, inputs=["v_ref", "a_ref"],
                         outputs=["v_s", "T_e"], states=7, dt=h, name="monolithic")
    return loop, mono


def _run_baseline(system, case: Case, nstates: int):
    t = case.times
    u = np.vstack([case.profile.velocity(t), case.profile.acceleration(t)])
    resp = control.input_output_response(system, t, u, np.zeros(nstates))
    v = resp.outputs[0]
    e = u[0] - v
    return float(np.sqrt(np.mean(e * e)))


def _batch_cases(case: Case, B: int, duration: float | None = None) -> list[Case]:
    rng = np.random.default_rng(0)
    base = case.params
    cases = []
    for i in range(B):
        params = dataclasses.replace(base, rope_axial_stiffness=float(
            base.rope_axial_stiffness * rng.uniform(0.9, 1.1)))
        cases.append(Case(f"run{i}", payload=float(rng.uniform(0, 1600)), profile=case.profile,
                          h=case.h, duration=duration or case.duration, params=params))
    return cases

def _drive_cost(R: int, B: int) -> dict:
    """Per-run cost of the realistic drive against the ideal one, timed alternately."""
    from elevator_analysis.simulation.drive import realistic_drive

    real = realistic_drive()
    case = paper_cases()[2]
    pair = {"ideal": case, "realistic": dataclasses.replace(case, drive=real)}
    batch = {"ideal": _batch_cases(case, B),
             "realistic": [dataclasses.replace(c, drive=real) for c in _batch_cases(case, B)]}
    for k in pair:                                   # compile and warm both
        simulate(pair[k], controller("fosmc-obs"), ride=False)
        simulate_batch(batch[k][:4], controller("fosmc-obs"), ride=False, store_signals=False)
    single = {k: [] for k in pair}
    many = {k: [] for k in pair}
    for _ in range(max(R, 5)):
        for k in pair:
            t0 = time.perf_counter()
            simulate(pair[k], controller("fosmc-obs"), ride=False)
            single[k].append(time.perf_counter() - t0)
    for _ in range(R):
        for k in pair:
            t0 = time.perf_counter()
            simulate_batch(batch[k], controller("fosmc-obs"), ride=False, store_signals=False,
                           on_divergence="mark")
            many[k].append(time.perf_counter() - t0)
    out = {f"drive_{k}_single_s": round(min(v), 5) for k, v in single.items()}
    out.update({f"drive_{k}_batch_s": round(min(v), 3) for k, v in many.items()})
    out["drive_ratio_single"] = round(min(single["realistic"]) / min(single["ideal"]), 3)
    out["drive_ratio_batch"] = round(min(many["realistic"]) / min(many["ideal"]), 3)
    return out


def _fresh(cmd, env) -> float:
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        raise RuntimeError(f"{cmd} failed:\n{p.stderr}")
    return time.perf_counter() - t0, p.stdout


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--drive-only", action="store_true",
                    help="measure only the realistic drive against the ideal one")
    args = ap.parse_args(argv)
    R, B = args.repeat, args.batch
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out: dict = {"repeat": R, "batch": B, "cpu_count": os.cpu_count(),
                 "load_average": [round(os.getloadavg()[0], 2)]}
    if args.drive_only:
        out.update(_drive_cost(R, B))
        out["targets"] = {"realistic_drive_le_1.2x": max(out["drive_ratio_single"],
                                                          out["drive_ratio_batch"]) <= 1.2}
        _print(out, args.json)
        return 0

    with tempfile.TemporaryDirectory() as cache:
        t, stdout = _fresh([sys.executable, "-c", _COLD.format(root=str(ROOT))],
                           dict(env, NUMBA_CACHE_DIR=cache))
        first, batch, ride = (float(x) for x in stdout.split())
        out["cold_compile_s"] = round(first, 3)               # single-run entry point
        out["cold_compile_batch_entry_s"] = round(batch, 3)   # + the prange entry point
        out["cold_compile_ride_s"] = round(ride, 3)           # + the ride-quality kernel
    simulate(paper_cases(duration=0.1)[1], controller("fosmc-obs"), ride=False)  # warm cache
    cli = [sys.executable, "-m", "elevator_analysis", "simulate", "--case", "1",
           "--controller", "fosmc-obs", "--json"]
    out["cli_warm_s"] = round(min(_fresh(cli, env)[0] for _ in range(R)), 3)

    case = paper_cases()[1]
    simulate(case, controller("fosmc-obs"), ride=False)
    Rs = max(R, 20)                 # a single run is short: more repeats for its best
    t_obs, r_obs = _best(lambda: simulate(case, controller("fosmc-obs"), ride=False), Rs,
                         "single_fosmc_obs_s")

    def fresh():
        c = dataclasses.replace(case, profile=case.profile.renamed(case.profile.name))
        return simulate(c, controller("fosmc-obs"), ride=False)

    t_fresh, _ = _best(fresh, Rs, "single_fresh_profile_s")
    t_loop = _loop_only(case, Rs)
    t_pi, r_pi = _best(lambda: simulate(case, controller("pismc"), ride=False), Rs)
    loop, mono = _baseline_systems(case)
    t_int, rmse_int = _best(lambda: _run_baseline(loop, case, 7), 1)
    t_mono, _ = _best(lambda: _run_baseline(mono, case, 7), 1)
    out.update(single_fosmc_obs_s=round(t_obs, 5), single_fresh_profile_s=round(t_fresh, 5),
               loop_only_s=round(t_loop, 5), call_over_loop=round(t_obs / t_loop, 2),
               single_pismc_s=round(t_pi, 5),
               interconnect_baseline_s=round(t_int, 3), fused_baseline_s=round(t_mono, 3),
               ratio_vs_interconnect=round(t_int / t_obs, 1),
               ratio_vs_fused=round(t_mono / t_obs, 1),
               pismc_rmse=float(r_pi.metrics["rmse"]), baseline_pismc_rmse=rmse_int)

    cases = _batch_cases(case, B)
    simulate_batch(cases[:4], controller("fosmc-obs"), store_signals=False)
    t_b, _ = _best(lambda: simulate_batch(cases, controller("fosmc-obs"), ride=False,
                                          store_signals=False, on_divergence="mark"), R,
                   "batch_s")
    t_br, _ = _best(lambda: simulate_batch(cases, controller("fosmc-obs"), ride=True,
                                           store_signals=False, on_divergence="mark"), R,
                    "batch_with_ride_s")
    out.update(batch_s=round(t_b, 3), batch_with_ride_s=round(t_br, 3))
    t_c, _ = _best(lambda: compare(paper_cases(), ride=False), R)
    out["compare_4x5_s"] = round(t_c, 3)

    from elevator_analysis.robustness.sweep import SweepSpec, run_sweep
    spec = SweepSpec(controllers=("fosmc-obs",), seed=1)
    with tempfile.TemporaryDirectory() as d:
        t_s, _ = _best(lambda: run_sweep(B, spec, out=Path(d) / f"s{time.time_ns()}.csv",
                                         workers=2), 1)
    out["sweep_s"] = round(t_s, 3)
    fresh = [float(_fresh([sys.executable, "-c", _SWEEP.format(root=str(ROOT), runs=B)],
                          env)[1]) for _ in range(R)]
    out["sweep_fresh_process_s"] = round(min(fresh), 3)
    out["load_average"].append(round(os.getloadavg()[0], 2))
    out.update(_drive_cost(R, B))

    out["cpu_s"] = dict(_CPU)
    scale = 1000 / B
    out["targets"] = {
        "single_le_2ms": out["single_fosmc_obs_s"] <= 0.002,
        "single_fresh_profile_le_2ms": out["single_fresh_profile_s"] <= 0.002,
        "ratio_interconnect_ge_400": out["ratio_vs_interconnect"] >= 400,
        "batch_1000_with_ride_le_1s": t_br * scale <= 1.0,
        "cold_compile_le_5s": out["cold_compile_s"] <= 5.0,
        "cli_warm_le_0.8s": out["cli_warm_s"] <= 0.8,
        "realistic_drive_le_1.2x": max(out["drive_ratio_single"],
                                       out["drive_ratio_batch"]) <= 1.2,
    }
    _print(out, args.json)
    return 0


def _print(out: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            if k != "targets":
                print(f"{k:32s} {v}")
        for k, v in out["targets"].items():
            print(f"target {k:25s} {'met' if v else 'NOT met'}")


if __name__ == "__main__":
    sys.exit(main())
