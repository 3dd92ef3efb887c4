"""The section responses the CLJM solver can use: the paper's tangent law, and the consistent and finite-n
secant laws. Each gives the slip boundary, the section state and τ(y) from a shear force, its compliance,
and σ(y) at the recorded stations. Units: N, mm, MPa; compliance 1/(N·mm²)."""

from __future__ import annotations

import numpy as np

from .consistent import ConsistentLaw, DiscreteLaw
from .normal import axial_residual, jamming_axial_force, normal_stress, sliding_stress
from .section import SectionLaw


class PaperFormulation:
    """The paper's CLJM: y_s of Eq. 9, the tangent law dκ = dM/(E·I_J) with I_J of Eq. 20 (or 'blocks')."""

    secant = False

    def __init__(self, section: SectionLaw, youngs_modulus: float, inertia: str):
        self.law, self.E, self.inertia = section, youngs_modulus, inertia
        self.q_slip, self.q_max = section.q_slip, section.q_max

    def slip_boundary(self, q):
        return self.law.slip_boundary(q)  # Eq. 9

    def state(self, q):
        return self.law.state(q)

    def shear_stress(self, q, y):
        return self.law.shear_stress(q, y)  # Eq. 3, 7, 8

    def compliance(self, y_s):
        """Tangent 1/(E·I_J) at slip boundary y_s (Eq. 20)."""
        return 1.0 / (self.E * self.law.inertia(y_s, self.inertia))

    def normal_stress(self, s, stations, grids, N, M, kappa, y_s, station_q):
        """σ(y) at each station (lists of arrays), and a snapshot of N_J and the axial residual along s."""
        return eq10_profiles(self.law, s, stations, grids, N, M, y_s, [self.slip_boundary(q) for q in station_q])


    def sigma_field(self, y, N, M, kappa, q_eff):
        """σ (MPa) on heights y (mm) at every section, shape (sections, len(y)), for the energy balance: Eq. 10
        with N_J of Eq. 16–18 and the sliding region at the local boundary stress N_J/A_J (the frozen stress
        of Eq. 13–14 where N_J does not vary along s, e.g. wherever N = 0)."""
        b, h = self.law.width, self.law.height
        y_s = self.slip_boundary(q_eff)[:, None]
        n_j = jamming_axial_force(N, y_s[:, 0], h)[:, None]
        k_j = -12 * M[:, None] / (b * (h + y_s) * (h - 2 * y_s) ** 2)  # Eq. 12
        jammed = np.abs(y) >= y_s
        return n_j / (b * (h - 2 * y_s)) + np.where(jammed, k_j * (y - np.sign(y) * y_s), 0.0)  # Eq. 10


class ConsistentFormulation(PaperFormulation):
    """Vertex-at-boundary blocks: |Q| = (2/3)μpb(h + y_s), secant M = E·I_b(y_s)·κ (Eq. 12 kept exactly)."""

    secant = True

    def __init__(self, section: SectionLaw, youngs_modulus: float):
        self.law, self.E = section, youngs_modulus
        self.model = ConsistentLaw(section, youngs_modulus)
        self.q_slip, self.q_max = self.model.q_slip, self.model.q_full

    def slip_boundary(self, q):
        return self.model.slip_boundary(q)

    def state(self, q):
        return self.model.state(q)

    def shear_stress(self, q, y):
        return self.model.shear_stress(q, y)

    def secant_compliance(self, q):
        return self.model.secant_compliance(q)


class DiscreteFormulation(ConsistentFormulation):
    """The finite-n variant: slip boundary on the real interfaces, the slipped core's own bending kept."""

    def __init__(self, section: SectionLaw, youngs_modulus: float):
        self.law, self.E = section, youngs_modulus
        self.model = DiscreteLaw(section, youngs_modulus)
        self.q_slip, self.q_max = self.model.q_slip, self.model.q_full

    def sigma_field(self, y, N, M, kappa, q_eff):
        """σ (MPa) on heights y (mm) at every section, shape (sections, len(y))."""
        return self._layers_sigma(np.asarray(y)[None, :], *(np.asarray(v, dtype=float)[:, None]
                                                             for v in (N, M, kappa, q_eff)))

    def _layers_sigma(self, y, n_s, m_s, k_s, q):
        """σ(y) of the layers for section values N, M, κ and shear measure q (broadcasting), MPa."""
        law, model = self.law, self.model
        b, h, d = law.width, law.height, law.delta
        level = model._level(q)
        kk = np.maximum(level, 0)
        ys = model.levels[kk]
        t = h / 2 - ys
        force = (self.E * model.tangent[kk] * k_s - m_s) / (ys + h / 2)
        in_block = np.abs(y) > ys
        centre = np.where(in_block, np.sign(y) * (ys + t / 2), -h / 2 + (np.floor((y + h / 2) / d) + 0.5) * d)
        layered = n_s / (b * h) - self.E * k_s * (y - centre) + np.where(in_block, np.sign(y) * force / (b * t), 0.0)
        return np.where(level < 0, n_s / (b * h) - 12 * m_s * y / (b * h**3), layered)

    def normal_stress(self, s, stations, grids, N, M, kappa, y_s, station_q):
        """σ(y) of the layers: before the first onset Eq. 10 with y_s = 0; after it each jammed block carries
        an axial force F = (E·I_own·κ − M)/(y_k + h/2) and bends with κ, and so does each core layer."""
        out = []
        for station, y, q in zip(stations, grids, station_q, strict=True):
            n_s, m_s, k_s = (float(np.interp(station, s, v)) for v in (N, M, kappa))
            out.append(self._layers_sigma(y, n_s, m_s, k_s, q))
        return out, {}


def eq10_profiles(law: SectionLaw, s, stations, grids, N, M, y_s, station_y_s):
    """σ(y) at each station by Eq. 10 with N_J of Eq. 16–18 and the frozen sliding stress (`y_s` along s,
    `station_y_s` at the stations); also the snapshot of N_J and the axial residual along s."""
    b, h = law.width, law.height
    n_j = jamming_axial_force(N, y_s, h)
    level, sigma_s = sliding_stress(N, n_j, y_s, b, h)
    residual = axial_residual(N, n_j, y_s, level, sigma_s, b, h)
    out = []
    for station, y, ys in zip(stations, grids, station_y_s, strict=True):
        m_s, nj_s = (float(np.interp(station, s, v)) for v in (M, n_j))
        row = sigma_s[int(np.argmin(np.abs(s - station)))]
        out.append(normal_stress(y, nj_s, m_s, float(ys), b, h, level, row))
    return out, dict(N_J=n_j, axial_residual=residual)


def make(problem, options):
    """The formulation selected by the options."""
    section = SectionLaw.of(problem)
    E = problem.beam.youngs_modulus
    if options.formulation == "paper":
        return PaperFormulation(section, E, options.inertia or "paper")
    if options.discrete_layers:
        return DiscreteFormulation(section, E)
    return ConsistentFormulation(section, E)
