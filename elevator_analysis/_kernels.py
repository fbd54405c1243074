"""The closed loop's laws, each written once as scalar numba code over one run's state.

Every per-sample law of the toolkit lives here, and nowhere else:

* :func:`soe_step`, the streaming sum-of-exponentials Grünwald–Letnikov operator
  (``FractionalOperator`` ``"soe"``);
* :func:`observer_step`, FASMO (spec §5);
* :func:`control_step`, the speed controllers FOSMC, PISMC (each with or without the
  observer) and the industrial PI (spec §6, issue 12);
* :func:`drive_step`, the drive between the controller and the motor;
* :func:`plant_step`, the sampled plant (exact ZOH on the interpolated stiffness tables);
* :func:`run_batch`, the time loop: one run per iteration of a ``numba.prange`` loop.

State and parameters of a run are **records** of numpy structured arrays (one element per
run; the dtypes are defined below), so a law reads ``c.k4`` or writes ``c.memory``. The
operators' variable-length rows are per-run rows of 2-D arrays. A run's numbers depend on
its own records only, so a batch equals its runs one by one, bit for bit, by construction.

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
CONTROLLER_DTYPE = np.dtype([
    ("kind", np.int64), ("has_observer", np.int64), ("operator_derivative", np.int64),
    # gains (FOSMC: ρk1, ρk2, α1, α2, k3, k4, φ; PISMC: k_p, k_i, k_i/k_p, K, φ, λ;
    # PI: k_p, k_i)
    ("k1", np.float64), ("k2", np.float64), ("p1", np.float64), ("p2", np.float64),
    ("k3", np.float64), ("k4", np.float64), ("phi", np.float64), ("lam", np.float64),
    # nominal model: H/J [1/s], J/R [N·m per m/s²]; PI: J_eq/R [kg·m], weighed T_g [N·m]
    ("a", np.float64), ("inv_b", np.float64), ("inertia_ff", np.float64),
    ("pre_torque", np.float64),
    ("tmax", np.float64), ("h", np.float64), ("inv_h", np.float64),
    # state
    ("u", np.float64), ("active", np.float64), ("memory", np.float64), ("s", np.float64),
    ("d_hat", np.float64), ("u_unsat", np.float64),
], align=True)
"""One run's speed controller: gains, nominal model and state."""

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

PLANT_DTYPE = np.dtype([
    ("radius", np.float64), ("inv_smoothing", np.float64), ("coulomb", np.float64),
    ("gravity0", np.float64), ("gravity1", np.float64),
    ("l1s", np.float64), ("l2s", np.float64), ("inv_du", np.float64), ("offset", np.float64),
    ("last", np.float64), ("row0", np.int64),
], align=True)
"""One run's plant: ``R`` [m], ``1/ω_s`` [s/rad], ``T_c`` [N·m], the gravity torque
``T_g0 + T_g1·x_car`` [N·m, N·m/m], rope lengths at the bottom landing [m], the grid map
``c = ln(L1/L2)/Δu − u0/Δu``, the last interval and the first table row of the run."""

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
    # issue 15: travel direction (±1), largest displacement against it [m], the last car
    # position [m], peak |jerk| [m/s³] over samples 1 … jerk_end, the last a_car [m/s²]
    ("direction", np.float64), ("rollback", np.float64), ("final_x", np.float64),
    ("jerk_end", np.int64), ("start_jerk", np.float64), ("a_prev", np.float64),
    ("inv_h", np.float64),
], align=True)
"""Running sums of one run (:data:`~elevator_analysis.simulation._metrics.METRIC_NAMES`)."""

CHECK_DTYPE = np.dtype([
    ("speed_bound", np.float64), ("pos_lo", np.float64), ("pos_hi", np.float64),
    ("stretch_bound", np.float64), ("k", np.int64), ("code", np.int64),
    ("value", np.float64),
], align=True)
"""Divergence bounds of one run and, once it diverged, the sample, the cause and the value
(``code``: :data:`CAUSES`; ``k = -1`` while the run is sound)."""

CAUSES = ("", "d_hat", "torque", "speed_nonfinite", "speed", "state", "stretch", "position")
"""Divergence causes by ``code``, in the order they are looked for at a sample."""

LOGGED = ("v_sheave", "v_meas", "v_car", "x_car", "a_car", "a_sheave", "torque", "d_hat",
          "d_true", "s")
"""The signals the loop logs, in the order of its log slots (they must be the ``"loop"``
signals of :data:`elevator_analysis.simulation.results.SIGNALS`, in order; a test checks it)."""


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
def _fosmc(c, ops, nexp, nrows, v_ref, a_ref, v_meas, d_hat):
    """FOSMC (spec §6): the torque before saturation and ``e``."""
    e = v_ref - v_meas
    ae = abs(e)
    g2 = power(ae, c.p2)
    g1 = power(ae, c.p1)
    ge = math.copysign(c.k2 * g2 + c.k1 * g1, e) * c.active
    i_now = soe_step(ops[0, 0], ops[0, 1], ops[0, 2], nexp[0], nrows[0], ge)   # ρ I^{α0} g
    if c.operator_derivative:
        dg = soe_step(ops[1, 0], ops[1, 1], ops[1, 2], nexp[1], nrows[1], ge)
    else:
        dg = (i_now - c.memory) * c.inv_h          # ρ D^{1−α0} g(e), GL-exact
        c.memory = i_now
    s = e + i_now
    r = abs(s)
    sw = (c.k4 / _max(r, c.phi) + c.k3 * math.sqrt(r)) * s     # k4 sgn(s) + k3|s|^{1/2}s
    c.s = s
    return (c.a * v_meas + a_ref + dg + sw - d_hat) * c.inv_b, e


@law
def _pismc(c, v_ref, a_ref, v_meas, d_hat):
    """PISMC (spec §6) with the reaching term ``λ s``: the torque before saturation and ``e``."""
    e = v_ref - v_meas
    c.memory += (c.h * e) * c.active              # ∫e dt
    s = c.k1 * e + c.k2 * c.memory
    c.s = s
    acc = c.a * v_meas + a_ref + c.k3 * e + c.k4 / _max(abs(s), c.phi) * s
    if c.lam != 0.0:
        acc += c.lam * s
    return (acc - d_hat) * c.inv_b, e


@law
def _pi(c, v_ref, a_ref, v_meas):
    """Industrial PI: ``(J_eq/R)(a_ref + k_p e + k_i ∫e) + T_g(weighed)``, and ``e``."""
    e = v_ref - v_meas
    c.memory += (c.h * e) * c.active              # ∫e dt
    c.s = e
    return c.inertia_ff * (a_ref + c.k1 * e + c.k2 * c.memory) + c.pre_torque, e


@law
def control_step(c, o, ops, nexp, nrows, v_ref, a_ref, v_meas, u_applied):
    """One sample of a speed controller (with its observer): the saturated torque [N·m].

    The observer is fed ``u_applied``, the torque the drive applied over the last sample.
    Saturation at ``±tmax`` with conditional integration: the next sample's integrand is
    frozen when the error pushes further into saturation (``(u_unsat − u)·e > 0``).
    """
    d_hat = observer_step(o, v_meas, u_applied) if c.has_observer else 0.0
    if c.kind == FOSMC:
        u_unsat, e = _fosmc(c, ops, nexp, nrows, v_ref, a_ref, v_meas, d_hat)
    elif c.kind == PISMC:
        u_unsat, e = _pismc(c, v_ref, a_ref, v_meas, d_hat)
    else:
        u_unsat, e = _pi(c, v_ref, a_ref, v_meas)
    u = min(u_unsat, c.tmax) if u_unsat == u_unsat else u_unsat
    u = max(u, -c.tmax) if u == u else u
    c.active = 1.0 if (u_unsat - u) * e <= 0.0 else 0.0
    c.u = u
    c.d_hat = d_hat
    c.u_unsat = u_unsat
    return u


@jit
def control_batch(ctrl, obs, ops, nexp, nrows, v_ref, a_ref, v_meas, u_applied, out):
    """:func:`control_step` for every run of ``ctrl`` (the block classes' ``step``)."""
    for b in range(ctrl.shape[0]):
        out[b] = control_step(ctrl[b], obs[b], ops[b], nexp[b], nrows[b], v_ref[b], a_ref[b],
                              v_meas[b], u_applied[b])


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
def measure(p, d, z, noise, has_noise):
    """The rim speed ``R θ̇`` [m/s] and the speed the controller sees [m/s].

    The ideal encoder sees ``R θ̇``; an encoder of ``N`` counts/rev rounds ``θ`` to the
    nearest count ``n`` and sees ``(n_k − n_{k−1}) R (2π/N)/h``, optionally through its
    low-pass. ``noise`` is added when ``has_noise``.
    """
    v = z[5] * p.radius
    vm = v
    if d.counts_per_rad > 0.0:
        n = math.floor(z[4] * d.counts_per_rad + 0.5)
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
def plant_step(p, z, zn, table, dtable, torque, external):
    """Hold ``torque`` and ``external`` [N·m] over one sample: exact ZOH on the interpolated
    stiffness grid (:class:`~elevator_analysis.model.plant.SampledPlant`).

    The load ``T_g0 + T_g1·x_car + T_c tanh(θ̇/ω_s) + T_ext`` is held at its sample value.
    Afterwards ``z[6]`` and ``z[7]`` hold the car and rim accelerations at the sample instant.
    """
    pos = z[2]
    load = math.tanh(z[5] * p.inv_smoothing) * p.coulomb + (p.gravity0 + p.gravity1 * pos)
    load += external
    z[6] = torque - load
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
def plant_batch(plant, z, zn, table, dtable, torque, external):
    """:func:`plant_step` for every run (``z``, ``zn``: (B, 8))."""
    for b in range(plant.shape[0]):
        plant_step(plant[b], z[b], zn[b], table, dtable, torque[b], external[b])


# ------------------------------------------------------------------------ the sample
@law
def _log(logs, slot, j, k, value):
    if slot[j] >= 0:
        logs[slot[j], k] = value


@law
def finish(k, u_cmd, v_s, v_m, v_ref, d_hat, s, p, z, zn, table, dtable, d, m, chk, ext,
           logs, slot):
    """Steps 4–6 of sample ``k`` of one run, from the controller's command ``u_cmd``.

    Returns True while the run is sound (else its ``chk`` record says when and why).
    """
    tq = drive_step(d, u_cmd)
    v_car = z[3]
    x_car = z[2]
    plant_step(p, z, zn, table, dtable, tq, ext)
    a_car = z[6]
    a_sh = z[7]
    # true lumped disturbance on the run's nominal model (spec §4): D = a_sheave − (−a v + b u)
    d_true = (v_s * m.a_nom + a_sh) - m.b_nom * tq
    _log(logs, slot, 0, k, v_s)
    _log(logs, slot, 1, k, v_m)
    _log(logs, slot, 2, k, v_car)
    _log(logs, slot, 3, k, x_car)
    _log(logs, slot, 4, k, a_car)
    _log(logs, slot, 5, k, a_sh)
    _log(logs, slot, 6, k, tq)
    _log(logs, slot, 7, k, d_hat)
    _log(logs, slot, 8, k, d_true)
    _log(logs, slot, 9, k, s)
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
            th = p.radius * z[4]
            delta = max(abs(th - z[0]), abs(th - z[2]))
            if delta > chk.stretch_bound:
                code, value = 6, delta
            elif z[2] < chk.pos_lo or z[2] > chk.pos_hi:
                code, value = 7, z[2]
    if code:
        chk.k = k
        chk.code = code
        chk.value = value
        return False
    return True


@jit
def run_one(k0, k1, c, o, ops, nexp, nrows, p, z, zn, table, dtable, d, m, chk, vref, aref,
            noise, ext, logs, slot):
    """Samples ``[k0, k1)`` of one run's time loop (``vref``, ``aref``: its reference, (N,));
    a run that has diverged (``chk.k ≥ 0``) is not stepped."""
    if chk.k >= 0:
        return
    has_noise = noise.shape[0] > 0
    has_ext = ext.shape[0] > 0
    for k in range(k0, k1):
        v_s, v_m = measure(p, d, z, noise[k] if has_noise else 0.0, has_noise)
        u_cmd = control_step(c, o, ops, nexp, nrows, vref[k], aref[k], v_m, d.u_applied)
        if not finish(k, u_cmd, v_s, v_m, vref[k], c.d_hat, c.s, p, z, zn, table, dtable,
                      d, m, chk, ext[k] if has_ext else 0.0, logs, slot):
            for j in range(logs.shape[0]):
                for kk in range(k, logs.shape[1]):
                    logs[j, kk] = np.nan
            return


@compiled(nogil=True, error_model="numpy", parallel=True)
def run_batch(k0, k1, ctrl, obs, ops, nexp, nrows, plant, z, zn, table, dtable, drive, met,
              chk, vref, aref, profile, noise, ext, logs, slot):
    """Samples ``[k0, k1)`` of every run of the batch, one run per iteration of a ``prange``
    loop (:func:`run_one`).

    Per-run arrays have the run as their first axis: ``ops`` (B, 2, 3, rows) the two
    operators' state, decay and weights, ``z``/``zn`` (B, 8), ``noise``/``ext`` (B, N) or
    (B, 0), ``logs`` (B, slots, N or 0); ``vref``/``aref`` (P, N) are the distinct
    references and ``profile`` (B,) each run's.
    """
    for r in numba.prange(ctrl.shape[0]):
        q = profile[r]
        run_one(k0, k1, ctrl[r], obs[r], ops[r], nexp[r], nrows[r], plant[r], z[r], zn[r], table,
                dtable, drive[r], met[r], chk[r], vref[q], aref[q], noise[r], ext[r],
                logs[r], slot)


@jit
def run_serial(k0, k1, ctrl, obs, ops, nexp, nrows, plant, z, zn, table, dtable, drive, met,
               chk, vref, aref, profile, noise, ext, logs, slot):
    """:func:`run_batch` in one thread: for a single run (no thread pool to start) and in
    processes that must stay fork-safe."""
    for r in range(ctrl.shape[0]):
        q = profile[r]
        run_one(k0, k1, ctrl[r], obs[r], ops[r], nexp[r], nrows[r], plant[r], z[r], zn[r], table,
                dtable, drive[r], met[r], chk[r], vref[q], aref[q], noise[r], ext[r],
                logs[r], slot)


@jit
def sample_measure(k, plant, drive, z, noise, v_s, v_m):
    """Step 1 of sample ``k`` for every run (the path of a controller written in Python)."""
    has_noise = noise.shape[1] > 0
    for r in range(plant.shape[0]):
        v_s[r], v_m[r] = measure(plant[r], drive[r], z[r], noise[r, k] if has_noise else 0.0,
                                 has_noise)


@jit
def sample_control(ctrl, obs, ops, nexp, nrows, mask, v_ref, a_ref, v_m, drive, u, d_hat, s):
    """Steps 2–3 for the runs of the toolkit's controllers (``mask``) of the Python path."""
    for r in range(ctrl.shape[0]):
        if mask[r]:
            u[r] = control_step(ctrl[r], obs[r], ops[r], nexp[r], nrows[r], v_ref[r], a_ref[r],
                                v_m[r], drive[r].u_applied)
            d_hat[r] = ctrl[r].d_hat
            s[r] = ctrl[r].s


@jit
def sample_finish(k, alive, u, v_s, v_m, v_ref, d_hat, s, plant, z, zn, table, dtable, drive,
                  met, chk, ext, logs, slot):
    """Steps 4–6 of sample ``k`` for every sound run of the Python path."""
    has_ext = ext.shape[1] > 0
    for r in range(plant.shape[0]):
        if not alive[r]:
            continue
        if not finish(k, u[r], v_s[r], v_m[r], v_ref[r], d_hat[r], s[r], plant[r], z[r],
                      zn[r], table, dtable, drive[r], met[r], chk[r],
                      ext[r, k] if has_ext else 0.0, logs[r], slot):
            alive[r] = False
            for j in range(logs.shape[1]):
                for kk in range(k, logs.shape[2]):
                    logs[r, j, kk] = np.nan
