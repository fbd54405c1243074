"""Deprecated: the closed-loop laws always run compiled by numba.

The laws of every block and the time loop are written once, as scalar numba code, in
:mod:`elevator_analysis._kernels`; there is no numpy copy any more. This module stays so
that scripts keep working: ``backend=`` (in :func:`~elevator_analysis.simulation.simulator.simulate`
and friends), the CLI's ``--backend`` and the environment variable
``ELEVATOR_ANALYSIS_BACKEND`` are accepted and ignored, with a deprecation note. For
debugging or coverage, ``NUMBA_DISABLE_JIT=1`` runs the same source as plain Python.

Examples
--------
>>> resolve_backend()
'numba'
"""

from __future__ import annotations

import warnings

__all__ = ["BACKENDS", "numba_available", "resolve_backend", "warm_up", "ENV_VAR"]

BACKENDS = ("auto", "numpy", "numba")
"""Backend names still accepted (and ignored) by ``--backend`` and ``backend=``."""

ENV_VAR = "ELEVATOR_ANALYSIS_BACKEND"
"""Environment variable that used to choose the backend; ignored."""


def numba_available() -> bool:
    """Always True: numba is a required dependency.

    Examples
    --------
    >>> numba_available()
    True
    """
    return True


def resolve_backend(backend: str | None = None, **_ignored) -> str:
    """``"numba"``, whatever ``backend`` names (a ``DeprecationWarning`` when one is given).

    Parameters
    ----------
    backend : str, optional
        Ignored.
    **_ignored
        Ignored (the former ``foreign=`` keyword).

    Returns
    -------
    str
        ``"numba"``.

    Examples
    --------
    >>> resolve_backend()
    'numba'
    """
    if backend is not None:
        warnings.warn("backend is deprecated and ignored: the laws always run compiled by "
                      "numba", DeprecationWarning, stacklevel=2)
    return "numba"


def warm_up(backend: str | None = None) -> str:
    """Compile (or load from numba's disk cache) the time loop in this process.

    A sweep calls it before it starts its worker processes, so that they load the compiled
    code from the disk cache instead of each compiling it at once. It runs one 10 ms
    closed loop.

    Parameters
    ----------
    backend : str, optional
        Ignored (deprecated).

    Returns
    -------
    str
        ``"numba"``.

    Examples
    --------
    >>> warm_up()
    'numba'
    """
    from elevator_analysis.controllers.factory import controller
    from elevator_analysis.simulation.cases import Case
    from elevator_analysis.simulation.simulator import simulate

    simulate(Case("warm-up", h=1e-3, duration=0.01), controller("fosmc-obs"), ride=False)
    return "numba"
