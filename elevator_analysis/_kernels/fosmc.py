"""FOSMC, the fractional-order fixed-time sliding-mode law (docs: theory/laws, FOSMC): its
record, its coefficients from the gains and its step (the law is explained in
:mod:`elevator_analysis.controllers.speed`)."""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis._kernels.common import Fields, law, max_nan, power
from elevator_analysis._kernels.fractional import soe_step

__all__ = ["FOSMC_DTYPE", "PHI_FLOOR", "fosmc_setup", "fosmc_step"]

FOSMC_DTYPE = np.dtype([
    # ρk1, ρk2 [(m/s)^(1−α) s^−α0], α1, α2, k3, k4, φ (≥ 1e-200), 1: D^{1−α0} by its own
    # operator, the last ρ I^{α0} g [m/s]
    ("rho_k1", np.float64), ("rho_k2", np.float64), ("alpha1", np.float64),
    ("alpha2", np.float64), ("k3", np.float64), ("k4", np.float64), ("phi", np.float64),
    ("operator_derivative", np.int64), ("integral", np.float64),
], align=True)
"""FOSMC's gains and state (docs: theory/laws, FOSMC)."""


PHI_FLOOR = 1e-200
"""Floor of ``φ`` in ``k/max(|s|, φ)``: small enough never to matter, large enough that
``k/PHI_FLOOR`` stays finite for any gain below 1e100 (so ``k·s/max(|s|, φ)`` is 0, not
``inf·0``, at ``s = 0``)."""


def fosmc_setup(law_rec, gains, *, operator_derivative: bool) -> None:
    """Fill (B,) FOSMC records from ``gains`` (a
    :class:`~elevator_analysis.controllers.gain_classes.FOSMCGains`): ``ρ`` folded into
    ``k1``, ``k2``; ``φ`` floored at :data:`PHI_FLOOR`. With ``operator_derivative`` the
    law's ``D^{1−α0} g`` is its second operator's output, else the difference of the first's.
    The operators' weights come with the block (the fractional operator's own)."""
    g = gains
    f = Fields(law_rec)
    f.operator_derivative = operator_derivative
    f.rho_k1 = np.multiply(g.surface_weight, g.low_power_gain)
    f.rho_k2 = np.multiply(g.surface_weight, g.high_power_gain)
    f.alpha1 = g.low_power_exponent
    f.alpha2 = g.high_power_exponent
    f.k3 = g.reaching_gain
    f.k4 = g.switching_gain
    f.phi = np.maximum(g.boundary_layer, PHI_FLOOR)


@law
def fosmc_step(c, f, ops, v_ref, a_ref, v_meas):
    """FOSMC (docs: theory/laws, FOSMC): the acceleration-level command [m/s²] and ``e``."""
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
    sw = (f.k4 / max_nan(r, f.phi) + f.k3 * math.sqrt(r)) * s     # k4 sgn(s) + k3|s|^{1/2}s
    c.s = s
    return c.a * v_meas + a_ref + dg + sw, e
