"""fit.png (one per curve of a joint fit: fit_<curve>.png) and residuals.png, in the house style of `plot`:
measured points, the fitted curve through the model's solved steps (refined for drawing), the case's start
dashed; fitted values in the legend; axes on the data and the fitted curve; legends outside the axes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import slug
from ..plot_layout import legend_outside

SYMBOLS = {"youngs_modulus": "E", "friction": "μ", "pressure": "p", "height": "h", "width": "b", "length": "L",
           "arc_radius": "R"}


def fitted_values(result) -> str:
    """'E = 1001 MPa, μ = 0.400' of the fitted parameters."""
    parts = []
    for name, p in result.parameters.items():
        unit = f" {p['unit']}" if p["unit"] else ""
        parts.append(f"{SYMBOLS.get(name, name)} = {p['value']:.4g}{unit}")
    return ", ".join(parts)


def fit_figures(result, folder: Path) -> list[Path]:
    """Write the fit figures of `result` to `folder`; returns their paths."""
    from ..plot import bare_figures, write_figure

    written = []
    with bare_figures():
        for s in result.sets:
            name = "fit" if len(result.sets) == 1 else f"fit_{slug(s.name)}"
            written += write_figure(fit_figure(result, s), Path(folder) / name)
        return written + write_figure(residual_figure(result), Path(folder) / "residuals")


def fit_figure(result, curve_set):
    """Load (N) against deflection (mm) of one curve set: data, fitted and start curves."""
    import matplotlib

    from ..plot import COLUMN, STYLE, new_figure

    with matplotlib.rc_context(STYLE):
        fig = new_figure((COLUMN, 2.8))
        ax = fig.subplots()
        extent_d, extent_f = [0.0], [0.0]
        for j, k in enumerate(curve_set.tests):
            test = result.measured.tests[k]
            colour = f"C{j}"
            label = f" {test.name}" if test.name and len(curve_set.tests) > 1 else ""
            ax.plot(test.deflection, test.force, "o", ms=3, mfc="none", mew=0.8, color=colour,
                    label=f"measured{label}")
            extent_d.extend(test.deflection)
            extent_f.extend(test.force)
            if result.curves[k] is not None and (j == 0 or result.curves[k] is not result.curves[k - 1]):
                load, d = result.curves[k]
                ax.plot(d, load, "-", color=colour, label=f"fitted{label}" if label else "fitted: "
                        + fitted_values(result))
                extent_d.extend(d)
                extent_f.extend(load)
        for k in curve_set.tests[:1]:
            if result.start_curves[k] is not None:
                load0, d0 = result.start_curves[k]
                ax.plot(d0, load0, "--", lw=0.8, color="0.55", label="start (the case's values)")
        if len(curve_set.tests) > 1:
            ax.plot([], [], " ", label="fitted: " + fitted_values(result))
        _limits(ax, extent_d, extent_f)
        ax.set_xlabel("deflection at the load point (mm)")
        ax.set_ylabel("load (N)")
        ax.grid(alpha=0.3)
        title = result.model.split(" (")[0]
        ax.set_title(f"{curve_set.name}: {title}" if len(result.sets) > 1 else title)
        legend_outside(ax, most=2)
        if not result.adequate:
            ax.text(0.98, 0.02, "not adequate (see fit.json)", transform=ax.transAxes, ha="right", va="bottom",
                    color="C3", fontsize=7)
    return fig


def _limits(ax, d, f) -> None:
    """Axes on the data and the fitted curve, with a 5 % margin."""
    d, f = np.asarray(d, dtype=float), np.asarray(f, dtype=float)
    for setter, v in ((ax.set_xlim, d), (ax.set_ylim, f)):
        lo, hi = float(np.min(v)), float(np.max(v))
        pad = 0.05 * (hi - lo or 1.0)
        setter(lo - pad, hi + pad)


def residual_figure(result):
    """Model − measured deflection (mm) against the load (N), each test a line; the verdict as the title."""
    import matplotlib

    from ..plot import COLUMN, STYLE, new_figure

    with matplotlib.rc_context(STYLE):
        fig = new_figure((COLUMN, 2.4))
        ax = fig.subplots()
        start = 0
        for j, test in enumerate(result.measured.tests):
            r = result.residuals[start:start + test.force.size]
            start += test.force.size
            ax.plot(test.force, r, "o-", ms=2.5, lw=0.6, color=f"C{j % 10}", label=test.name or "residual")
        noise = result.verdict.get("noise_mm")
        if noise:
            ax.axhspan(-noise, noise, color="0.9", zorder=0, label=f"± noise (RMS {noise:.2g} mm)")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel("load (N)")
        ax.set_ylabel("model − measured (mm)")
        verdict = "adequate" if result.adequate else "not adequate"
        ax.set_title(f"RMS {result.rms:.3g} mm, max {result.max_residual:.3g} mm: {verdict}")
        legend_outside(ax)
    return fig
