"""Where the figures of `plot` put their legends and notes: outside the data.

A legend goes below the axes when its figure holds that axes alone (the figure grows by the legend's rows, so
the axes keep their size), else to the right of the axes; its columns are as many as fit the figure's width.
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
