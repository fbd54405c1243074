"""The sampled plant's step: exact ZOH on the interpolated stiffness tables that
:class:`~elevator_analysis.model.plant.SampledPlant` builds, and the plant's record."""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis._kernels.common import fma, jit, law

__all__ = ["Z_X_CWT", "Z_V_CWT", "Z_X_CAR", "Z_V_CAR", "Z_THETA", "Z_OMEGA", "Z_A_CAR",
           "Z_A_RIM", "PLANT_DTYPE", "plant_step", "plant_batch", "table_expm"]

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


# ------------------------------------------------------------------ the stiffness tables
@jit
def _matmul7(X, Y, out):
    """``out = X Y`` of 7 × 7 matrices, each entry one fused multiply-add chain in ``k``
    order from 0 (the rounding of a BLAS ``dgemm`` of this size); the seven chains of a row
    advance together. (Loops to ``X.shape[0]``, not a constant: nothing to unroll, a short
    compile.)"""
    n = X.shape[0]
    for i in range(n):
        a0 = a1 = a2 = a3 = a4 = a5 = a6 = 0.0
        for k in range(n):
            x = X[i, k]
            a0 = fma(x, Y[k, 0], a0)
            a1 = fma(x, Y[k, 1], a1)
            a2 = fma(x, Y[k, 2], a2)
            a3 = fma(x, Y[k, 3], a3)
            a4 = fma(x, Y[k, 4], a4)
            a5 = fma(x, Y[k, 5], a5)
            a6 = fma(x, Y[k, 6], a6)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = a0, a1, a2, a3
        out[i, 4], out[i, 5], out[i, 6] = a4, a5, a6


@jit
def table_expm(scales, work, squarings, nodes, table, dtable):
    """The stiffness tables' matrix exponentials
    (:class:`~elevator_analysis.model.plant.SampledPlant`): ``Φ``, ``Γ`` into rows 0–5 of
    ``table`` (S, G, 8, 8) from each balanced augmented matrix ``D [[A h, b h], [0, 0]] D⁻¹``
    of ``work`` (S, G, 7, 7), ``D = diag(scales[j])``: scaled by ``2^−squarings[j]``, the
    degree-12 Taylor polynomial in Horner form, the squarings, unbalanced. Then ``dtable``,
    each node's difference to the next (the ``nodes[j]``-th repeated; zero past it)."""
    X = np.empty((7, 7))
    E = np.empty((7, 7))
    T = np.empty((7, 7))
    n7 = X.shape[0]
    G = work.shape[1]
    for j in range(work.shape[0]):
        d = scales[j]
        scale = 2.0 ** squarings[j]
        for g in range(G):
            w = work[j, g]
            for r in range(n7):
                for c in range(n7):
                    X[r, c] = w[r, c] / scale
                    E[r, c] = (1.0 if r == c else 0.0) + X[r, c] / 12.0
            for n in range(11, 0, -1):
                _matmul7(X, E, T)
                for r in range(n7):
                    for c in range(n7):
                        E[r, c] = (1.0 if r == c else 0.0) + T[r, c] / n
            for _ in range(squarings[j]):
                _matmul7(E, E, T)
                for r in range(n7):
                    for c in range(n7):
                        E[r, c] = T[r, c]
            t = table[j, g]
            for r in range(n7 - 1):
                for c in range(n7):
                    t[r, c] = E[r, c] / d[r] * d[c]
                t[r, 7] = 0.0
        last = min(nodes[j], G) - 1
        n8 = table.shape[2]
        for g in range(G):
            for r in range(n8):
                for c in range(n8):
                    if g < G - 1:
                        dtable[j, g, r, c] = table[j, g + 1, r, c] - table[j, g, r, c]
                    else:
                        dtable[j, g, r, c] = 0.0
        if last >= 1:
            for r in range(n8):
                for c in range(n8):
                    dtable[j, last, r, c] = dtable[j, last - 1, r, c]
