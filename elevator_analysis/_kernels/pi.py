"""The industrial PI law: its record, its coefficients from the gains and its step."""

from __future__ import annotations

import numpy as np

from elevator_analysis._kernels.common import Fields, law

__all__ = ["PI_DTYPE", "pi_setup", "pi_step"]

PI_DTYPE = np.dtype([
    # k_p [1/s], k_i [1/s²], ∫e dt [m]
    ("k_p", np.float64), ("k_i", np.float64), ("integral", np.float64),
], align=True)
"""The industrial PI's gains and state."""



def pi_setup(law_rec, gains) -> None:
    """Fill (B,) PI records from ``gains`` (a
    :class:`~elevator_analysis.controllers.gain_classes.PIGains`)."""
    q = Fields(law_rec)
    q.k_p = gains.proportional_gain
    q.k_i = gains.integral_gain


@law
def pi_step(c, q, v_ref, a_ref, v_meas):
    """Industrial PI: the acceleration-level command ``a_ref + k_p e + k_i ∫e`` and ``e``."""
    e = v_ref - v_meas
    q.integral += (c.h * e) * c.active            # ∫e dt
    c.s = e
    return a_ref + q.k_p * e + q.k_i * q.integral, e
