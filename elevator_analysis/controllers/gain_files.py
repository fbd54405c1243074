r"""Gain sets as files and tables, and the stored default gains.

A *gain set* maps controller names to ``{"gains": FOSMCGains | PISMCGains | PIGains,
"observer": ObserverGains}`` (``"observer"`` only for ``"fosmc-obs"`` and ``"pismc-obs"``).
On disk (JSON, or TOML to read)::

    {"fosmc-obs": {"gains": {...}, "observer": {...}}, "fosmc": {"gains": {...}},
     "pismc": {"gains": {...}}, "pismc-obs": {"gains": {...}, "observer": {...}},
     "pi": {"gains": {...}}}

:func:`save_gains` / :func:`load_gains`, :func:`gain_set_to_dict` / :func:`gains_from_dict`
round-trip exactly; missing fields take the designed defaults.

The defaults are computed, never typed: :func:`default_gains` returns each registered
controller's stored designed gains (``data/default_gains.json``, equal to
:func:`~elevator_analysis.controllers.gains.design_gains` for the nominal elevator).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from elevator_analysis.controllers import registry
from elevator_analysis.controllers.gain_classes import FOSMCGains, ObserverGains, PISMCGains
from elevator_analysis.io import atomic_write_text

__all__ = ["default_gains", "gains_table", "gains_from_dict", "gain_set_to_dict",
           "load_gains", "save_gains"]


def default_gains() -> dict[str, dict[str, Any]]:
    """The default gains of every registered controller, as a gain set.

    For the built-in controllers these are the stored designed gains
    (``data/default_gains.json``, equal to ``design_gains()`` for the nominal elevator).

    Returns
    -------
    dict
        Gain set ``{name: {"gains": ..., "observer": ...}}``, in registry order.

    Examples
    --------
    >>> default_gains()["fosmc"]["gains"].switching_gain
    38.11
    """
    return {s.name: s.default_gains() for s in registry.specs()}



def gains_table(gain_set: Mapping[str, Mapping[str, Any]] | None = None) -> list[dict[str, Any]]:
    """Rows ``{"controller", "block", "name", "symbol", "value", "unit", "range"}``.

    Parameters
    ----------
    gain_set : mapping, optional
        A gain set (default :func:`default_gains`).

    Returns
    -------
    list of dict
        One row per gain field of every controller and its observer.

    Examples
    --------
    >>> rows = gains_table()
    >>> {r["controller"] for r in rows} == set(registry.CONTROLLER_NAMES)
    True
    """
    gs = default_gains() if gain_set is None else gain_set
    rows = []
    for name, entry in gs.items():
        for block in ("gains", "observer"):
            g = entry.get(block)
            if g is None:
                continue
            for r in g.rows():
                rows.append({"controller": name,
                             "block": "observer" if block == "observer" else "controller", **r})
    return rows


def gain_set_to_dict(gain_set: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """Plain nested dict of a gain set (JSON/TOML-ready).

    Parameters
    ----------
    gain_set : mapping
        ``{name: {"gains": dataclass, "observer": dataclass}}``, e.g. :func:`default_gains`.

    Returns
    -------
    dict
        The same nesting with each dataclass replaced by its ``to_dict()``.

    Examples
    --------
    >>> d = gain_set_to_dict(default_gains())
    >>> sorted(d["fosmc-obs"]), d["pismc"]["gains"]["switching_gain"]
    (['gains', 'observer'], 38.11)
    >>> gain_set_to_dict(gains_from_dict(d)) == d
    True
    """
    out: dict[str, Any] = {}
    for name, entry in gain_set.items():
        out[name] = {k: v.to_dict() for k, v in entry.items() if v is not None}
    return out


def _entry_classes(name: str):
    if name not in registry.REGISTRY:
        raise ValueError(f"unknown controller {name!r} in gains; valid: "
                         f"{list(registry.REGISTRY)}")
    return registry.spec(name).blocks


def gains_from_dict(d: Mapping[str, Any]):
    """Gain set (or one gains dataclass) from a plain dict; inverse of ``to_dict``.

    A mapping of controller names gives a gain set; missing fields (and a missing
    ``"observer"``) take the designed defaults. A flat mapping of field names gives the one
    dataclass whose fields they are (FOSMC, PISMC or observer gains).

    Parameters
    ----------
    d : mapping
        Controller names to ``{"gains": {...}, "observer": {...}}``, or field names to values.

    Returns
    -------
    dict or GainsBase
        A gain set, or the one gains dataclass.

    Raises
    ------
    ValueError
        Unknown controller, block or field names, or invalid values.

    Examples
    --------
    >>> gs = gains_from_dict({"pismc": {"gains": {"switching_gain": 30.0}}})
    >>> gs["pismc"]["gains"].switching_gain
    30.0
    >>> gains_from_dict({"integral_gain": 5.0}).integral_gain
    5.0
    """
    if not isinstance(d, Mapping) or not d:
        raise ValueError("gains must be a non-empty mapping")
    keys = set(d)
    if not keys & set(registry.REGISTRY):
        for cls in (PISMCGains, FOSMCGains, ObserverGains):
            if keys <= set(cls.field_names()):
                return cls.from_dict(d)
        raise ValueError(f"unknown controller or gain names {sorted(keys)}: give controller "
                         f"names {list(registry.REGISTRY)} or the fields of one gains class")
    out: dict[str, dict[str, Any]] = {}
    for name, entry in d.items():
        classes = _entry_classes(name)
        if not isinstance(entry, Mapping):
            raise ValueError(f"gains for {name!r} must be a mapping, got {type(entry).__name__}")
        bad = [k for k in entry if k not in classes]
        if bad:
            raise ValueError(f"unknown block {bad[0]!r} for {name!r}; valid: {list(classes)}")
        built = {}
        defaults = registry.spec(name).default_values()
        for block, cls in classes.items():
            fields = entry.get(block, {})
            if not isinstance(fields, Mapping):
                raise ValueError(f"{name!r} {block!r} must be a mapping of gain names to "
                                 f"values, got {type(fields).__name__} {fields!r:.60}")
            fields = {**defaults[block], **dict(fields)}
            cls.from_dict(fields)
            built[block] = cls(**fields)
        out[name] = built
    return out


def save_gains(path: str | os.PathLike, gain_set: Mapping[str, Mapping[str, Any]]) -> Path:
    """Write a gain set as JSON (atomically); returns the path.

    Parameters
    ----------
    path : str or os.PathLike
        The JSON file to write.
    gain_set : mapping
        ``{name: {"gains": dataclass, "observer": dataclass}}``.

    Returns
    -------
    pathlib.Path
        The path written.

    Examples
    --------
    >>> import tempfile
    >>> from elevator_analysis.controllers.gains import design_gains
    >>> path = save_gains(Path(tempfile.mkdtemp()) / "gains.json", design_gains())
    >>> load_gains(path)["pismc"]["gains"] == default_gains()["pismc"]["gains"]
    True
    """
    path = Path(path)
    atomic_write_text(path, json.dumps(gain_set_to_dict(gain_set), indent=2) + "\n")
    return path


def load_gains(path: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """Read a gain set from a ``.json`` or ``.toml`` file (validated).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.json`` or ``.toml`` gains file (e.g. written by :func:`save_gains`).

    Returns
    -------
    dict
        Gain set ``{name: {"gains": ..., "observer": ...}}``, missing entries designed.

    Raises
    ------
    ValueError
        Unreadable content, unknown names or invalid values (the message names the file).
    OSError
        The file cannot be read.

    Examples
    --------
    >>> import tempfile
    >>> path = save_gains(Path(tempfile.mkdtemp()) / "gains.json", default_gains())
    >>> load_gains(path)["fosmc"]["gains"].switching_gain
    38.11
    """
    from elevator_analysis.io import read_json, read_toml

    path = Path(path)
    # a regular file of at most 64 MiB, bounded nesting, finite numbers (named errors)
    data = (read_toml if path.suffix.lower() == ".toml" else read_json)(path, "gains")
    try:
        gs = gains_from_dict(data)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if not isinstance(gs, dict):
        raise ValueError(f"{path}: a gains file maps controller names to gains")
    return gs
