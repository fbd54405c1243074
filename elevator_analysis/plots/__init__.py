"""Figures of the toolkit, one module per domain. Every function returns a
:class:`matplotlib.figure.Figure` and never calls ``plt.show()``.

Modules: ``model`` (Bode, pole-zero, rope-resonance), ``profiles``, ``simulation`` (tracking,
errors, torques, MAE/RMSE bars), ``bounds`` (fixed-time experiment), ``robustness``
(Monte Carlo distributions, tuning), ``pareto`` (the fronts of ``tune --pareto``).
"""

from __future__ import annotations

from matplotlib.figure import Figure

__all__ = ["new_figure", "CONTROLLER_COLORS", "CONTROLLER_LABELS"]

CONTROLLER_COLORS = {"fosmc-obs": "tab:red", "fosmc": "tab:blue", "pismc": "tab:green",
                     "reference": "black"}
CONTROLLER_LABELS = {"fosmc-obs": "FOSMC + Obs", "fosmc": "FOSMC", "pismc": "PISMC",
                     "reference": "reference"}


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
