"""Linear models of the rope-elastic traction elevator (docs: theory/model, The plant).

State ``x = [x1, ẋ1, x2, ẋ2, θ, θ̇]``:

* ``x1`` counterweight displacement along its rope, positive downward [m];
* ``x2`` car displacement, positive upward [m];
* ``θ`` sheave angle, positive when the car is hoisted [rad] (the paper's ``x3``).

Rope stretches from the static stretch are ``δ1 = Rθ − x1`` and ``δ2 = Rθ − x2``, and

* (1) ``m_w ẍ1 = k1 δ1 + c1 δ̇1``
* (2) ``m_car ẍ2 = k2 δ2 + c2 δ̇2``
* (3) ``J θ̈ = −H θ̇ + T_e − T_d``

with ``T_d = R(k1 δ1 + c1 δ̇1) + R(k2 δ2 + c2 δ̇2) + T_load`` in the physical plant and
``T_load = T_g + T_f + T_ext`` (gravity imbalance, Coulomb friction, external torque).

Two linear models are offered, both :class:`control.StateSpace` with named signals:

``paper_model``
    Eq. (1)–(3) as the paper writes them: the sheave row is ``[0 … 0 −H/J]``, uncoupled from
    the ropes, with inputs ``[T_e, T_d]``. The controller and observer are designed on it.
``coupled_model``
    The physical plant linearised: the rope reactions act on the sheave; inputs
    ``[T_e, T_load]``. It has a rigid-body eigenvalue at 0.

:func:`coupled_state_matrices` is the single place where the coupled dynamics are written; it
broadcasts over arrays of parameters so that the batch simulator uses the same law.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

import elevator_analysis._kernels as K
from elevator_analysis.errors import check_range
from elevator_analysis.model.params import ElevatorParams

if TYPE_CHECKING:
    import control

__all__ = [
    "PlantRecords",
    "STATE_NAMES",
    "OUTPUT_NAMES",
    "coupled_state_matrices",
    "coupled_model",
    "paper_model",
    "zoh_matrices",
    "SampledPlant",
    "DEFAULT_GRID_STEP",
]

STATE_NAMES = ["x_cwt", "v_cwt", "x_car", "v_car", "theta", "omega"]
"""State names: counterweight position/velocity [m, m/s], car position/velocity [m, m/s],
sheave angle [rad] and sheave speed [rad/s]."""

OUTPUT_NAMES = ["v_sheave", "v_car", "a_car", "F_car_rope", "F_cwt_rope", "x_car"]
"""Output names: rim speed ``Rθ̇`` [m/s], car speed [m/s], car acceleration [m/s²], dynamic
tension of the car rope ``k2 δ2 + c2 δ̇2`` [N], dynamic tension of the counterweight rope
``−(k1 δ1 + c1 δ̇1)`` [N] (tension above static), car position [m]."""


class PlantRecords(NamedTuple):
    """The plants of a batch (:meth:`SampledPlant.prepare`): the (B,) per-run records and the
    node matrices and their differences that every run's row index points into."""

    records: np.recarray
    table: np.ndarray
    dtable: np.ndarray


def coupled_state_matrices(
    counterweight_mass,
    car_mass,
    sheave_inertia,
    viscous_friction,
    sheave_radius,
    k_cwt,
    k_car,
    c_cwt,
    c_car,
    *,
    sheave_coupled: bool = True,
):
    """State and input matrices of the elevator, broadcast over parameter arrays.

    Parameters
    ----------
    counterweight_mass, car_mass : float or array
        ``m_w`` and ``m_car`` (car plus payload) [kg].
    sheave_inertia : float or array
        ``J`` [kg·m²].
    viscous_friction : float or array
        ``H`` [N·m·s/rad].
    sheave_radius : float or array
        ``R`` [m].
    k_cwt, k_car : float or array
        Rope stiffness ``k1`` (counterweight side) and ``k2`` (car side) [N/m].
    c_cwt, c_car : float or array
        Rope damping ``c1``, ``c2`` [N·s/m].
    sheave_coupled : bool
        ``True`` for the physical plant (rope reactions act on the sheave); ``False`` for the
        paper's model whose sheave row is ``[0 … 0 −H/J]``.

    Returns
    -------
    A : ndarray, shape (..., 6, 6)
    B : ndarray, shape (..., 6, 2)
        Columns: drive torque ``T_e`` and the load torque (``T_load`` or ``T_d``) [N·m], both
        entering the sheave row with ``+1/J`` and ``−1/J``.

    Examples
    --------
    >>> A, B = coupled_state_matrices(1800, 1000, 25, 8, 0.26, 7.6e6, 5.8e5, 1.3e4, 990)
    >>> A.shape, B.shape
    ((6, 6), (6, 2))
    """
    mw, mc, J, H, R, k1, k2, c1, c2 = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (
            counterweight_mass, car_mass, sheave_inertia, viscous_friction, sheave_radius,
            k_cwt, k_car, c_cwt, c_car))
    )
    shape = mw.shape
    A = np.zeros(shape + (6, 6))
    B = np.zeros(shape + (6, 2))
    # kinematics
    A[..., 0, 1] = 1.0
    A[..., 2, 3] = 1.0
    A[..., 4, 5] = 1.0
    # (1) counterweight: m_w ẍ1 = k1 (Rθ − x1) + c1 (Rθ̇ − ẋ1)
    A[..., 1, 0] = -k1 / mw
    A[..., 1, 1] = -c1 / mw
    A[..., 1, 4] = k1 * R / mw
    A[..., 1, 5] = c1 * R / mw
    # (2) car: m_car ẍ2 = k2 (Rθ − x2) + c2 (Rθ̇ − ẋ2)
    A[..., 3, 2] = -k2 / mc
    A[..., 3, 3] = -c2 / mc
    A[..., 3, 4] = k2 * R / mc
    A[..., 3, 5] = c2 * R / mc
    # (3) sheave: J θ̈ = −H θ̇ + T_e − [R(k1 δ1 + c1 δ̇1) + R(k2 δ2 + c2 δ̇2)] − T_load
    A[..., 5, 5] = -H / J
    if sheave_coupled:
        A[..., 5, 0] = R * k1 / J
        A[..., 5, 1] = R * c1 / J
        A[..., 5, 2] = R * k2 / J
        A[..., 5, 3] = R * c2 / J
        A[..., 5, 4] = -R * R * (k1 + k2) / J
        A[..., 5, 5] = -(H + R * R * (c1 + c2)) / J
    B[..., 5, 0] = 1.0 / J
    B[..., 5, 1] = -1.0 / J
    return A, B


def _matrices(params: ElevatorParams, car_position: float, sheave_coupled: bool):
    k1, k2 = params.rope_stiffness(car_position)
    c1, c2 = params.rope_damping(car_position)
    m_w, m_car, J = params.lumped_masses(car_position)    # rope masses lumped
    return coupled_state_matrices(
        m_w, m_car, J, params.viscous_friction, params.sheave_radius, k1, k2, c1, c2,
        sheave_coupled=sheave_coupled,
    ), (k1, k2, c1, c2)


def _outputs(params: ElevatorParams, A: np.ndarray, B: np.ndarray, ropes) -> tuple:
    k1, k2, c1, c2 = ropes
    R = params.sheave_radius
    C = np.zeros((6, 6))
    D = np.zeros((6, 2))
    C[0, 5] = R                                   # rim speed R θ̇
    C[1, 3] = 1.0                                 # car speed ẋ2
    C[2, :] = A[3, :]                             # car acceleration ẍ2
    D[2, :] = B[3, :]
    C[3, :] = [0.0, 0.0, -k2, -c2, k2 * R, c2 * R]     # k2 δ2 + c2 δ̇2
    C[4, :] = [k1, c1, 0.0, 0.0, -k1 * R, -c1 * R]     # −(k1 δ1 + c1 δ̇1)
    C[5, 2] = 1.0                                 # car position
    return C, D


def paper_model(params: ElevatorParams | None = None, car_position: float = 0.0
                ) -> control.StateSpace:
    """The paper's nominal model, Eq. (1)–(3), as a :class:`control.StateSpace`.

    The sheave row is ``[0 … 0 −H/J]``: the rope reactions are lumped into the input ``T_d``.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator parameters (nominal by default).
    car_position : float
        Car position above the bottom landing [m], in [0, travel]; sets the rope stiffness.

    Returns
    -------
    control.StateSpace
        States :data:`STATE_NAMES`, inputs ``["T_e", "T_d"]`` [N·m], outputs
        :data:`OUTPUT_NAMES`.

    Examples
    --------
    >>> sys = paper_model()
    >>> sys.input_labels
    ['T_e', 'T_d']
    """
    params = params or ElevatorParams()
    (A, B), ropes = _matrices(params, car_position, sheave_coupled=False)
    C, D = _outputs(params, A, B, ropes)
    import control  # lazy: the simulator never needs python-control

    return control.ss(A, B, C, D, states=STATE_NAMES, inputs=["T_e", "T_d"],
                      outputs=OUTPUT_NAMES, name="paper_model")


def coupled_model(params: ElevatorParams | None = None, car_position: float = 0.0
                  ) -> control.StateSpace:
    """The physical plant linearised, the rope reactions acting on the sheave.

    Parameters
    ----------
    params : ElevatorParams, optional
        Elevator parameters (nominal by default).
    car_position : float
        Car position above the bottom landing [m], in [0, travel]; sets the rope stiffness.

    Returns
    -------
    control.StateSpace
        States :data:`STATE_NAMES`, inputs ``["T_e", "T_load"]`` [N·m] with
        ``T_load = T_g + T_f + T_ext``, outputs :data:`OUTPUT_NAMES`.

    Examples
    --------
    >>> import numpy as np
    >>> sys = coupled_model()
    >>> bool(np.min(np.abs(sys.poles())) < 1e-9)   # rigid-body eigenvalue at 0
    True
    """
    params = params or ElevatorParams()
    (A, B), ropes = _matrices(params, car_position, sheave_coupled=True)
    C, D = _outputs(params, A, B, ropes)
    import control  # lazy: the simulator never needs python-control

    return control.ss(A, B, C, D, states=STATE_NAMES, inputs=["T_e", "T_load"],
                      outputs=OUTPUT_NAMES, name="coupled_model")


# ============================================================================ sampled plant
# Owned by the simulator. The exact ZOH discretisation of the physical coupled plant, with the
# rope stiffness following the car, tabulated over the car positions a run visits.

DEFAULT_GRID_STEP = 0.02
"""Default spacing of the stiffness grid in ``u = ln(L1/L2)`` [-] (see :class:`SampledPlant`)."""


def _rope_lengths_from_u(u, L1s, L2s):
    """Car position [m] where ``ln(L1/L2) = u`` with ``L1 = L1s + p`` and ``L2 = L2s - p``."""
    r = np.exp(u)
    return (r * L2s - L1s) / (1.0 + r)


def _continuous(params: ElevatorParams, car_position):
    """Coupled ``A``, ``B`` [..., 6, 6/2] of the physical plant at car position(s) [m].

    Both rope lengths follow the car position (``L1 = L1_start + p``, ``L2 = L2_start - p``);
    no range check, so that the grid may extend slightly beyond the hoistway.
    """
    p = np.asarray(car_position, dtype=float)
    A, B, _ = _continuous_sets(_Columns.of([params]), p.reshape(1, -1))
    return A.reshape(p.shape + A.shape[-2:]), B.reshape(p.shape + B.shape[-2:])


def _squarings(norm: float) -> int:
    """The squarings that bring a 1-norm ``norm`` to at most 1/4."""
    return max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.25 else 0


class _Columns(NamedTuple):
    """Parameters of S elevators as (S, 1) columns, broadcasting against (S, G) positions."""

    counterweight_mass: np.ndarray
    car_total_mass: np.ndarray
    sheave_inertia: np.ndarray
    viscous_friction: np.ndarray
    sheave_radius: np.ndarray
    rope_axial_stiffness: np.ndarray
    rope_retardation_time: np.ndarray
    counterweight_rope_length_start: np.ndarray
    car_rope_length_start: np.ndarray
    rope_linear_mass: np.ndarray
    compensation_linear_mass: np.ndarray

    @classmethod
    def of(cls, params) -> _Columns:
        return cls(*(np.array([getattr(q, f) for q in params], dtype=float)[:, None]
                     for f in cls._fields))


def _lumped_sets(P: _Columns, x: np.ndarray):
    """:meth:`ElevatorParams.lumped_masses` of S elevators at (S, G) positions, elementwise
    the same operations (the parameters themselves for massless ropes)."""
    L1 = P.counterweight_rope_length_start + x
    L2 = P.car_rope_length_start - x
    mu, mc, R = P.rope_linear_mass, P.compensation_linear_mass, P.sheave_radius
    massless = (mu == 0.0) & (mc == 0.0)
    shape = np.broadcast_shapes(x.shape, mu.shape)
    if massless.all():
        return tuple(np.broadcast_to(v, shape)
                     for v in (P.counterweight_mass, P.car_total_mass, P.sheave_inertia))
    return tuple(np.where(massless, np.broadcast_to(plain, shape), lumped) for plain, lumped in (
        (P.counterweight_mass, P.counterweight_mass + mu * L1 / 3.0 + mc * L2),
        (P.car_total_mass, P.car_total_mass + mu * L2 / 3.0 + mc * L1),
        (P.sheave_inertia, P.sheave_inertia + R * R * (2.0 / 3.0) * mu * (L1 + L2))))


def _continuous_sets(P: _Columns, p: np.ndarray):
    """Coupled ``A``, ``B`` of S elevators at (S, G) car positions [m] and the lumped sheave
    inertia, (S, G, ...) (:func:`_continuous` of each)."""
    EA = P.rope_axial_stiffness
    k1 = EA / (P.counterweight_rope_length_start + p)
    k2 = EA / (P.car_rope_length_start - p)
    tau = P.rope_retardation_time
    m_w, m_car, J = _lumped_sets(P, p)
    A, B = coupled_state_matrices(m_w, m_car, J, P.viscous_friction, P.sheave_radius, k1, k2,
                                  tau * k1, tau * k2)
    return A, B, J


def _tables(P: _Columns, h: float, pos: np.ndarray, nodes: np.ndarray,
            table: np.ndarray | None = None, dtable: np.ndarray | None = None):
    """Table rows ``[[Φ, Γ, 0], [A_car, 0, 0], [R A_sheave, R/J, 0]]`` of S elevators at
    (S, G) car positions [m], and their differences to the next node (the ``nodes[j]``-th
    repeated, zero past it), (S, G, 8, 8) each (into ``table``, ``dtable`` when given).

    ``A``, ``b`` are :func:`coupled_state_matrices` (rope masses lumped); ``Φ``, ``Γ`` the
    exponential of the augmented matrix ``[[A h, b h], [0, 0]]`` balanced by
    ``D = diag(1, h, 1, h, R, R h, R h²/J)`` (:func:`zoh_matrices`), by scaling and squaring
    with a degree-12 Taylor polynomial in Horner form, compiled
    (:func:`._kernels.table_expm`): the scaled 1-norm (each elevator's largest over its
    nodes) is at most 1/4, so the truncation error is below ``0.25**13 / 13! ≈ 2e-18``
    relative before squaring.
    """
    S, G = pos.shape
    A, B, J = _continuous_sets(P, pos)
    if not np.array_equal(B[..., 1], -B[..., 0]):  # pragma: no cover - structural invariant
        raise AssertionError("T_e and T_load must enter with opposite signs")
    R = P.sheave_radius
    one = np.ones_like(R)
    d = np.stack([one, one * h, one, one * h, R, R * h, R * h * h / P.sheave_inertia],
                 axis=-1)                                               # (S, 1, 7)
    aug = np.zeros((S, G, 7, 7))
    aug[..., :6, :6] = A * h
    aug[..., :6, 6] = B[..., 0] * h
    work = np.ascontiguousarray(aug * d[..., :, None] / d[..., None, :])
    norms = np.max(np.sum(np.abs(work), axis=-2).reshape(S, -1), axis=1)
    squarings = np.array([_squarings(float(x)) for x in norms], dtype=np.int64)
    table = np.empty((S, G, 8, 8)) if table is None else table
    dtable = np.empty((S, G, 8, 8)) if dtable is None else dtable
    table[..., 6, :6] = A[..., 3, :]
    table[..., 6, 6:] = 0.0
    table[..., 7, :6] = R[..., None] * A[..., 5, :]
    table[..., 7, 6] = R / J
    table[..., 7, 7] = 0.0
    K.table_expm(np.ascontiguousarray(d[:, 0]), work, squarings,
                 np.ascontiguousarray(nodes, dtype=np.int64), table, dtable)
    return table, dtable


def zoh_matrices(params: ElevatorParams, h: float, car_position=0.0):
    """Exact zero-order-hold matrices of the physical plant at fixed car position(s).

    The net sheave torque ``T_e − T_load`` [N·m] is held constant over the sample; since both
    inputs of :func:`coupled_state_matrices` enter the sheave row as ``±1/J``, one column
    suffices. ``Φ = e^{A h}`` and ``Γ = ∫_0^h e^{A s} ds b`` come from the matrix exponential
    of the augmented matrix ``[[A h, b h], [0, 0]]``. Before the exponential the augmented
    matrix is balanced by the diagonal similarity ``diag(1, h, 1, h, R, R h, R h²/J)``
    (positions in metres, velocities in metres per sample, the torque in its effect per
    sample): this is exact algebra and takes the norm from ~80 to ~1.

    Parameters
    ----------
    params : ElevatorParams
        Elevator (payload included).
    h : float
        Sample period [s].
    car_position : float or array
        Car position(s) above the bottom landing [m] setting the rope lengths.

    Returns
    -------
    Phi : ndarray, shape (..., 6, 6)
    Gamma : ndarray, shape (..., 6)
        Response to a net torque of 1 N·m held over ``h``.

    Examples
    --------
    >>> Phi, Gamma = zoh_matrices(ElevatorParams(), 1e-3)
    >>> Phi.shape, Gamma.shape
    ((6, 6), (6,))
    """
    pos = np.asarray(car_position, dtype=float)
    flat = pos.reshape(1, -1)
    if flat.size == 0:
        return np.zeros(pos.shape + (6, 6)), np.zeros(pos.shape + (6,))
    table, _ = _tables(_Columns.of([params]), float(h), flat, np.array([flat.size]))
    Phi = table[0, :, :6, :6].reshape(pos.shape + (6, 6))
    return Phi, table[0, :, :6, 6].reshape(pos.shape + (6,))


_SETS_PER_CHUNK = 32
"""Distinct parameter sets whose stiffness tables are built in one stacked computation (a
chunk of 32 sets of ~100 nodes holds a few MB per intermediate)."""


def _node_tables(P: _Columns, h: float, sets: np.ndarray, nodes: np.ndarray,
                 table: np.ndarray, dtable: np.ndarray) -> None:
    """Stiffness tables of S elevators (:func:`_tables`) at the ``nodes[j]`` grid points
    spanning ``u = ln(L1/L2) ∈ sets[j]`` (``numpy.linspace``); the rows past them repeat the
    last node (never read). Into ``table``, ``dtable`` (S, n_nodes, 8, 8)."""
    u_lo, u_hi = sets[:, :1], sets[:, 1:]
    k = np.arange(table.shape[1], dtype=float)[None, :]
    step = (u_hi - u_lo) / (nodes[:, None] - 1.0)
    u = np.where(step == 0.0, k / (nodes[:, None] - 1.0) * (u_hi - u_lo), k * step) + u_lo
    u = np.where(k >= nodes[:, None] - 1, u_hi, u)    # numpy.linspace ends exactly at u_hi
    r = np.exp(u)
    pos = (r * P.car_rope_length_start - P.counterweight_rope_length_start) / (1.0 + r)
    _tables(P, h, pos, nodes, table, dtable)


class SampledPlant:
    """The physical plant of B runs, advanced by one sample of ``h`` at a time.

    **Model.** Eq. (1)–(3) with the rope reactions acting on the sheave (docs: theory/model, The
    plant), gravity imbalance ``T_g``, Coulomb friction ``T_c tanh(θ̇/ω_s)``, viscous ``H`` and
    an optional external torque. Rope stiffness follows the car: ``k_i = EA/L_i``,
    ``c_i = τ_r k_i``.

    **Propagation.** Exact ZOH: over ``[t_k, t_k + h]`` the drive torque ``T_e,k`` and the
    load torque ``T_load,k = T_g + T_f(θ̇_k) + T_ext(t_k)`` are held at their sample values
    (the ZOH of the friction is the only approximation of the law besides the stiffness
    grid, and is first order in ``h``), and ``x ← Φ(p) x + Γ(p) (T_e − T_load)``.

    **Stiffness grid.** ``Φ``, ``Γ`` are precomputed with one stacked ``expm`` per distinct
    parameter set on a grid uniform in ``u = ln(L1/L2)``, over the car positions the run
    visits (the reference travel ± 1 m). Uniform steps in ``u`` bound the relative change
    of *both* stiffnesses per node by ``Δu`` (``du/dp = 1/L1 + 1/L2``), which matters
    because the counterweight rope starts at 5 m and its stiffness changes fast near the
    bottom. Between nodes the matrices are interpolated linearly (error ``O(Δu²)``; for the
    default ``Δu = 0.02`` the relative stiffness error is about ``Δu²/8 = 5e-5``); outside
    the grid they are extrapolated linearly.

    **One position for both ropes.** The grid variable uses the car position ``x2`` for both
    rope lengths (``L1 = L1_start + x2``), not the counterweight's own ``x1``. They differ by
    ``δ2 − δ1``, a few millimetres (the dynamic stretch of the car rope at 1.5 m/s²), which
    changes ``k1`` by ~1e-3 relative at the bottom landing (5 m rope): a ~1 N·m effect on the
    sheave against a 8000 N·m drive and far below the uncertainty of ``EA``. Tracking both
    would need a two-dimensional table.

    **Rope mass.** With ``rope_linear_mass`` or ``compensation_linear_mass`` set, the
    gravity torque is ``T_g0 + T_g1·x_car``
    (:meth:`~elevator_analysis.model.params.ElevatorParams.gravity_torque_at`) and the masses of
    every node are the lumped ones at its position
    (:meth:`~elevator_analysis.model.params.ElevatorParams.lumped_masses`).

    **Ropes.** Linear Kelvin–Voigt springs that never go slack (the car rope would slack
    only if the car accelerated downward faster than ``g``) and never slip on the sheave.

    **Outputs.** The same table row gives, at the sample instant ``t_k`` (after ``T_e,k`` is
    applied), the car acceleration ``ẍ2`` [m/s²] and the rim acceleration ``R θ̈`` [m/s²]
    of the continuous plant, interpolated like ``Φ``.

    Parameters
    ----------
    params : sequence of ElevatorParams
        One per run (payload included).
    h : float
        Sample period [s].
    position_range : array of shape (B, 2), optional
        Car positions [m] each run may visit; the grid covers them plus 1 m on each side.
        Default: the whole hoistway ``[0, travel]``.
    grid_step : float
        Maximal node spacing in ``u = ln(L1/L2)`` [-], in (0, 1].

    Attributes
    ----------
    z : ndarray, shape (B, 8)
        Current state ``[x1, ẋ1, x2, ẋ2, θ, θ̇]`` in columns 0–5; column 6 holds the net
        torque of the last step and columns 6–7 the outputs (car and rim acceleration).

    Examples
    --------
    >>> p = ElevatorParams()
    >>> plant = SampledPlant([p], 1e-3)
    >>> plant.reset()
    >>> _ = plant.step(np.array([p.gravity_torque]))   # hold the static balance
    >>> float(abs(plant.state).max())
    0.0
    """

    def __init__(self, params, h: float, position_range=None,
                 grid_step: float = DEFAULT_GRID_STEP):
        params = list(params)
        if not params:
            raise ValueError("params must hold at least one ElevatorParams")
        self.h = float(h)
        self.params = params
        # a grid spacing in u = ln(L1/L2); ln(65/5) ≈ 2.6 spans the nominal travel, so 1 is
        # already a coarse grid of a few nodes
        self.grid_step = check_range("grid_step", grid_step, "-", 0.0, 1.0)
        B = self.batch_size = len(params)
        get = lambda name: np.array([getattr(q, name) for q in params], dtype=float)  # noqa: E731
        self.radius = get("sheave_radius")
        self.inertia = get("sheave_inertia")
        self.gravity_torque = np.array([q.gravity_torque for q in params])
        self.coulomb = get("coulomb_friction")
        self.inv_smoothing = 1.0 / get("friction_smoothing_speed")
        self.L1s = get("counterweight_rope_length_start")
        self.L2s = get("car_rope_length_start")
        travel = get("travel")
        if position_range is None:
            rng = np.column_stack([np.zeros(B), travel])
        else:
            rng = np.asarray(position_range, dtype=float).reshape(B, 2)
        lo = np.maximum(rng[:, 0] - 1.0, 0.05 - self.L1s)   # keep ropes >= 5 cm long
        hi = np.minimum(rng[:, 1] + 1.0, self.L2s - 0.05)
        u_lo = np.log((self.L1s + lo) / (self.L2s - lo))
        u_hi = np.log((self.L1s + hi) / (self.L2s - hi))
        # nodes per run from its own range only, so that a run's table does not depend on
        # the other runs of its batch (batch results equal single runs bit for bit)
        counts = np.maximum(2, np.ceil((u_hi - u_lo) / self.grid_step).astype(int) + 1)
        n_nodes = int(counts.max())
        self.n_nodes = n_nodes
        # distinct (params, grid) sets share one table
        keys, index = {}, np.empty(B, dtype=np.intp)
        for r, q in enumerate(params):
            key = (q, float(u_lo[r]), float(u_hi[r]))
            index[r] = keys.setdefault(key, len(keys))
        uniq = list(keys)
        n_uniq = len(uniq)
        tables = np.empty((n_uniq, n_nodes, 8, 8))
        diff = np.empty_like(tables)
        sets = np.array([[ulo, uhi] for _, ulo, uhi in uniq]).reshape(n_uniq, 2)
        nodes = np.maximum(2, np.ceil((sets[:, 1] - sets[:, 0]) / self.grid_step) + 1
                           ).astype(np.int64)
        P = _Columns.of([q for q, _, _ in uniq])
        chunks = [slice(j, min(n_uniq, j + _SETS_PER_CHUNK))
                  for j in range(0, n_uniq, _SETS_PER_CHUNK)]

        def build(c: slice) -> None:
            _node_tables(_Columns(*(v[c] for v in P)), self.h, sets[c], nodes[c], tables[c],
                         diff[c])

        K.in_threads(build, chunks)   # the compiled tables release the GIL
        self.u0 = u_lo.copy()
        self.inv_du = (counts - 1) / (u_hi - u_lo)
        self._table = np.ascontiguousarray(tables.reshape(n_uniq * n_nodes, 64))
        self._dtable = np.ascontiguousarray(diff.reshape(n_uniq * n_nodes, 64))
        self._base = index * n_nodes
        self._last = counts - 2
        self._offset = -self.u0 * self.inv_du
        self.n_tables = n_uniq
        self._rec = K.records(K.PLANT_DTYPE, B)
        rec = K.Fields(self._rec)
        rec.radius = self.radius
        rec.inv_smoothing = self.inv_smoothing
        rec.coulomb = self.coulomb
        # T_g0 + T_g1 x_car: affine in the car position (slope 0 for massless ropes;
        # ElevatorParams.gravity_torque_at derives it for the rope masses)
        coef = np.array([q.gravity_torque_coefficients for q in params])
        rec.gravity0 = coef[:, 0]
        rec.gravity1 = coef[:, 1]
        rec.l1s = self.L1s
        rec.l2s = self.L2s
        rec.inv_du = self.inv_du
        rec.offset = self._offset
        rec.last = self._last
        rec.row0 = self._base

    # ------------------------------------------------------------------ the records
    @classmethod
    def prepare(cls, cases, h: float, *, position_range=None,
                grid_step: float = DEFAULT_GRID_STEP) -> PlantRecords:
        """The per-run records and the shared tables of the plants of a batch of cases, at
        rest at brake release (ropes at their static stretch, all speeds zero).

        Parameters
        ----------
        cases : sequence of Case
            One per run; each run's plant is its case's ``params``.
        h : float
            Sample period [s].
        position_range : array of shape (B, 2), optional
            Car positions [m] each run may visit (see the class).
        grid_step : float
            Maximal node spacing in ``u = ln(L1/L2)`` [-], in (0, 1].

        Returns
        -------
        PlantRecords
            ``(records, table, dtable)``: (B,) :data:`._kernels.PLANT_DTYPE` and the node
            matrices and their differences (rows, 64) that :func:`._kernels.plant_step` reads.

        Examples
        --------
        >>> from elevator_analysis.simulation.cases import Case
        >>> rec, table, dtable = SampledPlant.prepare([Case("a"), Case("b", payload=800.0)],
        ...                                           1e-3)
        >>> rec.shape, table.shape == dtable.shape
        ((2,), True)
        """
        plant = cls([c.params for c in cases], h, position_range, grid_step)
        return PlantRecords(plant._rec, plant._table, plant._dtable)

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Rest at brake release: ropes at their static stretch (δ = 0), all speeds zero."""
        self.z[:] = 0.0
        self._rec.view(np.ndarray)["zn"] = 0.0

    @property
    def z(self) -> np.ndarray:
        """``(B, 8)``: state ``[x1, ẋ1, x2, ẋ2, θ, θ̇]`` in columns 0–5, then the net torque
        of the last step / the outputs (car and rim acceleration) in columns 6–7 (a view of
        the records)."""
        return self._rec.view(np.ndarray)["z"]

    @property
    def state(self) -> np.ndarray:
        """Current state ``(B, 6)`` ``[x1, ẋ1, x2, ẋ2, θ, θ̇]`` (a view)."""
        return self.z[:, :6]

    def load_torque(self, external=None) -> np.ndarray:
        """``T_load = T_g + T_c tanh(θ̇/ω_s) + T_ext`` [N·m] at the current state (new array).

        Parameters
        ----------
        external : array_like, optional
            External torque ``T_ext`` [N·m], (B,) or scalar; zero by default.

        Returns
        -------
        numpy.ndarray
            ``T_load`` [N·m], shape (B,).
        """
        w = self.z[:, K.Z_OMEGA] * self.inv_smoothing
        rec = self._rec
        out = (rec.gravity0 + rec.gravity1 * self.z[:, K.Z_X_CAR]) + self.coulomb * np.tanh(w)
        return out if external is None else out + external

    def step(self, torque, external=None):
        """Hold ``torque`` [N·m] (B,) over one sample and advance the state.

        Parameters
        ----------
        torque : ndarray, shape (B,)
            Applied drive torque ``T_e,k`` [N·m].
        external : ndarray, shape (B,), optional
            External torque ``T_ext(t_k)`` [N·m] (resisting hoisting when positive).

        Returns
        -------
        a_car : numpy.ndarray
            Car acceleration ``ẍ2`` [m/s²] at ``t_k``, a view of shape (B,) valid until the
            next call.
        a_rim : numpy.ndarray
            Rim acceleration ``Rθ̈`` [m/s²] at ``t_k``, likewise.
        """
        B = self.batch_size

        def batch(x):
            return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (B,)))

        ext = np.zeros(B) if external is None else batch(external)
        K.plant_batch(self._rec, self._table, self._dtable, batch(torque), ext)
        z = self.z
        return z[:, K.Z_A_CAR], z[:, K.Z_A_RIM]
