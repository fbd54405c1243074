"""FOSMC / PISMC: the laws' algebra, reaching on the nominal plant, saturation, batch, factory.

The reference plant is the nominal rim-speed model ``v̇ = −(H/J)v + (R/J)u + D`` stepped
exactly with the zero-order hold (a few lines below, independent of the simulator).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from elevator_analysis.controllers.factory import controller
from elevator_analysis.controllers.observer import FASMO, ObserverGains
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.controllers.speed import (
    FOSMC,
    PI,
    PISMC,
    FOSMCGains,
    PISMCGains,
)
from elevator_analysis.fractional.operators import FractionalOperator
from elevator_analysis.model.params import ElevatorParams

P = ElevatorParams()
A = P.viscous_friction / P.sheave_inertia
B_GAIN = P.control_gain
H = 1e-3


def nominal_loop(ctrl, duration, disturbance, v_ref=lambda t: 0.0, a_ref=lambda t: 0.0,
                 batch=1, h=H):
    """Closed loop on the nominal plant (exact ZOH); D(t) held over each interval."""
    decay, hold = math.exp(-A * h), -math.expm1(-A * h) / A
    n = int(round(duration / h))
    ctrl.reset(batch, h)
    v = np.zeros(batch)
    log = {k: np.zeros((n, batch)) for k in ("t", "e", "u", "s", "d_hat", "u_unsat", "d")}
    for k in range(n):
        t = k * h
        vr, ar = np.full(batch, v_ref(t)), np.full(batch, a_ref(t))
        u = ctrl.step(t, vr, ar, v)
        d = np.broadcast_to(disturbance(t), (batch,))
        log["t"][k], log["e"][k], log["u"][k], log["d"][k] = t, vr - v, u, d
        log["s"][k], log["d_hat"][k] = ctrl.last["s"], ctrl.last["d_hat"]
        log["u_unsat"][k] = ctrl.last["torque_unsat"]
        v = decay * v + hold * (B_GAIN * u + d)
    return log


def comfort_like(t):
    """Jerk-limited start (0.5 t², then 1.2 m/s² ramp): v [m/s]."""
    return 0.5 * t * t if t < 1.2 else 0.72 + 1.2 * (t - 1.2)


def comfort_like_acc(t):
    return t if t < 1.2 else 1.2


GRAVITY_D = -B_GAIN * P.gravity_torque           # empty car at brake release, +21.2 m/s²


# ------------------------------------------------------------------ the laws' algebra
def test_fosmc_law_gives_the_reaching_law_exactly():
    # Close the loop on the ideal nominal plant with a known D; rebuild e, g, I^{α0} g and
    # D^{1−α0} g with independent operators (D^{1−α0} by its own GL operator, not the
    # controller's difference) and check, at every sample, the continuous-time
    # ṡ = v̇_ref + a v − b u − D + ρ D^{1−α0} g  =  −k3|s|^{1/2}s − k4 sgn(s) + D̂ − D.
    g = FOSMCGains(switching_gain=3.0)
    ctrl = FOSMC(g, observer=FASMO(design=P), design=P)
    ctrl.reset(1, H)
    integ = FractionalOperator(-g.surface_order, H, "soe")
    deriv = FractionalOperator(1.0 - g.surface_order, H, "soe")
    decay, hold = math.exp(-A * H), -math.expm1(-A * H) / A
    D = 1.234 + GRAVITY_D
    v = 0.0
    for k in range(400):
        t = k * H
        vr, ar = 0.3 * math.sin(3 * t), 0.9 * math.cos(3 * t)
        u = ctrl.step(t, np.array([vr]), np.array([ar]), np.array([v]))[0]
        e = vr - v
        gv = g.low_power_gain * np.sign(e) * abs(e) ** g.low_power_exponent \
            + g.high_power_gain * np.sign(e) * abs(e) ** g.high_power_exponent
        i_ref, d_ref = integ.step(np.array([gv]))[0], deriv.step(np.array([gv]))[0]
        s = ctrl.last["s"][0]
        d_hat = ctrl.last["d_hat"][0]
        # 1e-9 relative: the SOE kernels match the exact GL weights to 1e-9 (fractional.py)
        assert s == pytest.approx(e + g.surface_weight * i_ref, rel=1e-9, abs=1e-12)
        assert abs(ctrl.last["torque_unsat"][0]) < P.torque_limit   # no anti-windup here
        s_dot = ar + A * v - B_GAIN * u - D + g.surface_weight * d_ref
        reach = -g.reaching_gain * math.sqrt(abs(s)) * s - g.switching_gain * np.sign(s) \
            + d_hat - D
        # the difference quotient of the 1e-9-accurate SOE integral: 1e-9 × |I|/h ≲ 1e-6
        assert s_dot == pytest.approx(reach, rel=1e-8, abs=1e-6)
        v = decay * v + hold * (B_GAIN * u + D)


def test_pismc_law_gives_its_reaching_law_exactly():
    g = PISMCGains(proportional_gain=2.0, integral_gain=5.0, switching_gain=4.0,
                   reaching_gain=3.0)
    ctrl = PISMC(g, design=P)
    ctrl.reset(1, H)
    z, v = 0.0, 0.0
    for k in range(200):
        t = k * H
        vr, ar = 0.2 * t, 0.2
        v = 0.9 * v + 0.05 * math.sin(k)
        ctrl.step(t, np.array([vr]), np.array([ar]), np.array([v]))
        e = vr - v
        z += H * e
        s = ctrl.last["s"][0]
        assert s == pytest.approx(2.0 * e + 5.0 * z, rel=1e-12, abs=1e-15)
        D = -0.7
        s_dot = 2.0 * (ar + A * v - B_GAIN * ctrl.last["torque_unsat"][0] - D) + 5.0 * e
        # 1e-10: a few roundings of terms of size ~1e3 (torque × b ≈ 1e1)
        # ṡ = −k_p(K sgn(s) + λ s + D)
        assert s_dot == pytest.approx(-2.0 * (4.0 * np.sign(s) + 3.0 * s + D), rel=1e-10,
                                      abs=1e-10)


def test_difference_and_operator_derivatives_agree():
    # (I_k − I_{k-1})/h of the GL integral *is* the GL derivative of order 1 − α0.
    outs = {}
    for how in ("difference", "operator"):
        ctrl = FOSMC(FOSMCGains(), design=P, derivative=how)
        log = nominal_loop(ctrl, 1.0, lambda t: GRAVITY_D, comfort_like, comfort_like_acc)
        outs[how] = log["u"]
    # 1e-6 relative of the torque scale: the SOE tolerance 1e-9 times the 1/h of the
    # difference and the ~1e3 N·m torques; the switching term can flip on equal |s|, so
    # compare before the first 0.05 s where both are in the reaching phase
    n = 50
    assert np.allclose(outs["difference"][:n], outs["operator"][:n], rtol=1e-6, atol=1e-3)


# ------------------------------------------------------------------ nominal-plant closed loop
@pytest.mark.parametrize("name", [n for n in CONTROLLER_NAMES if n != "pi"])  # sliding modes
def test_sliding_variable_reaches_a_band_from_brake_release(name):
    ctrl = controller(name)
    log = nominal_loop(ctrl, 2.0, lambda t: GRAVITY_D, comfort_like, comfort_like_acc)
    g = ctrl.gains
    k = g.switching_gain
    after = log["t"][:, 0] > 0.5
    s = np.abs(log["s"][after, 0])
    if name == "fosmc-obs":
        # the observer has converged (ZOH-exact on this plant): |s| is set by the sampled
        # switching of k4 alone, one step of h·k4 (plus the reaching term, smaller here)
        band = 2.0 * H * k
        assert np.max(np.abs(log["d_hat"][after, 0] - GRAVITY_D)) < 1e-6
    else:
        # one sample moves s by at most h(k + |D|) (the disturbance is not compensated);
        # PISMC's s carries k_p
        band = 2.0 * H * (k + GRAVITY_D) * getattr(g, "proportional_gain", 1.0)
    assert np.max(s) < band
    assert np.max(np.abs(log["e"][after, 0])) < 5 * band     # e follows s on the surface


def test_observer_removes_the_chattering_of_a_large_switching_gain():
    # The paper's argument, on the nominal plant: FOSMC must have k4 > |D|; with the observer a
    # small k4 suffices and the torque chatters ~40× less.
    tv = {}
    for name in ("fosmc-obs", "fosmc"):
        log = nominal_loop(controller(name), 2.0, lambda t: GRAVITY_D, comfort_like,
                           comfort_like_acc)
        tv[name] = np.sum(np.abs(np.diff(log["u"][1000:, 0])))
    ratio = controller("fosmc").gains.switching_gain / controller("fosmc-obs").gains.switching_gain
    assert tv["fosmc"] > 0.5 * ratio * tv["fosmc-obs"]


def test_boundary_layer_zero_is_sgn_and_positive_smooths():
    d = lambda t: GRAVITY_D  # noqa: E731
    base = nominal_loop(controller("fosmc"), 1.0, d, comfort_like, comfort_like_acc)
    same = nominal_loop(controller("fosmc", boundary_layer=0.0), 1.0, d, comfort_like,
                        comfort_like_acc)
    assert np.array_equal(base["u"], same["u"])
    k4 = controller("fosmc").gains.switching_gain
    smooth = nominal_loop(controller("fosmc", boundary_layer=k4 * H), 1.0, d, comfort_like,
                          comfort_like_acc)
    tv = [np.sum(np.abs(np.diff(x["u"][500:, 0]))) for x in (base, smooth)]
    assert tv[1] < 0.1 * tv[0]                  # the sampled switching is gone
    err = [np.mean(np.abs(x["e"][500:, 0])) for x in (base, smooth)]
    assert err[1] < err[0]


# ------------------------------------------------------------------ saturation, anti-windup
@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_torque_never_exceeds_the_limit_and_integral_freezes(name):
    # A 10 m/s reference step: the drive saturates for a while (b·T_max = 83 m/s²).
    ctrl = controller(name)
    log = nominal_loop(ctrl, 1.0, lambda t: 5.0, v_ref=lambda t: 20.0)
    u, u_unsat, e, s = log["u"][:, 0], log["u_unsat"][:, 0], log["e"][:, 0], log["s"][:, 0]
    assert np.max(np.abs(u)) <= P.torque_limit
    sat = np.abs(u_unsat) > P.torque_limit
    assert sat[:5].all()                           # it did saturate
    # the integral part of s (s − k_p e for PISMC, s − e = ρ I^{α0} g for FOSMC)
    kp = getattr(ctrl.gains, "proportional_gain", 1.0)
    integral = s - kp * e
    run = np.flatnonzero(sat[1:] & sat[:-1] & (u_unsat[1:] * e[1:] > 0)) + 1
    assert run.size > 10
    grow = np.abs(integral[run]) - np.abs(integral[run - 1])
    # frozen (PISMC: exactly constant) or fading (FOSMC's fractional memory), never growing;
    # 1e-12: round-off of the SOE state
    assert np.max(grow) <= 1e-12


def test_without_anti_windup_the_integral_would_grow():
    # the contrast: the same saturated run, integrating e regardless (by hand)
    log = nominal_loop(controller("pismc"), 1.0, lambda t: 5.0, v_ref=lambda t: 10.0)
    e = log["e"][:, 0]
    sat = np.abs(log["u_unsat"][:, 0]) > P.torque_limit
    naive = np.cumsum(H * e)[sat].max()
    kept = (log["s"][:, 0] - e)[sat].max() / controller("pismc").gains.integral_gain
    assert kept < 0.05 * naive


# ------------------------------------------------------------------ factory and validation
def test_controller_by_name():
    for name in CONTROLLER_NAMES:
        c = controller(name)
        assert c.name == name
        assert (c.observer is not None) == (name in ("fosmc-obs", "pismc-obs"))
        assert isinstance(c, {"pismc": PISMC, "pismc-obs": PISMC, "pi": PI}.get(name, FOSMC))
        c.reset(2, H)
        u = c.step(0.0, np.zeros(2), np.zeros(2), np.zeros(2))
        assert u.shape == (2,)
        assert set(c.last) == {"s", "d_hat", "torque_unsat"}
        assert all(v.shape == (2,) for v in c.last.values())


def test_unknown_name_and_override_errors():
    with pytest.raises(ValueError, match=r"unknown controller 'pid'.*fosmc-obs.*fosmc.*pismc"):
        controller("pid")
    with pytest.raises(ValueError, match=r"unknown override 'kp'.*integral_gain"):
        controller("pismc", kp=1.0)
    with pytest.raises(ValueError, match="unknown override 'estimate_linear_gain'"):
        controller("fosmc", estimate_linear_gain=1.0)     # observer gains need the observer
    with pytest.raises(ValueError, match="observer_gains only apply"):
        controller("pismc", observer_gains=ObserverGains())
    with pytest.raises(ValueError, match="gains must be FOSMCGains"):
        controller("fosmc", gains=3.0)


def test_overrides_gains_mappings_and_design():
    c = controller("fosmc-obs", switching_gain=2.0, estimate_linear_gain=50.0)
    assert c.gains.switching_gain == 2.0
    assert c.observer.gains.estimate_linear_gain == 50.0
    # a partial mapping keeps the designed values of that controller for the other fields
    c2 = controller("fosmc-obs", gains={"reaching_gain": 100.0})
    assert c2.gains.switching_gain == controller("fosmc-obs").gains.switching_gain
    assert c2.gains.reaching_gain == 100.0
    heavy = P.with_payload(1000.0)
    c3 = controller("pismc", design=heavy)
    assert c3.design is heavy
    c4 = controller(**{"name": "fosmc", **{"gains": controller("fosmc").gains.to_dict()}})
    assert c4.gains == controller("fosmc").gains
    d = c.to_dict()
    c5 = controller(d["name"], gains=d["gains"], observer_gains=d["observer"])
    assert c5.to_dict() == d


FOSMC_BAD = [("surface_weight", 0.0), ("surface_order", 1.5), ("surface_order", 0.0),
             ("low_power_gain", -1.0), ("low_power_exponent", 1.0), ("high_power_gain", 0.0),
             ("high_power_exponent", 1.0), ("reaching_gain", float("inf")),
             ("switching_gain", 0.0), ("boundary_layer", -1e-3)]
PISMC_BAD = [("proportional_gain", 0.0), ("integral_gain", -2.0), ("switching_gain", -1.0),
             ("boundary_layer", float("nan"))]


@pytest.mark.parametrize(("field", "value"), FOSMC_BAD)
def test_fosmc_gain_validation(field, value):
    with pytest.raises(ValueError, match=rf"^{field} \(.+\) must be in"):
        FOSMCGains(**{field: value})
    with pytest.raises(ValueError, match=field):
        controller("fosmc", **{field: value})


@pytest.mark.parametrize(("field", "value"), PISMC_BAD)
def test_pismc_gain_validation(field, value):
    with pytest.raises(ValueError, match=rf"^{field} \(.+\) must be in"):
        PISMCGains(**{field: value})


def test_structural_validation():
    with pytest.raises(ValueError, match="surface_order .* scalar"):
        FOSMCGains(surface_order=np.array([0.5, 0.6]))
    with pytest.raises(ValueError, match="batch has 2"):
        controller("fosmc", switching_gain=np.ones(3)).reset(2, H)
    with pytest.raises(ValueError, match="batch_size"):
        controller("pismc").reset(1.5, H)
    with pytest.raises(ValueError, match="h must be"):
        controller("pismc").reset(1, -1.0)
    with pytest.raises(ValueError, match="derivative"):
        FOSMC(derivative="euler")
    with pytest.raises(ValueError, match="gains must be PISMCGains"):
        PISMC(FOSMCGains())
    with pytest.raises(ValueError, match="design must be ElevatorParams"):
        PISMC(design={"sheave_radius": 0.3})
    with pytest.raises(ValueError, match="observer must be a FASMO"):
        FOSMC(observer="fasmo")
    heavy = P.with_payload(800.0)
    with pytest.raises(ValueError, match="observer's design must be the controller's"):
        FOSMC(observer=FASMO(design=heavy), design=P)
    assert FOSMC(observer=FASMO(design=heavy)).design is heavy


def test_nominal_model_comes_from_design_not_defaults():
    # the same measurements give a torque scaled by J/R of the design
    other = P.__class__(sheave_inertia=50.0)
    u = []
    for design in (P, other):
        c = controller("pismc", design=design)
        c.reset(1, H)
        u.append(c.step(0.0, np.zeros(1), np.ones(1), np.zeros(1))[0])
    # u = (J/R)(a_ref + K sgn(s)) with a = H/J·0: doubling J doubles u (1e-12: round-off)
    assert u[1] == pytest.approx(2.0 * u[0], rel=1e-12)


@pytest.mark.parametrize("name", ["fosmc", "pismc"])
def test_huge_switching_gain_at_zero_sliding_variable_is_finite(name):
    # k/max(|s|, tiny) must not overflow to inf (inf * 0 = NaN would pass the saturation)
    c = controller(name, switching_gain=2e8)
    c.reset(1, 1e-3)
    u = c.step(0.0, np.zeros(1), np.zeros(1), np.zeros(1))
    assert np.all(np.isfinite(u))


@pytest.mark.parametrize("bad", ["38", True, [True, False]])
def test_gains_reject_strings_and_booleans(bad):
    from elevator_analysis.controllers.speed import FOSMCGains

    with pytest.raises(ValueError, match="switching_gain"):
        FOSMCGains(switching_gain=bad)
