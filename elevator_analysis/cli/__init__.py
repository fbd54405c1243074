"""Command line of elevator-analysis: argument parsing and one-line errors.

Each command group lives in its own module of this package and exposes
``register(subparsers)``, which adds its sub-commands with ``set_defaults(func=...)``. A
command function takes the parsed ``argparse.Namespace`` and returns an exit code. The CLI holds
no analysis logic of its own: it calls the library.

Every error a user can provoke (``ValueError``, :class:`~elevator_analysis.errors.
ElevatorAnalysisError`, a missing file, a bad argument) is printed as one line on stderr and
the process exits with status 2; Ctrl-C exits with status 130 and SIGTERM, handled the same
way (finished work kept, one line), with status 143. A closed stdout pipe (``| head``) ends
the command quietly with status 141.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys

from elevator_analysis.errors import ElevatorAnalysisError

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
    from elevator_analysis import __version__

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


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``elevator-analysis`` console script.

    Returns
    -------
    int
        Exit status: 0 on success, 2 on a user error, 130 on Ctrl-C, 143 on SIGTERM, 141
        when stdout's reader has gone (a closed pipe).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    prog = "elevator-analysis"
    signals: list[int] = []
    try:
        with _signals_as_interrupt(signals):
            return int(args.func(args) or 0)
    except BrokenPipeError:
        _quiet_closed_stdout()
        return 141
    except (KeyboardInterrupt, ValueError, ElevatorAnalysisError, CliError, OSError) as exc:
        if isinstance(exc, KeyboardInterrupt) or signals:
            # an interrupt that a native solver turned into its own failure (CasADi reports
            # a KeyboardInterrupt as an IPOPT error) is still the interrupt
            import signal

            terminated = signal.SIGTERM in signals
            what = "terminated (SIGTERM)" if terminated else "interrupted"
            detail = " ".join(str(exc).split())
            if detail and isinstance(exc, KeyboardInterrupt):
                what += f"; {detail}"
            print(f"{prog}: {what}", file=sys.stderr)
            return 143 if terminated else 130
        msg = " ".join(str(exc).split()) or type(exc).__name__
        print(f"{prog}: error: {msg}", file=sys.stderr)
        return 2
    finally:
        try:
            sys.stdout.flush()
        except BrokenPipeError:       # ``| head`` closed the pipe: end quietly
            _quiet_closed_stdout()


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread so that it unwinds like Ctrl-C (exit 143)."""


@contextlib.contextmanager
def _signals_as_interrupt(received: list[int]):
    """While a command runs, SIGINT and SIGTERM raise ``KeyboardInterrupt`` (SIGTERM as
    :class:`Terminated`) and are recorded in ``received``: finished work is kept, one line
    is printed, the exit status is 130 or 143. Restored afterwards (``main`` may run
    in-process)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_int(signum, frame):
        received.append(signum)
        raise KeyboardInterrupt

    def on_term(signum, frame):
        received.append(signum)
        raise Terminated

    old = {}
    for sig, handler in ((signal.SIGINT, on_int), (signal.SIGTERM, on_term)):
        if signal.getsignal(sig) is not signal.SIG_IGN:     # keep nohup's and ``&``'s ignore
            old[sig] = signal.signal(sig, handler)
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def _quiet_closed_stdout() -> None:
    """Point stdout at /dev/null after its reader went away, so that the interpreter's own
    flush at exit does not print a second BrokenPipeError."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
