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

The per-run gains and states are packed as the rows of a few 2-D arrays, named by the
row constants below, because every array in a tuple costs a reference count each time a
compiled law passes the tuple on: measured 0.6 µs per call for sixty arrays against
0.17 µs for ten, at one run.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

__all__ = ["SoeState", "ObserverState", "LawState", "PlantState", "Logs", "ExternalPart",
           "FOSMC_KIND", "PISMC_KIND", "empty_soe", "empty_observer", "uniform"]
# and the row names OBS_*, LAW_*, PL_* of the packed arrays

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


# Rows of ObserverState.gains
OBS_LIN, OBS_HA, OBS_HB, OBS_HG, OBS_PH, OBS_PL, OBS_H2RATE = range(7)
"""``1 + hα2``, ``hα2``, ``hβ2``, ``hγ2``, ``ϕ2``, ``φ2``, ``h²ϑ`` [s]."""
OBS_A_LIN, OBS_A_HB, OBS_A_HG, OBS_A_PH, OBS_A_PL = range(7, 12)
"""Auxiliary loop: ``α1``, ``β1``, ``γ1``, ``ϕ1 − 1``, ``φ1 − 1``."""
OBS_GAIN_ROWS = 12
# Rows of ObserverState.state
OBS_D_HAT, OBS_S, OBS_CORR, OBS_KNOWN, OBS_THETA_H, OBS_ERROR = range(6)
"""``D̂`` [m/s²]; ``s_o`` of the last step [m/s²]; ``D̂_k − D̂_{k−1}`` [m/s²];
``D̂_{k−1} + (decay/hold) v_{k−1}`` [m/s²]; ``h Θ̂`` (+ 1e-300) [m/s²]; ``e_o`` [m/s]."""
OBS_STATE_ROWS = 6


class ObserverState(NamedTuple):
    """FASMO (spec §5): gains of the sampled update and its state.

    The per-run gains and state are rows of two 2-D arrays (``OBS_*`` row names): a
    compiled law that receives this tuple then touches three arrays, not twenty (numba
    counts a reference on every array of a tuple it passes on).
    """

    c_v: float              # 1/hold [1/s]: weight of v_k in the measured disturbance
    c_vp: float             # decay/hold [1/s]: weight of v_{k-1}
    b: float                # control gain R/J [m/s² per N·m]
    h: float                # sample period [s]
    explicit: bool          # explicit Euler instead of the semi-implicit update
    auxiliary: bool         # propagate the auxiliary error e_o (diagnostics)
    phu: float              # ϕ2 when it is the same for every run, else NaN
    plu: float              # φ2 likewise
    a_phu: float            # ϕ1 − 1 likewise
    a_plu: float            # φ1 − 1 likewise
    gains: np.ndarray       # (OBS_GAIN_ROWS, n)
    state: np.ndarray       # (OBS_STATE_ROWS, n)
    first: np.ndarray       # (1,) bool, True until the first measurement is seen


# Rows of LawState.gains
LAW_K1, LAW_K2, LAW_P1, LAW_P2, LAW_K3, LAW_K4, LAW_PHI = range(7)
"""FOSMC: ``ρk1``, ``ρk2``, ``α1``, ``α2``, ``k3``, ``k4``, ``φ``; PISMC: ``k_p``, ``k_i``,
unused, unused, ``k_i/k_p``, ``K``, ``φ`` (``φ`` floored at 1e-200) [m/s]."""
LAW_GAIN_ROWS = 7
# Rows of LawState.state
LAW_U, LAW_ACTIVE, LAW_MEMORY, LAW_S, LAW_D_HAT, LAW_U_UNSAT = range(6)
"""Torque held since the last sample [N·m]; 1 integrate / 0 frozen (anti-windup); FOSMC
``I_{k−1}`` [m/s] or PISMC ``∫e dt`` [m]; last ``s`` [m/s]; last ``D̂`` [m/s²]; last torque
before saturation [N·m]."""
LAW_STATE_ROWS = 6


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
    p1u: float              # α1 when it is the same for every run, else NaN
    p2u: float              # α2 likewise
    gains: np.ndarray       # (LAW_GAIN_ROWS, n)
    state: np.ndarray       # (LAW_STATE_ROWS, n)
    integral: SoeState      # FOSMC: I^{α0}; PISMC: empty
    derivative: SoeState    # FOSMC "operator": D^{1−α0}; else empty
    observer: ObserverState  # FOSMC + FASMO; else empty


# Rows of PlantState.params
(PL_RADIUS, PL_INV_SMOOTHING, PL_COULOMB, PL_GRAVITY, PL_L1S, PL_L2S, PL_INV_DU, PL_OFFSET,
 PL_LAST) = range(9)
"""``R`` [m]; ``1/ω_s`` [s/rad]; ``T_c`` [N·m]; ``T_g`` [N·m]; rope lengths at the bottom
landing [m]; ``1/Δu`` and ``−u0/Δu`` of each run's grid; index of its last interval."""
PL_ROWS = 9


class PlantState(NamedTuple):
    """The sampled physical plant of :class:`~elevator_analysis.plant.SampledPlant`."""

    z: np.ndarray           # (B, 8): state x (0–5), then net torque / car and rim accel.
    z_next: np.ndarray      # (B, 8) work array
    params: np.ndarray      # (PL_ROWS, B)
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
    """The observer slot of a law without observer (its ``D̂`` row is zeros (n,))."""
    nan = float("nan")
    return ObserverState(0.0, 0.0, 0.0, 0.0, False, False, nan, nan, nan, nan,
                         np.zeros((OBS_GAIN_ROWS, 0)), np.zeros((OBS_STATE_ROWS, n)),
                         np.zeros(1, dtype=bool))


def uniform(x: np.ndarray) -> float:
    """The common value of an exponent array, or NaN if its runs differ.

    A uniform exponent is applied as a Python float, so that numpy takes its fast paths
    (``x ** 0.5`` is ``sqrt``, ``x ** 2.0`` is ``square``).
    """
    if x.size and np.all(x == x[0]):
        return float(x[0])
    return float("nan")
