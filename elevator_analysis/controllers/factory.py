"""The controller factory: a controller by name, with designed, given or Pareto-front gains.

:func:`controller` builds one of the five controllers; :func:`designed_controllers` builds
them with the gains the one design procedure (:mod:`.gains`) gives for a configured elevator.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from typing import Any

from elevator_analysis.controllers import registry
from elevator_analysis.controllers.fronts import gains_from_front_argument
from elevator_analysis.controllers.gains import designed_gain_set, load_gains
from elevator_analysis.controllers.information import check_level
from elevator_analysis.controllers.observer import FASMO, ObserverGains
from elevator_analysis.controllers.registry import CONTROLLER_NAMES
from elevator_analysis.controllers.speed import SpeedController
from elevator_analysis.model.params import ElevatorParams

__all__ = ["controller", "designed_controllers"]


# ---------------------------------------------------------------------- factory
def _split_overrides(name: str, overrides: Mapping[str, Any], classes) -> list[dict]:
    parts: list[dict] = [{} for _ in classes]
    for key, value in overrides.items():
        for i, cls in enumerate(classes):
            if key in cls.field_names():
                parts[i][key] = value
                break
        else:
            valid = [n for cls in classes for n in cls.field_names()]
            raise ValueError(f"unknown override {key!r} for controller {name!r}; "
                             f"valid: {valid + ['gains', 'observer_gains', 'design']}")
    return parts


def _coerce(value, cls, what: str, base):
    """``None`` → ``base``; a mapping → ``base`` with those fields replaced; else as given."""
    if value is None:
        return base
    if isinstance(value, cls):
        return value
    if isinstance(value, Mapping):
        cls.from_dict(value)  # checks the keys (and values) against the class
        return base.replace(**dict(value))
    raise ValueError(f"{what} must be {cls.__name__}, a mapping or a gains file path, "
                     f"got {type(value).__name__}")


def controller(name: str, *, gains=None, observer_gains=None,
               design: ElevatorParams | None = None, point: int | None = None,
               max_torque_variation: float | None = None, information: str | None = None,
               design_payload: float | None = None, **overrides) -> SpeedController:
    """Build a controller by name with the project's designed gains.

    Parameters
    ----------
    name : str
        A name of the controller registry
        (:data:`~elevator_analysis.controllers.registry.REGISTRY`): ``"fosmc-obs"`` (FOSMC
        with the FASMO observer), ``"fosmc"`` (paper benchmark 1), ``"pismc"`` (benchmark 2),
        ``"pismc-obs"`` (PISMC with the FASMO observer, the ablation), ``"pi"`` (the
        industrial PI baseline), or one added by
        :func:`~elevator_analysis.controllers.registry.register`.
    gains : FOSMCGains, PISMCGains, PIGains, mapping or path, optional
        The controller's gains (a mapping of field names, missing ones taking the designed
        defaults), or a gains file (JSON/TOML,
        :func:`elevator_analysis.controllers.gains.load_gains`)
        whose ``name`` entry is used (with its observer gains for ``"fosmc-obs"`` and
        ``"pismc-obs"``), or a Pareto-front file of ``elevator-analysis tune --pareto``
        (:mod:`elevator_analysis.robustness.pareto`) with ``point`` or ``max_torque_variation``.
    observer_gains : ObserverGains or mapping, optional
        Observer gains for ``"fosmc-obs"`` and ``"pismc-obs"``.
    design : ElevatorParams, optional
        Nominal elevator used by the law (nominal by default). The defaults are the gains
        designed for the nominal elevator.
    point : int, optional
        With a front file: the index of the front point to load.
    max_torque_variation : float, optional
        With a front file: load the point with the lowest training rim-speed RMSE whose
        training torque variation is at most this [N·m]
        (:func:`~elevator_analysis.controllers.fronts.best_within`).
    information : {"paper", "nominal", "weighing"}, optional
        What the law knows of the elevator: its nominal model and feed-forward torque, the
        same for every controller (:mod:`~elevator_analysis.controllers.information`). By
        default ``"paper"``, or, with a front file, the level the file states it was tuned
        at (so a front point reproduces its stored values); another level than the file's
        is a ``ValueError`` naming both.
    design_payload : float, optional
        ``m_d`` [kg] of the ``"nominal"`` level, in [0, 1.25 × rated load]; default half the
        rated load.
    **overrides
        Individual gain fields, e.g. ``switching_gain=30.0`` or
        ``estimate_linear_gain=50.0`` (names are unique across the controller and observer
        gains); floats or (B,) arrays.

    Returns
    -------
    SpeedController

    Raises
    ------
    ValueError
        Unknown name (listing the valid ones), unknown override, unknown information level,
        a level other than a front file's, or invalid gains.

    Examples
    --------
    >>> controller("fosmc").name
    'fosmc'
    >>> controller("pismc", switching_gain=30.0).gains.switching_gain
    30.0
    >>> controller("pi").information, controller("pi", information="weighing").information
    ('paper', 'weighing')
    >>> controller("lqr")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: unknown controller 'lqr'; valid names: ['fosmc-obs', 'fosmc', 'pismc', ...]
    """
    listed = registry.spec(name)
    if information is not None:
        check_level(information)
    base = listed.default_gains()
    ctrl_cls = listed.gains_class
    has_observer = listed.has_observer
    if point is not None or max_torque_variation is not None or (
            isinstance(gains, (str, os.PathLike)) and os.fspath(gains).lower().endswith(".json")):
        gains_file = gains
        front = gains_from_front_argument(name, gains, point, max_torque_variation)
        if front is not None:
            gains, overrides = None, {**front[0], **overrides}
            if information is None:
                information = front[1]
            elif front[1] is not None and information != front[1]:
                raise ValueError(f"information={information!r}, but {os.fspath(gains_file)} "
                                 f"was tuned at information level {front[1]!r}: its gains "
                                 "hold at that level only; give information="
                                 f"{front[1]!r} or leave it out")
    if isinstance(gains, (str, os.PathLike)):
        entry = load_gains(gains).get(name)
        if entry is None:
            raise ValueError(f"gains file {os.fspath(gains)!r} has no entry {name!r}")
        gains = entry["gains"]
        if observer_gains is None:
            observer_gains = entry.get("observer")
    if not has_observer and observer_gains is not None:
        observed = [s.name for s in registry.specs() if s.has_observer]
        raise ValueError(f"observer_gains only apply to {observed}, not {name!r}")
    classes = (ctrl_cls, ObserverGains) if has_observer else (ctrl_cls,)
    parts = _split_overrides(name, overrides, classes)
    g = _coerce(gains, ctrl_cls, "gains", base["gains"])
    if parts[0]:
        g = g.replace(**parts[0])
    obs = None
    if has_observer:
        og = _coerce(observer_gains, ObserverGains, "observer_gains", base["observer"])
        if parts[1]:
            og = og.replace(**parts[1])
    level = {"information": information or "paper", "design_payload": design_payload}
    if has_observer:
        obs = FASMO(og, design=design, **level)
    block = listed.block_class()(g, design=design, **level,
                                 **({"observer": obs} if has_observer else {}))
    block.name = name
    return block


def designed_controllers(params: ElevatorParams | None = None,
                         names: Sequence[str] = CONTROLLER_NAMES, *, trip=None,
                         **overrides) -> dict[str, Any]:
    """Controllers by name with gains designed for ``params`` by :func:`design_gains`.

    For the nominal elevator (any payload) these are exactly ``controller(name)`` with the
    stored defaults; for another elevator the same procedure designs new gains, and the
    controllers use that elevator as their nominal model (``design``).

    Parameters
    ----------
    params : ElevatorParams, optional
        The elevator to design for (nominal by default).
    names : sequence of str
        Controller names, a subset of ``CONTROLLER_NAMES`` (all five by default).
    trip : Trip, optional
        The trips the gains are designed for (their limits bound the disturbance,
        :func:`~elevator_analysis.controllers.gains.case_limits`); default the paper's.
    **overrides
        Individual gain fields, as :func:`controller` takes them, applied to every
        controller that has that field.

    Returns
    -------
    dict of str to SpeedController
        The controllers by name, in the order of ``names``.

    Examples
    --------
    >>> ctrls = designed_controllers(ElevatorParams(sheave_inertia=30.0))
    >>> ctrls["pismc"].design.sheave_inertia
    30.0
    """
    from elevator_analysis.profiles.trip import Trip

    params = dataclasses.replace(params or ElevatorParams(), payload=0.0)
    if params == ElevatorParams() and (trip is None or trip == Trip()):
        return {n: controller(n, **overrides) for n in names}
    gs = designed_gain_set(params, trip)
    return {n: controller(n, gains=gs[n]["gains"], observer_gains=gs[n].get("observer"),
                          design=params, **overrides) for n in names}
