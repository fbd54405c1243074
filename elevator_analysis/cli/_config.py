"""``--config FILE``: the elevator and trip every analysing command works on.

Every command that analyses an elevator takes ``--config FILE``, a TOML configuration
(:mod:`elevator_analysis.config`), with one meaning: its ``[elevator]`` table is the
elevator analysed and its ``[trip]`` table the rated speed, limits and travel of the trips;
without it, the nominal elevator on the paper's trip. A bad file, table or key is the same
one-line message naming the file, the table and the key (with the nearest valid name for a
misspelt one) on every command, before any work.

Nothing here imports the compiled laws (``--help`` and ``--version`` must not need them).

Examples
--------
.. code-block:: bash

    elevator-analysis modal --config my_elevator.toml
    elevator-analysis compare --config my_elevator.toml --json
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Any

__all__ = ["add_config_argument", "configured", "Configured", "CONFIG_HELP"]

CONFIG_HELP = ("TOML configuration: the elevator ([elevator], ElevatorParams fields) and its "
               "trip ([trip]: rated_speed, acceleration, jerk, distance, ...) this command "
               "analyses; default the nominal elevator on the paper's trip")


def add_config_argument(p: argparse.ArgumentParser, extra: str = "") -> None:
    """Add ``--config FILE`` to a command's parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    extra : str
        What else the command reads from the file, appended to the help text.
    """
    p.add_argument("--config", metavar="FILE", default=None,
                   help=CONFIG_HELP + (f"; {extra}" if extra else ""))


@dataclass(frozen=True)
class Configured:
    """What ``--config`` gave a command.

    Attributes
    ----------
    params : ElevatorParams
        The elevator (nominal without ``--config``).
    trip : Trip
        Its trips (the paper's without ``--config`` or ``[trip]``).
    config : dict or None
        The whole parsed configuration (:func:`elevator_analysis.config.load_config`), or
        ``None`` without ``--config``.
    """

    params: Any
    trip: Any
    config: dict | None = field(default=None, repr=False)

    @property
    def nominal(self) -> bool:
        """Whether this is the nominal elevator on the paper's trip."""
        from elevator_analysis.model.params import ElevatorParams

        return self.params == ElevatorParams() and self.trip.is_paper

    @property
    def spec(self):
        """The configuration's ``[spec]`` limits
        (:class:`~elevator_analysis.simulation.spec.Spec`), or ``None`` without ``--config``."""
        return None if self.config is None else self.config["spec"]

    @property
    def source(self) -> str | None:
        """The configuration file, or ``None``."""
        return None if self.config is None else self.config["source"]


def configured(args: argparse.Namespace) -> Configured:
    """Read ``args.config`` (when given) and return the elevator and trip.

    Parameters
    ----------
    args : argparse.Namespace
        A parsed command line with a ``config`` attribute (:func:`add_config_argument`).

    Returns
    -------
    Configured
        The elevator, the trip and the parsed file.

    Raises
    ------
    ValueError
        For a missing file, invalid TOML, or a bad table, key or value, in one line naming
        the file, the table and the key.
    """
    from elevator_analysis.model.params import ElevatorParams
    from elevator_analysis.profiles.trip import Trip

    path = getattr(args, "config", None)
    if path is None:
        return Configured(ElevatorParams(), Trip(), None)
    from elevator_analysis.config import load_config

    cfg = load_config(path)
    return Configured(cfg["params"], cfg["trip"], cfg)
