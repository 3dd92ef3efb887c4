"""Normal stress in the CLJM (Eq. 10–18): the jamming region's axial force N_J along half-slipping
segments, the sliding-region stress that stays frozen along s, and σ(y) through the height.

Lengths mm, forces N, moments N·mm, stresses MPa. σ is positive in tension and ∫σ·y·b dy = −M.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LEVELS = 400  # heights 0 … h/2 at which the frozen sliding stress is tracked


@dataclass(frozen=True)
class Segment:
    """A run of slipping sections first..last (inclusive), integrated from section `start` in direction
    `step` (+1 or −1); `eq18` when the run spans the whole beam and starts in half slipping (Eq. 18)."""

    first: int
    last: int
    start: int
    step: int
    eq18: bool

    def order(self) -> np.ndarray:
        """Section indices from the start (excluded when it is a jamming neighbour) to the far end."""
        if self.step > 0:
            return np.arange(self.start, self.last + 1)
        return np.arange(self.start, self.first - 1, -1)


def segments(y_s: np.ndarray) -> list[Segment]:
    """Runs of sections with y_s > 0 and the end each is integrated from: a jamming neighbour where there
    is one (N_J = N there), otherwise the clamp with Eq. 18."""
    mask = y_s > 0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    runs = []
    last_index = len(y_s) - 1
    for first, end in zip(edges[::2], edges[1::2], strict=True):
        last = end - 1
        if first > 0:
            runs.append(Segment(first, last, first - 1, +1, False))
        elif last < last_index:
            runs.append(Segment(first, last, last + 1, -1, False))
        else:
            runs.append(Segment(first, last, 0, +1, True))
    return runs


def jamming_axial_force(N: np.ndarray, y_s: np.ndarray, height: float) -> np.ndarray:
    """N_J along s: N on full-jamming sections, Eq. 16–17 integrated along each slipping run, in N.

    N_J = (h/2 − y_s)·[∫ N'/(h/2 − y_s) dξ + N_J(s0)/(h/2 − y_s(s0))] (Eq. 17 up to a constant factor), with
    N_J(s0) = N(s0) at a jamming neighbour and N(s0)·(1 − 2y_s/h) where the run starts in half slipping (Eq. 18).
    """
    n_j = np.array(N, dtype=float, copy=True)
    c = height / 2 - y_s
    for seg in segments(y_s):
        idx = seg.order()
        start = idx[0]
        if seg.eq18:
            n_j[start] = N[start] * (1 - 2 * y_s[start] / height)  # Eq. 18
        c_mid = 0.5 * (c[idx[1:]] + c[idx[:-1]])
        integral = np.concatenate(([0.0], np.cumsum(np.diff(N[idx]) / c_mid)))  # Eq. 16–17
        n_j[idx] = c[idx] * (integral + n_j[start] / c[start])
    return n_j


def sliding_stress(N: np.ndarray, n_j: np.ndarray, y_s: np.ndarray, width: float, height: float,
                   levels: int = LEVELS) -> tuple[np.ndarray, np.ndarray]:
    """Frozen sliding-region stress σ_S at heights `level` (mm, 0 … h/2; σ_S is even in y) for every
    section, NaN outside the sliding region; returns (level, sigma_s) with sigma_s of shape (len(N), levels).

    ∂σ/∂s = −∂τ/∂y = 0 in the sliding region (Eq. 13), so σ_S at height y equals the boundary stress
    σ_J(±y_s) = N_J/A_J of the section where the slip boundary passed y (Eq. 14), or N(s0)/A on the part of a
    run that starts in half slipping (Eq. 18).
    """
    level = (np.arange(levels) + 0.5) * (height / 2 / levels)
    sigma_s = np.full((len(N), levels), np.nan)
    boundary = n_j / (width * (height - 2 * y_s))  # σ_J(±y_s), Eq. 10
    for seg in segments(y_s):
        idx = seg.order()
        frozen = np.full(levels, np.nan)
        if seg.eq18:
            frozen[level < y_s[idx[0]]] = N[idx[0]] / (width * height)  # Eq. 18
            sigma_s[idx[0]] = frozen
        for prev, cur in zip(idx[:-1], idx[1:], strict=True):
            lo, hi = y_s[prev], y_s[cur]
            entering = (level >= lo) & (level < hi)
            if entering.any():
                t = (level[entering] - lo) / (hi - lo)
                frozen[entering] = boundary[prev] + t * (boundary[cur] - boundary[prev])
            frozen[level >= hi] = np.nan
            sigma_s[cur] = frozen
    return level, sigma_s


def axial_residual(N: np.ndarray, n_j: np.ndarray, y_s: np.ndarray, level: np.ndarray,
                   sigma_s: np.ndarray, width: float, height: float) -> np.ndarray:
    """N − N_J − ∫σ_S·b dy per section (N): zero where the slip boundary only grows along the run, nonzero
    where y_s shrinks (Eq. 16 and the frozen-stress picture disagree there; see MODEL-NOTES)."""
    d = height / 2 / len(level)
    inside = np.clip((y_s[:, None] - (level[None, :] - d / 2)) / d, 0.0, 1.0)  # covered fraction of each cell
    values = np.where(np.isnan(sigma_s), 0.0, sigma_s)
    return N - n_j - 2 * width * d * np.sum(values * inside, axis=1)


def normal_stress(y: np.ndarray, N_J: float, M: float, y_s: float, width: float, height: float,
                  level: np.ndarray | None = None, sigma_s: np.ndarray | None = None) -> np.ndarray:
    """σ(y) in MPa at one section: Eq. 10 in the jamming region with K_J = −12M/(b(h + y_s)(h − 2y_s)²)
    (Eq. 12 in the notes' sign convention), the frozen σ_S(|y|) in the sliding region."""
    y = np.asarray(y, dtype=float)
    area_j = width * (height - 2 * y_s)
    k_j = -12 * M / (width * (height + y_s) * (height - 2 * y_s) ** 2)  # Eq. 12
    sigma = N_J / area_j + k_j * (y - np.sign(y) * y_s)  # Eq. 10
    if y_s > 0 and level is not None and sigma_s is not None:
        inside = np.abs(y) < y_s
        valid = ~np.isnan(sigma_s)
        if valid.any():
            frozen = np.interp(np.abs(y[inside]), level[valid], sigma_s[valid])
            sigma = np.where(inside, 0.0, sigma)
            sigma[inside] = frozen
    return sigma
