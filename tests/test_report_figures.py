"""Every figure of the quick report can be read: no legend on the data, every controller's
trace inside the visible range of its panel, tick labels that do not collide, a median that
shows on every box, and no sign-switching controller's chattering band sharing a panel with
the smooth controllers it would flatten.

The checks read the artists of the figures the report's builders returned (the same
objects ``build_report`` wrote), drawn with Agg, in display coordinates. ``compare --plot``
draws :meth:`ComparisonResult.plot` of all cases, checked on the report's own comparison.
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import Collection
from matplotlib.colors import to_rgba
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from elevator_analysis.plots import CONTROLLER_LABELS
from elevator_analysis.report.document import FigureBlock

CONTROLLERS = {k for k in CONTROLLER_LABELS if k != "reference"}
# the laws that switch with sgn and a switching gain sized on the whole disturbance: their
# torque chatters by thousands of N·m at the report's h (the observer-based laws switch only
# against the estimation error, the PI not at all)
SIGN_SWITCHING = {"fosmc", "pismc"}
PIXEL = 1.0        # display-coordinate slack: bounding boxes are rounded to whole pixels


def _draw(fig):
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    return fig


@pytest.fixture(scope="module")
def figures(quick_sections, quick_context) -> dict:
    out = {b.name: _draw(b.figure) for sec in quick_sections.values() for b in sec.blocks
           if isinstance(b, FigureBlock)}
    # what `elevator-analysis compare --plot` writes: every case side by side
    out["compare --plot"] = _draw(quick_context.cache["comparison"]["results"].plot())
    return out


def _controller(artist) -> str | None:
    gid = artist.get_gid() or ""
    name = gid.split(":")[0]
    return name if name in CONTROLLERS else None


def _artists(ax):
    return [a for a in (*ax.lines, *ax.collections, *ax.patches) if _controller(a)]


def _data_points(artist) -> np.ndarray:
    """The artist's points in data coordinates, shape (n, 2)."""
    if isinstance(artist, Line2D):
        xy = np.column_stack([np.asarray(artist.get_xdata(), float),
                              np.asarray(artist.get_ydata(), float)])
    elif isinstance(artist, Collection):
        offsets = np.asarray(artist.get_offsets(), float)
        paths = [p.vertices for p in artist.get_paths()]
        if len(offsets) > 1 or not paths:         # a scatter: its points are the offsets
            xy = offsets
        else:
            xy = np.concatenate(paths)
    elif isinstance(artist, Patch):
        xy = artist.get_path().transformed(artist.get_patch_transform()).vertices
    else:                                         # pragma: no cover - no other kind drawn
        raise TypeError(type(artist))
    return xy[np.isfinite(xy).all(axis=1)]


def _legends(fig):
    return [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]


def _overlap(a, b) -> float:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(w, 0.0) * max(h, 0.0) if w > PIXEL and h > PIXEL else 0.0


def test_the_report_has_the_figures_checked_here(figures):
    # the figure test is only as good as the figures it sees: every section's figures, the
    # two case figures of the quick report with all five controllers in them
    assert {"comparison_case1", "comparison_case4", "comparison_case4_boundary_layer",
            "comparison_car_vs_sheave", "comparison_fronts_weighing", "robustness_boxplots",
            "model_bode", "profiles_paper", "bounds_fixed_time"} <= set(figures)
    for name in ("comparison_case1", "comparison_case4", "compare --plot"):
        drawn = {_controller(a) for ax in figures[name].axes for a in _artists(ax)}
        assert drawn == CONTROLLERS, name


def test_no_legend_overlaps_the_data_region_of_any_axes(figures):
    renderer = None
    bad = []
    for name, fig in figures.items():
        renderer = fig.canvas.get_renderer()
        for leg in _legends(fig):
            box = leg.get_window_extent(renderer)
            for i, ax in enumerate(fig.axes):
                if _overlap(box, ax.get_window_extent(renderer)) > 0:
                    bad.append(f"{name}: legend over axes {i} ({ax.get_title()!r})")
    assert not bad, "\n".join(bad)
    assert sum(len(_legends(f)) for f in figures.values()) >= 15   # the check saw legends


def test_every_controller_trace_lies_within_the_visible_range_of_its_panel(figures):
    bad, checked = [], 0
    for name, fig in figures.items():
        for ax in fig.axes:
            (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
            slack_y = 1e-9 * (y1 - y0)          # round-off of the limits themselves
            for artist in _artists(ax):
                xy = _data_points(artist)
                if ax.get_yscale() == "log":
                    xy = xy[xy[:, 1] > 0]
                if ax.get_xscale() == "log":
                    xy = xy[xy[:, 0] > 0]
                if not xy.size:
                    continue
                checked += 1
                inside_x = (xy[:, 0] >= x0 - 1e-9 * (x1 - x0)) & (xy[:, 0] <= x1 + 1e-9 * (x1 - x0))
                if not inside_x.any():
                    bad.append(f"{name}: {artist.get_gid()} entirely outside x {x0, x1}")
                    continue
                y = xy[inside_x, 1]
                if y.min() < y0 - slack_y or y.max() > y1 + slack_y:
                    bad.append(f"{name} / {ax.get_title()!r}: {artist.get_gid()} spans "
                               f"[{y.min():.4g}, {y.max():.4g}], visible [{y0:.4g}, {y1:.4g}]")
    assert not bad, "\n".join(bad)
    assert checked > 100


def test_tick_labels_of_an_axis_never_overlap(figures):
    bad = []
    for name, fig in figures.items():
        renderer = fig.canvas.get_renderer()
        for ax in fig.axes:
            for which, labels in (("x", ax.get_xticklabels()), ("y", ax.get_yticklabels())):
                boxes = [t.get_window_extent(renderer) for t in labels
                         if t.get_visible() and t.get_text()]
                for i in range(len(boxes)):
                    for j in range(i + 1, len(boxes)):
                        if _overlap(boxes[i], boxes[j]) > 0:
                            bad.append(f"{name} / {ax.get_title()!r}: {which} tick labels "
                                       f"{labels[i].get_text()!r} and "
                                       f"{labels[j].get_text()!r}")
    assert not bad, "\n".join(bad)


def test_axis_labels_never_overlap_another_axes_labels(figures):
    bad = []
    for name, fig in figures.items():
        renderer = fig.canvas.get_renderer()
        boxes = []
        for i, ax in enumerate(fig.axes):
            for label in (ax.xaxis.label, ax.yaxis.label):
                if label.get_visible() and label.get_text():
                    boxes.append((i, label.get_text(), label.get_window_extent(renderer)))
        for a in range(len(boxes)):
            for b in range(a + 1, len(boxes)):
                if boxes[a][0] != boxes[b][0] and _overlap(boxes[a][2], boxes[b][2]) > 0:
                    bad.append(f"{name}: {boxes[a][1]!r} (axes {boxes[a][0]}) and "
                               f"{boxes[b][1]!r} (axes {boxes[b][0]})")
    assert not bad, "\n".join(bad)


def _luminance(rgba) -> float:
    def lin(c):
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
    r, g, b = (lin(c) for c in rgba[:3])
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def _on_white(rgba) -> tuple:
    a = rgba[3]
    return tuple(a * c + (1 - a) for c in rgba[:3]) + (1.0,)


def test_every_box_shows_its_median(figures):
    fig = figures["robustness_boxplots"]
    n = 0
    for ax in fig.axes:
        boxes = {a.get_gid(): a for a in ax.patches if _controller(a)}
        for line in ax.lines:
            gid = line.get_gid() or ""
            if not gid.endswith(":median"):
                continue
            box = boxes[gid.split(":")[0]]
            face = _on_white(to_rgba(box.get_facecolor()))
            med = to_rgba(line.get_color())
            hi, lo = sorted((_luminance(face), _luminance(med)), reverse=True)
            # WCAG's contrast ratio of a graphical object against its background: >= 3
            assert (hi + 0.05) / (lo + 0.05) >= 3.0, (ax.get_title(), gid)
            n += 1
    assert n == sum(len([a for a in ax.patches if _controller(a)]) for ax in fig.axes) > 0


def _has_reference(ax) -> bool:
    return any(line.get_label() == "reference" for line in ax.lines)


def test_sign_switching_controllers_get_panels_of_their_own(figures):
    """Where the chattering band of FOSMC and PISMC (sign switching, designed gains) meets
    the smooth controllers, the panel is split: no panel without a reference curve holds
    both kinds. The speed panels keep every controller (they all follow the reference)."""
    split = 0
    for name in ("comparison_case1", "comparison_case4", "comparison_car_vs_sheave",
                 "compare --plot"):
        for ax in figures[name].axes:
            drawn = {_controller(a) for a in _artists(ax)}
            if _has_reference(ax) or not drawn:
                continue
            assert drawn <= SIGN_SWITCHING or not drawn & SIGN_SWITCHING, \
                f"{name} / {ax.get_title()!r} mixes {sorted(drawn)}"
            split += drawn <= SIGN_SWITCHING
    assert split >= 6
    # with a boundary layer nobody chatters: the five share every panel
    for ax in figures["comparison_case4_boundary_layer"].axes:
        assert {_controller(a) for a in _artists(ax)} == CONTROLLERS, ax.get_title()


def test_a_chattering_run_is_a_translucent_band_under_the_smooth_lines(figures):
    for name in ("comparison_case1", "comparison_case4"):
        speed = figures[name].axes[0]
        assert _has_reference(speed)
        bands = {a.get_gid().split(":")[0]: a for a in speed.collections
                 if (a.get_gid() or "").endswith(":band")}
        assert set(bands) >= SIGN_SWITCHING
        lines = [a for a in speed.lines if _controller(a) and ":" not in a.get_gid()]
        assert lines
        for band in bands.values():
            assert band.get_alpha() < 0.5
            assert all(line.get_zorder() > band.get_zorder() for line in lines)
