"""Block attributes keep their semantics with the laws in compiled kernels (_kernels.py).

Before the move, ``FASMO.d_hat`` / ``FASMO.s`` were fresh arrays at every step and every
controller's ``last`` held the last sample after a simulation (also the members of a
``ControllerGroup``); the state now lives in rows updated in place, so these check that the
block classes still hand out values that do not change under the caller.
"""

from __future__ import annotations

import numpy as np

from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.observer import FASMO
from elevator_analysis.simulation.cases import Case
from elevator_analysis.simulation.simulator import ControllerGroup, simulate, simulate_batch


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
    obs.d_hat = np.array([3.0, 4.0])                 # assignable, as before
    assert obs.d_hat.tolist() == [3.0, 4.0]


def test_simulate_leaves_the_last_sample_in_controller_last():
    c = Case("x", h=2e-3, duration=0.2)
    ctrl = controller("fosmc-obs")
    r = simulate(c, ctrl, ride=False)
    assert ctrl.last["s"][0] == r.s[-1]
    assert ctrl.last["d_hat"][0] == r.d_hat[-1]
    group = ControllerGroup([(controller("pismc"), 1), (controller("fosmc"), 1)])
    res = simulate_batch([c, c], group, ride=False)
    for i, (member, _) in enumerate(group.parts):
        assert member.last["s"][0] == res[i].s[-1]
        assert group.last["s"][i] == res[i].s[-1]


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
