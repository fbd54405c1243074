"""What a drive engineer counts as a run in spec, and the out-of-spec rate of many runs.

A run is **out of spec** when it diverged, or when any of its metrics passes the limit of
:class:`Spec`: the rim-speed RMSE, the share of samples at the torque limit, a sustained
oscillation (the ``oscillation`` metric: the RMS rim-speed error about its mean over the
second half of the final constant-reference phase), the stopping error and the rollback at
brake release (docs: theory/spec). Divergence is one part of being out of spec, not the
whole of it: a run can stay bounded and still be unusable.

Examples
--------
>>> spec = Spec()
>>> spec.check({"diverged": 0.0, "rmse": 0.002, "saturated_fraction": 0.0,
...             "oscillation": 3e-4, "stop_error": 0.004, "rollback": 0.0})
()
>>> spec.check({"diverged": 0.0, "rmse": 0.04, "saturated_fraction": 0.05,
...             "oscillation": 3e-4, "stop_error": 0.004, "rollback": 0.0})
('rmse', 'saturated_fraction')
>>> spec.check({"diverged": 1.0, "rmse": float("nan")})
('diverged',)
>>> Spec(max_rmse=-1.0)
Traceback (most recent call last):
...
ValueError: max_rmse must be a number in [0, inf] m/s (inf: not checked), got -1.0
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Spec", "SPEC_CRITERIA", "out_of_spec_rate"]


def _limit(unit: str, doc: str, default: float, high: float = math.inf):
    return field(default=default, metadata={"unit": unit, "high": high, "doc": doc})


@dataclass(frozen=True)
class Spec:
    """The limits a run must keep to be in spec (module docstring; docs: theory/spec).

    Every limit is checked with ``metric > limit``: a value at the limit is in spec. A limit
    of ``math.inf`` switches its criterion off. A metric that is NaN in a run that did not
    diverge (``stop_error`` while the reference still moves, ``oscillation`` without a final
    constant-reference phase) or absent from the metrics is not checked.

    Parameters
    ----------
    max_rmse : float
        Largest rim-speed RMSE over the run [m/s], in [0, inf]; default 5 mm/s.
    max_saturated_fraction : float
        Largest share of samples at the torque limit [-], in [0, 1]; default 0.01 (1 %).
    max_oscillation : float
        Largest ``oscillation`` [m/s] (the RMS rim-speed error about its mean over the second
        half of the final constant-reference phase), in [0, inf]; default 1 mm/s, a fifth of
        the RMSE limit, so that a run in spec does not owe its RMSE to a ripple that
        remains at standstill.
    max_stop_error : float
        Largest car position error at the end of the ride [m], in [0, inf]; default 10 mm,
        the levelling accuracy lifts are held to (EN 81-20: ±10 mm).
    max_rollback : float
        Largest car displacement against the travel direction [m], in [0, inf]; default
        10 mm (a car that sinks by more than the levelling accuracy at brake release is
        felt and seen at the sill).

    Examples
    --------
    >>> Spec().max_rmse, Spec(max_rmse=0.01).max_rmse
    (0.005, 0.01)
    >>> Spec().in_spec({"diverged": 0, "rmse": 0.006})
    False
    """

    max_rmse: float = _limit("m/s", "rim-speed RMSE", 5e-3)
    max_saturated_fraction: float = _limit("-", "share of samples at the torque limit",
                                           0.01, high=1.0)
    max_oscillation: float = _limit("m/s", "sustained rim-speed oscillation", 1e-3)
    max_stop_error: float = _limit("m", "stopping error", 0.01)
    max_rollback: float = _limit("m", "rollback", 0.01)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            unit, high = f.metadata["unit"], f.metadata["high"]
            rng = f"[0, {high:g}] {unit}" + (" (inf: not checked)" if high == math.inf else "")
            ok = not isinstance(value, bool | str)
            try:
                v = float(value)
            except (TypeError, ValueError):
                ok = False
            if not ok or math.isnan(v) or not 0.0 <= v <= high:
                raise ValueError(f"{f.name} must be a number in {rng}, got {value!r}")
            object.__setattr__(self, f.name, v)

    @property
    def limits(self) -> dict[str, float]:
        """``{metric: limit}`` of every criterion but divergence, in units of the metric.

        Examples
        --------
        >>> Spec().limits["rmse"]
        0.005
        """
        return {SPEC_CRITERIA[f.name]: getattr(self, f.name) for f in dataclasses.fields(self)}

    def check(self, metrics: Mapping[str, float]) -> tuple[str, ...]:
        """The criteria a run's metrics violate, in the order of :data:`SPEC_CRITERIA`.

        Parameters
        ----------
        metrics : Mapping[str, float]
            A run's metrics (``result.metrics``, a sweep row).

        Returns
        -------
        tuple of str
            ``()`` in spec; ``("diverged",)`` for a diverged run (flag ``diverged`` set, or
            a rim-speed RMSE that is NaN or infinite); else the names of the metrics past
            their limits.

        Examples
        --------
        >>> Spec().check({"diverged": 0.0, "rmse": 0.001, "rollback": 0.02})
        ('rollback',)
        """
        if _diverged(metrics):
            return ("diverged",)
        out = []
        for name, limit in self.limits.items():
            value = metrics.get(name)
            if value is None:
                continue
            v = float(value)
            if not math.isnan(v) and v > limit:
                out.append(name)
        return tuple(out)

    def check_batch(self, metrics: Mapping[str, Any]) -> list[tuple[str, ...]]:
        """:meth:`check` of every run of a batch (``BatchResult.metrics``: ``(B,)`` arrays).

        Parameters
        ----------
        metrics : Mapping[str, array_like]
            Each metric's values, one per run (scalars count as one run).

        Returns
        -------
        list of tuple of str
            The violated criteria of each run, in run order.

        Examples
        --------
        >>> nan = float("nan")
        >>> Spec().check_batch({"diverged": [0.0, 0.0, 1.0], "rmse": [1e-3, 9e-3, nan]})
        [(), ('rmse',), ('diverged',)]
        """
        cols = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in metrics.items()}
        n = {c.size for c in cols.values()}
        if len(n) > 1:
            raise ValueError(f"metrics must have one value per run each; got sizes {sorted(n)}")
        size = n.pop() if n else 0
        return [self.check({k: c[i] for k, c in cols.items()}) for i in range(size)]

    def in_spec(self, metrics: Mapping[str, float]) -> bool:
        """Whether a run's metrics violate no criterion (:meth:`check` is empty).

        Parameters
        ----------
        metrics : Mapping[str, float]
            A run's metrics.

        Returns
        -------
        bool
            True in spec.

        Examples
        --------
        >>> Spec().in_spec({"diverged": 0.0, "rmse": 0.001})
        True
        """
        return not self.check(metrics)

    def describe(self) -> str:
        """The limits in one line, for a table's caption or a bullet.

        Returns
        -------
        str
            Each checked limit in the unit a drive engineer reads (mm/s, %, mm).

        Examples
        --------
        >>> Spec().describe()[:51]
        'rim RMSE ≤ 5 mm/s, time at the torque limit ≤ 1 %, '
        >>> Spec(max_oscillation=float("inf")).describe().count("oscillation")
        0
        """
        parts = []
        for name, limit in self.limits.items():
            label, scale, unit = _LABELS[name]
            if limit == math.inf:
                continue
            parts.append(f"{label} ≤ {limit * scale:g} {unit}")
        return ", ".join(parts) if parts else "no limits (divergence only)"


SPEC_CRITERIA = {
    "max_rmse": "rmse",
    "max_saturated_fraction": "saturated_fraction",
    "max_oscillation": "oscillation",
    "max_stop_error": "stop_error",
    "max_rollback": "rollback",
}
"""The metric each limit of :class:`Spec` bounds (``diverged`` is the criterion before them)."""

_LABELS = {
    "rmse": ("rim RMSE", 1e3, "mm/s"),
    "saturated_fraction": ("time at the torque limit", 100.0, "%"),
    "oscillation": ("oscillation", 1e3, "mm/s"),
    "stop_error": ("stopping error", 1e3, "mm"),
    "rollback": ("rollback", 1e3, "mm"),
}


def _diverged(metrics: Mapping[str, float]) -> bool:
    flag = metrics.get("diverged", 0)
    try:
        flagged = bool(int(float(flag)))
    except (TypeError, ValueError):
        flagged = bool(flag)
    rmse = metrics.get("rmse")
    return flagged or (rmse is not None and not math.isfinite(float(rmse)))


def out_of_spec_rate(rows: Iterable[Mapping[str, float]], spec: Spec | None = None
                     ) -> dict[str, float]:
    """Out-of-spec rate of many runs, with divergence and each criterion as its parts.

    Parameters
    ----------
    rows : iterable of Mapping
        One mapping of metrics per run (sweep rows, ``result.metrics`` of many runs).
    spec : Spec, optional
        The limits (default ``Spec()``).

    Returns
    -------
    dict
        ``{"runs": n, "out_of_spec": r, "diverged": r, <metric>: r, ...}``: the share of
        runs [-] out of spec, diverged, and past each limit (a diverged run counts under
        ``diverged`` only, so the parts may overlap each other but never divergence).
        The rates are NaN for no rows.

    Examples
    --------
    >>> rows = [{"diverged": 0, "rmse": 0.001}, {"diverged": 0, "rmse": 0.01},
    ...         {"diverged": 1, "rmse": float("nan")}, {"diverged": 0, "rmse": 0.002}]
    >>> r = out_of_spec_rate(rows)
    >>> r["out_of_spec"], r["diverged"], r["rmse"]
    (0.5, 0.25, 0.25)
    """
    spec = Spec() if spec is None else spec
    keys = ("diverged", *spec.limits)
    counts = dict.fromkeys(keys, 0)
    n = bad = 0
    for row in rows:
        n += 1
        hit = spec.check(row)
        bad += bool(hit)
        for k in hit:
            counts[k] += 1
    rate = (lambda c: c / n) if n else (lambda c: math.nan)
    return {"runs": n, "out_of_spec": rate(bad), **{k: rate(c) for k, c in counts.items()}}
