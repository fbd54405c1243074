"""The two backends of the closed-loop laws (numpy and numba): agreement, batch = single runs
within each backend, block classes = simulator, backend selection errors, divergence, and
the state the compiled loop leaves in the controller's own arrays.

Every numba run goes through ``simulate`` / ``simulate_batch`` / ``compare``, which normalise
the argument types, so no new compiled signatures are created here (the first numba use on
a machine compiles the loop once, ~30 s; later sessions load it from the disk cache).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_simulate import StandInPI, unstable_observer_controller  # tests/ is on sys.path

from elevator_analysis import backend as backend_mod
from elevator_analysis._kernel_state import LAW_S, LAW_U
from elevator_analysis.cases import Case, Disturbance, Noise, paper_cases
from elevator_analysis.controllers import FOSMC, controller
from elevator_analysis.errors import SimulationDivergedError
from elevator_analysis.observer import FASMO
from elevator_analysis.plant import SampledPlant
from elevator_analysis.simulator import ControllerGroup, compare, simulate, simulate_batch

H = 2e-3
SIGNALS = ("v_sheave", "torque", "d_hat", "s")

# Signals, numba vs numpy: max|a − b| <= SIGNAL_RTOL · max|b| per signal. numba's tanh, log
# and pow differ from numpy's by an ulp or so (~1e-16 relative per call, ~1e-12 after the
# loop's few hundred ops per sample); the closed loop then amplifies the difference (with a
# boundary layer the switching term is a gain k4/φ = 1/h on s). Measured over these 4 s
# runs at h = 2 ms: ≤ 7.6e-10 (FOSMC + FASMO torque with φ = k4·h), ≤ 2.1e-11 for the sgn
# laws and all variants below; the commit reports ≤ 1.4e-9 over 10 s. 1e-7 leaves ~100×
# margin and is still 4 orders below any change of the law itself (≥ 1e-3).
SIGNAL_RTOL = 1e-7
# Metrics of the paper's sgn laws (compare): measured ≤ 9.4e-13 relative (mae, rmse,
# peak_torque) over 4 s at h = 5 ms. A sign flip of sgn(s) would need |s| within round-off
# (~1e-12 of its chatter scale) of 0 at some sample; none occurs in these deterministic
# runs, and the metrics are averages over ~800 samples, so a rare flip would move them far
# less than the signal at that sample. 1e-6: loose against round-off, tight against a law
# change.
METRIC_RTOL = 1e-6


@pytest.fixture
def numba():
    return pytest.importorskip("numba")


@pytest.fixture(params=["numpy", "numba"])
def backend(request):
    if request.param == "numba":
        pytest.importorskip("numba")
    return request.param


def case(payload=325.0, duration=4.0, **kw):
    return Case(f"p{payload:g}", payload=payload, profile="comfort", h=kw.pop("h", H),
                duration=duration, **kw)


def rel(a, b):
    """max|a − b| relative to max|b| (absolute when b is all zeros)."""
    scale = np.max(np.abs(b))
    return float(np.max(np.abs(a - b)) / (scale if scale > 0 else 1.0))


def both(c, make, **kw):
    """``simulate`` of ``c`` with a fresh ``make()`` on numpy and on numba."""
    return (simulate(c, make(), backend="numpy", ride=False, **kw),
            simulate(c, make(), backend="numba", ride=False, **kw))


def assert_signals_agree(a, b, rtol=SIGNAL_RTOL, what=""):
    for name in SIGNALS:
        x, y = getattr(b, name), getattr(a, name)
        assert np.all(np.isfinite(x)) and np.all(np.isfinite(y)), (what, name)
        assert rel(x, y) <= rtol, (what, name, rel(x, y))


# ------------------------------------------------------------------ 1. numba vs numpy
@pytest.mark.parametrize("name", ["fosmc-obs", "fosmc", "pismc"])
def test_continuous_laws_agree_to_round_off(numba, name):
    k4 = controller(name).gains.switching_gain
    a, b = both(case(), lambda: controller(name, boundary_layer=k4 * H))
    assert_signals_agree(a, b, what=name)


def test_paper_cases_metrics_agree(numba):
    cases = paper_cases(h=5e-3, duration=4.0)
    ra = compare(cases, backend="numpy", ride=False)
    rb = compare(cases, backend="numba", ride=False)
    assert list(ra) == list(rb)
    for key in ra:
        for m in ("mae", "rmse", "peak_torque"):
            x, y = rb[key].metrics[m], ra[key].metrics[m]
            assert np.isfinite(y) and abs(x - y) <= METRIC_RTOL * abs(y), (key, m, x, y)
        assert rb[key].diverged == ra[key].diverged is False


def _observer_gains():
    return controller("fosmc-obs").observer.gains


VARIANTS = {
    # FOSMC with D^{1−α0} from its own SOE operator (with and without observer)
    "operator": lambda: FOSMC(controller("fosmc").gains, derivative="operator"),
    "operator-obs": lambda: FOSMC(controller("fosmc-obs").gains,
                                  observer=FASMO(_observer_gains()), derivative="operator"),
    # FASMO explicit Euler with the auxiliary error loop (stable at 2 ms with 325 kg)
    "explicit-aux": lambda: FOSMC(controller("fosmc-obs").gains,
                                  observer=FASMO(_observer_gains(), scheme="explicit",
                                                 auxiliary=True)),
    "pismc": lambda: controller("pismc"),
}
CASE_VARIANTS = {
    "clean": case(),
    "noise": dataclasses.replace(case(), noise=Noise(std=1e-3, seed=1)),
    "external": dataclasses.replace(case(), disturbance=Disturbance("step", 300.0, start=1.0)),
}


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("which", list(CASE_VARIANTS))
def test_variants_noise_and_external_torque_agree(numba, variant, which):
    make = VARIANTS[variant]
    ca, cb = make(), make()
    c = CASE_VARIANTS[which]
    a = simulate(c, ca, backend="numpy", ride=False)
    b = simulate(c, cb, backend="numba", ride=False)
    assert not a.diverged and not b.diverged
    assert_signals_agree(a, b, what=(variant, which))     # tolerance: see SIGNAL_RTOL
    if which == "noise":            # the same seeded noise enters both measurements
        assert rel(b.v_meas, a.v_meas) <= SIGNAL_RTOL
        assert not np.array_equal(a.v_meas, a.v_sheave)
    if variant == "explicit-aux":   # the auxiliary error e_o, state left in the observer
        assert rel(cb.observer.error, ca.observer.error) <= SIGNAL_RTOL
        assert rel(cb.observer.adaptive_gain, ca.observer.adaptive_gain) <= SIGNAL_RTOL


# ------------------------------------------------------------------ 2. batch = runs alone
@pytest.mark.parametrize("name", ["fosmc-obs", "pismc"])
def test_batch_equals_single_runs_bit_for_bit(backend, name):
    # elementwise laws and per-run reductions in a fixed order: a run's numbers do not
    # depend on its neighbours, on either backend
    cases = [case(0.0, 3.0), case(325.0, 3.0), case(1300.0, 3.0)]
    batch = simulate_batch(cases, controller(name), backend=backend, ride=False)
    for i, c in enumerate(cases):
        single = simulate(c, controller(name), backend=backend, ride=False)
        for sig in SIGNALS + ("v_car", "a_car"):
            assert np.array_equal(getattr(batch[i], sig), getattr(single, sig)), (i, sig)
        for m, v in single.metrics.items():
            assert batch[i].metrics[m] == v or (np.isnan(v) and np.isnan(batch[i].metrics[m]))


def _per_run_exponent_batch(backend, lows, highs):
    cases = [case(325.0, 2.0), case(0.0, 2.0), case(1300.0, 2.0)]
    batch = simulate_batch(cases, controller("fosmc-obs", low_power_exponent=np.array(lows),
                                             estimate_high_exponent=np.array(highs)),
                           backend=backend, ride=False)
    for i, c in enumerate(cases):
        single = simulate(c, controller("fosmc-obs", low_power_exponent=lows[i],
                                        estimate_high_exponent=highs[i]),
                          backend=backend, ride=False)
        for sig in SIGNALS:
            assert np.array_equal(getattr(batch[i], sig), getattr(single, sig)), (i, sig)


def test_batch_with_per_run_exponents_equals_single_runs(backend):
    # exponents that differ per run take the array path of ``power`` (p_uniform = NaN), a
    # single run the scalar path; away from numpy's special exponents both are pow()
    _per_run_exponent_batch(backend, [0.55, 0.6, 0.7], [1.9, 2.1, 2.2])


@pytest.mark.parametrize("be", ["numpy", "numba"])
def test_batch_with_per_run_default_exponents_equals_single_runs(be):
    if be == "numba":
        pytest.importorskip("numba")
    # the designed exponents (0.5, 2.0) of run 0 next to swept ones: ``power`` takes 0.5 as
    # sqrt and 2 as x·x per run whether the batch's exponents are uniform or not (numpy
    # turns a scalar ** 0.5 into sqrt, which rounds differently from pow)
    _per_run_exponent_batch(be, [0.5, 0.6, 0.7], [2.0, 2.1, 2.2])


def test_compare_group_equals_each_run_alone(backend):
    cases = {1: case(0.0, 2.0), 4: dataclasses.replace(
        case(1300.0, 2.0), disturbance=Disturbance("step", 300.0, start=1.0))}
    res = compare(cases, backend=backend, ride=False)
    for (key, name), r in res.items():
        alone = simulate(cases[key], controller(name), backend=backend, ride=False)
        for sig in SIGNALS:
            assert np.array_equal(getattr(r, sig), getattr(alone, sig)), (key, name, sig)
        assert r.metrics["rmse"] == alone.metrics["rmse"]
        assert r.metrics["peak_torque"] == alone.metrics["peak_torque"]


def test_mixed_group_agrees_across_backends_and_equals_members_alone(numba):
    # FASMO explicit + auxiliary, FOSMC with the operator derivative and PISMC side by side
    # in one compiled loop (one typed list of parts of different shapes)
    cases = [case(325.0, 2.0), case(0.0, 2.0), case(1300.0, 2.0)]
    makers = [VARIANTS["explicit-aux"], VARIANTS["operator"], VARIANTS["pismc"]]

    def group():
        return ControllerGroup([(m(), 1) for m in makers])

    a = simulate_batch(cases, group(), backend="numpy", ride=False)
    b = simulate_batch(cases, group(), backend="numba", ride=False)
    for i, (c, make) in enumerate(zip(cases, makers, strict=True)):
        assert_signals_agree(a[i], b[i], what=i)              # tolerance: see SIGNAL_RTOL
        alone = simulate(c, make(), backend="numba", ride=False)
        for sig in SIGNALS:
            assert np.array_equal(getattr(b[i], sig), getattr(alone, sig)), (i, sig)


# ------------------------------------------------------------------ 3. blocks = simulator
@pytest.mark.parametrize("name, disturbed", [("fosmc-obs", False), ("fosmc-obs", True),
                                             ("pismc", False)])
def test_block_step_by_hand_reproduces_the_numpy_simulator(name, disturbed):
    # the simulator's sample (measure, control, drive limit, ZOH plant) written out with
    # the block classes' own step(): the same law functions in the same order, so the
    # same numbers bit for bit (no tolerance)
    c = case(325.0, 0.6)                                    # 301 samples
    if disturbed:
        c = dataclasses.replace(c, disturbance=Disturbance("step", 300.0, start=0.3),
                                noise=Noise(std=1e-3, seed=1))
    ref = simulate(c, controller(name), backend="numpy", ride=False)
    t, n = c.times, c.n_samples
    pos = c.profile.position(t)
    plant = SampledPlant([c.params], H, [[pos.min(), pos.max()]])
    plant.reset()
    ctrl = controller(name)
    ctrl.reset(1, H)
    noise = c.noise.sample(n) if c.noise is not None else np.zeros(n)
    ext = c.disturbance.torque(t) if c.disturbance is not None else None
    limit = c.params.torque_limit
    log = {k: np.empty(n) for k in SIGNALS}
    for k in range(n):
        v = plant.z[:, 5] * plant.radius
        log["v_sheave"][k] = v[0]
        if c.noise is not None:
            v = v + noise[k]
        u = ctrl.step(t[k], ref.v_ref[k:k + 1], ref.a_ref[k:k + 1], v)
        u = np.maximum(np.minimum(u, limit), -limit)
        log["torque"][k] = u[0]
        log["s"][k] = ctrl.last["s"][0]
        log["d_hat"][k] = ctrl.last["d_hat"][0]
        plant.step(u, None if ext is None else ext[k:k + 1])
    for sig in SIGNALS:
        assert np.array_equal(log[sig], getattr(ref, sig)), sig


# ------------------------------------------------------------------ 4. errors
def test_unknown_backend_name():
    with pytest.raises(ValueError, match=r"backend must be one of \['auto', 'numpy', "
                                         r"'numba'\], got 'cuda'"):
        simulate(case(duration=0.1), controller("pismc"), backend="cuda")
    with pytest.raises(ValueError, match="backend must be one of"):
        compare({1: case(duration=0.1)}, backend="gpu")


def test_bad_environment_variable_is_named(monkeypatch):
    monkeypatch.setenv(backend_mod.ENV_VAR, "fortran")
    with pytest.raises(ValueError, match=r"ELEVATOR_ANALYSIS_BACKEND must be one of .*"
                                         r"got 'fortran'"):
        simulate(case(duration=0.1), controller("pismc"))
    # an explicit argument overrides the environment
    assert not simulate(case(duration=0.1), controller("pismc"), backend="numpy").diverged


def test_environment_variable_sets_the_default(monkeypatch):
    monkeypatch.setenv(backend_mod.ENV_VAR, " NumPy ")     # stripped, case-insensitive
    assert backend_mod.resolve_backend() == "numpy"
    assert backend_mod.laws().__name__ == "elevator_analysis._laws"
    monkeypatch.setenv(backend_mod.ENV_VAR, "numba")
    # the env var's "numba" refuses a foreign controller, and the message names the variable
    with pytest.raises(ValueError, match="ELEVATOR_ANALYSIS_BACKEND 'numba'"):
        simulate(case(duration=0.1), StandInPI())


def test_numba_refuses_a_foreign_controller_auto_runs_it_on_numpy(monkeypatch):
    monkeypatch.delenv(backend_mod.ENV_VAR, raising=False)
    with pytest.raises(ValueError, match="StandInPI is not one of them: use backend 'numpy'"):
        simulate(case(duration=0.1), StandInPI(), backend="numba")
    group = ControllerGroup([(controller("pismc"), 1), (StandInPI(), 1)])
    with pytest.raises(ValueError, match="StandInPI"):
        simulate_batch([case(0.0, 0.1), case(325.0, 0.1)], group, backend="numba")
    c = case(duration=1.0)
    for b in ("auto", None):
        r = simulate(c, StandInPI(), backend=b)
        assert np.array_equal(r.torque, simulate(c, StandInPI(), backend="numpy").torque)


def test_numba_missing_says_how_to_install(monkeypatch):
    monkeypatch.delenv(backend_mod.ENV_VAR, raising=False)
    monkeypatch.setattr(backend_mod, "numba_available", lambda: False)
    with pytest.raises(ValueError, match=r"needs numba: pip install "
                                         r"\"elevator-analysis\[fast\]\""):
        simulate(case(duration=0.1), controller("pismc"), backend="numba")
    with pytest.raises(ValueError, match=r"elevator-analysis\[fast\]"):
        backend_mod.laws("numba")
    assert backend_mod.resolve_backend("auto") == "numpy"
    r = simulate(case(duration=0.5), controller("pismc"))          # auto falls back
    assert np.array_equal(r.torque, simulate(case(duration=0.5), controller("pismc"),
                                             backend="numpy").torque)


def test_auto_is_numba_when_installed(numba, monkeypatch):
    monkeypatch.delenv(backend_mod.ENV_VAR, raising=False)
    assert backend_mod.resolve_backend("auto") == "numba"
    assert backend_mod.resolve_backend(None) == "numba"
    assert backend_mod.resolve_backend("auto", foreign="StandInPI") == "numpy"
    assert backend_mod.laws("auto").__name__ == "elevator_analysis._laws_numba"


# ------------------------------------------------------------------ 5. divergence
def test_divergence_time_is_the_same_on_both_backends(numba):
    times, messages = [], []
    for b in ("numpy", "numba"):
        with pytest.raises(SimulationDivergedError) as err:
            simulate(case(duration=1.0), unstable_observer_controller(), backend=b)
        times.append(err.value.time)
        messages.append(str(err.value))
    assert times[0] is not None and 0.0 < times[0] < 0.1
    assert times[0] == times[1]
    assert messages[0] == messages[1]


def test_mark_mode_marks_the_same_runs_on_both_backends(numba):
    cases = [case(0.0, 1.0), case(325.0, 1.0), case(1300.0, 1.0)]

    def group():
        return ControllerGroup([(controller("pismc"), 1), (unstable_observer_controller(), 1),
                                (controller("fosmc-obs"), 1)])

    out = [simulate_batch(cases, group(), on_divergence="mark", backend=b, ride=False)
           for b in ("numpy", "numba")]
    assert out[0].failures == out[1].failures == [1]
    assert list(out[0].diverged) == list(out[1].diverged)
    assert out[0].divergence_times == out[1].divergence_times
    assert out[0].messages == out[1].messages
    for r in out:
        assert np.isnan(r[1].metrics["rmse"]) and np.isnan(r[1].torque[-1])
        assert np.isfinite(r[0].metrics["rmse"]) and np.isfinite(r[2].metrics["rmse"])
    for i in (0, 2):                                      # healthy runs: round-off only
        assert_signals_agree(out[0][i], out[1][i], what=i)


# ------------------------------------------------------------------ 6. shared state
def test_compiled_loop_updates_the_controllers_own_arrays(backend):
    c = case(duration=2.0)
    ctrl = controller("fosmc-obs")
    r = simulate(c, ctrl, backend=backend, ride=False)
    assert ctrl.observer.d_hat.shape == (1,)
    assert ctrl.observer.d_hat[0] == r.d_hat[-1]
    assert ctrl.kernel.state[LAW_S][0] == r.s[-1]
    assert ctrl.kernel.state[LAW_U][0] == r.torque[-1]         # the drive limit is not reached
    # and in a group: each member's arrays hold its own runs' last samples
    ctrls = {n: controller(n) for n in ("fosmc-obs", "pismc")}
    cases = {1: case(0.0, 2.0), 2: case(1300.0, 2.0)}
    res = compare(cases, controllers=ctrls, backend=backend, ride=False)
    for j, key in enumerate(cases):
        assert ctrls["fosmc-obs"].observer.d_hat[j] == res[(key, "fosmc-obs")].d_hat[-1]
        assert ctrls["pismc"].kernel.state[LAW_U][j] == res[(key, "pismc")].torque[-1]
        assert ctrls["pismc"].kernel.state[LAW_S][j] == res[(key, "pismc")].s[-1]


# ------------------------------------------------------------------ 7. command line
def _cli_json(capsys, argv):
    import json

    from elevator_analysis.cli import main

    code = main(argv)
    out = capsys.readouterr()
    return code, (json.loads(out.out) if code == 0 else None), out.err


@pytest.mark.parametrize("name", ["numpy", "numba"])
def test_cli_backend_flag_is_used_and_reported(capsys, monkeypatch, name):
    if name == "numba":
        pytest.importorskip("numba")
    monkeypatch.delenv(backend_mod.ENV_VAR, raising=False)
    code, doc, _ = _cli_json(capsys, ["simulate", "--case", "1", "--controller", "pismc",
                                      "--h", "0.005", "--backend", name, "--json"])
    assert code == 0 and doc["backend"] == name
    # the flag is scoped to the command: main() may run in-process, as here
    import os

    assert backend_mod.ENV_VAR not in os.environ


def test_cli_backend_numba_missing_is_one_line(capsys, monkeypatch):
    monkeypatch.setattr(backend_mod, "numba_available", lambda: False)
    code, _, err = _cli_json(capsys, ["simulate", "--case", "1", "--controller", "pismc",
                                      "--backend", "numba", "--json"])
    assert code == 2
    assert err.count("\n") == 1 and "elevator-analysis[fast]" in err


# ------------------------------------------------------------------ 8. numba's cache
def test_no_writable_cache_falls_back_to_compiling_with_a_warning(monkeypatch):
    # numba raises "cannot cache function ...: no locator available" when it finds no
    # writable cache directory (read-only install, read-only home); the backend then
    # compiles without a cache instead of failing. (Checked for real once in a read-only
    # mount namespace: a RuntimeWarning, then the run on numba; a real compile takes 30 s,
    # so here the loader is stubbed.)
    calls = []

    def fake_exec(cache):
        calls.append(cache)
        if cache:
            raise RuntimeError("cannot cache function 'weighted_rows': no locator available")
        return "compiled-without-cache"

    monkeypatch.setattr(backend_mod, "_jit_module", None)
    monkeypatch.setattr(backend_mod, "_exec_jit", fake_exec)
    with pytest.warns(RuntimeWarning, match="NUMBA_CACHE_DIR"):
        assert backend_mod._load_jit() == "compiled-without-cache"
    assert calls == [True, False]


def test_other_load_errors_are_not_hidden(monkeypatch):
    def fake_exec(cache):
        raise RuntimeError("something else")

    monkeypatch.setattr(backend_mod, "_jit_module", None)
    monkeypatch.setattr(backend_mod, "_exec_jit", fake_exec)
    with pytest.raises(RuntimeError, match="something else"):
        backend_mod._load_jit()


def test_the_packed_layout_is_defined_in_the_laws_file():
    # numba freezes the row constants into its compiled code and checks only _laws.py's
    # stamp for a stale cache: a layout defined in another file could be served stale
    import re
    from pathlib import Path

    from elevator_analysis import _kernel_state, _laws

    src = Path(_kernel_state.__file__).read_text()
    assert not re.findall(r"^\(?(?:OBS|LAW|PL)_\w+[\w, ]*\)?\s*=", src, flags=re.M)
    for name in dir(_kernel_state):
        if re.fullmatch(r"(OBS|LAW|PL)_\w+|\w+_KIND", name):
            assert getattr(_kernel_state, name) == getattr(_laws, name)
