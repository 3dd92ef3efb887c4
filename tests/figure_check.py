"""Overlap checks on a drawn matplotlib Figure, from the bounding boxes matplotlib reports (display pixels).

`problems(fig)` lists, one line each: a legend over data (a line's drawn path, a marker or a scatter point of
any axes the legend covers), a text over another text, a text placed in an axes over a data marker, and an
artist reaching outside the figure. A figure that passes reads as drawn: nothing hidden, nothing cut.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection
from matplotlib.lines import Line2D
from matplotlib.text import Text

SLACK = 1.0  # px: boxes that overlap by less than this touch, they do not overlap
SAMPLES = 400  # points per line segment set when sampling a drawn line


def _shrunk(box, by=SLACK):
    return box.x0 + by, box.y0 + by, box.x1 - by, box.y1 - by


def _inside(points: np.ndarray, box) -> np.ndarray:
    x0, y0, x1, y1 = _shrunk(box)
    return (points[:, 0] > x0) & (points[:, 0] < x1) & (points[:, 1] > y0) & (points[:, 1] < y1)


def _overlap(a, b) -> bool:
    ax0, ay0, ax1, ay1 = _shrunk(a)
    bx0, by0, bx1, by1 = _shrunk(b)
    return ax0 < bx1 and bx0 < ax1 and ay0 < by1 and by0 < ay1


def _texts(fig) -> list[Text]:
    """The visible, non-empty texts that the last draw drew (tick labels only of ticks in view)."""
    ticks, drawn = set(), set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for tick in axis.majorTicks + axis.minorTicks:
                ticks.update((id(tick.label1), id(tick.label2)))
            for tick in axis._update_ticks():  # the ticks matplotlib draws: those within the view
                drawn.update((id(tick.label1), id(tick.label2)))
    return [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip() and
            (id(t) not in ticks or id(t) in drawn)]


def _name(t: Text) -> str:
    return repr(t.get_text()[:40])


def _line_points(line: Line2D, ax) -> tuple[np.ndarray, np.ndarray]:
    """(points along the drawn path, marker points) of a line in display pixels, within its axes."""
    xy = np.column_stack([np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float)])
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if not len(xy):
        return np.zeros((0, 2)), np.zeros((0, 2))
    pts = line.get_transform().transform(xy)
    markers = pts if line.get_marker() not in (None, "", " ", "None", "none") else np.zeros((0, 2))
    path = np.zeros((0, 2))
    if line.get_linestyle() not in ("None", "", " ", "none") and len(pts) > 1:
        length = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        if length[-1] > 0:
            s = np.linspace(0, length[-1], SAMPLES)
            path = np.column_stack([np.interp(s, length, pts[:, 0]), np.interp(s, length, pts[:, 1])])
    box = ax.bbox
    keep = lambda p: p[_inside(p, box)] if len(p) else p  # noqa: E731
    return keep(path), keep(markers)


def _data(ax) -> tuple[np.ndarray, np.ndarray]:
    """(all drawn data points, marker points) of an axes in display pixels."""
    paths, markers = [np.zeros((0, 2))], [np.zeros((0, 2))]
    for line in ax.get_lines():
        if line.get_visible():
            p, m = _line_points(line, ax)
            paths.append(p)
            markers.append(m)
    for c in ax.collections:
        if isinstance(c, PathCollection) and c.get_visible() and len(c.get_offsets()):
            pts = c.get_offset_transform().transform(np.asarray(c.get_offsets(), dtype=float))
            markers.append(pts[_inside(pts, ax.bbox)])
    markers = np.concatenate(markers)
    return np.concatenate(paths + [markers]), markers


def problems(fig) -> list[str]:
    """Overlaps and cut artists of `fig` (drawn here), one line each; empty if the figure is clean."""
    if not hasattr(fig.canvas, "get_renderer"):  # a figure closed by pyplot: draw it with Agg
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    out = []
    data = {ax: _data(ax) for ax in fig.axes}
    legends = [(lg, [lg.axes]) for ax in fig.axes if (lg := ax.get_legend()) is not None and lg.get_visible()]
    legends += [(lg, fig.axes) for lg in fig.legends if lg.get_visible()]
    for legend, axes in legends:
        box = legend.get_window_extent(renderer)
        for ax in axes:
            hit = _inside(data[ax][0], box)
            if hit.any():
                out.append(f"legend over data: {int(hit.sum())} points of the axes {ax.get_title()[:30]!r} or "
                           f"{ax.get_ylabel()[:30]!r} under the legend")
    texts = _texts(fig)
    boxes = [t.get_window_extent(renderer) for t in texts]
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            if _overlap(boxes[i], boxes[j]):
                out.append(f"text over text: {_name(texts[i])} and {_name(texts[j])}")
    for ax in fig.axes:
        for t in ax.texts:
            if t.get_visible() and t.get_text().strip():
                hit = _inside(data[ax][1], t.get_window_extent(renderer))
                if hit.any():
                    out.append(f"text over markers: {_name(t)} covers {int(hit.sum())} markers")
    figure = fig.bbox
    for t, box in zip(texts, boxes, strict=True):
        if box.x0 < figure.x0 - SLACK or box.y0 < figure.y0 - SLACK or box.x1 > figure.x1 + SLACK or \
                box.y1 > figure.y1 + SLACK:
            out.append(f"outside the figure: text {_name(t)}")
    for legend, _ in legends:
        box = legend.get_window_extent(renderer)
        if box.x0 < figure.x0 - SLACK or box.x1 > figure.x1 + SLACK or box.y0 < figure.y0 - SLACK or \
                box.y1 > figure.y1 + SLACK:
            out.append("outside the figure: a legend")
    return out

