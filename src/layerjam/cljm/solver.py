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
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
from scipy.linalg.lapack import dgbsv

from ..errors import SolverError, UnsupportedFeatureError
from ..kinematics import compatibility, elastic_line, elastic_redundants
from ..problem import Loads, Problem
from ..result import Profile, Result
from ..schedule import is_requested, lands, legs
from ..statics import Statics, centre_line, cumulative, internal_forces, point_section, statics
from . import fast, formulations
from .options import CljmOptions

PROFILE_POINTS = 201
ENERGY_POINTS = 160  # heights at which σ is summed for the stored energy
SHAPE_TOLERANCE = 1e-9  # rad, absolute part of the convergence test of the shape iteration within a step
# and its relative part, of the step's largest change of θ: 1e-4 moves tip deflections by < 1e-6 of their value
# (1e-6 before: one more iteration in most slipping steps, docs/cljm.md)
SHAPE_RELATIVE = 1e-4
JUMP_STEP = 1e-6  # load-factor step below which a jump of y_s is accepted
PREDICTOR_POINTS = 4  # accepted states of the branch the large-geometry predictor extrapolates θ from (cubic)
FIXED_POINT_ITERATIONS = 8  # plain iterations of the shape before Newton takes over (soft or slipped stacks)
LAG = 0.3  # Newton takes over as soon as a plain iteration shrinks the residual by less than this factor
REDUNDANT_TOLERANCE = 1e-11  # relative residual of the compatibility conditions of the clamped redundants (or, once
# Newton stalls, the formulation's `accuracy`: the curvature law's iterated response stalls it at about 1e-7)
RECORDED = ("theta", "x", "y", "N", "Q", "M", "y_s")  # the state's fields kept for every accepted step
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


class _Run:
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
        self.energy = not problem.is_monotonic if options.energy is None else options.energy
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

    def _trial(self, alpha: float, jump: bool = False):
        """The state at load factor α reached from the current one, and the ratios of its largest change of θ
        and of y_s to their bounds (> 1: the step is too big; infinite when the shape iteration fails). A jump
        (`_free_jump`) converges its shape by Newton to the absolute tolerance: its predictor reaches far, the
        plain steps' is close (and the answers of both then agree to rounding)."""
        old, R = self.state, self.state["R"]
        if self.small:
            N, Q, M = (alpha * f for f in self.unit_forces)
            if self.basis and self.restrain_at is None:
                R = self._redundants(alpha, Q, M)
                if R is None:
                    return None, np.inf, 0.0
                Q, M = self._with_redundants(Q, M, R)
            shear = self._law_shear(Q, M)
            kappa, y_s, q_eff, _ = self.form.response(shear, M, old, self.branches[-1], N)
            self.evaluations += 1
            theta, x, y = self._small_shape(kappa)
        else:
            theta = self._predictor(self.path[-1][0] + abs(alpha - self.alpha), 2 if jump else PREDICTOR_POINTS)
            newton, last = self.newton, np.inf  # Newton from the start when the last step needed it
            relative = 0.0 if jump else SHAPE_RELATIVE
            for iteration in range(self.options.max_iterations):
                if self.kernel is not None:  # the compiled evaluation (cljm/fast.py): the same operations
                    updated, x, y, N, Q, M, y_s, q_eff, kappa, compliance, size, change, trig = \
                        self._kernel_shape(theta, alpha)
                    shear = Q
                else:
                    trig = np.cos(theta), np.sin(theta)
                    x, y = centre_line(self.s, theta, half_ds=self.half_ds, trig=trig)
                    N, Q, M = internal_forces(self.s, theta, x, y, self.problem.loads, alpha, self.q,
                                              self.problem.loads.points, trig)  # Eq. 1–2
                    shear = self._law_shear(Q, M)
                    updated, kappa, y_s, q_eff, compliance = self._response(shear, M, N, with_compliance=True)
                    size, change = np.abs(updated - theta).max(), np.abs(updated - old["theta"]).max()
                residual = updated - theta
                if size <= SHAPE_TOLERANCE + relative * change:
                    theta = updated
                    break
                # plain iteration while it contracts fast; Newton once it diverges or lags
                newton = newton or size > LAG * last or iteration >= FIXED_POINT_ITERATIONS
                if not newton:
                    theta = updated
                else:  # Newton on θ − G(θ) = 0, G the shape that the forces on θ produce
                    # ∂κ_i/∂θ_i through the slip state: ∂Q_i/∂θ_i = N_i for dead loads (Eq. 1–2)
                    # (with the outboard measure this keeps the local term only: a quasi-Newton step)
                    slope = self.form.curvature_slope(shear, M, q_eff, self.state, self.branches[-1]) * N
                    theta = theta + self._newton_step(trig, alpha, N, Q, compliance, slope, residual)
                    self.newton_steps += 1
                last = size
            else:
                return None, np.inf, 0.0
            self.newton = newton
            if self.kernel is not None:
                x, y = self.kernel[1](theta, self.half_ds)[:2]
            else:
                x, y = centre_line(self.s, theta, half_ds=self.half_ds)
        # the rotation bound keeps the shape update accurate; with small geometry the shape does not enter
        rotation = 0.0 if self.small else change / self.options.max_rotation_step  # max|Δθ| of the accepted θ
        new = dict(theta=theta, x=x, y=y, N=N, Q=Q, M=M, y_s=y_s, kappa=kappa, q_eff=q_eff, R=R, Q_law=shear)
        return new, rotation, self.form.step_error(old, new)

    def _kernel_shape(self, theta: np.ndarray, alpha: float):
        """One shape evaluation by the compiled kernel (`Formulation.tip_shape`): what the numpy path of `_trial`
        computes, and max|θ_new − θ|, max|θ_new − θ_old|, (cos θ, sin θ)."""
        loads = self.problem.loads
        tip = (alpha * loads.tip_force[0], alpha * loads.tip_force[1], alpha * loads.tip_moment)
        out = self.form.tip_shape(self.kernel[0], theta, self.half_ds, tip, self.state, self.branches[-1])
        self.evaluations += 1
        return out

    def _predictor(self, t: float, points: int = PREDICTOR_POINTS) -> np.ndarray:
        """θ at distance t along the branch extrapolated from its last accepted states (Lagrange polynomial
        through up to PREDICTOR_POINTS of them: the start of a branch predicts no change)."""
        path = self.path[-points:]
        times = [tj for tj, _ in path]
        theta = None
        for j, (tj, value) in enumerate(path):
            weight = 1.0
            for m, tm in enumerate(times):
                if m != j:
                    weight *= (t - tm) / (tj - tm)
            if theta is None:
                theta = weight * value
            else:
                theta += weight * value
        return theta

    def _newton_step(self, trig: tuple[np.ndarray, np.ndarray], alpha: float, N: np.ndarray, Q: np.ndarray,
                     compliance: np.ndarray, slope: np.ndarray, residual: np.ndarray) -> np.ndarray:
        """δθ solving (I − ∂G/∂θ)·δθ = residual for the dead loads at load factor α, where G(θ) = θ0 + ∫ κ(M(θ),
        Q(θ)) ds (trapezoidal), κ linearised as compliance·δM + slope·δθ; `trig` = (cos θ, sin θ). A banded system
        in δθ and δM, O(n) (the dense Jacobian's linear system): δθ_0 = r_0, δθ_{i+1} − δθ_i − (h_i/2)(δκ_i +
        δκ_{i+1}) = r_{i+1} − r_i; δM_{n−1} = 0 (the tip moment is dead), δM_i − δM_{i+1} = −(h_i/2)(E_i·t_i δθ_i
        + E_i·t_{i+1} δθ_{i+1}), since M_i − M_{i+1} = Δx_i·E_y,i − Δy_i·E_x,i exactly for the trapezoidal shape
        and moments (Eq. 1–2), with E_i = F_out,i − (h_i/2)·α·q_i the outboard resultant of interval i."""
        c, sn = trig
        hd = self.half_ds
        ex = N[:-1] * c[:-1] + Q[:-1] * sn[:-1]  # F_out from N = F_out·t and Q = −F_out·n
        ey = N[:-1] * sn[:-1] - Q[:-1] * c[:-1]
        if self.q is not None:
            ex, ey = ex - alpha * hd * self.q[0][:-1], ey - alpha * hd * self.q[1][:-1]
        n = len(c)
        ab = np.zeros((7, 2 * n))  # LAPACK's band storage: 2 rows for the fill-in of the pivoting, then bands +2 … −2
        band = ab[2:]
        band[2, 0::2] = 1.0
        band[2, 2::2] -= hd * slope[1:]
        band[1, 3::2] = -hd * compliance[1:]
        band[4, 0:-2:2] = -1.0 - hd * slope[:-1]
        band[3, 1:-2:2] = -hd * compliance[:-1]
        band[3, 0:-2:2] = hd * (ex * c[:-1] + ey * sn[:-1])
        band[2, 1::2] = 1.0
        band[1, 2::2] = hd * (ex * c[1:] + ey * sn[1:])
        band[0, 3::2] = -1.0
        rhs = np.zeros(2 * n)
        rhs[0] = residual[0]
        rhs[2::2] = np.diff(residual)
        solution, info = dgbsv(2, 2, ab, rhs, overwrite_ab=1, overwrite_b=1)[2:]
        if info:
            raise np.linalg.LinAlgError(f"singular shape Jacobian (LAPACK gbsv info = {info})")
        return solution[0::2]

    def _law_shear(self, Q: np.ndarray, M: np.ndarray) -> np.ndarray:
        """The shear force the section law sees (N): Q, or with `shear_measure = "outboard"` its mean over the
        beam from each section out to the outermost load s_F, (M(s_F) − M(s))/(s_F − s) since dM/ds = Q (the
        local Q at and beyond s_F)."""
        if not self.outboard:
            return Q
        end = self.load_end
        arm = self.s[end] - self.s
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(arm > 0, (M[end] - M) / arm, Q)

    def _response(self, Q: np.ndarray, M: np.ndarray, N: np.ndarray, with_compliance: bool = False):
        """(θ, κ, y_s, q) of the sections under Q, M and N on the current branch (and the compliance used)."""
        kappa, y_s, q_eff, compliance = self.form.response(Q, M, self.state, self.branches[-1], N)
        self.evaluations += 1
        theta = cumulative(kappa, self.s, half_ds=self.half_ds)  # Eq. 19
        if self.curved:
            theta += self.theta0
        out = theta, kappa, y_s, q_eff
        return (*out, compliance) if with_compliance else out

    def _small_shape(self, kappa: np.ndarray):
        """(θ, x, y) in small geometry: a straight beam's elastic line on its supports (`kinematics`); an initially
        curved cantilever rotates each element of its initial shape by θ − θ0."""
        if self.problem.beam.is_straight:
            theta, w = elastic_line(self.s, kappa, self.problem.support, self.problem.beam)
            return theta, self.x0, self.y0 + w
        theta = self.theta0 + cumulative(kappa, self.s, self.ds)
        rot = theta - self.theta0
        return (theta, self.x0 - cumulative(np.sin(self.theta0) * rot, self.s, self.ds),
                self.y0 + cumulative(np.cos(self.theta0) * rot, self.s, self.ds))

    def _with_redundants(self, Q: np.ndarray, M: np.ndarray, R: np.ndarray):
        """Q and M with the redundants R (the clamped support moments, N·mm) added."""
        for value, (qk, mk) in zip(R, self.basis, strict=True):
            Q, M = Q + value * qk, M + value * mk
        return Q, M

    def _redundants(self, alpha: float, Q0: np.ndarray, M0: np.ndarray) -> np.ndarray | None:
        """The redundants at load factor α that make the section response compatible with the supports
        (`kinematics.compatibility`), by Newton with ∂κ/∂R_k = compliance·M_k + ∂κ/∂Q·Q_k; None if it fails.
        With the paper's tangent law and the explicit rule the increment is linear in R: one update."""
        old, origin, form = self.state, self.branches[-1], self.form
        beam = self.problem.beam
        support = self.problem.support.clamps(beam)
        R = old["R"] + (alpha - self.alpha) * self.redundant_rate
        previous = np.inf
        for _ in range(self.options.max_iterations):
            Q, M = self._with_redundants(Q0, M0, R)
            kappa, _, q, compliance = form.response(Q, M, old, origin, alpha * self.unit_forces[0])
            self.evaluations += 1
            residual = compatibility(self.s, kappa - self.kappa_ref, support, beam)
            scale = compatibility(self.s, np.abs(kappa - self.kappa_ref) + np.abs(kappa), support, beam)
            size = float(np.max(np.abs(residual) / (scale + 1e-300)))
            if size <= REDUNDANT_TOLERANCE or form.accuracy >= size > 0.5 * previous:  # converged, or stalled
                return R  # at what the formulation's response can give
            previous = size
            slope = form.curvature_slope(Q, M, q, old, origin)
            jacobian = np.stack([compatibility(self.s, compliance * mk + slope * qk, support, beam)
                                 for qk, mk in self.basis], axis=-1)
            R = R - np.linalg.solve(jacobian, residual)
        return None

    def _work_increment(self, old: dict, new: dict, old_alpha: float, alpha: float) -> float:
        """Work of the loads over a step from load factor `old_alpha` to `alpha` (trapezoidal), N·mm."""
        loads = self.problem.loads
        mean = 0.5 * (old_alpha + alpha)
        work = 0.0
        for k, (fx, fy) in self.point_work:
            work += fx * (new["x"][k] - old["x"][k]) + fy * (new["y"][k] - old["y"][k])
        work += loads.tip_moment * (new["theta"][-1] - old["theta"][-1])
        if self.q is not None:
            work += np.trapezoid(self.q[0] * (new["x"] - old["x"]) + self.q[1] * (new["y"] - old["y"]), self.s)
        return float(mean * work)

    # -- recording --------------------------------------------------------------------------------------
    def _record(self) -> None:
        st = self.state
        history = self.history
        for key in RECORDED:
            history[key].append(st[key])
        history["state"].append(self.form.section_state(st))
        self.load_factor.append(self.alpha)
        self.form.record(st, self.alpha)
        if self.energy:
            self.stored.append(self._stored_energy())

    def _stored_energy(self) -> float:
        """Elastic energy ∫∫ σ²/(2E)·b dy ds of the normal stresses (the interfaces store none), N·mm; σ is
        the branch origin's plus m times the virgin field of the increments divided by m."""
        st, origin, beam = self.state, self.branches[-1], self.problem.beam
        m = origin.m
        increments = [(st[k] - getattr(origin, k)) / m for k in ("N", "M", "kappa")]
        self.sigma = origin.sigma + m * self.form.sigma_field(self.heights, *increments, st["q_eff"])
        density = np.sum(self.sigma**2, axis=1) * beam.width * (beam.height / ENERGY_POINTS) / (2 * beam.youngs_modulus)
        return float(np.trapezoid(density, self.s))

    def _station_profiles(self, step: int) -> list[Profile]:
        """τ and σ through the height at every station for the current state: the origin's profile plus m times
        the virgin profile of the increments from the branch origin divided by m."""
        st, form, beam, origin = self.state, self.form, self.problem.beam, self.branches[-1]
        m, stations = origin.m, self.problem.stations
        increments = {k: (st[k] - getattr(origin, k)) / m for k in ("N", "Q", "M", "kappa")}
        station_q = [float(np.interp(x, self.s, st["q_eff"])) for x in stations]
        grids = []
        for q in station_q:
            ys = float(form.slip_boundary(q))
            grids.append(np.unique(np.concatenate((np.linspace(-beam.height / 2, beam.height / 2, PROFILE_POINTS),
                                                   [-ys, ys]))))
        sigmas, snapshot = form.normal_stress(self.s, stations, grids, increments["N"], increments["M"],
                                              increments["kappa"], st["y_s"], station_q)
        if snapshot:
            self.snapshots[step] = snapshot
        out = []
        for station, y, sigma in zip(stations, grids, sigmas, strict=True):
            dq = float(np.interp(station, self.s, increments["Q"]))
            tau = m * form.shear_stress(dq, y)
            sigma = m * sigma
            if station in origin.profiles:
                y0, tau0, sigma0 = origin.profiles[station]
                tau, sigma = tau + np.interp(y, y0, tau0), sigma + np.interp(y, y0, sigma0)
            out.append(Profile(step, float(station), self.alpha, y, tau, sigma))
        return out

    def _force(self, step: int) -> str:
        """'load factor α (load F N)' of a recorded step, for messages."""
        alpha = self.load_factor[step]
        force = float(np.hypot(*self.problem.total_load))
        return f"load factor {alpha:.4g}" + (f" (load {alpha * force:.4g} N)" if force else "")

    def _first_slip(self) -> float:
        """The load (N) at which the first interface slips: the formulation's first onset shear over the largest
        |Q| per unit load factor (with the elastic redundants; on the initial shape), times the load."""
        if self.unit_shear == 0:
            return float("nan")
        return self.form.first_onset / self.unit_shear * float(np.hypot(*self.problem.total_load))

    def _full_slip(self) -> float:
        """The load (N) at which the most loaded section slips through (the formulation's full-slip shear, Eq. 6
        for the paper's), like `_first_slip`."""
        if self.unit_shear == 0:
            return float("nan")
        full = self.form.extras.get("q_full", self.form.q_max)
        return full / self.unit_shear * float(np.hypot(*self.problem.total_load))

    def result(self, run_time: float) -> Result:
        fields = {k: np.concatenate(v).reshape(len(v), -1) for k, v in self.history.items()}  # one copy each
        flags, extras = self.form.review(fields, self._force)
        rotation = np.max(np.abs(fields["theta"] - self.theta0)) if self.small else 0.0
        if rotation > 0.1:
            flags.append(f"geometry 'small' with rotations up to {rotation:.3g} rad: use geometry 'large'")
        extras.update(self.form.extras, full_slip=self._full_slip(), snapshots=self.snapshots,
                      external_work=np.array(self.work))
        dissipated = None
        if self.energy:
            extras["stored_energy"] = np.array(self.stored)
            dissipated = extras["external_work"] - extras["stored_energy"]
        return Result(
            model=self.options.label, problem=self.problem, s=self.s, load_factor=np.array(self.load_factor),
            tip_dx=fields["x"][:, -1] - self.x0[-1], tip_dy=fields["y"][:, -1] - self.y0[-1], fields=fields,
            profiles=self.profiles, q_slip=self.form.q_slip, q_max=self.form.q_max, first_slip=self._first_slip(),
            dissipated=dissipated,
            extras=extras, flags=flags,
            info=dict(run_time_s=run_time, options=dataclasses.asdict(self.options),
                      accepted_steps=len(self.load_factor) - 1, trial_steps=self.trials,
                      evaluations=self.evaluations, newton_steps=self.newton_steps),
        )
