"""Figures of the toolkit: ``elevator_analysis.plots`` (``ea.plots``), one module per domain.

Every figure function returns a :class:`matplotlib.figure.Figure`, draws without pyplot and
never calls ``plt.show()``. A result's ``.plot()`` calls the function listed here that the
report uses for the same figure, so ``result.plot()`` and ``ea.plots.<function>(result)``
draw the same thing. Functions that take ``ax=`` draw into Axes you give (one Axes for a
one-panel figure, as many as it has panels otherwise; see :func:`figure_axes`) and return
their figure.

By domain (the names of :data:`__all__`):

- ``model``: :func:`plot_bode_comparison`
  (:class:`~elevator_analysis.model.analysis.FrequencyComparison`),
  :func:`plot_pole_zero_map` (:class:`~elevator_analysis.model.analysis.PoleZeroData`),
  :func:`plot_rope_resonance_map` (:class:`~elevator_analysis.model.analysis.RopeResonanceMap`),
  :func:`plot_mode_shapes` (:class:`~elevator_analysis.model.analysis.ModalTable`),
  :func:`plot_resonance_pair` (:class:`~elevator_analysis.model.analysis.ResonancePair`),
  :func:`plot_bandwidth_limit` (:class:`~elevator_analysis.model.analysis.BandwidthLimit`);
- ``profiles``: :func:`plot_profiles` (:class:`~elevator_analysis.profiles.reference.Profile`),
  :func:`plot_flexible_optimum` (:class:`~elevator_analysis.profiles.flexible.FlexibleOptimum`),
  :func:`plot_ride_quality` (:class:`~elevator_analysis.profiles.ride.RideQuality`),
  :func:`plot_flexible_comparison`, :func:`plot_pareto`, :data:`QUANTITIES`;
- ``simulation``: :func:`plot_runs` (``SimulationResult``, ``BatchResult``),
  :func:`plot_cases` and :func:`plot_case` (``ComparisonResult``), :func:`plot_error_bars`,
  :func:`plot_reductions`, :func:`plot_disturbance_estimate`, :func:`plot_car_vs_sheave`,
  :func:`envelope`, :data:`PANELS`;
- ``bounds``: :func:`plot_convergence_times` (``FixedTimeResult``),
  :func:`plot_observer_times`, :func:`plot_physical_times`, :func:`plot_loop_margins`
  (``LoopMargins``);
- ``robustness``: :func:`box_plots` and :func:`ecdf_plot` (``SweepResult``),
  :func:`sensitivity_plot`, :func:`tuning_plot`, :func:`before_after_ecdf`,
  :data:`METRIC_LABELS`;
- ``pareto``: :func:`plot_fronts` (``Fronts``);
- ``identification``: :func:`identification_figure` (``Identification``),
  :func:`frequency_identification_figure` (``FrequencyIdentification``);
- helpers: :func:`new_figure`, :func:`figure_axes`, :func:`legend_outside`, :func:`save_figure`,
  :func:`figure_format`, :data:`FIGURE_FORMATS`, :data:`CONTROLLER_COLORS`,
  :data:`CONTROLLER_LABELS`.

The domain modules are imported on first use of one of their names (``import
elevator_analysis.plots`` loads only matplotlib's figure and axes).

Examples
--------
>>> import elevator_analysis as ea
>>> rmap = ea.rope_resonance_map(payloads=[0.0])
>>> len(ea.plots.plot_rope_resonance_map(rmap).axes), len(rmap.plot().axes)
(3, 3)
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from elevator_analysis._lazy import lazy_exports
from elevator_analysis.controllers.registry import by_name

_HELPERS = ["new_figure", "figure_axes", "legend_outside", "CONTROLLER_COLORS",
            "CONTROLLER_LABELS", "FIGURE_FORMATS", "figure_format", "save_figure"]

_EXPORTS = {
    **dict.fromkeys(["plot_bode_comparison", "plot_pole_zero_map", "plot_rope_resonance_map",
                     "plot_mode_shapes", "plot_resonance_pair", "plot_bandwidth_limit"],
                    "model"),
    **dict.fromkeys(["QUANTITIES", "plot_profiles", "plot_flexible_comparison", "plot_pareto",
                     "plot_flexible_optimum", "plot_ride_quality"], "profiles"),
    **dict.fromkeys(["plot_runs", "PANELS", "plot_case", "plot_cases", "plot_error_bars",
                     "plot_reductions", "plot_disturbance_estimate", "plot_car_vs_sheave",
                     "envelope", "band", "switches", "BAND_SAMPLES", "BAND_FRACTION",
                     "SWITCHING_RATIO"], "simulation"),
    **dict.fromkeys(["plot_convergence_times", "plot_observer_times", "plot_physical_times",
                     "plot_loop_margins"], "bounds"),
    **dict.fromkeys(["METRIC_LABELS", "box_plots", "ecdf_plot", "sensitivity_plot",
                     "tuning_plot", "before_after_ecdf"], "robustness"),
    "plot_fronts": "pareto",
    **dict.fromkeys(["identification_figure", "frequency_identification_figure"],
                    "identification"),
}
"""Each figure function (and constant) of a domain module, and the module it lives in."""

__all__ = _HELPERS + list(_EXPORTS)

CONTROLLER_COLORS: Mapping[str, str] = by_name("colour", {"reference": "black"})
"""Matplotlib colour of each controller (the registry's ``colour``) and of the reference."""
CONTROLLER_LABELS: Mapping[str, str] = by_name("label", {"reference": "reference"})
"""Legend label of each controller (the registry's ``label``) and of the reference."""


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=(8.0, 4.5), **kwargs):
    """Create a figure and axes without touching pyplot's global state.

    Parameters
    ----------
    nrows, ncols : int
        The grid of panels.
    figsize : tuple of float
        Width and height [inch].
    **kwargs
        Passed on to :meth:`matplotlib.figure.Figure.subplots` (``sharex``, ``squeeze``,
        ``width_ratios``, ...).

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


def figure_axes(ax=None, nrows: int = 1, ncols: int = 1, *, name: str = "this figure",
                figsize=(8.0, 4.5), **kwargs):
    """The figure and axes a figure function draws on: new ones, or the Axes it was given.

    Parameters
    ----------
    ax : matplotlib.axes.Axes or sequence of Axes, optional
        Where to draw: ``None`` for a new figure (:func:`new_figure`), else one Axes for a
        one-panel figure, or exactly ``nrows * ncols`` Axes of one figure (e.g.
        ``fig.subplots(nrows, ncols)``), used row by row.
    nrows, ncols : int
        The panels of the figure.
    name : str
        The figure's name in the error message (e.g. ``"FrequencyComparison.plot"``).
    figsize : tuple of float
        Size of a new figure [inch].
    **kwargs
        Passed on to :func:`new_figure` for a new figure (``sharex``, ``squeeze``,
        ``width_ratios``, ...); given Axes are used as they are.

    Returns
    -------
    (Figure, Axes or ndarray of Axes)
        As :meth:`matplotlib.figure.Figure.subplots` returns them (``squeeze`` applies).

    Raises
    ------
    ValueError
        ``ax`` is not one Axes per panel, or its Axes belong to different figures.

    Examples
    --------
    >>> fig, ax = new_figure()
    >>> figure_axes(ax)[0] is fig
    True
    >>> try:
    ...     figure_axes(ax, 1, 2, name="a two-panel figure")
    ... except ValueError as exc:
    ...     print(str(exc)[:47])
    a two-panel figure draws 2 panels (1 × 2): pass
    """
    if ax is None:
        return new_figure(nrows, ncols, figsize=figsize, **kwargs)
    n = nrows * ncols
    flat = np.empty(1, dtype=object)
    if isinstance(ax, Axes):
        flat[0] = ax
    else:
        flat = np.array(list(np.asarray(ax, dtype=object).ravel()), dtype=object)
    bad = [a for a in flat if not isinstance(a, Axes)]
    if bad or flat.size != n:
        want = "one matplotlib Axes" if n == 1 else \
            f"{n} Axes of one figure (e.g. fig.subplots({nrows}, {ncols}))"
        got = f"a {type(bad[0]).__name__}" if bad else f"{flat.size} Axes"
        raise ValueError(f"{name} draws {n} panel{'s' if n > 1 else ''} ({nrows} × {ncols}): "
                         f"pass ax=None or {want}, got {got}")
    fig = flat[0].figure
    if any(a.figure is not fig for a in flat):
        raise ValueError(f"{name}: the {n} Axes given must belong to one figure")
    if not kwargs.get("squeeze", True):
        return fig, flat.reshape(nrows, ncols)
    if n == 1:
        return fig, flat[0]
    return fig, (flat if nrows == 1 or ncols == 1 else flat.reshape(nrows, ncols))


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


def _one_axes_legend(fig: Figure, a, given) -> None:
    """The legend of a one-Axes figure function: below the axes, outside them, on a figure
    of its own (``given`` is None); inside ``a`` when drawn into an Axes the caller gave
    (whose figure may hold other panels)."""
    if given is None:
        legend_outside(fig, [a], ncols=2)
    else:
        a.legend(fontsize=8)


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

    Parameters
    ----------
    path : str or path-like
        The figure file's name.

    Returns
    -------
    str
        ``"png"`` or ``"svg"``.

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


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
