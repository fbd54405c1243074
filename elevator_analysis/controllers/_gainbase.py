"""Frozen, validated gain dataclasses: the shared machinery behind the gain sets.

Private module (control-laws area). :class:`GainsBase` gives every gain dataclass

* validation in ``__post_init__``: each field is a float or a 1-D array (a batch of gains for
  a tuning sweep) whose every element lies in the field's range; otherwise a
  ``ValueError`` naming the field, its paper symbol, its unit and its range;
* :meth:`GainsBase.to_dict` / :meth:`GainsBase.from_dict` (JSON/TOML-friendly round trip);
* equality by value (arrays compared element-wise), :meth:`GainsBase.replace`.

Field metadata is made by :func:`gain`. The defaults of the toolkit's gain classes are not
typed in their fields: :func:`designed_defaults` fills them from the stored designed gains,
``data/default_gains.json`` (the output of
:func:`~elevator_analysis.controllers.gains.design_gains` for the nominal elevator; a test
checks that they are equal, and ``python tests/test_gains.py --write`` regenerates it).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["GainsBase", "gain", "designed_defaults", "stored_gain_set", "DEFAULT_GAINS_PATH"]

DEFAULT_GAINS_PATH = Path(__file__).resolve().parent.parent / "data" / "default_gains.json"
"""The stored designed gains of the five controllers (a gains file)."""


@lru_cache(maxsize=1)
def stored_gain_set() -> dict[str, dict[str, dict[str, float]]]:
    """The plain dict of :data:`DEFAULT_GAINS_PATH`, ``{name: {"gains": {...}, "observer":
    {...}}}`` (read once per process; callers must not modify it)."""
    from elevator_analysis.io import read_json

    return read_json(DEFAULT_GAINS_PATH, "stored gains")     # bounded, named errors


def gain(symbol: str, unit: str, low: float | None, high: float | None, *,
         low_inclusive: bool = False, high_inclusive: bool = False,
         default: float | None = None):
    """A dataclass field with its paper symbol, unit and valid range (``None``: unbounded).

    Without ``default`` the field takes its value from :func:`designed_defaults`.
    """
    return dataclasses.field(
        default=dataclasses.MISSING if default is None else default,
        metadata={"symbol": symbol, "unit": unit, "low": low, "high": high,
                  "low_inclusive": low_inclusive, "high_inclusive": high_inclusive})


def designed_defaults(controller: str, block: str = "gains"):
    """Class decorator, applied below ``@dataclass``: every gain field without a default takes
    the stored designed value of ``controller``'s ``block`` (:func:`stored_gain_set`)."""
    def decorate(cls):
        stored = stored_gain_set()[controller][block]
        for name, f in list(vars(cls).items()):
            if isinstance(f, dataclasses.Field) and f.default is dataclasses.MISSING:
                f.default = stored[name]
        return cls
    return decorate


def _range_text(md: Mapping[str, Any]) -> str:
    lo, hi = md["low"], md["high"]
    lb = "[" if (md["low_inclusive"] and lo is not None) else "("
    hb = "]" if (md["high_inclusive"] and hi is not None) else ")"
    los = "-inf" if lo is None else f"{lo:g}"
    his = "inf" if hi is None else f"{hi:g}"
    return f"{lb}{los}, {his}{hb}"


def _validate(name: str, value, md: Mapping[str, Any]):
    rng = _range_text(md)
    label = f"{name} ({md['symbol']})"
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError):   # ragged lists, huge integers
        raise ValueError(f"{label} must be a number in {rng} {md['unit']}, got "
                         f"{value!r:.60}") from None
    if raw.dtype.kind not in "iuf":          # strings, booleans, objects: not a gain
        raise ValueError(f"{label} must be a number in {rng} {md['unit']}, got {value!r}")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be a number in {rng} {md['unit']}, got {value!r}"
                         ) from None
    if arr.ndim > 1 or arr.size == 0:
        raise ValueError(f"{label} must be a scalar or a 1-D array (one gain per run), "
                         f"got shape {arr.shape}")
    ok = np.isfinite(arr)
    lo, hi = md["low"], md["high"]
    if lo is not None:
        ok &= (arr >= lo) if md["low_inclusive"] else (arr > lo)
    if hi is not None:
        ok &= (arr <= hi) if md["high_inclusive"] else (arr < hi)
    if not np.all(ok):
        bad = arr if arr.ndim == 0 else arr[~ok][0]
        raise ValueError(f"{label} must be in {rng} {md['unit']}, got {float(bad)!r}")
    if arr.ndim == 0:
        return float(arr)
    arr.setflags(write=False)
    return arr


class GainsBase:
    """Mixin for frozen gain dataclasses (validation, dict round trip, value equality)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _validate(f.name, getattr(self, f.name),
                                                       f.metadata))
        self._check_relations()

    def _check_relations(self) -> None:
        """Cross-field checks (none by default)."""

    # ---------------------------------------------------------------- dict round trip
    def to_dict(self) -> dict[str, float | list[float]]:
        """Plain ``{field: value}`` (floats, or lists for batched gains); JSON/TOML-ready.

        Returns
        -------
        dict
            Field name to float, or to a list of floats for a batched gain.
        """
        out: dict[str, float | list[float]] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.tolist() if isinstance(v, np.ndarray) else float(v)
        return out

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Names of the gain fields, in order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]):
        """Build from a mapping of field names (missing fields take their defaults).

        Parameters
        ----------
        d : mapping of str
            Field names to values (floats, or sequences for batched gains).

        Returns
        -------
        GainsBase
            A validated instance of the class it is called on.

        Raises
        ------
        ValueError
            On an unknown key (listing the valid ones) or an invalid value.
        """
        if not isinstance(d, Mapping):
            raise ValueError(f"{cls.__name__} needs a mapping of gains, got {type(d).__name__}")
        names = cls.field_names()
        bad = [k for k in d if k not in names]
        if bad:
            raise ValueError(f"unknown {cls.__name__} field {bad[0]!r}; valid: {list(names)}")
        return cls(**dict(d))

    def replace(self, **changes):
        """A validated copy with some fields changed.

        Parameters
        ----------
        **changes
            Field names and their new values (validated as on construction).

        Returns
        -------
        GainsBase
            A new instance of the same class.
        """
        return dataclasses.replace(self, **changes)

    def rows(self) -> list[dict[str, Any]]:
        """``{"name", "symbol", "value", "unit", "range"}`` rows for a gains table.

        Returns
        -------
        list of dict
            One row per field, in field order.
        """
        rows = []
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            rows.append({"name": f.name, "symbol": f.metadata["symbol"],
                         "value": v.tolist() if isinstance(v, np.ndarray) else v,
                         "unit": f.metadata["unit"], "range": _range_text(f.metadata)})
        return rows

    @property
    def batch_size(self) -> int | None:
        """Length of the batched (array) gains, ``None`` if all are scalars."""
        sizes = {getattr(self, n).size for n in self.field_names()
                 if isinstance(getattr(self, n), np.ndarray)}
        if not sizes:
            return None
        return max(sizes)

    def check_batch(self, batch_size: int) -> None:
        """Raise ``ValueError`` unless every array gain has length 1 or ``batch_size``.

        Parameters
        ----------
        batch_size : int
            Number of runs ``B`` of the batch the gains will drive.
        """
        for n in self.field_names():
            v = getattr(self, n)
            if isinstance(v, np.ndarray) and v.size not in (1, batch_size):
                raise ValueError(f"{n} has {v.size} values but the batch has {batch_size} runs")

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]
