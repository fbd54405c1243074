"""Metrics of a batched run accumulated chunk by chunk (used by :mod:`.simulator`).

Each chunk of samples is transposed to contiguous ``(runs, samples)`` rows before it is
reduced, and chunk results are accumulated in a fixed order, so a run's metrics never depend
on the other runs of its batch (bit for bit) nor on whether its signals are stored.
"""

from __future__ import annotations

import numpy as np

__all__ = ["OnlineMetrics", "ride_metrics", "RIDE_KEYS", "RIDE_ALIASES", "METRIC_NAMES"]

METRIC_NAMES = ("mae", "rmse", "car_mae", "car_rmse", "max_error", "final_error",
                "peak_torque", "torque_variation", "saturated_fraction", "disturbance_rmse")

RIDE_KEYS = {"max_acceleration": "ride_max_accel", "max_jerk": "ride_max_jerk",
             "a95": "ride_a95", "vibration_pp": "ride_peak_to_peak",
             "residual_vibration_pp": "ride_residual_pp"}
"""``profiles.ride_quality`` field → metric key."""

RIDE_ALIASES = {"ride_peak_acceleration": "ride_max_accel", "ride_peak_jerk": "ride_max_jerk"}
"""Extra names of two ride metrics (used by the sweep's CSV columns)."""


class OnlineMetrics:
    """Running sums and extrema of the tracking errors, torque and observer error."""

    def __init__(self, batch_size: int, limit: np.ndarray):
        B = batch_size
        self.n = 0
        self.limit = np.asarray(limit, dtype=float)
        self.sum_abs_e = np.zeros(B)
        self.sum_sq_e = np.zeros(B)
        self.sum_abs_ec = np.zeros(B)
        self.sum_sq_ec = np.zeros(B)
        self.max_e = np.zeros(B)
        self.final_e = np.zeros(B)
        self.max_u = np.zeros(B)
        self.tv = np.zeros(B)
        self.n_sat = np.zeros(B)
        self.sum_sq_d = np.zeros(B)
        self.u_prev = None

    def update(self, v_ref, v_s, v_car, u, d_err) -> None:
        """Add a chunk of samples, each argument ``(n, B)``; ``d_err = d_hat − d_true``."""
        def rows(a, b=None):
            if b is None:
                return np.ascontiguousarray(a.T)
            return np.subtract(a.T, b.T, order="C")

        e = rows(v_ref, v_s)
        ec = rows(v_ref, v_car)
        ut = rows(u)
        ae = np.abs(e)
        self.sum_abs_e += np.sum(ae, axis=1)
        self.sum_sq_e += np.sum(e * e, axis=1)
        self.sum_abs_ec += np.sum(np.abs(ec), axis=1)
        self.sum_sq_ec += np.sum(ec * ec, axis=1)
        np.maximum(self.max_e, np.max(ae, axis=1), out=self.max_e)
        self.final_e = ae[:, -1].copy()
        au = np.abs(ut)
        np.maximum(self.max_u, np.max(au, axis=1), out=self.max_u)
        if self.u_prev is not None:
            self.tv += np.abs(ut[:, 0] - self.u_prev)
        self.tv += np.sum(np.abs(np.diff(ut, axis=1)), axis=1)
        self.u_prev = ut[:, -1].copy()
        self.n_sat += np.sum(au >= self.limit[:, None] * (1.0 - 1e-9), axis=1)
        de = rows(d_err)
        self.sum_sq_d += np.sum(de * de, axis=1)
        self.n += e.shape[1]

    def result(self) -> dict[str, np.ndarray]:
        """The metrics as ``(B,)`` arrays (see :data:`~.sim_result.METRIC_UNITS`)."""
        n = self.n
        return {
            "mae": self.sum_abs_e / n, "rmse": np.sqrt(self.sum_sq_e / n),
            "car_mae": self.sum_abs_ec / n, "car_rmse": np.sqrt(self.sum_sq_ec / n),
            "max_error": self.max_e.copy(), "final_error": self.final_e.copy(),
            "peak_torque": self.max_u.copy(), "torque_variation": self.tv.copy(),
            "saturated_fraction": self.n_sat / n,
            "disturbance_rmse": np.sqrt(self.sum_sq_d / n),
        }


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
