"""Helpers shared by the command modules: JSON output, ranged argument types, output checks.

Nothing here imports the compiled laws (``--help`` and ``--version`` must not need them).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from elevator_analysis.io import check_output_path, to_jsonable  # noqa: F401 - re-exported

__all__ = ["print_json", "to_jsonable", "positive_float", "positive_int", "nonnegative_float",
           "nonnegative_int", "progress", "ranged", "check_plot", "check_output_path",
           "MAX_SEED"]

MAX_SEED = 2**63 - 1
"""Largest ``--seed`` (a signed 64-bit integer, as in the configuration files)."""


def ranged(kind: type, low: float, high: float, unit: str = "", *,
           low_inclusive: bool = False, high_inclusive: bool = True):
    """argparse type: a finite number of ``kind`` (``int`` or ``float``) within a range.

    Parameters
    ----------
    kind : type
        ``int`` or ``float``.
    low, high : float
        The range.
    unit : str
        Printed after the range in the message (``" s"``).
    low_inclusive, high_inclusive : bool
        Whether the ends are allowed.

    Returns
    -------
    callable
        ``parse(text) -> kind``, raising ``argparse.ArgumentTypeError`` with the range.

    Examples
    --------
    >>> ranged(int, 1, 10)("3")
    3
    >>> ranged(float, 0, 1, " s")("2")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be in (0, 1] s, got '2'
    """
    lb, hb = "[" if low_inclusive else "(", "]" if high_inclusive else ")"
    lo_s, hi_s = (str(low), str(high)) if kind is int else (f"{low:g}", f"{high:g}")

    def parse(text: str):
        try:
            v = kind(text)
        except ValueError:
            what = "a whole number" if kind is int else "a number"
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        ok = (v >= low if low_inclusive else v > low) and (v <= high if high_inclusive
                                                           else v < high)
        if not (math.isfinite(v) and ok):
            raise argparse.ArgumentTypeError(f"must be in {lb}{lo_s}, {hi_s}{hb}{unit}, "
                                             f"got {text!r}")
        return v
    return parse


def check_plot(path, what: str = "--plot") -> None:
    """Refuse, before any work, a figure file that is neither .png nor .svg or that is not
    a regular file (a device, a FIFO) in a writable folder."""
    if path is not None:
        from elevator_analysis.plots import figure_format

        figure_format(path)
        check_output_path(path, what)


def print_json(obj) -> None:
    """Print ``obj`` as indented JSON on stdout."""
    json.dump(to_jsonable(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


def _argument(text: str, kind: type, accept, need: str):
    """``kind(text)`` if it parses and ``accept`` holds of it, else argparse's error saying
    what was expected (``need``)."""
    try:
        v = kind(text)
    except ValueError:
        what = "a number" if kind is float else "a whole number"
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not accept(v):
        raise argparse.ArgumentTypeError(f"{need}, got {text!r}")
    return v


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    return _argument(text, float, lambda v: math.isfinite(v) and v > 0, "must be > 0")


def positive_int(text: str) -> int:
    """argparse type: an integer > 0."""
    return _argument(text, int, lambda v: v > 0, "must be > 0")


def nonnegative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    return _argument(text, float, lambda v: math.isfinite(v) and v >= 0,
                     "must be a finite number >= 0")


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    return _argument(text, int, lambda v: v >= 0, "must be >= 0")


def progress(message: str) -> None:
    """Print a progress line on stderr (never stdout, which may carry JSON)."""
    print(message, file=sys.stderr, flush=True)

