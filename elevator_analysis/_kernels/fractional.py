"""The streaming fractional operator: one sample of the sum-of-exponentials Grünwald–Letnikov
law (``FractionalOperator`` ``"soe"``; its weights are made in
:mod:`elevator_analysis.fractional`)."""

from __future__ import annotations

from elevator_analysis._kernels.common import jit, law

__all__ = ["soe_step", "soe_batch"]


@law
def soe_step(state, decay, coef, m, rows, x):
    """One sample of the streaming sum-of-exponentials GL operator; returns its output.

    ``state[:m]`` are the exponentials; a derivative keeps its newest ``rows − m`` samples in
    ``state[m:rows]`` (exact head weights) and feeds the oldest of them to the exponentials.
    The output is ``Σ coef · state`` summed in row order.
    """
    if rows == m:
        for i in range(m):
            state[i] = state[i] * decay[i] + x
    else:
        xin = state[m]
        for i in range(m):
            state[i] = state[i] * decay[i] + xin
        for i in range(m, rows - 1):
            state[i] = state[i + 1]
        state[rows - 1] = x
    acc = 0.0
    for i in range(rows):
        acc += coef[i] * state[i]
    return acc


@jit
def soe_batch(state, decay, coef, m, rows, x, out):
    """:func:`soe_step` for each row ``b`` of ``state`` (B, rows) with input ``x[b]``."""
    for b in range(x.shape[0]):
        out[b] = soe_step(state[b], decay, coef, m, rows, x[b])
