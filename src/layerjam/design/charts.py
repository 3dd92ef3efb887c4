"""Charts of a design sweep: each metric against each varied key (a line per value of a second key), the
stiffness range against the first-slip load, and the Pareto front of the designs that meet the targets.

Axes carry names with units, integer keys (layers) integer ticks, and a metric that does not vary (within
`ranking.RTOL`) is drawn as that constant, without an offset. Rows with `trusted == False` (where the table
has that column) are drawn as red crosses over their points.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plot_layout import columns as legend_columns
from . import params as P
from .ranking import RTOL

SHOWN = ("jammed_stiffness_N_per_mm", "stiffness_range", "first_slip_N", "full_slip_N", "deflection_mm",
         "mass_per_area_kg_per_m2")
LABELS = {
    "jammed_stiffness_N_per_mm": "jammed stiffness (N/mm)",
    "unjammed_stiffness_N_per_mm": "unjammed stiffness (N/mm)",
    "stiffness_range": "jammed / unjammed stiffness",
    "first_slip_N": "first-slip load (N)",
    "full_slip_N": "full-slip load (N)",
    "deflection_mm": "deflection at the full load (mm)",
    "secant_stiffness_N_per_mm": "secant stiffness (N/mm)",
    "load_at_deflection_N": "load at the given deflection (N)",
    "dissipated_per_cycle_Nmm": "dissipated per cycle (N·mm)",
    "mass_per_area_kg_per_m2": "mass per area (kg/m²)",
}
NAMES = {"youngs_modulus": "Young's modulus E", "friction": "friction coefficient μ", "pressure": "vacuum pressure p",
         "layers": "layers n", "length": "length L", "width": "width b", "height": "height h",
         "arc_radius": "arc radius", "tip_force": "tip force", "tip_moment": "tip moment"}
UNTRUSTED = dict(marker="x", color="C3", ms=5, mew=1.0, ls="none")


def label(column: str) -> str:
    """A human axis label with units of a designs-table column: 'pressure_MPa' -> 'vacuum pressure p (MPa)'."""
    if column in LABELS:
        return LABELS[column]
    for key, spec in P.KEYS.items():
        if column == P.column(key):
            return f"{NAMES.get(key, key)} ({spec[2]})" if spec[2] else NAMES.get(key, key)
    return column.replace("_", " ")


def short(column: str, value) -> str:
    """'p = 0.02 MPa' for a value of a varied key's column."""
    for key, spec in P.KEYS.items():
        if column == P.column(key):
            symbol = NAMES.get(key, key).split()[-1]
            return f"{symbol} = {value:g} {spec[2]}".rstrip()
    return f"{column} = {value:g}"


def _constant(values) -> bool:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return v.size > 0 and float(np.ptp(v)) <= RTOL * float(np.max(np.abs(v)))


def _axes_style(ax, x_column: str, y_values=None) -> None:
    """Integer ticks for layers, no offset notation, and a constant metric shown as its value."""
    from matplotlib.ticker import MaxNLocator

    if x_column == P.column("layers"):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    if ax.get_yscale() == "linear":
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")
    if y_values is not None and _constant(y_values):
        v = float(np.nanmean(np.asarray(y_values, dtype=float)))
        half = 0.05 * abs(v) or 1.0
        ax.set_ylim(v - half, v + half)
        ax.set_yticks([v])
        ax.set_yticklabels([f"{v:.6g}"])
        ax.text(0.5, 0.9, "the same for every design", transform=ax.transAxes, ha="center", fontsize=7, color="0.4")


def _log_unless_constant(ax, values) -> None:
    """A log y axis, or the constant's own linear axis when `values` do not vary."""
    if _constant(values):
        _axes_style(ax, "", values)
    else:
        ax.set_yscale("log")


def _untrusted(table):
    if "trusted" not in table:
        return table.iloc[:0]
    return table[~table["trusted"].astype(bool)]


def sweep_charts(table, keys: list[str], folder: Path) -> None:
    """metrics_vs_KEY.png for every varied key, slip_map.png and pareto.png into `folder`."""
    import matplotlib

    from ..plot import STYLE, bare_figures

    with matplotlib.rc_context(STYLE), bare_figures():
        _charts(table, keys, folder)


def _charts(table, keys, folder: Path) -> None:
    from ..plot import new_figure, write_figure
    from .ranking import pareto

    ok = table[table["error"] == ""]
    bad = _untrusted(ok)
    columns = [P.column(k) for k in keys]
    for key, col in zip(keys, columns, strict=True):
        others = [c for c in columns if c != col]
        group = others[0] if others and ok[others[0]].nunique() <= 8 else None
        fig = new_figure((7.2, 5.0))
        axes = fig.subplots(2, 3)
        for ax, metric in zip(axes.flat, SHOWN, strict=True):
            if group is not None:
                for value, part in ok.groupby(group):
                    part = part.groupby(col, as_index=False)[metric].mean().sort_values(col)
                    ax.plot(part[col], part[metric], "o-", ms=3, lw=1.0, label=short(group, value))
            else:
                ax.plot(ok[col], ok[metric], "o", ms=2.5, alpha=0.6)
            if len(bad):
                ax.plot(bad[col], bad[metric], **UNTRUSTED, label="not trusted")
            ax.set_xlabel(label(col))
            ax.set_ylabel(label(metric))
            ax.grid(alpha=0.3)
            _axes_style(ax, col, ok[metric])
        handles, names = axes.flat[0].get_legend_handles_labels()
        if handles:
            fig.legend(handles, names, loc="outside lower center", ncols=legend_columns(names, fig.get_figwidth(), 4),
                       frameon=False)
        write_figure(fig, folder / f"metrics_vs_{key}")
    fig = new_figure((3.5, 2.8))
    ax = fig.subplots()
    points = ax.scatter(ok["first_slip_N"], ok["stiffness_range"], c=ok[columns[0]], s=10, cmap="viridis")
    bar = fig.colorbar(points, ax=ax, label=label(columns[0]))
    if columns[0] == P.column("layers"):
        from matplotlib.ticker import MaxNLocator

        bar.locator = MaxNLocator(integer=True)
        bar.update_ticks()
    if len(bad):
        ax.plot(bad["first_slip_N"], bad["stiffness_range"], **UNTRUSTED, label="not trusted")
        fig.legend(loc="outside lower center", frameon=False)
    ax.set_xlabel(label("first_slip_N"))
    ax.set_ylabel(label("stiffness_range"))
    _log_unless_constant(ax, ok["stiffness_range"])
    write_figure(fig, folder / "slip_map")
    fig = new_figure((3.5, 3.0))
    ax = fig.subplots()
    pool = ok[ok["meets"]] if "meets" in ok else ok
    front = pareto(pool) if len(pool) else np.zeros(0, dtype=bool)
    ax.plot(ok["first_slip_N"], ok["stiffness_range"], ".", color="0.75", ms=4, label="all designs")
    ax.plot(pool["first_slip_N"], pool["stiffness_range"], ".", color="C0", ms=5,
            label="meet the targets" if "meets" in ok else "solved")
    if front.any():
        f = pool[front].sort_values("first_slip_N")
        ax.plot(f["first_slip_N"], f["stiffness_range"], "o-", color="C1", ms=4, label="Pareto front")
    if len(bad):
        ax.plot(bad["first_slip_N"], bad["stiffness_range"], **UNTRUSTED, label="not trusted")
    ax.set_xlabel(label("first_slip_N"))
    ax.set_ylabel(label("stiffness_range"))
    _log_unless_constant(ax, ok["stiffness_range"])
    ax.set_title("Pareto front: stiffness range, first slip, mass")
    fig.legend(loc="outside lower center", ncols=2, frameon=False)
    write_figure(fig, folder / "pareto")
