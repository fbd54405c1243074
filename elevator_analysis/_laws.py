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
ufuncs. Two primitives numba lacks (``einsum`` and the stacked ``matmul``) have a loop
twin below; both sum in the order the numpy one does per run, so a run's numbers do not
depend on the other runs of its batch with either backend. The backends agree to round-off
(numba's ``tanh``, ``log`` and ``pow`` are not numpy's), not bit for bit.

Every law updates its state arrays **in place** and returns arrays that are views of that
state (valid until the next call): callers that keep them copy them.
"""

from __future__ import annotations

import numpy as np

from ._kernel_state import FOSMC_KIND, ExternalPart

_JIT = globals().get("_JIT", False)

if _JIT:  # pragma: no cover - exercised in the numba copy of this module
    import numba

    kernel = numba.njit(cache=True, nogil=True, error_model="numpy")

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

    def weighted_rows(w, rows):
        """``Σ_m w[m] rows[m, :]``; ``einsum`` (not BLAS), so columns are independent."""
        return np.einsum("m,mb->b", w, rows)

    def stacked_matvec(M, x, out):
        """``out[b] = M[b] @ x[b]`` for ``M`` (B, n, n), ``x`` (B, n)."""
        np.matmul(M, x[:, :, None], out=out[:, :, None])


@kernel
def power(x, p, p_uniform):
    """``x ** p``; with a uniform exponent (not NaN) as a scalar (numpy's fast paths)."""
    if p_uniform == p_uniform:
        return x ** p_uniform
    return x ** p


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
        state *= op.decay.reshape((m, 1))
        state += x
    else:
        if m:
            tail = state[:m]
            tail *= op.decay.reshape((m, 1))
            tail += state[m]
        for r in range(m, rows - 1):      # integer order 1: shift the two-sample head
            state[r] = state[r + 1]
        state[rows - 1] = x
    return weighted_rows(op.coef, state)


# ------------------------------------------------------------------------ observer
@kernel
def observer_step(o, v_meas, u_prev):
    """One sample of FASMO (spec §5; the discretisation is documented in ``observer``).

    Returns ``D̂_k`` (the state array itself).
    """
    if o.first[0]:
        o.first[0] = False
        o.known[:] = o.d_hat + v_meas * o.c_vp
        return o.d_hat
    # s = D̂_{k-1} − D^m_k = [D̂_{k-1} + (decay/hold) v_{k-1}] − v_k/hold + b u_{k-1}
    s = o.known - v_meas * o.c_v
    s += u_prev * o.b
    if o.auxiliary:
        e = o.error
        ae = np.abs(e) + 1e-300
        gain = o.a_lin + o.a_hb * power(ae, o.a_ph, o.a_phu) + o.a_hg * power(ae, o.a_pl,
                                                                              o.a_plu)
        e += o.h * s
        e /= 1.0 + o.h * gain
    r = np.abs(s)
    # h(β2|s|^ϕ2 + γ2|s|^φ2 + Θ̂), then + hα2|s|
    f = power(r, o.ph, o.phu) * o.hb
    f += power(r, o.pl, o.plu) * o.hg
    f += o.theta_h
    if o.explicit:
        f += r * o.ha
        corr = -np.sign(s) * f                   # sgn(0) = 0, as in the law
    else:
        # s⁺ = s |s| / (|s| + hF):  D̂ += s(|s|/(|s| + hF) − 1)
        f += r * o.lin
        corr = r / f
        corr -= 1.0
        corr *= s
    o.s[:] = s
    o.corr[:] = corr
    o.d_hat[:] = o.d_hat + corr
    o.known[:] = o.d_hat + v_meas * o.c_vp
    r *= o.h2rate
    o.theta_h[:] = o.theta_h + r
    return o.d_hat


# ---------------------------------------------------------------------- controllers
@kernel
def _fosmc(c, v_ref, a_ref, v_meas):
    """FOSMC (spec §6): ``u`` before saturation, ``e``, ``s`` and ``D̂``."""
    if c.has_observer:
        d_hat = observer_step(c.observer, v_meas, c.u)
    else:
        d_hat = c.observer.d_hat                 # zeros
    e = v_ref - v_meas
    ae = np.abs(e)
    g = c.k2 * power(ae, c.p2, c.p2u)
    g += c.k1 * power(ae, c.p1, c.p1u)
    g = np.copysign(g, e)
    g *= c.active
    i_now = soe_step(c.integral, g)              # ρ I^{α0} g(e)
    if c.operator_derivative:
        dg = soe_step(c.derivative, g)
    else:
        dg = (i_now - c.memory) * c.inv_h        # ρ D^{1−α0} g(e), GL-exact
        c.memory[:] = i_now
    s = e + i_now
    r = np.abs(s)
    sw = c.k4 / np.maximum(r, c.phi)
    sw += c.k3 * np.sqrt(r)
    sw *= s                                      # k3|s|^{1/2}s + k4 sgn(s)
    acc = c.a * v_meas
    acc += a_ref
    acc += dg
    acc += sw
    acc -= d_hat
    acc *= c.inv_b
    return acc, e, s, d_hat


@kernel
def _pismc(c, v_ref, a_ref, v_meas):
    """PISMC (spec §6): ``k1 = k_p``, ``k2 = k_i``, ``k3 = k_i/k_p``, ``k4 = K``."""
    e = v_ref - v_meas
    c.memory[:] = c.memory + (c.h * e) * c.active          # ∫e dt
    s = c.k1 * e
    s += c.k2 * c.memory
    sw = c.k4 / np.maximum(np.abs(s), c.phi)
    sw *= s
    acc = c.a * v_meas
    acc += a_ref
    acc += c.k3 * e
    acc += sw
    acc *= c.inv_b
    return acc, e, s, c.observer.d_hat


@kernel
def law_step(c, t, v_ref, a_ref, v_meas):
    """One sample of a speed controller: saturated torque, ``s`` and ``D̂`` (state views).

    Saturation at ``±tmax`` with conditional integration: the next sample's integrand is
    frozen when the error pushes further into saturation (``(u_unsat − u)·e > 0``).
    """
    if c.kind == FOSMC_KIND:
        u_unsat, e, s, d_hat = _fosmc(c, v_ref, a_ref, v_meas)
    else:
        u_unsat, e, s, d_hat = _pismc(c, v_ref, a_ref, v_meas)
    u = np.maximum(np.minimum(u_unsat, c.tmax), -c.tmax)
    c.active[:] = np.where((u_unsat - u) * e <= 0.0, 1.0, 0.0)
    c.u[:] = u
    c.s[:] = s
    c.d_hat[:] = d_hat
    c.u_unsat[:] = u_unsat
    return c.u, c.s, c.d_hat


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
    z = p.z
    load = np.tanh(z[:, 5] * p.inv_smoothing)
    load *= p.coulomb
    load += p.gravity_torque
    if has_external:
        load += external
    z[:, 6] = torque - load
    pos = z[:, 2]
    c = np.log((p.L1s + pos) / (p.L2s - pos))
    c *= p.inv_du
    c += p.offset
    # the node index, clipped in floating point first (NaN → 0), so it is always in range
    node = np.where(c >= 0.0, np.minimum(c, p.last), 0.0).astype(np.int64)
    frac = c - node                      # extrapolates linearly outside the grid
    rows = node + p.base
    B = z.shape[0]
    M = p.dtable[rows]
    M *= frac.reshape((B, 1))
    M += p.table[rows]
    stacked_matvec(M.reshape((B, 8, 8)), z, p.z_next)
    z[:] = p.z_next


# ----------------------------------------------------------------------- time loop
@kernel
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
        v = z[:, 5] * plant.radius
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
