"""Names of a package imported on first use, so that importing the package stays cheap."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping, Sequence

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: Mapping[str, str], modules: Sequence[str] = ()
                 ) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """Module ``__getattr__`` and ``__dir__`` for a package whose names live in submodules.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : mapping of str to str
        Each public name and the submodule (relative to ``package``) that defines it.
    modules : sequence of str
        Public submodules, themselves imported on first use (``package.plots``).

    Returns
    -------
    tuple of callable
        ``(__getattr__, __dir__)``: the first imports the submodule on first use of a name
        and keeps the value in the package's namespace (a name of ``modules`` is that
        submodule); unknown names raise ``AttributeError``.

    Examples
    --------
    >>> getattr_, dir_ = lazy_exports("elevator_analysis", {"ElevatorParams": "model.params"})
    >>> getattr_("ElevatorParams").__name__, dir_()
    ('ElevatorParams', ['ElevatorParams'])
    """

    def __getattr__(name: str):
        if name in modules:            # importing it binds it in the package's namespace
            return importlib.import_module(f".{name}", package)
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{module}", package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted([*exports, *modules])

    return __getattr__, __dir__
