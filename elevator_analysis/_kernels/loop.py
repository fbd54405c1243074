"""The time loop: one run's samples (measure → observe → control → drive → plant → log),
its running metrics and divergence checks, and the batch of runs, one per iteration of a
``numba.prange`` loop."""

from __future__ import annotations

import math

import numba
import numpy as np

from elevator_analysis._jitcache import compiled
from elevator_analysis._kernels.common import jit, law, max_nan
from elevator_analysis._kernels.control import CONTROLLER_DTYPE, control_step
from elevator_analysis._kernels.drive import DRIVE_DTYPE, drive_step, measure
from elevator_analysis._kernels.observer import OBSERVER_DTYPE
from elevator_analysis._kernels.plant import (
    PLANT_DTYPE,
    Z_A_CAR,
    Z_A_RIM,
    Z_THETA,
    Z_V_CAR,
    Z_X_CAR,
    Z_X_CWT,
    plant_step,
)
from elevator_analysis._quantities import SIGNALS

__all__ = ["METRICS_DTYPE", "CHECK_DTYPE", "CAUSES", "RUN_DTYPE", "LOGGED", "LOG_V_SHEAVE",
           "LOG_V_MEAS", "LOG_V_CAR", "LOG_X_CAR", "LOG_A_CAR", "LOG_A_SHEAVE", "LOG_TORQUE",
           "LOG_D_HAT", "LOG_D_TRUE", "LOG_S", "finish", "run_one", "run_batch",
           "run_serial", "sample_measure", "sample_control", "sample_finish"]

METRICS_DTYPE = np.dtype([
    # the controller's nominal model H/J_n, R/J_n, T_g,n (for d_true) and the torque limit
    ("a_nom", np.float64), ("b_nom", np.float64), ("g_nom", np.float64),
    ("sat_limit", np.float64),
    ("n", np.int64), ("sum_abs_e", np.float64), ("sum_sq_e", np.float64),
    ("sum_abs_ec", np.float64), ("sum_sq_ec", np.float64), ("max_e", np.float64),
    ("final_e", np.float64), ("max_u", np.float64), ("tv", np.float64),
    ("u_prev", np.float64), ("n_sat", np.float64), ("sum_sq_d", np.float64),
    # travel direction (±1), largest displacement against it [m], the last car position
    # [m], peak |jerk| [m/s³] over samples 1 … jerk_end, the last a_car [m/s²]
    ("direction", np.float64), ("rollback", np.float64), ("final_x", np.float64),
    ("jerk_end", np.int64), ("start_jerk", np.float64), ("a_prev", np.float64),
    ("inv_h", np.float64),
    # the oscillation window (samples tail_start …, −1: none) and the running mean and sum
    # of squared deviations of the rim-speed error over it (Welford; its count is the
    # samples run since tail_start)
    ("tail_start", np.int64), ("tail_mean", np.float64), ("tail_m2", np.float64),
], align=True)
"""Running sums of one run, reduced to its metrics after the loop."""

CHECK_DTYPE = np.dtype([
    ("speed_bound", np.float64), ("pos_lo", np.float64), ("pos_hi", np.float64),
    ("stretch_bound", np.float64), ("k", np.int64), ("code", np.int64),
    ("value", np.float64),
], align=True)
"""Divergence bounds of one run and, once it diverged, the sample, the cause and the value
(``code``: :data:`CAUSES`; ``k = -1`` while the run is sound)."""

CAUSES = ("", "d_hat", "torque", "speed_nonfinite", "speed", "state", "stretch", "position")
"""Divergence causes by ``code``, in the order they are looked for at a sample."""

RUN_DTYPE = np.dtype([
    ("ctrl", CONTROLLER_DTYPE), ("obs", OBSERVER_DTYPE), ("plant", PLANT_DTYPE),
    ("drive", DRIVE_DTYPE), ("met", METRICS_DTYPE), ("chk", CHECK_DTYPE),
    ("profile", np.int64),
], align=True)
"""One run of the time loop: the records of its blocks, its metrics and checks, and the
index of its reference among the batch's distinct ones."""

LOGGED = tuple(s.name for s in SIGNALS if s.source == "loop")
"""The signals the loop logs, in the order of its log slots: the ``"loop"`` signals of the
one list of signals (:data:`elevator_analysis._quantities.SIGNALS`)."""

(LOG_V_SHEAVE, LOG_V_MEAS, LOG_V_CAR, LOG_X_CAR, LOG_A_CAR, LOG_A_SHEAVE, LOG_TORQUE,
 LOG_D_HAT, LOG_D_TRUE, LOG_S) = (LOGGED.index(n) for n in (
     "v_sheave", "v_meas", "v_car", "x_car", "a_car", "a_sheave", "torque", "d_hat",
     "d_true", "s"))
"""The log slot of each signal :func:`finish` logs (by name, so the list's order is free; a
test checks that it logs every loop signal once)."""



@law
def _log(logs, slot, j, k, value):
    if slot[j] >= 0:
        logs[slot[j], k] = value


@law
def finish(k, u_cmd, v_s, v_m, v_ref, d_hat, s, run, table, dtable, ext, logs, slot):
    """Steps 4–6 of sample ``k`` of one run, from the controller's command ``u_cmd``.

    Returns True while the run is sound (else its ``chk`` record says when and why).
    """
    p, d, m, chk = run.plant, run.drive, run.met, run.chk
    z = p.z
    tq = drive_step(d, u_cmd)
    v_car = z[Z_V_CAR]
    x_car = z[Z_X_CAR]
    plant_step(p, table, dtable, tq, ext)
    a_car = z[Z_A_CAR]
    a_sh = z[Z_A_RIM]
    # true lumped disturbance on the controller's nominal model, of its information level
    # (docs: theory/model, The controlled variable and the nominal model):
    # D_n = a_sheave − (−a v + b (u − T_g,n))
    d_true = (v_s * m.a_nom + a_sh) - m.b_nom * (tq - m.g_nom)
    _log(logs, slot, LOG_V_SHEAVE, k, v_s)
    _log(logs, slot, LOG_V_MEAS, k, v_m)
    _log(logs, slot, LOG_V_CAR, k, v_car)
    _log(logs, slot, LOG_X_CAR, k, x_car)
    _log(logs, slot, LOG_A_CAR, k, a_car)
    _log(logs, slot, LOG_A_SHEAVE, k, a_sh)
    _log(logs, slot, LOG_TORQUE, k, tq)
    _log(logs, slot, LOG_D_HAT, k, d_hat)
    _log(logs, slot, LOG_D_TRUE, k, d_true)
    _log(logs, slot, LOG_S, k, s)
    # running metrics
    e = v_ref - v_s
    ec = v_ref - v_car
    ae = abs(e)
    m.sum_abs_e += ae
    m.sum_sq_e += e * e
    m.sum_abs_ec += abs(ec)
    m.sum_sq_ec += ec * ec
    m.max_e = max_nan(ae, m.max_e)
    m.final_e = ae
    au = abs(tq)
    m.max_u = max_nan(au, m.max_u)
    if m.n > 0:
        m.tv += abs(tq - m.u_prev)
    m.u_prev = tq
    if au >= m.sat_limit * (1.0 - 1e-9):
        m.n_sat += 1.0
    de = d_hat - d_true
    m.sum_sq_d += de * de
    back = -m.direction * x_car
    m.rollback = max_nan(back, m.rollback)
    m.final_x = x_car
    if m.n > 0 and m.n <= m.jerk_end:
        m.start_jerk = max_nan(abs(a_car - m.a_prev) * m.inv_h, m.start_jerk)
    m.a_prev = a_car
    if m.tail_start >= 0 and k >= m.tail_start:
        dev = e - m.tail_mean
        m.tail_mean += dev / float(k - m.tail_start + 1)
        m.tail_m2 += dev * (e - m.tail_mean)
    m.n += 1
    # divergence: the signals of this sample, then the state after it
    code = 0
    value = 0.0
    if not math.isfinite(d_hat):
        code = 1
    elif not math.isfinite(tq):
        code = 2
    elif not math.isfinite(v_s):
        code = 3
    elif abs(v_s) > chk.speed_bound:
        code, value = 4, v_s
    else:
        finite = True
        for i in range(6):
            if not math.isfinite(z[i]):
                finite = False
        if not finite:
            code = 5
        else:
            th = p.radius * z[Z_THETA]
            delta = max(abs(th - z[Z_X_CWT]), abs(th - z[Z_X_CAR]))
            if delta > chk.stretch_bound:
                code, value = 6, delta
            elif z[Z_X_CAR] < chk.pos_lo or z[Z_X_CAR] > chk.pos_hi:
                code, value = 7, z[Z_X_CAR]
    if code:
        chk.k = k
        chk.code = code
        chk.value = value
        return False
    return True


@jit
def run_one(k0, k1, run, ops, table, dtable, vref, aref, noise, ext, logs, slot):
    """Samples ``[k0, k1)`` of one run's time loop (``vref``, ``aref``: its reference, (N,));
    a run that has diverged (``chk.k ≥ 0``) is not stepped."""
    if run.chk.k >= 0:
        return
    c, o = run.ctrl, run.obs
    p, d = run.plant, run.drive
    has_noise = noise.shape[0] > 0
    has_ext = ext.shape[0] > 0
    for k in range(k0, k1):
        v_s, v_m = measure(p, d, noise[k] if has_noise else 0.0, has_noise)
        u_cmd = control_step(c, o, ops, vref[k], aref[k], v_m, d.u_applied)
        if not finish(k, u_cmd, v_s, v_m, vref[k], c.d_hat, c.s, run, table, dtable,
                      ext[k] if has_ext else 0.0, logs, slot):
            for j in range(logs.shape[0]):
                for kk in range(k, logs.shape[1]):
                    logs[j, kk] = np.nan
            return


@compiled(nogil=True, error_model="numpy", parallel=True)
def run_batch(k0, k1, runs, ops, tables, reference, inputs, logs, slot):
    """Samples ``[k0, k1)`` of every run of the batch, one run per iteration of a ``prange``
    loop (:func:`run_one`).

    ``runs`` (B,) :data:`RUN_DTYPE`; ``ops`` (B, 2, 3, rows) the two operators' state, decay
    and weights of each run; ``tables`` the plant's node matrices and their differences
    ``(table, dtable)``; ``reference`` the distinct references ``(vref, aref)``, (P, N) each
    (``runs.profile`` picks a run's); ``inputs`` the measurement noise and the external
    torque ``(noise, ext)``, (B, N) or (B, 0) each; ``logs`` (B, slots, N or 0) and ``slot``
    the log slot of each signal of :data:`LOGGED` (−1: not logged).
    """
    table, dtable = tables
    vref, aref = reference
    noise, ext = inputs
    for r in numba.prange(runs.shape[0]):
        run = runs[r]
        q = run.profile
        run_one(k0, k1, run, ops[r], table, dtable, vref[q], aref[q], noise[r], ext[r],
                logs[r], slot)


@jit
def run_serial(k0, k1, runs, ops, tables, reference, inputs, logs, slot):
    """:func:`run_batch` in one thread: for a single run (no thread pool to start) and in
    processes that must stay fork-safe."""
    table, dtable = tables
    vref, aref = reference
    noise, ext = inputs
    for r in range(runs.shape[0]):
        run = runs[r]
        q = run.profile
        run_one(k0, k1, run, ops[r], table, dtable, vref[q], aref[q], noise[r], ext[r],
                logs[r], slot)


@jit
def sample_measure(k, runs, noise, v_s, v_m):
    """Step 1 of sample ``k`` for every run (the path of a controller written in Python)."""
    has_noise = noise.shape[1] > 0
    for r in range(runs.shape[0]):
        run = runs[r]
        v_s[r], v_m[r] = measure(run.plant, run.drive, noise[r, k] if has_noise else 0.0,
                                 has_noise)


@jit
def sample_control(runs, ops, mask, v_ref, a_ref, v_m, u, d_hat, s):
    """Steps 2–3 for the runs of the toolkit's controllers (``mask``) of the Python path."""
    for r in range(runs.shape[0]):
        if mask[r]:
            run = runs[r]
            c = run.ctrl
            u[r] = control_step(c, run.obs, ops[r], v_ref[r], a_ref[r], v_m[r],
                                run.drive.u_applied)
            d_hat[r] = c.d_hat
            s[r] = c.s


@jit
def sample_finish(k, alive, u, v_s, v_m, v_ref, d_hat, s, runs, tables, ext, logs, slot):
    """Steps 4–6 of sample ``k`` for every sound run of the Python path."""
    table, dtable = tables
    has_ext = ext.shape[1] > 0
    for r in range(runs.shape[0]):
        if not alive[r]:
            continue
        if not finish(k, u[r], v_s[r], v_m[r], v_ref[r], d_hat[r], s[r], runs[r], table,
                      dtable, ext[r, k] if has_ext else 0.0, logs[r], slot):
            alive[r] = False
            for j in range(logs.shape[1]):
                for kk in range(k, logs.shape[2]):
                    logs[r, j, kk] = np.nan
