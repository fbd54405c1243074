"""The sampled plant's step: exact ZOH on the interpolated stiffness tables that
:class:`~elevator_analysis.model.plant.SampledPlant` builds, and the plant's record."""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis._kernels.common import jit, law

__all__ = ["Z_X_CWT", "Z_V_CWT", "Z_X_CAR", "Z_V_CAR", "Z_THETA", "Z_OMEGA", "Z_A_CAR",
           "Z_A_RIM", "PLANT_DTYPE", "plant_step", "plant_batch"]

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
