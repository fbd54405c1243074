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
row constants ``OBS_*``, ``LAW_*`` and ``PL_*`` (defined in :mod:`._laws`), because every
array in a tuple costs a reference count each time a compiled law passes the tuple on:
measured 0.6 µs per call for sixty arrays against 0.17 µs for ten, at one run.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._laws import (  # noqa: F401 - the layout lives beside the laws that use it
    FOSMC_KIND,
    LAW_ACTIVE,
    LAW_D_HAT,
    LAW_GAIN_ROWS,
    LAW_K1,
    LAW_K2,
    LAW_K3,
    LAW_K4,
    LAW_MEMORY,
    LAW_P1,
    LAW_P2,
    LAW_PHI,
    LAW_S,
    LAW_STATE_ROWS,
    LAW_U,
    LAW_U_UNSAT,
    OBS_A_HB,
    OBS_A_HG,
    OBS_A_LIN,
    OBS_A_PH,
    OBS_A_PL,
    OBS_CORR,
    OBS_D_HAT,
    OBS_ERROR,
    OBS_GAIN_ROWS,
    OBS_H2RATE,
    OBS_HA,
    OBS_HB,
    OBS_HG,
    OBS_KNOWN,
    OBS_LIN,
    OBS_PH,
    OBS_PL,
    OBS_S,
    OBS_STATE_ROWS,
    OBS_THETA_H,
    PISMC_KIND,
    PL_COULOMB,
    PL_GRAVITY,
    PL_INV_DU,
    PL_INV_SMOOTHING,
    PL_L1S,
    PL_L2S,
    PL_LAST,
    PL_OFFSET,
    PL_RADIUS,
    PL_ROWS,
    ExternalPart,
)

__all__ = ["SoeState", "ObserverState", "LawState", "PlantState", "Logs", "ExternalPart",
           "FOSMC_KIND", "PISMC_KIND", "empty_soe", "empty_observer", "uniform"]
# and the row names OBS_*, LAW_*, PL_* of the packed arrays, defined in ._laws: numba
# freezes them into its compiled code and checks only that file's stamp for a stale cache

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
