"""Incremental solution of the layer-wise stick–slip model along an arbitrary load path.

Each load step solves R(u) = f_int(u) − λ·f = 0 by Newton–Raphson. The interface law is elastic–perfectly
plastic with a return mapping at every interface node (history: plastic slip g_p per point):

    τ_trial = k_t·(g − g_p,old);  |τ_trial| ≤ τ_c: τ = τ_trial (stick, tangent k_t);
    else τ = τ_c·sign(τ_trial), g_p = g − τ/k_t (slip, consistent tangent 0),

with the friction capacity τ_c of each point from `Solver.capacity`: μ·p, plus μ·T/(b·l) at the nodes where a
surface passes a normal force T into the interface (`load_transfer = "surface"`).

The tangent is the layers' constant stiffness plus Σ c·k·Bᵀ·B over the sticking points, a symmetric positive
definite banded matrix factorised (`banded.Factor`) only when the stick set changes by more than `LOW_RANK`
points. A step that does not converge within `max_iterations` is halved, up to `max_cuts` times in a row; it then
grows back (`follow`, shared with the large model).
"""

from __future__ import annotations

import dataclasses
import time
from functools import cached_property

import numpy as np

from ..errors import SolverError, UnsupportedFeatureError
from ..problem import Problem
from ..schedule import TOLERANCE, legs
from . import kernels
from .banded import LOW_RANK, NEW_COLUMNS, Factor
from .events import extrapolate, key_of, stretch, walk
from .mesh import Mesh, dot, norm
from .options import AUTO_STICK_FACTOR, LayersOptions
from .pressure import Contact
from .supports import pressing_forces, rigid_mode_constraint, transmitted

NAME = "layers"
LINE_SEARCH_SLOPE = 0.01  # accept a step length once the slope of the potential has dropped to this fraction
LINE_SEARCH_EVALUATIONS = 30
ROUNDOFF_MARGIN = 1e3  # an exactly solved linear system may sit this far above `tolerance` by round-off
#: largest Newton correction, relative to u, after which a step may count as exactly solved (`Solver.step`): the
#: direct solve of a correction du errs by about κ·ε·|du| in a smooth mode that the residual's norm does not see
#: but its sums do (three-point, 5 free sheets, 400 elements: a correction of |u| left the statics check at
#: 1.7e-6; one more iteration, refinement on the same factor, at 1e-7), so a larger correction is refined once
REFINED_CORRECTION = 1e-2
#: a run that stops with its curve's last slope below this fraction of its first is at a load peak (`stop_reason`)
PEAK_SLOPE = 0.05
#: multiple of ε·C·(|w_a| + |w_b|), the round-off of an element's chord force, allowed to an exactly solved step
CHORD_ROUNDOFF = 16.0
#: tangent stiffness of a slipping point, relative to k_t, where sheets can float (two supports holding only w, an
#: asymmetric load, μ > 0): it keeps Newton's matrix regular in an iteration where a whole interface slips; the
#: residual, and so the converged answer, does not contain it
FLOATING_TANGENT = 1e-10
#: factors with slipping points kept for reuse, besides the all-stick one (an unloading stack returns to it)
KEPT_FACTORS = 2
#: farthest a slip front is guessed ahead per Newton iteration, nodes (`slip_ahead`)
AHEAD_NODES = 32
#: Newton iterations of a step in which the tangent takes the guess of `slip_ahead`
AHEAD_ITERATIONS = 20


def check_supported(problem: Problem, options: LayersOptions) -> None:
    """Reject what the model does not do, naming the feature."""
    if not problem.beam.is_straight:
        raise UnsupportedFeatureError(NAME, "an initially curved beam (beam.arc_radius or beam.initial_angle) in "
                                      "geometry = 'small'", "give geometry = 'large' (a cantilever) or a straight beam")


def stick_stiffness(problem: Problem, options: LayersOptions) -> float:
    """k_t in N/mm³: the option, or AUTO_STICK_FACTOR·E/δ when it is 0."""
    if options.stick_stiffness > 0:
        return options.stick_stiffness
    beam = problem.beam
    return AUTO_STICK_FACTOR * beam.youngs_modulus / beam.layer_thickness


def load_targets(problem: Problem, steps: int) -> list[float]:
    """Load factors to land on, in order: the ends of every leg of `schedule.legs` (path vertices and requested
    load factors), and between them the points of `steps` equal steps per path segment."""
    targets: list[float] = []
    vertices = iter(zip(problem.path[:-1], problem.path[1:], strict=True))
    a, b = next(vertices)
    for start, end in legs(problem):
        if start == b:
            a, b = next(vertices)
        tol = TOLERANCE * abs(b - a)
        lo, hi = min(start, end) + tol, max(start, end) - tol
        targets.extend(g for g in np.linspace(a, b, steps + 1)[1:-1] if lo < g < hi)
        targets.append(end)
    return targets


class Solver:
    """State of one incremental solve: mesh, operators, displacement, interface history."""

    def __init__(self, problem: Problem, options: LayersOptions, progress=None):
        self.problem, self.options, self.progress = problem, options, progress
        self.mesh = mesh = Mesh(problem, options.element_count(problem))
        self.kt = stick_stiffness(problem, options)
        self.mu, self.pressure = problem.beam.friction, problem.pressure
        self.mu_p = self.mu * self.pressure
        self.contact_state = Contact(problem, options)  # p_k of the contact law (layers/pressure.py)
        own_band, self.bulk_own = mesh.bulk_matrix(chord=False)  # the sheets' own stiffness, without the chord mode
        chord_op, self.chord_stiffness = mesh.chord_operator()
        self.chord_op_t = chord_op.T.tocsr()
        self.bulk_band = own_band + mesh.chord_band(self.chord_stiffness)  # K_bulk, upper band
        self.chord_elements = mesh.chord_dofs()  # (elements, 4)
        self.chord_dofs = self.chord_elements.T
        self.slip_op, self.weight, self.band_map = mesh.interface_operator()
        self.contact = self.contact_forces(problem)
        self.transfers = any(np.any(value) for value in self.contact.values())
        self._constant_cap = (None, None)  # (p_k, its capacity) of `capacity` without surface transfer
        self.cap = self.capacity(0.0)
        floating = rigid_mode_constraint(problem)
        self.slip_tangent = FLOATING_TANGENT if floating is not None and floating.sheets != "all" else 0.0
        self.slip_op_t = self.slip_op.T.tocsr()
        self.force = mesh.load_vector(problem)
        self.force_norm = norm(self.force) or 1.0
        self.u = np.zeros(mesh.ndof)
        self.gp = np.zeros(self.slip_op.shape[0])
        self.tau = np.zeros(self.slip_op.shape[0])  # converged interface traction τ_xy, MPa
        self.factor: Factor | None = None
        self.factors: list[Factor] = []  # the last KEPT_FACTORS factorised with some point slipping, newest first
        self.stuck: Factor | None = None  # the factor of the all-stick tangent
        self.walked = None  # (u, state) of a walk that followed the path exactly to its target (`events.walk`)
        self.factorisations = 0
        self.iterations = 0
        self.cuts = 0
        self.load_factor = 0.0

    @cached_property
    def bulk(self):
        """K_bulk (CSR): the sheets' own stiffness plus the chord mode Vᵀ·C·V (the solve uses `bulk_product`)."""
        chord_op = self.chord_op_t.T
        return (self.bulk_own + chord_op.T @ chord_op.multiply(self.chord_stiffness[:, None])).tocsr()

    def contact_forces(self, problem: Problem) -> dict[int, np.ndarray]:
        """Normal force (N) that surface-transferred loads pass into each interface point at load factor +1 and
        −1 (`supports.transmitted`; zeros for `load_transfer = 'shared'`)."""
        mesh, n = self.mesh, self.mesh.n
        out = {1: np.zeros((mesh.elements + 1, n - 1)), -1: np.zeros((mesh.elements + 1, n - 1))}
        for s, fy in pressing_forces(problem):
            node = mesh.node_at(s)
            for sign in (1, -1):
                out[sign][node] += transmitted(sign * fy, n)
        return {sign: value.ravel() for sign, value in out.items()}

    def capacity(self, load_factor: float) -> np.ndarray:
        """Friction capacity τ_c (MPa) of every interface point at `load_factor`: μ·p plus the point capacity
        μ·T (N) of the normal force T a surface passes through it, per its area b·l."""
        pk = self.contact_state.pk
        if not self.transfers:  # no point capacity: the same array while p_k stays (`_constant_cap`)
            if self._constant_cap[0] is not pk:
                self._constant_cap = (pk, np.broadcast_to(self.mu * pk, self.weight.shape).copy())
            return self._constant_cap[1]
        extra = self.contact[1 if load_factor >= 0 else -1]
        return self.mu * (pk + abs(load_factor) * extra / self.weight)

    def dissipation(self, start_cap: np.ndarray, gp: np.ndarray) -> float:
        """Friction work of a step to the plastic slip gp, Σ τ_c·c·|Δg_p| with the step's final capacity (N·mm)."""
        return float(np.sum(self.weight * self.cap * np.abs(gp - self.gp)))

    def info(self, started: float) -> dict:
        """The result's solver record: run time since `started` (s), options and counters."""
        return {"run_time_s": time.perf_counter() - started, "options": dataclasses.asdict(self.options),
                "stick_stiffness": self.kt, "newton_iterations": self.iterations,
                "factorisations": self.factorisations, "step_cuts": self.cuts, "elements": self.mesh.elements,
                "dofs": self.mesh.ndof,
                "half_bandwidth": self.mesh.kd}

    def first_slip_factor(self) -> float:
        """|load factor| at which the first interface point slips on the first leg of the path: before any slip
        the response is linear, τ = λ·τ₁ with τ₁ of the all-stick solution at λ = 1, and a point slips when
        λ·|τ₁| reaches μp + λ·μT₁/(b·l). inf if no point ever slips."""
        sign = 1 if self.problem.path[1] > 0 else -1
        stuck = np.zeros(len(self.gp), np.int8)
        u1 = self.solve_tangent(stuck, self.force, fixed=True)
        # one step of iterative refinement: the stack's chord stiffness makes K_t's condition n² times larger
        u1 = u1 + self.solve_tangent(stuck, self.force - self.bulk_product(u1)
                                     - self.slip_op_t @ (self.weight * self.kt * (self.slip_op @ u1)))
        g1 = self.slip_op @ u1
        self.rate_cache = (key_of(stuck, None), u1, g1, True)  # also the walk's refined all-stick rate (`rates`)
        tau1 = np.abs(self.kt * g1)
        margin = tau1 - self.mu * self.contact[sign] / self.weight
        reached = margin > 0
        return float(np.min(self.mu_p / margin[reached])) if reached.any() else float("inf")

    @property
    def walks(self) -> bool:
        """Whether `predict` follows the piecewise linear path of the small model with the vacuum law
        (`events.walk`), so that `follow` may take its quiet stretches at once (`events.stretch`)."""
        return type(self).predict is Solver.predict and not self.contact_state.law.curved

    def predict(self, previous, current: float, target: float) -> np.ndarray | None:
        """Start of the Newton iteration for a step current → target: with the vacuum law the end of the
        piecewise linear path (`events.walk`), else `extrapolate`."""
        if not self.contact_state.law.curved:
            return walk(self, previous, current, target)
        return extrapolate(self.u, previous, current, target)

    def interface(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return mapping at every interface point: slip g, traction τ_xy (MPa), new plastic slip, and the
        signed state (0 stick, ±1 slipping in the sense of ±g)."""
        return self.mapped(u)[:4]

    def mapped(self, u: np.ndarray):
        """`interface` at u and the interface forces Bᵀ·(c·τ) on the dofs (`kernels.interface`)."""
        cols, vals = self.slip_rows
        return self.kernels.interface(u, cols, vals, self.gp, self.kt, self.cap, self.weight, u.size)

    @cached_property
    def slip_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """The slip operator's rows (cols, vals) of `kernels.slip_rows`."""
        return kernels.slip_rows(self.slip_op)

    @cached_property
    def kernels(self):
        """The compiled kernels, or their numpy twins without numba (`kernels.active`)."""
        return kernels.active()

    def residual(self, u: np.ndarray, tau: np.ndarray, load_factor: float) -> np.ndarray:
        return self.bulk_product(u) + self.slip_op_t @ (self.weight * tau) - load_factor * self.force

    def bulk_product(self, u: np.ndarray) -> np.ndarray:
        """K_bulk·u, with the stack's share of the chord mode as Vᵀ·(C·(V·u)) (`Mesh.chord_operator`): formed
        from each element's chord amplitude first, its round-off is ε·C·|l_e·θ| instead of ε·C·|w|, which in a
        slipped stack (C is n² times the sheets' own bending) would exceed the Newton tolerance."""
        own = self.bulk_own
        return self.kernels.bulk_product(u, own.indptr, own.indices, own.data, self.chord_elements, self.mesh.le,
                                         self.chord_stiffness)  # v·w_e with w_a − w_b first (`Mesh.chord_vectors`)

    def within_roundoff(self, u: np.ndarray, residual: np.ndarray, limit: float) -> bool:
        """Whether `residual` at u is no larger than that of an exactly solved step (`roundoff`)."""
        size = norm(residual)
        return size <= ROUNDOFF_MARGIN * limit or size <= self.roundoff(u, limit)

    def roundoff(self, u: np.ndarray, limit: float) -> float:
        """Largest residual norm of an exactly solved piecewise linear step at u: ROUNDOFF_MARGIN·`limit`, or the
        chord mode's representation floor if larger: w is known to ε·|w| only, so each element's chord force
        C·(v·w_e) (`bulk_product`) to about ε·C·(|w_a| + |w_b|) (a slipped stack far from its jammed stiffness);
        CHORD_ROUNDOFF times that (measured on the FEA cycle, n = 25, 400 elements, 149 mm: residuals of exact
        steps up to 4.4 times it)."""
        padded = np.abs(np.append(u, 0.0))
        floor = self.chord_op_t @ (CHORD_ROUNDOFF * np.finfo(float).eps * self.chord_stiffness
                                   * (padded[self.chord_dofs[0]] + padded[self.chord_dofs[2]]))
        return max(ROUNDOFF_MARGIN * limit, norm(floor))

    def solve_tangent(self, state: np.ndarray, rhs: np.ndarray, fixed: bool = False) -> np.ndarray:
        """Solve K_t·x = rhs with the consistent tangent of the signed interface `state` (`banded.Factor`): the
        factors of a recent stick set (the all-stick one and the last `KEPT_FACTORS` others) are reused by the
        Woodbury identity where at most `LOW_RANK` points changed state, otherwise K_t is factorised afresh.
        `fixed`: rhs is an array never changed (`Factor.solve`)."""
        stick = state == 0
        if self.needs_factorisation(stick):
            tangent = self.kt * np.where(stick, 1.0, self.slip_tangent)
            self.factor = self.factorise(self.kernels.tangent_lower(*self.lower_map, tangent), stick, lower=True)
            if stick.all():  # kept for good: every unloading returns to it
                self.stuck = self.factor
            else:
                self.factors = [self.factor, *self.factors[:KEPT_FACTORS - 1]]
        return self.factor.solve(stick, rhs, self.slip_rows, self.kt * (1.0 - self.slip_tangent) * self.weight,
                                 fixed)

    def needs_factorisation(self, stick: np.ndarray) -> bool:
        """Whether no kept factor serves the stick set `stick` (else the first that does becomes `factor`)."""
        for factor in (self.factor, self.stuck, *self.factors):
            if factor is not None and not factor.stale(stick, LOW_RANK, NEW_COLUMNS):
                self.factor = factor
                return False
        return True

    @cached_property
    def lower_map(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(K_bulk's lower band as rows (dofs, kd + 1), and of each pair of `band_map` its place there, coefficient
        and point): `kernels.tangent_lower` assembles the tangent's lower band from these."""
        kd, ndof, pairs = self.mesh.kd, self.mesh.ndof, self.band_map
        cj = pairs.flat % ndof
        ci = pairs.flat // ndof - kd + cj  # A[ci, cj], ci ≤ cj, at lower[cj − ci, ci]
        return (np.ascontiguousarray(self.kernels.lower_band(self.bulk_band, kd).T), ci * (kd + 1) + cj - ci,
                pairs.coefficient, pairs.point)

    def factorise(self, band: np.ndarray, stick: np.ndarray, lower: bool = False) -> Factor:
        """`banded.Factor` of the tangent with upper band `band` (or lower, `Factor`) for the stick set `stick`."""
        self.factorisations += 1

        def singular(info):
            return SolverError(NAME, self.load_factor, f"the tangent stiffness is singular (LAPACK gbtrf info "
                               f"{info})", "check the beam data and the supports")

        return Factor(band, self.mesh.kd, stick, singular, lower)

    def state(self, u: np.ndarray, load_factor: float):
        """(u, τ, g_p, g, signed interface state, residual) of displacement u at `load_factor`."""
        g, tau, gp, state, forces = self.mapped(u)
        return u, tau, gp, g, state, self.bulk_product(u) + forces - load_factor * self.force

    def step(self, load_factor: float, start: np.ndarray | None = None):
        """Newton iterations at `load_factor` from the last converged state: the converged (u, τ, g_p, g,
        state, residual), or None if it did not converge within `max_iterations`.

        The step minimises the convex, piecewise quadratic incremental potential; each Newton direction is
        followed by a line search on its slope R(u + α·du)·du (Illinois regula falsi), which keeps the
        iteration from cycling between stick sets. The step has converged when the residual is below
        `tolerance` (relative to the load vector), or when a full Newton step left every interface point in
        the state its tangent assumed (the piecewise linear equations are then solved exactly), was no larger
        than `REFINED_CORRECTION` of u (else refined once more) and the residual is within its round-off
        (`roundoff`). With the curvature contact law the friction capacity is
        re-evaluated from every iterate (`Contact.update`, explicit in the return mapping) and the step has
        converged only once it has stopped moving."""
        self.load_factor = load_factor
        contact = self.contact_state
        kept = contact.pk
        contact.predict(load_factor)
        self.cap = self.capacity(load_factor)
        current = self.state(self.u.copy() if start is None else start, load_factor)
        limit = self.options.tolerance * self.force_norm
        walked, self.walked = self.walked, None
        exact = walked is not None and walked[0] is start and np.array_equal(walked[1], current[4]) \
            and self.within_roundoff(current[0], current[-1], limit)  # the walk solved the piecewise linear path
        ahead = None
        for iteration in range(self.options.max_iterations):
            if contact.update(self, current[0], load_factor):
                current, exact = self.state(current[0], load_factor), False
            elif exact or norm(current[-1]) <= limit:
                contact.accept(load_factor)
                return current
            self.iterations += 1
            assumed = current[4] if ahead is None else np.where(ahead, 1, current[4]).astype(np.int8)
            du = -self.solve_tangent(assumed, current[-1])
            following, full = self.line_search(current, du, load_factor)
            exact = full and ahead is None and np.array_equal(following[4], current[4]) \
                and norm(du) <= REFINED_CORRECTION * norm(following[0]) \
                and self.within_roundoff(following[0], following[-1], limit)
            ahead = slip_ahead(assumed, following[4], self.kt * (following[3] - self.gp), following[1], self.cap,
                               self.weight, self.mesh.n - 1) if iteration < AHEAD_ITERATIONS else None
            ahead = ahead if ahead is not None and ahead.any() else None
            current = following
        if not contact.update(self, current[0], load_factor) and (exact or norm(current[-1]) <= limit):
            contact.accept(load_factor)
            return current
        contact.pk = kept
        return None

    def line_search(self, start, du: np.ndarray, load_factor: float):
        """(state at u + α·du with |R·du| ≤ LINE_SEARCH_SLOPE·|R₀·du|, whether α = 1).

        Along the line, R(α)·du = R₀·du − c·τ₀·(B·du) + α·du·K·du + c·τ(α)·(B·du), so each trial length costs
        one return mapping and no matrix product."""
        u0, tau0, g0 = start[0], start[1], start[3]
        slope0 = dot(start[-1], du)
        if slope0 >= 0:
            return self.state(u0 + du, load_factor), True
        dg = self.slip_op @ du
        weighted = self.weight * dg
        fixed = slope0 - dot(tau0, weighted)
        curvature = dot(du, self.bulk_product(du))

        def slope(alpha: float) -> float:
            trial = self.kt * (g0 + alpha * dg - self.gp)
            return fixed + alpha * curvature + dot(np.clip(trial, -self.cap, self.cap), weighted)

        fb = slope(1.0)
        if fb <= LINE_SEARCH_SLOPE * abs(slope0):
            return self.state(u0 + du, load_factor), True
        return self.state(u0 + illinois(slope, slope0, fb) * du, load_factor), False


def slip_ahead(assumed: np.ndarray, state: np.ndarray, trial: np.ndarray, tau: np.ndarray, cap: np.ndarray,
               weight: np.ndarray, interfaces: int) -> np.ndarray:
    """Stuck points to take as slipping in the next tangent (a boolean mask over the points, rows (node, interface)).

    A point that the last tangent held stuck but that the return mapping found past its limit is a slip front
    that the stiff stick law has pinned: the stuck solution concentrates on it the force that the slipping zone
    would spread over the next points along s, so a plain active-set Newton moves a front by one node per
    iteration. Its excess (|τ_trial| − τ_c)·c is handed on along its interface to the consecutive stuck points
    beyond it (both sides shared if both are stuck), each taking its margin (τ_c − sign·τ)·c, at most
    AHEAD_NODES; the points it fills are the guess. The guess only shapes the tangent: the return mapping and the
    residual decide the state, so the converged answer does not depend on it."""
    newly = np.flatnonzero((assumed == 0) & (state != 0))
    ahead = np.zeros(state.size, dtype=bool)
    if newly.size == 0:
        return ahead
    nodes = state.size // interfaces
    node, k = np.divmod(newly, interfaces)
    sign = np.sign(trial[newly])
    excess = (np.abs(trial[newly]) - cap[newly]) * weight[newly]
    steps = np.arange(1, AHEAD_NODES + 1)
    sides = []
    for d in (1, -1):
        neighbour = node[:, None] + d * steps[None, :]
        inside = (neighbour >= 0) & (neighbour < nodes)
        points = np.clip(neighbour, 0, nodes - 1) * interfaces + k[:, None]
        stuck = np.cumprod(inside & (state[points] == 0), axis=1).astype(bool)  # the run of stuck points
        sides.append((points, stuck))
    share = excess / np.maximum(sum(stuck[:, 0].astype(int) for _, stuck in sides), 1)
    for points, stuck in sides:
        margin = np.where(stuck, (cap[points] - sign[:, None] * tau[points]) * weight[points], np.inf)
        ahead[points[stuck & (np.cumsum(margin, axis=1) <= share[:, None])]] = True
    return ahead


def illinois(slope, slope0: float, slope1: float) -> float:
    """Step length α in (0, 1) where the potential's slope(α) has dropped to LINE_SEARCH_SLOPE of |slope(0)|, by
    Illinois regula falsi between slope(0) = slope0 < 0 and slope(1) = slope1 > 0 (the last iterate if it runs
    out of evaluations)."""
    a, fa, b, fb = 0.0, slope0, 1.0, slope1
    alpha, side = 1.0, 0
    for _ in range(LINE_SEARCH_EVALUATIONS):
        alpha = (a * fb - b * fa) / (fb - fa)
        value = slope(alpha)
        if abs(value) <= LINE_SEARCH_SLOPE * abs(slope0):
            break
        if value < 0:
            a, fa = alpha, value
            if side == -1:
                fb /= 2
            side = -1
        else:
            b, fb = alpha, value
            if side == 1:
                fa /= 2
            side = 1
    return alpha




def stop_reason(partial, options: LayersOptions) -> tuple[str, str]:
    """(reason, fix) of a run whose step could not be completed, from its curve so far (`partial`, a Result): at
    a load peak (the curve's last slope below `PEAK_SLOPE` of its first) no state beyond exists under load control;
    else Newton's limits are the cause."""
    load, deflection = np.abs(partial.load), np.abs(partial.deflection)
    if load.size >= 3 and deflection[1] > 0 and deflection[-1] > deflection[-2]:
        first = load[1] / deflection[1]
        last = (load[-1] - load[-2]) / (deflection[-1] - deflection[-2])
        if last < PEAK_SLOPE * first:
            return (f"the load is at its peak, about {load[-1]:.4g} N at {deflection[-1]:.4g} mm (the curve's slope "
                    f"fell to {100 * last / first:.2g} % of its initial slope): no state beyond it exists under load "
                    "control (on rollers: the stack is drawn through them)",
                    "lower the load below the peak, or raise the pressure or friction")
    return (f"Newton did not converge in {options.max_iterations} iterations after {options.max_cuts} step halvings",
            "raise solver.max_iterations or solver.max_cuts, or solver.steps")


def follow(run: Solver, history, result, started: float):
    """Follow the load path of `run.problem` with `run` (small or large geometry), recording every converged
    step in `history`; `result(info)` makes the `Result` (also the partial one of a `SolverError`).

    The load lands on every target of `load_targets`; a step that does not converge is halved, at most
    `max_cuts` times in a row, and grows back after the next converged one."""
    options = run.options
    current = 0.0
    previous = None  # (load factor, u) of the step before the last one, for the predictor
    targets = load_targets(run.problem, options.steps)
    reached = 0  # targets reached by a quiet stretch (`events.stretch`) ahead of the loop
    for index, target in enumerate(targets):
        if index < reached:
            continue
        ahead = stretch(run, targets[index:], current) if run.walks else None
        if ahead is not None:
            loads, rows = ahead
            for load, (u, tau, gp, dissipated) in zip(loads, rows, strict=True):
                previous = (current, run.u)
                run.u, run.gp, run.tau = u, gp, tau
                current = float(load)
                history.record(current, u, tau, dissipated)
                if run.progress is not None:
                    run.progress(current, f"{history.steps} steps, {run.factorisations} factorisations")
            reached = index + len(loads)
            continue
        increment = target - current
        cuts = 0
        while current != target:
            trial = target if abs(target - current) <= abs(increment) * (1 + 1e-12) else current + increment
            start_cap = run.cap
            state = run.step(trial, run.predict(previous, current, trial))
            if state is None:
                cuts += 1
                run.cuts += 1
                if cuts > options.max_cuts:
                    partial = result(run.info(started))
                    reason, fix = stop_reason(partial, options)
                    raise SolverError(NAME, current, reason, fix, partial=partial)
                increment /= 2
                continue
            u, tau, gp = state[0], state[1], state[2]
            dissipated = run.dissipation(start_cap, gp)
            previous = (current, run.u)
            run.u, run.gp, run.tau = u, gp, tau
            current = trial
            history.record(current, u, tau, dissipated)
            if cuts:
                increment *= 2
            if run.progress is not None:
                run.progress(current, f"{history.steps} steps, {run.factorisations} factorisations")
    return result(run.info(started))
