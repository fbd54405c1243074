"""Simulation cases: the paper's four cases (docs: theory/cases) and user-defined cases from TOML.

A :class:`Case` says *what* is simulated: the payload, the reference profile, the sample
period, the duration, an optional external torque (:class:`Disturbance`) and optional
measurement noise (:class:`Noise`) on the elevator ``params``. The payload is a field of the
case and the plant parameters are derived from it (``case.params.payload == case.payload``
always), so ``dataclasses.replace(case, payload=650)`` is a consistent new case.

**Do the paper cases include noise or an external torque?** The paper lumps "external
environmental disturbances" into ``D`` but specifies none and shows noise-free curves, so
:func:`paper_cases` has neither by default. ``paper_cases(variant="disturbed")`` adds the
project's environmental variant: a 1 Hz, 100 N·m sinusoidal external torque (about 5 % of the
empty-car gravity imbalance, e.g. guide-rail and rope-sway forces) and 2 mm/s rim-speed
noise (a 4096-line encoder differentiated at 1 kHz is about that noisy), seeded per case.

Examples
--------
>>> cases = paper_cases()
>>> [(c.payload, c.profile.name) for c in cases.values()]
[(0.0, 'paper comfort'), (325.0, 'paper comfort'), (325.0, 'paper fast'), (1300.0, 'paper fast')]
>>> import dataclasses
>>> heavy = dataclasses.replace(cases[2], payload=650.0)
>>> heavy.params.payload
650.0
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from elevator_analysis.errors import check_range, did_you_mean
from elevator_analysis.model.params import PASSENGER_MASS, ElevatorParams
from elevator_analysis.profiles.trip import TRIP_NAMES as PAPER_PROFILE_NAMES
from elevator_analysis.profiles.trip import Trip
from elevator_analysis.simulation.drive import Drive, drive_by_name
from elevator_analysis.simulation.excitation import Excitation

__all__ = [
    "Case",
    "Disturbance",
    "Noise",
    "paper_cases",
    "cases_from_mapping",
    "DISTURBANCE_KINDS",
    "MAX_SAMPLE_PERIOD",
    "MAX_SAMPLES",
    "PAPER_CASE_TABLE",
    "PAPER_REDUCTIONS",
]

MAX_SAMPLE_PERIOD = 0.01
"""Largest accepted sample period h [s] (10 ms; the paper's speed loop runs at 1 ms)."""

MAX_SAMPLES = 4_000_000
"""Most sample instants of one case (``floor(duration/h) + 1``): an hour at the paper's 1 ms.
The simulator records about twenty signals per sample, so this bounds one run's memory near
1 GB; a finer ``h`` needs a shorter ``duration``. Checked before anything is allocated."""

DISTURBANCE_KINDS = ("none", "step", "pulse", "sine")
"""Shapes of the external torque :class:`Disturbance`."""

PAPER_CASE_TABLE = {1: (0, "comfort"), 2: (5, "comfort"), 3: (5, "fast"), 4: (20, "fast")}
"""The paper's cases: case number → (passengers of 65 kg, paper profile)."""

NOMINAL_RATED_LOAD = 1600.0
"""Rated load [kg] of the nominal elevator, on which the paper's payloads are counted;
:func:`paper_cases` scales them by another elevator's rated load over this one."""


PAPER_REDUCTIONS = {
    1: {("mae", "fosmc"): 32.71, ("mae", "pismc"): 69.98,
        ("rmse", "fosmc"): 42.25, ("rmse", "pismc"): 60.42},
    2: {("mae", "fosmc"): 31.65, ("mae", "pismc"): 68.86,
        ("rmse", "fosmc"): 40.27, ("rmse", "pismc"): 77.28},
    3: {("mae", "fosmc"): 55.74, ("mae", "pismc"): 83.57,
        ("rmse", "fosmc"): 65.30, ("rmse", "pismc"): 88.41},
    4: {("mae", "fosmc"): 67.36, ("mae", "pismc"): 89.99,
        ("rmse", "fosmc"): 74.21, ("rmse", "pismc"): 92.68},
}
"""Reference data, not computed: the reductions [%] of the MAE and RMSE of FOSMC + observer
against FOSMC and against PISMC that the paper reports for its cases 1–4 (Sun et al.,
Actuators 2024, 13, 438, §5.2; docs: theory/cases, The paper's reported reductions).
``{case: {(metric, benchmark): %}}``.
They are to be shown beside ours, not tuned towards: the paper's plant values and gains are
unpublished."""


@dataclass(frozen=True)
class Disturbance:
    """External torque ``T_ext(t)`` on the sheave [N·m], positive resisting hoisting.

    Parameters
    ----------
    kind : {"none", "step", "pulse", "sine"}
        ``step``: ``amplitude`` from ``start`` on; ``pulse``: ``amplitude`` on
        ``[start, start + width)``; ``sine``: ``amplitude sin(2π frequency (t − start))``
        from ``start`` on.
    amplitude : float
        Torque amplitude [N·m], |amplitude| ≤ 1e5.
    start : float
        Onset [s], ≥ 0.
    width : float
        Pulse width [s], > 0 (pulse only).
    frequency : float
        Frequency [Hz] of the sine, in [0, 500].

    Examples
    --------
    >>> Disturbance("pulse", 200.0, start=1.0, width=0.5).torque([0.9, 1.2, 1.6]).tolist()
    [0.0, 200.0, 0.0]
    """

    kind: str = "none"
    amplitude: float = 0.0
    start: float = 0.0
    width: float = 1.0
    frequency: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in DISTURBANCE_KINDS:
            raise ValueError(f"disturbance kind must be one of {DISTURBANCE_KINDS}, "
                             f"got {self.kind!r}")
        for name, unit, lo, hi, lo_inc in (("amplitude", "N·m", -1e5, 1e5, True),
                                           ("start", "s", 0.0, None, True),
                                           ("width", "s", 0.0, None, False),
                                           ("frequency", "Hz", 0.0, 500.0, True)):
            object.__setattr__(self, name, check_range(
                f"disturbance {name}", getattr(self, name), unit, lo, hi, low_inclusive=lo_inc))

    @property
    def active(self) -> bool:
        """Whether the torque can be non-zero."""
        return self.kind != "none" and self.amplitude != 0.0

    def torque(self, t) -> np.ndarray:
        """``T_ext(t)`` [N·m] at times ``t`` [s] (vectorised).

        Parameters
        ----------
        t : float or array_like
            Time [s].

        Returns
        -------
        numpy.ndarray
            ``T_ext`` [N·m], the shape of ``t``.
        """
        t = np.asarray(t, dtype=float)
        on = t >= self.start
        if not self.active:
            return np.zeros_like(t)
        if self.kind == "step":
            return np.where(on, self.amplitude, 0.0)
        if self.kind == "pulse":
            return np.where(on & (t < self.start + self.width), self.amplitude, 0.0)
        return np.where(on, self.amplitude * np.sin(2 * np.pi * self.frequency
                                                    * (t - self.start)), 0.0)


@dataclass(frozen=True)
class Noise:
    """Gaussian white noise on the measured rim speed.

    Parameters
    ----------
    std : float
        Standard deviation [m/s], in [0, 1].
    seed : int
        Seed of :func:`numpy.random.default_rng` (≥ 0); a run's noise depends on it alone.

    Examples
    --------
    >>> Noise(0.002, seed=1).sample(3).shape
    (3,)
    """

    std: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "std", check_range("noise std", self.std, "m/s", 0.0, 1.0,
                                                    low_inclusive=True))
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"noise seed must be a whole number >= 0, got {self.seed!r}")
        object.__setattr__(self, "seed", int(self.seed))

    def sample(self, n: int) -> np.ndarray:
        """``n`` noise samples [m/s] (the same for the same seed).

        Parameters
        ----------
        n : int
            Number of samples, >= 0.

        Returns
        -------
        numpy.ndarray
            Shape (n,) [m/s].
        """
        return self.std * np.random.default_rng(self.seed).standard_normal(n)


@functools.lru_cache(maxsize=8)
def _paper_profile(name: str):
    """One shared (frozen) object per paper profile name, so that a batch of cases built by
    name shares one reference signal."""
    import elevator_analysis.profiles.reference as profiles

    return profiles.paper_profile(name)


def _profile(spec):
    """A :class:`~elevator_analysis.profiles.reference.Profile` from a name, a mapping or itself."""
    import elevator_analysis.profiles.reference as profiles

    if isinstance(spec, str):
        if spec not in profiles.PAPER_PROFILES:
            raise ValueError(f"profile must be one of {list(profiles.PAPER_PROFILES)} or a "
                             f"Profile, got {spec!r}")
        return _paper_profile(spec)
    if isinstance(spec, dict):
        allowed = ("distance", "v_max", "a_max", "j_max")
        unknown = [k for k in spec if k not in allowed]
        if unknown or len(spec) != 4:
            raise ValueError(f"profile table needs exactly the keys {allowed}, got {list(spec)}")
        return profiles.scurve(**{k: float(v) for k, v in spec.items()})
    if not (hasattr(spec, "velocity") and hasattr(spec, "acceleration")):
        raise ValueError(f"profile must be 'comfort', 'fast', an S-curve table or a Profile, "
                         f"got {spec!r}")
    return spec


@dataclass(frozen=True)
class Case:
    """One simulation case.

    Parameters
    ----------
    name : str
        Label used in tables, file names and error messages.
    payload : float
        Load in the car [kg], in [0, 1.25 × rated load]; sets ``params.payload``.
    profile : Profile or str
        Reference speed profile (a :class:`~elevator_analysis.profiles.reference.Profile`, or
        ``"comfort"``/``"fast"`` for the paper's profiles).
    h : float
        Sample period of the speed loop [s], in (0, 0.01].
    duration : float
        Simulated time [s], in [2 h, 3600]; samples ``t_k = k h`` for
        ``k = 0 … floor(duration/h)``, at most :data:`MAX_SAMPLES` of them.
    disturbance : Disturbance, optional
        External torque on the sheave (none by default).
    noise : Noise, optional
        Rim-speed measurement noise (none by default).
    params : ElevatorParams
        The elevator; its payload is replaced by ``payload``.
    drive : Drive
        The drive as built (:class:`~elevator_analysis.simulation.drive.Drive`: encoder,
        current-loop
        lag, computation delay, load weighing); the default ``Drive()`` is the paper's ideal
        drive.
    excitation : Excitation, optional
        A torque superimposed on the drive's command
        (:class:`~elevator_analysis.simulation.excitation.Excitation`, for identification;
        none by default). Its band must lie below the Nyquist frequency ``1/(2h)``.

    Examples
    --------
    >>> c = Case("light", payload=130.0, profile="comfort")
    >>> c.n_samples, c.params.car_total_mass
    (10001, 1130.0)
    >>> Case("bad", h=0.02)
    Traceback (most recent call last):
    ...
    ValueError: h must be in (0, 0.01] s, got 0.02
    """

    name: str = "case"
    payload: float = 0.0
    profile: Any = "comfort"
    h: float = 1e-3
    duration: float = 10.0
    disturbance: Disturbance | None = None
    noise: Noise | None = None
    params: ElevatorParams = field(default_factory=ElevatorParams)
    drive: Drive = field(default_factory=Drive)
    excitation: Excitation | None = None

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        for key, unit in (("h", "s"), ("duration", "s"), ("payload", "kg")):
            value = getattr(self, key)
            if isinstance(value, bool | str):
                raise ValueError(f"{key} must be a number [{unit}], got {value!r}")
        set_("h", check_range("h", self.h, "s", 0.0, MAX_SAMPLE_PERIOD))
        set_("duration", check_range("duration", self.duration, "s", 0.0, 3600.0))
        if self.duration < 2 * self.h:
            raise ValueError(f"duration must be at least 2 h = {2 * self.h:g} s, "
                             f"got {self.duration!r}")
        if self.duration / self.h + 1 > MAX_SAMPLES + 1:
            raise ValueError(f"duration / h = {self.duration / self.h:.4g} samples, more than "
                             f"the {MAX_SAMPLES} (MAX_SAMPLES) a case may have; use a larger "
                             f"h (> {self.duration / MAX_SAMPLES:.3g} s) or a shorter duration")
        if not isinstance(self.params, ElevatorParams):
            raise ValueError(f"params must be an ElevatorParams, got {type(self.params).__name__}")
        hi = 1.25 * self.params.rated_load
        set_("payload", check_range("payload", self.payload, "kg", 0.0, hi, low_inclusive=True))
        if self.params.payload != self.payload:
            set_("params", self.params.with_payload(self.payload))
        set_("profile", _profile(self.profile))
        end = float(np.max(self.profile.position(np.linspace(0.0, self.duration, 2001))))
        if end > self.params.travel:
            raise ValueError(f"profile travels {end:.4g} m within the run, more than the "
                             f"elevator's travel of {self.params.travel:g} m")
        if not isinstance(self.drive, Drive):
            raise ValueError(f"drive must be a Drive, got {self.drive!r}")
        for name, kind in (("disturbance", Disturbance), ("noise", Noise),
                           ("excitation", Excitation)):
            value = getattr(self, name)
            if value is not None and not isinstance(value, kind):
                raise ValueError(f"{name} must be a {kind.__name__} or None, got {value!r}")
        if self.excitation is not None:
            self.excitation.check_sampling(self.h, self.duration)

    @property
    def n_samples(self) -> int:
        """Number of sample instants ``floor(duration/h) + 1`` (both ends included)."""
        return int(math.floor(self.duration / self.h + 1e-9)) + 1

    @property
    def times(self) -> np.ndarray:
        """Sample instants ``t_k = k h`` [s]."""
        return np.arange(self.n_samples) * self.h

    def to_dict(self) -> dict:
        """JSON-friendly description (the profile by name).

        Returns
        -------
        dict
            JSON-serialisable description of the case.
        """
        return {
            "name": self.name,
            "payload": self.payload,
            "profile": getattr(self.profile, "name", str(self.profile)),
            "h": self.h,
            "duration": self.duration,
            "disturbance": None if self.disturbance is None
            else dataclasses.asdict(self.disturbance),
            "noise": None if self.noise is None else dataclasses.asdict(self.noise),
            "drive": self.drive.to_dict(),
        } | ({} if self.excitation is None else {"excitation": self.excitation.to_dict()})


def paper_cases(*, h: float = 1e-3, params: ElevatorParams | None = None,
                variant: str = "clean", duration: float | None = None,
                trip: Trip | None = None) -> dict[int, Case]:
    """The four cases of the paper as ``{1: Case, …, 4: Case}``, scaled to an elevator.

    =====  =======================  ========
    case   load                     profile
    =====  =======================  ========
    1      empty car                comfort
    2      5 × 65 kg = 325 kg       comfort
    3      325 kg                   fast
    4      20 × 65 kg = 1300 kg     fast
    =====  =======================  ========

    On another elevator the cases keep their share of the rated load (325 kg and 1300 kg
    are 13/64 and 13/16 of the nominal 1600 kg: 128 kg and 512 kg of a 630 kg car) and run
    the trip's profiles (:meth:`Trip.profile <elevator_analysis.profiles.trip.Trip.profile>`,
    S-curves of its limits) for the trip's run duration. The nominal elevator on the
    paper's trip gives the paper's cases exactly (docs: theory/cases, Your elevator).

    Parameters
    ----------
    h : float
        Sample period [s] (1 ms in the paper).
    params : ElevatorParams, optional
        Elevator (the nominal elevator by default).
    variant : {"clean", "disturbed"}
        ``clean`` (default): no external torque, no noise, as the paper shows.
        ``disturbed``: the environmental variant of the module docstring.
    duration : float, optional
        Simulated time [s]; default the trip's :attr:`~elevator_analysis.profiles.trip.
        Trip.run_duration` (the paper's 10 s for its trip).
    trip : Trip, optional
        Rated speed, limits and travel of the trips (the paper's by default).

    Returns
    -------
    dict of int to Case
        The cases 1 to 4.

    Examples
    --------
    >>> paper_cases()[4].params.car_total_mass
    2300.0
    >>> small = ElevatorParams(car_mass=1000.0, rated_load=630.0, counterweight_mass=1250.0)
    >>> [c.payload for c in paper_cases(params=small).values()]
    [0.0, 127.96875, 127.96875, 511.875]
    """
    if variant not in ("clean", "disturbed"):
        raise ValueError(f"variant must be 'clean' or 'disturbed', got {variant!r}")
    params = params or ElevatorParams()
    trip = trip or Trip()
    if not isinstance(trip, Trip):
        raise ValueError(f"trip must be a Trip, got {type(trip).__name__}")
    duration = trip.run_duration if duration is None else duration
    share = params.rated_load / NOMINAL_RATED_LOAD      # exactly 1.0 for the nominal car
    out = {}
    for number, (passengers, profile) in PAPER_CASE_TABLE.items():
        dist = noise = None
        if variant == "disturbed":
            dist = Disturbance("sine", 100.0, start=0.0, frequency=1.0)
            noise = Noise(0.002, seed=number)
        payload = passengers * PASSENGER_MASS * share
        prof = profile if trip.is_paper else trip.profile(profile)
        out[number] = Case(f"case{number}", payload, prof, h, duration, dist, noise, params)
    return out


# ----------------------------------------------------------------------- TOML
_CASE_KEYS = ("payload", "passengers", "profile", "h", "duration", "disturbance", "noise",
              "drive", "excitation")


def _number(where: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where} {key} must be a number, got {value!r}")
    return float(value)


def _known_keys(where: str, key: str, table, names) -> None:
    """Refuse a key of the sub-table ``key`` that is not one of ``names``, naming the
    nearest valid one."""
    for k in table:
        if k not in names:
            raise ValueError(f"{where} {key}.{k}: unknown key;{did_you_mean(k, names)} "
                             f"expected one of: {', '.join(names)}")


def _sub_table(where: str, key: str, value, kind):
    if not isinstance(value, dict):
        raise ValueError(f"{where} {key} must be a table, got {value!r}")
    _known_keys(where, key, value, [f.name for f in dataclasses.fields(kind)])
    for k, v in value.items():
        if k != "kind" and (isinstance(v, bool) or not isinstance(v, int | float)):
            raise ValueError(f"{where} {key}.{k} must be a number, got {v!r}")
    try:
        return kind(**value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where} {key}: {exc}") from None


def _drive_table(where: str, value) -> Drive:
    """A :class:`Drive` from ``drive = "ideal"|"realistic"`` or a ``[cases.NAME.drive]``
    table of its fields (``preset = "realistic"`` starts from that drive)."""
    if isinstance(value, str):
        try:
            return drive_by_name(value)
        except ValueError as exc:
            raise ValueError(f"{where} {exc}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{where} drive must be 'ideal', 'realistic' or a table, got {value!r}")
    _known_keys(where, "drive", value, ["preset", *(f.name for f in dataclasses.fields(Drive))])
    table = dict(value)
    base = table.pop("preset", "ideal")
    try:
        return dataclasses.replace(drive_by_name(base), **table)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where} drive: {exc}") from None


def _excitation_table(where: str, value) -> Excitation:
    """An :class:`Excitation` from a ``[cases.NAME.excitation]`` table of its fields."""
    if not isinstance(value, dict):
        raise ValueError(f"{where} excitation must be a table, got {value!r}")
    _known_keys(where, "excitation", value, [f.name for f in dataclasses.fields(Excitation)])
    for k, v in value.items():
        if k == "band":
            if not isinstance(v, list) or len(v) != 2 or any(
                    isinstance(b, bool) or not isinstance(b, int | float) for b in v):
                raise ValueError(f"{where} excitation.band must be two numbers [Hz], "
                                 f"got {v!r}")
        elif k != "kind" and (isinstance(v, bool) or not isinstance(v, int | float)):
            raise ValueError(f"{where} excitation.{k} must be a number, got {v!r}")
    try:
        return Excitation(**{k: (tuple(v) if k == "band" else v) for k, v in value.items()})
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where} excitation: {exc}") from None


def _case_from_table(name: str, table, params: ElevatorParams, where: str,
                     trip: Trip | None = None) -> Case:
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table, got {table!r}")
    for key in table:
        if key not in _CASE_KEYS:
            raise ValueError(f"{where} unknown key {key!r};{did_you_mean(key, _CASE_KEYS)} "
                             f"expected one of: {', '.join(_CASE_KEYS)}")
    if "payload" in table and "passengers" in table:
        raise ValueError(f"{where} give payload or passengers, not both")
    kw: dict[str, Any] = {}
    if "payload" in table:
        kw["payload"] = _number(where, "payload", table["payload"])
    if "passengers" in table:
        n = table["passengers"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f"{where} passengers must be a whole number >= 0, got {n!r}")
        kw["payload"] = n * PASSENGER_MASS
    for key in ("h", "duration"):
        if key in table:
            kw[key] = _number(where, key, table[key])
    if "profile" in table:
        prof = table["profile"]
        if not isinstance(prof, str | dict):
            raise ValueError(f"{where} profile must be 'comfort', 'fast' or a table "
                             f"{{distance, v_max, a_max, j_max}}, got {prof!r}")
        if isinstance(prof, dict):
            for k, v in prof.items():
                _number(where, f"profile.{k}", v)
        try:
            kw["profile"] = trip.profile(prof) if isinstance(prof, str) and trip is not None \
                and not trip.is_paper and prof in PAPER_PROFILE_NAMES else _profile(prof)
        except ValueError as exc:
            raise ValueError(f"{where} profile: {exc}") from None
    if trip is not None and not trip.is_paper:     # the trip's comfort run by default
        kw.setdefault("profile", trip.profile("comfort"))
        kw.setdefault("duration", trip.run_duration)
    if "disturbance" in table:
        kw["disturbance"] = _sub_table(where, "disturbance", table["disturbance"], Disturbance)
    if "noise" in table:
        kw["noise"] = _sub_table(where, "noise", table["noise"], Noise)
    if "drive" in table:
        kw["drive"] = _drive_table(where, table["drive"])
    if "excitation" in table:
        kw["excitation"] = _excitation_table(where, table["excitation"])
    try:
        return Case(name=name, params=params, **kw)
    except ValueError as exc:
        raise ValueError(f"{where} {exc}") from None


def cases_from_mapping(mapping, *, params: ElevatorParams | None = None,
                       source: str = "[cases]", trip: Trip | None = None) -> dict[str, Case]:
    """Cases from a parsed ``[cases]`` TOML table ``{name: {key: value}}``.

    Keys of a case (all optional): ``payload`` [kg] *or* ``passengers`` (65 kg each),
    ``profile`` (``"comfort"``, ``"fast"`` or ``{distance, v_max, a_max, j_max}`` for an
    S-curve), ``h`` [s], ``duration`` [s], ``disturbance = {kind, amplitude, start, width,
    frequency}``, ``noise = {std, seed}``, ``excitation = {kind, amplitude, band, start,
    duration, seed}`` (:class:`~elevator_analysis.simulation.excitation.Excitation`) and
    ``drive``: ``"ideal"``, ``"realistic"`` or a
    ``[cases.NAME.drive]`` table of :class:`~elevator_analysis.simulation.drive.Drive` fields
    (``preset = "realistic"`` starts from
    :func:`~elevator_analysis.simulation.drive.realistic_drive`).

    Parameters
    ----------
    mapping : dict
        The parsed ``[cases]`` table.
    params : ElevatorParams, optional
        The elevator of every case (nominal by default).
    source : str
        The file and table, for the messages.
    trip : Trip, optional
        The configuration's trip: ``"comfort"`` and ``"fast"`` name its profiles, and a case
        without ``profile`` or ``duration`` runs its comfort trip for its run duration
        (the paper's literal profiles and 10 s for the paper's trip, the default).

    Returns
    -------
    dict of str to Case
        The cases by name, in table order.

    Raises
    ------
    ValueError
        Naming the source, the case and the key, e.g.
        ``"my.toml: [cases.light] h must be in (0, 0.01] s, got 0.05"``.
    """
    if not isinstance(mapping, dict) or not mapping:
        raise ValueError(f"{source} must be a non-empty table of cases")
    params = params or ElevatorParams()
    base = source[:-1] if source.endswith("]") else source
    out = {}
    for name, table in mapping.items():
        out[name] = _case_from_table(name, table, params, f"{base}.{name}]", trip)
    return out


