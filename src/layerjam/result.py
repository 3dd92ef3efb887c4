"""The result every model returns: load history, tip displacement, fields along s, stress profiles.

Units: mm, N, MPa, N·mm; angles in rad. `fields` holds arrays of shape (steps, len(s)); a model fills the
fields it has (the continuum model all of theta, x, y, N, Q, M, y_s, state).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .problem import Problem

#: section state codes used in fields["state"]
FULL_JAMMING, HALF_SLIPPING, FULL_SLIPPING = 0, 1, 2
STATE_NAMES = {FULL_JAMMING: "full jamming", HALF_SLIPPING: "half slipping", FULL_SLIPPING: "full slipping"}


@dataclass(frozen=True)
class Profile:
    """Through-height stress profile at arc length `s` (mm) of solved step `step` (load factor
    `load_factor`): shear τ and normal stress σ (MPa) at heights y (mm, −h/2 … h/2; NaN where a model has no
    value)."""

    step: int
    s: float
    load_factor: float
    y: np.ndarray
    tau: np.ndarray
    sigma: np.ndarray


@dataclass
class Result:
    """What a model returns for one Problem.

    - `load_factor`, `tip_dx`, `tip_dy` (mm): one entry per solved step, the unloaded state first;
    - `s` (mm) and `fields[name]` of shape (steps, len(s));
    - `profiles`: the stress profiles requested by the problem, one per station and pass of a load level;
    - `q_slip`, `q_max` (N): the section law's critical shear forces (Eq. 5–6), the same in every model
      (model-specific thresholds go into `extras`);
    - `first_slip` (N, in the units of `load`): the load at which the first interface slips, for the support
      at hand (NaN if the model does not resolve interfaces);
    - `dissipated` (N·mm, per step, cumulative friction work) where the model computes it;
    - `extras`: model-specific arrays; `flags`: warnings about trustworthiness; `info`: timings, options.
    """

    model: str
    problem: Problem
    s: np.ndarray
    load_factor: np.ndarray
    tip_dx: np.ndarray
    tip_dy: np.ndarray
    fields: dict[str, np.ndarray] = field(default_factory=dict)
    profiles: list[Profile] = field(default_factory=list)
    q_slip: float = float("nan")
    q_max: float = float("nan")
    first_slip: float = float("nan")
    dissipated: np.ndarray | None = None
    extras: dict[str, Any] = field(default_factory=dict)
    flags: list[str] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        return len(self.load_factor)

    @property
    def load(self) -> np.ndarray:
        """What a test machine reads at each step, N: the magnitude of the resultant of the point forces (a
        cantilever's tip force, the machine force of a bending test, the sum of load.point_forces; of the
        distributed load if there are none), signed by the load factor."""
        return self.load_factor * float(np.hypot(*self.problem.total_load))

    @property
    def deflection(self) -> np.ndarray:
        """Displacement of the load point along the load at each step, relative to the supports, mm: the
        force-weighted mean Σ F_i·d_i/|Σ F_i| over the point forces (the mean of the two noses in four-point
        bending; the tip deflection of a cantilever), ∫q·d ds/|∫q ds| for a distributed load alone."""
        problem = self.problem
        total = np.asarray(problem.total_load)
        norm = float(np.hypot(*total))
        points = problem.point_loads
        if norm == 0:
            return -self.tip_dy
        if points:
            length, cantilever = problem.beam.length, len(problem.support.ends(problem.beam)) == 1
            work = 0.0
            for p in points:
                dx, dy = (self.tip_dx, self.tip_dy) if p.at == length and cantilever else self.displacement_at(p.at)
                work = work + dx * p.force[0] + dy * p.force[1]
            return work / norm
        dx, dy = self._relative_displacements()
        qx, qy = problem.loads.distributed_at(self.s)
        return np.trapezoid(dx * qx + dy * qy, self.s, axis=1) / norm

    @property
    def tip_force(self) -> np.ndarray:
        """Alias of `load` (N); for a cantilever under a tip force, its magnitude signed by the load factor."""
        return self.load

    @property
    def tip_deflection(self) -> np.ndarray:
        """Alias of `deflection` (mm); for a cantilever under a tip force, the tip displacement along it."""
        return self.deflection

    @property
    def initial_stiffness(self) -> float:
        """Load over deflection before the first slip, N/mm (the last such step of the first branch; the first
        step if the first slip load is not known)."""
        load, deflection = self.load, self.deflection
        if len(load) < 2:
            return float("nan")
        k = 1
        if np.isfinite(self.first_slip):
            end = self.branches()[0][1]
            before = np.flatnonzero(np.abs(load[1:end + 1]) <= abs(self.first_slip) * (1 + 1e-12)) + 1
            k = int(before[-1]) if before.size else 1
        return float(load[k] / deflection[k]) if deflection[k] != 0 else float("nan")

    def displacement_at(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """(dx, dy) of the centre line at arc length s (mm) at each step, relative to the supports, mm."""
        dx, dy = self._relative_displacements()
        return (np.array([np.interp(s, self.s, row) for row in dx]),
                np.array([np.interp(s, self.s, row) for row in dy]))

    def _relative_displacements(self) -> tuple[np.ndarray, np.ndarray]:
        """Displacements (steps, len(s)) of the centre line minus those of the supports (interpolated
        linearly between two supports), mm."""
        if "x" not in self.fields:
            raise ValueError(f"{self.model}: no centre-line positions recorded")
        x, y = self.fields["x"], self.fields["y"]
        dx, dy = x - x[:1], y - y[:1]
        ends = self.problem.support.ends(self.problem.beam)
        if len(ends) == 2:
            a, b = ends
            weight = (self.s - a) / (b - a)
            for d in (dx, dy):
                da = np.array([np.interp(a, self.s, row) for row in d])[:, None]
                db = np.array([np.interp(b, self.s, row) for row in d])[:, None]
                d -= da + (db - da) * weight[None, :]
        return dx, dy

    def deflection_at(self, load_factor: float, branch: int = 0) -> float:
        """Tip deflection (mm, along the force) at `load_factor`, interpolated on the first monotonic branch
        of the path that reaches it (or branch number `branch` of the path's monotonic segments)."""
        segments = self.branches()
        hits = [(i, j) for i, j in segments
                if min(self.load_factor[i], self.load_factor[j]) - 1e-12 <= load_factor
                <= max(self.load_factor[i], self.load_factor[j]) + 1e-12]
        if len(hits) <= branch:
            raise ValueError(f"load factor {load_factor:g} is not reached on branch {branch} of the path")
        i, j = hits[branch]
        lf = self.load_factor[i:j + 1]
        d = self.tip_deflection[i:j + 1]
        order = np.argsort(lf)
        return float(np.interp(load_factor, lf[order], d[order]))

    def branches(self) -> list[tuple[int, int]]:
        """(first, last) step indices of each monotonic segment of the load history."""
        lf = self.load_factor
        if len(lf) < 2:
            return [(0, len(lf) - 1)]
        sign = np.sign(np.diff(lf))
        cuts = [0] + [k for k in range(1, len(sign)) if sign[k] != sign[k - 1] and sign[k] != 0] + [len(lf) - 1]
        return list(zip(cuts[:-1], cuts[1:], strict=True))

    def step_at(self, load_factor: float) -> int:
        """Index of the first solved step whose load factor equals `load_factor` (to 1e-12)."""
        hits = np.flatnonzero(np.abs(self.load_factor - load_factor) <= 1e-12)
        if hits.size == 0:
            raise ValueError(f"no solved step at load factor {load_factor:g}")
        return int(hits[0])

    def profile(self, s: float, load_factor: float) -> Profile:
        """The first recorded profile at station s (mm) and load factor."""
        for p in self.profiles:
            if abs(p.s - s) <= 1e-9 and abs(p.load_factor - load_factor) <= 1e-12:
                return p
        raise ValueError(f"no profile recorded at s = {s:g} mm and load factor {load_factor:g}")

    def field_at(self, name: str, step: int = -1) -> np.ndarray:
        """Field `name` along s at solved step `step`."""
        return self.fields[name][step]

    # -- figures and files (matplotlib and the writers are imported only when used) ------------------------
    def plot_curve(self, ax=None):
        """Tip force against tip deflection; returns the Axes."""
        from .plot import plot_curve

        return plot_curve(self, ax)

    def plot_shapes(self, ax=None, count: int = 6):
        """Deformed centre lines at `count` load levels; returns the Axes."""
        from .plot import plot_shapes

        return plot_shapes(self, ax, count)

    def plot_state_map(self, ax=None):
        """Section state over s and load; returns the Axes."""
        from .plot import plot_state_map

        return plot_state_map(self, ax)

    def plot_profiles(self, quantity: str = "tau"):
        """τ ('tau') or σ ('sigma') through the height at the recorded stations and loads; returns the Figure."""
        from .plot import plot_profiles

        return plot_profiles(self, quantity)

    def save(self, folder, figures: bool = True):
        """Write curve.csv, profiles.csv, fields.csv, summary.json (and figures) to `folder`, atomically."""
        from .export import save

        return save(self, folder, figures)
