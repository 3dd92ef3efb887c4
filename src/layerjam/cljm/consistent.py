"""A continuum formulation consistent with its own physics, and its finite-n variant.

The paper's Eq. 10 gives each jammed block a linear normal stress whose slope is the beam's curvature. By
Jourawski's formula that stress carries a shear parabola with its vertex at the slip boundary, so the block
reaches μp at y_s when |Q| = (2/3)·μ·p·b·(h + y_s), and the bending stiffness that keeps M = M_J of Eq. 12
exactly is the secant law M = E·I_b(y_s)·κ with I_b = (b/12)(h + y_s)(h − 2y_s)². Its tangent is the blocks'
own bending stiffness b·t³/6 (t = h/2 − y_s): the couple of the block forces is capped by friction.

Both laws here are secant laws in the shear force q = |Q| of a section: κ = M·S(q) with the secant compliance
S(q) = ψ(q)/q, where ψ(q) = ∫₀^q dq'/(E·I_t(q')) accumulates the tangent compliance. Lengths mm, forces N,
stresses MPa, compliance 1/(N·mm²).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING
from .section import SectionLaw


@dataclass(frozen=True)
class ConsistentLaw:
    """The continuum consistent formulation: y_s from the vertex-at-boundary parabola, secant I_b stiffness,
    and the free-layer stiffness n·b·δ³/12 above the full-slip threshold μ·p·b·(h − 2δ/3)."""

    section: SectionLaw
    youngs_modulus: float

    @property
    def q_slip(self) -> float:
        return self.section.q_slip

    @property
    def q_full(self) -> float:
        """Shear force at which the outer interfaces slip too (y_s = h/2 − δ), N."""
        sec = self.section
        return sec.mu_p * sec.width * (sec.height - 2 * sec.delta / 3)

    def slip_boundary(self, q: np.ndarray) -> np.ndarray:
        """y_s = 3|Q|/(2μpb) − h between Q_slip and the full-slip threshold, mm."""
        sec = self.section
        q = np.abs(np.asarray(q, dtype=float))
        if sec.mu_p == 0:
            return np.full(q.shape, sec.y_s_max)
        y_s = 1.5 * q / (sec.mu_p * sec.width) - sec.height
        return np.clip(y_s, 0.0, sec.y_s_max)

    def state(self, q: np.ndarray) -> np.ndarray:
        q = np.abs(np.asarray(q, dtype=float))
        code = np.where(q <= self.q_slip, FULL_JAMMING, HALF_SLIPPING)
        return np.where(q >= self.q_full, FULL_SLIPPING, code).astype(np.int8)

    def blocks_inertia(self, y_s: np.ndarray) -> np.ndarray:
        """I_b = (b/12)(h + y_s)(h − 2y_s)², the stiffness that keeps M = M_J (Eq. 12), mm⁴."""
        return self.section.inertia(y_s, "blocks")

    def secant_compliance(self, q: np.ndarray) -> np.ndarray:
        """S(q) with κ = M·S(|Q|) on the virgin branch, 1/(N·mm²)."""
        q = np.abs(np.asarray(q, dtype=float))
        sec, E = self.section, self.youngs_modulus
        below = 1.0 / (E * self.blocks_inertia(self.slip_boundary(np.minimum(q, self.q_full))))
        if sec.mu_p == 0:
            return np.full(q.shape, 1.0 / (E * sec.layers * sec.width * sec.delta**3 / 12))
        free = sec.layers * sec.width * sec.delta**3 / 12
        psi_full = self.q_full * below  # ψ at the full-slip threshold
        with np.errstate(divide="ignore", invalid="ignore"):
            above = (psi_full + (q - self.q_full) / (E * free)) / q
        return np.where(q > self.q_full, above, below)

    def shear_stress(self, shear: np.ndarray, y: np.ndarray) -> np.ndarray:
        """τ(Q, y), MPa: Eq. 3 in full jamming, μp in the core and the vertex-at-boundary parabola in the blocks
        in half slipping; above the full-slip threshold μp inside and the outer layers' own parabola."""
        q = np.asarray(shear, dtype=float)
        y = np.asarray(y, dtype=float)
        sec = self.section
        qa, ay, sign = np.abs(q), np.abs(y), np.sign(q)
        y_s = self.slip_boundary(qa)
        t = sec.height / 2 - y_s
        eta = ay - y_s
        elastic = 1.5 * q / sec.area * (1 - 4 * y**2 / sec.height**2)  # Eq. 3
        # block: τ = (t − η)(μp/t + c·η/2); c = 2μp/t² puts the vertex at the boundary; above the threshold the
        # outer layer's own bending carries the rest: c = (|Q| − Q_couple)/I_own
        q_couple = sec.mu_p * sec.width * (sec.height / 2 + y_s)
        i_own = sec.layers * sec.width * sec.delta**3 / 12
        c = np.where(qa > self.q_full, (qa - q_couple) / i_own, 2 * sec.mu_p / t**2)
        block = (t - eta) * (sec.mu_p / t + c * eta / 2)
        core = np.where(qa > self.q_full, sec.mu_p + c * _layer_bump(ay, sec.delta, y_s), sec.mu_p)
        slipping = np.where(ay <= y_s, core, block)
        return np.where(qa <= self.q_slip, elastic, sign * slipping)


def _layer_bump(ay: np.ndarray, delta: float, y_s: np.ndarray) -> np.ndarray:
    """((δ/2)² − η²)/2 of each core layer about its own centroid (η the distance from it)."""
    offset = np.mod(ay - y_s, delta) - delta / 2
    return ((delta / 2) ** 2 - offset**2) / 2


@dataclass(frozen=True)
class DiscreteLaw:
    """The finite-n variant: the slip boundary snaps to the real interfaces of n layers, and the slipped core
    layers keep their own bending stiffness. Onsets: the mid-height interface(s) when Eq. 3 reaches μp there;
    then the next interface out when the block's shear τ(η) = (t − η)(μp/t + c·η/2) reaches μp at η = δ."""

    section: SectionLaw
    youngs_modulus: float
    onsets: np.ndarray = field(init=False)  # shear force at which each level of interfaces starts to slip, N
    levels: np.ndarray = field(init=False)  # |y| of that level, mm
    tangent: np.ndarray = field(init=False)  # tangent inertia after that onset, mm⁴
    psi: np.ndarray = field(init=False)  # ψ at that onset, 1/(N·mm)

    def __post_init__(self):
        sec = self.section
        b, h, d, n, mu_p, E = sec.width, sec.height, sec.delta, sec.layers, sec.mu_p, self.youngs_modulus
        first = 0.0 if n % 2 == 0 else d / 2
        levels = np.arange(first, h / 2 - d / 2, d)
        t = h / 2 - levels  # block thickness after each level's onset
        tangents = 2 * b * t**3 / 12 + np.round(2 * levels / d) * b * d**3 / 12  # the blocks' and core's own
        onsets = np.empty(levels.size)
        if levels.size:
            onsets[0] = sec.q_slip / (1 - 4 * levels[0] ** 2 / h**2) if mu_p > 0 else 0.0
            t_prev = t[1:] + d
            onsets[1:] = mu_p * b * (h / 2 + levels[1:] - d) + tangents[:-1] * 2 * mu_p / (t_prev * (t_prev - d))
        psi = np.concatenate(([onsets[0] / (E * sec.width * h**3 / 12)],
                              np.diff(onsets) / (E * tangents[:-1])))
        object.__setattr__(self, "onsets", onsets)
        object.__setattr__(self, "levels", levels)
        object.__setattr__(self, "tangent", tangents)
        object.__setattr__(self, "psi", np.cumsum(psi))

    @cached_property
    def gain(self) -> np.ndarray:
        """∂onsets/∂(limit of each level) for the curvature contact law, made on first use (the vacuum law needs
        none): G with onsets = G·L when interface level j slips at the friction limit L_j (MPa) instead of μp: the
        onsets above with μp of each slipped interface replaced by its own limit (docs/cljm.md), (m, m) in N/MPa.
        q_0 = L_0·(2/3)·b·h/(1 − 4y_0²/h²); after level k (block thickness t_k) the couple of the slipped
        interfaces b·Σ L_j·a_j (a_j the distance between the centroids either side, both halves) plus the own
        bending I_k·c with τ(δ) = (t − δ)(L_k/t + c·δ/2) = L_{k+1}."""
        sec = self.section
        b, h, d = sec.width, sec.height, sec.delta
        levels, m = self.levels, len(self.levels)
        even = sec.layers % 2 == 0
        t = h / 2 - levels
        inner = np.where((np.arange(m) == 0) & even, d, 2 * d)  # lever of a level inside the slipped core
        outer = np.where((np.arange(m) == 0) & even, h / 2, t + d)  # lever of the outermost slipped level
        gain = np.zeros((m, m))
        if m:
            gain[0, 0] = 2 * b * h / 3 / (1 - 4 * levels[0] ** 2 / h**2)
        for k in range(m - 1):
            gain[k + 1, :k] = b * inner[:k]
            own = self.tangent[k]
            gain[k + 1, k] = b * outer[k] + own * (2 / (t[k] * (t[k] - d)) - 2 / (d * (t[k] - d)))
            gain[k + 1, k + 1] = own * 2 / (d * (t[k] - d))
        return gain

    @property
    def q_slip(self) -> float:
        return float(self.onsets[0])

    @property
    def q_full(self) -> float:
        """Shear force at which the outermost interfaces slip, N."""
        return float(self.onsets[-1])

    def _level(self, q: np.ndarray) -> np.ndarray:
        """Index of the outermost slipped level (−1: none)."""
        return np.searchsorted(self.onsets, np.abs(q), side="right") - 1

    def slip_boundary(self, q: np.ndarray) -> np.ndarray:
        """|y| of the outermost slipped interface (0 also when none slips: see `state`), mm."""
        k = self._level(np.asarray(q, dtype=float))
        return np.where(k >= 0, self.levels[np.maximum(k, 0)], 0.0)

    def state(self, q: np.ndarray) -> np.ndarray:
        k = self._level(np.asarray(q, dtype=float))
        code = np.where(k < 0, FULL_JAMMING, HALF_SLIPPING)
        return np.where(k == len(self.onsets) - 1, FULL_SLIPPING, code).astype(np.int8)

    def secant_compliance(self, q: np.ndarray) -> np.ndarray:
        """S(q) = ψ(q)/q with ψ piecewise linear between onsets, 1/(N·mm²)."""
        q = np.abs(np.asarray(q, dtype=float))
        E = self.youngs_modulus
        k = self._level(q)
        kk = np.maximum(k, 0)
        psi = self.psi[kk] + (q - self.onsets[kk]) / (E * self.tangent[kk])
        with np.errstate(divide="ignore", invalid="ignore"):  # q = 0 past an onset only when μp = 0: the tangent
            secant = np.where(q > 0, psi / q, 1.0 / (E * self.tangent[kk]))
        solid = 1.0 / (E * self.section.width * self.section.height**3 / 12)
        return np.where(k < 0, solid, secant)

    def shear_stress(self, shear: np.ndarray, y: np.ndarray) -> np.ndarray:
        """τ(Q, y), MPa: Eq. 3 before the first onset; after it μp at every slipped interface, the block's
        parabola τ(η) = (t − η)(μp/t + c·η/2) and each core layer's own bending parabola, c = (|Q| − Q_c)/I_own."""
        q = np.asarray(shear, dtype=float)
        y = np.asarray(y, dtype=float)
        sec = self.section
        qa, ay, sign = np.abs(q), np.abs(y), np.sign(q)
        k = self._level(qa)
        kk = np.maximum(k, 0)
        y_k = self.levels[kk]
        t = sec.height / 2 - y_k
        c = (qa - sec.mu_p * sec.width * (sec.height / 2 + y_k)) / self.tangent[kk]
        eta = ay - y_k
        block = (t - eta) * (sec.mu_p / t + c * eta / 2)
        core = sec.mu_p + c * _layer_bump(ay, sec.delta, y_k)
        slipping = np.where(ay <= y_k, core, block)
        elastic = 1.5 * q / sec.area * (1 - 4 * y**2 / sec.height**2)  # Eq. 3
        return np.where(k < 0, elastic, sign * slipping)
