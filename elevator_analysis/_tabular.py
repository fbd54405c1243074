"""Tabular export of results: CSV text and :class:`pandas.DataFrame` (pandas is optional).

The result classes' ``to_pandas()`` and ``to_csv()`` methods delegate here. Every table is
built from what a result exposes publicly (``result.signals`` as ``{name: (array, unit)}``,
metric dicts, rows), so this module lists no signal or metric names of its own. Units go to
``DataFrame.attrs["units"]`` (``{column: unit}``); column names are the bare names, so a
frame equals the one pandas reads back from the matching ``to_csv()`` text.

CSV cells are written by :func:`elevator_analysis.robustness.executors.format_value`: floats at full
precision (``repr``), booleans as ``1``/``0``, so they read back bit-exactly
(``pandas.read_csv`` parses floats exactly by default since pandas 3; with pandas 2 pass
``float_precision="round_trip"``).

Examples
--------
>>> text = rows_csv([{"a": 0.1, "b": True}], ["a", "b"])
>>> text
'a,b\\n0.1,1\\n'
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from elevator_analysis.io import atomic_write_text, format_value

__all__ = ["PANDAS_HINT", "require_pandas", "rows_csv", "rows_frame", "signals_csv",
           "signals_frame", "columns_csv", "columns_frame", "Tabular"]

PANDAS_HINT = ("to_pandas() needs pandas, an optional dependency: install it with "
               "`pip install 'elevator-analysis[pandas]'` (or `pip install pandas`)")
"""The message of the error raised by ``to_pandas()`` when pandas is not installed."""


def require_pandas():
    """Import and return :mod:`pandas`, or raise one clear error saying what to install.

    Raises
    ------
    ModuleNotFoundError
        pandas is not installed (its message is :data:`PANDAS_HINT`).

    Examples
    --------
    >>> require_pandas().__name__
    'pandas'
    """
    try:
        import pandas
    except ImportError as exc:      # not installed, or hidden (sys.modules["pandas"] = None)
        raise ModuleNotFoundError(PANDAS_HINT, name="pandas") from exc
    return pandas


def _write(text: str, path) -> str:
    if path is not None:
        atomic_write_text(path, text)
    return text


def rows_csv(rows: Sequence[Mapping[str, Any]], columns: Sequence[str], path=None) -> str:
    """CSV text of ``rows`` (one line each) with the header ``columns``.

    Written atomically to ``path`` when given; the text is returned either way.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([format_value(row[c]) for c in columns])
    return _write(buf.getvalue(), path)


def rows_frame(rows: Sequence[Mapping[str, Any]], columns: Sequence[str],
               units: Mapping[str, str], attrs: Mapping[str, Any] | None = None):
    """A DataFrame with one row per mapping of ``rows`` and the given ``columns``.

    Booleans become ``1``/``0`` (as in :func:`rows_csv`); ``attrs["units"]`` holds the unit
    of every column (``""`` for labels and counts).
    """
    pd = require_pandas()
    data = {c: [int(v) if isinstance(v, bool | np.bool_) else v for v in (r[c] for r in rows)]
            for c in columns}
    df = pd.DataFrame(data, columns=list(columns))
    df.attrs.update(dict(attrs or {}))
    df.attrs["units"] = {c: units.get(c, "") for c in columns}
    return df


def signals_csv(signals: Mapping[str, tuple[np.ndarray, str]], path=None) -> str:
    """CSV text of ``{name: (array, unit)}`` signals, one row per sample, names as header."""
    names = list(signals)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    cols = np.column_stack([np.asarray(signals[n][0], dtype=float) for n in names])
    for row in cols.tolist():
        w.writerow([repr(v) for v in row])
    return _write(buf.getvalue(), path)


def signals_frame(signals: Mapping[str, tuple[np.ndarray, str]],
                  attrs: Mapping[str, Any] | None = None):
    """A DataFrame of ``{name: (array, unit)}`` signals: one row per sample, one column per
    signal (float64), ``attrs["units"] = {name: unit}`` plus ``attrs``."""
    pd = require_pandas()
    df = pd.DataFrame({n: np.array(a, dtype=float) for n, (a, _) in signals.items()})
    df.attrs.update(dict(attrs or {}))
    df.attrs["units"] = {n: u for n, (_, u) in signals.items()}
    return df


def columns_csv(columns: Mapping[str, tuple[Sequence, str]], path=None) -> str:
    """CSV text of ``{name: (values, unit)}`` columns of equal length, names as header.

    Cells are written by :func:`~elevator_analysis.io.format_value` (floats at full
    precision, booleans as ``1``/``0``, text as it is). Written atomically to ``path`` when
    given; the text is returned either way.
    """
    names = list(columns)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for row in zip(*(columns[n][0] for n in names), strict=True):
        w.writerow([format_value(v) for v in row])
    return _write(buf.getvalue(), path)


def columns_frame(columns: Mapping[str, tuple[Sequence, str]],
                  attrs: Mapping[str, Any] | None = None):
    """A DataFrame of ``{name: (values, unit)}`` columns: the frame pandas reads back from
    :func:`columns_csv` (booleans as ``1``/``0``), ``attrs["units"] = {name: unit}`` plus
    ``attrs``."""
    pd = require_pandas()
    data = {}
    for n, (values, _) in columns.items():
        values = list(values)
        data[n] = [int(v) if isinstance(v, bool | np.bool_) else v for v in values]
    df = pd.DataFrame(data, columns=list(columns))
    df.attrs.update(dict(attrs or {}))
    df.attrs["units"] = {n: u for n, (_, u) in columns.items()}
    return df


class Tabular:
    """Mixin of the results that are one table: :meth:`to_pandas` and :meth:`to_csv`.

    A subclass defines ``_table()``, returning ``({column: (values, unit)}, attrs)``; each
    class's docstring says what one row is.
    """

    def _table(self) -> tuple[dict[str, tuple[Sequence, str]], dict[str, Any]]:
        raise NotImplementedError

    def to_pandas(self):
        """The result's table as a :class:`pandas.DataFrame` (one row per line of :meth:`to_csv`).

        Returns
        -------
        pandas.DataFrame
            Equal to what :func:`pandas.read_csv` reads back from :meth:`to_csv`;
            ``attrs["units"]`` holds each column's unit, the other ``attrs`` the result's
            settings.

        Raises
        ------
        ModuleNotFoundError
            pandas is not installed (``pip install 'elevator-analysis[pandas]'``).
        """
        require_pandas()
        columns, attrs = self._table()
        return columns_frame(columns, attrs)

    def to_csv(self, path=None) -> str:
        """The result's table as CSV text, floats at full precision; pandas is not needed.

        Parameters
        ----------
        path : str or os.PathLike, optional
            File to write (atomically); nothing is written without it.

        Returns
        -------
        str
            The CSV text (header: the column names).
        """
        columns, _ = self._table()
        return columns_csv(columns, path)
