"""Command line of elevator-analysis: argument parsing and one-line errors.

Each command group lives in its own module of this package and exposes
``register(subparsers)``, which adds its sub-commands with ``set_defaults(func=...)``. A
command function takes the parsed ``argparse.Namespace`` and returns an exit code. The CLI holds
no analysis logic of its own: it calls the library.

Every error a user can provoke (``ValueError``, :class:`~elevator_analysis.errors.
ElevatorAnalysisError`, a missing file, a bad argument) is printed as one line on stderr and
the process exits with status 2; Ctrl-C exits with status 130.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ..errors import ElevatorAnalysisError

__all__ = ["main", "build_parser", "CliError"]

# Command-group modules, in the order they appear in ``--help``.
COMMAND_MODULES = ["model", "profile", "simulation", "bounds", "sweep", "report"]


class CliError(Exception):
    """A user error detected by the CLI itself (printed as one line)."""


class _OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr, exit status 2."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every available command group."""
    from .. import __version__

    parser = _OneLineParser(
        prog="elevator-analysis",
        description=(
            "Analysis toolkit for elevator speed control: rope-elastic traction elevator "
            "models, fractional-order fixed-time sliding-mode control with a disturbance "
            "observer (FOSMC + FASMO) against FOSMC and PISMC, profile optimisation, "
            "fixed-time bounds, robustness sweeps and reports."
        ),
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_OneLineParser)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:  # a command group not written yet
            if exc.name == f"{__name__}.{name}":
                continue
            raise
        module.register(sub)
    return parser


def _backend_note(name: str | None) -> None:
    """One stderr note when the deprecated ``--backend`` is given (it is ignored)."""
    if name is not None:
        print("elevator-analysis: note: --backend is deprecated and ignored; the laws always "
              "run compiled by numba", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``elevator-analysis`` console script.

    Returns
    -------
    int
        Exit status: 0 on success, 2 on a user error, 130 on Ctrl-C.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    prog = "elevator-analysis"
    try:
        _backend_note(getattr(args, "backend", None))
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, ElevatorAnalysisError, CliError, OSError) as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
