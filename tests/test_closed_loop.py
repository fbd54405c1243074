"""Tests of the CasADi symbolic closed loop and the checks built on it.

References: the exact fractional kernel, the structural identity of the sliding variable,
the numpy simulator (a second, independent implementation) with a tolerance derived from
the chattering band, and first-order convergence of the difference in ``h``.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from elevator_analysis.controllers.factory import controller
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.simulation.cases import Case
from elevator_analysis.verification.checks import lyapunov_check, worst_case_search
from elevator_analysis.verification.closed_loop import (
    PARAMETER_NAMES,
    LoopSettings,
    _soe_weights,
    cross_check,
    parameter_vector,
    soe_kernel_nodes,
    symbolic_loop,
)


@pytest.mark.parametrize("alpha", [0.3, 0.5, 0.8])
def test_soe_kernel_integral_matches_exact(alpha):
    # ∫_0^t of the SOE kernel vs t^α/Γ(α+1) on 1 ms … 10 s. Tolerance 2e-3 relative: the
    # trapezoid error exp(-π²/0.8) ≈ 4e-6 is negligible; the lumped tails (mass above λ_max
    # put on the last node, below λ_min on an integrator) leave ~1e-3 near both ends.
    S = LoopSettings()
    lam = soe_kernel_nodes(S)
    w = np.array(ca.evalf(_soe_weights(alpha, lam, S.kernel_step))).ravel()
    t = np.logspace(-3, 1, 40)
    K = (w[None, 1:] * -np.expm1(-lam[None, 1:] * t[:, None]) / lam[None, 1:]).sum(1)
    K += w[0] * t
    exact = t ** alpha / math.gamma(alpha + 1)
    assert np.max(np.abs(K / exact - 1)) < 2e-3


def test_sliding_variable_identity_in_the_symbolic_loop():
    # Without saturation, ṡ = −k3|s|^{1/2}s − k4 tanh(s/ε) + D̂ − D identically (the SOE
    # filter's derivative is exact for its own output). Random states; tolerance 1e-9
    # relative to the largest term (round-off in the SOE sums).
    loop = symbolic_loop()
    c = controller("fosmc-obs")
    P = parameter_vector(ElevatorParams(), c.gains, c.observer.gains, eps_sign=1e-3,
                         eps_sig=1e-12)
    P[PARAMETER_NAMES.index("torque_limit")] = 1e30
    P[PARAMETER_NAMES.index("sheave_inertia")] *= 1.1     # model mismatch: D depends on u
    sdot = ca.jtimes(loop.expr["s"], loop.x, loop.expr["xdot"]) + \
        ca.jacobian(loop.expr["s"], loop.r[0]) * loop.r[1]
    f = ca.Function("f", [loop.x, loop.P, loop.r],
                    [sdot, loop.expr["s"], loop.expr["d_hat"] - loop.expr["D"]])
    rng = np.random.default_rng(1)
    g = c.gains
    for _ in range(5):
        x = np.zeros(loop.n_states)
        x[2] = rng.uniform(0, 10)
        x[4] = (x[2] + rng.uniform(-0.01, 0.01)) / 0.26
        x[0] = x[2] + rng.uniform(-0.01, 0.01)
        x[5] = rng.uniform(-10, 10)
        x[1], x[3] = x[5] * 0.26 + rng.uniform(-0.1, 0.1, 2)
        x[7] = rng.uniform(-20, 20)
        x[9:] = rng.uniform(-1, 1, loop.lam.size) / np.maximum(loop.lam, 1.0)
        r = np.array([x[5] * 0.26 + rng.uniform(-0.3, 0.3), rng.uniform(-1, 1)])
        sd, s, d = (float(v) for v in f(x, P, r))
        law = -g.reaching_gain * math.sqrt(abs(s)) * s - g.switching_gain * math.tanh(s / 1e-3)
        scale = abs(g.reaching_gain * abs(s) ** 1.5) + abs(d) + g.switching_gain
        assert sd == pytest.approx(law + d, abs=1e-9 * scale)


@pytest.mark.parametrize("name", ["fosmc-obs", "fosmc"])
@pytest.mark.slow
def test_cross_check_against_numpy_simulator(name):
    # Tolerance 2.5 k4 h (rim/car speed): two independently chattering sampled loops stay
    # within k4 h of the ideal sliding motion each (cross_check docstring).
    res = cross_check(Case("cc", payload=325.0, profile="comfort", h=1e-3, duration=1.0),
                      name)
    assert res.passed, res.errors


@pytest.mark.slow
def test_cross_check_difference_is_first_order_in_h():
    # The two implementations converge to the same continuous loop: halving h halves the
    # rim-speed difference (first order; 0.65 allows for the noise of chattering phases).
    e = [cross_check(Case("cc", payload=325.0, h=h, duration=0.6), "fosmc-obs"
                     ).errors["v_sheave"]["max"] for h in (1e-3, 5e-4)]
    assert e[1] < 0.65 * e[0]


def test_lyapunov_checks_hold_where_premises_hold():
    c = controller("fosmc")
    og = controller("fosmc-obs").observer.gains
    res = lyapunov_check("reaching", c.gains, og, d_max=31.76, use_observer=False,
                         n_starts=3)
    assert res.premise_holds and res.holds
    res = lyapunov_check("sliding-integer", c.gains, og, d_max=0.0, n_starts=2)
    assert res.holds
    # over the whole box the disturbance exceeds d_max at the worst point, and the margin
    # is positive there: the check reports it instead of hiding it
    res = lyapunov_check("reaching", c.gains, og, d_max=31.76, use_observer=False,
                         constrained=False, n_starts=2)
    assert not res.premise_holds and res.worst_exact > 0


def test_lyapunov_check_rejects_unknown_kind():
    with pytest.raises(ValueError, match="kind must be one of"):
        lyapunov_check("terminal", {}, d_max=0.0)


def test_worst_case_at_least_nominal_and_inside_the_box():
    out = worst_case_search(("fosmc-obs",), n_samples=3, refine_rounds=0, duration=1.5)
    r = out["fosmc-obs"]
    assert r.rmse >= r.nominal_rmse
    assert 0.0 <= r.parameters["payload"] <= 1600.0
    assert 0.7 <= r.parameters["rope_axial_stiffness_factor"] <= 1.3
    assert r.n_evaluations == 4
