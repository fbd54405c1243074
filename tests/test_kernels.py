"""The per-run compiled kernels (``_kernels.py``): a batch equals its runs one by one, the
block classes reproduce the simulator, the observer sees the applied torque, divergence,
the deprecated backend switches, ``NUMBA_DISABLE_JIT=1``, and a user's own controller.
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

import elevator_analysis._kernels as _kernels
from elevator_analysis.cli import main
from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.observer import FASMO
from elevator_analysis.controllers.speed import CONTROLLER_NAMES
from elevator_analysis.errors import SimulationDivergedError
from elevator_analysis.model.plant import SampledPlant
from elevator_analysis.simulation.cases import Case, Disturbance, Noise
from elevator_analysis.simulation.results import LOOP_SIGNALS, SIGNALS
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
@pytest.mark.parametrize("per_run", [False, True], ids=["shared-gains", "per-run-gains"])
@pytest.mark.parametrize("kind", ["plain", "noise", "disturbance", "both"])
@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_batch_equals_single_runs_bit_for_bit(name, kind, per_run):
    # each run has its own records and one prange iteration, so no tolerance at all
    cases = _variant(kind)
    field, values = _per_run_gains(name)
    kw = {field: values} if per_run else {}
    batch = simulate_batch(cases, controller(name, **kw), ride=False)
    for i, c in enumerate(cases):
        one = {field: float(values[i])} if per_run else {}
        single = simulate(c, controller(name, **one), ride=False)
        for sig in LOGGED:
            assert np.array_equal(getattr(batch[i], sig), getattr(single, sig)), (i, sig)
        for key, value in single.metrics.items():
            assert np.array_equal(batch[i].metrics[key], value, equal_nan=True), (i, key)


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
    if name == "pi":
        ctrl.weighed_payload = c.params.payload
    ctrl.reset(1, H)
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


def test_the_loop_logs_the_loop_signals_of_the_one_signal_list():
    assert _kernels.LOGGED == LOOP_SIGNALS
    assert [s.name for s in SIGNALS if s.source == "loop"] == list(LOOP_SIGNALS)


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


# ------------------------------------------------------------ 4. deprecated switches
def test_backend_keyword_is_accepted_with_a_deprecation_warning():
    ref = simulate(case(duration=0.1), controller("pismc"), ride=False)
    for name in ("numpy", "numba", "auto"):
        with pytest.warns(DeprecationWarning, match="backend"):
            r = simulate(case(duration=0.1), controller("pismc"), ride=False, backend=name)
        assert np.array_equal(r.torque, ref.torque) and r.backend == "numba"


def test_backend_environment_variable_is_ignored_with_a_deprecation_warning(monkeypatch):
    ref = simulate(case(duration=0.1), controller("pi"), ride=False)
    monkeypatch.setenv("ELEVATOR_ANALYSIS_BACKEND", "numpy")
    with pytest.warns(DeprecationWarning, match="ELEVATOR_ANALYSIS_BACKEND"):
        r = simulate(case(duration=0.1), controller("pi"), ride=False)
    assert np.array_equal(r.torque, ref.torque)


def test_cli_backend_flag_is_accepted_with_one_note(capsys, monkeypatch):
    monkeypatch.setenv("ELEVATOR_ANALYSIS_BACKEND", "fortran")      # ignored too
    code = main(["simulate", "--case", "1", "--controller", "pismc", "--h", "0.005",
                 "--backend", "numpy", "--json"])
    out, err = capsys.readouterr()
    assert code == 0 and json.loads(out)["backend"] == "numba"
    assert err.count("deprecated") == 1 and "Traceback" not in err


# ------------------------------------------------------------ 5. plain Python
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


# ------------------------------------------------------------ 6. a user's controller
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
