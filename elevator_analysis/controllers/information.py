r"""Information levels: what a law knows of the elevator, the same for every controller.

A controller's level fixes its nominal rim-speed model and its feed-forward torque,

.. math:: \dot v_s = -\frac{H}{J_n} v_s + \frac{R}{J_n}(T_e - T_{g,n}) + D_n ,

identically for every law: each law computes an acceleration-level command on this model
and the kernel (:func:`elevator_analysis._kernels.control_step`) applies
``u = (J_n/R)(acc − D̂) + T_g,n`` for all of them in one place; the observer uses the same
``a = H/J_n``, ``b = R/J_n`` and is fed the applied torque minus ``T_g,n``; the logged
``d_true`` is the lumped disturbance ``D_n`` on this model.

``"paper"`` (the default)
    The paper's laws as published: ``J_n = J`` (sheave and rotor), ``b = R/J``, no gravity
    feed-forward (``T_g,n = 0``).
``"nominal"``
    The design elevator at a stated design payload ``m_d`` (default half the rated load):
    ``J_n = J_eq(m_d) = J + R²(m_car,empty + m_d + m_cwt)`` (with the rope masses lumped at
    the start position, :meth:`~elevator_analysis.model.params.ElevatorParams.lumped_masses`)
    and ``T_g,n = T_g(m_d)`` at the start position: a drive with data-sheet masses and no
    load weighing.
``"weighing"``
    As ``"nominal"`` with ``m_d`` replaced by each run's weighed payload, the true payload
    plus the case drive's ``load_weighing_error × rated load``
    (:meth:`~elevator_analysis.simulation.drive.Drive.weighed_payload`): a drive with load
    weighing (almost every modern elevator). A run of no particular case weighs ``m_d``.

At brake release with zero error and ``a_ref = 0`` every law at one level commands the same
torque, ``T_g,n``.

This module needs no compiled code (the command line's ``--help`` lists the levels).

Examples
--------
>>> from elevator_analysis.model.params import ElevatorParams
>>> m = nominal_model(ElevatorParams(), "nominal", 800.0, None, 1)
>>> float(m.gravity[0]), round(float(m.inv_b[0]), 3)        # balanced at half load
(0.0, 1032.154)
>>> check_level("full")
Traceback (most recent call last):
...
ValueError: information must be one of ['paper', 'nominal', 'weighing'], got 'full'
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from elevator_analysis.model.params import GRAVITY

__all__ = ["LEVELS", "NominalModel", "check_level", "check_design_payload", "nominal_model"]

LEVELS = ("paper", "nominal", "weighing")
"""The information levels, from the least a law knows to the most."""

class NominalModel(NamedTuple):
    """A law's nominal rim-speed model for each run of a batch, (B,) arrays.

    Attributes
    ----------
    a : ndarray
        ``H/J_n`` [1/s].
    b : ndarray
        ``R/J_n`` [m/s² per N·m].
    inv_b : ndarray
        ``J_n/R`` [N·m per m/s²].
    gravity : ndarray
        The feed-forward torque ``T_g,n`` [N·m].
    """

    a: np.ndarray
    b: np.ndarray
    inv_b: np.ndarray
    gravity: np.ndarray


def check_level(level) -> str:
    """``level`` if it is one of :data:`LEVELS`, else ``ValueError`` naming it and them."""
    if not isinstance(level, str) or level not in LEVELS:
        raise ValueError(f"information must be one of {list(LEVELS)}, got {level!r}")
    return level


def check_design_payload(design, design_payload) -> float:
    """The design payload ``m_d`` [kg]: half the rated load of ``design`` when ``None``,
    else a number in ``[0, 1.25 × rated load]`` (``ValueError`` naming field, unit, range)."""
    from elevator_analysis.errors import check_range

    if design_payload is None:
        return 0.5 * float(design.rated_load)
    if isinstance(design_payload, bool | str):
        raise ValueError(f"design_payload must be a number [kg], got {design_payload!r}")
    return check_range("design_payload", design_payload, "kg", 0.0,
                       1.25 * float(design.rated_load), low_inclusive=True,
                       high_inclusive=True)


def nominal_model(design, level: str, design_payload: float, cases, batch_size: int
                  ) -> NominalModel:
    """The nominal model of each run at an information level (module docstring).

    Parameters
    ----------
    design : ElevatorParams
        The law's design elevator.
    level : {"paper", "nominal", "weighing"}
        The information level.
    design_payload : float
        ``m_d`` [kg], the payload of ``"nominal"`` (and of ``"weighing"`` without a case).
    cases : sequence of Case or None
        The runs' cases (``"weighing"`` weighs their payloads).
    batch_size : int
        The number of runs ``B``.

    Returns
    -------
    NominalModel
    """
    B = int(batch_size)
    p = design
    if check_level(level) == "paper":
        return NominalModel(np.full(B, p.viscous_friction / p.sheave_inertia),
                            np.full(B, p.control_gain), np.full(B, 1.0 / p.control_gain),
                            np.zeros(B))
    if level == "weighing" and cases is not None:
        m = np.array([c.drive.weighed_payload(c.params) for c in cases], dtype=float)
    else:
        m = np.full(B, float(design_payload))
    R = p.sheave_radius
    m_cwt, m_car, J = p.lumped_masses(0.0)          # the parameters themselves for massless
    reflected = m_car - p.payload + m_cwt           # ropes; lumped at the start otherwise
    J_n = J + R * R * (reflected + m)
    # T_g(m) at the start position: the imbalance of the car with payload m and, for rope
    # masses, the ropes' term (0 for massless ropes)
    ropes = float(p.gravity_torque_at(0.0)) - p.gravity_torque
    gravity = (p.car_total_mass - p.payload + m - p.counterweight_mass) * GRAVITY * R + ropes
    return NominalModel(p.viscous_friction / J_n, R / J_n, J_n / R, gravity)
