"""A speed controller's sample: the common record of every law, the one place the law's
command becomes a torque on the nominal model, saturation and anti-windup.

:func:`control_step` runs the observer, then the law of the record's ``kind``
(:func:`~elevator_analysis._kernels.fosmc.fosmc_step`,
:func:`~elevator_analysis._kernels.pismc.pismc_step`,
:func:`~elevator_analysis._kernels.pi.pi_step`), each returning its acceleration-level command.
"""

from __future__ import annotations

import numpy as np

from elevator_analysis._kernels.common import Fields, jit, law
from elevator_analysis._kernels.fosmc import FOSMC_DTYPE, fosmc_step
from elevator_analysis._kernels.observer import observer_step
from elevator_analysis._kernels.pi import PI_DTYPE, pi_step
from elevator_analysis._kernels.pismc import PISMC_DTYPE, pismc_step

__all__ = ["KINDS", "FOSMC", "PISMC", "PI", "CONTROLLER_DTYPE", "control_setup",
           "control_step", "control_batch"]

KINDS = ("fosmc", "pismc", "pi")
"""The laws, by their ``kind`` code (the index)."""
FOSMC = KINDS.index("fosmc")
"""``kind`` of FOSMC (``has_observer`` selects FOSMC + FASMO)."""
PISMC = KINDS.index("pismc")
"""``kind`` of PISMC (``has_observer`` selects PISMC + FASMO)."""
PI = KINDS.index("pi")
"""``kind`` of the industrial PI speed controller."""

CONTROLLER_DTYPE = np.dtype([
    ("kind", np.int64), ("has_observer", np.int64),
    # the nominal model: H/J_n [1/s], R/J_n [m/s² per N·m], J_n/R [N·m per m/s²], the
    # feed-forward torque T_g,n [N·m]
    ("a", np.float64), ("b", np.float64), ("inv_b", np.float64), ("gravity", np.float64),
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



def control_setup(rec, kind: int, model, *, torque_limit: float, h: float,
                  has_observer: bool) -> None:
    """Fill the common part of (B,) controller records: the law's ``kind``, the nominal model
    of its information level (``model``: ``a = H/J_n`` [1/s], ``b = R/J_n``, ``inv_b = J_n/R``
    [N·m per m/s²], the feed-forward torque ``gravity = T_g,n`` [N·m], (B,) arrays, a
    :class:`~elevator_analysis.controllers.information.NominalModel`), the torque limit [N·m]
    and the sample period ``h`` [s]; every run starts integrating (``active = 1``)."""
    c = Fields(rec)
    c.kind = kind
    c.a, c.b, c.inv_b, c.gravity = model.a, model.b, model.inv_b, model.gravity
    c.tmax = float(torque_limit)
    c.h, c.inv_h = float(h), 1.0 / h
    c.has_observer = has_observer
    c.active = 1.0                              # 1: integrate, 0: frozen (anti-windup)


@law
def control_step(c, o, ops, v_ref, a_ref, v_meas, u_applied):
    """One sample of a speed controller (with its observer): the saturated torque [N·m].

    The law's acceleration-level command ``acc`` becomes the torque on the nominal model,
    ``u = (J_n/R)(acc − D̂) + T_g,n`` (``inv_b = J_n/R``, ``gravity = T_g,n``), in this one
    place for every law. The observer works on the same model: it is fed
    ``u_applied − T_g,n``, with ``u_applied`` the torque the drive applied over the last
    sample. Saturation at ``±tmax`` with conditional integration: the next sample's integrand
    is frozen when the error pushes further into saturation (``(u_unsat − u)·e > 0``).
    """
    d_hat = observer_step(o, v_meas, u_applied - c.gravity) if c.has_observer else 0.0
    if c.kind == FOSMC:
        acc, e = fosmc_step(c, c.fosmc, ops, v_ref, a_ref, v_meas)
    elif c.kind == PISMC:
        acc, e = pismc_step(c, c.pismc, v_ref, a_ref, v_meas)
    else:
        acc, e = pi_step(c, c.pi, v_ref, a_ref, v_meas)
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
