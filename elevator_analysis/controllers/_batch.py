"""What a block's ``prepare(cases, h)`` takes: a batch of cases (or a number of runs) and a
sample period, checked once for every block."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["batch_of", "check_period"]


def batch_of(cases) -> tuple[int, Sequence | None]:
    """``(B, cases)`` of what a block's ``prepare`` takes: a sequence of cases, or a number
    of runs of no particular case (``(B, None)``)."""
    if isinstance(cases, int | np.integer) and not isinstance(cases, bool):
        B, cases = int(cases), None
    else:
        cases = list(cases)
        B = len(cases)
    if B < 1:
        raise ValueError(f"batch_size must be a whole number >= 1, got {B!r}")
    return B, cases


def check_period(h: float) -> float:
    """``h`` as a float; ``ValueError`` unless it is a finite positive sample period [s]."""
    if not (isinstance(h, int | float | np.floating) and h > 0.0 and math.isfinite(h)):
        raise ValueError(f"h must be in (0, inf) s, got {h!r}")
    return float(h)
