"""The one list of a run's signals and the one list of its metrics.

Everything else derives from these two lists: the time loop's log slots
(:data:`elevator_analysis._kernels.LOGGED`), the result fields and CSV columns of
:class:`~elevator_analysis.simulation.results.SimulationResult`, the units of every signal
and metric, the metrics of a result, a sweep's metric columns and the comparison table's
columns (``tests/test_quantities.py`` checks each derivation). This module sits below every
role, the kernels included, and needs nothing but the standard library.

Examples
--------
>>> [s.name for s in SIGNALS if s.source == "loop"][:3]
['v_sheave', 'v_meas', 'v_car']
>>> metric("rmse").unit, metric("ride_peak_jerk").alias_of
('m/s', 'ride_max_jerk')
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["Signal", "SIGNALS", "Metric", "METRICS", "metric"]


class Signal(NamedTuple):
    """One signal of a result: name, unit and what it is.

    ``source``: ``"time"``, ``"reference"`` (the profile), ``"loop"`` (logged by the time
    loop, in this order) or ``"derived"`` (computed from the others by
    :class:`~elevator_analysis.simulation.results.SimulationResult`).
    """

    name: str
    unit: str
    description: str
    source: str


SIGNALS = (
    Signal("t", "s", "sample instant t_k = k h", "time"),
    Signal("v_ref", "m/s", "reference rim speed", "reference"),
    Signal("a_ref", "m/s²", "reference acceleration", "reference"),
    Signal("v_sheave", "m/s", "true rim speed R θ̇", "loop"),
    Signal("v_meas", "m/s", "the rim speed the controller saw (the drive's encoder, with the "
           "case's noise)", "loop"),
    Signal("v_car", "m/s", "car speed", "loop"),
    Signal("x_car", "m", "car position above the bottom landing", "loop"),
    Signal("a_car", "m/s²", "car acceleration right after the sample's torque", "loop"),
    Signal("a_sheave", "m/s²", "rim acceleration right after the sample's torque", "loop"),
    Signal("torque", "N·m", "torque the drive applied", "loop"),
    Signal("d_hat", "m/s²", "observer estimate of the lumped disturbance (0 without)", "loop"),
    Signal("d_true", "m/s²", "true lumped disturbance on the controller's nominal model",
           "loop"),
    Signal("s", "m/s", "controller's sliding variable (the PI: its speed error)", "loop"),
    Signal("error", "m/s", "rim-speed tracking error v_ref − v_sheave", "derived"),
    Signal("car_error", "m/s", "car-speed tracking error v_ref − v_car", "derived"),
)
"""Every signal of a result, in CSV order."""


class Metric(NamedTuple):
    """One metric of a run.

    Attributes
    ----------
    name : str
        Its key in ``result.metrics``.
    unit : str
        Its unit (``"-"`` for a fraction or a flag).
    description : str
        What it is, short (``f"{description} [{unit}]"`` labels a figure's axis).
    source : str
        ``"loop"`` (running sums of the compiled loop), ``"ride"`` (the ride quality of the
        stored car signals: field ``ride_field`` of
        :class:`~elevator_analysis.profiles.ride.RideQuality`) or ``"flag"``.
    column : int or None
        Its place among the metric columns of a sweep's CSV (None: not a column).
    table : bool
        Whether it is a column of the comparison table
        (:func:`~elevator_analysis.simulation.comparison.comparison_rows`).
    ride_field : str or None
        The ride-quality field it is (``"ride"`` metrics).
    alias_of : str or None
        Another metric whose values it repeats under this name.
    """

    name: str
    unit: str
    description: str
    source: str
    column: int | None = None
    table: bool = False
    ride_field: str | None = None
    alias_of: str | None = None


METRICS = (
    Metric("mae", "m/s", "rim-speed MAE", "loop", column=1, table=True),
    Metric("rmse", "m/s", "rim-speed RMSE", "loop", column=0, table=True),
    Metric("car_mae", "m/s", "car-speed MAE", "loop", column=3, table=True),
    Metric("car_rmse", "m/s", "car-speed RMSE", "loop", column=2, table=True),
    Metric("max_error", "m/s", "peak rim-speed error", "loop"),
    Metric("final_error", "m/s", "rim-speed error at the last sample", "loop"),
    Metric("peak_torque", "N·m", "peak |torque|", "loop", column=4, table=True),
    Metric("torque_variation", "N·m", "torque total variation", "loop", column=5, table=True),
    Metric("saturated_fraction", "-", "time at the torque limit", "loop", column=6,
           table=True),
    Metric("disturbance_rmse", "m/s²", "RMS observer error d_hat − d_true", "loop"),
    Metric("rollback", "m", "largest car displacement against the travel direction", "loop",
           table=True),
    Metric("stop_error", "m", "car position error at the end (NaN while the reference moves)",
           "loop", table=True),
    Metric("start_jerk", "m/s³", "peak car jerk over the first 0.5 s", "loop", table=True),
    # the RMS rim-speed error about its mean over the second half of the final
    # constant-reference phase, NaN without one (docs: theory/spec, oscillation)
    Metric("oscillation", "m/s", "sustained rim-speed oscillation (RMS)", "loop", column=11),
    Metric("ride_max_accel", "m/s²", "car peak |a|", "ride", ride_field="max_acceleration"),
    Metric("ride_max_jerk", "m/s³", "car peak |jerk|", "ride", ride_field="max_jerk"),
    Metric("ride_a95", "m/s²", "car A95", "ride", column=9, ride_field="a95"),
    Metric("ride_peak_to_peak", "m/s²", "car vibration peak to peak", "ride",
           ride_field="vibration_pp"),
    Metric("ride_residual_pp", "m/s²", "car residual vibration peak to peak", "ride",
           ride_field="residual_vibration_pp"),
    Metric("ride_peak_acceleration", "m/s²", "car peak |a|", "ride", column=7,
           alias_of="ride_max_accel"),
    Metric("ride_peak_jerk", "m/s³", "car peak |jerk|", "ride", column=8,
           alias_of="ride_max_jerk"),
    Metric("diverged", "-", "diverged (1) or not (0)", "flag", column=10),
)
"""Every metric of a result, in the order of ``result.metrics``."""

_BY_NAME = {m.name: m for m in METRICS}


def metric(name: str) -> Metric:
    """The entry of :data:`METRICS` named ``name`` (``KeyError`` if there is none)."""
    return _BY_NAME[name]
