"""The section responses of the CLJM under the vacuum contact law: the paper's tangent law, and the consistent and
finite-n secant laws, behind one protocol (`Formulation`) so that the solver never asks which one it runs.

A formulation answers, for the sections of a beam on the current branch of the load path (origin `origin`, a
`_Branch` with the forces and curvature at the branch start and the Masing factor m):
- `response(Q, M, old, origin, N)`: the curvature κ, slip boundary y_s, shear measure q and the compliance ∂κ/∂M
  at the trial forces (N the axial force, used by the curvature contact law), from the last accepted state `old`
  (a dict of arrays: M, kappa, y_s, q_eff); `section_state(state)`, `record(state, α)` on accepted states;
- `curvature_slope(Q, M, q, old, origin)`: ∂κ/∂Q at fixed M (for Newton on the shape or the redundants);
- `budget`, `converged`: a law solved by iteration takes at most `budget` evaluations in `response` (None: until
  its tolerance) and says whether the last one met its tolerance (the shape iteration converges both);
- `branch_start(Q, old, origin)`: y_s at the start of a branch; `step_error(old, new)`: the step-size error
  measure (> 1: the step is too big); `bounds(state)`: which sections sit at a bound of the slip state where the
  response is linear (the step may then exceed max_step, docs/cljm.md); `review(fields, at)`: the flags it raises
  on a result and its extras;
- `first_onset` (N): the shear force at which its first interface slips; `extras`: its own thresholds;
  `accuracy`: the relative accuracy of its response (0 for the closed-form laws), which bounds how far the
  solver's Newton on a clamped beam's redundants can converge;
- the section picture: `slip_boundary`, `state`, `shear_stress`, `normal_stress`, `sigma_field`.
- `tip_kernel`: whether `tip_shape(kernel, θ, half_ds, tip, old, origin)` evaluates a straight cantilever's shape
  under tip loads by the compiled kernel of fast.py (the paper's formulation with the trapezoid rule and Eq. 20).
A new contact law is a new formulation (or a parameter of one) that implements these. Units: N, mm, MPa;
compliance 1/(N·mm²).
"""

from __future__ import annotations

import numpy as np

from ..result import FULL_SLIPPING
from .consistent import ConsistentLaw, DiscreteLaw
from .normal import axial_residual, jamming_axial_force, normal_stress, sliding_stress
from .section import SectionLaw


class Formulation:
    """What every formulation shares: the section law's critical forces (Eq. 5, 6), the section picture of its
    `model` (slip boundary, state, τ) and σ by Eq. 10; subclasses give the response and the step control."""

    model = None  # the section response: slip_boundary(q), state(q), shear_stress(q, y)
    accuracy = 0.0  # relative accuracy of `response` (a law solved by iteration), 0: exact to rounding
    budget: int | None = None  # a law solved by iteration: at most this many evaluations in `response` (None: its own)
    shape_relative: float | None = None  # relative stop of the large-geometry shape iteration (None: the solver's)
    tip_kernel = False  # whether `tip_shape` evaluates its response by the compiled kernel of `fast`

    def __init__(self, section: SectionLaw, youngs_modulus: float):
        self.law, self.E = section, youngs_modulus
        self.q_slip, self.q_max = section.q_slip, section.q_max  # Eq. 5, 6

    @property
    def first_onset(self) -> float:
        """Shear force at which the first interface (or the mid-height) slips, N."""
        return self.model.q_slip

    @property
    def extras(self) -> dict:
        """Formulation-specific thresholds for `Result.extras`."""
        return {}

    @property
    def converged(self) -> bool:
        """Whether the last `response` met its own tolerance (always for the closed-form laws)."""
        return True

    @staticmethod
    def measure(Q, origin) -> np.ndarray:
        """The branch's shear measure q = |Q − Q_o|/m of every section (Masing), N."""
        if origin.m == 1 and origin.alpha == 0:  # the virgin branch: Q_o = 0
            return np.abs(Q)
        return np.abs(Q - origin.Q) / origin.m

    def slip_boundary(self, q):
        return self.model.slip_boundary(q)

    def state(self, q):
        return self.model.state(q)

    def shear_stress(self, q, y):
        return self.model.shear_stress(q, y)

    def section_state(self, state: dict) -> np.ndarray:
        """The stage code of every section of an accepted solver state (dict of arrays)."""
        return self.state(state["q_eff"])

    def record(self, state: dict, alpha: float) -> None:
        """Called with every accepted state (load factor α); formulations with a history of their own keep it."""

    def bounds(self, state: dict) -> np.ndarray | None:
        """Per section of an accepted state: −1 fully jammed, +1 fully slipped, 0 in between, where the response
        of a step that keeps every section at its bound is the same for any step size; None if the formulation
        has no such bounds (its steps are then always bounded by max_step)."""
        return None

    def review(self, fields: dict, at) -> tuple[list[str], dict]:
        """Flags on a solved history (`at(step)` names a step in messages) and the extras that go with them."""
        return [], dict(inadmissible=np.zeros_like(fields["state"], dtype=bool))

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


class PaperFormulation(Formulation):
    """The paper's CLJM: y_s of Eq. 9, the tangent law dκ = dM/(E·I_J) with I_J of Eq. 20 (or 'blocks'),
    the compliance averaged over the step (`trapezoid`) or taken at its start; the step is bounded by the
    change of y_s (`slip_tolerance`, mm)."""

    def __init__(self, section: SectionLaw, youngs_modulus: float, inertia: str, trapezoid: bool,
                 slip_tolerance: float):
        super().__init__(section, youngs_modulus)
        self.model, self.inertia = section, inertia
        self.trapezoid, self.slip_tolerance = trapezoid, slip_tolerance
        self._start = self._last_end = (None, None)  # (y_s array, its compliance): see `_start_compliance`

    def compliance(self, y_s):
        """Tangent 1/(E·I_J) at slip boundary y_s (Eq. 20), 1/(N·mm²)."""
        if self.inertia != "paper":
            return 1.0 / (self.E * self.law.inertia(y_s, self.inertia))
        out = y_s * y_s  # Eq. 20 as 1/(E·(2b/3)·((h/2)³ − y_s³)), in place: called in every shape iteration
        out *= y_s
        np.subtract((self.law.height / 2) ** 3, out, out=out)
        return np.divide(1.5 / (self.E * self.law.width), out, out=out)

    def response(self, Q, M, old, origin, N=None):
        q = self.measure(Q, origin)
        y_s = self.slip_boundary(q)  # Eq. 9
        compliance = self._start_compliance(old["y_s"])
        if self.trapezoid:
            end = self.compliance(y_s)
            self._last_end = (y_s, end)  # the next step starts where an accepted one ends
            compliance = 0.5 * (compliance + end)  # Eq. 20 at both ends of the step
        return old["kappa"] + (M - old["M"]) * compliance, y_s, q, compliance  # Eq. 19 in increments

    def _start_compliance(self, y_s):
        """`compliance(y_s)` at the start of a step, evaluated once per step (the shape iteration calls
        `response` several times from the same state): kept with the array it belongs to."""
        for key, value in (self._start, self._last_end):
            if key is y_s:
                self._start = (key, value)
                return value
        self._start = (y_s, self.compliance(y_s))
        return self._start[1]

    @property
    def tip_kernel(self) -> bool:
        """The compiled kernel `fast.paper_tip_shape` is this formulation with the trapezoid rule and Eq. 20."""
        return self.trapezoid and self.inertia == "paper"

    def tip_shape(self, kernel, theta, half_ds, tip, old, origin):
        """One shape evaluation of a straight cantilever by the compiled `kernel` (`fast.paper_tip_shape`) at shape
        θ (rad) under the tip loads `tip` = (fx, fy, moment) (N, N, N·mm, scaled by the load factor), from the
        accepted state `old` on branch `origin`: (θ0 + ∫κ, x, y, N, Q, M, y_s, q, κ, compliance, max|θ_new − θ|,
        max|θ_new − θ_old|, (cos θ, sin θ)), as `response` with the solver's numpy shape would give."""
        law = self.law
        a, scale, top = law.eq9
        (updated, x, y, N, Q, M, y_s, q, kappa, compliance, end, c, sn, size, change) = kernel(
            theta, half_ds, *tip, old["kappa"], old["M"], self._start_compliance(old["y_s"]), origin.Q, origin.m,
            old["theta"], a, scale, top, (law.height / 2) ** 3, 1.5 / (self.E * law.width))
        self._last_end = (y_s, end)  # the next step starts where an accepted one ends (`_start_compliance`)
        return updated, x, y, N, Q, M, y_s, q, kappa, compliance, size, change, (c, sn)

    def curvature_slope(self, Q, M, q, old, origin):
        """∂κ/∂Q through the end-of-step compliance of the trapezoid rule (finite difference in q)."""
        if not self.trapezoid:
            return np.zeros_like(q)
        h = 1e-7 * np.maximum(q, 1e-3)
        end = [self.compliance(self.slip_boundary(v)) for v in (q, q + h)]
        return (M - old["M"]) * 0.5 * (end[1] - end[0]) / h * np.sign(Q - origin.Q) / origin.m

    def branch_start(self, Q, old, origin):
        return self.slip_boundary(self.measure(Q, origin))

    def step_error(self, old, new) -> float:
        """max|Δy_s| over its bound: the tangent law's only step-size error through the slip state."""
        return float(np.abs(new["y_s"] - old["y_s"]).max()) / self.slip_tolerance

    def bounds(self, state):
        """−1 where y_s ≈ 0 (full jamming), +1 where y_s = h/2 − δ (full slipping): there 1/(E·I_J) is constant
        (Eq. 20), so the tangent law's increments sum to the same κ for any step size. y_s below 1e-6·h counts
        as jammed (I_J differs from b·h³/12 by 1e-18 there): a step that lands on the first onset ends with y_s
        of the order of the rounding's square root."""
        y_s = state["y_s"]
        jammed, slipped = y_s <= 1e-6 * self.law.height, y_s >= self.law.y_s_max
        return slipped.astype(np.int8) - jammed.astype(np.int8)

    def review(self, fields, at):
        flags = []
        state = fields["state"]
        slipping = np.flatnonzero((state == FULL_SLIPPING).any(axis=1))
        if slipping.size:
            flags.append(f"full slipping from {at(slipping[0])}: the CLJM is known to be poor there "
                         "(see docs/cljm.md)")
        inadmissible = (state == FULL_SLIPPING) & (np.abs(fields["Q"]) > self.law.q_admissible)
        bad = np.flatnonzero(inadmissible.any(axis=1))
        if bad.size:
            flags.append(f"|Q| above μ·p·b·(h − 2δ/3) = {self.law.q_admissible:.4g} N from {at(bad[0])}: "
                         "the paper's full-slip shear law gives |τ| > μp in the outer layers there")
        return flags, dict(inadmissible=inadmissible)


class ConsistentFormulation(Formulation):
    """Vertex-at-boundary blocks: |Q| = (2/3)μpb(h + y_s), secant M = E·I_b(y_s)·κ (Eq. 12 kept exactly).
    A secant law in the branch's largest shear measure so far: no step-size error through the slip state."""

    law_type = ConsistentLaw
    jumps = True  # whether `bounds` lets the solver jump over the jammed steps (`formulations.make` decides)

    def __init__(self, section: SectionLaw, youngs_modulus: float):
        super().__init__(section, youngs_modulus)
        self.model = self.law_type(section, youngs_modulus)
        self._last = (None, None)  # (q, S(q)) of the last `response`

    @property
    def extras(self) -> dict:
        return dict(q_full=self.model.q_full)

    def secant_compliance(self, q):
        return self.model.secant_compliance(q)

    def response(self, Q, M, old, origin, N=None):
        q = np.maximum(self.measure(Q, origin), old["q_eff"])  # slip is irreversible along a branch
        compliance = self.secant_compliance(q)
        self._last = (q, compliance)  # `curvature_slope` is called with this q
        return origin.kappa + (M - origin.M) * compliance, self.slip_boundary(q), q, compliance

    def curvature_slope(self, Q, M, q, old, origin):
        """∂κ/∂Q where the section is on its virgin branch (q above the branch's largest so far), else 0."""
        h = 1e-7 * np.maximum(q, 1e-3)
        at_q = self._last[1] if q is self._last[0] else self.secant_compliance(q)
        dk_dq = (M - origin.M) * (self.secant_compliance(q + h) - at_q) / h
        active = self.measure(Q, origin) >= old["q_eff"]
        return np.where(active, dk_dq * np.sign(Q - origin.Q) / origin.m, 0.0)

    def branch_start(self, Q, old, origin):
        return self.slip_boundary(old["q_eff"])

    def step_error(self, old, new) -> float:
        return 0.0

    def bounds(self, state):
        """−1 where the branch's shear measure is below the first onset (full jamming: the solid compliance, so
        κ is linear in M there), else 0; None when `jumps` is off. A secant law's answer never depends on the steps;
        this lets the solver jump over the jammed steps to the plain rule's last point before the onset, so the
        steps from there on (and the curve's points) stay the plain rule's."""
        if not self.jumps:
            return None
        return -(state["q_eff"] < self.first_onset).astype(np.int8)


class DiscreteFormulation(ConsistentFormulation):
    """The finite-n variant: slip boundary on the real interfaces, the slipped core's own bending kept."""

    law_type = DiscreteLaw

    def sigma_field(self, y, N, M, kappa, q_eff):
        """σ (MPa) on heights y (mm) at every section, shape (sections, len(y))."""
        return self._layers_sigma(np.asarray(y)[None, :], *(np.asarray(v, dtype=float)[:, None]
                                                             for v in (N, M, kappa, q_eff)))

    def _layers_sigma(self, y, n_s, m_s, k_s, q, level=None):
        """σ(y) of the layers for section values N, M, κ and shear measure q (broadcasting; or the outermost
        slipped `level`, −1 for none, given), MPa."""
        law, model = self.law, self.model
        b, h, d = law.width, law.height, law.delta
        level = model._level(q) if level is None else level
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
