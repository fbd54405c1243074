"""Figures of the toolkit, one module per domain. Every function returns a
:class:`matplotlib.figure.Figure` and never calls ``plt.show()``.

Modules: ``model`` (Bode, pole-zero, rope-resonance), ``profiles``, ``simulation`` (tracking,
errors, torques, MAE/RMSE bars), ``bounds`` (fixed-time experiment), ``robustness``
(Monte Carlo distributions, tuning), ``pareto`` (the fronts of ``tune --pareto``).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from matplotlib.figure import Figure

from elevator_analysis.controllers.registry import by_name

__all__ = ["new_figure", "CONTROLLER_COLORS", "CONTROLLER_LABELS", "FIGURE_FORMATS",
           "figure_format", "save_figure"]

CONTROLLER_COLORS: Mapping[str, str] = by_name("colour", {"reference": "black"})
"""Matplotlib colour of each controller (the registry's ``colour``) and of the reference."""
CONTROLLER_LABELS: Mapping[str, str] = by_name("label", {"reference": "reference"})
"""Legend label of each controller (the registry's ``label``) and of the reference."""


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=(8.0, 4.5), **kwargs):
    """Create a figure and axes without touching pyplot's global state.

    Returns
    -------
    (Figure, Axes or ndarray of Axes)

    Examples
    --------
    >>> fig, ax = new_figure()
    >>> type(fig).__name__
    'Figure'
    """
    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(nrows, ncols, **kwargs)
    return fig, axes


FIGURE_FORMATS = {".png": "png", ".svg": "svg"}
"""File extensions :func:`save_figure` writes, and their formats."""


def figure_format(path) -> str:
    """The format of a figure file from its extension: ``"png"`` or ``"svg"``.

    Raises
    ------
    ValueError
        Any other extension (checked before any work, so a CLI can refuse it at once).

    Examples
    --------
    >>> figure_format("run.SVG")
    'svg'
    """
    ext = Path(path).suffix.lower()
    if ext not in FIGURE_FORMATS:
        raise ValueError(f"figure file {str(path)!r} must end in .png or .svg "
                         f"(got {ext or 'no extension'!r})")
    return FIGURE_FORMATS[ext]


def save_figure(fig: Figure, path, *, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` atomically as PNG or SVG, chosen by the extension.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (e.g. from a result's ``.plot()``).
    path : str or path-like
        Target file, ``*.png`` or ``*.svg``; parent directories are created.
    dpi : int
        Resolution of a PNG [dots per inch].

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        An extension other than .png or .svg.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> fig, ax = new_figure()
    >>> out = save_figure(fig, pathlib.Path(tempfile.mkdtemp()) / "f.svg")
    >>> out.read_text()[:5]
    '<?xml'
    """
    from elevator_analysis.io import atomic_path

    fmt = figure_format(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, bbox_inches="tight", **({"dpi": dpi} if fmt == "png" else {}))
    return Path(path)
