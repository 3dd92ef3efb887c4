"""Charts of a design sweep: each metric against each varied key (a line per value of a second key), the
stiffness range against the first-slip load, and the Pareto front of the designs that meet the targets."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import params as P

SHOWN = ("jammed_stiffness_N_per_mm", "stiffness_range", "first_slip_N", "full_slip_N", "deflection_mm",
         "mass_per_area_kg_per_m2")


def sweep_charts(table, keys: list[str], folder: Path) -> None:
    """metrics_vs_KEY.png for every varied key, slip_map.png and pareto.png into `folder`."""
    from ..plot import _pyplot
    from .sweeping import pareto

    plt = _pyplot()
    ok = table[table["error"] == ""]
    columns = [P.column(k) for k in keys]
    for key, col in zip(keys, columns, strict=True):
        others = [c for c in columns if c != col]
        group = others[0] if others else None
        fig, axes = plt.subplots(2, 3, figsize=(11, 6.4), constrained_layout=True)
        for ax, metric in zip(axes.flat, SHOWN, strict=True):
            if group is not None and ok[group].nunique() <= 8:
                for value, part in ok.groupby(group):
                    part = part.groupby(col, as_index=False)[metric].mean().sort_values(col)
                    ax.plot(part[col], part[metric], "o-", ms=3, lw=1.2, label=f"{group} = {value:g}")
            else:
                ax.plot(ok[col], ok[metric], "o", ms=2.5, alpha=0.6)
            ax.set_xlabel(col)
            ax.set_ylabel(metric)
        if group is not None and ok[group].nunique() <= 8:
            axes.flat[0].legend(fontsize=7)
        fig.savefig(folder / f"metrics_vs_{key}.png", dpi=110)
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
    colour = ok[columns[0]]
    points = ax.scatter(ok["first_slip_N"], ok["stiffness_range"], c=colour, s=12, cmap="viridis")
    fig.colorbar(points, ax=ax, label=columns[0])
    ax.set_xlabel("first-slip load (N)")
    ax.set_ylabel("stiffness range (jammed / unjammed)")
    ax.set_yscale("log")
    fig.savefig(folder / "slip_map.png", dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
    pool = ok[ok["meets"]] if "meets" in ok else ok
    front = pareto(pool) if len(pool) else np.zeros(0, dtype=bool)
    ax.plot(ok["first_slip_N"], ok["stiffness_range"], ".", color="0.75", ms=4, label="all designs")
    ax.plot(pool["first_slip_N"], pool["stiffness_range"], ".", color="C0", ms=5,
            label="meet the targets" if "meets" in ok else "solved")
    if front.any():
        f = pool[front].sort_values("first_slip_N")
        ax.plot(f["first_slip_N"], f["stiffness_range"], "o-", color="C3", ms=5, label="Pareto front")
    ax.set_xlabel("first-slip load (N)")
    ax.set_ylabel("stiffness range")
    ax.set_yscale("log")
    ax.set_title("Pareto: highest stiffness range and first-slip load, lowest mass", fontsize=9)
    ax.legend(fontsize=7)
    fig.savefig(folder / "pareto.png", dpi=120)
    plt.close(fig)
