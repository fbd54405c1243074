"""Command line of elevator-analysis: argument parsing and one-line errors.

Each command group lives in its own module of this package and exposes
``register(subparsers)``, which adds its sub-commands with ``set_defaults(func=...)``. A
command function takes the parsed ``argparse.Namespace`` and returns an exit code. The CLI holds
no analysis logic of its own: it calls the library, which the command modules import inside
their command functions, so that ``--help`` and ``--version`` load no compiled code.

Every error a user can provoke (``ValueError``, :class:`~elevator_analysis.errors.
ElevatorAnalysisError`, a missing file, a bad argument) is printed as one line on stderr and
the process exits with status 2. Ctrl-C exits with status 130 and SIGTERM, handled the same
way (finished work kept, one line), with status 143, from the first line :func:`main` runs
(the imports of the library included) to the end of the process. A closed stdout pipe
(``| head``) ends the command quietly with status 141.
"""

from __future__ import annotations

import argparse
import builtins
import contextlib
import importlib
import os
import sys
import threading

from elevator_analysis.errors import ElevatorAnalysisError, Terminated

__all__ = ["main", "build_parser", "CliError", "Terminated"]

# Command-group modules, in the order they appear in ``--help``.
COMMAND_MODULES = ["model", "profile", "simulation", "bounds", "sweep", "report", "identify"]

PROG = "elevator-analysis"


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
        prog=PROG,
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


class _Interrupts:
    """SIGINT and SIGTERM while :func:`main` runs: the first one raises ``KeyboardInterrupt``
    (SIGTERM as :class:`~elevator_analysis.errors.Terminated`) in the main thread, so that
    finished work is kept and one line is printed; a second one is only recorded, so that
    the clean-up (ending workers, closing a Dask cluster) is not broken off half-way with a
    traceback; a third ends the process at once (its workers die with it; the console
    command only), should the first have been lost in a library. ``received`` lists the
    signals; ``reported`` is set once the line is out."""

    def __init__(self, console: bool) -> None:
        self.console = console              # this process is the command's own
        self.received: list[int] = []
        self.raised = False
        self.reported = False
        self._old: dict = {}
        self._importing = 0                 # depth of the imports running now
        self._held: BaseException | None = None
        self._import = None
        self._main = 0

    def handler(self, signum, frame) -> None:
        import signal

        self.received.append(signum)
        if len(self.received) >= 3 and self.console:
            self._end_now(signum)
        if self.raised:
            return
        self.raised = True
        exc = Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()
        if self._importing:
            # an exception raised inside an import can surface where the import machinery
            # or a compiled extension prints it: hold it until the outermost import ends
            self._held = exc
            return
        raise exc

    def _guarded_import(self, *args, **kwargs):
        """``builtins.__import__`` while :func:`main` runs: an interrupt that arrives during
        an import is raised when the outermost import returns (imports of the main thread
        only: the signal handlers run there)."""
        if threading.get_ident() != self._main:
            return self._import(*args, **kwargs)
        self._importing += 1
        try:
            return self._import(*args, **kwargs)
        finally:
            self._importing -= 1
            if not self._importing and self._held is not None:
                exc, self._held = self._held, None
                raise exc

    def _end_now(self, signum: int, code: int | None = None) -> None:
        import signal

        terminated = signum == signal.SIGTERM or signal.SIGTERM in self.received
        if not self.reported:
            what = "terminated (SIGTERM)" if terminated else "interrupted"
            with contextlib.suppress(OSError):
                os.write(2, f"{PROG}: {what}\n".encode())
        os._exit(code if code in (130, 143) else (143 if terminated else 130))

    def install(self) -> None:
        import signal

        if threading.current_thread() is not threading.main_thread():
            return
        for sig in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(sig) is not signal.SIG_IGN:  # keep nohup's and ``&``'s ignore
                self._old[sig] = signal.signal(sig, self.handler)
        if self._old:
            self._main = threading.get_ident()
            self._import = builtins.__import__
            builtins.__import__ = self._guarded_import

    def restore(self) -> None:
        import signal

        for sig, handler in self._old.items():
            signal.signal(sig, handler)
        self._old = {}
        if self._import is not None:
            builtins.__import__ = self._import
            self._import = None

    def exit_at_once(self, code: int) -> None:
        """For the rest of the process (its interpreter's shutdown), a signal ends it at
        once: one line unless one was printed, then ``os._exit`` with 130 or 143."""
        import signal

        self.raised = True                  # from here on no signal raises

        def late(signum, frame) -> None:
            self._end_now(signum, code)

        for sig in self._old:
            signal.signal(sig, late)

    def exit_status(self, exc: BaseException | None) -> int:
        """Print the one line of an interrupt (with ``exc``'s message) and give 130 or 143."""
        import signal

        terminated = isinstance(exc, Terminated) or signal.SIGTERM in self.received
        what = "terminated (SIGTERM)" if terminated else "interrupted"
        detail = " ".join(str(exc).split()) if isinstance(exc, KeyboardInterrupt) else ""
        if detail:
            what += f"; {detail}"
        if not self.reported:
            self.reported = True
            print(f"{PROG}: {what}", file=sys.stderr)
        return 143 if terminated else 130


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``elevator-analysis`` console script.

    Parameters
    ----------
    argv : list of str, optional
        The arguments; ``None`` (the console script) takes ``sys.argv`` and treats this
        process as the command's own: a signal during its shutdown ends it at once.

    Returns
    -------
    int
        Exit status: 0 on success, 2 on a user error, 130 on Ctrl-C, 143 on SIGTERM, 141
        when stdout's reader has gone (a closed pipe).
    """
    interrupts = _Interrupts(console=argv is None)
    interrupts.install()                    # before the imports of the library
    code = 1
    try:
        code = _run(argv, interrupts)
        return code
    except SystemExit as exc:              # --help, --version, argparse's errors
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
        raise
    except KeyboardInterrupt as exc:       # a signal while an error was being reported
        code = interrupts.exit_status(exc)
        return code
    finally:
        if argv is None:
            interrupts.exit_at_once(code)
        else:
            interrupts.restore()            # ``main`` may run in-process


def _run(argv: list[str] | None, interrupts: _Interrupts) -> int:
    try:
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            if not getattr(args, "func", None):
                parser.print_help()
                return 0
            code = int(args.func(args) or 0)
        except SystemExit:
            if interrupts.received:        # an interrupt during parsing: it, not argparse
                return interrupts.exit_status(None)
            raise
        if interrupts.received and code == 0:
            # a signal whose exception a native library swallowed: still the interrupt
            return interrupts.exit_status(None)
        return code
    except BrokenPipeError:
        _quiet_closed_stdout()
        return 141
    except BaseException as exc:
        if isinstance(exc, KeyboardInterrupt) or interrupts.received:
            # an interrupt that a native solver turned into its own failure is still the
            # interrupt
            return interrupts.exit_status(exc)
        if isinstance(exc, ValueError | ElevatorAnalysisError | CliError | OSError):
            msg = " ".join(str(exc).split()) or type(exc).__name__
            print(f"{PROG}: error: {msg}", file=sys.stderr)
            return 2
        raise
    finally:
        try:
            sys.stdout.flush()
        except BrokenPipeError:       # ``| head`` closed the pipe: end quietly
            _quiet_closed_stdout()
        except (KeyboardInterrupt, ValueError):   # stdout closed, or a late signal
            pass


def _quiet_closed_stdout() -> None:
    """Point stdout at /dev/null after its reader went away, so that the interpreter's own
    flush at exit does not print a second BrokenPipeError."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
