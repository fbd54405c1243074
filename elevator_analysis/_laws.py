"""The per-sample laws of the closed loop, one function each, over explicit state arrays.

This module is the **one code path** of every block of the loop: the streaming
sum-of-exponentials operator, the FASMO observer, FOSMC and PISMC, the sampled plant, and
the time loop that joins them. The block classes (``FractionalOperator``, ``FASMO``,
``FOSMC``, ``PISMC``, ``SampledPlant``) keep their state in the named tuples of
:mod:`._kernel_state` and call these functions in their ``step()``; the simulator calls
:func:`run_chunk`, which calls the same functions sample after sample.

The module is loaded twice (:mod:`elevator_analysis.backend`):

* as ``elevator_analysis._laws``, the functions run as numpy on ``(B,)`` arrays;
* as ``elevator_analysis._laws_numba`` (when numba is installed), the same source is
  compiled by ``numba.njit`` and cached on disk. The loader sets ``_JIT = True`` before it
  runs the source.

The laws are written in the subset of numpy both understand: whole-array arithmetic and
ufuncs. Three array primitives (``einsum``, the stacked ``matmul`` and a row-scaled update,
which numba lacks or runs slowly on strided arrays) have a loop twin below; both compute
each run's numbers in the same order whatever the batch, so a run's numbers do not depend
on the other runs of its batch with either backend. The backends agree to round-off
(numba's ``tanh``, ``log`` and ``pow`` are not numpy's), not bit for bit.

Every law updates its state arrays **in place** and returns arrays that are views of that
state (valid until the next call): callers that keep them copy them.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

_JIT = globals().get("_JIT", False)
_CACHE = globals().get("_CACHE", True)

# ------------------------------------------------------- layout of the packed state
# The row names of the packed arrays of ._kernel_state (which re-exports them). They live in
# this file because numba freezes them into the compiled laws and decides whether its disk
# cache is stale from this file's stamp alone: a layout edited elsewhere would be served by
# stale compiled code.
FOSMC_KIND = 0
"""``LawState.kind`` of FOSMC (with or without observer)."""
PISMC_KIND = 1
"""``LawState.kind`` of PISMC."""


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


# Rows of PlantState.params
(PL_RADIUS, PL_INV_SMOOTHING, PL_COULOMB, PL_GRAVITY, PL_L1S, PL_L2S, PL_INV_DU, PL_OFFSET,
 PL_LAST) = range(9)
"""``R`` [m]; ``1/ω_s`` [s/rad]; ``T_c`` [N·m]; ``T_g`` [N·m]; rope lengths at the bottom
landing [m]; ``1/Δu`` and ``−u0/Δu`` of each run's grid; index of its last interval."""
PL_ROWS = 9


class ExternalPart(NamedTuple):
    """A controller that is not one of the toolkit's laws, driving runs ``[lo, hi)``.

    Any object with the block interface (``reset``, ``step(t, v_ref, a_ref, v_meas)``,
    ``last``) runs through this; only the numpy backend can call it.
    """

    controller: Any
    lo: int
    hi: int



if _JIT:  # pragma: no cover - exercised in the numba copy of this module
    import numba

    # the laws are inlined into the time loop (run_chunk), which is the one entry point;
    # error_model="numpy": a division by zero gives inf/NaN as in numpy, not an exception
    kernel = numba.njit(cache=_CACHE, nogil=True, error_model="numpy", inline="always")
    loop_kernel = numba.njit(cache=_CACHE, nogil=True, error_model="numpy")

    @kernel
    def weighted_rows(w, rows):
        """``Σ_m w[m] rows[m, :]`` summed over m in order (numpy: ``einsum``)."""
        n = rows.shape[1]
        out = np.zeros(n)
        for m in range(rows.shape[0]):
            wm = w[m]
            for b in range(n):
                out[b] += wm * rows[m, b]
        return out

    @kernel
    def decay_rows(rows, decay, x):
        """``rows[m, :] = rows[m, :] · decay[m] + x`` in place, for the first len(decay) rows."""
        n = rows.shape[1]
        for m in range(decay.shape[0]):
            dm = decay[m]
            for b in range(n):
                rows[m, b] = rows[m, b] * dm + x[b]

    @kernel
    def stacked_matvec(M, x, out):
        """``out[b] = M[b] @ x[b]`` for ``M`` (B, n, n), ``x`` (B, n)."""
        B, n = x.shape
        for b in range(B):
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += M[b, i, j] * x[b, j]
                out[b, i] = acc

else:

    def kernel(fn):
        """Identity: the numpy backend runs the functions as written."""
        return fn

    loop_kernel = kernel

    def weighted_rows(w, rows):
        """``Σ_m w[m] rows[m, :]``; ``einsum`` (not BLAS), so columns are independent."""
        return np.einsum("m,mb->b", w, rows)

    def decay_rows(rows, decay, x):
        """``rows[m, :] = rows[m, :] · decay[m] + x`` in place, for the first len(decay) rows."""
        head = rows[:decay.shape[0]]
        head *= decay[:, None]
        head += x

    def stacked_matvec(M, x, out):
        """``out[b] = M[b] @ x[b]`` for ``M`` (B, n, n), ``x`` (B, n)."""
        np.matmul(M, x[:, :, None], out=out[:, :, None])


@kernel
def power(x, p, p_uniform):
    """``x ** p`` [-], computed the same way for a run whatever the rest of its batch.

    ``p_uniform`` is the exponent when every run has the same one (else NaN). The exponents
    0.5 and 2 are taken as ``sqrt(x)`` and ``x·x`` (numpy's own fast paths for a scalar
    exponent) per run in either case, and every other one by ``pow``; so a run in a batch of
    mixed exponents gets the same bits as alone, on both backends.
    """
    if p_uniform == p_uniform:
        if p_uniform == 0.5:
            return np.sqrt(x)
        if p_uniform == 2.0:
            return x * x
        return x ** p_uniform
    return np.where(p == 0.5, np.sqrt(x), np.where(p == 2.0, x * x, x ** p))


# ------------------------------------------------------------------ fractional operator
@kernel
def soe_step(op, x):
    """One sample of the streaming sum-of-exponentials GL operator (``FractionalOperator``).

    ``op.state`` rows ``[0, n_exp)`` are the exponentials. An integral (no head rows) takes
    ``x`` into every exponential; a derivative keeps its newest ``k0`` samples in the head
    rows (exact weights) and feeds the oldest of them into the exponentials. Returns
    ``Σ coef · state`` (a new array).
    """
    state, m = op.state, op.n_exp
    rows = state.shape[0]
    if rows == m:
        decay_rows(state, op.decay, x)
    else:
        if m:
            decay_rows(state, op.decay, state[m])
        for r in range(m, rows - 1):      # integer order 1: shift the two-sample head
            state[r] = state[r + 1]
        state[rows - 1] = x
    return weighted_rows(op.coef, state)


# ------------------------------------------------------------------------ observer
@kernel
def observer_step(o, v_meas, u_prev):
    """One sample of FASMO (spec §5; the discretisation is documented in ``observer``).

    Returns ``D̂_k`` (the state row itself).
    """
    g, st = o.gains, o.state
    d_hat = st[OBS_D_HAT]
    if o.first[0]:
        o.first[0] = False
        st[OBS_KNOWN] = d_hat + v_meas * o.c_vp
        return d_hat
    # s = D̂_{k-1} − D^m_k = [D̂_{k-1} + (decay/hold) v_{k-1}] − v_k/hold + b u_{k-1}
    s = st[OBS_KNOWN] - v_meas * o.c_v + u_prev * o.b
    if o.auxiliary:
        e = st[OBS_ERROR]
        ae = np.abs(e) + 1e-300
        pa = power(ae, g[OBS_A_PH], o.a_phu)
        pb = power(ae, g[OBS_A_PL], o.a_plu)
        st[OBS_ERROR] = (e + o.h * s) / (1.0 + o.h * (g[OBS_A_LIN] + g[OBS_A_HB] * pa
                                                       + g[OBS_A_HG] * pb))
    r = np.abs(s)
    # h(β2|s|^ϕ2 + γ2|s|^φ2 + Θ̂), then + hα2|s|
    fh = power(r, g[OBS_PH], o.phu)
    fl = power(r, g[OBS_PL], o.plu)
    theta_h = st[OBS_THETA_H]
    if o.explicit:
        corr = -np.sign(s) * (fh * g[OBS_HB] + fl * g[OBS_HG] + theta_h + r * g[OBS_HA])
    else:
        # s⁺ = s |s| / (|s| + hF):  D̂ += s(|s|/(|s| + hF) − 1)
        corr = (r / (fh * g[OBS_HB] + fl * g[OBS_HG] + theta_h + r * g[OBS_LIN]) - 1.0) * s
    st[OBS_S] = s
    st[OBS_CORR] = corr
    d_hat += corr
    st[OBS_KNOWN] = d_hat + v_meas * o.c_vp
    theta_h += r * g[OBS_H2RATE]
    return d_hat


# ---------------------------------------------------------------------- controllers
@kernel
def _fosmc(c, v_ref, a_ref, v_meas):
    """FOSMC (spec §6): ``u`` before saturation, ``e``, ``s`` and ``D̂``."""
    g, st = c.gains, c.state
    if c.has_observer:
        d_hat = observer_step(c.observer, v_meas, st[LAW_U])
    else:
        d_hat = c.observer.state[OBS_D_HAT]          # zeros
    e = v_ref - v_meas
    ae = np.abs(e)
    g2 = power(ae, g[LAW_P2], c.p2u)
    g1 = power(ae, g[LAW_P1], c.p1u)
    ge = np.copysign(g[LAW_K2] * g2 + g[LAW_K1] * g1, e) * st[LAW_ACTIVE]
    i_now = soe_step(c.integral, ge)                 # ρ I^{α0} g(e)
    if c.operator_derivative:
        dg = soe_step(c.derivative, ge)
    else:
        dg = (i_now - st[LAW_MEMORY]) * c.inv_h      # ρ D^{1−α0} g(e), GL-exact
        st[LAW_MEMORY] = i_now
    s = e + i_now
    r = np.abs(s)
    # k4 sgn(s) + k3|s|^{1/2}s
    sw = (g[LAW_K4] / np.maximum(r, g[LAW_PHI]) + g[LAW_K3] * np.sqrt(r)) * s
    acc = (c.a * v_meas + a_ref + dg + sw - d_hat) * c.inv_b
    return acc, e, s, d_hat


@kernel
def _pismc(c, v_ref, a_ref, v_meas):
    """PISMC (spec §6), with ``k1 = k_p``, ``k2 = k_i``, ``k3 = k_i/k_p``, ``k4 = K``."""
    g, st = c.gains, c.state
    e = v_ref - v_meas
    memory = st[LAW_MEMORY]
    memory += (c.h * e) * st[LAW_ACTIVE]                 # ∫e dt
    s = g[LAW_K1] * e + g[LAW_K2] * memory
    acc = (c.a * v_meas + a_ref + g[LAW_K3] * e
           + g[LAW_K4] / np.maximum(np.abs(s), g[LAW_PHI]) * s) * c.inv_b
    return acc, e, s, c.observer.state[OBS_D_HAT]


@kernel
def law_step(c, t, v_ref, a_ref, v_meas):
    """One sample of a speed controller: saturated torque, ``s`` and ``D̂`` (state rows).

    Saturation at ``±tmax`` with conditional integration: the next sample's integrand is
    frozen when the error pushes further into saturation (``(u_unsat − u)·e > 0``).
    """
    if c.kind == FOSMC_KIND:
        u_unsat, e, s, d_hat = _fosmc(c, v_ref, a_ref, v_meas)
    else:
        u_unsat, e, s, d_hat = _pismc(c, v_ref, a_ref, v_meas)
    st = c.state
    u = np.maximum(np.minimum(u_unsat, c.tmax), -c.tmax)
    st[LAW_ACTIVE] = ((u_unsat - u) * e <= 0.0) * 1.0
    st[LAW_U] = u
    st[LAW_S] = s
    st[LAW_D_HAT] = d_hat
    st[LAW_U_UNSAT] = u_unsat
    return st[LAW_U], st[LAW_S], st[LAW_D_HAT]


if not _JIT:
    _toolkit_law_step = law_step

    def law_step(c, t, v_ref, a_ref, v_meas):  # noqa: F811 - numpy backend only
        """:func:`law_step`, and any other controller through its own ``step`` (numpy only)."""
        if type(c) is ExternalPart:
            ctl = c.controller
            u = ctl.step(t, v_ref, a_ref, v_meas)
            last = ctl.last
            return u, last["s"], last["d_hat"]
        return _toolkit_law_step(c, t, v_ref, a_ref, v_meas)


@kernel
def control_step(parts, t, v_ref, a_ref, v_meas, u, s, d_hat):
    """Every controller of ``parts`` on its runs ``[lo, hi)``: fills ``u``, ``s``, ``d_hat``."""
    for c in parts:
        lo, hi = c.lo, c.hi
        uc, sc, dc = law_step(c, t, v_ref[lo:hi], a_ref[lo:hi], v_meas[lo:hi])
        u[lo:hi] = uc
        s[lo:hi] = sc
        d_hat[lo:hi] = dc


# --------------------------------------------------------------------------- plant
@kernel
def plant_step(p, torque, external, has_external):
    """Hold ``torque`` [N·m] over one sample: exact ZOH on the interpolated stiffness grid.

    The load torque ``T_g + T_c tanh(θ̇/ω_s) (+ T_ext)`` is held at its sample value; the
    table row of each run is interpolated linearly in ``u = ln(L1/L2)`` from the car
    position (``SampledPlant``). Afterwards ``z[:, 6]`` and ``z[:, 7]`` hold the car and rim
    accelerations at the sample instant.
    """
    z, q = p.z, p.params
    load = np.tanh(z[:, 5] * q[PL_INV_SMOOTHING]) * q[PL_COULOMB] + q[PL_GRAVITY]
    if has_external:
        load += external
    z[:, 6] = torque - load
    pos = z[:, 2]
    c = np.log((q[PL_L1S] + pos) / (q[PL_L2S] - pos)) * q[PL_INV_DU] + q[PL_OFFSET]
    # the node index, clipped in floating point first (fmax/fmin map NaN to 0), so that it
    # is always in range (numba does not check bounds)
    node = np.fmin(np.fmax(c, 0.0), q[PL_LAST]).astype(np.int64)
    frac = c - node                      # extrapolates linearly outside the grid
    rows = node + p.base
    B = z.shape[0]
    M = p.dtable[rows] * frac.reshape((B, 1)) + p.table[rows]
    stacked_matvec(M.reshape((B, 8, 8)), z, p.z_next)
    z[:] = p.z_next


# ----------------------------------------------------------------------- time loop
@loop_kernel
def run_chunk(plant, parts, limit, times, v_ref, a_ref, noise, external, logs):
    """Run the closed loops over the samples of ``times`` (simulator step 1–4 per sample).

    ``v_ref``, ``a_ref``, ``noise`` and ``external`` are ``(samples, B)`` (``noise`` and
    ``external`` may have 0 rows: none); ``logs`` receives one row per sample.
    """
    n = times.shape[0]
    B = limit.shape[0]
    has_noise = noise.shape[0] > 0
    has_external = external.shape[0] > 0
    neg_limit = -limit
    u = np.empty(B)
    for j in range(n):
        z = plant.z
        v = z[:, 5] * plant.params[PL_RADIUS]
        logs.v_sheave[j] = v
        if has_noise:
            v = v + noise[j]
        logs.v_meas[j] = v
        control_step(parts, times[j], v_ref[j], a_ref[j], v, u, logs.s[j], logs.d_hat[j])
        tq = logs.torque[j]
        tq[:] = np.maximum(np.minimum(u, limit), neg_limit)
        logs.v_car[j] = z[:, 3]
        logs.x_car[j] = z[:, 2]
        plant_step(plant, tq, external[j] if has_external else tq, has_external)
        logs.a_car[j] = plant.z[:, 6]
        logs.a_sheave[j] = plant.z[:, 7]
