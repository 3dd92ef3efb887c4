"""The contact law of the interfaces between the sheets: the pressure that presses them and the friction limit
it gives (docs/large-deflections.md derives it). One object, called by the layer-wise model (both geometries)
and by any continuum formulation with section values.

- "vacuum": p_k = p, the friction limit μ·p of the paper and of every model so far;
- "curvature": the pressure from the normal equilibrium of the curved sub-stack on one side of interface k,

      p_k = p − κ·(S_k − f_k·N)/b,

  κ the curvature (1/mm, CCW positive, = w'' in small geometry), S_k the axial force of the sheets above the
  interface (N, tension positive), N the axial force of the whole section and f_k the fraction of the height
  above the interface (the sub-stack's share of the section's shear force, whose gradient balances κ·N). The same
  value comes out of the sub-stack below. Under a downward tip force (κ < 0, upper sheets in tension) p_k > p.
  The friction limit is μ·max(p_k, 0); where p_k ≤ 0 the sheets would separate and the law reports it.

Units: MPa, N, mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError

KINDS = ("vacuum", "curvature")


@dataclass(frozen=True)
class ContactLaw:
    """Contact law `kind` ('vacuum' | 'curvature') for friction μ, vacuum p (MPa) and width b (mm)."""

    kind: str
    friction: float
    pressure: float
    width: float

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError("contact_pressure", f"must be one of {', '.join(KINDS)}, got {self.kind!r}")

    @classmethod
    def of(cls, problem, kind: str = "vacuum") -> ContactLaw:
        return cls(kind, problem.beam.friction, problem.pressure, problem.beam.width)

    @property
    def curved(self) -> bool:
        """Whether the pressure depends on the deformation (the friction limit must be iterated)."""
        return self.kind == "curvature" and self.friction > 0

    def pressure_at(self, kappa, above, total=0.0, fraction=0.0) -> np.ndarray:
        """Interface pressure p_k (MPa) for curvature κ (1/mm), axial force above the interface S_k (N), section
        axial force N (N) and height fraction f_k above the interface; arrays broadcast."""
        above = np.asarray(above, dtype=float)
        if self.kind == "vacuum":
            return np.full(np.broadcast(above, kappa, total, fraction).shape, self.pressure)
        return self.pressure - np.asarray(kappa) * (above - np.asarray(fraction) * total) / self.width

    def limit(self, kappa, above, total=0.0, fraction=0.0) -> np.ndarray:
        """Friction limit μ·max(p_k, 0), MPa (never negative)."""
        return self.friction * np.maximum(self.pressure_at(kappa, above, total, fraction), 0.0)

    def stack_pressure(self, kappa: np.ndarray, layer_forces: np.ndarray) -> np.ndarray:
        """p_k (MPa) at the n − 1 interfaces of a stack of n sheets (0 at the bottom) with axial forces
        `layer_forces` (n, points; N) and curvature κ (points; 1/mm): shape (n − 1, points)."""
        forces = np.asarray(layer_forces, dtype=float)
        n = forces.shape[0]
        above = np.cumsum(forces[::-1], axis=0)[::-1][1:]  # S_k = Σ_{j > k} N_j
        fraction = ((n - 1 - np.arange(n - 1)) / n)[:, None]
        return self.pressure_at(np.asarray(kappa)[None, :], above, forces.sum(axis=0)[None, :], fraction)

    def friction_limit(self) -> float:
        """μ·p, MPa: the limit of the vacuum law and of the curvature law on a straight, unloaded stack."""
        return self.friction * self.pressure


def force_above(y: np.ndarray, sigma: np.ndarray, width: float, heights) -> np.ndarray:
    """S(y_k) = ∫_{y_k}^{top} σ·b dy (N) of a section whose axial stress σ (MPa) is sampled at increasing
    heights y (mm, last axis; linear between samples, jumps as repeated heights), at each height y_k: what a
    continuum formulation passes to `ContactLaw.limit` as `above`."""
    y = np.asarray(y, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    segment = 0.5 * (sigma[..., 1:] + sigma[..., :-1]) * np.diff(y) * width
    top = np.concatenate([np.cumsum(segment[..., ::-1], axis=-1)[..., ::-1],
                          np.zeros(segment.shape[:-1] + (1,))], axis=-1)  # ∫ from y_j to the top
    out = []
    for yk in np.atleast_1d(heights):
        j = int(np.clip(np.searchsorted(y, yk, side="right") - 1, 0, y.size - 2))
        t = (yk - y[j]) / (y[j + 1] - y[j]) if y[j + 1] > y[j] else 0.0
        sk = sigma[..., j] + t * (sigma[..., j + 1] - sigma[..., j])
        out.append(top[..., j + 1] + 0.5 * (sk + sigma[..., j + 1]) * (y[j + 1] - yk) * width)
    return np.stack(out, axis=-1)
