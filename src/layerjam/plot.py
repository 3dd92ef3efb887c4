"""Figures of one or more results (matplotlib, imported only when a figure is drawn).

Each `plot_*` function draws on a given Axes (or a new figure) and returns the Axes; `result_figures` and
`comparison_figures` write the standard PNG set of a run or a comparison.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .export import slug
from .result import STATE_NAMES, Result


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _axes(ax):
    if ax is None:
        _, ax = _pyplot().subplots(figsize=(6, 4.2), constrained_layout=True)
    return ax


def plot_curve(results: list[Result] | Result, ax=None, reference=None, deflection_limit=None):
    """Tip force (N) against tip deflection along the force (mm); `reference`: [(label, deflection, force)];
    `deflection_limit` (mm) cuts the axis, e.g. where small-deflection answers stop meaning much."""
    ax = _axes(ax)
    for r in _listed(results):
        ax.plot(r.tip_deflection, r.tip_force, label=r.model, lw=1.6)
    for label, d, f in reference or []:
        ax.plot(d, f, "k.", ms=3, label=label)
    first = _listed(results)[0]
    for value, name in ((first.q_slip, "$Q_{slip}$"), (first.q_max, "$Q_{max}$")):
        ax.axhline(value, color="0.6", lw=0.8, ls=":")
        ax.annotate(name, (0, value), textcoords="offset points", xytext=(2, 2), fontsize=8, color="0.4")
    if deflection_limit is not None:
        lowest = min(float(np.min(r.tip_deflection)) for r in _listed(results))
        ax.set_xlim(min(0.0, lowest), deflection_limit)
    ax.set_xlabel("tip deflection along the force (mm)")
    ax.set_ylabel("tip force (N)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return ax


def plot_shapes(result: Result, ax=None, count: int = 6):
    """Deformed centre lines (mm) at `count` load levels."""
    ax = _axes(ax)
    if "x" not in result.fields:
        ax.text(0.5, 0.5, f"{result.model}: no shape recorded", ha="center", transform=ax.transAxes)
        return ax
    force = np.abs(result.tip_force) if np.any(result.tip_force) else np.abs(result.load_factor)
    targets = np.linspace(0, force.max(), count)
    steps = np.unique([int(np.argmin(np.abs(force - t))) for t in targets])
    cmap = _pyplot().get_cmap("viridis")
    for i, k in enumerate(steps):
        ax.plot(result.fields["x"][k], result.fields["y"][k], color=cmap(i / max(len(steps) - 1, 1)),
                label=f"{result.tip_force[k]:.3g} N")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"deformed shapes, {result.model}", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return ax


def plot_state_map(result: Result, ax=None):
    """Section state over arc length s (mm) and tip force (N)."""
    ax = _axes(ax)
    plt = _pyplot()
    if "state" not in result.fields:
        ax.text(0.5, 0.5, f"{result.model}: no section states", ha="center", transform=ax.transAxes)
        return ax
    from matplotlib.colors import ListedColormap

    cmap = ListedColormap(["#9ecae1", "#fdae6b", "#e6550d"])
    monotonic = result.problem.is_monotonic
    rows = result.tip_force if monotonic else np.arange(result.steps)  # a cycle is drawn step by step
    mesh = ax.pcolormesh(result.s, rows, result.fields["state"], cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest")
    bar = plt.colorbar(mesh, ax=ax, ticks=list(STATE_NAMES))
    bar.ax.set_yticklabels(list(STATE_NAMES.values()), fontsize=8)
    ax.set_xlabel("arc length s (mm)")
    ax.set_ylabel("tip force (N)" if monotonic else "solved step along the load path")
    ax.set_title(f"section state, {result.model}", fontsize=9)
    return ax


def plot_profiles(results: list[Result] | Result, quantity: str = "tau", load_factors=None):
    """τ or σ (MPa) against y (mm): one panel per station (columns) and load level (rows), every result as a
    line; the first pass of each load level is drawn. Returns the figure."""
    results = _listed(results)
    plt = _pyplot()
    stations = sorted({p.s for r in results for p in r.profiles})
    levels = list(load_factors) if load_factors is not None else \
        list(dict.fromkeys(p.load_factor for r in results for p in r.profiles))
    rows, cols = max(len(levels), 1), max(len(stations), 1)
    fig, axes = plt.subplots(rows, cols, figsize=(2.9 * cols + 0.4, 2.5 * rows + 0.9), sharey=True,
                             squeeze=False, constrained_layout=True)
    force = results[0].problem.loads.tip_force_magnitude
    styles = ["-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1))]
    for i, a in enumerate(levels):
        for j, s in enumerate(stations):
            ax = axes[i][j]
            for k, r in enumerate(results):
                profile = next((p for p in r.profiles if p.s == s and abs(p.load_factor - a) < 1e-12), None)
                if profile is not None:
                    ax.plot(getattr(profile, quantity), profile.y, linestyle=styles[k % len(styles)],
                            color=f"C{k}", lw=1.3, label=r.model)
            ax.set_title(f"s = {s:g} mm, {a * force:.3g} N" if force else f"s = {s:g} mm, α = {a:.3g}", fontsize=8)
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
            if i == rows - 1:
                ax.set_xlabel("τ (MPa)" if quantity == "tau" else "σ (MPa)", fontsize=8)
        axes[i][0].set_ylabel("y (mm)", fontsize=8)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 4), fontsize=7)
    return fig


def result_figures(result: Result, folder: Path, prefix: str = "") -> list[Path]:
    """Write curve, shapes, state map and profile figures of one result as PNG files."""
    return comparison_figures([result], folder, prefix)


def comparison_figures(results: list[Result], folder: Path, prefix: str = "", reference=None,
                       deflection_limit=None) -> list[Path]:
    """The standard figures, with every result overlaid where that makes sense."""
    plt = _pyplot()
    written = []

    def save(fig, name):
        path = Path(folder) / f"{prefix}{name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    ax = plot_curve(results, reference=reference, deflection_limit=deflection_limit)
    save(ax.figure, "curve")
    for r in results:
        tag = "" if len(results) == 1 else f"_{slug(r.model)}"
        save(plot_shapes(r).figure, f"shapes{tag}")
        save(plot_state_map(r).figure, f"states{tag}")
    if any(r.profiles for r in results):
        for quantity in ("tau", "sigma"):
            save(plot_profiles(results, quantity), f"profiles_{quantity}")
    return written



def _listed(results) -> list[Result]:
    return [results] if isinstance(results, Result) else list(results)
