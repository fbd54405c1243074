"""The closed loop's laws, each written once as scalar numba code over one run's state.

Every per-sample law of the toolkit lives here, and nowhere else:

* :func:`soe_step`, the streaming sum-of-exponentials Grünwald–Letnikov operator
  (``FractionalOperator`` ``"soe"``);
* :func:`observer_step`, FASMO (spec §5);
* :func:`control_step`, the speed controllers FOSMC, PISMC (each with or without the
  observer) and the industrial PI (spec §6);
* :func:`drive_step`, the drive between the controller and the motor;
* :func:`plant_step`, the sampled plant (exact ZOH on the interpolated stiffness tables);
* :func:`run_batch`, the time loop: one run per iteration of a ``numba.prange`` loop.

State and parameters of a run are **records** of numpy structured arrays (one element per
run; the dtypes are defined below): one run is one :data:`RUN_DTYPE` record whose nested
records are its controller, observer, plant, drive, running metrics and divergence checks,
so a law reads ``f.k4`` or writes ``p.integral``. The fractional operators' variable-length
rows are per-run rows of a 4-D array. A run's numbers depend on its own records only, so a
batch equals its runs one by one, bit for bit, by construction.

With ``NUMBA_DISABLE_JIT=1`` the same source runs as plain Python (numpy ``recarray``
records have the same attribute access), for debugging and coverage.

One sample of run ``r`` at ``t_k = k h`` (:func:`sample`):

1. measurement: ``v_k = R θ̇_k``, or the encoder's count difference (+ the run's seeded noise);
2. observer: ``D̂_k`` from ``v_k`` and the torque the drive **applied** over the last sample;
3. controller: the torque command (saturated at the design limit, with anti-windup);
4. drive: the torque applied to the motor (saturation at the true drive's limit, then the
   computation delay and the current-loop lag);
5. plant: hold the torque and the load over ``[t_k, t_{k+1}]``;
6. logs, running metrics and divergence checks.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from elevator_analysis._jitcache import compiled

jit = compiled(nogil=True, error_model="numpy")
"""The one compilation setting of the laws (``error_model="numpy"``: x/0 is inf, not an
exception)."""

law = compiled(nogil=True, error_model="numpy", inline="always")
"""The per-sample laws: inlined into their callers by numba (no call overhead nor reference
counting of array arguments at each sample)."""

# ------------------------------------------------------------------------ the law kinds
FOSMC = 0
"""``kind`` of FOSMC (``has_observer`` selects FOSMC + FASMO)."""
PISMC = 1
"""``kind`` of PISMC (``has_observer`` selects PISMC + FASMO)."""
PI = 2
"""``kind`` of the industrial PI speed controller."""

# -------------------------------------------------------------------------- record types
FOSMC_DTYPE = np.dtype([
    # ρk1, ρk2 [(m/s)^(1−α) s^−α0], α1, α2, k3, k4, φ (≥ 1e-200), 1: D^{1−α0} by its own
    # operator, the last ρ I^{α0} g [m/s]
    ("rho_k1", np.float64), ("rho_k2", np.float64), ("alpha1", np.float64),
    ("alpha2", np.float64), ("k3", np.float64), ("k4", np.float64), ("phi", np.float64),
    ("operator_derivative", np.int64), ("integral", np.float64),
], align=True)
"""FOSMC's gains and state (spec §6)."""

PISMC_DTYPE = np.dtype([
    # k_p, k_i [1/s], k_i/k_p [1/s], K [m/s²], φ (≥ 1e-200), λ [1/s], ∫e dt [m]
    ("k_p", np.float64), ("k_i", np.float64), ("k_i_over_k_p", np.float64),
    ("switching", np.float64), ("phi", np.float64), ("lam", np.float64),
    ("integral", np.float64),
], align=True)
"""PISMC's gains and state (spec §6)."""

PI_DTYPE = np.dtype([
    # k_p [1/s], k_i [1/s²], ∫e dt [m]
    ("k_p", np.float64), ("k_i", np.float64), ("integral", np.float64),
], align=True)
"""The industrial PI's gains and state."""

CONTROLLER_DTYPE = np.dtype([
    ("kind", np.int64), ("has_observer", np.int64),
    # the nominal model: H/J_n [1/s], J_n/R [N·m per m/s²], the feed-forward torque [N·m]
    ("a", np.float64), ("inv_b", np.float64), ("gravity", np.float64),
    ("tmax", np.float64), ("h", np.float64), ("inv_h", np.float64),
    # state: the torque, 1 while integrating (anti-windup), the sliding variable, D̂, the
    # torque before saturation
    ("u", np.float64), ("active", np.float64), ("s", np.float64), ("d_hat", np.float64),
    ("u_unsat", np.float64),
    # the law's own record (the one of ``kind`` is used) and its operators' sizes
    ("fosmc", FOSMC_DTYPE), ("pismc", PISMC_DTYPE), ("pi", PI_DTYPE),
    ("nexp", np.int64, (2,)), ("nrows", np.int64, (2,)),
], align=True)
"""One run's speed controller: its kind, nominal model, state and law record."""

OBSERVER_DTYPE = np.dtype([
    ("c_v", np.float64), ("c_vp", np.float64), ("b", np.float64), ("h", np.float64),
    ("explicit", np.int64), ("auxiliary", np.int64), ("first", np.int64),
    # 1 + hα2, hα2, hβ2, hγ2, ϕ2, φ2, h²ϑ; auxiliary loop α1, β1, γ1, ϕ1 − 1, φ1 − 1
    ("lin", np.float64), ("ha", np.float64), ("hb", np.float64), ("hg", np.float64),
    ("ph", np.float64), ("pl", np.float64), ("h2rate", np.float64),
    ("a_lin", np.float64), ("a_hb", np.float64), ("a_hg", np.float64), ("a_ph", np.float64),
    ("a_pl", np.float64),
    # state: D̂, s_o, the last correction, D̂ + (decay/hold) v_prev, hΘ̂ (+1e-300), e_o
    ("d_hat", np.float64), ("s", np.float64), ("corr", np.float64), ("known", np.float64),
    ("theta_h", np.float64), ("error", np.float64),
], align=True)
"""One run's FASMO observer: its sampled gains and state."""

Z_X_CWT, Z_V_CWT, Z_X_CAR, Z_V_CAR, Z_THETA, Z_OMEGA, Z_A_CAR, Z_A_RIM = range(8)
"""Indices of a plant's ``z``: counterweight position and speed, car position and speed,
sheave angle and speed (the state ``x``); after a step, the net torque and then the car and
rim accelerations at the sample instant."""

PLANT_DTYPE = np.dtype([
    ("radius", np.float64), ("inv_smoothing", np.float64), ("coulomb", np.float64),
    ("gravity0", np.float64), ("gravity1", np.float64),
    ("l1s", np.float64), ("l2s", np.float64), ("inv_du", np.float64), ("offset", np.float64),
    ("last", np.float64), ("row0", np.int64),
    ("z", np.float64, (8,)), ("zn", np.float64, (8,)),
], align=True)
"""One run's plant: ``R`` [m], ``1/ω_s`` [s/rad], ``T_c`` [N·m], the gravity torque
``T_g0 + T_g1·x_car`` [N·m, N·m/m], rope lengths at the bottom landing [m], the grid map
``c = ln(L1/L2)/Δu − u0/Δu``, the last interval and the first table row of the run; its
state ``z`` (:data:`Z_X_CWT` …) and a work row."""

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
], align=True)
"""One run's drive (:mod:`elevator_analysis.simulation.drive`): torque limit [N·m], the torque it
applied over the last sample, the encoder, the current-loop lag and the delay line
(:func:`drive_step`, :func:`measure`); the brake-release pre-torque is the initial ``lag_y``,
``line`` and ``u_applied``."""

METRICS_DTYPE = np.dtype([
    ("a_nom", np.float64), ("b_nom", np.float64), ("sat_limit", np.float64),
    ("n", np.int64), ("sum_abs_e", np.float64), ("sum_sq_e", np.float64),
    ("sum_abs_ec", np.float64), ("sum_sq_ec", np.float64), ("max_e", np.float64),
    ("final_e", np.float64), ("max_u", np.float64), ("tv", np.float64),
    ("u_prev", np.float64), ("n_sat", np.float64), ("sum_sq_d", np.float64),
    # travel direction (±1), largest displacement against it [m], the last car position
    # [m], peak |jerk| [m/s³] over samples 1 … jerk_end, the last a_car [m/s²]
    ("direction", np.float64), ("rollback", np.float64), ("final_x", np.float64),
    ("jerk_end", np.int64), ("start_jerk", np.float64), ("a_prev", np.float64),
    ("inv_h", np.float64),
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

LOGGED = ("v_sheave", "v_meas", "v_car", "x_car", "a_car", "a_sheave", "torque", "d_hat",
          "d_true", "s")
"""The signals the loop logs, in the order of its log slots (they must be the ``"loop"``
signals of :data:`elevator_analysis.simulation.results.SIGNALS`, in order; a test checks it)."""

(LOG_V_SHEAVE, LOG_V_MEAS, LOG_V_CAR, LOG_X_CAR, LOG_A_CAR, LOG_A_SHEAVE, LOG_TORQUE,
 LOG_D_HAT, LOG_D_TRUE, LOG_S) = (LOGGED.index(n) for n in (
     "v_sheave", "v_meas", "v_car", "x_car", "a_car", "a_sheave", "torque", "d_hat",
     "d_true", "s"))
"""The log slot of each signal of :data:`LOGGED`."""


def records(dtype: np.dtype, n: int) -> np.recarray:
    """``n`` zeroed records of ``dtype`` (a ``recarray``, so the laws run as plain Python)."""
    return np.zeros(n, dtype=dtype).view(np.recarray)


class Fields:
    """Attribute access to the fields of a record array, for filling it from Python:
    ``Fields(rec).k4 = value`` is ``rec["k4"][:] = value`` (``recarray``'s own attribute
    access costs several µs per call).

    Examples
    --------
    >>> f = Fields(records(DRIVE_DTYPE, 2))
    >>> f.limit = 8000.0
    >>> f.limit.tolist()
    [8000.0, 8000.0]
    """

    __slots__ = ("_a",)

    def __init__(self, rec: np.ndarray):
        object.__setattr__(self, "_a", rec.view(np.ndarray))

    def __getattr__(self, name: str) -> np.ndarray:
        return self._a[name]

    def __setattr__(self, name: str, value) -> None:
        self._a[name] = value


# ---------------------------------------------------------------------------- helpers
@law
def power(x, p):
    """``x ** p`` [-] for ``x ≥ 0``; 0.5 and 2 by ``sqrt`` and ``x·x`` (as numpy's fast paths)."""
    if p == 0.5:
        return math.sqrt(x)
    if p == 2.0:
        return x * x
    return x ** p


@law
def _max(x, y):
    """``max(x, y)`` that propagates a NaN ``x`` (as ``np.maximum``)."""
    return x if (x >= y or x != x) else y


# ---------------------------------------------------------------- fractional operator
@law
def soe_step(state, decay, coef, m, rows, x):
    """One sample of the streaming sum-of-exponentials GL operator; returns its output.

    ``state[:m]`` are the exponentials; a derivative keeps its newest ``rows − m`` samples in
    ``state[m:rows]`` (exact head weights) and feeds the oldest of them to the exponentials.
    The output is ``Σ coef · state`` summed in row order.
    """
    if rows == m:
        for i in range(m):
            state[i] = state[i] * decay[i] + x
    else:
        xin = state[m]
        for i in range(m):
            state[i] = state[i] * decay[i] + xin
        for i in range(m, rows - 1):
            state[i] = state[i + 1]
        state[rows - 1] = x
    acc = 0.0
    for i in range(rows):
        acc += coef[i] * state[i]
    return acc


@jit
def soe_batch(state, decay, coef, m, rows, x, out):
    """:func:`soe_step` for each row ``b`` of ``state`` (B, rows) with input ``x[b]``."""
    for b in range(x.shape[0]):
        out[b] = soe_step(state[b], decay, coef, m, rows, x[b])


# ---------------------------------------------------------------------------- observer
@law
def observer_step(o, v_meas, u_prev):
    """One sample of FASMO (spec §5, the discretisation of :mod:`.observer`); returns ``D̂_k``.

    ``u_prev`` is the torque applied over the last sample [N·m].
    """
    if o.first:
        o.first = 0
        o.known = o.d_hat + v_meas * o.c_vp
        return o.d_hat
    # s = D̂_{k-1} − D^m_k = [D̂_{k-1} + (decay/hold) v_{k-1}] − v_k/hold + b u_{k-1}
    s = o.known - v_meas * o.c_v + u_prev * o.b
    if o.auxiliary:
        e = o.error
        ae = abs(e) + 1e-300
        pa = power(ae, o.a_ph)
        pb = power(ae, o.a_pl)
        o.error = (e + o.h * s) / (1.0 + o.h * (o.a_lin + o.a_hb * pa + o.a_hg * pb))
    r = abs(s)
    fh = power(r, o.ph)
    fl = power(r, o.pl)
    theta_h = o.theta_h
    if o.explicit:
        sg = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else (0.0 if s == 0.0 else s))
        corr = -sg * (fh * o.hb + fl * o.hg + theta_h + r * o.ha)
    else:
        # s⁺ = s |s| / (|s| + hF):  D̂ += s(|s|/(|s| + hF) − 1)
        corr = (r / (fh * o.hb + fl * o.hg + theta_h + r * o.lin) - 1.0) * s
    o.s = s
    o.corr = corr
    d_hat = o.d_hat + corr
    o.d_hat = d_hat
    o.known = d_hat + v_meas * o.c_vp
    o.theta_h = theta_h + r * o.h2rate
    return d_hat


@jit
def observer_batch(obs, v_meas, u_prev, out):
    """:func:`observer_step` for every run of ``obs``."""
    for b in range(obs.shape[0]):
        out[b] = observer_step(obs[b], v_meas[b], u_prev[b])


# -------------------------------------------------------------------------- controllers
@law
def _fosmc(c, f, ops, v_ref, a_ref, v_meas):
    """FOSMC (spec §6): the acceleration-level command [m/s²] and ``e``."""
    e = v_ref - v_meas
    ae = abs(e)
    g2 = power(ae, f.alpha2)
    g1 = power(ae, f.alpha1)
    ge = math.copysign(f.rho_k2 * g2 + f.rho_k1 * g1, e) * c.active
    nexp, nrows = c.nexp, c.nrows
    i_now = soe_step(ops[0, 0], ops[0, 1], ops[0, 2], nexp[0], nrows[0], ge)  # ρ I^{α0} g
    if f.operator_derivative:
        dg = soe_step(ops[1, 0], ops[1, 1], ops[1, 2], nexp[1], nrows[1], ge)
    else:
        dg = (i_now - f.integral) * c.inv_h       # ρ D^{1−α0} g(e), GL-exact
        f.integral = i_now
    s = e + i_now
    r = abs(s)
    sw = (f.k4 / _max(r, f.phi) + f.k3 * math.sqrt(r)) * s     # k4 sgn(s) + k3|s|^{1/2}s
    c.s = s
    return c.a * v_meas + a_ref + dg + sw, e


@law
def _pismc(c, p, v_ref, a_ref, v_meas):
    """PISMC (spec §6) with the reaching term ``λ s``: the acceleration-level command and
    ``e``."""
    e = v_ref - v_meas
    p.integral += (c.h * e) * c.active            # ∫e dt
    s = p.k_p * e + p.k_i * p.integral
    c.s = s
    acc = c.a * v_meas + a_ref + p.k_i_over_k_p * e + p.switching / _max(abs(s), p.phi) * s
    if p.lam != 0.0:
        acc += p.lam * s
    return acc, e


@law
def _pi(c, q, v_ref, a_ref, v_meas):
    """Industrial PI: the acceleration-level command ``a_ref + k_p e + k_i ∫e`` and ``e``."""
    e = v_ref - v_meas
    q.integral += (c.h * e) * c.active            # ∫e dt
    c.s = e
    return a_ref + q.k_p * e + q.k_i * q.integral, e


@law
def control_step(c, o, ops, v_ref, a_ref, v_meas, u_applied):
    """One sample of a speed controller (with its observer): the saturated torque [N·m].

    The law's acceleration-level command ``acc`` becomes the torque on the nominal model,
    ``u = (J_n/R)(acc − D̂) + T_g,n`` (``inv_b = J_n/R``, ``gravity = T_g,n``), in this one
    place for every law. The observer is fed ``u_applied``, the torque the drive applied over
    the last sample. Saturation at ``±tmax`` with conditional integration: the next sample's
    integrand is frozen when the error pushes further into saturation
    (``(u_unsat − u)·e > 0``).
    """
    d_hat = observer_step(o, v_meas, u_applied) if c.has_observer else 0.0
    if c.kind == FOSMC:
        acc, e = _fosmc(c, c.fosmc, ops, v_ref, a_ref, v_meas)
    elif c.kind == PISMC:
        acc, e = _pismc(c, c.pismc, v_ref, a_ref, v_meas)
    else:
        acc, e = _pi(c, c.pi, v_ref, a_ref, v_meas)
    u_unsat = (acc - d_hat) * c.inv_b + c.gravity
    u = min(u_unsat, c.tmax) if u_unsat == u_unsat else u_unsat
    u = max(u, -c.tmax) if u == u else u
    c.active = 1.0 if (u_unsat - u) * e <= 0.0 else 0.0
    c.u = u
    c.d_hat = d_hat
    c.u_unsat = u_unsat
    return u


@jit
def control_batch(ctrl, obs, ops, v_ref, a_ref, v_meas, u_applied, out):
    """:func:`control_step` for every run of ``ctrl`` (the block classes' ``step``)."""
    for b in range(ctrl.shape[0]):
        out[b] = control_step(ctrl[b], obs[b], ops[b], v_ref[b], a_ref[b], v_meas[b],
                              u_applied[b])


# ------------------------------------------------------------------------------ drive
@law
def drive_step(d, u_cmd):
    """The torque the drive applies over this sample for the command ``u_cmd`` [N·m].

    Saturation at ``±limit``, then the computation delay (the command leaves the delay line
    ``delay`` samples later), then the current loop: a first-order lag discretised exactly
    for a command held over the sample, ``y ← u + (y − u) a`` with ``a = exp(−h/τ)``; the
    torque applied is the lag's mean over the sample, ``u + (y − u) τ(1 − a)/h``
    (:mod:`elevator_analysis.simulation.drive`). The ideal drive (no delay, no lag) only saturates.
    """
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


# ------------------------------------------------------------------------------ plant
@law
def plant_step(p, table, dtable, torque, external):
    """Hold ``torque`` and ``external`` [N·m] over one sample: exact ZOH on the interpolated
    stiffness grid (:class:`~elevator_analysis.model.plant.SampledPlant`).

    The load ``T_g0 + T_g1·x_car + T_c tanh(θ̇/ω_s) + T_ext`` is held at its sample value.
    Afterwards ``z[Z_A_CAR]`` and ``z[Z_A_RIM]`` hold the car and rim accelerations at the
    sample instant.
    """
    z, zn = p.z, p.zn
    pos = z[Z_X_CAR]
    load = math.tanh(z[Z_OMEGA] * p.inv_smoothing) * p.coulomb + (p.gravity0 + p.gravity1 * pos)
    load += external
    z[Z_A_CAR] = torque - load      # the held net torque: the input column of the table rows
    c = math.log((p.l1s + pos) / (p.l2s - pos)) * p.inv_du + p.offset
    # the node, clipped in floating point first (NaN to 0) so it is always in range
    cc = c if c > 0.0 else 0.0
    if cc > p.last:
        cc = p.last
    node = int(cc)
    frac = c - node
    row = p.row0 + node
    for i in range(8):
        acc = 0.0
        for j in range(8):
            acc += (dtable[row, 8 * i + j] * frac + table[row, 8 * i + j]) * z[j]
        zn[i] = acc
    for i in range(8):
        z[i] = zn[i]


@jit
def plant_batch(plant, table, dtable, torque, external):
    """:func:`plant_step` for every run of ``plant``."""
    for b in range(plant.shape[0]):
        plant_step(plant[b], table, dtable, torque[b], external[b])


# ------------------------------------------------------------------------ the sample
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
    # true lumped disturbance on the run's nominal model (spec §4): D = a_sheave − (−a v + b u)
    d_true = (v_s * m.a_nom + a_sh) - m.b_nom * tq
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
    m.max_e = _max(ae, m.max_e)
    m.final_e = ae
    au = abs(tq)
    m.max_u = _max(au, m.max_u)
    if m.n > 0:
        m.tv += abs(tq - m.u_prev)
    m.u_prev = tq
    if au >= m.sat_limit * (1.0 - 1e-9):
        m.n_sat += 1.0
    de = d_hat - d_true
    m.sum_sq_d += de * de
    back = -m.direction * x_car
    m.rollback = _max(back, m.rollback)
    m.final_x = x_car
    if m.n > 0 and m.n <= m.jerk_end:
        m.start_jerk = _max(abs(a_car - m.a_prev) * m.inv_h, m.start_jerk)
    m.a_prev = a_car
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
