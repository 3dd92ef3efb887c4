"""The curvature contact law (`contact.ContactLaw`, kind 'curvature') in the CLJM: the finite-n and continuum
formulations with a friction limit L(y) = μ·max(p(y), 0) that follows the interface pressure
p = p_vac − κ(S(y) − f(y)·N)/b of the deformed section (docs/cljm.md, "The curvature contact law").

Both are local section laws with the section's own limits (carried along s from the end of zero moment), solved
per response by one fixed point on κ that both share (`fixed_point.CurvatureLaw`). Units: N, mm, MPa; compliance
1/(N·mm²).
"""

from __future__ import annotations

import numpy as np

from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING
from . import fast_contact
from .fixed_point import MEMORY, Carried, CurvatureLaw
from .responses import ConsistentFormulation, DiscreteFormulation
from .section import SectionLaw

__all__ = ["GRID", "MEMORY", "Carried", "CurvatureContinuumFormulation", "CurvatureDiscreteFormulation",
           "CurvatureLaw"]

#: continuum formulation: heights of the limit grid on 0 ≤ y ≤ h/2 − δ (the slip boundary's range); the
#: deflection changes by < 1e-5 relative from 65 to 257 (docs/cljm.md)
GRID = 33


class CurvatureDiscreteFormulation(CurvatureLaw, DiscreteFormulation):
    """The finite-n variant with the curvature contact law: each interface level j slips at its own limit
    L_j = μ·max(p_j, 0), p_j = p − κ·(S_j − f_j·N)/b with S_j the force of the sheets above it from this
    formulation's σ (`_layers_sigma` at the sheet centroids, whose force it is exactly: σ is linear within each
    sheet; tabulated per slip level, since σ is linear in N, M and κ). The onsets are `DiscreteLaw.gain` applied
    to the section's own carried limits, and ψ and S(q) follow from them as in the vacuum law."""

    def __init__(self, section: SectionLaw, youngs_modulus: float, contact, tolerance: float = 1e-6,
                 iterations: int = 50):
        super().__init__(section, youngs_modulus)
        self._fixed_point(contact, tolerance, iterations)
        n, d, h = section.layers, section.delta, section.height
        model, E = self.model, youngs_modulus
        self.heights = model.levels
        upper = np.rint((model.levels + h / 2) / d).astype(int) - 1  # interface (0 at the bottom) of level j
        self.fraction = ((n - 1 - upper) / n)[:, None]  # f_j of that interface
        # S_j = T_N·N + T_M·M + T_κ·κ at slip level k (row k + 1), from the sheets' forces at unit N, M, κ
        centres = -h / 2 + (np.arange(n) + 0.5) * d
        levels = np.arange(-1, len(model.levels))[:, None]
        table = []
        for unit in np.eye(3):
            forces = self._layers_sigma(centres[None, :], *unit, 0.0, levels) * section.width * d
            table.append(np.cumsum(forces[:, ::-1], axis=1)[:, ::-1][:, upper + 1].T)
        self.table = np.concatenate(table)  # (3m, levels + 1): N per N, N·mm and 1/mm
        self.table_less_fn = self.table.copy()  # S_j − f_j·N per N in its first m rows
        self.table_less_fn[:len(model.levels)] -= self.fraction
        # ψ(q) = Σ_{i ≤ k} onset_i·d_i + q·c_k past onset k, c = 1/(E·I_k) the tangent compliances
        self.tangent_compliance = 1.0 / (E * model.tangent)
        self.steps = np.concatenate([[self.solid], self.tangent_compliance[:-1]]) - self.tangent_compliance  # d
        self.params = fast_contact.discrete_params(self)
        self.boundaries = np.concatenate([[0.0], model.levels])  # y_s of slip level k at k + 1 (mm)

    def _limits(self, N, M, kappa, slip):
        """μ·max(p_j, 0) with p_j of `_pressure`, the f_j·N term folded into the table: p − κ·(S_j − f_j·N)/b."""
        m = self.heights.size
        rows = np.take(self.table_less_fn, slip + 1, axis=1)  # (3m, sections)
        c = (-self.contact.friction / self.law.width) * kappa
        out = rows[:m] * (c * N)
        out += rows[m:2 * m] * (c * M)
        out += rows[2 * m:] * (c * kappa)
        out += self.contact.friction * self.contact.pressure
        return np.maximum(out, 0.0, out=out)

    def _levels_at(self, heights):
        """The indices of the levels at |y| = `heights` (mm; the interfaces' heights)."""
        return np.argmin(np.abs(self.heights[:, None] - heights), axis=0)

    def _pressure(self, N, M, kappa, slip, heights=None):
        m = self.heights.size
        j = np.arange(m) if heights is None else self._levels_at(heights)
        rows = np.take(self.table, slip + 1, axis=1)  # (3m, sections)
        above = rows[j] * N + rows[m + j] * M + rows[2 * m + j] * kappa
        return self.contact.pressure_at(kappa, above, N, self.fraction[j])

    def _secant(self, q, limits):
        """S(q) = ψ(q)/q and the slip level with the onsets of `DiscreteLaw.gain` at the carried limits (made
        non-decreasing: a level whose onset falls below the one inside it slips with it)."""
        model = self.model
        onsets = model.onsets[:, None] + model.gain @ (limits - self.law.mu_p)
        np.maximum.accumulate(np.maximum(onsets, 0.0, out=onsets), axis=0, out=onsets)
        level = np.sum(onsets <= q, axis=0) - 1
        kk = np.maximum(level, 0)
        tangent = self.tangent_compliance[kk]
        psi = np.cumsum(onsets * self.steps[:, None], axis=0)[kk, np.arange(q.size)] + q * tangent
        positive = q > 0  # q = 0 past an onset only when μp = 0: the tangent there
        secant = np.where(positive, psi / np.where(positive, q, 1.0), tangent)
        return np.where(level < 0, self.solid, secant), level

    def _code(self, slip):
        code = np.where(slip < 0, FULL_JAMMING, HALF_SLIPPING)
        return np.where(slip == len(self.model.onsets) - 1, FULL_SLIPPING, code).astype(np.int8)

    def _boundary(self, slip):
        return self.boundaries[slip + 1]  # 0 at −1 (jammed), else the level's |y|

    def _tangent(self, slip):
        return np.where(slip >= 0, self.tangent_compliance[np.maximum(slip, 0)], self.solid)

    def _jammed(self, size):
        return np.full(size, -1)

    def _vacuum_slip(self, q):
        return self.model._level(q)


class CurvatureContinuumFormulation(CurvatureLaw, ConsistentFormulation):
    """The continuum formulation with the curvature contact law, the n → ∞ limit of the finite-n one
    (docs/cljm.md derives it). Each height y slips at L(y) = μ·max(p(y), 0) with the σ of Eq. 10 (blocks
    σ = N/(bh) + K_J(|y| − y_s)·sign y, core N/(bh); K_J = −Eκ below the full-slip threshold, Eq. 12), whose
    force above y gives p(y) = p − κ(S(y) − f(y)·N)/b = p + E·κ²·(t² − (|y| − y_s)₊²)/2, t = h/2 − y_s.
    With the carried limit L̄(y) on a grid of `GRID` heights 0 ≤ y ≤ h/2 − δ the vertex-at-boundary blocks
    become blocks whose shear parabola is tangent to L̄ at y_s, so the slip boundary reaches y_s at
        q(y_s) = b·∫_{−y_s}^{y_s} L̄ dy + (4/3)·b·L̄(y_s)·t + (1/3)·b·L̄'(y_s)·t²
    ((2/3)·μ·p·b·(h + y_s) when L̄ = μp), made non-decreasing; ψ(q) = ∫dq/(E·b·t³/6) (the blocks' own bending)
    exactly for q piecewise linear between grid heights, and above the last height the n free layers."""

    mixed_slip = True

    def __init__(self, section: SectionLaw, youngs_modulus: float, contact, tolerance: float = 1e-6,
                 iterations: int = 50, grid: int = GRID):
        super().__init__(section, youngs_modulus)
        self._fixed_point(contact, tolerance, iterations)
        h, b = section.height, section.width
        self.heights = np.linspace(0.0, section.y_s_max, grid)
        self.dy = self.heights[1] - self.heights[0]
        self.t = (h / 2 - self.heights)[:, None]  # block thickness at each grid height, mm
        self.fraction = self.t / h  # f(y) = (h/2 − y)/h
        # ψ between grid heights i − 1 and i per unit dq/dy: ∫ 6/(E·b·t³) dy = 3/(E·b)·(1/t_i² − 1/t_{i−1}²)
        self.psi_rate = 3 / (youngs_modulus * b)
        self.psi_step = self.psi_rate / self.dy * np.diff(1 / self.t**2, axis=0)
        self.block = 4 / 3 * b * self.t
        self.bend_central = b * self.t**2 / 3 * (0.5 / self.dy)  # (1/3)·b·t² over the differences' 2Δy
        self.free = 1.0 / (youngs_modulus * section.layers * b * section.delta**3 / 12)
        unit = np.eye(grid)
        self.psi_map = self._psi_rows(unit)
        onset_map = self._onset_rows(unit)
        self.onset_psi = np.concatenate([onset_map, self.psi_map @ onset_map])  # (2·grid, grid)
        self.params = fast_contact.continuum_params(self)

    def _limits(self, N, M, kappa, slip):
        """μ·max(p(y), 0) with p(y) of `_pressure`, its f·N terms cancelled: p − κ·K_J·b·(t² − (y − y_s)₊²)/(2b)."""
        h = self.law.height
        y_s = np.maximum(slip, 0.0)
        half_k = -6 * M / ((h + y_s) * (h - 2 * y_s) ** 2)  # K_J·b/2, N/mm³ (Eq. 12)
        out = self.heights[:, None] - y_s
        np.maximum(out, 0.0, out=out)
        out *= out
        np.subtract((h / 2 - y_s) ** 2, out, out=out)
        out *= (-self.contact.friction / self.law.width) * kappa * half_k
        out += self.contact.friction * self.contact.pressure
        return np.maximum(out, 0.0, out=out)

    def _pressure(self, N, M, kappa, slip, heights=None):
        """p(y) with S(y) = f·N + K_J·b·(t² − (y − y_s)₊²)/2 of Eq. 10 with N_J/A_J → N/(bh) (uniform: it cancels
        against f·N) and K_J = −12M/(b(h + y_s)(h − 2y_s)²) (Eq. 12; = −Eκ below the full-slip threshold)."""
        h = self.law.height
        y = (self.heights if heights is None else np.asarray(heights))[:, None]
        fraction = (h / 2 - y) / h  # f(y)
        y_s = np.maximum(slip, 0.0)
        half_k = -6 * M / ((h + y_s) * (h - 2 * y_s) ** 2)  # K_J·b/2, N/mm³
        above = np.maximum(y - y_s, 0.0)  # η₊, then S(y) of Eq. 10 integrated above y, in place (all steps at once)
        above *= above
        np.subtract((h / 2 - y_s) ** 2, above, out=above)
        above *= half_k
        above += fraction * N
        return self.contact.pressure_at(kappa, above, N, fraction)

    def onsets(self, limits):
        """(q(y), ψ(y)) at the grid heights for carried limits (heights, sections): the shear force at which the
        slip boundary reaches each height (N, non-decreasing) and ψ there (1/(N·mm)). Both are linear in the limits
        while the onsets rise: one product with the matrix of `_onset_rows` and `_psi_rows`."""
        m = self.heights.size
        both = self.onset_psi @ limits
        onset, psi = both[:m], both[m:]
        if np.any(onset[1:] < onset[:-1]):  # made non-decreasing
            onset = np.maximum.accumulate(onset, axis=0)
            psi = self.psi_map @ onset
        return onset, psi

    def _onset_rows(self, limits):
        """The onsets before they are made non-decreasing, linear in the limits (heights, ...)."""
        onset = np.empty_like(limits)  # b·∫_{−y}^{y} L̄ dy (trapezoid) ...
        onset[0] = 0.0
        np.add(limits[1:], limits[:-1], out=onset[1:])
        onset[1:] *= self.law.width * self.dy
        np.cumsum(onset[1:], axis=0, out=onset[1:])
        onset += limits * self.block  # ... + (4/3)·b·L̄·t + (1/3)·b·L̄'·t², L̄'(y): 0 at mid-height (L̄ is even),
        onset[1:-1] += (limits[2:] - limits[:-2]) * self.bend_central[1:-1]  # central inside, one-sided at the top
        onset[-1] += (3 * limits[-1] - 4 * limits[-2] + limits[-3]) * self.bend_central[-1, 0]
        return onset

    def _psi_rows(self, onset):
        """ψ at the grid heights for non-decreasing onsets (heights, ...), linear in them."""
        psi = np.empty_like(onset)
        psi[0] = onset[0] * self.solid
        np.cumsum(np.diff(onset, axis=0) * self.psi_step, axis=0, out=psi[1:])
        psi[1:] += psi[0]
        return psi

    def _secant(self, q, limits):
        onset, psi = self.onsets(limits)
        inv_t2, dy, m = 1 / self.t**2, self.dy, self.heights.size
        k = np.sum(onset <= q, axis=0) - 1
        kk, up = np.clip(k, 0, m - 1), np.clip(k + 1, 0, m - 1)
        cols = np.arange(q.size)
        at, nxt = onset[kk, cols], onset[up, cols]
        with np.errstate(divide="ignore", invalid="ignore"):
            y_s = np.where(k < m - 1, self.heights[kk] + (q - at) / (nxt - at) * dy, self.heights[-1])
            rate = (nxt - at) / dy
            inside = psi[kk, cols] + rate * self.psi_rate * (1 / (self.law.height / 2 - y_s) ** 2 - inv_t2[kk, 0])
            full = psi[-1] + (q - onset[-1]) * self.free
            secant = np.where(k < m - 1, inside, full) / q
        return np.where(k < 0, self.solid, secant), np.where(k < 0, -1.0, y_s)

    def _code(self, slip):
        code = np.where(slip < 0, FULL_JAMMING, HALF_SLIPPING)
        return np.where(slip >= self.heights[-1], FULL_SLIPPING, code).astype(np.int8)

    def _boundary(self, slip):
        return np.maximum(slip, 0.0)

    def _tangent(self, slip):
        blocks = 2 * self.psi_rate / (self.law.height / 2 - np.maximum(slip, 0.0)) ** 3  # 1/(E·b·t³/6)
        return np.where(slip < 0, self.solid, np.where(slip >= self.heights[-1], self.free, blocks))

    def _jammed(self, size):
        return np.full(size, -1.0)

    def _vacuum_slip(self, q):
        return self.model.slip_boundary(q)
