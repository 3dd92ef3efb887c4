"""The paper's incremental large-deformation Algorithm (Section 4) with bounded step control, any load path.

Each step changes the load factor α, computes N, Q, M on the shape (Eq. 1–2), the slip boundary from Q
(Eq. 9 for the paper's formulation), and updates the curvature: the paper's tangent law adds
Δθ(s) = ∫₀ˢ ΔM/(E·I_J) dξ (Eq. 19–20 applied to increments, since slip is irreversible); the consistent
formulations use their secant law κ = M·S(q). Geometry 'large' iterates the shape within the step so that
each accepted state is in equilibrium on its own shape; 'small' takes the forces on the initial shape and uses
linear kinematics: the support's statics (`statics.statics`, point loads anywhere, sections doubled where Q jumps)
and elastic line (`kinematics.elastic_line`); a clamped beam's two support moments are found in every step by
Newton on `kinematics.compatibility` with the current compliance field. Large geometry is the cantilever's.
A step is accepted when max|Δy_s| ≤ max(β_δ·δ, floor·h), max|Δθ| ≤ the rotation bound and
Δα ≤ the largest step; it then grows by up to β_α; a rejected step shrinks by at least β_α down to the smallest
step, where the solver stops with a SolverError.

Unloading and reversal follow the paper's stage criteria (Section 2): a section that unloads responds
elastically over its whole height and slips again in the reverse sense when |τ| reaches μp. The response on a
branch that starts at a reversal point r is that of the virgin section to the increments from r, with the
friction limit doubled (2μp, as τ goes from +μp to −μp): Δ-response(Δ) = 2·virgin(Δ/2), Masing's rule. A branch
that returns to the load factor of the previous reversal closes its loop and the earlier branch goes on
(Madelung's memory rule); the first reversal branch joins the virgin curve at the mirrored load.

The run (`_Run`) is the load path and the step control here, the trial state of a step in shape.py and the records
and the Result in output.py.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError, UnsupportedFeatureError
from ..kinematics import elastic_redundants
from ..problem import Loads, Problem
from ..result import Profile, Result
from ..schedule import is_requested, lands, legs
from ..statics import Statics, centre_line, internal_forces, point_section, statics
from . import fast, formulations
from .options import CljmOptions
from .output import ENERGY_POINTS, RECORDED, _Output
from .shape import PREDICTOR_POINTS, _Shape

JUMP_STEP = 1e-6  # load-factor step below which a jump of y_s is accepted
SIDE = 1e-7  # relative offset (of L) at which the two values of Q at a doubled section are taken


def solve(problem: Problem, options: CljmOptions | None = None, progress=None) -> Result:
    """Solve `problem` with the continuum layer jamming model; see the module docstring."""
    options = options or CljmOptions()
    if options.geometry == "auto":
        geometry = "large" if problem.support.large_geometry else "small"
        options = dataclasses.replace(options, geometry=geometry)
    if options.shear_measure == "auto":
        options = dataclasses.replace(options, shear_measure=_shear_measure(problem, options))
    _check_supported(problem, options)
    started = time.perf_counter()
    run = _Run(problem, options, progress)
    for _, end in legs(problem):
        run.advance_to(end)
    return run.result(time.perf_counter() - started)


def _shear_measure(problem: Problem, options: CljmOptions) -> str:
    """'outboard' for the finite-n and continuum formulations on a cantilever in large geometry under one point
    force (the tip force, or one load.point_forces entry) and a tip moment, else 'local'. The section laws are
    derived on a straight cantilever under a tip force, where Q is uniform and equals its mean out to the load; on
    the bent beam Q = F·cos θ varies, and the mean is what sets the sheets' friction forces accumulated from the
    load (the finite-n variant then meets the layer-wise model in large geometry: docs/cljm.md)."""
    support = problem.support
    single = support.uniform_shear(problem.beam, problem.loads)
    large = options.geometry == "large" and support.cantilevered
    return "outboard" if large and single and options.formulation != "paper" else "local"


def _check_supported(problem: Problem, options: CljmOptions) -> None:
    support = problem.support
    if options.shear_measure == "outboard" and not support.cantilevered:
        raise UnsupportedFeatureError("cljm", f"shear_measure = 'outboard' with support.type = '{support.type}'",
                                      'set solver.shear_measure = "local" (the outboard mean is a cantilever\'s)')
    if support.load_transfer != "shared":
        raise UnsupportedFeatureError("cljm", "support.load_transfer = 'surface' (a continuum section has no "
                                      "single outer sheet)", "use load_transfer = 'shared' or model = 'layers'")
    if options.geometry == "large" and not support.large_geometry:
        raise UnsupportedFeatureError("cljm", f"geometry = 'large' with support.type = '{support.type}'",
                                      'set solver.geometry = "small" (or use the cantilever)')
    if not problem.beam.is_straight and not support.cantilevered:  # the forces on a curved shape: a cantilever's
        raise UnsupportedFeatureError("cljm", f"an initially curved beam with support.type = '{support.type}'",
                                      "give a straight beam (or use the cantilever)")


def sections(problem: Problem, count: int) -> np.ndarray:
    """Arc lengths of the sections, mm: about `count` points, uniform between the key points (beam ends,
    supports, point loads), each interior key point doubled (ds = 0) so that a section carries Q on either
    side of the force there."""
    beam = problem.beam
    keys = sorted({0.0, beam.length, *problem.support.ends(beam), *(p.at for p in problem.point_loads)})
    pieces = [np.linspace(a, b, max(1, round((count - 1) * (b - a) / beam.length)) + 1)
              for a, b in zip(keys[:-1], keys[1:], strict=True)]
    return np.concatenate(pieces)


def unit_statics(problem: Problem, s: np.ndarray) -> Statics:
    """`statics.statics` on sections that may be doubled: N and Q of a doubled section's first (second) copy are
    taken just before (after) it, M (continuous under point forces) at it; a clamp's unit support moment M_k, which
    jumps at the clamp, is that of the copy's own side (zero outside the span, where Q_k is)."""
    shifted = s.copy()
    pair = np.flatnonzero(np.diff(s) == 0)
    shifted[pair] -= SIDE * problem.beam.length
    shifted[pair + 1] += SIDE * problem.beam.length
    at, side = statics(problem, s), statics(problem, shifted)
    basis = tuple((nk, qk, np.where(qk != 0, mk, 0.0))
                  for (nk, qk, _), (_, _, mk) in zip(side.redundants, at.redundants, strict=True))
    return Statics(s, side.N, side.Q, at.M, basis, at.reactions)


@dataclass
class _Branch:
    """Origin of a branch of the response: load factor, section forces and curvature there, the Masing factor
    m (1 on the virgin curve, 2 after a reversal), the branch's largest shear measure so far, and the stress
    profiles at the stations (station -> (y, τ, σ))."""

    alpha: float
    N: np.ndarray
    Q: np.ndarray
    M: np.ndarray
    kappa: np.ndarray
    m: float
    q_hist: np.ndarray
    profiles: dict
    sigma: np.ndarray | float = 0.0


class _Run(_Shape, _Output):
    """State and history of one incremental solve."""

    def __init__(self, problem: Problem, options: CljmOptions, progress):
        beam = problem.beam
        self.problem, self.options, self.progress = problem, options, progress
        self.form = formulations.make(problem, options)
        self.s = sections(problem, options.sections)
        self.ds = np.diff(self.s)
        self.half_ds = 0.5 * self.ds  # the trapezoidal weights, kept: the shape iteration integrates often
        # a cantilever's tip force, a machine's noses, load.point_forces: (section, force) for the work
        self.point_work = [(point_section(self.s, p.at), p.force) for p in problem.point_loads]
        self.theta0 = beam.theta0(self.s)
        self.curved = bool(np.any(self.theta0))
        self.x0, self.y0 = centre_line(self.s, self.theta0)
        loads = problem.loads
        self.q = loads.distributed_at(self.s) if loads.has_distributed else None
        self.small = options.geometry == "small"
        self.outboard = options.shear_measure == "outboard"
        # the outer end of the loads: the outboard mean of Q is taken out to it (beyond it Q = 0 without q)
        ends = [p.at for p in problem.point_loads] + ([beam.length] if loads.tip_moment else [])
        self.load_end = int(np.argmin(np.abs(self.s - max(ends, default=beam.length))))
        self.kernel = self._kernel(problem, options)
        self.forces_kernel = self._forces_kernel(problem)
        self.arm = self.s[-1] - self.s if self.outboard else np.zeros(0)  # L − s for the outboard mean of Q
        self.basis: tuple = ()  # the redundants' unit fields (Q_k, M_k) of an indeterminate support
        self.restrain_at = None  # load factor of first slip where stuck overhangs start to clamp the span
        self.kappa_ref = np.zeros_like(self.s)  # the curvature the redundants' compatibility is measured from
        if self.small and beam.is_straight:
            unit = unit_statics(problem, self.s)
            self.unit_forces = (unit.N, unit.Q, unit.M)
            self.basis = tuple((qk, mk) for _, qk, mk in unit.redundants)
            # the elastic (fully jammed) redundants at load factor 1: the first predictor, and first slip's Q
            solid = np.full_like(self.s, 1 / (beam.youngs_modulus * beam.solid_inertia))
            self.redundant_rate = elastic_redundants(unit, solid, problem.support, beam)
            unit_shear = unit.combined(self.redundant_rate)[1]
        else:  # a cantilever on its initial shape
            self.unit_forces = internal_forces(self.s, self.theta0, self.x0, self.y0, loads, 1.0, self.q, loads.points)
            unit_shear = self.unit_forces[1]
        self.unit_shear = float(np.max(np.abs(unit_shear)))
        if options.overhangs == "restrain" and self._has_overhangs():
            # the clamps' support moments act on the span's bending only: statics keeps Q (Caruso et al.)
            clamps = unit_statics(dataclasses.replace(problem, support=problem.support.clamps(beam), loads=Loads()),
                                  self.s)
            self.basis = tuple((np.zeros_like(self.s), mk) for _, _, mk in clamps.redundants)
            self.redundant_rate = np.zeros(2)
            self.restrain_at = self.form.first_onset / self.unit_shear if self.unit_shear else np.inf
            if self.restrain_at == 0:
                self.restrain_at = None  # μp = 0: the span slips from the start and is clamped from the start
        zero = np.zeros_like(self.s)
        self.alpha, self.direction = 0.0, 0.0
        self.state = dict(theta=self.theta0.copy(), x=self.x0, y=self.y0, N=zero, Q=zero, M=zero, y_s=zero,
                          kappa=zero, q_eff=zero, R=np.zeros(len(self.basis)), Q_law=zero)
        self.branches = [_Branch(0.0, zero, zero, zero, zero, 1.0, zero, {})]
        self.path: list[tuple[float, np.ndarray]] = [(0.0, self.theta0)]  # (distance along the branch, θ)
        self.step = options.initial_step
        self.reach, self.rate = self.step, 0.0  # how far a jump may go (rotation bound), rotation ratio per α
        self._bounds_of = self._bounds = None  # the accepted state whose `Formulation.bounds` are known
        self.trials = 0
        self.evaluations = self.newton_steps = 0  # section-law responses and Newton steps of the shape, counted
        self.newton = False  # whether the last shape iteration needed Newton (the next one starts with it)
        self.history: dict[str, list] = {k: [] for k in (*RECORDED, "state")}
        self.load_factor: list[float] = []
        self.work: list[float] = [0.0]
        self.energy = options.wants_energy(problem)
        self.heights = (np.arange(ENERGY_POINTS) + 0.5) / ENERGY_POINTS * beam.height - beam.height / 2
        self.stored: list[float] = []
        self.sigma = 0.0
        self.profiles: list[Profile] = []
        self.snapshots: dict[int, dict] = {}
        self._record()

    def _kernel(self, problem: Problem, options: CljmOptions):
        """`fast.kernels()` where they apply (numba installed; the paper formulation with the trapezoid rule and
        Eq. 20's I_J, large geometry, a straight cantilever under tip loads, μp > 0), else None."""
        form, loads = self.form, problem.loads
        applies = (form.tip_kernel and not self.small and not self.curved and not loads.has_distributed
                   and not loads.points and not self.outboard and form.law.mu_p > 0)
        return fast.kernels() if applies else None

    def _forces_kernel(self, problem: Problem):
        """`fast.forces_kernel()` where it applies (numba installed, large geometry, a straight cantilever under tip
        loads alone, the outboard mean of Q, if used, taken to the tip), else None."""
        loads = problem.loads
        applies = (self.kernel is None and not self.small and not self.curved and not loads.has_distributed
                   and not loads.points and (not self.outboard or self.load_end == self.s.size - 1))
        return fast.forces_kernel() if applies else None

    # -- the load path ----------------------------------------------------------------------------------
    def advance_to(self, end: float) -> None:
        """Load from the current load factor to `end` (a leg of `schedule.legs`), landing on the load factors
        where a loop closes."""
        direction = float(np.sign(end - self.alpha))
        if self.direction and direction != self.direction:
            self._reverse()
        self.direction = direction
        while self.alpha != end:
            closing, restraint = self._closing_level(), self._restraint_level(direction)
            ahead = [a for a in (closing, restraint)
                     if a is not None and 0 < (a - self.alpha) * direction < (end - self.alpha) * direction]
            target = min(ahead, key=lambda a: abs(a - self.alpha)) if ahead else end
            while self.alpha != target:
                self._one_step(target, direction)
            if target == closing:
                self._close()
            if target == restraint:
                self.restrain_at, self.kappa_ref = None, self.state["kappa"].copy()

    def _has_overhangs(self) -> bool:
        support, beam = self.problem.support, self.problem.beam
        return support.statically_determinate and support.has_overhangs(beam)  # clamps hold their overhangs

    def _restraint_level(self, direction: float) -> float | None:
        """The load factor of first slip while the overhangs' restraint waits for it (option overhangs)."""
        if self.restrain_at is None or not np.isfinite(self.restrain_at):
            return None
        return direction * self.restrain_at

    def _closing_level(self) -> float | None:
        if len(self.branches) == 1:
            return None
        if len(self.branches) == 2:
            return -self.branches[1].alpha  # the first reversal branch meets the virgin curve mirrored
        return self.branches[-2].alpha

    def _reverse(self) -> None:
        """Start a branch at the current state (a reversal point of the load path)."""
        st = self.state
        self.branches[-1].q_hist = st["q_eff"]
        profiles = {}
        if self.problem.stations:
            profiles = {p.s: (p.y, p.tau, p.sigma) for p in self._station_profiles(len(self.load_factor) - 1)}
        self.branches.append(_Branch(self.alpha, st["N"], st["Q_law"], st["M"], st["kappa"], 2.0,
                                     np.zeros_like(self.s), profiles, self.sigma))
        st["q_eff"] = np.zeros_like(self.s)
        self._restart_steps()

    def _close(self) -> None:
        """Close the loop of the current branch: go on along the branch it interrupted (Madelung)."""
        del self.branches[-1 if len(self.branches) == 2 else -2:]
        self.state["q_eff"] = self.branches[-1].q_hist
        self._restart_steps()

    def _restart_steps(self) -> None:
        """Reset the step control and the active slip boundary at the start of a branch."""
        self.path = [(0.0, self.state["theta"])]
        self.step = self.reach = self.options.initial_step
        self._bounds_of = None  # y_s and q change here
        st = self.state
        st["y_s"] = self.form.branch_start(st["Q_law"], st, self.branches[-1])

    # -- one step ---------------------------------------------------------------------------------------
    def _one_step(self, target: float, direction: float) -> None:
        opts = self.options
        self.trials += 1
        if self.trials > opts.max_steps:
            raise SolverError("cljm", self.alpha, f"more than solver.max_steps = {opts.max_steps} trial steps",
                              "raise solver.max_steps or solver.max_step", partial=self.result(float("nan")))
        remaining = abs(target - self.alpha)
        bounds = self._bounds if self._bounds_of is self.state else self.form.bounds(self.state)
        jump, after = self._free_jump(bounds, remaining)
        size = jump or min(self.step, remaining, opts.max_step)
        alpha = target if lands(size, remaining) else self.alpha + direction * size
        trial, rotation, slip = self._trial(alpha, jump=bool(jump))
        if slip > 1 >= rotation and size <= JUMP_STEP:
            slip = 0.0  # y_s(Q) jumps (e.g. μp → 0): no smaller step resolves it, and one this small costs nothing
        ratio = max(rotation, slip)
        self._bounds_of, self._bounds = (trial, self.form.bounds(trial)) if jump and ratio <= 1 else (None, None)
        if jump and (ratio > 1 or not np.array_equal(self._bounds, bounds)):
            # too far for the rotation bound: a shorter jump; a section left its bound: the plain steps from here
            self.reach = size * min(1 / opts.step_factor, max(0.9 / ratio, 0.1)) if ratio > 1 else 0.0
            return
        if ratio > 1:
            # shrink by at least β_α, more (up to 10×) when the trial overshot the bounds by far
            self.step = size * min(1 / opts.step_factor, max(0.9 / ratio, 0.1))
            if self.step < opts.min_step:
                reason = "the shape iteration within the step did not converge" if trial is None else \
                    "the slip boundary or the rotation moves too fast"
                raise SolverError("cljm", self.alpha, f"the load step fell below solver.min_step = "
                                  f"{opts.min_step:g} ({reason})",
                                  "the load may exceed what the beam can carry; lower the load or relax "
                                  "solver.slip_step / solver.max_rotation_step", partial=self.result(float("nan")))
            return
        self.path = [*self.path[1 - PREDICTOR_POINTS:], (self.path[-1][0] + size, trial["theta"])]
        if self.basis:
            self.redundant_rate = (trial["R"] - self.state["R"]) / (alpha - self.alpha)
        work = self._work_increment(self.state, trial, self.alpha, alpha)
        self.state, self.alpha = trial, alpha
        # grow by at most β_α, less when the accepted step came close to its bounds (a jump: the step the plain
        # rule would take next); the rotation bound alone sets how far the next jump may reach
        self.step = after if jump else min(size * min(opts.step_factor, 0.9 / max(ratio, 1e-12)), opts.max_step)
        self.rate = rotation / size
        self.reach = 0.9 / max(self.rate, 1e-300)
        self.work.append(self.work[-1] + work)
        self._record()
        if self.problem.stations and is_requested(self.problem, alpha):
            self.profiles.extend(self._station_profiles(len(self.load_factor) - 1))
        if self.progress is not None:
            self.progress(alpha, "cljm")

    def _free_jump(self, bounds: np.ndarray | None, remaining: float) -> tuple[float, float]:
        """(length, next step) of a jump over the steps that the plain rule would take while every section stays
        at a bound of its slip state (`Formulation.bounds`: there the answer does not depend on the steps), or
        (0, step) for a plain step. With jammed sections the jump ends on the last point of the plain rule's
        steps (grown by β_α and the rotation rate up to max_step) before the predicted first onset, so that the
        steps through the onset and the answers after it stay those of the plain rule; fully slipped sections
        alone: straight to the target. Never further than the rotation bound reaches (`reach`)."""
        opts, step = self.options, self.step
        if bounds is None or not bounds.all():
            return 0.0, step
        onset = self._onset_ahead(bounds)
        if not np.isfinite(onset):
            jump = min(remaining, self.reach)
            return (jump, step) if jump > min(step, opts.max_step) else (0.0, step)
        at = 0.0
        while True:  # the plain rule, step by step (Python floats: microseconds)
            size = min(step, remaining - at, opts.max_step)
            last = lands(size, remaining - at)
            end = remaining if last else at + size
            if end >= onset or end > self.reach:
                break
            at = end
            step = min(size * min(opts.step_factor, 0.9 / max(self.rate * size, 1e-300)), opts.max_step)
            if last:
                break
        return (at, step) if at > min(self.step, opts.max_step) else (0.0, self.step)

    def _onset_ahead(self, bounds: np.ndarray) -> float:
        """Load-factor distance to the first onset of slip of the jammed sections (bounds −1), their shear
        measure q taken proportional to the distance from the branch origin (at the origin: the initial shape's
        unit shear); infinite without jammed sections or without shear on them."""
        origin, jammed = self.branches[-1], bounds < 0
        if not jammed.any():
            return np.inf
        run = abs(self.alpha - origin.alpha)
        if run > 0:
            q = float(np.max(self.state["q_eff"][jammed]))
            return run * (self.form.first_onset / q - 1) if q > 0 else np.inf
        return origin.m * self.form.first_onset / self.unit_shear if self.unit_shear else np.inf
