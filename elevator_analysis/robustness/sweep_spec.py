"""What defines a Monte Carlo sweep: its settings (:class:`SweepSpec`), its columns and the
cases of its runs.

Run ``i`` of a sweep draws its elevator and case from ``default_rng([seed, i])``
(:func:`~elevator_analysis.robustness.distributions.sample_runs`); :func:`build_cases` turns
the draws into the simulator's cases. Every setting is checked here, as a
:class:`~elevator_analysis.simulation.cases.Case` would check it, before any file is touched.
The store of a sweep's results is :mod:`elevator_analysis.robustness.sweep_store`, the run
:mod:`elevator_analysis.robustness.sweep` (which re-exports these names).

Examples
--------
>>> SweepSpec(controllers=("pismc",), seed=3).to_dict()["seed"]
3
>>> sweep_columns()[:3]
['controller', 'run', 'rmse']
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from elevator_analysis._quantities import METRICS, metric
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.profiles.trip import Trip
from elevator_analysis.robustness.distributions import Uncertainty
from elevator_analysis.robustness.limits import MAX_BATCH_SAMPLES, MAX_CHUNK_SIZE, MAX_RUNS
from elevator_analysis.simulation.drive import Drive
from elevator_analysis.simulation.spec import Spec

__all__ = [
    "CONTROLLERS",
    "METRIC_COLUMNS",
    "METRIC_COLUMN_UNITS",
    "STAT_COLUMNS",
    "SweepSpec",
    "sweep_columns",
    "check_support",
    "check_controllers",
    "build_cases",
    "nominal_case",
    "MAX_RUNS",
    "MAX_CHUNK_SIZE",
    "MAX_BATCH_SAMPLES",
]

CONTROLLERS = CONTROLLER_NAMES
"""Controller names, in report order."""

METRIC_COLUMNS = tuple(m.name for m in sorted((m for m in METRICS if m.column is not None),
                                              key=lambda m: m.column))
"""Per-run result columns: rim-speed RMSE/MAE [m/s], car-speed RMSE/MAE [m/s], peak torque
[N·m], torque total variation [N·m], fraction of samples at the torque limit [-], car
ride quality (peak |a| [m/s²], peak |jerk| [m/s³], A95 of |a| [m/s²]) and ``diverged`` (0/1)."""

METRIC_COLUMN_UNITS = {n: metric(n).unit for n in METRIC_COLUMNS}
"""Unit of every column of :data:`METRIC_COLUMNS` (``diverged`` is 0/1)."""

STAT_COLUMNS = tuple(n for n in METRIC_COLUMNS if metric(n).source != "flag")


def check_controllers(names: str | Sequence[str] | None) -> tuple[str, ...]:
    """Normalise controller names; ``None`` or ``"all"`` means all five.

    Raises
    ------
    ValueError
        An unknown controller, naming it.

    Examples
    --------
    >>> check_controllers("all")
    ('fosmc-obs', 'fosmc', 'pismc', 'pismc-obs', 'pi')
    >>> check_controllers(["pismc"])
    ('pismc',)
    """
    if names is None or names == "all" or (not isinstance(names, str) and "all" in names):
        return CONTROLLERS
    names = (names,) if isinstance(names, str) else tuple(names)
    bad = [n for n in names if n not in CONTROLLERS]
    if bad:
        raise ValueError(f"unknown controller {bad[0]!r}; choose from {list(CONTROLLERS)} "
                         "or 'all'")
    if not names:
        raise ValueError("no controller given")
    return tuple(dict.fromkeys(names))


@dataclass(frozen=True)
class SweepSpec:
    """Everything that defines a sweep's results (except the number of runs).

    Attributes
    ----------
    controllers : tuple of str
        Controllers run on every draw (default all three).
    seed : int
        Sweep seed; run ``i`` samples from ``default_rng([seed, i])``.
    uncertainty : Uncertainty
        Distributions of the uncertain parameters.
    profile : str
        Reference profile, ``"comfort"`` or ``"fast"``: that trip of ``trip``.
    duration : float
        Simulated time per run [s] (default 10, the paper's).
    h : float
        Sample period of the speed loop [s] (default 1 ms).
    params : ElevatorParams
        Nominal elevator; sampled values replace its fields in each run's plant.
    gains : dict
        Optional gain overrides per controller, ``{name: {gain: value}}`` (e.g. tuned gains
        from :func:`elevator_analysis.robustness.tuning.load_tuned_gains`).
    chunk_size : int
        Runs per task (one batch simulation each), default 100.
    drive : Drive
        The drive as built of every run (:class:`~elevator_analysis.simulation.drive.Drive`; default
        the ideal drive). Recorded in :meth:`to_dict` only when it is not the ideal one, so
        a sweep file whose settings name no drive resumes as an ideal-drive sweep.
    information : str or mapping
        The controllers' information level
        (:mod:`~elevator_analysis.controllers.information`): one for all (default
        ``"paper"``), or ``{controller: level}`` (the others at ``"paper"``).
    limits : Spec
        What counts as a run in spec in the summaries
        (:class:`~elevator_analysis.simulation.spec.Spec`, default its defaults). The limits
        judge the rows; they do not make them, so they are not part of :meth:`to_dict` and
        a resume with other limits is the same sweep.
    trip : Trip
        The trips (:class:`~elevator_analysis.profiles.trip.Trip`; default the paper's, whose
        profiles are Eq. 68/69). Recorded in :meth:`to_dict` only when it is not the
        paper's, so a sweep file whose settings name no trip resumes as one of the paper's.

    Examples
    --------
    >>> SweepSpec(controllers=("fosmc",)).controllers
    ('fosmc',)
    """

    controllers: tuple[str, ...] = CONTROLLERS
    seed: int = 0
    uncertainty: Uncertainty = field(default_factory=Uncertainty)
    profile: str = "comfort"
    duration: float = 10.0
    h: float = 1e-3
    params: ElevatorParams = field(default_factory=ElevatorParams)
    gains: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    chunk_size: int = 100
    drive: Drive = field(default_factory=Drive)
    information: str | Mapping[str, str] = "paper"
    limits: Spec = field(default_factory=Spec)
    trip: Trip = field(default_factory=Trip)

    def __post_init__(self) -> None:
        from elevator_analysis.errors import check_range
        from elevator_analysis.simulation.cases import Case

        object.__setattr__(self, "controllers", check_controllers(self.controllers))
        if (isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer)
                or self.seed < 0):
            raise ValueError(f"seed must be a whole number >= 0, got {self.seed!r}")
        if self.profile not in ("comfort", "fast"):
            raise ValueError(f"profile must be 'comfort' or 'fast', got {self.profile!r}")
        if not isinstance(self.uncertainty, Uncertainty):
            raise TypeError(f"uncertainty must be an Uncertainty, got "
                            f"{type(self.uncertainty).__name__} {self.uncertainty!r:.60}")
        if not isinstance(self.params, ElevatorParams):
            raise TypeError(f"params must be an ElevatorParams, got "
                            f"{type(self.params).__name__}")
        if not isinstance(self.trip, Trip):
            raise TypeError(f"trip must be a Trip, got {type(self.trip).__name__}")
        if not isinstance(self.gains, Mapping) or not all(
                isinstance(v, Mapping) for v in self.gains.values()):
            raise TypeError("gains must be a mapping {controller: {gain: value}}, got "
                            f"{self.gains!r:.60}")
        for key in ("duration", "h"):
            if isinstance(getattr(self, key), bool | str):
                raise ValueError(f"{key} must be a number [s], got {getattr(self, key)!r}")
        check_range("duration", self.duration, "s", 0.0, 3600.0)
        check_range("h", self.h, "s", 0.0, 0.1)
        # every run is a Case: the sweep accepts exactly the settings a case accepts (h,
        # duration, their sample count, the profile within the travel), checked here once
        # on the nominal elevator rather than in the first chunk, after the file was touched
        case = Case(name="sweep", payload=0.0, profile=self.reference(), h=self.h,
                    duration=self.duration, params=self.params.with_payload(0.0))
        if (isinstance(self.chunk_size, bool) or int(self.chunk_size) != self.chunk_size
                or not 0 < self.chunk_size <= MAX_CHUNK_SIZE):
            raise ValueError(f"chunk_size must be a whole number in [1, {MAX_CHUNK_SIZE}], "
                             f"got {self.chunk_size!r}")
        if self.chunk_size * case.n_samples > MAX_BATCH_SAMPLES:
            raise ValueError(f"chunk_size x samples per run = {self.chunk_size} x "
                             f"{case.n_samples} is more than {MAX_BATCH_SAMPLES} "
                             "(MAX_BATCH_SAMPLES) for one batch simulation; use a smaller "
                             "chunk_size")
        bad = [k for k in self.gains if k not in CONTROLLERS]
        if bad:
            raise ValueError(f"gains given for unknown controller {bad[0]!r}")
        if not isinstance(self.drive, Drive):
            raise ValueError(f"drive must be a Drive, got {self.drive!r}")
        if not isinstance(self.limits, Spec):
            raise ValueError(f"limits must be a Spec, got {self.limits!r:.60}")
        from elevator_analysis.controllers.information import check_level

        if isinstance(self.information, Mapping):
            bad = [k for k in self.information if k not in CONTROLLERS]
            if bad:
                raise ValueError(f"information given for unknown controller {bad[0]!r}")
            for level in self.information.values():
                check_level(level)
        else:
            check_level(self.information)

    def to_dict(self) -> dict:
        """JSON-serialisable settings (the identity checked on ``--resume``).

        Returns
        -------
        dict
            The settings, JSON-serialisable.
        """
        out = {
            "controllers": list(self.controllers), "seed": int(self.seed),
            "uncertainty": self.uncertainty.to_dict(), "profile": self.profile,
            "duration": float(self.duration), "h": float(self.h),
            # the rope masses only when set, so that sweeps without them keep their settings
            "params": {k: v for k, v in self.params.to_dict().items()
                       if not (k in _ROPE_MASS_FIELDS and v == 0.0)},
            "gains": {k: {g: _jsonable(v) for g, v in d.items()} for k, d in self.gains.items()},
        }
        if self.drive != Drive():
            out["drive"] = self.drive.to_dict()
        if not self.trip.is_paper:
            out["trip"] = self.trip.to_dict()
        out["information"] = {n: self.level(n) for n in self.controllers}
        return out

    def reference(self):
        """The reference profile of every run: trip ``profile`` of ``trip``.

        Returns
        -------
        Profile
            The paper's literal profile on the paper's trip, else the trip's S-curve.
        """
        return self.trip.profile(self.profile)

    def level(self, name: str) -> str:
        """The information level of controller ``name`` in this sweep.

        Parameters
        ----------
        name : str
            A controller name.

        Returns
        -------
        str
            ``"paper"``, ``"nominal"`` or ``"weighing"``.
        """
        if isinstance(self.information, Mapping):
            return self.information.get(name, "paper")
        return self.information


_ROPE_MASS_FIELDS = ("rope_linear_mass", "compensation_linear_mass")


def _jsonable(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


def sweep_columns(uncertainty: Uncertainty | None = None) -> list[str]:
    """CSV columns: ``controller, run``, the metrics, the sampled parameters, ``noise_seed``."""
    names = (uncertainty or Uncertainty()).names()
    return ["controller", "run", *METRIC_COLUMNS, *names, "noise_seed"]


def nominal_case(params: ElevatorParams, payload: float, profile: str, *, h: float,
                 duration: float, noise_std: float, noise_seed: int,
                 external_torque: float = 0.0, trip: Trip | None = None):
    """One case built exactly as a sweep run is, with the elevator's own (nominal) values.

    The payloads of the tuners' cases are the nominal elevator's; on an elevator of another
    rated load ``Q`` a case keeps its share of the rated load, ``payload × Q / 1600 kg``, as
    the paper's cases do (:func:`~elevator_analysis.simulation.cases.paper_cases`).

    Parameters
    ----------
    params : ElevatorParams
        The elevator; its uncertain parameters keep their values.
    payload : float
        Payload [kg] on the nominal elevator (1600 kg rated), scaled to ``params``.
    profile : {"comfort", "fast"}
        That trip of ``trip``.
    h, duration : float
        Sample period and run length [s].
    noise_std : float
        Speed-sensor noise [m/s].
    noise_seed : int
        Seed of the noise sequence.
    external_torque : float
        Step external torque from mid-ride [N·m] (0: none).
    trip : Trip, optional
        The trips (default the paper's, whose profiles are the literal ones).

    Returns
    -------
    Case

    Examples
    --------
    >>> c = nominal_case(ElevatorParams(), 325.0, "comfort", h=2e-3, duration=1.0,
    ...                  noise_std=1e-3, noise_seed=7)
    >>> c.payload, c.noise.std
    (325.0, 0.001)
    >>> small = ElevatorParams(rated_load=630.0, counterweight_mass=1250.0)
    >>> nominal_case(small, 1300.0, "fast", h=2e-3, duration=1.0, noise_std=0.0,
    ...              noise_seed=0).payload
    511.875
    """
    from elevator_analysis.simulation.cases import NOMINAL_RATED_LOAD

    spec = SweepSpec(profile=profile, h=h, duration=duration, params=params,
                     trip=trip or Trip())
    payload = payload * (params.rated_load / NOMINAL_RATED_LOAD)
    samples = {"run": np.array([0]), "payload": np.array([payload]),
               **{k: np.array([getattr(params, k)]) for k in (
                   "rope_axial_stiffness", "rope_retardation_time", "sheave_inertia",
                   "viscous_friction", "coulomb_friction")},
               "external_torque": np.array([external_torque]),
               "noise_std": np.array([noise_std]), "noise_seed": np.array([noise_seed])}
    return build_cases(spec, samples)[0]


def build_cases(spec: SweepSpec, samples: Mapping[str, np.ndarray]) -> list:
    """The simulator cases of the sampled runs (one per run index, same order).

    The plant of run ``i`` is ``spec.params`` with the sampled payload, rope EA, τ_r, J, H
    and Coulomb friction; its case carries a step external torque of the sampled amplitude
    from mid-run (``t = duration / 2``) and white speed noise of the sampled sd, seeded with
    the run's own ``noise_seed``.

    Returns
    -------
    list of Case
    """
    from elevator_analysis.simulation.cases import Case, Disturbance, Noise

    profile = spec.reference()
    cases = []
    for j, run in enumerate(samples["run"]):
        params = dataclasses.replace(
            spec.params,
            payload=float(samples["payload"][j]),
            rope_axial_stiffness=float(samples["rope_axial_stiffness"][j]),
            rope_retardation_time=float(samples["rope_retardation_time"][j]),
            sheave_inertia=float(samples["sheave_inertia"][j]),
            viscous_friction=float(samples["viscous_friction"][j]),
            coulomb_friction=float(samples["coulomb_friction"][j]),
        )
        ext = float(samples["external_torque"][j])
        std = float(samples["noise_std"][j])
        cases.append(Case(
            name=f"run{int(run)}", payload=params.payload, profile=profile, h=spec.h,
            duration=spec.duration,
            disturbance=Disturbance("step", ext, start=0.5 * spec.duration) if ext else None,
            noise=Noise(std, seed=int(samples["noise_seed"][j])) if std > 0 else None,
            params=params, drive=spec.drive))
    return cases


def check_support(spec: SweepSpec) -> None:
    """Check, before any run, that every distribution's support is a valid elevator.

    Raises
    ------
    ValueError
        Naming the parameter, its support and the elevator's own limit.
    """
    for name in spec.uncertainty.names():
        if not hasattr(spec.params, name) and name != "payload":
            continue
        for value in getattr(spec.uncertainty, name).support:
            try:
                if name == "payload":
                    spec.params.with_payload(value)
                else:
                    dataclasses.replace(spec.params, **{name: value})
            except ValueError as exc:
                lo, hi = getattr(spec.uncertainty, name).support
                raise ValueError(f"distribution of {name} reaches {value:g} (support "
                                 f"[{lo:g}, {hi:g}]), outside the elevator: {exc}") from None


