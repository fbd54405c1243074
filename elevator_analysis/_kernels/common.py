"""What every kernel module shares: the compilation settings, the records and two helpers.

Every compiled function of the kernels is made by :data:`jit` or :data:`law` (the toolkit's
cached ``numba.njit``, :mod:`elevator_analysis._jitcache`), or by
:func:`~elevator_analysis._jitcache.compiled` with ``parallel=True`` for the batch's time
loop.
"""

from __future__ import annotations

import math

import numpy as np

from elevator_analysis._jitcache import compiled

__all__ = ["jit", "law", "records", "Fields", "power", "max_nan"]

jit = compiled(nogil=True, error_model="numpy")
"""The one compilation setting of the laws (``error_model="numpy"``: x/0 is inf, not an
exception)."""

law = compiled(nogil=True, error_model="numpy", inline="always")
"""The per-sample laws: inlined into their callers by numba (no call overhead nor reference
counting of array arguments at each sample)."""


def records(dtype: np.dtype, n: int) -> np.recarray:
    """``n`` zeroed records of ``dtype`` (a ``recarray``, so the laws run as plain Python)."""
    return np.zeros(n, dtype=dtype).view(np.recarray)


class Fields:
    """Attribute access to the fields of a record array, for filling it from Python:
    ``Fields(rec).k4 = value`` is ``rec["k4"][:] = value`` (``recarray``'s own attribute
    access costs several µs per call).

    Examples
    --------
    >>> f = Fields(records(np.dtype([("limit", np.float64)]), 2))
    >>> f.limit = 8000.0
    >>> f.limit.tolist()
    [8000.0, 8000.0]
    """

    __slots__ = ("_a",)

    def __init__(self, rec: np.ndarray):
        object.__setattr__(self, "_a", rec.view(np.ndarray))

    def __getattr__(self, name: str) -> np.ndarray:
        return self._a[name]

    def __setattr__(self, name: str, value) -> None:
        self._a[name] = value


@law
def power(x, p):
    """``x ** p`` [-] for ``x ≥ 0``; 0.5 and 2 by ``sqrt`` and ``x·x`` (as numpy's fast paths)."""
    if p == 0.5:
        return math.sqrt(x)
    if p == 2.0:
        return x * x
    return x ** p


@law
def max_nan(x, y):
    """``max(x, y)`` that propagates a NaN ``x`` (as ``np.maximum``)."""
    return x if (x >= y or x != x) else y
