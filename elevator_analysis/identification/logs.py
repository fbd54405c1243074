"""A logged ride: torque and sheave speed sampled by the drive, optionally the car's
accelerometer and position (docs: theory/identification, The log).

Columns (SI units; names mappable with ``columns={"t": "time_s", ...}``):

========== ======== ========================================================================
column     unit     meaning
========== ======== ========================================================================
``t``      s        sample instants, strictly increasing at one period ``h``
``torque`` N·m      torque over each sample: ``applied`` (the current loop's output, as the
                    simulator logs it) or ``commanded`` (the torque reference)
``v_sheave`` m/s    rim speed ``R θ̇`` as the drive measures it, or instead
``counts`` —        the encoder's count (``R Δn (2π/N)/h`` is then the speed)
``a_car``  m/s²     optional: the car's acceleration (a ride-quality accelerometer)
``x_car``  m        optional: the car's position above the bottom landing
``excitation`` N·m  optional: the excitation a commissioning tool superimposed (the
                    reference of :func:`~elevator_analysis.identify_frequency`)
========== ======== ========================================================================

Examples
--------
>>> import numpy as np
>>> t = np.arange(2001) * 1e-3
>>> log = RideLog.from_arrays(t, torque=np.zeros_like(t), v_sheave=np.zeros_like(t))
>>> log.h, log.n_samples, log.channels
(0.001, 2001, ('v_sheave',))
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from elevator_analysis.io import read_csv_columns

__all__ = ["RideLog", "read_log", "LOG_COLUMNS", "TORQUE_KINDS", "MAX_SPEED",
           "MAX_ACCELERATION"]

LOG_COLUMNS = ("t", "torque", "v_sheave", "counts", "a_car", "x_car", "excitation")
"""The columns a log may have (``v_sheave`` or ``counts`` is required, with ``t`` and
``torque``)."""

TORQUE_KINDS = ("applied", "commanded")
"""What a log's torque is: the torque applied to the sheave, or the drive's command."""

MAX_SPEED = 20.0
"""Largest rim speed a log may hold [m/s]: far above any elevator (10 m/s is among the
fastest built), so a larger value is a unit error (rpm, mm/s)."""

MAX_ACCELERATION = 50.0
"""Largest car acceleration a log may hold [m/s²] (5 g: a unit error beyond, e.g. mm/s²)."""


@dataclass(frozen=True)
class RideLog:
    """One logged ride, checked on construction (:func:`read_log` reads one).

    Parameters
    ----------
    t : ndarray
        Sample instants [s], strictly increasing at one period.
    torque : ndarray
        Torque over each sample [N·m].
    v_sheave : ndarray, optional
        Measured rim speed [m/s].
    a_car, x_car : ndarray, optional
        Car acceleration [m/s²] and position [m].
    torque_kind : {"applied", "commanded"}
        What ``torque`` is.
    name : str
        The log's name (its file, in messages).
    source : str
        Where it came from (a path, or ``"array"``), in error messages.
    excitation : ndarray, optional
        The excitation superimposed on the command [N·m].

    Examples
    --------
    >>> t = np.arange(3) * 1e-3
    >>> RideLog.from_arrays(t, torque=[0, 0, 0], v_sheave=[0, 0, 0], name="ride")
    RideLog('ride': 3 samples at 1 ms, 0.002 s; applied torque; columns t, torque, v_sheave)
    >>> RideLog.from_arrays(t, torque=[0, 0, 0], v_sheave=[0, 0, np.nan])
    Traceback (most recent call last):
    ...
    ValueError: array: column 'v_sheave', row 3: NaN or infinite value
    """

    t: np.ndarray
    torque: np.ndarray
    v_sheave: np.ndarray
    a_car: np.ndarray | None = None
    x_car: np.ndarray | None = None
    torque_kind: str = "applied"
    name: str = "log"
    source: str = field(default="array", repr=False)
    excitation: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        src = self.source
        if self.torque_kind not in TORQUE_KINDS:
            raise ValueError(f"{src}: torque_kind must be one of {TORQUE_KINDS}, "
                             f"got {self.torque_kind!r}")
        n = len(self.t)
        for col in ("t", "torque", "v_sheave", "a_car", "x_car", "excitation"):
            value = getattr(self, col)
            if value is None:
                continue
            arr = np.array(value, dtype=float)
            if arr.ndim != 1 or len(arr) != n:
                raise ValueError(f"{src}: column {col!r} has {arr.size} values, 't' {n}")
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise ValueError(f"{src}: column {col!r}, row {bad[0] + 1}: NaN or infinite "
                                 "value")
            arr.setflags(write=False)
            object.__setattr__(self, col, arr)
        if n < 3:
            raise ValueError(f"{src}: column 't' has {n} rows, at least 3 are needed")
        dt = np.diff(self.t)
        if np.any(dt <= 0):
            row = int(np.flatnonzero(dt <= 0)[0]) + 2
            raise ValueError(f"{src}: column 't', row {row}: time does not increase "
                             f"({self.t[row - 2]!r} then {self.t[row - 1]!r} s)")
        h = float((self.t[-1] - self.t[0]) / (n - 1))
        off = np.abs(dt - h) > 1e-3 * h        # a drive's clock: jitter far below 0.1 %
        if np.any(off):
            row = int(np.flatnonzero(off)[0]) + 2
            raise ValueError(f"{src}: column 't', row {row}: irregular sampling (step "
                             f"{dt[row - 2]:.6g} s, the log's period is {h:.6g} s)")
        for col, limit, unit in (("v_sheave", MAX_SPEED, "m/s"),
                                 ("a_car", MAX_ACCELERATION, "m/s²")):
            arr = getattr(self, col)
            if arr is not None and np.max(np.abs(arr)) > limit:
                row = int(np.argmax(np.abs(arr))) + 1
                raise ValueError(f"{src}: column {col!r}, row {row}: {arr[row - 1]:.6g} is "
                                 f"not a {col} in {unit} (|value| must be <= {limit:g} {unit};"
                                 " rpm or mm/s?)")

    @classmethod
    def from_arrays(cls, t, *, torque, v_sheave=None, counts=None, counts_per_rev=None,
                    sheave_radius=None, a_car=None, x_car=None, torque_kind="applied",
                    name="log", source="array", excitation=None) -> RideLog:
        """A log from arrays; ``counts`` (with ``counts_per_rev`` and ``sheave_radius`` [m])
        stand for ``v_sheave`` as the count difference ``R Δn (2π/N)/h`` [m/s].

        Parameters
        ----------
        t, torque : array_like
            Time [s] and torque [N·m].
        v_sheave : array_like, optional
            Rim speed [m/s] (or ``counts``).
        counts : array_like, optional
            Encoder counts; the first speed sample is 0.
        counts_per_rev : int, optional
            Encoder counts per revolution (with ``counts``).
        sheave_radius : float, optional
            ``R`` [m] (with ``counts``).
        a_car, x_car : array_like, optional
            Car acceleration [m/s²] and position [m].
        torque_kind : {"applied", "commanded"}
            What ``torque`` is.
        name, source : str
            The log's name and origin, for messages.
        excitation : array_like, optional
            The excitation superimposed on the command [N·m].

        Returns
        -------
        RideLog
        """
        if (v_sheave is None) == (counts is None):
            raise ValueError(f"{source}: give column 'v_sheave' [m/s] or 'counts' (one of "
                             "them)")
        t = np.asarray(t, dtype=float)
        if counts is not None:
            if not counts_per_rev or not sheave_radius:
                raise ValueError(f"{source}: column 'counts' needs the encoder's counts per "
                                 "revolution and the sheave radius (the drive and the "
                                 "elevator of --config)")
            n = np.asarray(counts, dtype=float)
            bad = np.flatnonzero(~np.isfinite(n))
            if bad.size:
                raise ValueError(f"{source}: column 'counts', row {bad[0] + 1}: NaN or "
                                 "infinite value")
            h = (t[-1] - t[0]) / max(len(t) - 1, 1)
            v_sheave = np.concatenate(([0.0], np.diff(n))) * (
                sheave_radius * 2.0 * np.pi / counts_per_rev / h)
        return cls(t, np.asarray(torque, dtype=float), np.asarray(v_sheave, dtype=float),
                   None if a_car is None else np.asarray(a_car, dtype=float),
                   None if x_car is None else np.asarray(x_car, dtype=float),
                   torque_kind, name, source,
                   None if excitation is None else np.asarray(excitation, dtype=float))

    @classmethod
    def from_result(cls, result, *, name: str | None = None, accelerometer: bool = True
                    ) -> RideLog:
        """The log a drive would record of a simulated run: the applied torque, the speed
        the controller saw (``v_meas``), with ``accelerometer`` the car's acceleration, and
        the case's excitation if it has one.

        Parameters
        ----------
        result : SimulationResult
            A run of :func:`~elevator_analysis.simulate`.
        name : str, optional
            The log's name (the case's by default).
        accelerometer : bool
            Include ``a_car``.

        Returns
        -------
        RideLog
        """
        exc = getattr(result.case, "excitation", None)
        return cls(result.t, result.torque, result.v_meas,
                   result.a_car if accelerometer else None, None, "applied",
                   name or result.case.name, f"simulated run {result.case.name!r}",
                   None if exc is None else exc.torque(result.case.h, len(result.t)))

    def to_csv(self, path=None) -> str:
        """The log as CSV text (columns ``t, torque, v_sheave`` and the optional ones), floats
        at full precision, written atomically to ``path`` if given.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write.

        Returns
        -------
        str
            The CSV text.
        """
        from elevator_analysis._tabular import columns_csv

        cols = {"t": (self.t, "s"), "torque": (self.torque, "N·m"),
                "v_sheave": (self.v_sheave, "m/s")}
        for c, unit in (("a_car", "m/s²"), ("x_car", "m"), ("excitation", "N·m")):
            if getattr(self, c) is not None:
                cols[c] = (getattr(self, c), unit)
        text = columns_csv(cols)
        if path is not None:
            from elevator_analysis.io import atomic_write_text, check_output_path

            atomic_write_text(check_output_path(path, "ride log"), text)
        return text

    @property
    def h(self) -> float:
        """Sample period [s]."""
        return round(float((self.t[-1] - self.t[0]) / (len(self.t) - 1)), 12)

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return len(self.t)

    @property
    def channels(self) -> tuple[str, ...]:
        """The measured outputs the log holds: ``v_sheave`` and, if logged, ``a_car`` and
        ``x_car``."""
        return tuple(c for c in ("v_sheave", "a_car", "x_car") if getattr(self, c) is not None)

    def __repr__(self) -> str:
        cols = [c for c in ("t", "torque", "v_sheave", "a_car", "x_car", "excitation")
                if getattr(self, c) is not None]
        return (f"RideLog({self.name!r}: {self.n_samples} samples at {self.h * 1e3:.4g} ms, "
                f"{float(self.t[-1] - self.t[0]):.4g} s; {self.torque_kind} torque; "
                f"columns {', '.join(cols)})")


def read_log(source, *, columns: dict | None = None, torque_kind: str = "applied",
             counts_per_rev: int | None = None, sheave_radius: float | None = None,
             name: str | None = None) -> RideLog:
    """Read a ride log from a CSV file (through the toolkit's bounded reader) or a DataFrame.

    Parameters
    ----------
    source : str, os.PathLike or pandas.DataFrame
        The CSV file (a header row of column names, then one row per sample) or a frame.
    columns : dict, optional
        ``{canonical: actual}`` column names (:data:`LOG_COLUMNS`), for a log whose names
        differ, e.g. ``{"t": "time", "v_sheave": "speed"}``.
    torque_kind : {"applied", "commanded"}
        What the ``torque`` column is.
    counts_per_rev : int, optional
        The encoder's counts per revolution, for a ``counts`` column.
    sheave_radius : float, optional
        ``R`` [m], for a ``counts`` column.
    name : str, optional
        The log's name (the file's stem by default).

    Returns
    -------
    RideLog

    Raises
    ------
    ValueError
        A missing required column, NaN, time that does not increase or is irregular, a
        speed in the wrong unit: the message names the file, the column and the row.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "ride.csv"
    >>> _ = p.write_text("t,torque,rpm\\n0,0,0\\n0.001,0,600\\n0.002,0,600\\n")
    >>> read_log(p, columns={"v_sheave": "rpm"})          # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: ...ride.csv: column 'v_sheave', row 2: 600 is not a v_sheave in m/s ...
    """
    columns = dict(columns or {})
    unknown = [k for k in columns if k not in LOG_COLUMNS]
    if unknown:
        raise ValueError(f"columns: unknown log column(s) {unknown}; expected some of "
                         f"{LOG_COLUMNS}")
    if hasattr(source, "columns") and hasattr(source, "to_numpy"):
        table = {str(c): source[c].to_numpy(dtype=float) for c in source.columns}
        where = name or "DataFrame"
    else:
        where = str(source)
        table = read_csv_columns(source, "ride log")
        name = name or os.path.splitext(os.path.basename(where))[0]
    get = {}
    for col in LOG_COLUMNS:
        actual = columns.get(col, col)
        if actual in table:
            get[col] = np.asarray(table[actual], dtype=float)
    for col in ("t", "torque"):
        if col not in get:
            raise ValueError(f"{where}: missing required column {columns.get(col, col)!r} "
                             f"({'time [s]' if col == 't' else 'torque [N·m]'}); the file "
                             f"has {sorted(table)}")
    if "v_sheave" not in get and "counts" not in get:
        raise ValueError(f"{where}: missing required column "
                         f"{columns.get('v_sheave', 'v_sheave')!r} (rim speed [m/s]) or "
                         f"'counts'; the file has {sorted(table)}")
    return RideLog.from_arrays(get["t"], torque=get["torque"], v_sheave=get.get("v_sheave"),
                               counts=None if "v_sheave" in get else get.get("counts"),
                               counts_per_rev=counts_per_rev, sheave_radius=sheave_radius,
                               a_car=get.get("a_car"), x_car=get.get("x_car"),
                               torque_kind=torque_kind, name=name or "log", source=where,
                               excitation=get.get("excitation"))
