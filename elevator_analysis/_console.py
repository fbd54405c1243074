"""The ``elevator-analysis`` command's first lines: signals are taken over before anything
heavy is imported.

Between the start of the process and the moment :func:`elevator_analysis.cli.main` installs
its handlers, the command line itself is still being imported (argparse, the toolkit's
errors, ...). A Ctrl-C or SIGTERM then ends the process at once with one line and status
130 or 143, not Python's traceback of whatever import it hit. Only Python's own start-up
(before any of the toolkit's code runs) is outside this module's reach.
"""

from __future__ import annotations

import os
import signal
import sys

PROG = "elevator-analysis"


def _early(signum, frame) -> None:
    terminated = signum == signal.SIGTERM
    os.write(2, f"{PROG}: {'terminated (SIGTERM)' if terminated else 'interrupted'}\n"
             .encode())
    os._exit(143 if terminated else 130)


def run() -> int:
    """Run the command line from ``sys.argv`` and return its exit status.

    Returns
    -------
    int
        The status of :func:`elevator_analysis.cli.main` (0, 2, 130, 143, 141).

    Examples
    --------
    The console script and ``python -m elevator_analysis`` call it; in a script, call
    :func:`elevator_analysis.cli.main` with the arguments instead:

    >>> from elevator_analysis.cli import main
    >>> main(["modal", "--json"]) == 0  # doctest: +ELLIPSIS
    {...
    True
    """
    for sig in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(sig) is not signal.SIG_IGN:   # keep nohup's and ``&``'s ignore
            signal.signal(sig, _early)
    from elevator_analysis.cli import main

    status = main()          # installs its own handlers first, and restores none after
    if status in (130, 143):
        # an interrupt that passed through code run by ``exec`` (numba's cache, some
        # imports) leaves Python 3.11 set to re-raise SIGINT at its own exit, although the
        # command caught it: end at once with the documented status
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(status)
    return status


def console() -> None:
    """The ``elevator-analysis`` console script: :func:`run`, then exit with its status."""
    sys.exit(run())
