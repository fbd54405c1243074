"""The drive as built: encoder, current loop, computation delay, load weighing, brake release.

The paper's loop (and the toolkit's default) has an ideal drive: the controller sees the
rim speed itself (plus the case's optional Gaussian noise), and the torque it commands
appears on the sheave at once. A real gearless drive differs in four ways that
:class:`Drive` models, each optional (docs: theory/drive):

* **Encoder.** The sheave angle is quantised to ``encoder_counts_per_rev`` counts (rounded to
  the nearest count, so that the start angle lies in the middle of a count); the measured
  rim speed is the count difference over one sample, ``R Δn (2π/N) / h``, optionally
  smoothed by a first-order low-pass of time constant ``speed_filter_time_constant``
  (exact ZOH discretisation, ``v_f ← a v_f + (1 − a) v``, ``a = exp(−h/τ_f)``), as drives
  do against the quantisation. The case's :class:`~elevator_analysis.simulation.cases.Noise` is
  added on
  top.
* **Computation delay.** The torque computed at sample ``k`` reaches the current loop at
  sample ``k + delay_samples``.
* **Current loop.** A first-order lag ``τ ẏ = u − y`` of the (delayed, saturated) torque
  command ``u``, held constant over each sample. Discretised *exactly* (ZOH of the lag): at
  the sample instants ``y_{k+1} = a y_k + (1 − a) u_k`` with ``a = exp(−h/τ)``, and the plant
  holds the lag's **mean over the sample**, ``ȳ_k = u_k + (y_k − u_k) τ (1 − a)/h``, so the
  torque impulse delivered over each sample is exact. The logged ``torque`` is ``ȳ_k``.
* **Load weighing and brake release.** Before ``t = 0`` the brake holds the sheave, the
  ropes hang at their static stretch, and the drive holds the **pre-torque** of the weighed
  payload, ``T_pre = (m_c + m_weighed − m_w) g R`` plus the rope-mass term at the start
  position (:meth:`~elevator_analysis.model.params.ElevatorParams.gravity_torque_at`). At
  ``t = 0`` the brake releases. The pre-torque fills the delay line and the lag's state, so
  it is what acts on the sheave until the first commands arrive; the PI controller uses the
  weighed payload for its gravity feed-forward. The weighed payload is
  ``max(0, payload + load_weighing_error · rated_load)``.

With the ideal drive (``Drive()``: no encoder, no lag, no delay) the pre-torque acts on
nothing (the first sample's command is applied at once): the paper's loop.

With ``observer_pre_torque`` the FASMO observers start from the weighed load's disturbance
instead of 0, the way a drive presets its speed controller's integrator at brake release.

The observer of ``fosmc-obs`` and ``pismc-obs`` is fed the torque the drive **applied** over
the last sample, i.e. the delayed and lagged torque, as if the drive's
measured currents gave it; it is not fed the raw command. ``NUMBA_DISABLE_JIT=1`` runs the
same drive stage as plain Python, with the same numbers bit for bit.

Examples
--------
>>> d = realistic_drive()
>>> d.encoder_counts_per_rev, d.torque_time_constant, d.delay_samples
(1048576, 0.001, 1)
>>> Drive().is_ideal
True
>>> Drive(delay_samples=-1)
Traceback (most recent call last):
...
ValueError: delay_samples must be a whole number in [0, 16] samples, got -1
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from elevator_analysis.errors import check_range

__all__ = ["Drive", "realistic_drive", "DRIVE_NAMES", "drive_by_name", "MAX_DELAY_SAMPLES",
           "SPEED_ESTIMATORS"]

MAX_DELAY_SAMPLES = 16
"""Largest computation delay [samples] (the delay line of the compiled loop has this many
slots; real drives delay by one or two samples)."""

SPEED_ESTIMATORS = ("difference", "filtered")
"""Speed estimators of the encoder: the count difference over one sample, or that
difference through a first-order low-pass."""

DRIVE_NAMES = ("ideal", "realistic")
"""Names accepted by :func:`drive_by_name` (and the CLI's ``--drive``)."""


def _whole(name: str, value, unit: str, lo: int, hi: int) -> int:
    ok = not isinstance(value, bool)
    try:
        ok = ok and float(value) == int(value)
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or not lo <= int(value) <= hi:
        raise ValueError(f"{name} must be a whole number in [{lo}, {hi}] {unit}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Drive:
    """The drive between the speed controller and the sheave (module docstring).

    Parameters
    ----------
    encoder_counts_per_rev : int
        Counts per sheave revolution after interpolation [counts/rev], 0 (ideal: the
        controller sees ``R θ̇``) or in [4, 2^31].
    speed_estimator : {"difference", "filtered"}
        With an encoder: the count difference over one sample (default), or that
        difference through a first-order low-pass of ``speed_filter_time_constant``.
    speed_filter_time_constant : float
        Time constant of the ``"filtered"`` estimator [s], in (0, 0.1].
    torque_time_constant : float
        Current-loop lag time constant ``τ`` [s], in [0, 0.1]; 0 is no lag.
    delay_samples : int
        Computation delay [samples], in [0, :data:`MAX_DELAY_SAMPLES`]: the torque computed
        at sample k is applied at k + delay.
    load_weighing_error : float
        Error of the load-weighing device as a **fraction of the rated load** [-], in
        [−1, 1]; positive reads heavy. The weighed payload is
        ``max(0, payload + load_weighing_error · rated_load)``.
    pre_torque : bool
        Whether the drive holds the weighed load's gravity torque before brake release
        (default); ``False`` holds zero torque (the brake alone holds the car).
    observer_pre_torque : bool
        Whether the FASMO observers (``fosmc-obs``, ``pismc-obs``) start from the weighed
        load: ``D̂_0 = −(R/J) T_pre`` on the controller's design model, the disturbance the
        pre-torque balances, so that their controllers command the pre-torque at the first
        sample. Default ``False`` (the observers start from 0, as in the paper).

    Examples
    --------
    >>> Drive(torque_time_constant=1e-3).is_ideal
    False
    >>> Drive(load_weighing_error=0.05).weighed_payload(__import__(
    ...     "elevator_analysis").ElevatorParams(payload=325.0))
    405.0
    """

    encoder_counts_per_rev: int = 0
    speed_estimator: str = "difference"
    speed_filter_time_constant: float = 2e-3
    torque_time_constant: float = 0.0
    delay_samples: int = 0
    load_weighing_error: float = 0.0
    pre_torque: bool = True
    observer_pre_torque: bool = False

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        n = _whole("encoder_counts_per_rev", self.encoder_counts_per_rev, "counts/rev", 0,
                   2 ** 31)
        if 0 < n < 4:
            raise ValueError(f"encoder_counts_per_rev must be 0 (ideal) or a whole number in "
                             f"[4, {2 ** 31}] counts/rev, got {self.encoder_counts_per_rev!r}")
        set_("encoder_counts_per_rev", n)
        if self.speed_estimator not in SPEED_ESTIMATORS:
            raise ValueError(f"speed_estimator must be one of {SPEED_ESTIMATORS}, "
                             f"got {self.speed_estimator!r}")
        for name, unit, lo, hi, lo_inc in (
                ("speed_filter_time_constant", "s", 0.0, 0.1, False),
                ("torque_time_constant", "s", 0.0, 0.1, True),
                ("load_weighing_error", "- (fraction of the rated load)", -1.0, 1.0, True)):
            value = getattr(self, name)
            if isinstance(value, bool | str):
                raise ValueError(f"{name} must be a number [{unit}], got {value!r}")
            set_(name, check_range(name, value, unit, lo, hi, low_inclusive=lo_inc))
        set_("delay_samples", _whole("delay_samples", self.delay_samples, "samples", 0,
                                     MAX_DELAY_SAMPLES))
        for name in ("pre_torque", "observer_pre_torque"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be true or false, got {getattr(self, name)!r}")

    def weighed_torque(self, params) -> float:
        """The gravity torque [N·m] of the weighed payload at the start position (x = 0).

        Parameters
        ----------
        params : ElevatorParams
            The elevator, its payload included.

        Returns
        -------
        float
            ``T_g(0)`` [N·m] of the car with the weighed payload.

        Examples
        --------
        >>> from elevator_analysis.model.params import ElevatorParams
        >>> p = ElevatorParams(payload=800.0)
        >>> Drive().weighed_torque(p) == p.gravity_torque_at(0.0)    # exact weighing
        True
        """
        from elevator_analysis.model.params import GRAVITY

        # T_g(0) of the weighed car: the rope terms do not depend on the payload
        extra = self.weighed_payload(params) - params.payload
        return float(params.gravity_torque_at(0.0) + extra * GRAVITY * params.sheave_radius)

    @property
    def is_ideal(self) -> bool:
        """Whether the controller sees the true rim speed and the torque acts at once."""
        return (self.encoder_counts_per_rev == 0 and self.torque_time_constant == 0.0
                and self.delay_samples == 0)

    def weighed_payload(self, params) -> float:
        """The load-weighing signal [kg] for an elevator ``params`` (payload included).

        Parameters
        ----------
        params : ElevatorParams
            The elevator, its payload included.

        Returns
        -------
        float
            The weighed payload [kg], ``payload + error · rated load``, at least 0.

        Examples
        --------
        >>> from elevator_analysis.model.params import ElevatorParams
        >>> Drive(load_weighing_error=0.05).weighed_payload(ElevatorParams(payload=800.0))
        880.0
        """
        return max(0.0, params.payload + self.load_weighing_error * params.rated_load)

    def held_torque(self, params) -> float:
        """The torque [N·m] the drive holds before brake release.

        It is the gravity torque of the weighed payload at the start position (x = 0), or 0
        without ``pre_torque``.

        Parameters
        ----------
        params : ElevatorParams
            The elevator, its payload included.

        Returns
        -------
        float
            The held torque [N·m].

        Examples
        --------
        >>> from elevator_analysis.model.params import ElevatorParams
        >>> Drive(pre_torque=False).held_torque(ElevatorParams())
        0.0
        """
        if not self.pre_torque:
            return 0.0
        return self.weighed_torque(params)

    def lag_factor(self, h: float) -> float:
        """``a = exp(−h/τ)`` [-] of the current loop at sample period ``h`` [s] (0 for no lag).

        Parameters
        ----------
        h : float
            Sample period [s].

        Returns
        -------
        float
            The lag's decay over one sample [-], in [0, 1).

        Examples
        --------
        >>> round(Drive(torque_time_constant=1e-3).lag_factor(1e-3), 6)
        0.367879
        """
        return math.exp(-h / self.torque_time_constant) if self.torque_time_constant else 0.0

    @staticmethod
    def prepare(cases, h: float):
        """The per-run drive records (:data:`._kernels.DRIVE_DTYPE`) of a batch of cases.

        Each run's drive is its case's ``drive``, limited to its plant's ``torque_limit``;
        the held pre-torque fills the lag and the delay line (brake release at t = 0).

        Parameters
        ----------
        cases : sequence of Case
            One per run.
        h : float
            Sample period [s].

        Returns
        -------
        numpy.recarray
            (B,) fresh records.

        Examples
        --------
        >>> from elevator_analysis.simulation.cases import Case
        >>> rec = Drive.prepare([Case("a"), Case("b", drive=realistic_drive())], 1e-3)
        >>> rec.delay.tolist(), rec.has_lag.tolist()
        ([0, 1], [0, 1])
        """
        import elevator_analysis._kernels as K  # the command line's --help needs no numba

        cases = list(cases)
        rec = K.records(K.DRIVE_DTYPE, len(cases))
        K.drive_setup(rec, cases, h)
        return rec

    def to_dict(self) -> dict:
        """Plain ``{field: value}`` (JSON- and TOML-friendly).

        Returns
        -------
        dict
            Every field by name.

        Examples
        --------
        >>> Drive().to_dict()["delay_samples"]
        0
        """
        return dataclasses.asdict(self)


def realistic_drive() -> Drive:
    """Typical documented values for a gearless traction-elevator drive (docs: theory/drive).

    * ``encoder_counts_per_rev = 2**20``: a sin/cos encoder of 2048 signal periods per
      revolution (e.g. the Heidenhain ECN/ERN 1300 family used on gearless elevator machines)
      whose analogue signals the drive interpolates 512-fold, about 2^20 counts/rev
      (docs: theory/drive);
      speed = count difference over one sample.
    * ``torque_time_constant = 1e-3`` s: a current loop of about 160 Hz bandwidth
      (``1/(2π τ)``), the order of a PWM drive of a few kHz switching frequency
      (docs: theory/drive).
    * ``delay_samples = 1``: the torque computed from the sample at ``k`` is written to the
      PWM at the next sample, the usual one-sample computation delay of a digital drive.
    * ``load_weighing_error = 0.05``: a load-weighing device reading within about ±5 % of
      the rated load (docs: theory/drive); taken as +5 % (reads heavy).

    Returns
    -------
    Drive

    Examples
    --------
    >>> realistic_drive().load_weighing_error
    0.05
    """
    return Drive(encoder_counts_per_rev=2 ** 20, torque_time_constant=1e-3, delay_samples=1,
                 load_weighing_error=0.05)


def drive_by_name(name: str) -> Drive:
    """:class:`Drive` for ``"ideal"`` (``Drive()``) or ``"realistic"`` (:func:`realistic_drive`).

    Examples
    --------
    >>> drive_by_name("ideal") == Drive()
    True
    """
    if name == "ideal":
        return Drive()
    if name == "realistic":
        return realistic_drive()
    raise ValueError(f"drive must be one of {DRIVE_NAMES}, got {name!r}")
