"""The curvature contact law (`contact.ContactLaw`, kind 'curvature') in the CLJM: formulations whose friction
limit follows the interface pressure p_k = p − κ(S_k − f_k·N)/b of the deformed section (docs/cljm.md).
Units: N, mm, MPa."""

from __future__ import annotations

import numpy as np

from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING
from .formulations import DiscreteFormulation
from .section import SectionLaw


class CurvatureDiscreteFormulation(DiscreteFormulation):
    """The finite-n variant with the curvature contact law (`contact.ContactLaw`, kind 'curvature'): each
    interface level j slips at its own limit L_j = μ·max(p_j, 0), p_j = p − κ·(S_j − f_j·N)/b with S_j the force
    of the sheets above it from this formulation's σ (`_layers_sigma` at the sheet centroids, whose force it is
    exactly: σ is linear within each sheet). A local section law: the onsets and ψ of `DiscreteLaw.section_law`
    with the section's own limits, found per section by a staggered fixed point (limits from the last iterate's
    κ and slip level) until no limit moves by more than `tolerance`·μp, at most `iterations` times.
    Monotonic load paths only (no Masing branches)."""

    def __init__(self, section: SectionLaw, youngs_modulus: float, contact, tolerance: float = 1e-6,
                 iterations: int = 50):
        super().__init__(section, youngs_modulus)
        self.contact, self.tolerance, self.iterations = contact, tolerance, iterations
        n, d, h = section.layers, section.delta, section.height
        self.centres = -h / 2 + (np.arange(n) + 0.5) * d
        self.upper = np.rint((self.model.levels + h / 2) / d).astype(int) - 1  # interface (0 at the bottom) of level j
        self.last = None  # (pressure (sections, m), level, iterations) of the last response
        self.pressures: list[np.ndarray] = []  # per accepted state, (levels, sections), MPa
        self.loads: list[float] = []
        self.worst_iterations = 0
        self.unconverged: list[float] = []

    def pressure(self, N, M, kappa, q, level) -> np.ndarray:
        """p_j (MPa) at every interface level of every section, shape (sections, m)."""
        sigma = self._layers_sigma(self.centres[None, :], *(v[:, None] for v in (N, M, kappa, q, level)))
        forces = sigma * self.law.width * self.law.delta  # each sheet's axial force, N
        return self.contact.stack_pressure(kappa, forces.T)[self.upper].T

    @staticmethod
    def carried(limits, M):
        """The limit each section's sheet forces have accumulated: L̄ = ∫L·|dM| / ∫|dM| from the end of zero
        moment (the free end, a support) to the section (sheets slipped all the way, dF/ds = b·L), the local L
        where |M| = 0; (sections, m) MPa. With a uniform L it is L."""
        dm = np.abs(np.diff(M))[:, None]
        segment = 0.5 * (limits[1:] + limits[:-1]) * dm
        left = np.concatenate([np.zeros((1, limits.shape[1])), np.cumsum(segment, axis=0)])
        w_left = np.concatenate([[0.0], np.cumsum(dm[:, 0])])[:, None]
        right, w_right = left[-1] - left, w_left[-1] - w_left
        free = np.abs(M[[0, -1]]) <= 1e-12 * max(float(np.max(np.abs(M))), 1e-300)
        use_right = free[1] & (~free[0] | (w_right < w_left)) if free.any() else w_right < w_left
        area, weight = np.where(use_right, right, left), np.where(use_right, w_right, w_left)
        with np.errstate(divide="ignore", invalid="ignore"):
            mean = area / weight
        return np.where(weight > 0, mean, limits)

    def response(self, Q, M, old, origin, N=None):
        q = np.maximum(self.measure(Q, origin), old["q_eff"])
        N = np.zeros_like(q) if N is None else N
        kappa, level = old["kappa"], self.model._level(q)
        limits = None
        for iteration in range(1, self.iterations + 1):  # noqa: B007 (kept: the count) staggered: p_k from the last iterate
            p = self.pressure(N, M, kappa, q, level)
            new = self.contact.friction * np.maximum(p, 0.0)  # never a negative limit
            onsets, psi = self.model.section_law(self.carried(new, M))
            compliance, level = self.model.section_secant(q, onsets, psi)
            kappa = origin.kappa + (M - origin.M) * compliance
            if limits is not None and np.max(np.abs(new - limits)) <= self.tolerance * self.law.mu_p:
                converged = True
                break
            limits = new
        else:
            converged = False
        self.last = (p, level, iteration, converged)
        y_s = np.where(level >= 0, self.model.levels[np.maximum(level, 0)], 0.0)
        return kappa, y_s, q, compliance

    def section_state(self, state):
        if self.last is None:  # the unloaded start
            return self.state(state["q_eff"])
        level = self.last[1]
        code = np.where(level < 0, FULL_JAMMING, HALF_SLIPPING)
        return np.where(level == len(self.model.onsets) - 1, FULL_SLIPPING, code).astype(np.int8)

    def record(self, state, alpha):
        if self.last is None:  # the unloaded start: p_k = p
            p = np.full((len(self.model.levels), state["M"].size), self.contact.pressure)
        else:
            p, _, iterations, converged = self.last
            p = p.T
            self.worst_iterations = max(self.worst_iterations, iterations)
            if not converged:
                self.unconverged.append(alpha)
        self.pressures.append(p.copy())
        self.loads.append(alpha)

    def review(self, fields, at):
        flags, extras = super().review(fields, at)
        pressure = np.array(self.pressures)  # (steps, levels, sections)
        separated = np.argwhere(pressure <= 0)
        if separated.size:
            step, level, section = separated[0]
            flags.append(f"the sheets would separate (p_k ≤ 0, friction limit 0 there) at interface level "
                         f"|y| = {self.model.levels[level]:.4g} mm, section {section}, from {at(step)}")
        if self.unconverged:
            flags.append(f"the curvature-pressure fixed point did not converge in {self.iterations} iterations "
                         f"at {len(self.unconverged)} steps, first at load factor {self.unconverged[0]:.4g}")
        interface_y = -self.law.height / 2 + self.law.delta * np.arange(1, self.law.layers)  # bottom to top
        level = np.argmin(np.abs(np.abs(interface_y)[:, None] - self.model.levels[None, :]), axis=1)
        extras.update(pressure=pressure[:, level, :], interface_y=interface_y,  # the layers model's layout
                      pressure_iterations=self.worst_iterations)
        return flags, extras
