"""The drive as built (:mod:`elevator_analysis.simulation.drive`): its record, its
coefficients from each case's drive, and its two stages of a sample, the measurement
(:func:`measure`) and the torque it applies (:func:`drive_step`)."""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis._kernels.common import jit, law
from elevator_analysis._kernels.excitation import (
    EXCITATION_DTYPE,
    NONE,
    excitation_setup,
    excitation_step,
)
from elevator_analysis._kernels.plant import Z_OMEGA, Z_THETA

__all__ = ["DELAY_SLOTS", "DRIVE_DTYPE", "drive_setup", "drive_step", "drive_series",
           "measure"]

DELAY_SLOTS = 16
"""Slots of the drive's delay line
(:data:`elevator_analysis.simulation.drive.MAX_DELAY_SAMPLES`)."""

DRIVE_DTYPE = np.dtype([
    ("limit", np.float64), ("u_applied", np.float64),
    # encoder: counts per rad (0: ideal), rim speed per count per sample R·(2π/N)/h [m/s],
    # the last count, the low-pass factor exp(−h/τ_f) (0: none) and its state [m/s]
    ("counts_per_rad", np.float64), ("speed_quantum", np.float64), ("count", np.float64),
    ("filter_a", np.float64), ("v_filtered", np.float64),
    # current loop: 1 with a lag, exp(−h/τ), τ(1 − a)/h, the lag's torque at t_k [N·m]
    ("has_lag", np.int64), ("lag_a", np.float64), ("lag_mean", np.float64),
    ("lag_y", np.float64),
    # computation delay [samples], the delay line's next slot and its torques [N·m]
    ("delay", np.int64), ("head", np.int64), ("line", np.float64, (DELAY_SLOTS,)),
    # the commissioning excitation superimposed on the command (kind 0: none)
    ("exc", EXCITATION_DTYPE),
], align=True)
"""One run's drive (:mod:`elevator_analysis.simulation.drive`): torque limit [N·m], the torque it
applied over the last sample, the encoder, the current-loop lag and the delay line
(:func:`drive_step`, :func:`measure`) and the case's excitation; the brake-release
pre-torque is the initial ``lag_y``,
``line`` and ``u_applied``."""


def drive_setup(rec, cases, h: float) -> None:
    """Fill (B,) drive records from each case's ``drive`` and plant (``params``): the torque
    limit [N·m]; the encoder's counts per rad and speed quantum ``R (2π/N)/h`` [m/s], the
    low-pass factor ``exp(−h/τ_f)``; the current loop's ``a = exp(−h/τ)`` and mean factor
    ``τ(1 − a)/h``; the delay; and the held pre-torque in the lag's state and the delay line
    (brake release at t = 0). The ideal drive only saturates (its pre-torque acts on
    nothing). A case's ``excitation`` fills the nested excitation record, whatever the
    drive."""
    excitation_setup(rec["exc"].view(np.recarray),
                     [getattr(c, "excitation", None) for c in cases], h)
    for r, c in enumerate(cases):
        d, limit = c.drive, float(c.params.torque_limit)
        rec.limit[r] = limit
        if d.is_ideal:
            continue
        held = min(max(d.held_torque(c.params), -limit), limit)
        rec.u_applied[r] = held
        if d.encoder_counts_per_rev:
            N = float(d.encoder_counts_per_rev)
            rec.counts_per_rad[r] = N / (2.0 * math.pi)
            rec.speed_quantum[r] = c.params.sheave_radius * (2.0 * math.pi / N) / h
            if d.speed_estimator == "filtered":
                rec.filter_a[r] = math.exp(-h / d.speed_filter_time_constant)
        if d.torque_time_constant > 0.0:
            a = d.lag_factor(h)
            rec.has_lag[r] = 1
            rec.lag_a[r] = a
            rec.lag_mean[r] = d.torque_time_constant * (1.0 - a) / h
            rec.lag_y[r] = held
        rec.delay[r] = d.delay_samples
        rec.line[r, :] = held


@law
def drive_step(d, u_cmd):
    """The torque the drive applies over this sample for the command ``u_cmd`` [N·m].

    The case's excitation, if any, is added to the command first (a commissioning tool
    superimposes it on the torque reference, :func:`excitation_step`). Saturation at
    ``±limit``, then the computation delay (the command leaves the delay line
    ``delay`` samples later), then the current loop: a first-order lag discretised exactly
    for a command held over the sample, ``y ← u + (y − u) a`` with ``a = exp(−h/τ)``; the
    torque applied is the lag's mean over the sample, ``u + (y − u) τ(1 − a)/h``
    (:mod:`elevator_analysis.simulation.drive`). The ideal drive (no delay, no lag) only saturates.
    """
    if d.exc.kind != NONE:
        u_cmd = u_cmd + excitation_step(d.exc)
    u = min(u_cmd, d.limit) if u_cmd == u_cmd else u_cmd
    u = max(u, -d.limit) if u == u else u
    if d.delay > 0:
        j = d.head
        out = d.line[j]
        d.line[j] = u
        d.head = j + 1 if j + 1 < d.delay else 0
        u = out
    if d.has_lag:
        y = d.lag_y
        dy = y - u
        d.lag_y = u + dy * d.lag_a
        u = u + dy * d.lag_mean
    d.u_applied = u
    return u


@jit
def drive_series(d, u_cmd, out):
    """:func:`drive_step` over a whole command sequence ``u_cmd`` into ``out`` [N·m] (the
    torque a logged command applied, for identification)."""
    for k in range(u_cmd.shape[0]):
        out[k] = drive_step(d, u_cmd[k])


@law
def measure(p, d, noise, has_noise):
    """The rim speed ``R θ̇`` [m/s] and the speed the controller sees [m/s].

    The ideal encoder sees ``R θ̇``; an encoder of ``N`` counts/rev rounds ``θ`` to the
    nearest count ``n`` and sees ``(n_k − n_{k−1}) R (2π/N)/h``, optionally through its
    low-pass. ``noise`` is added when ``has_noise``.
    """
    z = p.z
    v = z[Z_OMEGA] * p.radius
    vm = v
    if d.counts_per_rad > 0.0:
        n = math.floor(z[Z_THETA] * d.counts_per_rad + 0.5)
        vm = (n - d.count) * d.speed_quantum
        d.count = n
        if d.filter_a > 0.0:
            vm = vm + (d.v_filtered - vm) * d.filter_a
            d.v_filtered = vm
    if has_noise:
        return v, vm + noise
    return v, vm
