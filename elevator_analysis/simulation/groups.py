"""Controller groups: several controllers on slices of one batch, and the interface a
controller of your own implements.

Examples
--------
>>> from elevator_analysis.controllers.factory import controller
>>> g = ControllerGroup([(controller("fosmc"), 2), (controller("pi"), 1)])
>>> [(name, lo, hi) for name, lo, hi in ((c.name, lo, hi) for c, lo, hi in leaves(g, 3))]
[('fosmc', 0, 2), ('pi', 2, 3)]
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from elevator_analysis.model.params import ElevatorParams

__all__ = ["Block", "ControllerGroup", "leaves", "describe"]


@runtime_checkable
class Block(Protocol):
    """A speed controller of your own: what :func:`~.loop.simulate_batch` calls.

    A controller written in Python needs exactly these two methods: the simulator calls
    :meth:`reset` once before the loop and :meth:`step` at every sample, from Python (about
    10 µs per sample and controller, plus the step itself). The toolkit's controllers
    (:class:`~elevator_analysis.controllers.speed.SpeedController`) have them too, for stepping
    by hand, but the simulator runs them in its compiled loop from the records their
    ``prepare(cases, h)`` returns, and never changes them. Optional
    attributes, read when present: ``name`` (str, default the class name), ``design`` (the
    :class:`~elevator_analysis.model.params.ElevatorParams` of the nominal model used for
    ``d_true``; default nominal), ``gains`` (a mapping or an object with ``to_dict()``,
    default ``{}``) and ``last`` (a dict with ``"s"`` and ``"d_hat"``, (B,) arrays after each
    step; default zeros).

    Examples
    --------
    >>> from elevator_analysis.controllers.factory import controller
    >>> isinstance(controller("fosmc"), Block)
    True
    """

    def reset(self, batch_size: int, h: float) -> None:
        """Start ``batch_size`` independent loops sampled every ``h`` [s]."""

    def step(self, t: float, v_ref, a_ref, v_meas):
        """Torque [N·m] (B,) for the sample at ``t`` [s] from the (B,) reference speed [m/s],
        acceleration [m/s²] and measured rim speed [m/s]."""


# ---------------------------------------------------------------- controller group
class ControllerGroup:
    """Several controllers acting on consecutive slices of one batch.

    :func:`~.loop.simulate_batch` runs each member on its slice (the toolkit's controllers
    in the compiled loop, any other from Python), so FOSMC + observer, FOSMC and PISMC run
    side by side in one time loop. The group also has the :class:`Block` methods, to step
    its members by hand.

    Parameters
    ----------
    parts : sequence of (controller, int)
        Each controller with the number of consecutive runs it drives.

    Examples
    --------
    >>> from elevator_analysis.controllers.factory import controller
    >>> g = ControllerGroup([(controller("fosmc"), 2), (controller("pismc"), 1)])
    >>> g.reset(3, 1e-3)
    >>> g.step(0.0, np.zeros(3), np.zeros(3), np.zeros(3)).shape
    (3,)
    """

    name = "group"

    def __init__(self, parts):
        self.parts = [(c, int(n)) for c, n in parts]
        if not self.parts or any(n < 1 for _, n in self.parts):
            raise ValueError("parts must be a non-empty list of (controller, count >= 1)")
        self.size = sum(n for _, n in self.parts)
        self.slices = []
        start = 0
        for _, n in self.parts:
            self.slices.append(slice(start, start + n))
            start += n
        self.design = getattr(self.parts[0][0], "design", None)
        self.gains = None
        self.last: dict[str, np.ndarray] = {}

    def reset(self, batch_size: int, h: float) -> None:
        """Reset every member on its slice for stepping by hand; ``batch_size`` must equal the
        total count.

        Parameters
        ----------
        batch_size : int
            Number of runs, equal to the group's total count.
        h : float
            Sample period [s].
        """
        if batch_size != self.size:
            raise ValueError(f"the controller group drives {self.size} runs, got a batch "
                             f"of {batch_size}")
        for c, n in self.parts:
            c.reset(n, h)
        self.last = {"s": np.zeros(self.size), "d_hat": np.zeros(self.size),
                     "torque_unsat": np.zeros(self.size)}

    def step(self, t, v_ref, a_ref, v_meas):
        """Step every member on its slice by hand and gather torques and ``last`` signals.

        Parameters
        ----------
        t : float
            Sample time [s].
        v_ref : array_like
            Reference speed [m/s], (B,) or scalar.
        a_ref : array_like
            Reference acceleration [m/s²], (B,) or scalar.
        v_meas : array_like
            Measured rim speed [m/s], (B,) or scalar.

        Returns
        -------
        numpy.ndarray
            Torque commands [N·m], shape (B,).
        """
        B = self.size

        def batch(x):
            return np.broadcast_to(np.asarray(x, dtype=float), (B,))

        v_ref, a_ref, v_meas = batch(v_ref), batch(a_ref), batch(v_meas)
        u = np.empty(B)
        for (c, _), sl in zip(self.parts, self.slices, strict=True):
            u[sl] = c.step(t, v_ref[sl], a_ref[sl], v_meas[sl])
        self.last["torque_unsat"][:] = u      # kept for a foreign member that reports none
        for (c, _), sl in zip(self.parts, self.slices, strict=True):
            for key, value in getattr(c, "last", {}).items():
                if key in self.last:
                    self.last[key][sl] = value
        return u

    def per_run(self) -> list[tuple[str, dict, object, dict | None]]:
        """``(name, gains dict, design, information)`` of each run's controller.

        Returns
        -------
        list of tuple
            One ``(name, gains, design, information)`` per run, in batch order
            (:func:`describe`).
        """
        out = []
        for c, n in self.parts:
            out.extend(describe(c, n))
        return out


def leaves(c, n: int, offset: int = 0) -> list[tuple[Any, int, int]]:
    """The controllers of ``c`` driving ``n`` runs from ``offset`` (a group's members,
    recursively) as ``(c, lo, hi)``."""
    if isinstance(c, ControllerGroup):
        out = []
        for (m, count), sl in zip(c.parts, c.slices, strict=True):
            out.extend(leaves(m, count, offset + sl.start))
        return out
    return [(c, offset, offset + n)]


def describe(c, n: int) -> list[tuple[str, dict, object, dict | None]]:
    """Per-run ``(name, gains, design, information)`` of a controller driving ``n`` runs;
    ``information`` is ``{"level", "design_payload"}`` for a toolkit controller (None for one
    written in Python)."""
    if isinstance(c, ControllerGroup):
        return c.per_run()
    gains = getattr(c, "gains", None)
    gains = gains.to_dict() if callable(getattr(gains, "to_dict", None)) else dict(gains or {})
    observer = getattr(c, "observer", None)
    if observer is not None:
        gains = dict(gains, **{f"observer_{k}": v for k, v in observer.gains.to_dict().items()})
    name = getattr(c, "name", None) or type(c).__name__
    design = getattr(c, "design", None) or ElevatorParams()
    level = getattr(c, "information", None)
    info = (None if not isinstance(level, str) else
            {"level": level, "design_payload": float(c.design_payload)})
    rows = []
    for i in range(n):
        g = {k: (v[i] if isinstance(v, list | np.ndarray) and len(v) == n else v)
             for k, v in gains.items()}
        rows.append((name, g, design, info))
    return rows
