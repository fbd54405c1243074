"""Speed of the sampled-data simulator, both backends, against a python-control baseline.

Run ``python benchmarks/bench_simulate.py`` (a few minutes on 2 busy cores) for a table,
``--json`` for machine-readable output, ``--batch N`` to change the throughput batch
(default 1000), ``--repeat R`` to take the best of R timings (default 3), ``--backends``
to choose the backends (``numpy,numba``; default both when numba is installed, else numpy).

What is measured, for each backend in the same run (best of ``--repeat`` wall times; the
machine is shared, so timings are noisy and only the ratios measured in the same run mean
much). Every backend first runs each workload once, short, in this process, so the numba
timings below are of the compiled loop, not of loading it (that is measured separately).
-----------------------------------------------------------------------------------------
* ``single_fosmc_obs``: one 10 s run at h = 1 ms (10^4 samples), paper case 1, FOSMC +
  FASMO, ``simulate(..., ride=False, backend=...)`` (the whole call: reference, tables,
  loop, metrics).
* ``single_pismc``: the same with PISMC (like for like with the baseline's law).
* ``compare_4x3`` / ``compare_4x3_with_ride``: the paper's 4 cases × 3 controllers,
  ``compare(paper_cases())``, one batched time loop (B = 12), without and with the
  ride-quality metrics (the default ``compare`` computes them).
* ``batch_fosmc_obs``: B runs of FOSMC + FASMO at once, payload and EA different per run
  (every run its own stiffness table), 10 s at h = 1 ms, as a Monte Carlo sweep runs them:
  ``on_divergence="mark"``, ``store_signals=False`` (metrics only, plus the car signals
  for the ride quality, which is computed): wall time and runs per second.

Baselines (measured once, same run)
-----------------------------------
* ``baseline_interconnect``: python-control 0.10 the way its documentation builds a sampled
  loop: the plant as a discrete-time ``control.nlsys`` (dt = h) whose update is the exact ZOH
  ``x ← Φ x + Γ (T_e − T_g − T_c tanh(θ̇/ω_s))`` at **constant** rope stiffness (car at the
  bottom landing; the baseline does not follow the car), the PISMC law as a second
  ``nlsys`` with the integrator state, joined by ``control.interconnect`` and run by
  ``control.input_output_response`` over the same 10^4 samples. This is issue 5's baseline.
* ``baseline_monolithic``: a stricter baseline: plant and PISMC law in a single
  ``nlsys`` update function (no interconnection overhead).

One-off costs of numba (fresh subprocesses, ``subprocess.run([sys.executable, "-c", ...])``)
--------------------------------------------------------------------------------------------
* ``cold_compile``: a process with ``NUMBA_CACHE_DIR`` pointing at a fresh temporary
  directory runs one short (1 s) FOSMC + FASMO simulate with ``backend="numba"``. numba
  0.68's ``_CacheImpl`` tries ``UserProvidedCacheLocator`` (``config.CACHE_DIR``, read from
  ``NUMBA_CACHE_DIR``) before the in-tree ``__pycache__`` locator, so nothing is loaded from
  the package's cache; the script checks that the cache files appear in the temporary
  directory and that the package's ``__pycache__`` is left untouched.
* ``warm_start``: a process (default environment, the package cache present: this process
  has just used it) imports the package and runs the same short simulate, with
  ``backend="numba"`` and with ``backend="numpy"``: wall time from before the process is
  started to the moment the result exists (the child stamps ``time.time()``), plus the
  child's own import and simulate times.

Accuracy (same run)
-------------------
The RMSE of our PISMC run and of the baseline's (they differ because ours follows the
car's rope stiffness and the baseline keeps it constant), and the largest difference of the
FOSMC + FASMO rim-speed signal ``v_sheave`` between the backends, relative to the largest
rim speed (``max|Δv| / max|v|``).

Targets (issue 5 and 7): single FOSMC + observer ≥ 10× faster than the python-control
baseline (``single_fosmc_obs_10x_baseline``, the interconnect baseline, best backend; the
stricter ``single_fosmc_obs_10x_monolithic`` is reported beside it); the 4×3 comparison
≤ 1.5 s (without and with the ride quality, best backend); 1000 FOSMC + observer runs
≤ 20 s (extrapolated linearly when ``--batch`` is not 1000).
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

from elevator_analysis.backend import numba_available  # noqa: E402
from elevator_analysis.cases import Case, paper_cases  # noqa: E402
from elevator_analysis.controllers import controller  # noqa: E402
from elevator_analysis.plant import zoh_matrices  # noqa: E402
from elevator_analysis.simulator import compare, simulate, simulate_batch  # noqa: E402

PKG_CACHE = ROOT / "elevator_analysis" / "__pycache__"

# The child of the start-up measurements: one short FOSMC + FASMO run, then a JSON line.
_CHILD = """\
import json, sys, time
t0 = time.time()
sys.path.insert(0, {root!r})
from elevator_analysis.cases import paper_cases
from elevator_analysis.controllers import controller
from elevator_analysis.simulator import simulate
t1 = time.time()
r = simulate(paper_cases(duration=1.0)[1], controller("fosmc-obs"), ride=False,
             backend={backend!r})
t2 = time.time()
rec = {{"t_start": t0, "import_s": t1 - t0, "simulate_s": t2 - t1, "t_result": t2,
       "rmse": float(r.metrics["rmse"])}}
if {backend!r} == "numba":   # where numba looked, and whether it loaded or compiled
    from numba.core.registry import CPUDispatcher
    from elevator_analysis.backend import laws
    ds = [v for v in vars(laws("numba")).values() if isinstance(v, CPUDispatcher)]
    rec["cache_hits"] = sum(sum(d.stats.cache_hits.values()) for d in ds)
    rec["cache_misses"] = sum(sum(d.stats.cache_misses.values()) for d in ds)
    rec["cache_paths"] = sorted({{d.stats.cache_path for d in ds}})
print(json.dumps(rec))
"""


def _best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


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
    kp, ki, K = g.proportional_gain, g.integral_gain, g.switching_gain

    def plant_update(t, x, u, params):
        load = Tg + Tc * np.tanh(x[5] / ws)
        return Phi @ x + Gamma * (u[0] - load)

    def plant_output(t, x, u, params):
        return np.array([R * x[5]])

    def law(z, v_ref, a_ref, v):
        e = v_ref - v
        s = kp * e + ki * z
        u = (a_nom * v + a_ref + (ki / kp) * e + K * np.sign(s)) / b_nom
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


def _warm_up(backend: str, case: Case) -> float:
    """Run every workload once, short, so the timings that follow are of the running loop
    (for numba: load, or compile, every specialisation the workloads use)."""
    t0 = time.perf_counter()
    short = dataclasses.replace(case, duration=0.5)
    simulate(short, controller("fosmc-obs"), ride=False, backend=backend)
    simulate(short, controller("pismc"), ride=False, backend=backend)
    compare(paper_cases(duration=0.5), ride=False, backend=backend)
    compare(paper_cases(duration=0.5), backend=backend)
    simulate_batch(_batch_cases(case, 3, duration=0.5), controller("fosmc-obs"),
                   on_divergence="mark", store_signals=False, backend=backend)
    return time.perf_counter() - t0


def _measure_backend(backend: str, case: Case, R: int, B: int) -> tuple[dict, object]:
    res: dict = {"first_use_in_process_s": _warm_up(backend, case)}
    t_obs, r_obs = _best(lambda: simulate(case, controller("fosmc-obs"), ride=False,
                                          backend=backend), R)
    t_pi, r_pi = _best(lambda: simulate(case, controller("pismc"), ride=False,
                                        backend=backend), R)
    t_cmp, _ = _best(lambda: compare(paper_cases(), ride=False, backend=backend), R)
    t_cmp_ride, _ = _best(lambda: compare(paper_cases(), backend=backend), R)
    cases = _batch_cases(case, B)
    t0 = time.perf_counter()
    batch = simulate_batch(cases, controller("fosmc-obs"), on_divergence="mark",
                           store_signals=False, backend=backend)
    t_b = time.perf_counter() - t0
    res.update({
        "single_fosmc_obs_s": t_obs,
        "single_pismc_s": t_pi,
        "compare_4x3_s": t_cmp,
        "compare_4x3_with_ride_s": t_cmp_ride,
        "batch_fosmc_obs_s": t_b,
        "batch_loop_s": batch.elapsed,
        "batch_runs_per_s": B / t_b,
        "batch_1000_extrapolated_s": t_b * 1000.0 / B,
        "batch_diverged": int(np.sum(batch.diverged)),
        "batch_speedup_vs_single": B * t_obs / t_b,
        "rmse_pismc": float(r_pi.metrics["rmse"]),
        "rmse_fosmc_obs": float(r_obs.metrics["rmse"]),
    })
    return res, r_obs


def _child(backend: str, env: dict) -> dict:
    code = _CHILD.format(root=str(ROOT), backend=backend)
    t_spawn = time.time()
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       check=False)
    t_end = time.time()
    if p.returncode != 0:
        raise RuntimeError(f"start-up child ({backend}) failed:\n{p.stderr}")
    rec = json.loads(p.stdout.strip().splitlines()[-1])
    res = {"start_to_result_s": rec["t_result"] - t_spawn,
           "interpreter_start_s": rec["t_start"] - t_spawn,
           "import_s": rec["import_s"], "simulate_s": rec["simulate_s"],
           "process_wall_s": t_end - t_spawn}
    for key in ("cache_hits", "cache_misses", "cache_paths"):
        if key in rec:
            res[key] = rec[key]
    return res


def _git_state() -> dict:
    """The commit measured, and whether the package's sources differ from it."""
    def git(*cmd):
        p = subprocess.run(["git", *cmd], cwd=ROOT, capture_output=True, text=True, check=False)
        return p.stdout.strip() if p.returncode == 0 else None

    dirty = git("status", "--porcelain", "--", "elevator_analysis")
    return {"git_head": git("rev-parse", "--short", "HEAD"),
            "package_sources_modified": None if dirty is None else bool(dirty)}


def _cache_snapshot() -> dict:
    if not PKG_CACHE.is_dir():
        return {}
    return {f.name: f.stat().st_mtime_ns for f in PKG_CACHE.iterdir()
            if f.suffix in (".nbi", ".nbc")}


def _startup(R: int) -> dict:
    """numba's one-off costs, each in fresh processes."""
    out: dict = {}
    env = dict(os.environ)
    env.pop("ELEVATOR_ANALYSIS_BACKEND", None)
    before = _cache_snapshot()
    with tempfile.TemporaryDirectory(prefix="bench-numba-cache-") as tmp:
        cold = _child("numba", {**env, "NUMBA_CACHE_DIR": tmp})
        written = sorted(str(f.relative_to(tmp)) for f in Path(tmp).rglob("*")
                         if f.suffix in (".nbi", ".nbc"))
    cold["cache_files_written_to_tmpdir"] = len(written)
    # another process (tests, an edit of _laws.py) may rewrite the package cache meanwhile:
    # the evidence that the child did not use it is where its dispatchers looked
    cold["package_cache_unchanged_meanwhile"] = _cache_snapshot() == before
    cold["used_tmpdir_only"] = cold["cache_paths"] == [] or all(
        p.startswith(tmp) for p in cold["cache_paths"])
    cold["compiled"] = cold["cache_hits"] == 0 and cold["cache_misses"] > 0
    cold["honest"] = bool(written) and cold["used_tmpdir_only"] and cold["compiled"]
    out["cold_compile"] = cold
    warm: dict = {}
    for backend in ("numba", "numpy"):
        runs = [_child(backend, env) for _ in range(R)]
        warm[backend] = min(runs, key=lambda r: r["start_to_result_s"])
    # a warm start loads every specialisation from the cache; a miss means the cache was
    # stale for the current source (e.g. _laws.py edited since) and the child compiled
    warm["numba_loaded_from_cache"] = (warm["numba"]["cache_hits"] > 0
                                       and warm["numba"]["cache_misses"] == 0)
    warm["numba_minus_numpy_s"] = (warm["numba"]["start_to_result_s"]
                                   - warm["numpy"]["start_to_result_s"])
    out["warm_start"] = warm
    out["short_run"] = "paper case 1, FOSMC + FASMO, 1 s at h = 1 ms (10^3 samples)"
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--batch", type=int, default=1000, help="batch size B (default 1000)")
    ap.add_argument("--repeat", type=int, default=3, help="best of R timings (default 3)")
    default_backends = "numpy,numba" if numba_available() else "numpy"
    ap.add_argument("--backends", default=default_backends,
                    help=f"comma-separated backends to time (default {default_backends})")
    args = ap.parse_args(argv)
    backends = [b.strip() for b in args.backends.split(",") if b.strip()]
    for b in backends:
        if b not in ("numpy", "numba"):
            ap.error(f"--backends: unknown backend {b!r} (numpy, numba)")
        if b == "numba" and not numba_available():
            ap.error("--backends: numba is not installed")
    if not backends:
        ap.error("--backends: give at least one backend")
    R = max(1, args.repeat)
    B = max(1, args.batch)
    case = paper_cases()[1]
    out: dict = {"date": time.strftime("%Y-%m-%d"), "h": case.h, "samples": case.n_samples,
                 "repeat": R, "batch_size": B, "backends_timed": backends,
                 "python_control": control.__version__}
    out.update(_git_state())
    if numba_available():
        import numba

        out["numba"] = numba.__version__

    loop, mono = _baseline_systems(case)
    t_ic, rmse_ic = _best(lambda: _run_baseline(loop, case, 7), max(1, R - 1))
    t_mono, rmse_mono = _best(lambda: _run_baseline(mono, case, 7), R)
    out["baseline_interconnect_s"] = t_ic
    out["baseline_monolithic_s"] = t_mono
    out["rmse_pismc_baseline"] = rmse_mono
    out["rmse_pismc_baseline_interconnect"] = rmse_ic

    per: dict = {}
    v_sheave: dict = {}
    for b in backends:
        res, r_obs = _measure_backend(b, case, R, B)
        res["ratio_fosmc_obs_vs_interconnect"] = t_ic / res["single_fosmc_obs_s"]
        res["ratio_fosmc_obs_vs_monolithic"] = t_mono / res["single_fosmc_obs_s"]
        res["ratio_pismc_vs_interconnect"] = t_ic / res["single_pismc_s"]
        res["ratio_pismc_vs_monolithic"] = t_mono / res["single_pismc_s"]
        per[b] = res
        v_sheave[b] = np.asarray(r_obs.v_sheave, dtype=float)
    out["backends"] = per
    if "numba" in per and "numpy" in per:
        dv = np.abs(v_sheave["numba"] - v_sheave["numpy"])
        out["fosmc_obs_v_sheave_max_abs_diff"] = float(np.max(dv))
        out["fosmc_obs_v_sheave_max_rel_diff"] = float(np.max(dv)
                                                       / np.max(np.abs(v_sheave["numpy"])))
        out["numba_speedup_single_fosmc_obs"] = (per["numpy"]["single_fosmc_obs_s"]
                                                 / per["numba"]["single_fosmc_obs_s"])
        out["startup"] = _startup(R)

    best = min(per, key=lambda b: per[b]["single_fosmc_obs_s"])
    best_cmp = min(per, key=lambda b: per[b]["compare_4x3_s"])
    best_ride = min(per, key=lambda b: per[b]["compare_4x3_with_ride_s"])
    best_batch = min(per, key=lambda b: per[b]["batch_fosmc_obs_s"])
    out["targets"] = {
        "single_fosmc_obs_10x_baseline": per[best]["ratio_fosmc_obs_vs_interconnect"] >= 10.0,
        "single_fosmc_obs_10x_monolithic": per[best]["ratio_fosmc_obs_vs_monolithic"] >= 10.0,
        "compare_4x3_le_1.5s": per[best_cmp]["compare_4x3_s"] <= 1.5,
        "compare_4x3_with_ride_le_1.5s": per[best_ride]["compare_4x3_with_ride_s"] <= 1.5,
        "batch_1000_le_20s": per[best_batch]["batch_1000_extrapolated_s"] <= 20.0,
    }
    out["targets_detail"] = {
        "single_fosmc_obs_10x_baseline": {
            "backend": best, "ratio": per[best]["ratio_fosmc_obs_vs_interconnect"]},
        "single_fosmc_obs_10x_monolithic": {
            "backend": best, "ratio": per[best]["ratio_fosmc_obs_vs_monolithic"]},
        "compare_4x3_le_1.5s": {"backend": best_cmp, "s": per[best_cmp]["compare_4x3_s"]},
        "compare_4x3_with_ride_le_1.5s": {
            "backend": best_ride, "s": per[best_ride]["compare_4x3_with_ride_s"]},
        "batch_1000_le_20s": {"backend": best_batch,
                              "s": per[best_batch]["batch_1000_extrapolated_s"],
                              "extrapolated_from_batch": B},
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    _print_table(out, per, R, B)
    return 0


def _print_table(out: dict, per: dict, R: int, B: int) -> None:
    t_ic, t_mono = out["baseline_interconnect_s"], out["baseline_monolithic_s"]
    names = list(per)
    print("Simulator benchmark (timings on a shared 2-core machine: noisy; best of "
          f"{R}; ratios from the same run)")
    print(f"  python-control interconnect PISMC          {t_ic:8.3f} s")
    print(f"  python-control monolithic PISMC            {t_mono:8.3f} s")
    print(f"  {'':42s} " + "".join(f"{b:>12s}" for b in names))

    def row(label, key, fmt="{:12.3f}"):
        print(f"  {label:42s} " + "".join(fmt.format(per[b][key]) for b in names))

    row("first use in this process (s)", "first_use_in_process_s")
    row("one 10 s run, h = 1 ms, FOSMC + obs (s)", "single_fosmc_obs_s")
    row("  ratio: interconnect / FOSMC + obs", "ratio_fosmc_obs_vs_interconnect", "{:11.1f}x")
    row("  ratio: monolithic / FOSMC + obs", "ratio_fosmc_obs_vs_monolithic", "{:11.1f}x")
    row("one 10 s run, h = 1 ms, PISMC (s)", "single_pismc_s")
    row("  ratio: interconnect / PISMC", "ratio_pismc_vs_interconnect", "{:11.1f}x")
    row("  ratio: monolithic / PISMC", "ratio_pismc_vs_monolithic", "{:11.1f}x")
    row("4 x 3 comparison, B = 12 (s)", "compare_4x3_s")
    row("4 x 3 comparison with ride quality (s)", "compare_4x3_with_ride_s")
    row(f"batch of {B} FOSMC + obs (s)", "batch_fosmc_obs_s")
    row("  runs per second", "batch_runs_per_s", "{:12.0f}")
    row("  x the single-run rate", "batch_speedup_vs_single", "{:11.1f}x")
    row("  diverged", "batch_diverged", "{:12d}")
    row("PISMC RMSE, ours (m/s)", "rmse_pismc", "{:12.4g}")
    print(f"  PISMC RMSE, baseline at constant k (m/s)   {out['rmse_pismc_baseline']:.4g} "
          f"(interconnect {out['rmse_pismc_baseline_interconnect']:.4g})")
    if "fosmc_obs_v_sheave_max_rel_diff" in out:
        print(f"  FOSMC + obs v_sheave, numba vs numpy       max|dv|/max|v| = "
              f"{out['fosmc_obs_v_sheave_max_rel_diff']:.2e} "
              f"(max|dv| = {out['fosmc_obs_v_sheave_max_abs_diff']:.2e} m/s)")
        print(f"  numba / numpy speed-up, single FOSMC+obs   "
              f"{out['numba_speedup_single_fosmc_obs']:.1f}x")
    if "startup" in out:
        s = out["startup"]
        c, w = s["cold_compile"], s["warm_start"]
        print(f"  numba one-off costs, fresh processes ({s['short_run']}):")
        print(f"    cold compile (empty NUMBA_CACHE_DIR)     {c['start_to_result_s']:8.2f} s "
              f"start to result (import {c['import_s']:.2f} s, simulate {c['simulate_s']:.2f} s;"
              f" {c['cache_misses']} compiled, {c['cache_hits']} loaded; "
              f"{c['cache_files_written_to_tmpdir']} cache files in the temporary directory"
              f"{'' if c['used_tmpdir_only'] else ', BUT THE PACKAGE CACHE WAS USED'})")
        for b in ("numba", "numpy"):
            r = w[b]
            print(f"    warm start, backend {b:5s}               {r['start_to_result_s']:8.2f} s "
                  f"start to result (import {r['import_s']:.2f} s, "
                  f"simulate {r['simulate_s']:.2f} s"
                  + (f"; {r['cache_hits']} loaded, {r['cache_misses']} compiled)"
                     if "cache_hits" in r else ")"))
        if not w["numba_loaded_from_cache"]:
            print("    (the numba warm start compiled: the cache was stale, not a warm start)")
        print(f"    warm start, numba - numpy                {w['numba_minus_numpy_s']:+8.2f} s")
    for name, ok in out["targets"].items():
        d = out["targets_detail"][name]
        val = f"{d['ratio']:.1f}x" if "ratio" in d else f"{d['s']:.2f} s"
        print(f"  target {name:34s} {'met' if ok else 'NOT met':8s} ({d['backend']}, {val})")


if __name__ == "__main__":
    sys.exit(main())
