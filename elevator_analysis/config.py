"""TOML configuration: an elevator and its cases, for ``elevator-analysis report --config``.

A configuration file has these tables, all optional::

    [elevator]            # any ElevatorParams field, SI units
    car_mass = 1200.0
    rated_load = 1000.0
    counterweight_mass = 1700.0

    [trip]                # rated speed, limits and travel (Trip fields, SI units)
    rated_speed = 1.6     # m/s, the comfort trip's top speed
    acceleration = 0.8    # m/s², the comfort trip's acceleration limit
    jerk = 0.9            # m/s³
    distance = 12.0       # m, the comfort trip's travel (fast_* keys: the fast trip)

    [report]
    quick = false         # reduced report
    sections = ["model", "profiles", "comparison"]
    fronts = "my_fronts.json"   # the fair comparison's fronts (tune --pareto --config
                                # --out; relative to this file); default the shipped ones

    [cases.light]         # user-defined cases, see elevator_analysis.simulation.cases
    payload = 130.0
    profile = "comfort"

    [controllers]         # cases files (simulate --cases): the controllers' information
    information = "weighing"        # paper (default), nominal or weighing
    design_payload = 800.0          # kg, of the nominal level (default half the rated load)

    [robustness]          # Monte Carlo settings of the report's robustness section
    runs = 200            # runs per controller, 1 ... 1 000 000
    seed = 2024           # 0 ... 2^63 - 1
    h = 0.001             # sample period [s], in (0, 0.01]
    duration = 10.0       # simulated time per run [s], in (0, 3600]
    chunk_size = 100      # runs per batch simulation, 1 ... 10 000
    tuning_budget = 20    # candidate gain sets per controller, 0 (no tuning) ... 100 000
    tuned_runs = 100      # runs of the tuned gains, 0 ... 1 000 000

    [spec]                # what counts as a run in spec (elevator_analysis.Spec)
    max_rmse = 0.005      # rim-speed RMSE [m/s], >= 0
    max_saturated_fraction = 0.01   # share of samples at the torque limit, in [0, 1]
    max_oscillation = 0.001         # sustained rim-speed oscillation [m/s], >= 0
    max_stop_error = 0.01           # stopping error [m], >= 0
    max_rollback = 0.01             # rollback at brake release [m], >= 0

Every key is checked: an unknown key, a value of the wrong type or out of range raises
``ValueError`` naming the file, the table and the key, e.g.
``"my.toml: [elevator] sheave_radius must be in (0, 5] m, got -1.0"``; a misspelt key or
table gets the nearest valid name (``did you mean 'sheave_radius'?``). The file itself is
read within bounds (a regular file of at most 64 MiB, see :func:`read_toml`).

Examples
--------
>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "e.toml"
>>> _ = p.write_text("[elevator]\\ncar_mass = 1200.0\\n")
>>> load_config(p)["params"].car_mass
1200.0
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from elevator_analysis.errors import did_you_mean
from elevator_analysis.model.params import ElevatorParams
from elevator_analysis.profiles.trip import TRIP_FIELDS, Trip

if TYPE_CHECKING:
    from elevator_analysis.simulation.cases import Case

__all__ = ["load_config", "parse_config", "load_cases", "load_controller_settings",
           "read_toml", "TOP_LEVEL_KEYS", "SECTION_IDS"]

TOP_LEVEL_KEYS = ("elevator", "trip", "report", "cases", "robustness", "spec")
_CASES_FILE_KEYS = (*TOP_LEVEL_KEYS, "controllers")
_REPORT_KEYS = {"quick": bool, "sections": list, "fronts": str}


def _unknown(where: str, key: str, allowed) -> ValueError:
    allowed = list(allowed)
    return ValueError(f"{where} unknown key {key!r};{did_you_mean(key, allowed)} expected "
                      f"one of: {', '.join(allowed)}")


def _check_numbers(table: dict, where: str, allowed, unit=lambda key: "") -> None:
    """Every key of a table of numbers is one of ``allowed`` and its value a number
    (``unit(key)`` is appended to the message, e.g. ``" [m/s]"``)."""
    for key, value in table.items():
        if key not in allowed:
            raise _unknown(where, key, allowed)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{where} {key} must be a number{unit(key)}, got {value!r}")
        if isinstance(value, int) and abs(value) > 2**63:      # float() would overflow
            raise ValueError(f"{where} {key} is an integer of {len(str(abs(value)))} digits, "
                             "far outside its range")


def _parse_trip(table: Any, where: str, params: ElevatorParams) -> Trip:
    """A :class:`Trip` from a ``[trip]`` table, whose trips must fit the elevator's travel."""
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table of Trip fields")
    _check_numbers(table, where, TRIP_FIELDS, lambda key: f" [{TRIP_FIELDS[key][0]}]")
    try:
        trip = Trip(**{k: float(v) for k, v in table.items()})
    except ValueError as exc:
        raise ValueError(f"{where} {exc}") from None
    for name, key in (("comfort", "distance"), ("fast", "fast_distance")):
        d = trip.limits(name)["distance"]
        if d > params.travel:
            raise ValueError(f"{where} {key}: the {name} trip travels {d:.4g} m, more than "
                             f"the elevator's travel of {params.travel:g} m ([elevator] "
                             "travel)")
    return trip


def _parse_elevator(table: Any, where: str) -> ElevatorParams:
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table of ElevatorParams fields")
    _check_numbers(table, where, [f.name for f in dataclasses.fields(ElevatorParams)])
    try:
        return ElevatorParams(**{k: float(v) for k, v in table.items()})
    except ValueError as exc:
        raise ValueError(f"{where} {exc}") from None


def _parse_report(table: Any, where: str) -> dict:
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table")
    out = {}
    for key, value in table.items():
        if key not in _REPORT_KEYS:
            raise _unknown(where, key, list(_REPORT_KEYS))
        if not isinstance(value, _REPORT_KEYS[key]):
            raise ValueError(f"{where} {key} must be a {_REPORT_KEYS[key].__name__}, "
                             f"got {value!r}")
        out[key] = value
    if "sections" in out:
        bad = [s for s in out["sections"] if s not in SECTION_IDS + OPTIONAL_SECTION_IDS]
        if bad:
            raise ValueError(f"{where} sections: unknown section(s) {bad};"
                             f"{did_you_mean(bad[0], SECTION_IDS + OPTIONAL_SECTION_IDS)} "
                             f"choose from {SECTION_IDS + OPTIONAL_SECTION_IDS}")
    return out


def _robustness_ranges() -> dict[str, tuple[type, float, float, str]]:
    """Each ``[robustness]`` key: its type, its range ``[low, high]`` and its unit."""
    from elevator_analysis.robustness.limits import (
        MAX_BUDGET,
        MAX_CHUNK_SIZE,
        MAX_DURATION,
        MAX_RUNS,
        MAX_SEED,
    )

    return {"runs": (int, 1, MAX_RUNS, ""), "seed": (int, 0, MAX_SEED, ""),
            "h": (float, 0.0, 0.01, "s"), "duration": (float, 0.0, MAX_DURATION, "s"),
            "chunk_size": (int, 1, MAX_CHUNK_SIZE, ""),
            "tuning_budget": (int, 0, MAX_BUDGET, ""),
            "tuned_runs": (int, 0, MAX_RUNS, "")}


def _parse_robustness(table: Any, where: str) -> dict:
    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table")
    ranges = _robustness_ranges()
    out = {}
    for key, value in table.items():
        if key not in ranges:
            raise _unknown(where, key, list(ranges))
        kind, low, high, unit = ranges[key]
        ok = not isinstance(value, bool) and (
            isinstance(value, int) if kind is int else isinstance(value, int | float))
        if not ok:
            raise ValueError(f"{where} {key} must be a{'n integer' if kind is int else ' number'}"
                             f", got {value!r}")
        # h and duration exclude 0 (a float range (0, high]); the counts are whole numbers
        # in [low, high]
        lo_open = kind is float
        inside = (value > low if lo_open else value >= low) and value <= high
        if not (inside and math.isfinite(value)):
            lb = "(" if lo_open else "["
            lo_s, hi_s = (f"{low:g}", f"{high:g}") if lo_open else (str(low), str(high))
            raise ValueError(f"{where} {key} must be in {lb}{lo_s}, {hi_s}]"
                             f"{' ' + unit if unit else ''}, got {value!r}")
        out[key] = kind(value)
    return out


def _parse_spec(table: Any, where: str):
    """The :class:`~elevator_analysis.simulation.spec.Spec` of a ``[spec]`` table (its
    defaults for the keys it lacks)."""
    from elevator_analysis.simulation.spec import Spec

    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table")
    names = [f.name for f in dataclasses.fields(Spec)]
    for key in table:
        if key not in names:
            raise _unknown(where, key, names)
    try:
        return Spec(**table)
    except ValueError as exc:
        raise ValueError(f"{where} {exc}") from None


def _parse_controllers(table: Any, where: str, params: ElevatorParams) -> dict:
    """``{"information": level, "design_payload": kg}`` of a ``[controllers]`` table (the
    keys it has)."""
    from elevator_analysis.controllers.information import (
        LEVELS,
        check_design_payload,
        check_level,
    )

    if not isinstance(table, dict):
        raise ValueError(f"{where} must be a table")
    out = {}
    for key, value in table.items():
        if key not in ("information", "design_payload"):
            raise _unknown(where, key, ["information", "design_payload"])
        try:
            if key == "information":
                out[key] = check_level(value)
            else:
                out[key] = check_design_payload(params, value)
        except ValueError as exc:
            if key == "information":
                raise ValueError(f"{where} information must be one of {list(LEVELS)}, got "
                                 f"{value!r}") from None
            raise ValueError(f"{where} {exc}") from None
    return out


def parse_config(data: dict, source: str = "<config>", *,
                 allowed: tuple[str, ...] = TOP_LEVEL_KEYS) -> dict:
    """Validate a parsed TOML mapping.

    Parameters
    ----------
    data : dict
        The parsed TOML.
    source : str
        The file, for the messages.
    allowed : tuple of str
        The tables the file may have (a report configuration's by default).

    Returns
    -------
    dict
        ``{"params": ElevatorParams, "trip": Trip, "report": dict, "cases": dict or None,
        "robustness": dict, "controllers": dict, "spec": Spec, "source": str}``.
    """
    for key in data:
        if key not in allowed:
            raise _unknown(f"{source}:", key, allowed)
    params = _parse_elevator(data.get("elevator", {}), f"{source}: [elevator]")
    trip = _parse_trip(data.get("trip", {}), f"{source}: [trip]", params)
    report = _parse_report(data.get("report", {}), f"{source}: [report]")
    if "fronts" in report and not Path(report["fronts"]).is_absolute() \
            and not source.startswith("<"):          # relative to the configuration file
        report["fronts"] = str(Path(source).parent / report["fronts"])
    cases = None
    if "cases" in data:
        from elevator_analysis.simulation.cases import cases_from_mapping

        cases = cases_from_mapping(data["cases"], params=params, source=f"{source}: [cases]",
                                   trip=trip)
    robustness = _parse_robustness(data.get("robustness", {}), f"{source}: [robustness]")
    controllers = _parse_controllers(data.get("controllers", {}), f"{source}: [controllers]",
                                     params)
    spec = _parse_spec(data.get("spec", {}), f"{source}: [spec]")
    return {"params": params, "trip": trip, "report": report, "cases": cases,
            "robustness": robustness, "controllers": controllers, "spec": spec,
            "source": source}


def read_toml(path: str | Path, what: str = "config") -> dict:
    """Parse a TOML file within the toolkit's bounds (:func:`elevator_analysis.io.read_toml`):
    a regular file of at most 64 MiB, nested at most 64 levels, integers within ±(2⁶³ − 1)
    and no ``inf`` or ``nan``. A missing, special or invalid file is a one-line
    ``ValueError`` naming it."""
    from elevator_analysis.io import read_toml as _read

    return _read(path, what)


def load_config(path: str | Path) -> dict:
    """Read and validate a TOML configuration file (see the module docstring).

    Raises
    ------
    ValueError
        For a missing file, invalid TOML, or an invalid key or value (named in the message).
    """
    return parse_config(read_toml(path, "config"), source=str(path))


SECTION_IDS = ["model", "profiles", "comparison", "bounds", "robustness", "drive"]
OPTIONAL_SECTION_IDS = ["identification"]   # built only when asked (--section ID)


def load_cases(path: str | Path, *, config: dict | None = None) -> dict[str, Case]:
    """Read user-defined cases from a TOML file.

    The file has ``[cases.NAME]`` tables (see :func:`cases_from_mapping`) and optionally a
    ``[controllers]`` table (:func:`load_controller_settings`) and an ``[elevator]`` table of
    :class:`~elevator_analysis.model.params.ElevatorParams` fields. An
    example ships as ``elevator_analysis/data/example_cases.toml``.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.
    config : dict, optional
        A configuration (:func:`load_config`) whose elevator and trip the cases run on; the
        file may then have no ``[elevator]`` or ``[trip]`` table of its own.

    Returns
    -------
    dict of str to Case
        The cases by name, in file order (on the file's ``[elevator]`` when it has one).

    Raises
    ------
    ValueError
        For a missing file, invalid TOML, no ``[cases]`` table, or a bad key or value (named
        in the message).

    Examples
    --------
    >>> from importlib.resources import files
    >>> cases = load_cases(files("elevator_analysis") / "data" / "example_cases.toml")
    >>> list(cases)
    ['light-comfort', 'full-fast', 'gusty', 'short-hop']
    """
    return _cases_file(path, config)["cases"]


def _cases_file(path: str | Path, config: dict | None = None) -> dict:
    data = read_toml(path, "cases")
    if "cases" not in data:
        raise ValueError(f"{path}: no [cases] table")
    if config is None:
        return parse_config(data, source=str(path), allowed=_CASES_FILE_KEYS)
    own = [f"[{k}]" for k in ("elevator", "trip") if k in data]
    if own:
        raise ValueError(f"{path}: has its own {' and '.join(own)} while the configuration "
                         f"{config['source']} sets the elevator; keep one of them")
    from elevator_analysis.simulation.cases import cases_from_mapping

    out = parse_config({k: v for k, v in data.items() if k != "cases"}, source=str(path),
                       allowed=_CASES_FILE_KEYS)
    out["cases"] = cases_from_mapping(data["cases"], params=config["params"],
                                      source=f"{path}: [cases]", trip=config["trip"])
    out["controllers"] = _parse_controllers(data.get("controllers", {}),
                                            f"{path}: [controllers]", config["params"])
    out["params"], out["trip"] = config["params"], config["trip"]
    return out


def load_controller_settings(path: str | Path, *, config: dict | None = None) -> dict:
    """The ``[controllers]`` table of a cases file: ``{"information", "design_payload"}``
    (the keys it sets; see the module docstring), for
    :func:`~elevator_analysis.controllers.factory.controller`.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML cases file.
    config : dict, optional
        As for :func:`load_cases`.

    Returns
    -------
    dict
        ``{}`` when the file has no ``[controllers]`` table.

    Raises
    ------
    ValueError
        As :func:`load_cases`, or for a bad ``[controllers]`` key or value (named).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "c.toml"
    >>> _ = p.write_text('[cases.a]\\npayload = 325.0\\n[controllers]\\n'
    ...                  'information = "nominal"\\n')
    >>> load_controller_settings(p)
    {'information': 'nominal'}
    """
    return dict(_cases_file(path, config)["controllers"])
