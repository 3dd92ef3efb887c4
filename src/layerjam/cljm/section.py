"""The CLJM section law (Section 3.2 of the paper, Eq. 3–9, 20): critical shear forces, the slip boundary
y_s(Q), the section state and the shear stress τ(y) through the height, vectorised over any shape.

Units: forces N, lengths mm, stresses MPa. y runs from −h/2 (bottom) to h/2 (top).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING


@dataclass(frozen=True)
class SectionLaw:
    """Section of width b, height h (mm) made of n layers, friction μ, vacuum pressure p (MPa)."""

    width: float
    height: float
    layers: int
    friction: float
    pressure: float

    @classmethod
    def of(cls, problem) -> SectionLaw:
        beam = problem.beam
        return cls(beam.width, beam.height, beam.layers, beam.friction, problem.pressure)

    @property
    def delta(self) -> float:
        """Layer thickness δ = h/n, mm."""
        return self.height / self.layers

    @property
    def mu_p(self) -> float:
        """Largest interlayer shear stress μ·p, MPa."""
        return self.friction * self.pressure

    @property
    def q_slip(self) -> float:
        """Shear force at which the mid-height starts to slip, N."""
        return 2.0 / 3.0 * self.mu_p * self.width * self.height  # Eq. 5

    @property
    def q_max(self) -> float:
        """Shear force at which only the outer layers stay jammed (y_s = h/2 − δ), N."""
        h, d = self.height, self.delta
        return self.mu_p * self.width * (3 * h**2 - 6 * d * h + 4 * d**2) / (3 * (h - d))  # Eq. 6

    @property
    def y_s_max(self) -> float:
        """Slip boundary in full slipping, h/2 − δ, mm."""
        return self.height / 2 - self.delta

    @property
    def q_admissible(self) -> float:
        """Largest |Q| for which the full-slipping quadratic keeps |τ| ≤ μp, N (see MODEL-NOTES)."""
        return self.mu_p * self.width * (self.height - 2 * self.delta / 3)

    def slip_boundary(self, shear: np.ndarray) -> np.ndarray:
        """y_s(Q) ≥ 0 in mm: 0 in full jamming, Eq. 9 in half slipping, h/2 − δ in full slipping."""
        q = np.abs(np.asarray(shear, dtype=float))
        a, scale, top = self.eq9
        if scale == 0:
            return np.full(q.shape, top)
        # Eq. 9 with |Q|: ≤ 0 below Q_slip, and above h/2 − δ exactly from Q_max on (it is increasing);
        # 3·(3|Q| − a)·(|Q| + a) written as excess·(excess + 4a), in place (the solver calls it in every iteration)
        excess = np.multiply(q, 3.0, out=np.empty(q.shape))  # an array also for a scalar Q
        excess -= a
        y_s = np.maximum(excess, 0.0, out=np.empty(q.shape))
        y_s *= excess + 4 * a
        np.sqrt(y_s, out=y_s)
        y_s += excess
        y_s /= scale
        np.maximum(y_s, 0.0, out=y_s)
        return np.minimum(y_s, top, out=y_s)[()]  # [()]: a scalar for a scalar Q, as numpy gives

    @cached_property
    def eq9(self) -> tuple[float, float, float]:
        """The constants of Eq. 9: a = 2μpA (N), 8μpb (N/mm) and h/2 − δ (mm); kept, `slip_boundary` is called
        several times per load step."""
        return 2 * self.mu_p * self.area, 8 * self.mu_p * self.width, self.y_s_max

    @property
    def area(self) -> float:
        return self.width * self.height

    def state(self, shear: np.ndarray) -> np.ndarray:
        """Section state code per shear force: FULL_JAMMING, HALF_SLIPPING or FULL_SLIPPING."""
        q = np.abs(np.asarray(shear, dtype=float))
        if self.mu_p == 0:
            return np.full(q.shape, FULL_SLIPPING, dtype=np.int8)
        code = np.where(q >= self.q_max, FULL_SLIPPING, HALF_SLIPPING)
        return np.where(q <= self.q_slip, FULL_JAMMING, code).astype(np.int8)  # Q_slip = Q_max when n = 2

    def shear_stress(self, shear: np.ndarray, y: np.ndarray) -> np.ndarray:
        """τ(Q, y) in MPa; `shear` (N) and `y` (mm) broadcast against each other (Eq. 3, 4, 7, 8)."""
        q = np.asarray(shear, dtype=float)
        y = np.asarray(y, dtype=float)
        h, mu_p = self.height, self.mu_p
        qa, ay = np.abs(q), np.abs(y)
        sign = np.sign(q)
        y_s = self.slip_boundary(q)
        r2 = 4 * y**2 / h**2
        jam = 1.5 * q / self.area * (1 - r2)  # Eq. 3
        with np.errstate(divide="ignore", invalid="ignore"):
            outer = sign * mu_p * (1 - r2) / (1 - 4 * y_s**2 / h**2)  # Eq. 7, third line (Eq. 4)
        full = sign * self._full_slip_quadratic(qa, ay)  # Eq. 7, fourth line, even in y
        core = sign * mu_p
        slipping = np.where(ay <= y_s, core, np.where(qa >= self.q_max, full, outer))
        return np.where(qa <= self.q_slip, jam, slipping)

    def _full_slip_quadratic(self, qa: np.ndarray, ay: np.ndarray) -> np.ndarray:
        """|τ| in the outer jamming layer in full slipping (Eq. 8): the quadratic with τ(h/2) = 0,
        τ(y_s) = μp and ∫τ·b dy = |Q|, written about y_s (t = |y| − y_s) so that it stays accurate when the
        layer is thin; it is the same polynomial as c2·y² + c1·y + c0 of Eq. 8 with c2's sign corrected."""
        mu_p, ys = self.mu_p, self.y_s_max
        d = self.height / 2 - ys
        rest = qa / (2 * self.width) - mu_p * ys  # ∫ over the outer layer of τ dy
        a2 = (3 * mu_p * d - 6 * rest) / d**3
        a1 = -(mu_p + a2 * d**2) / d
        t = ay - ys
        return mu_p + a1 * t + a2 * t**2

    def inertia(self, y_s: np.ndarray, kind: str = "paper") -> np.ndarray:
        """Bending inertia of the section at slip boundary y_s, mm⁴.

        kind "paper": Eq. 20 with the factor b restored, the jamming region's second moment;
        kind "blocks": (b/12)(h + y_s)(h − 2y_s)², the stiffness implied by Eq. 10 and Eq. 12.
        """
        y_s = np.asarray(y_s, dtype=float)
        b, h = self.width, self.height
        if kind == "paper":  # Eq. 20: b·h³/12 if y_s = 0, which the second line gives there too
            return 2 * b / 3 * ((h / 2) ** 3 - y_s**3)
        if kind == "blocks":
            return b / 12 * (h + y_s) * (h - 2 * y_s) ** 2  # Eq. 12
        raise ValueError(f"inertia kind must be 'paper' or 'blocks', got {kind!r}")
