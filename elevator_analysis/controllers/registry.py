"""The one list of controllers: one frozen :class:`ControllerSpec` per controller.

Every list of controllers in the toolkit derives from :data:`REGISTRY`: the names
(:data:`CONTROLLER_NAMES`, :data:`OBSERVER_NAMES`), the gains class of each, the factory
(:func:`~elevator_analysis.controllers.factory.controller`), the stored default gains, the
tuner's search space, the figures' colours and labels, the report's phrases and the command
line's choices. Adding a controller is one :func:`register` call (or one entry of
:data:`REGISTRY`) plus its law in the kernels (``CONTRIBUTING.md``, "Adding a controller").

This module needs no compiled code (the command line's ``--help`` imports it).

Examples
--------
>>> spec("fosmc-obs").label, spec("fosmc-obs").has_observer
('FOSMC + Obs', True)
>>> CONTROLLER_NAMES
('fosmc-obs', 'fosmc', 'pismc', 'pismc-obs', 'pi')
>>> spec("lqr")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: unknown controller 'lqr'; valid names: ['fosmc-obs', 'fosmc', 'pismc', ...]
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

from elevator_analysis.controllers._gainbase import GainsBase, stored_gain_set
from elevator_analysis.controllers.gain_classes import (
    FOSMCGains,
    ObserverGains,
    PIGains,
    PISMCGains,
)

__all__ = ["ControllerSpec", "REGISTRY", "CONTROLLER_NAMES", "OBSERVER_NAMES", "KINDS",
           "spec", "specs", "register", "unregister", "by_name"]

KINDS = ("fosmc", "pismc", "pi")
"""The laws of the kernels a controller can run (``ControllerSpec.kind``)."""


@dataclass(frozen=True)
class ControllerSpec:
    """Everything the toolkit knows of one controller, in one place.

    Attributes
    ----------
    name : str
        The name :func:`~elevator_analysis.controllers.factory.controller` takes.
    label : str
        Short label of figures' legends (``"FOSMC + Obs"``).
    phrase : str
        The name in generated sentences (``"FOSMC + observer"``).
    colour : str
        Matplotlib colour of its curves.
    kind : str
        Its law in the kernels, one of :data:`KINDS`.
    gains_class : type
        The frozen gains dataclass of the law (:mod:`.gain_classes`).
    block : str
        ``"module:Class"`` of the block class that runs it (imported when first built, so
        that this registry needs no compiled code).
    has_observer : bool
        Whether it compensates the FASMO observer's estimate.
    search : tuple of str
        Gain fields the tuner searches (``tune --pareto``; names as ``controller()`` takes
        them, the observer's included).
    defaults : mapping, optional
        Its default gains, ``{"gains": {...}, "observer": {...}}`` of plain values (missing
        fields take the gains class's defaults); ``None`` (the built-in controllers): the
        stored designed gains of this name in ``data/default_gains.json``.
    """

    name: str
    label: str
    phrase: str
    colour: str
    kind: str
    gains_class: type
    block: str
    has_observer: bool
    search: tuple[str, ...]
    defaults: Mapping[str, Mapping[str, float]] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.name, str) and self.name):
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        if self.kind not in KINDS:
            raise ValueError(f"kind of {self.name!r} must be one of {KINDS}, got {self.kind!r}")
        if not (isinstance(self.gains_class, type) and issubclass(self.gains_class, GainsBase)):
            raise ValueError(f"gains_class of {self.name!r} must be a GainsBase dataclass, got "
                             f"{self.gains_class!r}")
        if ":" not in self.block:
            raise ValueError(f"block of {self.name!r} must be 'module:Class', got {self.block!r}")
        fields = {n for cls in self.blocks.values() for n in cls.field_names()}
        bad = [f for f in self.search if f not in fields]
        if bad:
            raise ValueError(f"search of {self.name!r}: {bad[0]!r} is not a field of its gains")

    @property
    def blocks(self) -> dict[str, type]:
        """``{"gains": gains class}`` and, with the observer, ``"observer": ObserverGains``."""
        return {"gains": self.gains_class,
                **({"observer": ObserverGains} if self.has_observer else {})}

    def block_class(self) -> type:
        """The block class (imported on first use)."""
        module, _, cls = self.block.partition(":")
        return getattr(importlib.import_module(module), cls)

    def default_values(self) -> dict[str, dict[str, float]]:
        """Its default gains as plain values, ``{"gains": {...}[, "observer": {...}]}``."""
        raw = self.defaults if self.defaults is not None else stored_gain_set()[self.name]
        return {block: dict(raw.get(block, {})) for block in self.blocks}

    @cached_property
    def _built_defaults(self) -> dict[str, GainsBase]:
        values = self.default_values()
        return {block: cls(**values[block]) for block, cls in self.blocks.items()}

    def default_gains(self) -> dict[str, GainsBase]:
        """Its default gains, ``{"gains": dataclass[, "observer": ObserverGains]}`` (frozen
        dataclasses, built once)."""
        return dict(self._built_defaults)


_BLOCKS = "elevator_analysis.controllers.speed"
_SMC = ("switching_gain", "boundary_layer")
_OBSERVER = ("estimate_linear_gain", "estimate_high_gain", "estimate_low_gain",
             "adaptation_rate")
_FOSMC = ("low_power_gain", "high_power_gain", "reaching_gain", *_SMC)
_PISMC = ("integral_gain", "reaching_gain", *_SMC)

REGISTRY: dict[str, ControllerSpec] = {s.name: s for s in (
    ControllerSpec("fosmc-obs", "FOSMC + Obs", "FOSMC + observer", "tab:red", "fosmc",
                   FOSMCGains, f"{_BLOCKS}:FOSMC", True, (*_FOSMC, *_OBSERVER)),
    ControllerSpec("fosmc", "FOSMC", "FOSMC", "tab:blue", "fosmc", FOSMCGains,
                   f"{_BLOCKS}:FOSMC", False, _FOSMC),
    ControllerSpec("pismc", "PISMC", "PISMC", "tab:green", "pismc", PISMCGains,
                   f"{_BLOCKS}:PISMC", False, _PISMC),
    ControllerSpec("pismc-obs", "PISMC + Obs", "PISMC + observer", "tab:purple", "pismc",
                   PISMCGains, f"{_BLOCKS}:PISMC", True, (*_PISMC, *_OBSERVER)),
    ControllerSpec("pi", "PI", "PI", "tab:orange", "pi", PIGains, f"{_BLOCKS}:PI", False,
                   ("proportional_gain", "integral_gain")),
)}
"""The controllers by name, in the order every table and figure lists them."""

CONTROLLER_NAMES: tuple[str, ...] = tuple(REGISTRY)
"""The built-in controllers: FOSMC + FASMO, FOSMC and PISMC (the paper's), PISMC + FASMO and
the industrial PI."""

OBSERVER_NAMES: tuple[str, ...] = tuple(n for n, s in REGISTRY.items() if s.has_observer)
"""The built-in controllers with the FASMO observer."""


def spec(name: str) -> ControllerSpec:
    """The registry entry of ``name``; ``ValueError`` listing the valid names if unknown."""
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown controller {name!r}; valid names: {list(REGISTRY)}"
                         ) from None


def specs() -> Iterator[ControllerSpec]:
    """Every registered controller, in registry order."""
    return iter(list(REGISTRY.values()))


def register(entry: ControllerSpec) -> ControllerSpec:
    """Add a controller to the registry (``ValueError`` if its name is taken).

    Parameters
    ----------
    entry : ControllerSpec
        The new controller; its ``kind`` must be a law of the kernels.

    Returns
    -------
    ControllerSpec
        ``entry``.

    Examples
    --------
    >>> toy = register(ControllerSpec("pi-slow", "PI slow", "the slow PI", "tab:brown",
    ...                               "pi", PIGains, "elevator_analysis.controllers.speed:PI",
    ...                               False, ("proportional_gain",),
    ...                               {"gains": {"proportional_gain": 5.0}}))
    >>> spec("pi-slow").default_gains()["gains"].proportional_gain
    5.0
    >>> unregister("pi-slow")
    """
    if not isinstance(entry, ControllerSpec):
        raise ValueError(f"register takes a ControllerSpec, got {type(entry).__name__}")
    if entry.name in REGISTRY:
        raise ValueError(f"a controller named {entry.name!r} is registered already")
    REGISTRY[entry.name] = entry
    return entry


def unregister(name: str) -> None:
    """Remove a controller added by :func:`register` (the built-in ones stay)."""
    if name in CONTROLLER_NAMES:
        raise ValueError(f"{name!r} is a built-in controller and cannot be removed")
    spec(name)
    del REGISTRY[name]


class _ByName(Mapping):
    """A read-only ``{name: spec.attribute}`` view of the registry (:func:`by_name`)."""

    def __init__(self, attribute: str, extra: Mapping[str, Any]):
        self._attribute = attribute
        self._extra = dict(extra)

    def _items(self) -> dict[str, Any]:
        return {**{s.name: getattr(s, self._attribute) for s in REGISTRY.values()},
                **self._extra}

    def __getitem__(self, key: str) -> Any:
        return self._items()[key]

    def __iter__(self):
        return iter(self._items())

    def __len__(self) -> int:
        return len(self._items())

    def __repr__(self) -> str:
        return repr(self._items())


def by_name(attribute: str, extra: Mapping[str, Any] | None = None) -> Mapping[str, Any]:
    """A live read-only mapping ``{controller name: spec.<attribute>}`` (plus ``extra``).

    It reads the registry at every access, so a controller registered later is in it.

    Parameters
    ----------
    attribute : str
        A field of :class:`ControllerSpec` (``"colour"``, ``"label"``, ``"search"``, ...).
    extra : mapping, optional
        Entries that are not controllers (a figure's ``"reference"`` curve).

    Returns
    -------
    Mapping

    Examples
    --------
    >>> by_name("colour")["pi"], by_name("label", {"reference": "reference"})["reference"]
    ('tab:orange', 'reference')
    """
    return _ByName(attribute, extra or {})
