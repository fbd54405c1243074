"""Where the closed-loop laws run: as numpy, or compiled by numba.

The laws of every block (operator, observer, controllers, plant) and the simulator's time
loop are written once, in :mod:`elevator_analysis._laws`. This module hands out that code
in one of two forms:

``"numpy"``
    The functions run as written, on ``(B,)`` arrays. Always available. Batches of many
    runs are fast; a single run pays numpy's call overhead (tens of µs per sample).
``"numba"``
    The same source compiled by `numba <https://numba.pydata.org>`_ (``pip install
    "elevator-analysis[fast]"``). A single run is about ten times faster (the numpy
    backend pays numpy's call overhead at every sample); a large batch about as fast as
    numpy. The first use on a machine compiles the loop (about 30 s) and caches it: in
    ``NUMBA_CACHE_DIR`` when set, else next to the package, else in the user's cache
    directory (``~/.cache``). A new process then loads it in about a second. With no
    writable place at all, the laws are compiled in every process (a ``RuntimeWarning``
    says so).
``"auto"`` (default)
    ``"numba"`` when numba is installed, else ``"numpy"``. The environment variable
    ``ELEVATOR_ANALYSIS_BACKEND`` (``numpy``, ``numba`` or ``auto``) sets the default.

Both forms agree to round-off, not bit for bit (numba's ``tanh``, ``log`` and ``pow`` are
not numpy's); within one backend a batch gives the same numbers as its runs one by one.
A controller that is not one of the toolkit's laws runs on the numpy backend only.

Examples
--------
>>> resolve_backend("numpy")
'numpy'
>>> laws("numpy").__name__
'elevator_analysis._laws'
>>> resolve_backend("cuda")
Traceback (most recent call last):
...
ValueError: backend must be one of ['auto', 'numpy', 'numba'], got 'cuda'
"""

from __future__ import annotations

import importlib.util
import os
import sys
import threading
import warnings
from types import ModuleType

from . import _laws

__all__ = ["BACKENDS", "numba_available", "resolve_backend", "laws", "warm_up", "ENV_VAR"]

BACKENDS = ("auto", "numpy", "numba")
"""Accepted backend names."""

ENV_VAR = "ELEVATOR_ANALYSIS_BACKEND"
"""Environment variable giving the default backend (one of :data:`BACKENDS`)."""

_JIT_NAME = "elevator_analysis._laws_numba"
_lock = threading.Lock()
_jit_module: ModuleType | None = None


def numba_available() -> bool:
    """Whether numba can be imported (the ``fast`` extra is installed)."""
    return importlib.util.find_spec("numba") is not None


def resolve_backend(backend: str | None = None, *, foreign: str | None = None) -> str:
    """The concrete backend (``"numpy"`` or ``"numba"``) that ``backend`` names.

    Parameters
    ----------
    backend : {"auto", "numpy", "numba"} or None
        ``None`` takes :data:`ENV_VAR`, else ``"auto"``.
    foreign : str, optional
        The name of a controller that is not one of the toolkit's laws, if the loop has one:
        ``"auto"`` then gives ``"numpy"`` and ``"numba"`` is refused.

    Raises
    ------
    ValueError
        An unknown name, or ``"numba"`` when numba is not installed or for a foreign
        controller.
    """
    source = "backend"
    if backend is None:
        backend = os.environ.get(ENV_VAR, "").strip().lower() or "auto"
        source = ENV_VAR
    if backend not in BACKENDS:
        raise ValueError(f"{source} must be one of {list(BACKENDS)}, got {backend!r}")
    if backend == "numba" and foreign is not None:
        raise ValueError(f"{source} 'numba' runs the toolkit's controllers only; {foreign} is "
                         "not one of them: use backend 'numpy'")
    if backend == "auto":
        return "numba" if foreign is None and numba_available() else "numpy"
    if backend == "numba" and not numba_available():
        raise ValueError(f"{source} 'numba' needs numba: pip install \"elevator-analysis[fast]\"")
    return backend


def _exec_jit(cache: bool) -> ModuleType:
    spec = importlib.util.spec_from_file_location(_JIT_NAME, _laws.__file__)
    module = importlib.util.module_from_spec(spec)
    module._JIT = True              # read by the source before anything is defined
    module._CACHE = cache
    sys.modules[_JIT_NAME] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[_JIT_NAME]
        raise
    return module


def _load_jit() -> ModuleType:
    global _jit_module
    with _lock:
        if _jit_module is None:
            try:
                _jit_module = _exec_jit(cache=True)
            except RuntimeError as exc:
                # numba finds no writable cache directory (read-only install, no writable
                # home): compile in this process instead of failing the run
                if "cannot cache" not in str(exc):
                    raise
                warnings.warn(
                    "numba cannot cache the compiled laws here (no writable cache "
                    "directory); they are compiled in every process, about 30 s. Set "
                    "NUMBA_CACHE_DIR to a writable directory to cache them.",
                    RuntimeWarning, stacklevel=3)
                _jit_module = _exec_jit(cache=False)
    return _jit_module


def laws(backend: str | None = None) -> ModuleType:
    """The module of laws for ``backend`` (:func:`resolve_backend`).

    Returns
    -------
    module
        ``elevator_analysis._laws`` (numpy) or its numba-compiled copy.
    """
    if resolve_backend(backend) == "numba":
        return _load_jit()
    return _laws


def warm_up(backend: str | None = None) -> str:
    """Compile (or load from the cache) the laws of ``backend`` in this process.

    A sweep calls it before it starts its worker processes, so that they load the compiled
    code from the disk cache instead of each compiling it at once. It runs one 10 ms
    closed loop; with numpy it does nothing.

    Returns
    -------
    str
        The concrete backend, ``"numpy"`` or ``"numba"``.
    """
    name = resolve_backend(backend)
    if name == "numba":
        from .cases import Case
        from .controllers import controller
        from .simulator import simulate

        simulate(Case("warm-up", h=1e-3, duration=0.01), controller("fosmc-obs"),
                 backend="numba", ride=False)
    return name
