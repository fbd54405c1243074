"""Exceptions, validation helpers and interrupts shared by the whole toolkit.

Every error a user can provoke derives from :class:`ElevatorAnalysisError` or is a
:class:`ValueError`; the command line turns both into one line on stderr. A SIGTERM that the
command line turns into an exception is :class:`Terminated`; native solvers that would
swallow an interrupt run under :func:`deferred_interrupts`.
"""

from __future__ import annotations

import contextlib
import math

__all__ = [
    "ElevatorAnalysisError",
    "SimulationDivergedError",
    "OptimizationError",
    "Terminated",
    "check_range",
    "check_finite",
    "did_you_mean",
    "deferred_interrupts",
    "interrupt_pending",
]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C (exit status 143).

    Examples
    --------
    >>> issubclass(Terminated, KeyboardInterrupt)
    True
    """


_HELD: list[BaseException] = []      # interrupts held while native code runs
_DEPTH = [0]


def interrupt_pending() -> bool:
    """Whether an interrupt arrived inside :func:`deferred_interrupts` and waits to be raised.

    An IPOPT iteration callback asks it to stop the solve at the next iteration.

    Examples
    --------
    >>> interrupt_pending()
    False
    """
    return bool(_HELD)


@contextlib.contextmanager
def deferred_interrupts():
    """Run native code that would swallow an exception raised by a signal handler.

    CasADi calls Python's signal handlers while IPOPT (or an integrator) runs; an exception
    they raise (``KeyboardInterrupt``, :class:`Terminated`) is caught by CasADi, which prints
    a warning and carries on. Inside this block the SIGINT and SIGTERM handlers still run,
    but an exception they raise is held instead: :func:`interrupt_pending` becomes true (an
    IPOPT iteration callback then stops the solve) and the exception is raised when the
    block ends, in place of whatever the interrupted solve raised. A handler that does not
    raise (a first Ctrl-C that only asks to stop after the current solve) changes nothing.
    A no-op outside the main thread; nested blocks raise at the outermost.

    It also makes a short critical section whole (a chunk's rows written and counted):
    blocking the signals with ``pthread_sigmask`` would not do, as the kernel then hands
    a process-wide signal to another thread and Python still runs the handler in the main
    thread at once.

    Examples
    --------
    >>> with deferred_interrupts():
    ...     pass
    >>> interrupt_pending()
    False
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _DEPTH[0]:                        # nested: the outermost block raises
        _DEPTH[0] += 1
        try:
            yield
        finally:
            _DEPTH[0] -= 1
        return

    def holding(previous):
        def handler(signum, frame):
            try:
                previous(signum, frame)
            except BaseException as exc:  # noqa: BLE001 - held, raised when the block ends
                _HELD.append(exc)
        return handler

    old = {}
    _DEPTH[0] = 1
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous = signal.getsignal(sig)
            if callable(previous):
                old[sig] = signal.signal(sig, holding(previous))
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        _DEPTH[0] = 0
        held = _HELD[:]
        _HELD.clear()
        if held:
            raise held[0]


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


def did_you_mean(word: object, choices) -> str:
    """``" did you mean 'x'?"`` for the valid name nearest a misspelt one, else ``""``.

    Parameters
    ----------
    word : object
        The unknown name (a key or table of a configuration file).
    choices : iterable of str
        The valid names.

    Returns
    -------
    str
        The hint, with a leading space, for the end of a one-line message.

    Examples
    --------
    >>> did_you_mean("sheave_radious", ["sheave_radius", "car_mass"])
    " did you mean 'sheave_radius'?"
    >>> did_you_mean("zzz", ["car_mass"])
    ''
    """
    import difflib

    near = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" did you mean {near[0]!r}?" if near else ""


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
