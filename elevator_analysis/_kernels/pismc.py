"""PISMC, the PI sliding-mode law (the project's form; docs: theory/laws, PISMC): its record, its
coefficients from the gains and its step."""

from __future__ import annotations

import numpy as np

from elevator_analysis._kernels.common import Fields, law, max_nan
from elevator_analysis._kernels.fosmc import PHI_FLOOR

__all__ = ["PISMC_DTYPE", "pismc_setup", "pismc_step"]

PISMC_DTYPE = np.dtype([
    # k_p, k_i [1/s], k_i/k_p [1/s], K [m/s²], φ (≥ 1e-200), λ [1/s], ∫e dt [m]
    ("k_p", np.float64), ("k_i", np.float64), ("k_i_over_k_p", np.float64),
    ("switching", np.float64), ("phi", np.float64), ("lam", np.float64),
    ("integral", np.float64),
], align=True)
"""PISMC's gains and state (docs: theory/laws, PISMC)."""



def pismc_setup(law_rec, gains) -> None:
    """Fill (B,) PISMC records from ``gains`` (a
    :class:`~elevator_analysis.controllers.gain_classes.PISMCGains`): ``k_i/k_p`` once, ``φ``
    floored at :data:`~elevator_analysis._kernels.fosmc.PHI_FLOOR`."""
    g = gains
    p = Fields(law_rec)
    p.k_p = g.proportional_gain
    p.k_i = g.integral_gain
    p.k_i_over_k_p = np.divide(g.integral_gain, g.proportional_gain)
    p.switching = g.switching_gain
    p.phi = np.maximum(g.boundary_layer, PHI_FLOOR)
    p.lam = g.reaching_gain


@law
def pismc_step(c, p, v_ref, a_ref, v_meas):
    """PISMC (docs: theory/laws, PISMC) with the reaching term ``λ s``: the acceleration-level
    command and ``e``."""
    e = v_ref - v_meas
    p.integral += (c.h * e) * c.active            # ∫e dt
    s = p.k_p * e + p.k_i * p.integral
    c.s = s
    acc = c.a * v_meas + a_ref + p.k_i_over_k_p * e + p.switching / max_nan(abs(s), p.phi) * s
    if p.lam != 0.0:
        acc += p.lam * s
    return acc, e
