"""The commissioning excitation (:mod:`elevator_analysis.simulation.excitation`): its record,
its coefficients from a case's excitation, and its step, the torque it superimposes on the
drive's command at one sample (docs: theory/identification, Excitation)."""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis._kernels.common import jit, law

__all__ = ["EXCITATION_DTYPE", "NONE", "PRBS", "CHIRP", "PRBS_TAPS", "excitation_setup",
           "excitation_step", "excitation_series"]

NONE, PRBS, CHIRP = 0, 1, 2
"""Kinds of an excitation record."""

PRBS_TAPS = {2: 0x3, 3: 0x6, 4: 0xC, 5: 0x14, 6: 0x30, 7: 0x60, 8: 0xB8, 9: 0x110,
             10: 0x240, 11: 0x500, 12: 0xE08, 13: 0x1C80, 14: 0x3802, 15: 0x6000,
             16: 0xD008, 17: 0x12000, 18: 0x20400, 19: 0x72000, 20: 0x90000}
"""Feedback masks of maximal-length Galois shift registers of 2 … 20 bits (period
``2**n − 1``; the standard table of maximal-length taps)."""

EXCITATION_DTYPE = np.dtype([
    # kind (NONE, PRBS, CHIRP), the sample counter, the first and the end sample of the
    # window, the amplitude [N·m]
    ("kind", np.int64), ("k", np.int64), ("k0", np.int64), ("k1", np.int64),
    ("amplitude", np.float64),
    # PRBS: the register, its feedback mask, samples per bit and the samples left of this bit
    ("register", np.int64), ("taps", np.int64), ("hold", np.int64), ("left", np.int64),
    ("level", np.float64),
    # chirp: 2π f0 h [rad], ln(f1/f0)/(window samples) [-] (0: f0 = f1)
    ("w0", np.float64), ("rate", np.float64),
], align=True)
"""One run's excitation: kind, sample counter, window ``[k0, k1)``, amplitude [N·m]; the
PRBS register; the chirp's start phase rate and its logarithmic sweep rate."""


def excitation_setup(rec, excitations, h: float) -> None:
    """Fill (B,) excitation records from one :class:`~elevator_analysis.simulation.
    excitation.Excitation` (or ``None``) per run, at sample period ``h`` [s]."""
    for r, e in enumerate(excitations):
        if e is None or e.amplitude == 0.0:
            continue
        rec.kind[r] = PRBS if e.kind == "prbs" else CHIRP
        rec.amplitude[r] = e.amplitude
        k0 = int(round(e.start / h))
        n = e.window_samples(h)
        rec.k0[r], rec.k1[r] = k0, k0 + n
        if e.kind == "prbs":
            bits, hold = e.prbs_shape(h)
            rec.taps[r] = PRBS_TAPS[bits]
            rec.hold[r] = hold
            rec.register[r] = 1 + e.seed % (2 ** bits - 1)
        else:
            f0, f1 = e.band
            rec.w0[r] = 2.0 * math.pi * f0 * h
            rec.rate[r] = math.log(f1 / f0) / n if f1 != f0 else 0.0


@law
def excitation_step(x):
    """The excitation torque [N·m] at this sample, then the counter moves on.

    PRBS: ``± amplitude``, the register's low bit, each bit held ``hold`` samples (a Galois
    register steps ``r ← (r >> 1) ^ (taps if r & 1)``). Chirp: ``amplitude sin φ`` with the
    logarithmic sweep ``φ_k = w0 (e^{rate·j} − 1)/rate``, ``j = k − k0`` (``w0 j`` when
    ``rate = 0``), so the instantaneous frequency runs from ``f0`` to ``f1`` over the window.
    Zero outside the window ``[k0, k1)``.
    """
    k = x.k
    x.k = k + 1
    if k < x.k0 or k >= x.k1:
        return 0.0
    if x.kind == PRBS:
        if x.left == 0:
            r = x.register
            bit = r & 1
            r = r >> 1
            if bit:
                r = r ^ x.taps
            x.register = r
            x.level = x.amplitude if bit else -x.amplitude
            x.left = x.hold
        x.left -= 1
        return x.level
    j = float(k - x.k0)
    if x.rate == 0.0:
        phase = x.w0 * j
    else:
        phase = x.w0 * math.expm1(x.rate * j) / x.rate
    return x.amplitude * math.sin(phase)


@jit
def excitation_series(x, n, out):
    """``n`` samples of :func:`excitation_step` from the record ``x`` into ``out``."""
    for k in range(n):
        out[k] = excitation_step(x)
