"""Tip-deflection tables between results of the same problem."""

from __future__ import annotations

import numpy as np

from .result import Result


def deflection_table(results: list[Result], load_factors) -> list[dict]:
    """One row per load factor: the tip force (N), each model's tip deflection (mm) on the first branch that
    reaches it, and its relative difference to the first result."""
    rows = []
    base = results[0]
    for a in load_factors:
        row = {"load_factor": float(a), "tip_force_N": float(a * np.hypot(*base.problem.total_load))}
        reference = _deflection(base, a)
        for r in results:
            d = _deflection(r, a)
            row[r.model] = d
            row[f"{r.model} rel"] = (d - reference) / reference if reference not in (0.0, None) and d is not None \
                else None
        rows.append(row)
    return rows


def format_table(results: list[Result], rows: list[dict]) -> str:
    """Plain-text table of `deflection_table` rows: deflections in mm and differences in %."""
    names = [r.model for r in results]
    head = f"{'F (N)':>8} " + " ".join(f"{n[:22]:>22}" for n in names)
    lines = [head, "-" * len(head)]
    for row in rows:
        cells = []
        for i, n in enumerate(names):
            d, rel = row[n], row[f"{n} rel"]
            if d is None:
                cells.append(f"{'—':>22}")
            elif i == 0 or rel is None:
                cells.append(f"{d:>15.4f} mm   ")
            else:
                cells.append(f"{d:>10.4f} ({100 * rel:+6.2f} %)")
        lines.append(f"{row['tip_force_N']:>8.3f} " + " ".join(cells))
    lines.append(f"deflections along the tip force; differences relative to {names[0]}")
    return "\n".join(lines)


def _deflection(result: Result, load_factor: float) -> float | None:
    try:
        return result.deflection_at(load_factor)
    except ValueError:
        return None


def default_levels(result: Result) -> np.ndarray:
    peak = max(result.problem.path, key=abs)
    return np.array([0.25, 0.5, 0.75, 1.0]) * peak
