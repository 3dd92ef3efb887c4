"""Where the figures of `plot` put their legends and notes (outside the data) and their panels.

A legend goes below the axes when its figure holds that axes alone (the figure grows by the legend's rows, so
the axes keep their size), else to the right of the axes; its columns are as many as fit the figure's width.
A plain grid of panels is placed by `grid_layout` (constrained layout's placement from one measurement).
"""

from __future__ import annotations

import math

CHAR_IN = 7 * 0.55 / 72  # in, the width of a character of the 7 pt legend text (about)
ROW_IN = 7 * 1.45 / 72  # in, the height of one legend row
SWATCH_CHARS = 5  # the handle and the gaps, in characters


def columns(labels, width_in: float, most: int = 3) -> int:
    """How many legend columns of `labels` fit `width_in` inches."""
    longest = max((len(str(t)) for t in labels), default=1) + SWATCH_CHARS
    return max(1, min(most, len(labels), int(width_in / (longest * CHAR_IN))))


def legend_outside(ax, title: str | None = None, handles=None, labels=None, most: int = 3, below: bool = False):
    """A legend of `ax` outside its data: below the axes when the figure has no other axes (or `below`: under
    all of them), else on its right."""
    fig = ax.figure
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    alone = [a for a in fig.axes if a is not ax and not _is_colorbar(a)] == []
    if not (below or alone) or fig.get_layout_engine() is None:
        return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                         frameon=False, title=title)
    width, height = fig.get_size_inches()
    ncols = columns(labels, width, most)
    rows = math.ceil(len(labels) / ncols) + (1 if title else 0)
    fig.set_figheight(height + rows * ROW_IN + 0.1)
    return fig.legend(handles, labels, loc="outside lower center", ncols=ncols, frameon=False, title=title)


def _is_colorbar(ax) -> bool:
    return hasattr(ax, "_colorbar") or ax.get_label() == "<colorbar>"


PAD_IN = 3 / 72  # in, the space around every axes' decorations and at the figure's edges (constrained layout's)


def grid_layout(fig) -> bool:
    """Place the axes of `fig` when they are one grid of single-cell subplots (legends of the figure below them,
    no colorbars, no texts of the figure), as constrained layout would but measuring each axes' decorations
    (tick labels, axis labels, title) once instead of twice: each column's and row's margins are the largest of
    its axes', `PAD_IN` around each and at the edges, the legends below the bottom row. Measured once more only
    if the new sizes changed an axis's ticks. False for any other figure, or where the decorations leave the
    panels no room (for constrained layout to place)."""
    axes = fig.axes
    specs = [ax.get_subplotspec() for ax in axes]
    # not: axes off the one grid (a colorbar's), texts of the figure (a suptitle's too), subfigures, legends
    # other than "outside lower …" (matplotlib's attribute; where a version lacks it, constrained layout)
    if not axes or any(s is None for s in specs) or len({id(s.get_gridspec()) for s in specs}) != 1 or \
            fig.texts or fig.subfigs or any(getattr(lg, "_outside_loc", None) != "lower" for lg in fig.legends):
        return False
    rows, cols = specs[0].get_gridspec().get_geometry()
    cells = [(s.rowspan, s.colspan) for s in specs]
    if any(len(r) != 1 or len(c) != 1 for r, c in cells):
        return False
    renderer = fig.canvas.get_renderer()
    for _ in range(2):
        ticks = _ticks(axes)
        if not _place(fig, axes, [(r.start, c.start) for r, c in cells], rows, cols, renderer):
            return False
        if _ticks(axes) == ticks:
            break
    return True


def _ticks(axes) -> list:
    for ax in axes:
        ax.apply_aspect()
    return [(tuple(ax.xaxis.get_majorticklocs()), tuple(ax.yaxis.get_majorticklocs())) for ax in axes]


def _place(fig, axes, cells, rows: int, cols: int, renderer) -> bool:
    """One measurement of every axes' decorations (px), then positions from the largest margins; False where
    the decorations leave no room for the axes."""
    width, height = fig.bbox.width, fig.bbox.height
    pad = PAD_IN * fig.dpi
    left, right, bottom, top = [0.0] * cols, [0.0] * cols, [0.0] * rows, [0.0] * rows
    for ax, (i, j) in zip(axes, cells, strict=True):
        box, tight = ax.get_window_extent(renderer), ax.get_tightbbox(renderer, for_layout_only=True)
        left[j], right[j] = max(left[j], box.x0 - tight.x0), max(right[j], tight.x1 - box.x1)
        top[i], bottom[i] = max(top[i], tight.y1 - box.y1), max(bottom[i], box.y0 - tight.y0)
    below = max((lg.get_window_extent(renderer).height + 2 * pad for lg in fig.legends), default=0.0)
    w = (width - sum(left) - sum(right) - 2 * pad * cols) / cols
    h = (height - below - sum(top) - sum(bottom) - 2 * pad * rows) / rows
    if w <= 0 or h <= 0:
        return False
    for ax, (i, j) in zip(axes, cells, strict=True):
        x0 = sum(left[:j + 1]) + sum(right[:j]) + pad * (2 * j + 1) + w * j
        y1 = height - sum(top[:i + 1]) - sum(bottom[:i]) - pad * (2 * i + 1) - h * i
        ax.set_position([x0 / width, (y1 - h) / height, w / width, h / height])
    return True
