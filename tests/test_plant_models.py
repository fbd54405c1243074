"""The paper and coupled StateSpace models against independent derivations."""

import numpy as np
import pytest
import scipy.linalg

from elevator_analysis.model.params import GRAVITY, ElevatorParams
from elevator_analysis.model.plant import (
    OUTPUT_NAMES,
    STATE_NAMES,
    coupled_model,
    coupled_state_matrices,
    paper_model,
)

OPERATING_POINTS = [(0.0, 0.0), (0.0, 60.0), (800.0, 30.0), (1600.0, 0.0), (2000.0, 45.0)]


def _lagrange_eigenvalues(p: ElevatorParams, x: float) -> np.ndarray:
    """Eigenvalues from M q'' + C q' + K q = 0, q = [x1, x2, theta], assembled from energies.

    T = (m_w x1'^2 + m_car x2'^2 + J theta'^2)/2, V = k1 (R theta - x1)^2/2 + k2 (R theta - x2)^2/2,
    Rayleigh D = c1 (..)'^2/2 + c2 (..)'^2/2 + H theta'^2/2. Each rope adds k a a^T with
    a = d(delta)/dq. Solved as the generalized eigenproblem of the first-order pencil.
    """
    R = p.sheave_radius
    k1, k2 = p.rope_stiffness(x)
    c1, c2 = p.rope_damping(x)
    a1 = np.array([-1.0, 0.0, R])        # delta1 = R theta - x1
    a2 = np.array([0.0, -1.0, R])        # delta2 = R theta - x2
    M = np.diag([p.counterweight_mass, p.car_total_mass, p.sheave_inertia])
    K = k1 * np.outer(a1, a1) + k2 * np.outer(a2, a2)
    C = c1 * np.outer(a1, a1) + c2 * np.outer(a2, a2) + np.diag([0.0, 0.0, p.viscous_friction])
    Z, I = np.zeros((3, 3)), np.eye(3)
    lhs = np.block([[Z, I], [-K, -C]])
    rhs = np.block([[I, Z], [Z, M]])
    return scipy.linalg.eig(lhs, rhs, right=False)


def _sorted(lam):
    lam = np.asarray(lam, complex)
    return lam[np.lexsort((lam.imag, np.round(lam.real, 6)))]


@pytest.mark.parametrize(("payload", "x"), OPERATING_POINTS)
def test_coupled_eigenvalues_match_lagrangian_assembly(payload, x):
    p = ElevatorParams().with_payload(payload)
    lam_ss = _sorted(coupled_model(p, x).poles())
    lam_lg = _sorted(_lagrange_eigenvalues(p, x))
    scale = np.max(np.abs(lam_ss))
    # two eigen-solvers on a 6x6 problem with |lambda| spanning 1e-11..2e2: agreement to
    # ~1e-10 of the largest eigenvalue is what double precision gives; 1e-8 leaves margin.
    np.testing.assert_allclose(lam_ss, lam_lg, rtol=0, atol=1e-8 * scale)


def test_rigid_body_eigenvector_is_an_exact_null_vector():
    # moving everything by the same rope displacement stretches no rope: A v = 0 exactly
    for payload, x in OPERATING_POINTS:
        p = ElevatorParams().with_payload(payload)
        A = coupled_model(p, x).A
        v = np.array([1.0, 0.0, 1.0, 0.0, 1.0 / p.sheave_radius, 0.0])
        # entries are k R / m ~ 1e3 times O(1): cancellation leaves ~1e-12 of them
        np.testing.assert_allclose(A @ v, 0.0, atol=1e-9)
        assert np.min(np.abs(np.linalg.eigvals(A))) < 1e-8 * np.max(np.abs(np.linalg.eigvals(A)))


def test_paper_model_sheave_row_is_uncoupled():
    p = ElevatorParams().with_payload(500)
    sys = paper_model(p, 20.0)
    assert np.all(sys.A[5, :5] == 0.0)
    assert sys.A[5, 5] == pytest.approx(-p.viscous_friction / p.sheave_inertia, rel=1e-15)
    assert sys.B[5, 0] == pytest.approx(1 / p.sheave_inertia)
    assert sys.B[5, 1] == pytest.approx(-1 / p.sheave_inertia)
    # the rope rows (1)-(2) are the same in both models
    np.testing.assert_array_equal(sys.A[:5], coupled_model(p, 20.0).A[:5])
    # so its eigenvalues are 0, -H/J and the held-sheave rope oscillators m s^2 + c s + k
    k1, k2 = p.rope_stiffness(20.0)
    c1, c2 = p.rope_damping(20.0)
    expected = np.concatenate([[0.0, -p.viscous_friction / p.sheave_inertia],
                               np.roots([p.counterweight_mass, c1, k1]),
                               np.roots([p.car_total_mass, c2, k2])])
    # closed-form roots vs eigen-solver: relative 1e-10 of |lambda| ~ 1e2
    np.testing.assert_allclose(_sorted(sys.poles()), _sorted(expected), atol=1e-8)


def test_signal_names():
    sys = coupled_model()
    assert sys.state_labels == STATE_NAMES and sys.output_labels == OUTPUT_NAMES
    assert sys.input_labels == ["T_e", "T_load"]
    assert paper_model().input_labels == ["T_e", "T_d"]


@pytest.mark.parametrize("payload", [0.0, 800.0, 1600.0])
def test_static_balance_drive_holds_gravity_torque(payload):
    """At rest with delta = 0 the rope tensions are the static m_car g and m_w g, so the
    drive must supply T_e = T_g = (m_car - m_w) g R (no Coulomb friction at zero speed)."""
    p = ElevatorParams().with_payload(payload)
    R = p.sheave_radius
    # torque of the static tensions on the sheave: car side resists, counterweight assists
    t_ropes = R * p.car_total_mass * GRAVITY - R * p.counterweight_mass * GRAVITY
    assert p.gravity_torque == pytest.approx(t_ropes, rel=1e-14)   # same sum, rounding only
    sys = coupled_model(p, 25.0)
    theta = 3.0
    state = np.array([R * theta, 0.0, R * theta, 0.0, theta, 0.0])   # delta1 = delta2 = 0
    u = np.array([p.gravity_torque, p.gravity_torque])               # T_e = T_load = T_g
    # all terms are O(1e3-1e6) and cancel exactly in exact arithmetic
    np.testing.assert_allclose(sys.A @ state + sys.B @ u, 0.0, atol=1e-6)
    # the dynamic rope forces are zero at delta = 0
    np.testing.assert_allclose((sys.C @ state)[3:5], 0.0, atol=1e-6)
    # and any other drive torque accelerates the sheave by (T_e - T_g)/J
    u2 = u + np.array([100.0, 0.0])
    assert (sys.A @ state + sys.B @ u2)[5] == pytest.approx(100.0 / p.sheave_inertia)


def test_state_matrices_broadcast_like_single_calls():
    p = ElevatorParams()
    xs = np.array([0.0, 30.0, 60.0])
    k1, k2 = p.rope_stiffness(xs)
    c1, c2 = p.rope_damping(xs)
    A, B = coupled_state_matrices(p.counterweight_mass, p.car_total_mass, p.sheave_inertia,
                                  p.viscous_friction, p.sheave_radius, k1, k2, c1, c2)
    assert A.shape == (3, 6, 6) and B.shape == (3, 6, 2)
    for i, x in enumerate(xs):
        np.testing.assert_array_equal(A[i], coupled_model(p, x).A)


def test_output_rows():
    p = ElevatorParams()
    sys = coupled_model(p, 0.0)
    k1, k2 = p.rope_stiffness(0.0)
    R = p.sheave_radius
    # pure sheave rotation theta = 1e-3 rad: car rope stretched by R theta, cwt rope slackened
    y = sys.C @ np.array([0, 0, 0, 0, 1e-3, 0.0])
    assert y[3] == pytest.approx(k2 * R * 1e-3)     # extra car-rope tension
    assert y[4] == pytest.approx(-k1 * R * 1e-3)    # counterweight-rope tension drops
    y = sys.C @ np.array([0, 0, 0, 0, 0, 2.0])
    assert y[0] == pytest.approx(2.0 * R)            # rim speed R omega
