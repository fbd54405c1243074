"""What every kernel module shares: the compilation settings, the records and two helpers.

Every compiled function of the kernels is made by :data:`jit` or :data:`law` (the toolkit's
cached ``numba.njit``, :mod:`elevator_analysis._jitcache`), or by
:func:`~elevator_analysis._jitcache.compiled` with ``parallel=True`` for the batch's time
loop.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic, overload

from elevator_analysis._jitcache import compiled

__all__ = ["jit", "law", "records", "Fields", "power", "max_nan", "fma", "in_threads"]

jit = compiled(nogil=True, error_model="numpy")
"""The one compilation setting of the laws (``error_model="numpy"``: x/0 is inf, not an
exception)."""

law = compiled(nogil=True, error_model="numpy", inline="always")
"""The per-sample laws: inlined into their callers by numba (no call overhead nor reference
counting of array arguments at each sample)."""


def in_threads(fn, items) -> None:
    """``fn(item)`` for every item, on as many threads as numba's (``numba.get_num_threads``:
    a sweep's worker sets it to its share of the cores); ``fn`` runs compiled ``nogil`` code
    on its own part of the outputs, so the threads run at once and the results do not depend
    on their number.

    Examples
    --------
    >>> out = np.zeros(4)
    >>> def fill(i):
    ...     out[i] = i * i
    >>> in_threads(fill, range(4))
    >>> out.tolist()
    [0.0, 1.0, 4.0, 9.0]
    """
    items = list(items)
    # one item asks nothing of numba: ``get_num_threads`` starts its thread pool, and a
    # process whose pool runs cannot fork (a sweep forks its workers after a single run)
    if len(items) <= 1:
        for item in items:
            fn(item)
        return
    import numba

    workers = min(len(items), max(1, int(numba.get_num_threads())))
    if workers <= 1:
        for item in items:
            fn(item)
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(workers) as pool:
        for _ in pool.map(fn, items):
            pass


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


def fma(x, y, z):
    """``x·y + z`` rounded once (IEEE 754 fused multiply-add), as compiled code computes it.

    Compiled, it is the processor's instruction (``llvm.fma``); as plain Python
    (``NUMBA_DISABLE_JIT=1``) the exact rational result rounded once, which is the same
    number.

    Examples
    --------
    >>> fma(0.1, 10.0, -1.0) == 0.1 * 10.0 - 1.0     # one rounding keeps the error of 0.1
    False
    """
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return x * y + z
    return float(Fraction(x) * Fraction(y) + Fraction(z))


@intrinsic
def _fma(typingctx, x, y, z):
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        f = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(f, args)

    return sig, codegen


@overload(fma)
def _fma_compiled(x, y, z):
    return lambda x, y, z: _fma(x, y, z)
