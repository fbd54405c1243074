"""Exceptions and validation helpers shared by the whole toolkit.

Every error a user can provoke derives from :class:`ElevatorAnalysisError` or is a
:class:`ValueError`; the command line turns both into one line on stderr.
"""

from __future__ import annotations

import math

__all__ = [
    "ElevatorAnalysisError",
    "SimulationDivergedError",
    "OptimizationError",
    "check_range",
    "check_finite",
]


class ElevatorAnalysisError(Exception):
    """Base class of the toolkit's own errors.

    Examples
    --------
    >>> issubclass(SimulationDivergedError, ElevatorAnalysisError)
    True
    """


class SimulationDivergedError(ElevatorAnalysisError, RuntimeError):
    """A simulation produced a non-finite or out-of-bounds state.

    Parameters
    ----------
    message : str
        What diverged, and why.
    time : float, optional
        Simulation time [s] of the divergence.

    Attributes
    ----------
    time : float
        Simulation time [s] at which divergence was detected.

    Examples
    --------
    >>> SimulationDivergedError("speed exceeded 10 m/s", time=2.5).time
    2.5
    """

    def __init__(self, message: str, time: float | None = None):
        super().__init__(message)
        self.time = time


class OptimizationError(ElevatorAnalysisError, RuntimeError):
    """An optimiser (IPOPT through CasADi) did not converge.

    Parameters
    ----------
    message : str
        What failed.
    status : str, optional
        IPOPT's return status, appended to the message.

    Attributes
    ----------
    status : str
        The solver's return status, e.g. ``"Infeasible_Problem_Detected"``.

    Examples
    --------
    >>> err = OptimizationError("no profile", "Infeasible_Problem_Detected")
    >>> str(err)
    'no profile (IPOPT status: Infeasible_Problem_Detected)'
    >>> err.status
    'Infeasible_Problem_Detected'
    """

    def __init__(self, message: str, status: str | None = None):
        super().__init__(message if status is None else f"{message} (IPOPT status: {status})")
        self.status = status


def _fmt(x: float) -> str:
    return f"{x:g}"


def check_range(
    name: str,
    value: float,
    unit: str,
    low: float | None = None,
    high: float | None = None,
    *,
    low_inclusive: bool = False,
    high_inclusive: bool = True,
) -> float:
    """Check that ``value`` is a finite number inside an interval.

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : float
        The value to check.
    unit : str
        Unit printed in the message (``"kg"``, ``"m"``, ``"-"`` for dimensionless).
    low, high : float, optional
        Bounds; ``None`` means unbounded on that side.
    low_inclusive, high_inclusive : bool
        Whether the bounds themselves are allowed.

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    ValueError
        Naming the field, its unit and its valid range.

    Examples
    --------
    >>> check_range("sheave_radius", 0.26, "m", 0.0, 5.0)
    0.26
    """
    lo_b = "[" if low_inclusive else "("
    hi_b = "]" if high_inclusive else ")"
    lo_s = "-inf" if low is None else _fmt(low)
    hi_s = "inf" if high is None else _fmt(high)
    if high is None:
        hi_b = ")"
    if low is None:
        lo_b = "("
    rng = f"{lo_b}{lo_s}, {hi_s}{hi_b}"
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        raise ValueError(f"{name} must be a number in {rng} {unit}, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in {rng} {unit}, got {value!r}") from None
    bad = not math.isfinite(v)
    if not bad and low is not None:
        bad = v < low or (v == low and not low_inclusive)
    if not bad and high is not None:
        bad = v > high or (v == high and not high_inclusive)
    if bad:
        raise ValueError(f"{name} must be in {rng} {unit}, got {value!r}")
    return v


def check_finite(name: str, values) -> None:
    """Raise ``ValueError`` if an array contains NaN or infinity.

    Examples
    --------
    >>> check_finite("values", [1.0, 2.0])
    """
    import numpy as np

    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        idx = int(np.flatnonzero(~np.isfinite(arr.ravel()))[0])
        raise ValueError(f"{name} must be finite; element {idx} is {arr.ravel()[idx]!r}")
