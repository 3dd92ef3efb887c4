"""Ranking designs and their Pareto front, blind to floating-point noise.

Two values a and b of a metric are equal when |a − b| ≤ `RTOL` × max(|a|, |b|): 400.0000000000001 and
400.00000000000006 tie, so the next criterion (and finally the design number) decides, and neither of two
designs equal up to round-off dominates the other.
"""

from __future__ import annotations

import functools

import numpy as np

RTOL = 1e-9  # relative tolerance under which two metric values are equal
OBJECTIVES = (("stiffness_range", 1), ("first_slip_N", 1), ("mass_per_area_kg_per_m2", -1))  # (column, +1 = max)
RANKED = (("stiffness_range", 1), ("first_slip_N", 1))  # best.csv after the Pareto flag, then the design number


def compare(a: float, b: float) -> int:
    """-1, 0 or 1 as a is below, equal to (within `RTOL`, NaN equal to NaN) or above b; NaN is below numbers."""
    if np.isnan(a) or np.isnan(b):
        return 0 if np.isnan(a) and np.isnan(b) else (-1 if np.isnan(a) else 1)
    if abs(a - b) <= RTOL * max(abs(a), abs(b)):
        return 0
    return -1 if a < b else 1


def pareto(table) -> np.ndarray:
    """Designs on the Pareto front of the highest stiffness range and first-slip load and the lowest mass
    (values equal within `RTOL` count as equal)."""
    objectives = np.column_stack([sign * table[c].to_numpy(dtype=float) for c, sign in OBJECTIVES])
    ok = np.all(np.isfinite(objectives), axis=1)
    front = np.zeros(len(table), dtype=bool)
    idx = np.flatnonzero(ok)
    for i in idx:
        front[i] = not any(_dominates(objectives[j], objectives[i]) for j in idx if j != i)
    return front


def _dominates(a: np.ndarray, b: np.ndarray) -> bool:
    order = [compare(x, y) for x, y in zip(a, b, strict=True)]
    return min(order) >= 0 and max(order) > 0


def rank(table):
    """`table` ordered best first: trusted rows first (when a `trusted` column exists), Pareto designs first
    (when a `pareto` column exists), then the highest stiffness range and first-slip load, ties by design."""
    columns = [("trusted", 1)] if "trusted" in table else []
    columns += [("pareto", 1)] if "pareto" in table else []
    columns += list(RANKED)
    values = [table[c].to_numpy(dtype=float) for c, _ in columns]
    design = table["design"].to_numpy()

    def order(i: int, j: int) -> int:
        for (_, sign), v in zip(columns, values, strict=True):
            c = compare(v[i], v[j])
            if c:
                return -sign * c
        return -1 if design[i] < design[j] else int(design[i] > design[j])

    return table.iloc[sorted(range(len(table)), key=functools.cmp_to_key(order))]
