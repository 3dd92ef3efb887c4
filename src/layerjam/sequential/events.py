"""The event loads and deflection increments of the sequential-slip model (Caruso, Mantriota, Moramarco, Reina,
Int. J. Mech. Sci. 251, 108325, 2023), as restated and checked in shared/PEERS.md.

Three-point bending on a span S, even n sheets of thickness δ, friction μ, vacuum p, width b. F is the HALF-load
(the shear force in the span; the machine force is 2·ΣF). Event 0 slips the central interface; event i ≥ 1 the
symmetric pair at ±i·δ. F_i is the half-load increment from event i − 1 to event i, w_i the mid-span deflection
increment over it (the stuck overhangs act as clamps from event 0 on: factor 192 instead of 48).
"""

from __future__ import annotations

import numpy as np


def divisor(n: int, i: int) -> float:
    """D_i = n³ − 6(i − 1)n² + (12(i − 1)² − 4)n − 8(i³ − 3i² + 2i) (Caruso 2023, PEERS.md)."""
    return n**3 - 6 * (i - 1) * n**2 + (12 * (i - 1) ** 2 - 4) * n - 8 * (i**3 - 3 * i**2 + 2 * i)


def event_shears(n: int, unit: float) -> np.ndarray:
    """F_0 … F_{n/2 − 1} (N, half-load increments) for even n; `unit` = μ·p·b·δ (N)."""
    out = [2 * n / 3]  # F0 = 2μpbδn/3: the whole-section parabola reaches μp at mid-height (Eq. 5)
    if n >= 4:
        out.append(n / (3 * (n - 2)))  # F1 = μpbδn/(3(n − 2))
    if n >= 6:
        out.append(2 * (n**2 - 6 * n + 12) / (3 * (n**2 - 6 * n + 8)))  # F2
    for i in range(3, n // 2):
        top = n**3 - 6 * (i - 1) * n**2 + 12 * (i - 1) ** 2 * n - 8 * (i**3 - 3 * i**2 + 2 * i)
        out.append(2 * top / (3 * divisor(n, i)))  # F_i
    return unit * np.array(out)


def deflection_increments(n: int, scale: float) -> np.ndarray:
    """w_0 … w_{n/2 − 1} (mm, mid-span) for even n; `scale` = μ·p·S³/(E·δ²) (mm). w2 has 3 in its denominator: the
    published 6 is a misprint (an independent superposition and the general w_i at i = 2 both give 3)."""
    out = [1 / (3 * n**2)]  # w0 = μpS³/(3Eδ²n²): 48·E·I_j/S³ under 2·F0
    if n >= 4:
        out.append(1 / (6 * n**2 * (n - 2)))  # w1, from here on the overhangs act as clamps (192)
    if n >= 6:
        out.append(1 / (3 * n * (n**2 - 6 * n + 8)))  # w2, corrected
    for i in range(3, n // 2):
        out.append(1 / (3 * divisor(n, i)))  # w_i
    return scale * np.array(out)


def stage_inertias(n: int, width: float, delta: float) -> np.ndarray:
    """Σ b·t³/12 of the stuck groups (mm⁴) in stage 0 … n/2: stage 0 is the jammed stack, stage i ≥ 1 follows
    event i − 1 (2(i − 1) single sheets and two blocks of n/2 − i + 1 sheets), stage n/2 is the free sheets."""
    half = n // 2
    counts = [n**3] + [2 * (i - 1) + 2 * (half - i + 1) ** 3 for i in range(1, half + 1)]
    return width * delta**3 / 12 * np.array(counts, dtype=float)
