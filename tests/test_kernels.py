"""The per-run compiled kernels (``_kernels/``): a batch equals its runs one by one, the
block classes reproduce the simulator, the observer sees the applied torque, divergence,
``NUMBA_DISABLE_JIT=1``, and a user's own controller.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from test_simulate import unstable_observer_controller  # tests/ is on sys.path

from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.observer import FASMO
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.errors import SimulationDivergedError
from elevator_analysis.model.plant import SampledPlant
from elevator_analysis.simulation.cases import Case, Disturbance, Noise
from elevator_analysis.simulation.simulator import ControllerGroup, simulate, simulate_batch

ROOT = Path(__file__).resolve().parents[1]
H = 2e-3
LOGGED = ("v_sheave", "v_meas", "torque", "d_hat", "s", "d_true", "v_car", "a_car")


def case(payload=325.0, duration=1.0, **kw):
    return Case(f"p{payload:g}", payload=payload, profile="comfort", h=kw.pop("h", H),
                duration=duration, **kw)


def _variant(kind):
    """Three cases of one batch: plain, noisy, disturbed, with three payloads."""
    cs = [case(0.0), case(650.0), case(1300.0)]
    if kind in ("noise", "both"):
        cs = [dataclasses.replace(c, noise=Noise(std=1e-3, seed=i)) for i, c in enumerate(cs)]
    if kind in ("disturbance", "both"):
        cs = [dataclasses.replace(c, disturbance=Disturbance("step", 200.0 * (i + 1),
                                                             start=0.3))
              for i, c in enumerate(cs)]
    return cs


def _per_run_gains(name):
    """Gains that differ from run to run (a (3,) array for one field of each law)."""
    field = {"pi": "proportional_gain"}.get(name, "switching_gain")
    base = getattr(controller(name).gains, field)
    return field, np.array([0.8, 1.0, 1.25]) * base


# ------------------------------------------------------------ 1. batch = runs one by one
# One parametrised test for every level that batches runs: the simulator (every controller,
# plain/noisy/disturbed, shared or per-run gains, and a user's Python controller), the block
# classes' step(), the fractional operators, a sweep chunk and the tuner's per-run gains.
# Each run has its own records (one prange iteration, elementwise ufuncs, per-column
# reductions), so a batch equals its runs one by one bit for bit: no tolerance at all.
# Each batcher returns (batched, singles): per run, a dict of the outputs compared.


def _simulator(name, kind, per_run):
    cases = _variant(kind)
    field, values = _per_run_gains(name)
    kw = {field: values} if per_run else {}
    batch = simulate_batch(cases, controller(name, **kw), ride=False)
    singles = [simulate(c, controller(name, **({field: float(values[i])} if per_run else {})),
                        ride=False) for i, c in enumerate(cases)]

    def outputs(r):
        return {**{s: getattr(r, s) for s in LOGGED}, **r.metrics}
    return [outputs(batch[i]) for i in range(len(cases))], [outputs(s) for s in singles]


def _python_controller():
    from test_simulate import StandInPI, short_case

    cases = [short_case(0.0), short_case(1300.0),
             Case("fast", 650.0, "fast", h=2e-3, duration=4.0,
                  disturbance=Disturbance("step", 150.0, start=1.0), noise=Noise(0.002, 3))]
    batch = simulate_batch(cases, StandInPI())
    singles = [simulate(c, StandInPI()) for c in cases]

    def outputs(r):
        return {**{s: getattr(r, s) for s in LOGGED}, **r.metrics}
    return [outputs(batch[i]) for i in range(len(cases))], [outputs(s) for s in singles]


def _inputs(n_steps, runs, seed=7):
    """Seeded (v_ref, a_ref, v_meas) sequences for driving a controller block open loop."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_steps) * 1e-3
    v_ref = np.outer(np.sin(t), np.linspace(0.5, 1.5, runs))
    a_ref = np.outer(np.cos(t), np.linspace(0.5, 1.5, runs))
    return t, v_ref, a_ref, v_ref + rng.normal(0.0, 0.01, (n_steps, runs))


def _controller_block(name):
    field, values = _per_run_gains(name)
    t, v_ref, a_ref, v_meas = _inputs(300, values.size)
    batched = controller(name, **{field: values})
    batched.reset(values.size, 1e-3)
    singles = [controller(name, **{field: float(v)}) for v in values]
    for c in singles:
        c.reset(1, 1e-3)
    out_b = [dict() for _ in values]
    out_s = [dict() for _ in values]
    for k in range(t.size):
        u = batched.step(t[k], v_ref[k], a_ref[k], v_meas[k])
        for i, c in enumerate(singles):
            u1 = c.step(t[k], v_ref[k, i:i + 1], a_ref[k, i:i + 1], v_meas[k, i:i + 1])
            out_b[i][f"u[{k}]"] = u[i]
            out_s[i][f"u[{k}]"] = u1[0]
            for key in ("s", "d_hat", "torque_unsat"):
                out_b[i][f"{key}[{k}]"] = batched.last[key][i]
                out_s[i][f"{key}[{k}]"] = c.last[key][0]
    return out_b, out_s


def _observer_block():
    from elevator_analysis.controllers.observer import ObserverGains
    from elevator_analysis.model.params import ElevatorParams

    p, h = ElevatorParams(), 1e-3
    lin, rate = np.array([20.0, 39.86, 80.0]), np.array([1.0, 7.972, 20.0])
    batched = FASMO(ObserverGains(estimate_linear_gain=lin, adaptation_rate=rate), design=p)
    batched.reset(3, h, v0=np.zeros(3))
    singles = [FASMO(ObserverGains(estimate_linear_gain=float(a), adaptation_rate=float(b)),
                     design=p) for a, b in zip(lin, rate, strict=True)]
    for o in singles:
        o.reset(1, h, v0=np.zeros(1))
    rng = np.random.default_rng(7)
    a, b = p.viscous_friction / p.sheave_inertia, p.control_gain
    v = np.zeros(3)
    out_b, out_s = [[] for _ in range(3)], [[] for _ in range(3)]
    for _ in range(400):
        u = rng.normal(0.0, 300.0, 3)
        v = v + h * (-a * v + b * u + np.array([1.0, -2.0, 20.0]))
        d_hat = batched.step(v, u)
        for i, o in enumerate(singles):
            out_b[i].append(d_hat[i])
            out_s[i].append(o.step(v[i:i + 1], u[i:i + 1])[0])
    return [{"d_hat": np.array(x)} for x in out_b], [{"d_hat": np.array(x)} for x in out_s]


def _streaming_operator(method):
    from elevator_analysis.fractional.operators import FractionalOperator

    x = np.random.default_rng(20261214).standard_normal((600, 5))
    out_b, out_s = [{} for _ in range(5)], [{} for _ in range(5)]
    for order in (-0.6, 0.4):
        yb = FractionalOperator(order, 1e-3, method, memory=0.2).run(x)
        assert yb.shape == x.shape
        for j in range(5):
            out_b[j][order] = yb[:, j]
            out_s[j][order] = FractionalOperator(order, 1e-3, method, memory=0.2).run(x[:, j])
    return out_b, out_s


def _offline_operator(method):
    from elevator_analysis.fractional.operators import derivative, integral

    x = np.random.default_rng(20261214).standard_normal((700, 4))
    out_b, out_s = [{} for _ in range(4)], [{} for _ in range(4)]
    for op, order in ((integral, 0.6), (derivative, 0.35)):
        yb = op(x, 1e-3, order, method)
        assert yb.shape == x.shape
        for j in range(4):
            out_b[j][op.__name__] = yb[:, j]
            out_s[j][op.__name__] = op(x[:, j], 1e-3, order, method)
    return out_b, out_s


def _sweep_chunk(name):
    from elevator_analysis.robustness.sweep import SweepSpec, evaluate_chunk

    spec = SweepSpec(duration=1.5, h=2e-3, seed=5, chunk_size=3)
    batch = evaluate_chunk(spec, name, [0, 1, 2, 3])       # the draws and metrics of a row
    return batch, [evaluate_chunk(spec, name, [i])[0] for i in range(4)]


def _tuning_gain_sets():
    from elevator_analysis.robustness.tuning import evaluate_gains, training_cases

    cases = training_cases(h=2e-3, duration=1.0)
    sets = [{"switching_gain": 5.0, "reaching_gain": 100.0},
            {"switching_gain": 20.0, "reaching_gain": 400.0}]
    together = evaluate_gains("fosmc-obs", sets, cases)
    alone = [evaluate_gains("fosmc-obs", [s], cases)[0] for s in sets]
    assert together[0][0]["rmse"] != together[1][0]["rmse"]      # the gains mattered

    def flat(rows):
        return {f"{j}:{k}": v for j, row in enumerate(rows) for k, v in row.items()}
    return [flat(r) for r in together], [flat(r) for r in alone]


def _batchers():
    from elevator_analysis.fractional.operators import OFFLINE_METHODS
    from elevator_analysis.robustness.sweep import CONTROLLERS

    out = {}
    for name in CONTROLLER_NAMES:
        for kind in ("plain", "noise", "disturbance", "both"):
            for per_run in (False, True):
                gains = "per-run-gains" if per_run else "shared-gains"
                out[f"simulate-{name}-{kind}-{gains}"] = (_simulator, (name, kind, per_run))
        out[f"block-{name}"] = (_controller_block, (name,))
    out["simulate-python-controller"] = (_python_controller, ())
    out["block-FASMO"] = (_observer_block, ())
    for method in ("soe", "full", "short"):
        out[f"streaming-{method}"] = (_streaming_operator, (method,))
    for method in sorted(OFFLINE_METHODS):
        out[f"offline-{method}"] = (_offline_operator, (method,))
    for name in CONTROLLERS:
        out[f"sweep-chunk-{name}"] = (_sweep_chunk, (name,))
    out["tuning-gain-sets"] = (_tuning_gain_sets, ())
    return out


BATCHERS = _batchers()


@pytest.mark.parametrize("level", list(BATCHERS))
def test_batch_equals_single_runs_bit_for_bit(level):
    fn, args = BATCHERS[level]
    batched, singles = fn(*args)
    assert len(batched) == len(singles) >= 2
    for i, (b, s) in enumerate(zip(batched, singles, strict=True)):
        assert b.keys() == s.keys() and len(s) > 0, i
        for key in s:
            x, y = np.asarray(b[key]), np.asarray(s[key])
            nan_ok = x.dtype.kind in "fc" and y.dtype.kind in "fc"   # NaN of a diverged run
            assert np.array_equal(x, y, equal_nan=nan_ok), (level, i, key)


def test_batches_cover_every_batching_level():
    """Guard against a silently empty parametrisation."""
    levels = {lvl.split("-")[0] for lvl in BATCHERS}
    assert levels == {"simulate", "block", "streaming", "offline", "sweep", "tuning"}
    assert sum(lvl.startswith("simulate-") for lvl in BATCHERS) == 8 * len(CONTROLLER_NAMES) + 1


def test_a_group_equals_its_members_alone_and_store_signals_changes_no_metric():
    cases = _variant("both")[:2] * 2
    group = ControllerGroup([(controller("fosmc-obs"), 2), (controller("pi"), 2)])
    res = simulate_batch(cases, group)
    lean = simulate_batch(cases, ControllerGroup([(controller("fosmc-obs"), 2),
                                                  (controller("pi"), 2)]),
                          store_signals=False)
    for i, name in enumerate(["fosmc-obs"] * 2 + ["pi"] * 2):
        alone = simulate(cases[i], controller(name))
        assert np.array_equal(res[i].torque, alone.torque)
        for key, value in alone.metrics.items():
            assert np.array_equal(res[i].metrics[key], value, equal_nan=True), key
            assert np.array_equal(lean[i].metrics[key], value, equal_nan=True), key


# ------------------------------------------------------------ 2. blocks = simulator
@pytest.mark.parametrize("name", ["fosmc-obs", "pismc-obs", "pi"])
def test_block_classes_by_hand_reproduce_the_simulator(name):
    # measurement, controller step, drive saturation and plant step written out with the
    # public block classes: the same kernels in the same order, so the same bits
    c = dataclasses.replace(case(325.0, 0.6), noise=Noise(std=1e-3, seed=1),
                            disturbance=Disturbance("step", 300.0, start=0.3))
    ref = simulate(c, controller(name), ride=False)
    t, n = c.times, c.n_samples
    pos = c.profile.position(t)
    plant = SampledPlant([c.params], H, [[pos.min(), pos.max()]])
    plant.reset()
    ctrl = controller(name)
    ctrl.reset(1, H, cases=[c])           # the PI weighs its case's payload
    noise, ext, limit = c.noise.sample(n), c.disturbance.torque(t), c.params.torque_limit
    torque = np.empty(n)
    for k in range(n):
        v = plant.z[:, 5] * plant.radius + noise[k]
        u = ctrl.step(t[k], ref.v_ref[k:k + 1], ref.a_ref[k:k + 1], v)
        u = np.maximum(np.minimum(u, limit), -limit)
        torque[k] = u[0]
        plant.step(u, ext[k:k + 1])
    assert np.array_equal(torque, ref.torque)
    assert ctrl.last["s"][0] == ref.s[-1]


def test_the_observer_is_fed_the_torque_the_drive_applied():
    # a drive weaker than the design: the controller's torque (±8000) and the applied one
    # (±1500) differ at brake release of a full car; an observer stepped offline on the
    # logged measurement and *applied* torque reproduces the simulator's estimate exactly
    c = case(1300.0, 0.5)
    c = dataclasses.replace(c, params=dataclasses.replace(c.params, torque_limit=1500.0))
    r = simulate(c, controller("fosmc-obs"), ride=False)
    assert np.max(np.abs(r.torque)) == 1500.0
    obs = FASMO(controller("fosmc-obs").observer.gains)
    obs.reset(1, H)
    d = [obs.step(r.v_meas[0:1], np.zeros(1))[0]]
    for k in range(1, r.t.size):
        d.append(obs.step(r.v_meas[k:k + 1], r.torque[k - 1:k])[0])
    assert np.array_equal(np.array(d), r.d_hat)


# ------------------------------------------------------------ 3. divergence
def test_divergence_says_which_run_when_and_why():
    with pytest.raises(SimulationDivergedError, match=r"case 'p325', controller 'fosmc-obs'.*"
                       r"at t = 0\.\d+ s.*unstable at h = 2 ms") as err:
        simulate(case(), unstable_observer_controller())
    assert 0.0 < err.value.time < 0.1


def test_mark_mode_marks_only_the_diverged_run():
    cases = [case(0.0), case(325.0), case(1300.0)]
    group = ControllerGroup([(controller("pismc"), 1), (unstable_observer_controller(), 1),
                             (controller("pi"), 1)])
    out = simulate_batch(cases, group, on_divergence="mark", ride=False)
    assert out.failures == [1] and "run 1 (case 'p325'" in out.messages[1]
    k = int(round(out.divergence_times[1] / H))
    assert np.isnan(out[1].metrics["rmse"]) and np.all(np.isnan(out[1].torque[k:]))
    assert np.all(np.isfinite(out[1].torque[:k]))
    assert np.isfinite(out[0].metrics["rmse"]) and np.isfinite(out[2].metrics["rmse"])


# ------------------------------------------------------------ 4. plain Python
def test_numba_disable_jit_runs_the_same_source_as_python():
    # the same laws interpreted: math's tanh/log/pow against numba's libm calls may differ
    # by an ulp per call; over 100 samples the loop amplifies it at most by its gains
    # (measured 0 here), so 1e-9 relative is round-off, far below any change of a law
    code = ("import json, sys; from elevator_analysis.simulation.cases import Case;"
            "from elevator_analysis.controllers.factory import controller;"
            "from elevator_analysis.simulation.simulator import simulate;"
            "r = simulate(Case('x', payload=325.0, h=2e-3, duration=0.2),"
            " controller('fosmc-obs'), ride=False);"
            "import numba; print(json.dumps([numba.config.DISABLE_JIT, r.torque.tolist()]))")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(ROOT))
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    disabled, torque = json.loads(p.stdout)
    assert disabled
    ref = simulate(Case("x", payload=325.0, h=2e-3, duration=0.2), controller("fosmc-obs"),
                   ride=False).torque
    assert np.max(np.abs(np.array(torque) - ref)) <= 1e-9 * np.max(np.abs(ref))


# ------------------------------------------------------------ 5. a user's controller
class ReadmeController:
    """Written from the README's "A controller of your own" section alone."""

    def reset(self, batch_size, h):
        self.h = h

    def step(self, t, v_ref, a_ref, v_meas):
        return 2000.0 * (v_ref - v_meas) + 400.0 * a_ref


def test_a_minimal_user_controller_from_the_readme_runs():
    text = (ROOT / "README.md").read_text()
    assert "def reset(self, batch_size, h)" in text and "def step(self, t, v_ref, a_ref, " \
        "v_meas)" in text
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = simulate(case(), ReadmeController())
        batch = simulate_batch([case(0.0), case(650.0)],
                               ControllerGroup([(ReadmeController(), 1),
                                                (controller("fosmc-obs"), 1)]), ride=False)
    assert r.controller == "ReadmeController" and not r.diverged
    assert np.isfinite(r.metrics["rmse"]) and np.all(r.d_hat == 0.0)
    alone = simulate(case(650.0), controller("fosmc-obs"), ride=False)
    assert np.array_equal(batch[1].torque, alone.torque)   # the compiled member: same bits


def test_a_sweep_after_a_parallel_batch_in_the_same_process_still_runs():
    # a fork after numba's (GNU OpenMP) thread pool has started aborts the child: the
    # sweep's local pool then uses forkserver workers (seen as a BrokenProcessPool before)
    from numba.np.ufunc import parallel

    from elevator_analysis.robustness.sweep import SweepSpec, run_sweep

    simulate_batch([case(0.0, 0.1), case(650.0, 0.1)], controller("pi"), ride=False)
    assert parallel._is_initialized
    res = run_sweep(4, SweepSpec(controllers=("fosmc-obs",), duration=0.2, h=2e-3,
                                 chunk_size=2), workers=2)
    assert len(res.rows) == 4


def test_one_run_leaves_the_thread_pool_unstarted_so_the_process_can_fork():
    # a sweep forks its workers (and its fork server forks them after its warm-up run)
    # only while numba's GNU OpenMP pool is not running: a single run, with its plant
    # tables and ride quality, must not start it
    code = ("from numba.np.ufunc import parallel\n"
            "from elevator_analysis.controllers.factory import controller\n"
            "from elevator_analysis.simulation.cases import paper_cases\n"
            "from elevator_analysis.simulation.loop import simulate, warm_up\n"
            "warm_up()\n"
            "simulate(paper_cases(h=2e-3, duration=2.0)[4], controller('fosmc-obs'))\n"
            "print(parallel._is_initialized)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, check=True)
    assert out.stdout.strip() == "False"
