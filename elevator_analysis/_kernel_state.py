"""Explicit state of every closed-loop block, as named tuples of arrays (for :mod:`._laws`).

Each block class (:class:`~elevator_analysis.fractional.FractionalOperator`,
:class:`~elevator_analysis.observer.FASMO`, the controllers of
:mod:`~elevator_analysis.controllers`, :class:`~elevator_analysis.plant.SampledPlant`) keeps
its gains and its state in one of these tuples. The tuples are immutable; the arrays in them
are not: the laws of :mod:`._laws` update the state arrays in place. The same tuple is used
whether the laws run as numpy or compiled by numba, so the fields have fixed types: every
per-run quantity is a C-contiguous float64 array of shape ``(n,)`` (a gain or exponent that
is the same for every run is broadcast), flags are ``bool``, counts ``int``. A block that
has no use for a field holds an empty array there (numba needs one type for all blocks).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

__all__ = ["SoeState", "ObserverState", "LawState", "PlantState", "Logs", "ExternalPart",
           "FOSMC_KIND", "PISMC_KIND", "empty_soe", "empty_observer", "uniform"]

FOSMC_KIND = 0
"""``LawState.kind`` of FOSMC (with or without observer)."""
PISMC_KIND = 1
"""``LawState.kind`` of PISMC."""


class SoeState(NamedTuple):
    """Sum-of-exponentials Grünwald–Letnikov operator (``FractionalOperator`` "soe").

    ``state`` rows ``[0, n_exp)`` are the exponentials; for a derivative the remaining
    ``k0`` rows hold the newest samples, which take the exact head weights.
    """

    state: np.ndarray       # (n_exp + k0, n) exponentials, then the newest k0 samples
    decay: np.ndarray       # (n_exp,) per-sample decay of each exponential [-]
    coef: np.ndarray        # (n_exp + k0,) weight of each row, h^{-γ} included
    n_exp: int              # number of exponentials


class ObserverState(NamedTuple):
    """FASMO (spec §5): gains of the sampled update and its state, shape (n,) each."""

    c_v: float              # 1/hold [1/s]: weight of v_k in the measured disturbance
    c_vp: float             # decay/hold [1/s]: weight of v_{k-1}
    b: float                # control gain R/J [m/s² per N·m]
    h: float                # sample period [s]
    explicit: bool          # explicit Euler instead of the semi-implicit update
    auxiliary: bool         # propagate the auxiliary error e_o (diagnostics)
    lin: np.ndarray         # 1 + h α2 [-]
    ha: np.ndarray          # h α2 [-]
    hb: np.ndarray          # h β2
    hg: np.ndarray          # h γ2
    ph: np.ndarray          # ϕ2 [-]
    pl: np.ndarray          # φ2 [-]
    phu: float              # ϕ2 when it is the same for every run, else NaN
    plu: float              # φ2 likewise
    h2rate: np.ndarray      # h² ϑ [s]
    a_lin: np.ndarray       # α1 (auxiliary only, else empty)
    a_hb: np.ndarray        # β1
    a_hg: np.ndarray        # γ1
    a_ph: np.ndarray        # ϕ1 − 1
    a_pl: np.ndarray        # φ1 − 1
    a_phu: float            # ϕ1 − 1 when it is the same for every run, else NaN
    a_plu: float            # φ1 − 1 likewise
    d_hat: np.ndarray       # state: D̂ [m/s²]
    s: np.ndarray           # state: s_o of the last step [m/s²]
    corr: np.ndarray        # state: D̂_k − D̂_{k−1} of the last step [m/s²]
    known: np.ndarray       # state: D̂_{k−1} + (decay/hold) v_{k−1} [m/s²]
    theta_h: np.ndarray     # state: h Θ̂ (+ 1e-300) [m/s²]
    error: np.ndarray       # state: e_o [m/s] (auxiliary only, else empty)
    first: np.ndarray       # state: (1,) bool, True until the first measurement is seen


class LawState(NamedTuple):
    """A speed controller acting on the runs ``[lo, hi)`` of a batch (FOSMC or PISMC)."""

    kind: int               # FOSMC_KIND or PISMC_KIND
    lo: int                 # first run of the batch this law drives
    hi: int                 # one past its last run
    a: float                # nominal H/J [1/s]
    inv_b: float            # nominal J/R [N·m per m/s²]
    tmax: float             # torque limit of the law [N·m]
    inv_h: float            # 1/h [1/s]
    h: float                # h [s]
    has_observer: bool      # FOSMC + FASMO
    operator_derivative: bool  # FOSMC: D^{1−α0} from its own operator
    k1: np.ndarray          # FOSMC ρ k1; PISMC k_p
    k2: np.ndarray          # FOSMC ρ k2; PISMC k_i
    p1: np.ndarray          # FOSMC α1 (PISMC: unused)
    p2: np.ndarray          # FOSMC α2 (PISMC: unused)
    p1u: float              # α1 when it is the same for every run, else NaN
    p2u: float              # α2 likewise
    k3: np.ndarray          # FOSMC k3; PISMC k_i/k_p
    k4: np.ndarray          # switching gain k4 or K [m/s²]
    phi: np.ndarray         # boundary layer max(φ, 1e-200) [m/s]
    u: np.ndarray           # state: saturated torque held since the last sample [N·m]
    active: np.ndarray      # state: 1.0 integrate, 0.0 frozen (anti-windup)
    memory: np.ndarray      # state: FOSMC I_{k−1} [m/s]; PISMC ∫e dt [m]
    s: np.ndarray           # last: sliding variable [m/s]
    d_hat: np.ndarray       # last: observer estimate [m/s²] (zeros without observer)
    u_unsat: np.ndarray     # last: torque before saturation [N·m]
    integral: SoeState      # FOSMC: ρ-free I^{α0}; PISMC: empty
    derivative: SoeState    # FOSMC "operator": D^{1−α0}; else empty
    observer: ObserverState  # FOSMC + FASMO; else empty


class PlantState(NamedTuple):
    """The sampled physical plant of :class:`~elevator_analysis.plant.SampledPlant`."""

    z: np.ndarray           # (B, 8): state x (0–5), then net torque / car and rim accel.
    z_next: np.ndarray      # (B, 8) work array
    radius: np.ndarray      # R [m]
    inv_smoothing: np.ndarray  # 1/ω_s [s/rad]
    coulomb: np.ndarray     # T_c [N·m]
    gravity_torque: np.ndarray  # T_g [N·m]
    L1s: np.ndarray         # counterweight rope length at the bottom landing [m]
    L2s: np.ndarray         # car rope length at the bottom landing [m]
    inv_du: np.ndarray      # 1/Δu of each run's grid [-]
    offset: np.ndarray      # −u0/Δu [-]
    last: np.ndarray        # (B,) float: index of each run's last grid interval
    base: np.ndarray        # (B,) int64: first table row of each run
    table: np.ndarray       # (rows, 64) node matrices
    dtable: np.ndarray      # (rows, 64) differences to the next node


class Logs(NamedTuple):
    """Per-sample logs of a chunk of the time loop, shape (samples, B) each."""

    v_sheave: np.ndarray
    v_meas: np.ndarray
    v_car: np.ndarray
    x_car: np.ndarray
    a_car: np.ndarray
    a_sheave: np.ndarray
    torque: np.ndarray
    d_hat: np.ndarray
    s: np.ndarray


class ExternalPart(NamedTuple):
    """A controller that is not one of the toolkit's laws, driving runs ``[lo, hi)``.

    Any object with the block interface (``reset``, ``step(t, v_ref, a_ref, v_meas)``,
    ``last``) runs through this; only the numpy backend can call it.
    """

    controller: Any
    lo: int
    hi: int


def _f(n: int) -> np.ndarray:
    return np.zeros(n)


def empty_soe(n: int) -> SoeState:
    """The operator slot of a law that has no such operator (never stepped).

    Its state has the strided layout of a real operator's (``fractional._zeros``: two rows
    of an ``(2, n + 1)`` array, so never contiguous), because numba types an array by its
    layout and every law of a batch must have one type.
    """
    return SoeState(np.zeros((2, n + 1))[:, :n], _f(0), _f(2), 0)


def empty_observer(n: int) -> ObserverState:
    """The observer slot of a law without observer (its ``d_hat`` is zeros (n,))."""
    e = _f(0)
    nan = float("nan")
    return ObserverState(0.0, 0.0, 0.0, 0.0, False, False, e, e, e, e, e, e, nan, nan, e,
                         e, e, e, e, e, nan, nan, _f(n), e, e, e, e, e,
                         np.zeros(1, dtype=bool))


def uniform(x: np.ndarray) -> float:
    """The common value of an exponent array, or NaN if its runs differ.

    A uniform exponent is applied as a Python float, so that numpy takes its fast paths
    (``x ** 0.5`` is ``sqrt``, ``x ** 2.0`` is ``square``).
    """
    if x.size and np.all(x == x[0]):
        return float(x[0])
    return float("nan")
