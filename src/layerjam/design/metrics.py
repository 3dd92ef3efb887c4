"""Per-design metrics from one solved curve.

Units: N, mm; stiffness N/mm; energy N·mm; mass per unit area kg/m².
"""

from __future__ import annotations

import math

import numpy as np

from ..measures import Measures, measures

METRICS = ("jammed_stiffness_N_per_mm", "unjammed_stiffness_N_per_mm", "stiffness_range", "first_slip_N",
           "full_slip_N", "deflection_mm", "secant_stiffness_N_per_mm", "load_at_deflection_N",
           "dissipated_per_cycle_Nmm", "mass_per_area_kg_per_m2")


def branches(lf: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) step of each monotonic segment of a load history (as Result.branches)."""
    if len(lf) < 2:
        return [(0, len(lf) - 1)]
    sign = np.sign(np.diff(lf))
    cuts = [0] + [k for k in range(1, len(sign)) if sign[k] != sign[k - 1] and sign[k] != 0] + [len(lf) - 1]
    return list(zip(cuts[:-1], cuts[1:], strict=True))


def metrics(m: Measures, problem, dissipated: np.ndarray | None, at_deflection: float | None,
            density: float) -> dict:
    """The designer's numbers of one curve:

    - jammed stiffness: the initial stiffness (vacuum on, all interfaces stuck), N/mm;
    - unjammed stiffness: n free sheets (vacuum off), the jammed value × I_free/I_solid = 1/n² (beam theory);
    - stiffness range: their ratio; first- and full-slip loads, N;
    - deflection at the case's load (load factor 1, first time reached), mm, and the secant stiffness there;
    - load at deflection `at_deflection` (mm) on the first branch, interpolated between solved steps, N;
    - friction work of the path's last closed cycle (the path returns to an earlier vertex), N·mm;
    - mass per unit area ρ·h, kg/m² (density in kg/m³).
    """
    beam = problem.beam
    jammed = m.initial_stiffness
    unjammed = jammed * beam.free_layers_inertia / beam.solid_inertia
    hits = np.flatnonzero(np.abs(m.load_factor - 1.0) <= 1e-12)
    deflection = float(m.deflection[hits[0]]) if hits.size else math.nan
    load_1 = float(m.load[hits[0]]) if hits.size else math.nan
    return {
        "jammed_stiffness_N_per_mm": jammed,
        "unjammed_stiffness_N_per_mm": unjammed,
        "stiffness_range": jammed / unjammed,
        "first_slip_N": m.first_slip,
        "full_slip_N": m.full_slip,
        "deflection_mm": deflection,
        "secant_stiffness_N_per_mm": load_1 / deflection if deflection else math.nan,
        "load_at_deflection_N": _load_at(m, at_deflection),
        "dissipated_per_cycle_Nmm": _cycle_work(m.load_factor, dissipated, problem.path),
        "mass_per_area_kg_per_m2": density * beam.height * 1e-3,
    }


def _load_at(m: Measures, target: float | None) -> float:
    if target is None:
        return math.nan
    i, j = branches(m.load_factor)[0]
    d, f = m.deflection[i:j + 1], m.load[i:j + 1]
    above = np.flatnonzero(d >= target)
    if above.size == 0:
        return math.nan
    k = int(above[0])
    if k == 0 or d[k] == target:
        return float(f[k])
    return float(f[k - 1] + (f[k] - f[k - 1]) * (target - d[k - 1]) / (d[k] - d[k - 1]))


def _cycle_work(lf: np.ndarray, dissipated: np.ndarray | None, path) -> float:
    """Friction work between the last two visits of one path vertex with a reversal between them, N·mm."""
    if dissipated is None or len(path) < 3:
        return math.nan
    last = len(path) - 1
    earlier = [i for i in range(last - 1) if path[i] == path[last]]
    if not earlier:
        return math.nan
    steps, k = [], 0  # the solved step of every path vertex, in order
    for v in path:
        while k < len(lf) and lf[k] != v:
            k += 1
        steps.append(min(k, len(lf) - 1))
    return float(dissipated[steps[last]] - dissipated[steps[earlier[-1]]])


def result_row(result, problem, at_deflection, density) -> dict:
    """Metrics of a solved Result."""
    return metrics(measures(result), problem, result.dissipated, at_deflection, density)
