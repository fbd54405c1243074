"""What a bit-for-bit reference depends on besides the code: the CPU's numerical kernels.

numpy's reductions and transcendental functions and OpenBLAS's kernels are chosen at run time
for the CPU (AVX2, AVX-512, ...), and they round differently. The offline numerics behind a
run (the fractional operator's sum-of-exponentials fit, the plant's matrix exponentials) can
therefore differ in their last bits from one kind of CPU to another, and a sign-switching
controller carries such a difference into every later sample. A digest of a run is thus a
reference for one kind of machine; :func:`fingerprint` names that kind.
"""

from __future__ import annotations

import ctypes
import glob
import os
import platform

import numpy as np


def _blas_core() -> str:
    """The OpenBLAS kernel family numpy uses here (e.g. "Haswell", "SkylakeX")."""
    folder = os.path.join(os.path.dirname(np.__file__), "..", "numpy.libs")
    for path in sorted(glob.glob(os.path.join(folder, "*openblas*"))):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename",
                     "openblas_get_corename64_", "openblas_get_corename"):
            func = getattr(lib, name, None)
            if func is not None:
                func.restype = ctypes.c_char_p
                return func().decode()
    return "unknown"


def _simd() -> str:
    """The widest of numpy's dispatch targets that this CPU runs."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as features
    for name in ("AVX512_SKX", "AVX512F", "AVX2", "AVX", "SSE42", "ASIMD"):
        if features.get(name):
            return name
    return "baseline"


def fingerprint() -> dict[str, str]:
    """``{"machine", "blas_core", "simd", "numpy"}`` of this process."""
    return {"machine": platform.machine(), "blas_core": _blas_core(), "simd": _simd(),
            "numpy": np.__version__}
