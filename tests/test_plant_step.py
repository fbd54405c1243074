"""The sampled plant: exact ZOH, the stiffness grid, static balance, and an independent RK4."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.linalg import expm

from elevator_analysis.model.params import GRAVITY, ElevatorParams
from elevator_analysis.model.plant import (
    SampledPlant,
    _continuous,
    coupled_model,
    zoh_matrices,
)

P = ElevatorParams()


def test_zoh_matches_scipy_expm_of_the_augmented_matrix():
    pos = np.linspace(0.0, 19.0, 7)
    A, B = _continuous(P, pos)
    h = 1e-3
    aug = np.zeros((7, 7, 7))
    aug[:, :6, :6] = A * h
    aug[:, :6, 6] = B[..., 0] * h
    E = expm(aug)
    Phi, Gamma = zoh_matrices(P, h, pos)
    # round-off only: both are exact algorithms; entries of Phi are O(1..100)
    assert np.max(np.abs(Phi - E[:, :6, :6])) < 1e-11
    assert np.max(np.abs(Gamma - E[:, :6, 6])) < 1e-12 * np.max(np.abs(Gamma))


def test_zoh_matches_scipy_expm_over_random_elevators_and_steps():
    # steps up to 20 ms take the scaling and squaring through several squarings
    rng = np.random.default_rng(0)
    for _ in range(12):
        p = dataclasses.replace(
            P, payload=float(rng.uniform(0.0, 1600.0)),
            rope_axial_stiffness=float(P.rope_axial_stiffness * rng.uniform(0.5, 2.0)),
            rope_linear_mass=float(rng.choice([0.0, 1.5])))
        h = float(rng.choice([1e-4, 1e-3, 5e-3, 2e-2]))
        pos = rng.uniform(0.0, 19.0, 5)
        A, B = _continuous(p, pos)
        aug = np.zeros((5, 7, 7))
        aug[:, :6, :6] = A * h
        aug[:, :6, 6] = B[..., 0] * h
        E = expm(aug)
        Phi, Gamma = zoh_matrices(p, h, pos)
        # round-off of two exact algorithms, relative to the largest entry of each block
        assert np.max(np.abs(Phi - E[:, :6, :6])) < 1e-11 * np.abs(E[:, :6, :6]).max()
        assert np.max(np.abs(Gamma - E[:, :6, 6])) < 1e-11 * np.abs(E[:, :6, 6]).max()


def test_compiled_fma_rounds_once_like_the_exact_rational_result():
    from fractions import Fraction

    from elevator_analysis._jitcache import compiled
    from elevator_analysis._kernels.common import fma

    fused = compiled()(lambda x, y, z: fma(x, y, z))
    rng = np.random.default_rng(1)
    for x, y, z in rng.standard_normal((200, 3)) * 10.0 ** rng.integers(-8, 8, (200, 3)):
        exact = float(Fraction(float(x)) * Fraction(float(y)) + Fraction(float(z)))
        assert fused(float(x), float(y), float(z)) == exact == fma(float(x), float(y), float(z))


@pytest.mark.slow
def test_coupled_model_is_the_same_dynamics():
    # the sampled plant's continuous matrices are those of the lead's coupled_model
    A, _ = _continuous(P, 7.5)
    assert np.allclose(A, coupled_model(P, 7.5).A, rtol=1e-14, atol=0)


def _one_step(plant, x0, torque):
    plant.reset()
    plant.z[:, :6] = x0
    plant.step(np.array([torque]))
    return plant.state[0].copy()


def _exact_step(params, h, x0, torque):
    Phi, Gamma = zoh_matrices(params, h, x0[2])
    load = params.gravity_torque + params.coulomb_friction * math.tanh(
        x0[5] / params.friction_smoothing_speed)
    return Phi @ x0 + Gamma * (torque - load)


def test_grid_interpolation_converges_at_order_two():
    """Step from states at many car positions against a per-step exact expm."""
    h = 1e-3
    positions = np.linspace(0.03, 18.9, 41)      # not on the grid nodes
    errs = []
    for step in (0.08, 0.04, 0.02):
        plant = SampledPlant([P], h, [[0.0, 19.0]], grid_step=step)
        e = 0.0
        for pos in positions:
            x0 = np.array([pos + 1e-3, 1.0, pos, 1.0, pos / P.sheave_radius + 2e-3,
                           1.0 / P.sheave_radius])
            a = _one_step(plant, x0, 3000.0)
            b = _exact_step(P, h, x0, 3000.0)
            scale = np.array([1, 1, 1, 1, 1 / P.sheave_radius, 1 / P.sheave_radius])
            e = max(e, np.max(np.abs(a - b) / scale))
        errs.append(e)
    # default grid (Δu = 0.02): one step is within 1e-6 (m, m/s, rim m, rim m/s) of the
    # exact expm; the states carry rope forces of ~4 kN, whose velocity impulse per step is
    # ~2e-3 m/s, so this is a relative stiffness error of ~1e-4 ≈ a few Δu²/8
    assert errs[-1] < 1e-6
    ratios = [errs[i] / errs[i + 1] for i in range(2)]
    # halving Δu divides the error by 4 (linear interpolation); 3..5 allows for the
    # position-dependence of the second derivative between the sampled points
    assert all(3.0 < r < 5.0 for r in ratios), (errs, ratios)


@pytest.mark.parametrize("payload", [0.0, 325.0, 1300.0])
def test_static_balance_is_exact(payload):
    """Holding T_e = T_g at rest keeps the plant at rest: bit-exact zero state."""
    p = P.with_payload(payload)
    plant = SampledPlant([p], 1e-3)
    plant.reset()
    u = np.array([p.gravity_torque])
    for _ in range(3000):
        plant.step(u)
    assert np.array_equal(plant.state, np.zeros((1, 6)))


def test_gravity_imbalance_rolls_the_empty_car_up():
    # empty car (1000 kg) against an 1800 kg counterweight: released without torque it
    # hoists with a ≈ (m_w − m_car) g / (m_w + m_car + J/R²)
    plant = SampledPlant([P], 1e-3)
    plant.reset()
    for _ in range(300):
        a_car, a_rim = plant.step(np.zeros(1))
    m_eff = P.counterweight_mass + P.car_total_mass + P.sheave_inertia / P.sheave_radius ** 2
    a_rigid = (P.counterweight_mass - P.car_total_mass) * GRAVITY / m_eff
    v = plant.state[0, 5] * P.sheave_radius
    # friction (40 N·m) and the rope oscillation perturb the rigid-body value by a few %
    assert v == pytest.approx(a_rigid * 0.3, rel=0.05)


# ----------------------------------------------------------------- independent RK4
def _rk4_reference(params, h, torques, substeps, *, same_length):
    """Full nonlinear plant in pure Python floats, RK4, torque held per sample.

    ``same_length=True`` uses the car position for both rope lengths (as the sampled
    plant does); ``False`` uses the counterweight's own x1 for L1 (the true geometry).
    """
    mw, mc = params.counterweight_mass, params.car_total_mass
    J, H, R = params.sheave_inertia, params.viscous_friction, params.sheave_radius
    EA, tau = params.rope_axial_stiffness, params.rope_retardation_time
    L1s, L2s = params.counterweight_rope_length_start, params.car_rope_length_start
    Tg, Tc, ws = params.gravity_torque, params.coulomb_friction, params.friction_smoothing_speed

    def f(x, u):
        x1, v1, x2, v2, th, w = x
        k1 = EA / (L1s + (x2 if same_length else x1))
        k2 = EA / (L2s - x2)
        F1 = k1 * ((R * th - x1) + tau * (R * w - v1))
        F2 = k2 * ((R * th - x2) + tau * (R * w - v2))
        acc = (-H * w + u - R * (F1 + F2) - Tg - Tc * math.tanh(w / ws)) / J
        return (v1, F1 / mw, v2, F2 / mc, w, acc)

    dt = h / substeps
    x = (0.0,) * 6
    out = [x]
    for u in torques:
        for _ in range(substeps):
            k1 = f(x, u)
            k2 = f(tuple(a + 0.5 * dt * b for a, b in zip(x, k1, strict=True)), u)
            k3 = f(tuple(a + 0.5 * dt * b for a, b in zip(x, k2, strict=True)), u)
            k4 = f(tuple(a + dt * b for a, b in zip(x, k3, strict=True)), u)
            x = tuple(a + dt / 6 * (b + 2 * c + 2 * d + e)
                      for a, b, c, d, e in zip(x, k1, k2, k3, k4, strict=True))
        out.append(x)
    return np.array(out)


def _open_loop(params, h, duration):
    """A hoisting torque: gravity balance plus a smooth 1.2 m/s² acceleration push."""
    m_eff = params.counterweight_mass + params.car_total_mass
    J, R = params.sheave_inertia, params.sheave_radius
    t = np.arange(int(round(duration / h))) * h
    accel = 1.2 * np.sin(np.pi * np.minimum(t, 1.0)) ** 2
    return params.gravity_torque + (m_eff * R + J / R) * accel


def _sampled(params, h, torques, grid_step):
    plant = SampledPlant([params], h, [[0.0, 3.0]], grid_step=grid_step)
    plant.reset()
    xs = [plant.state[0].copy()]
    for u in torques:
        plant.step(np.array([u]))
        xs.append(plant.state[0].copy())
    return np.array(xs)


def _rim_error(a, b, params):
    """Max error over the run of the car position [m] and the rim speed [m/s]."""
    return (np.max(np.abs(a[:, 2] - b[:, 2])),
            np.max(np.abs(params.sheave_radius * (a[:, 5] - b[:, 5]))))


def test_against_rk4_first_order_in_h():
    """The ZOH of the friction (and of the stiffness over a sample) is first order in h.

    A fine grid (Δu = 0.002) makes the interpolation error negligible, and the reference
    uses the car position for both ropes, like the sampled plant, so the only differences
    left are the load torque and the stiffness held over each sample.
    """
    p = P.with_payload(325.0)
    duration = 1.5
    errs = []
    for h in (4e-3, 2e-3, 1e-3):
        u = _open_loop(p, h, duration)
        ref = _rk4_reference(p, h, u, substeps=max(4, int(round(h / 1e-4))),
                             same_length=True)
        sim = _sampled(p, h, u, grid_step=0.002)
        errs.append(_rim_error(sim, ref, p))
    pos_err = [e[0] for e in errs]
    vel_err = [e[1] for e in errs]
    # at h = 1 ms the rim speed is within 0.1 mm/s of the continuous-friction plant and the
    # car within 0.1 mm (measured 2.3e-5 m/s, 2.7e-5 m): the friction held over a sample
    # near the zero-speed start dominates (T_c/ω_s = 800 N·m·s/rad)
    assert vel_err[-1] < 1e-4 and pos_err[-1] < 1e-4, errs
    for e in (pos_err, vel_err):
        r = [e[0] / e[1], e[1] / e[2]]
        # first order: halving h halves the error (1.6..2.6 allows the mix with
        # higher-order terms at these coarse steps)
        assert all(1.6 < x < 2.6 for x in r), (e, r)


def test_against_rk4_with_the_true_counterweight_rope_length():
    """Using x2 for both rope lengths costs far less than the ZOH error itself."""
    p = P.with_payload(1300.0)
    h, duration = 1e-3, 1.5
    u = _open_loop(p, h, duration)
    same = _rk4_reference(p, h, u, substeps=10, same_length=True)
    true = _rk4_reference(p, h, u, substeps=10, same_length=False)
    sim = _sampled(p, h, u, grid_step=0.02)
    d_geom = _rim_error(same, true, p)
    d_sim = _rim_error(sim, true, p)
    # the x1-vs-x2 effect (k1 changes by (δ2 − δ1)/L1 ~ 1e-3): measured 2.5e-7 m/s on the
    # rim, a hundred times below the ZOH error; bound 1e-5 m/s
    assert d_geom[1] < 1e-5, d_geom
    # the whole sampled plant against the true geometry: within 0.1 mm/s, 0.1 mm (as above)
    assert d_sim[0] < 1e-4 and d_sim[1] < 1e-4, d_sim
    assert d_geom[1] < 0.1 * d_sim[1]


def test_outputs_are_the_continuous_accelerations():
    # the table's output rows give the car and rim accelerations of the continuous plant
    plant = SampledPlant([P], 1e-3, [[0.0, 19.0]])
    x0 = np.array([2e-3 + 5.0, 0.5, 5.0, 0.4, 5.0 / P.sheave_radius + 1e-2, 2.0])
    plant.reset()
    plant.z[:, :6] = x0
    a_car, a_rim = (v.copy() for v in plant.step(np.array([1000.0])))
    A, B = _continuous(P, 5.0)
    load = P.gravity_torque + P.coulomb_friction * math.tanh(2.0 / P.friction_smoothing_speed)
    xdot = A @ x0 + B[:, 0] * 1000.0 + B[:, 1] * load
    # interpolation error of the rope-force rows: relative Δu²/8 ≈ 5e-5 of the rope term
    assert a_car[0] == pytest.approx(xdot[3], rel=1e-4)
    assert a_rim[0] == pytest.approx(P.sheave_radius * xdot[5], rel=1e-4)


def test_batch_rows_are_independent_and_bit_identical():
    ps = [P.with_payload(m) for m in (0.0, 325.0, 1300.0)]
    batch = SampledPlant(ps, 1e-3, [[0.0, 13.0]] * 3)
    singles = [SampledPlant([p], 1e-3, [[0.0, 13.0]]) for p in ps]
    batch.reset()
    for s in singles:
        s.reset()
    u = np.array([3000.0, 2500.0, 4000.0])
    for _ in range(500):
        batch.step(u)
        for i, s in enumerate(singles):
            s.step(u[i:i + 1])
    for i, s in enumerate(singles):
        assert np.array_equal(batch.state[i], s.state[0])


def test_trajectory_against_per_step_exact_expm():
    """A 2 s hoisting run: the grid against Φ, Γ recomputed by expm at every step.

    The difference is the stiffness interpolation only (both hold the same friction and use
    the car position for both ropes). The per-step error is order 2 in Δu
    (:func:`test_grid_interpolation_converges_at_order_two`); along a trajectory the
    per-step errors change sign with the rope oscillation and largely cancel, so the
    accumulated error is smaller than their sum and shows no clean order: it is only
    required to shrink as the grid is refined.
    """
    p = P.with_payload(325.0)
    h = 2e-3
    u = _open_loop(p, h, 2.0)
    ref = np.zeros((u.size + 1, 6))
    for k, uk in enumerate(u):
        ref[k + 1] = _exact_step(p, h, ref[k], uk)
    errs = []
    for step in (0.16, 0.04, 0.01, 0.0025):
        sim = _sampled(p, h, u, grid_step=step)
        errs.append(np.max(np.abs(sim[:, 5] - ref[:, 5])) * p.sheave_radius)
    # Δu = 0.01 (half the default): rim speed within 1e-6 m/s of the per-step expm over the
    # run (measured 1.3e-7; the default 0.02 gives 2.9e-7), a hundred times below the
    # friction-ZOH error of the RK4 test
    assert errs[2] < 1e-6, errs
    # each 4× refinement shrinks the error at least 2× (measured 7.4, 2.5, 4.2)
    assert all(errs[i + 1] < errs[i] / 2 for i in range(3)), errs
