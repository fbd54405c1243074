"""The FASMO observer (docs: theory/laws, FASMO): its record, its sampled coefficients and its step.

The discretisation is explained in :mod:`elevator_analysis.controllers.observer`; the
coefficients it needs are set up by :func:`observer_setup` and used by :func:`observer_step`.
"""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis._kernels.common import Fields, jit, law, power

__all__ = ["OBSERVER_DTYPE", "THETA_FLOOR", "observer_setup", "observer_step",
           "observer_batch"]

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


THETA_FLOOR = 1e-300
"""Added to ``hΘ̂``: keeps the semi-implicit denominator positive when ``s = 0`` and
``Θ̂ = 0``."""


def observer_setup(rec, gains, h: float, a: float, b, *, explicit: bool, auxiliary: bool,
                   v0=None) -> None:
    """Fill (B,) observer records for sample period ``h`` [s] from ``gains`` (an
    :class:`~elevator_analysis.controllers.gain_classes.ObserverGains`) and the nominal model
    ``a = H/J`` [1/s], ``b = R/J`` [m/s² per N·m] (floats or (B,) arrays).

    The sampled law of :func:`observer_step`: the measured disturbance
    ``D^m_k = (v_k − e^{−ah} v_{k−1})/hold − b u_{k−1}``, ``hold = (1 − e^{−ah})/a``
    (``c_v = 1/hold``, ``c_vp = e^{−ah}/hold``), the semi-implicit gains ``1 + hα2``, ``hα2``,
    ``hβ2``, ``hγ2`` and ``h²ϑ``, and the auxiliary loop's. With ``v0`` (the rim speed [m/s]
    of the sample before the first) the first step already estimates; without, it only
    records its measurement.
    """
    g = gains
    B = rec.shape[0]
    # by math's exp and expm1 (the libm the scalar laws use), once per distinct value
    a = np.broadcast_to(np.asarray(a, dtype=float), (B,)).tolist()
    once = {x: (math.exp(-x * h), -math.expm1(-x * h) / x if x > 0 else h)   # ∫_0^h e^{-xτ}dτ
            for x in set(a)}
    decay = np.array([once[x][0] for x in a])
    hold = np.array([once[x][1] for x in a])
    o = Fields(rec)
    o.c_v, o.c_vp, o.b, o.h = 1.0 / hold, decay / hold, b, float(h)
    o.explicit = explicit
    o.auxiliary = auxiliary
    o.first = v0 is None
    o.lin = 1.0 + h * g.estimate_linear_gain
    o.ha = h * g.estimate_linear_gain
    o.hb = h * g.estimate_high_gain
    o.hg = h * g.estimate_low_gain
    o.ph = g.estimate_high_exponent
    o.pl = g.estimate_low_exponent
    o.h2rate = h * h * g.adaptation_rate
    o.a_lin = g.error_linear_gain
    o.a_hb = g.error_high_gain
    o.a_hg = g.error_low_gain
    o.a_ph = np.asarray(g.error_high_exponent) - 1.0
    o.a_pl = np.asarray(g.error_low_exponent) - 1.0
    v_prev = np.zeros(B) if v0 is None else np.broadcast_to(np.asarray(v0, dtype=float), (B,))
    # s = D̂ − D^m = D̂ − v/hold + (decay/hold) v_prev + b u_prev
    o.known = o.d_hat + v_prev * (decay / hold)
    # h·Θ̂ (+ the floor, so that the denominator stays positive)
    o.theta_h = h * np.asarray(g.adaptive_gain_initial) + THETA_FLOOR


@law
def observer_step(o, v_meas, u_prev):
    """One sample of FASMO (docs: theory/laws, FASMO); returns ``D̂_k``.

    The discretisation is that of :mod:`.observer`.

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
