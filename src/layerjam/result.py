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
    - `q_slip`, `q_max` (N): the section law's critical shear forces (Eq. 5–6);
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
    dissipated: np.ndarray | None = None
    extras: dict[str, Any] = field(default_factory=dict)
    flags: list[str] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        return len(self.load_factor)

    @property
    def tip_force(self) -> np.ndarray:
        """Magnitude of the tip force at each step, signed by the load factor, N."""
        return self.load_factor * self.problem.loads.tip_force_magnitude

    @property
    def tip_deflection(self) -> np.ndarray:
        """Tip displacement along the tip force's direction at each step, mm (positive = with the force)."""
        fx, fy = self.problem.loads.tip_force
        norm = np.hypot(fx, fy)
        if norm == 0:
            return -self.tip_dy
        return (self.tip_dx * fx + self.tip_dy * fy) / norm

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
