"""Figure of the Pareto fronts of ``tune --pareto`` (:mod:`elevator_analysis.robustness.pareto`).

Examples
--------
>>> fronts = {"controllers": {"fosmc": {"front": [
...     {"rmse": 1e-3, "torque_variation": 1e6, "held_out_rmse": 2e-3,
...      "held_out_torque_variation": 1.1e6}]}}}
>>> type(plot_fronts(fronts)).__name__
'Figure'
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from elevator_analysis.plots import CONTROLLER_COLORS, CONTROLLER_LABELS, new_figure

__all__ = ["plot_fronts"]


def plot_fronts(fronts: Mapping, *, budgets: Sequence[float] = (), title: str | None = None):
    """Rim-speed RMSE against torque total variation of every front, log-log.

    Each controller's held-out points (markers joined in order of effort) and its training
    front (thin line, the objectives the optimiser saw); vertical dotted lines mark the
    torque-variation ``budgets`` of the equal-effort comparison.

    Parameters
    ----------
    fronts : mapping
        The JSON contract of ``tune --pareto`` (``{"controllers": {name: {"front": [...]}}}``).
    budgets : sequence of float
        Torque-variation budgets [N·m] to mark.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = new_figure(figsize=(7.5, 5.0))
    for name, entry in fronts["controllers"].items():
        color = CONTROLLER_COLORS.get(name)
        label = CONTROLLER_LABELS.get(name, name)
        front = sorted(entry["front"], key=lambda p: p["torque_variation"])
        if not front:
            continue
        ax.plot([p["torque_variation"] for p in front], [p["rmse"] for p in front], "-",
                color=color, lw=0.8, alpha=0.5)
        held = sorted((p for p in front if p.get("held_out_rmse") is not None
                       and not p.get("held_out_diverged")),
                      key=lambda p: p["held_out_torque_variation"])
        ax.plot([p["held_out_torque_variation"] for p in held],
                [p["held_out_rmse"] for p in held], "o-", color=color, ms=3.5, lw=1.2,
                label=f"{label} (held out; thin: training)")
    for b in budgets:
        ax.axvline(b, color="0.4", ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("mean torque total variation [N·m]")
    ax.set_ylabel("mean rim-speed RMSE [m/s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return fig
