"""The blocks as the simulator and a user see them: the simulator reads a controller and
writes into none of it (reused, shared between threads, the same result twice), and the
values the blocks hand out when stepped by hand do not change under the caller."""

from __future__ import annotations

import copy
import pickle
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.observer import FASMO
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.simulation.cases import Case, Noise
from elevator_analysis.simulation.drive import Drive, realistic_drive
from elevator_analysis.simulation.simulator import ControllerGroup, simulate, simulate_batch

SIGNALS = ("torque", "v_sheave", "v_car", "d_hat", "s", "d_true")


def _same(a, b):
    for name in SIGNALS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for key, value in a.metrics.items():
        assert np.array_equal(value, b.metrics[key], equal_nan=True), key


def _cases():
    return [Case("x", payload=325.0, h=2e-3, duration=0.6, noise=Noise(1e-3, seed=3)),
            Case("y", payload=1300.0, h=2e-3, duration=0.6,
                 drive=Drive(**{**realistic_drive().to_dict(), "observer_pre_torque": True}))]


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_simulate_leaves_the_controller_as_it_was(name):
    c = controller(name)
    before = pickle.dumps(c)
    first = simulate_batch(_cases(), c, ride=False)
    assert pickle.dumps(c) == before           # nothing of it was written, its last included
    assert c.last == {} and c.batch_size == 0
    if c.observer is not None:
        assert c.observer.batch_size == 0
    second = simulate_batch(_cases(), c, ride=False)      # the same object twice
    for a, b in zip(first, second, strict=True):
        _same(a, b)


def test_a_controller_stepped_by_hand_keeps_its_state_out_of_the_simulation():
    c = controller("fosmc-obs")
    c.reset(1, 2e-3)
    c.step(0.0, 0.5, 0.0, np.array([0.01]))
    state = copy.deepcopy((c.last, c._state, c.observer.records))
    alone = simulate(_cases()[0], controller("fosmc-obs"), ride=False)
    _same(simulate(_cases()[0], c, ride=False), alone)
    after = (c.last, c._state, c.observer.records)
    assert pickle.dumps(after) == pickle.dumps(state)


def test_threads_sharing_one_controller_give_the_serial_results():
    c = controller("pismc-obs")
    serial = [simulate(case, c, ride=False) for case in _cases() * 3]
    with ThreadPoolExecutor(max_workers=3) as pool:
        threaded = list(pool.map(lambda case: simulate(case, c, ride=False), _cases() * 3))
    for a, b in zip(serial, threaded, strict=True):
        _same(a, b)


def test_a_group_and_its_members_are_not_changed_by_a_simulation():
    group = ControllerGroup([(controller("pismc"), 1), (controller("fosmc"), 1)])
    before = pickle.dumps(group)
    simulate_batch(_cases(), group, ride=False)
    assert pickle.dumps(group) == before


def test_observer_estimates_kept_by_the_caller_do_not_change():
    obs = FASMO()
    obs.reset(2, 1e-3)
    d_hist, s_hist = [], []
    for k in range(5):
        obs.step(np.array([0.1 * k, 0.2 * k]), np.array([1.0, 2.0]))
        d_hist.append(obs.d_hat)
        s_hist.append(obs.s)
    assert len({float(d[0]) for d in d_hist}) == 5
    assert len({float(s[0]) for s in s_hist[1:]}) == 4
    obs.d_hat = np.array([3.0, 4.0])                 # assignable
    assert obs.d_hat.tolist() == [3.0, 4.0]


def test_group_step_updates_its_members_last():
    g = ControllerGroup([(controller("pismc"), 1), (controller("fosmc"), 1)])
    g.reset(2, 1e-3)
    g.step(0.0, np.array([0.5, 0.5]), np.array([0.1, 0.1]), np.zeros(2))
    for i, (member, _) in enumerate(g.parts):
        assert member.last["s"][0] == g.last["s"][i] != 0.0


def test_law_steps_an_observer_reset_on_its_own():
    ctrl = controller("fosmc-obs")
    ctrl.reset(1, 1e-3)
    for k in range(3):
        ctrl.step(0.0, 0.5, 0.0, np.array([0.01 * k]))
    ctrl.observer.reset(1, 1e-3)
    ctrl.step(0.0, 0.5, 0.0, np.array([0.05]))
    assert ctrl.last["d_hat"][0] == ctrl.observer.d_hat[0] == 0.0   # first sample of it
