"""Figures of the toolkit, one module per domain. Every function returns a
:class:`matplotlib.figure.Figure` and never calls ``plt.show()``.

Modules: ``model`` (Bode, pole-zero, rope-resonance), ``profiles``, ``simulation`` (tracking,
errors, torques, MAE/RMSE bars), ``bounds`` (fixed-time experiment), ``robustness``
(Monte Carlo distributions, tuning), ``pareto`` (the fronts of ``tune --pareto``).
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

__all__ = ["new_figure", "legend_outside", "CONTROLLER_COLORS", "CONTROLLER_LABELS",
           "FIGURE_FORMATS", "figure_format", "save_figure"]

CONTROLLER_COLORS = {"fosmc-obs": "tab:red", "fosmc": "tab:blue", "pismc": "tab:green",
                     "pismc-obs": "tab:purple", "pi": "tab:orange", "reference": "black"}
CONTROLLER_LABELS = {"fosmc-obs": "FOSMC + Obs", "fosmc": "FOSMC", "pismc": "PISMC",
                     "pismc-obs": "PISMC + Obs", "pi": "PI", "reference": "reference"}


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


def legend_outside(fig: Figure, axes=None, *, where: str = "lower center",
                   ncols: int | None = None, fontsize: float = 8, handles=None, labels=None,
                   **kwargs):
    """One legend for the figure, outside every axes, so that it never hides data.

    The entries of ``axes`` (all axes of ``fig`` by default) are gathered in drawing order,
    one per label; the figure's constrained layout shrinks the axes to make room.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure made by :func:`new_figure` (constrained layout).
    axes : sequence of Axes, optional
        Axes whose labelled artists go into the legend.
    where : str
        Side and alignment, as in matplotlib's ``loc="outside ..."``: ``"lower center"``
        (below the axes), ``"right upper"`` (right of them), ``"upper center"`` ...
    ncols : int, optional
        Columns of entries (default: up to 3 below or above the axes, 1 beside them).
    fontsize : float
        Font size of the entries [pt].
    handles, labels : list, optional
        The entries, instead of those gathered from ``axes``.
    **kwargs
        Passed to :meth:`matplotlib.figure.Figure.legend` (``title``, ...).

    Returns
    -------
    matplotlib.legend.Legend or None
        None when no artist has a label.

    Examples
    --------
    >>> fig, ax = new_figure()
    >>> _ = ax.plot([0, 1], [0, 1], label="a")
    >>> legend_outside(fig).get_texts()[0].get_text()
    'a'
    """
    if handles is None:
        handles, labels = _entries(fig.axes if axes is None else axes)
    if not handles:
        return None
    if ncols is None:
        ncols = 1 if where.startswith(("right", "left")) else min(len(labels), 3)
    return fig.legend(handles, labels, loc=f"outside {where}", ncols=ncols,
                      fontsize=fontsize, frameon=False, **kwargs)


def _entries(axes) -> tuple[list, list]:
    """The labelled artists of ``axes``, one per label, in drawing order."""
    handles, labels = [], []
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    return handles, labels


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
