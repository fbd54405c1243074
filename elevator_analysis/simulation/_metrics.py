"""The ride-quality metrics of a batch's runs, from their stored car speed and acceleration
(used by :mod:`.loop`; the running metrics are summed in the compiled loop)."""

from __future__ import annotations

import numpy as np

from elevator_analysis._quantities import METRICS

__all__ = ["ride_metrics", "RIDE_KEYS", "RIDE_ALIASES"]

RIDE_KEYS = {m.ride_field: m.name for m in METRICS if m.ride_field is not None}
"""``profiles.ride_quality`` field → metric key (the one list of metrics)."""

RIDE_ALIASES = {m.name: m.alias_of for m in METRICS if m.source == "ride" and m.alias_of}
"""Extra names of two ride metrics (used by the sweep's CSV columns)."""


def ride_metrics(t, a_car, v_car, cases, diverged) -> dict[str, np.ndarray]:
    """Ride quality (:func:`elevator_analysis.profiles.reference.ride_quality`) of each run's
    car, all runs in one compiled call (:func:`elevator_analysis.profiles.ride.ride_rows`)."""
    from elevator_analysis.profiles.ride import RideQuality, ride_rows

    durations = [getattr(c.profile, "duration", None) for c in cases]
    arrival = np.array([np.nan if d is None else float(d) for d in durations])
    rows = ride_rows(t, a_car.T, v_car.T, np.asarray(diverged, dtype=bool), arrival)
    keys = RideQuality._keys()
    vals = {dst: rows[:, keys.index(src)].copy() for src, dst in RIDE_KEYS.items()}
    for alias, src in RIDE_ALIASES.items():
        vals[alias] = vals[src]
    return vals
