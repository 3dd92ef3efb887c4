"""The result every model returns: load history, tip displacement, fields along s, stress profiles.

Units: mm, N, MPa, N·mm; angles in rad. `fields` holds arrays of shape (steps, len(s)); a model fills the
fields it has (the continuum model all of theta, x, y, N, Q, M, y_s, state).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .problem import Problem
from .schedule import at_level
from .states import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING, STATE_NAMES

__all__ = ["FULL_JAMMING", "FULL_SLIPPING", "HALF_SLIPPING", "STATE_NAMES", "Profile", "Result", "initial_stiffness"]
REPR_LIMIT = 300  # characters


@dataclass(frozen=True, repr=False)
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

    def __repr__(self) -> str:
        def peak(values) -> str:
            finite = np.abs(np.asarray(values, dtype=float))
            finite = finite[np.isfinite(finite)]
            return f"{finite.max():.4g} MPa" if finite.size else "no value"

        return (f"Profile(s = {self.s:.4g} mm, step {self.step}, load factor {self.load_factor:.4g}, "
                f"{np.size(self.y)} heights, max |τ| {peak(self.tau)}, max |σ| {peak(self.sigma)})")


@dataclass(repr=False)
class Result:
    """What a model returns for one Problem.

    - `load_factor`, `tip_dx`, `tip_dy` (mm): one entry per solved step, the unloaded state first;
    - `s` (mm) and `fields[name]` of shape (steps, len(s));
    - `profiles`: the stress profiles requested by the problem, one per station and pass of a load level;
    - `q_slip`, `q_max` (N): the section law's critical shear forces (Eq. 5–6), the same in every model
      (model-specific thresholds go into `extras`);
    - `first_slip`, `full_slip` (N, in the units of `load`): the loads at which the first interface slips and at
      which some section first slips through its whole height, with one rule in every model (layerjam.verdict);
    - `model` (the registry name: 'cljm', 'layers', …), `label` (for people: 'finite-n (layers = 10)', …),
      `trusted` (whether the validation report's declared trust covers every regime reached and the geometry
      holds the answer; None until `layerjam.planner.finish` has judged it);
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
    full_slip: float = float("nan")
    label: str = ""
    trusted: bool | None = None
    #: solves the result's problem again landing on one more load factor (`resolved_at`): attached by
    #: `planner.finish`; None for a model's own solve (then `models.solved_again`)
    resolver: Callable[[Result, float], Result] | None = field(default=None, compare=False)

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
        bending; the tip deflection of a cantilever), ∫q·d ds/|∫q ds| for a distributed load alone. Noses that
        roll on the stack (extras `nose_dy`, layers in large geometry) count their own vertical motion."""
        problem = self.problem
        total = np.asarray(problem.total_load)
        norm = float(np.hypot(*total))
        points = problem.point_loads
        if norm == 0:
            return -self.tip_dy
        if points:
            length, cantilever = problem.beam.length, problem.support.cantilevered
            rolling = self.extras.get("nose_dy")  # noses that roll on the stack: their own vertical motion
            work = 0.0
            for k, p in enumerate(points):
                dx, dy = (0.0, rolling[:, k]) if rolling is not None else (self.tip_dx, self.tip_dy) \
                    if p.at == length and cantilever else self.displacement_at(p.at)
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
        """Load over deflection before the first slip, N/mm (see `initial_stiffness`)."""
        end = self.branches()[0][1] + 1
        return initial_stiffness(self.load[:end], self.deflection[:end], self.first_slip)

    def displacement_at(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """(dx, dy) of the centre line at arc length s (mm) at each step, relative to the supports, mm."""
        dx, dy = self._relative_displacements()
        return (np.array([np.interp(s, self.s, row) for row in dx]),
                np.array([np.interp(s, self.s, row) for row in dy]))

    def _relative_displacements(self) -> tuple[np.ndarray, np.ndarray]:
        """Displacements (steps, len(s)) of the centre line minus those of the supports (interpolated
        linearly between two supports; rollers that the stack slides over, extras `contact_s`, are fixed
        points: the displacements are already relative to them), mm."""
        if "x" not in self.fields:
            raise ValueError(f"{self.model}: no centre-line positions recorded")
        x, y = self.fields["x"], self.fields["y"]
        dx, dy = x - x[:1], y - y[:1]
        if not self.problem.support.cantilevered and "contact_s" not in self.extras:
            a, b = self.problem.support.ends(self.problem.beam)
            weight = (self.s - a) / (b - a)
            for d in (dx, dy):
                da = np.array([np.interp(a, self.s, row) for row in d])[:, None]
                db = np.array([np.interp(b, self.s, row) for row in d])[:, None]
                d -= da + (db - da) * weight[None, :]
        return dx, dy

    def deflection_at(self, load_factor: float | None = None, branch: int = 0, *, force: float | None = None,
                      resolve: bool = True) -> float:
        """Deflection (mm, `deflection`) at `load_factor`, or at the load `force` (N, in the units of `load`), on
        the first monotonic branch of the path that reaches it (or branch number `branch`): the value at a solved
        step (`schedule.at_level`); where no step lands there, a result of `layerjam.solve` or a command is solved
        again with that load factor requested (every model lands on requested load factors, `schedule.legs`).
        A model's own result is solved again by that model. ValueError with `resolve = False`, or where the new
        solution does not land there either (CalculiX under displacement control). Never interpolated."""
        if (load_factor is None) == (force is None):
            raise ValueError("give either a load factor or force= (N)")
        if force is not None:
            magnitude = float(np.hypot(*self.problem.total_load))
            if magnitude == 0:
                raise ValueError("this problem has no resultant force (a tip moment only); give a load factor")
            load_factor = force / magnitude
        load_factor = float(load_factor)
        lf = self.load_factor
        hits = [(i, j) for i, j in self.branches()
                if at_level(self.problem, [lf[i], lf[j]], load_factor).any()
                or min(lf[i], lf[j]) <= load_factor <= max(lf[i], lf[j])]
        if len(hits) <= branch:
            raise ValueError(f"load factor {load_factor:g} is not reached on branch {branch} of the path")
        i, j = hits[branch]
        landed = np.flatnonzero(at_level(self.problem, lf[i:j + 1], load_factor))
        if landed.size:
            return float(self.deflection[i + landed[0]])
        if not resolve:
            raise ValueError(f"{self.model}: no solved step lands on load factor {load_factor:g}")
        return self.resolved_at(load_factor).deflection_at(load_factor, branch, resolve=False)

    def resolved_at(self, load_factor: float) -> Result:
        """The same problem solved again by the same model and options, landing on `load_factor` as well: by the
        `resolver` that `layerjam.solve` and every command attach (`planner.finish`), else by the model whose
        options the result recorded (`models.solved_again`)."""
        if self.resolver is None:
            from .models import solved_again

            return solved_again(self, load_factor)
        return self.resolver(self, load_factor)

    def to_frame(self):
        """The load history as a pandas DataFrame: step, load factor, load (N), deflection (mm), tip dx, dy (mm)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Result.to_frame() needs pandas: pip install pandas") from None
        return pd.DataFrame({"load_factor": self.load_factor, "load_N": self.load, "deflection_mm": self.deflection,
                             "tip_dx_mm": self.tip_dx, "tip_dy_mm": self.tip_dy},
                            index=pd.RangeIndex(self.steps, name="step"))

    @property
    def regime(self) -> str | None:
        """The most slipped section state reached ('full jamming', 'half slipping', 'full slipping'), or None
        where the model records no states."""
        states = self.fields.get("state")
        return None if states is None or not states.size else STATE_NAMES[int(np.nanmax(states))]

    def __repr__(self) -> str:
        peak = int(np.argmax(np.abs(self.load))) if self.steps else 0
        case = f"{self.problem.support.type}, {self.problem.beam.layers} sheets"
        run_time = self.info.get("run_time_s", float("nan"))
        name = self.label or self.model
        text = (f"Result({name!r}, {case}, {self.steps} steps, reached {self.regime or 'no states recorded'}, "
                f"q_slip = {self.q_slip:.4g} N, peak load {self.load[peak]:.4g} N at deflection "
                f"{self.deflection[peak]:.4g} mm, {run_time:.3g} s" + (", partial" if self.info.get("partial") else "")
                + (f", {len(self.flags)} notes" if self.flags else "") + ")")
        return text if len(text) <= REPR_LIMIT else text[:REPR_LIMIT - 2] + "…)"

    def branches(self) -> list[tuple[int, int]]:
        """(first, last) step indices of each monotonic segment of the load history."""
        lf = self.load_factor
        if len(lf) < 2:
            return [(0, len(lf) - 1)]
        sign = np.sign(np.diff(lf))
        cuts = [0] + [k for k in range(1, len(sign)) if sign[k] != sign[k - 1] and sign[k] != 0] + [len(lf) - 1]
        return list(zip(cuts[:-1], cuts[1:], strict=True))

    def step_at(self, load_factor: float) -> int:
        """Index of the first solved step at `load_factor` (`schedule.at_level`)."""
        hits = np.flatnonzero(at_level(self.problem, self.load_factor, load_factor))
        if hits.size == 0:
            raise ValueError(f"no solved step at load factor {load_factor:g}")
        return int(hits[0])

    def profile(self, s: float, load_factor: float) -> Profile:
        """The first recorded profile at station s (mm) and load factor."""
        for p in self.profiles:
            if abs(p.s - s) <= 1e-9 and at_level(self.problem, [p.load_factor], load_factor)[0]:
                return p
        raise ValueError(f"no profile recorded at s = {s:g} mm and load factor {load_factor:g}")

    def field_at(self, name: str, step: int = -1) -> np.ndarray:
        """Field `name` along s at solved step `step`."""
        return self.fields[name][step]

    def interface_pressure(self, step: int = -1) -> tuple[np.ndarray, np.ndarray]:
        """(y of each interface (mm, bottom to top), p_k (MPa) of shape (interfaces, len(s))) at solved step `step`,
        for a model run with `contact_pressure = "curvature"` (extras 'interface_y', 'pressure')."""
        if "pressure" not in self.extras:
            raise ValueError(f"model '{self.model}' recorded no interface pressure; solve with "
                             "contact_pressure = 'curvature'")
        return self.extras["interface_y"], self.extras["pressure"][step]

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


def initial_stiffness(load: np.ndarray, deflection: np.ndarray, first_slip: float) -> float:
    """Secant load/deflection (N/mm) at the last step of a monotonic branch with |load| ≤ first_slip (the
    response is linear there, so this is the initial stiffness exactly); the first step if none or the first
    slip load is unknown."""
    if len(load) < 2:
        return float("nan")
    k = 1
    if np.isfinite(first_slip):
        before = np.flatnonzero(np.abs(load[1:]) <= abs(first_slip) * (1 + 1e-12)) + 1
        k = int(before[-1]) if before.size else 1
    return float(load[k] / deflection[k]) if deflection[k] != 0 else float("nan")
