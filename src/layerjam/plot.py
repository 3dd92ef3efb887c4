"""Figures of one or more results (matplotlib, imported only when a figure is drawn).

Each `plot_*` function draws on a given Axes (or a new figure) and returns the Axes; `result_figures` and
`comparison_figures` write the standard set of a run or a comparison in PNG, SVG or PDF. The style reads at
the width of a journal column (figures 3.5 in wide per panel column, 8 pt text). Curves are drawn through the
solved steps; near slip onsets those steps are as fine as the model's own step control makes them (cljm: at most
`max_step` of the path, 2 % by default, and every requested level is a solved step).
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .files import slug
from .levels import applied_load, shape_steps
from .plot_layout import columns, grid_layout, legend_outside
from .schedule import at_level
from .states import STATE_NAMES

if TYPE_CHECKING:
    from .result import Result

FORMATS = ("png", "svg", "pdf")
COLUMN = 3.5  # in, one journal column
STYLE = {"font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "xtick.labelsize": 7, "ytick.labelsize": 7,
         "legend.fontsize": 7, "lines.linewidth": 1.2, "axes.linewidth": 0.6, "grid.linewidth": 0.4,
         "xtick.major.width": 0.6, "ytick.major.width": 0.6, "savefig.bbox": "tight", "savefig.pad_inches": 0.03}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


_BARE = contextvars.ContextVar("bare_figures", default=False)


@contextlib.contextmanager
def bare_figures():
    """New figures drawn inside are plain `Figure`s on an Agg canvas, unknown to pyplot (which is not imported):
    for figures that are only written to files. Outside, new figures are pyplot's (shown by `plt.show()` and
    in notebooks)."""
    token = _BARE.set(True)
    try:
        yield
    finally:
        _BARE.reset(token)


def new_figure(figsize, layout="constrained"):
    """A new figure of `figsize` (in), pyplot's or a bare one (`bare_figures`)."""
    if not _BARE.get():
        return _pyplot().figure(figsize=figsize, layout=layout)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _styled(function):
    """Draw inside the column-width style."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context(STYLE):
            return function(*args, **kwargs)
    return wrapper


def _axes(ax, size=(COLUMN, 2.6)):
    if ax is None:
        ax = new_figure(size).subplots()
    return ax


def _axis_label(result: Result) -> str:
    name, _, unit = applied_load(result.problem)
    return name if unit == "-" else f"{name} ({unit})"


def name_of(result: Result) -> str:
    """The legend's name of a result (the finite-n variant with its number of layers)."""
    name = result.label or result.model
    if name.startswith("finite-n") and "(layers" not in name:
        return name.replace("finite-n", f"finite-n (layers = {result.problem.beam.layers})", 1)
    return name


def onsets(result: Result) -> tuple[tuple[float, float] | None, tuple[float, float] | None]:
    """(deflection mm, load) of the first-slip and full-slip onsets on the first branch: at `result.first_slip`
    and `result.full_slip` (the numbers printed and written, layerjam.verdict), on the drawn polyline of solved
    steps; None where the branch does not reach them."""
    end = result.branches()[0][1]
    load, deflection = np.abs(result.load[:end + 1]), result.deflection[:end + 1]
    scale = applied_load(result.problem)[1] / max(float(np.hypot(*result.problem.total_load)), 1e-300)
    points = []
    for value in (result.first_slip, result.full_slip):
        inside = math.isfinite(value) and value != 0 and load.size > 1 and abs(value) <= load.max() * (1 + 1e-9)
        k = int(np.searchsorted(load, abs(value) * (1 - 1e-9))) if inside else 0
        if not inside or k == 0 or k >= load.size:
            points.append(None)
            continue
        w = (abs(value) - load[k - 1]) / (load[k] - load[k - 1]) if load[k] > load[k - 1] else 1.0
        d = deflection[k - 1] + w * (deflection[k] - deflection[k - 1])
        points.append((float(d), math.copysign(abs(value), result.load[k]) * scale))
    return points[0], points[1]


@_styled
def plot_curve(results: list[Result] | Result, ax=None, reference=None, deflection_limit=None):
    """Load (N; N·mm for a tip moment alone) against the deflection at the load point (mm), the first-slip
    (○) and full-slip (◆) onsets marked; `reference`: [(label, deflection, load)] drawn as points;
    `deflection_limit` (mm) cuts the axis, e.g. where small-deflection answers stop meaning much; on a new
    figure whose `deflection_limit` is past `ZOOM` times the deflections of the slip onsets, a second panel
    shows the first part (up to `ZOOM_MARGIN` times the largest onset deflection). Returns the (first) Axes."""
    listed = _listed(results)
    informative = _informative(listed)
    zoomed = ax is None and None not in (informative, deflection_limit) and deflection_limit > ZOOM * informative
    if zoomed:
        ax, zoom = new_figure((COLUMN, 4.4)).subplots(2, 1)
    ax = _axes(ax)
    for target in (ax, zoom) if zoomed else (ax,):
        _draw_curves(target, listed, reference)
        target.set_xlabel("deflection at the load point (mm)")
        target.set_ylabel(_axis_label(listed[0]))
        target.grid(alpha=0.3)
    if deflection_limit is not None:
        lowest = min(float(np.min(r.deflection)) for r in listed)
        ax.set_xlim(min(0.0, lowest), deflection_limit)
    if zoomed:
        _zoom(zoom, listed, informative)
        zoom.set_title(f"the first {informative:.3g} mm", fontsize=7)
    ax.plot([], [], "o", color="0.4", ms=4, mfc="white", label="first slip")
    ax.plot([], [], "D", color="0.4", ms=4, mfc="white", label="full slip onset")
    legend_outside(ax, most=2, below=zoomed)
    return ax


ZOOM, ZOOM_MARGIN = 4.0, 2.5


def _draw_curves(ax, listed, reference) -> None:
    for k, r in enumerate(listed):
        load = r.load_factor * applied_load(r.problem)[1]
        ax.plot(r.deflection, load, label=name_of(r), color=f"C{k}", linestyle=STYLES[k % len(STYLES)])
        for point, marker in zip(onsets(r), ("o", "D"), strict=True):
            if point is not None:
                ax.plot(*point, marker, color=f"C{k}", ms=4, mfc="white", mew=1.0)
    for label, d, f in reference or []:
        ax.plot(d, f, "k.", ms=3, label=label)
    first = listed[0]
    if first.problem.support.cantilevered and first.problem.point_loads and not first.problem.loads.points:
        for value, name in ((first.q_slip, "$Q_{slip}$"), (first.q_max, "$Q_{max}$")):  # Q = P for a tip load
            if np.isfinite(value):  # labelled at the right end, away from the onset markers near the start
                ax.axhline(value, color="0.6", lw=0.6, ls=":")
                ax.annotate(name, (1, value), xycoords=("axes fraction", "data"), textcoords="offset points",
                            xytext=(-2, 2), ha="right", fontsize=7, color="0.4")


def _informative(listed) -> float | None:
    """ZOOM_MARGIN × the largest deflection (mm) at a slip onset of `listed`, None without onsets."""
    at = [abs(point[0]) for r in listed for point in onsets(r) if point is not None]
    at = [a for a in at if a > 0]
    return ZOOM_MARGIN * max(at) if at else None


def _zoom(ax, listed, width: float) -> None:
    """Limits of the zoom panel: deflections 0 … `width` mm and the loads reached there."""
    loads = [r.load_factor[np.abs(r.deflection) <= width] * applied_load(r.problem)[1] for r in listed]
    top = max((float(np.max(np.abs(v))) for v in loads if v.size), default=1.0)
    lowest = min((float(np.min(v)) for v in loads if v.size), default=0.0)
    ax.set_xlim(min(0.0, min(float(np.min(r.deflection)) for r in listed)), width)
    ax.set_ylim(min(0.0, lowest) - 0.03 * top, 1.05 * top)


STYLES = ["-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1))]


@_styled
def plot_shapes(result: Result, ax=None, count: int = 5):
    """Deformed centre lines (mm) at solved steps on round loads (requested with `shape_levels`), else at the
    nearest solved steps, labelled with their own loads; the supports (▲, on the unloaded shape) and loading points
    (▼, on the shape at the largest load drawn) of a bending test marked. A small-geometry shape deflected beyond
    L/2 is not drawn (its legend says how many)."""
    ax = _axes(ax)
    if "x" not in result.fields:
        ax.text(0.5, 0.5, f"{name_of(result)}: no shape recorded", ha="center", transform=ax.transAxes)
        return ax
    name, magnitude, unit = applied_load(result.problem)
    load = np.abs(result.load_factor) * magnitude
    steps = shape_steps(result, count)
    shown = [k for k in steps if plausible(result, k)]
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    for i, k in enumerate(shown):
        ax.plot(result.fields["x"][k], result.fields["y"][k], color=cmap(i / max(len(shown) - 1, 1)),
                label=f"{load[k]:.3g} {unit}")
    if shown:
        _supports(ax, result, shown[0], shown[-1])
    if len(shown) < len(steps):
        ax.plot([], [], " ", label=f"{len(steps) - len(shown)} beyond L/2 not drawn\n(small geometry)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(_wrapped(f"deformed shapes, {name_of(result)}"))
    legend_outside(ax, title=name)
    ax.grid(alpha=0.3)
    return ax


def plausible(result: Result, step: int) -> bool:
    """Whether the shape at `step` can be drawn as real: large geometry, or deflections within L/2."""
    if ((result.info.get("options") or {}).get("geometry")) == "large":
        return True
    y = np.asarray(result.fields["y"][step], dtype=float)
    return float(np.nanmax(np.abs(y))) <= result.problem.beam.length / 2


def _supports(ax, result: Result, unloaded: int, loaded: int) -> None:
    """▲ at the supports on the shape of step `unloaded` (they stay where they are) and ▼ at the loading points on
    the shape of step `loaded` (they travel with the stack), of a bending test: at the material points of the
    supports and loads, or at the contact points where the model records them (rollers and noses in large
    geometry, extras `contact_s` and `nose_s`)."""
    problem = result.problem
    if problem.support.cantilevered:
        return
    s = np.asarray(result.s, dtype=float)

    def mark(points, step, *style, **kwargs):
        x, y = result.fields["x"][step], result.fields["y"][step]
        ax.plot(np.interp(points, s, x), np.interp(points, s, y), *style, ms=5, ls="none", **kwargs)

    rollers = result.extras.get("contact_s")
    mark(rollers[unloaded] if rollers is not None else problem.support.ends(problem.beam), unloaded, "^", color="k",
         label="support")
    noses = result.extras.get("nose_s")
    at = noses[loaded] if noses is not None else [p.at for p in problem.support.point_loads(problem.beam,
                                                                                             problem.loads)]
    if len(at):
        mark(at, loaded, "v", color="C3", label="loading point")


@_styled
def plot_state_map(result: Result, ax=None):
    """Section state over arc length s (mm) and load."""
    ax = _axes(ax)
    if "state" not in result.fields:
        ax.text(0.5, 0.5, f"{name_of(result)}: no section states", ha="center", transform=ax.transAxes)
        return ax
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap(["#9ecae1", "#fdae6b", "#e6550d"])
    monotonic = result.problem.is_monotonic
    rows = result.load_factor * applied_load(result.problem)[1] if monotonic else np.arange(result.steps)
    mesh = ax.pcolormesh(result.s, rows, result.fields["state"], cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest",
                         rasterized=True)
    bar = ax.figure.colorbar(mesh, ax=ax, ticks=list(STATE_NAMES))
    bar.ax.set_yticklabels(list(STATE_NAMES.values()))
    ax.set_xlabel("arc length s (mm)")
    ax.set_ylabel(_axis_label(result) if monotonic else "solved step along the load path")
    ax.set_title(_wrapped(f"section state, {name_of(result)}"))
    return ax


@_styled
def plot_profiles(results: list[Result] | Result, quantity: str = "tau", load_factors=None):
    """τ or σ (MPa) against y (mm): one panel per station (columns) and load level (rows), every result as a
    line, ±μp dotted on shear profiles; the first pass of each load level is drawn. Returns the figure."""
    from matplotlib.ticker import MaxNLocator

    results = _listed(results)
    stations = sorted({p.s for r in results for p in r.profiles})
    levels = list(load_factors) if load_factors is not None else \
        list(dict.fromkeys(p.load_factor for r in results for p in r.profiles))
    rows, cols = max(len(levels), 1), max(len(stations), 1)
    fig = new_figure((1.75 * cols + 0.5, 1.5 * rows + 0.8))
    axes = fig.subplots(rows, cols, sharey=True, squeeze=False)
    name, magnitude, unit = applied_load(results[0].problem)
    mu_p = results[0].problem.beam.friction * results[0].problem.pressure
    for i, a in enumerate(levels):
        for j, s in enumerate(stations):
            ax = axes[i][j]
            drawn = [0.0]
            for k, r in enumerate(results):
                profile = next((p for p in r.profiles if p.s == s and at_level(r.problem, [p.load_factor], a)[0]), None)
                if profile is not None:
                    values = getattr(profile, quantity)
                    drawn.extend(values[np.isfinite(values)])
                    ax.plot(values, profile.y, linestyle=STYLES[k % len(STYLES)], color=f"C{k}", label=name_of(r))
            if quantity == "tau" and mu_p > 0:  # the friction limit on the side(s) the profiles lie
                for sign in [v for v, on in ((1, max(drawn) > 0), (-1, min(drawn) < 0)) if on]:
                    ax.axvline(sign * mu_p, color="0.5", lw=0.6, ls=":")
                ax.plot([], [], color="0.5", lw=0.6, ls=":", label="±μp (friction limit)")
            level = f"{a * magnitude:.3g} {unit}" if unit != "-" else f"α = {a:.3g}"
            ax.set_title(f"s = {s:g} mm, {level}")
            ax.grid(alpha=0.3)
            ax.xaxis.set_major_locator(MaxNLocator(3))
            if i == rows - 1:
                ax.set_xlabel("τ (MPa)" if quantity == "tau" else "σ (MPa)")
        axes[i][0].set_ylabel("y (mm)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=columns(labels, fig.get_figwidth()),
                   frameon=False)
    return fig


@_styled
def plot_contact_pressure(results: list[Result] | Result, load_factors):
    """p_k/p along s (mm) at each load factor (one panel each, at the nearest solved step): the largest (solid)
    and the smallest (dashed) over the interfaces of every result that recorded p_k (`contact_pressure =
    "curvature"`), the vacuum alone (1) dotted and separation (0) grey. Returns the figure."""
    results = [r for r in _listed(results) if "pressure" in r.extras]
    if not results:
        raise ValueError("no result recorded the interface pressure; solve with contact_pressure = 'curvature'")
    levels = list(load_factors)
    fig = new_figure((1.75 * len(levels) + 0.5, 2.3))
    axes = fig.subplots(1, len(levels), sharey=True, squeeze=False)
    name, magnitude, unit = applied_load(results[0].problem)
    for ax, a in zip(axes[0], levels, strict=True):
        for k, r in enumerate(results):
            step = int(np.argmin(np.abs(r.load_factor - a)))
            _, pk = r.interface_pressure(step)
            ratio = pk / r.problem.pressure
            ax.plot(r.s, ratio.max(axis=0), color=f"C{k}", label=f"{name_of(r)}, largest")
            ax.plot(r.s, ratio.min(axis=0), color=f"C{k}", ls="--", label=f"{name_of(r)}, smallest")
        ax.axhline(1.0, color="0.5", lw=0.6, ls=":")
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.set_title(f"{a * magnitude:.3g} {unit}" if unit != "-" else f"α = {a:.3g}")
        ax.set_xlabel("s (mm)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("$p_k/p$")  # largest and smallest over the interfaces: the legend
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=columns(labels, fig.get_figwidth(), 2),
               frameon=False)
    return fig


def result_figures(result: Result, folder: Path, prefix: str = "", formats=("png",), dpi: int = 200,
                   reference=None) -> list[Path]:
    """Write curve, shapes, state map and profile figures of one result (and p_k/p along the beam when its
    interface pressure varies: the curvature contact law)."""
    return comparison_figures([result], folder, prefix, reference=reference, formats=formats, dpi=dpi)


def comparison_figures(results: list[Result], folder: Path, prefix: str = "", reference=None,
                       deflection_limit=None, formats=("png",), dpi: int = 200, load_factors=None,
                       curves=None) -> list[Path]:
    """The standard figures, with every result overlaid where that makes sense, in each of `formats`;
    `load_factors`: the levels of the profile figures (default: every recorded one); `curves`: the results whose
    load–deflection curves are drawn (default `results`; pass `compare.refined` ones so that chords between
    solved steps stay within `compare.CHORD_TOLERANCE` of each model's curve)."""
    with bare_figures():
        return _comparison_figures(results, folder, prefix, reference, deflection_limit, formats, dpi,
                                   load_factors, curves)


def _comparison_figures(results, folder, prefix, reference, deflection_limit, formats, dpi, load_factors,
                        curves) -> list[Path]:
    written = []

    def save(fig, name):
        written.extend(write_figure(fig, Path(folder) / f"{prefix}{name}", formats, dpi))

    ax = plot_curve(curves or results, reference=reference, deflection_limit=deflection_limit)
    save(ax.figure, "curve")
    for r in results:
        tag = "" if len(results) == 1 else f"_{slug(r.label or r.model)}"
        save(plot_shapes(r).figure, f"shapes{tag}")
        save(plot_state_map(r).figure, f"states{tag}")
    if any(r.profiles for r in results):
        for quantity in ("tau", "sigma"):
            save(plot_profiles(results, quantity, load_factors), f"profiles_{quantity}")
    pressed = [r for r in results if "pressure" in r.extras and np.ptp(r.extras["pressure"]) > 0]
    if pressed:  # the curvature contact law: p_k/p along the beam
        peak = max(float(np.max(np.abs(r.load_factor))) for r in pressed)
        levels = list(load_factors) if load_factors else [peak * f for f in (0.25, 0.5, 0.75, 1.0)]
        save(plot_contact_pressure(pressed, levels), "contact_pressure")
    return written


PNG_COMPRESSION = 1  # zlib level of the PNGs written (1 of 0-9; matplotlib's default 6 takes longer to write)


def write_figure(fig, stem: Path, formats=("png",), dpi: int = 200) -> list[Path]:
    """Write `fig` as `stem`.png/.svg/.pdf (`formats`) at `dpi`, laid out once for all of them, at `dpi`: by
    `plot_layout.grid_layout` (constrained layout's placement, measured once) where the figure is a plain grid,
    else by its layout engine (constrained layout); the engine is then removed: savefig draws a figure with an
    engine twice (a draw without rendering to lay it out, then the real one), one without once (unless
    rcParams["savefig.bbox"] is "tight", as in `STYLE`, which the sweep charts save within). Returns the paths."""
    import matplotlib

    fig.set_dpi(dpi)
    engine = fig.get_layout_engine()
    if engine is not None:
        if not grid_layout(fig):
            engine.execute(fig)
        with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)  # None, not "none": "none" leaves a placeholder engine, drawn twice
    written = []
    for kind in formats:
        path = Path(f"{stem}.{kind}")
        options = {"pil_kwargs": {"compress_level": PNG_COMPRESSION}} if kind == "png" else \
            {"metadata": {"CreationDate": None}} if kind == "pdf" else {}
        fig.savefig(path, dpi=dpi, **options)
        written.append(path)
    return written


def _wrapped(title: str, width: int = 48) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(title, width))


def _listed(results) -> list[Result]:
    return [results] if not isinstance(results, (list, tuple)) else list(results)
