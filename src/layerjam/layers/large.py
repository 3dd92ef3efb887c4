"""The layer-wise stick–slip model in large geometry (`geometry = "large"`, docs/large-deflections.md): a shared
centre line of finite rotation, every sheet its own axial displacement along the current tangent, interfaces
slipping by g_k = u_{k+1} − u_k + δ·θ, elastic–perfectly-plastic with the return mapping of the small model
(`Solver.interface`) and the friction limit of a `ContactLaw` (vacuum or curvature), dead loads, any load path.

Each load step is solved by Newton–Raphson (tangent: the linear stiffness, the stick stiffness at sticking
points and the geometric stiffness of the loads on θ; the small coupling of θ with the stack's mean stretch
through the loads is left out of the tangent, so that the half-bandwidth stays n + 1, which costs a few more
iterations, not accuracy) with a line search on the slope R(x + α·dx)·dx; each Newton direction solves the step's
piecewise linear model on the factors (`LargeSolver.model_direction`: the stick/slip search costs back
substitutions, not residuals); the LU factors are kept across stick/slip changes by Woodbury updates. With the
curvature contact law the friction limit is explicit in the return mapping and re-evaluated from every Newton
iterate; a step has converged when the residual is small and the limit has moved by less than `CAP_TOLERANCE`·μp
in the last iteration.
"""

from __future__ import annotations

import numpy as np

from ..cljm.section import SectionLaw
from ..contact import ContactLaw
from ..errors import UnsupportedFeatureError
from ..problem import Problem
from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING, Profile, Result
from ..schedule import is_requested
from ..statics import internal_forces
from .corotational import Mesh
from .events import extrapolate
from .mesh import dot, norm
from .options import LayersOptions
from .output import SLIP_TOLERANCE
from .solver import (
    AHEAD_ITERATIONS,
    LINE_SEARCH_SLOPE,
    LOW_RANK,
    NAME,
    NEW_COLUMNS,
    Solver,
    illinois,
    slip_ahead,
    stick_stiffness,
)
from .supports import on_rollers

CAP_TOLERANCE = 1e-6  # fixed point of the curvature friction limit, relative to μp
SECANT_MEMORY = 5  # directions mixed by `Secant`
#: most active-set iterations on the step's piecewise linear model per Newton iteration (`model_direction`)
MODEL_ITERATIONS = 10
#: `model_direction` stops once the model's residual is this fraction of the true one at its start
MODEL_REDUCTION = 1e-2
SLOW = 0.1  # refactorise the tangent after an iteration that reduced the residual by less than this factor


def check_supported(problem: Problem) -> None:
    """Reject what the large-geometry model does not do, naming the feature."""
    support, beam = problem.support, problem.beam
    if on_rollers(support):
        if not support.has_overhangs(beam):
            raise UnsupportedFeatureError(NAME, "geometry = 'large' on two supports without overhangs (the stack "
                                          "slides over its rollers and would leave them)",
                                          "give support.span shorter than beam.length, or geometry = 'small'")
        if support.load_transfer == "surface":
            raise UnsupportedFeatureError(NAME, "geometry = 'large' with support.load_transfer = 'surface'",
                                          "give load_transfer = 'shared', or geometry = 'small'")
    elif not support.large_geometry:
        raise UnsupportedFeatureError(NAME, f"geometry = 'large' with support.type = '{support.type}'",
                                      "use geometry = 'small'")
    if not problem.beam.is_straight and not support.cantilevered:  # curved cantilevers: layers/curved.py
        raise UnsupportedFeatureError(NAME, "an initially curved beam (beam.arc_radius or beam.initial_angle) on "
                                      f"support.type = '{support.type}'", "give a straight beam or a cantilever")


class LargeSolver(Solver):
    """State of one incremental solve in large geometry; reuses the small model's return mapping
    (`interface`), factorisation and predictor."""

    #: refactorise after an iteration that converged slowly (`SLOW`) with an unchanged stick set and friction
    #: limit: the lagging geometric stiffness of the loads on θ is then the likely cause
    REFRESH = True
    #: mix the Newton directions of iterations with the same tangent (`Secant`): no gain on the cantilever, whose
    #: tangent is nearly consistent (measured, paper FEA case n = 25: vacuum law 311 iterations either way,
    #: curvature law 579 without, 589 with)
    MIXING = False

    def __init__(self, problem: Problem, options: LayersOptions, law: ContactLaw, progress=None):
        self.problem, self.options, self.law, self.progress = problem, options, law, progress
        self.mesh = mesh = self.make_mesh(problem, options.element_count(problem))
        self.kt = stick_stiffness(problem, options)
        self.slip_tangent = 0.0  # tangent of a slipping point relative to k_t (rollers: `rollers.FLOATING_TANGENT`)
        self.bulk_band, self.bulk = mesh.bulk_matrix()
        self.slip_op, self.weight, self.band_map = mesh.interface_operator()
        self.slip_op_t = self.slip_op.T.tocsr()
        self.kinematics_op = mesh.kinematics_operator()
        self.kinematics_op_t = self.kinematics_op.T.tocsr()
        self.outboard = mesh.outboard_forces(problem) if problem.support.cantilevered else None  # (ne, 2), λ = 1
        self.moment = mesh.moment_vector(problem)
        self.cap = np.full(self.slip_op.shape[0], law.friction_limit())
        self.u = np.zeros(mesh.ndof)
        self.gp = np.zeros(self.slip_op.shape[0])
        self.force_norm = norm(self.residual_loads(self.u, 1.0)) or 1.0
        self.factor = None
        self.elastic: tuple | None = None  # (x, load factor, K·x − f(x)) of `residual`
        self.factorisations = self.iterations = self.cuts = self.model_iterations = 0
        self.load_factor = 0.0

    def predict(self, previous, current: float, target: float) -> np.ndarray | None:
        """Newton's start: the last increment scaled (`solver.extrapolate`)."""
        return extrapolate(self.u, previous, current, target)

    def make_mesh(self, problem: Problem, elements: int) -> Mesh:
        """The mesh: `elements` equal elements clamped at s = 0."""
        return Mesh.cantilever(problem, elements)

    # ---- geometry of the loads -----------------------------------------------------------------------
    def kinematics(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(θ of x at the nodes, rad; the centre line's stretch ē per element): linear in x, so that along a
        line x₀ + α·dx they are kin(x₀) + α·kin(dx)."""
        both = self.kinematics_op @ x
        return both[:self.mesh.elements + 1], both[self.mesh.elements + 1:]

    def frame(self, kin, load_factor: float) -> tuple[float, np.ndarray]:
        """(rigid rotation φ added to θ of x, rad; (elements, 2) resultant F_e of the forces outboard of each
        element, N) at the kinematics `kin` of x: the clamp's frame and the dead loads at `load_factor`."""
        return 0.0, load_factor * self.outboard

    def _element_terms(self, kin, load_factor: float):
        theta, stretch = kin
        phi, g = self.frame(kin, load_factor)
        mid = 0.5 * (theta[1:] + theta[:-1]) + phi
        c, sn = np.cos(mid), np.sin(mid)
        axial = g[:, 0] * c + g[:, 1] * sn  # F_out·t (Eq. 2)
        shear = g[:, 0] * sn - g[:, 1] * c  # −F_out·n (Eq. 2)
        return mid, stretch, axial, shear

    def loads(self, kin, load_factor: float) -> tuple[np.ndarray, np.ndarray]:
        """The dead loads' generalised forces at the kinematics `kin`, per element: (−half on θ at both nodes,
        N·mm; axial/n on every sheet, + at the end node, − at the start, N)."""
        _, stretch, axial, shear = self._element_terms(kin, load_factor)
        return 0.5 * self.mesh.le * (1 + stretch) * shear, axial

    def residual_loads(self, x: np.ndarray, load_factor: float) -> np.ndarray:
        """−∂(load potential)/∂x at x: the generalised external forces of the dead loads on the current shape,
        Aᵀ·[on θ; axial·l] (`Mesh.kinematics_operator`)."""
        half, axial = self.loads(self.kinematics(x), load_factor)
        on_theta = np.zeros(self.mesh.elements + 1)  # −half at both nodes of each element
        on_theta[1:] -= half
        on_theta[:-1] -= half
        return self.kinematics_op_t @ np.concatenate([on_theta, axial * self.mesh.le]) + load_factor * self.moment

    def loads_along(self, kin, dkin, load_factor: float) -> float:
        """residual_loads(x)·dx without the tip moment's constant share, from kin = kinematics(x) and
        dkin = kinematics(dx): per element, not per dof (Σ_i Δdu_i = n·l·dē)."""
        half, axial = self.loads(kin, load_factor)
        dtheta, dstretch = dkin
        return dot(axial, self.mesh.le * dstretch) - dot(half, dtheta[1:] + dtheta[:-1])

    def load_potential(self, x: np.ndarray) -> float:
        """Work conjugate of the loads at load factor 1: Σ F_e·(Δr_e − Δr_e,0) + f_M·x, N·mm."""
        mid, stretch, _, _ = self._element_terms(self.kinematics(x), 1.0)
        le = self.mesh.le
        chord = np.stack([(1 + stretch) * np.cos(mid) - 1, (1 + stretch) * np.sin(mid)], axis=1) * le[:, None]
        return float(np.sum(self.outboard * chord)) + dot(self.moment, x)

    def positions(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θ, x, y) of the centre line at the nodes, clamp at the origin."""
        kin = self.kinematics(x)
        mid, stretch, _, _ = self._element_terms(kin, 0.0)
        le = self.mesh.le
        px = np.concatenate([[0.0], np.cumsum(le * (1 + stretch) * np.cos(mid))])
        py = np.concatenate([[0.0], np.cumsum(le * (1 + stretch) * np.sin(mid))])
        return kin[0], px, py

    # ---- equilibrium ----------------------------------------------------------------------------------
    def residual(self, x: np.ndarray, tau: np.ndarray, load_factor: float) -> np.ndarray:
        """K·x + Bᵀ·c·τ − f(x); K·x − f(x) is kept for the last (x, load factor), so that a new friction limit at
        the same iterate (the curvature law) costs the interfaces' share only (x is never changed in place)."""
        if self.elastic is None or self.elastic[0] is not x or self.elastic[1] != load_factor:
            self.elastic = (x, load_factor, self.bulk @ x - self.residual_loads(x, load_factor))
        return self.elastic[2] + self.slip_op_t @ (self.weight * tau)

    def solve_tangent(self, x: np.ndarray, state: np.ndarray, rhs: np.ndarray, fresh: bool) -> np.ndarray:
        """Solve K_t·dx = rhs (`banded.Factor`): the factors are kept while at most LOW_RANK points differ from
        the factorised stick set (Woodbury updates), so that a slip front moving a node per iteration costs a
        few back substitutions, not a factorisation. The geometric part of the tangent (the loads on θ) lags
        until the next factorisation, or is refreshed when `fresh` (`REFRESH`: the last iteration converged
        slowly with an unchanged stick set and friction limit)."""
        mesh = self.mesh
        stick = state == 0
        if fresh or self.factor is None or self.factor.stale(stick, LOW_RANK, NEW_COLUMNS):
            tangent = self.kt * np.where(stick, 1.0, self.slip_tangent)
            band = self.bulk_band + (self.band_map @ tangent).reshape(self.bulk_band.shape)
            _, stretch, axial, _ = self._element_terms(self.kinematics(x), self.load_factor)
            self.geometric = 0.25 * mesh.le * (1 + stretch) * axial
            mesh.add_theta_pairs(band, self.geometric)  # ∂²(−λF·Δr)/∂θ̄² · (½)²
            self.factor = self.factorise(band, stick)
        return self.factor.solve(stick, rhs, self.slip_op, self.kt * (1.0 - self.slip_tangent) * self.weight)

    def state(self, x: np.ndarray, load_factor: float):
        g, tau, gp, state = self.interface(x)
        return x, tau, gp, g, state, self.residual(x, tau, load_factor)

    def step(self, load_factor: float, start: np.ndarray | None = None):
        """Newton iterations at `load_factor`: the converged (x, τ, g_p, g, state, residual), or None. With the
        curvature law the friction limit is re-evaluated from every iterate (explicit in the return mapping)
        and the step has converged when the residual is small and the limit has stopped moving."""
        self.load_factor = load_factor
        cap = self.cap
        current = self.state(self.u.copy() if start is None else start, load_factor)
        limit = self.options.tolerance * self.force_norm
        last, secant = None, Secant() if self.MIXING else None
        for _ in range(self.options.max_iterations):
            moved = self.law.curved and self.update_limit(current[0])
            if moved:
                current = self.state(current[0], load_factor)
            size = norm(current[-1])
            if not moved and size <= limit:
                return current
            fresh = self.REFRESH and not moved and last is not None and size > SLOW * last[0] \
                and np.array_equal(current[4], last[1])
            last = (size, current[4])
            self.iterations += 1
            dx, assumed = self.model_direction(current, fresh)
            if secant is not None:
                mixed = secant.direction(current[0], dx, (self.factorisations, assumed.tobytes()))
                dx = mixed if dot(current[-1], mixed) < 0 else dx
            current = self.line_search(current, dx, load_factor)
        self.cap = cap
        return None

    def elastic_product(self, v: np.ndarray) -> np.ndarray:
        """K_e·v: the linear stiffness and the geometric stiffness of the current factors, k_e·(v_a + v_b) on both
        θ of each element (`Mesh.add_theta_pairs`)."""
        theta = self.mesh.theta_dof
        padded = np.append(v, 0.0)[theta]
        share = self.geometric * (padded[1:] + padded[:-1])
        nodal = np.zeros(theta.size)
        nodal[1:] += share
        nodal[:-1] += share
        out = self.bulk @ v
        held = theta >= 0
        out[theta[held]] += nodal[held]
        return out

    def model_direction(self, current, fresh: bool):
        """(Newton's direction at `current`, the stick set of its last tangent): the solution of the step's
        piecewise linear model m(dx) = R(x) + K_e·dx + Bᵀ·c·(τ(g + B·dx) − τ(g)), K_e the linear and geometric
        stiffness of the factors and τ the exact return mapping at the friction limit of x, by active-set Newton
        with a line search on the model (its iterations cost a back substitution and a return mapping, no loads,
        contact or friction limit), until m is MODEL_REDUCTION of R or exactly solved. The stick/slip search
        (slip fronts, points whose slip turns back) happens here; Newton's iterations (`step`) are left with the
        geometry, the loads and the curvature law's limit. The slip fronts are guessed ahead (`slip_ahead`)."""
        x, tau, g, state, m = current[0], current[1], current[3], current[4], current[-1]
        kt, weight, cap = self.kt, self.weight, self.cap
        dx = np.zeros_like(x)
        target = MODEL_REDUCTION * norm(m)
        ahead = None
        for iteration in range(MODEL_ITERATIONS):
            self.model_iterations += 1
            guess = state if ahead is None else np.where(ahead, 1, state).astype(np.int8)
            delta = -self.solve_tangent(x, guess, m, fresh and iteration == 0)
            dg = self.slip_op @ delta
            k_delta = self.elastic_product(delta)
            alpha = self.model_length(g, tau, dg, dot(m, delta), dot(delta, k_delta))
            dx = dx + alpha * delta
            g = g + alpha * dg
            trial = kt * (g - self.gp)
            stick = np.abs(trial) <= cap
            new_tau = np.where(stick, trial, cap * np.sign(trial))
            new_state = np.where(stick, 0, np.sign(trial)).astype(np.int8)
            m = m + alpha * k_delta + self.slip_op_t @ (weight * (new_tau - tau))
            exact = alpha == 1.0 and ahead is None and np.array_equal(new_state, guess)
            ahead = slip_ahead(guess, new_state, trial, new_tau, cap, weight, self.mesh.n - 1) \
                if iteration < AHEAD_ITERATIONS else None
            ahead = ahead if ahead is not None and ahead.any() else None
            tau, state = new_tau, new_state
            if exact or norm(m) <= target:
                break
        return dx, guess

    def model_length(self, g: np.ndarray, tau: np.ndarray, dg: np.ndarray, slope0: float, curvature: float) -> float:
        """Step length α along a direction δ of `model_direction` (slip change dg = B·δ, slope m·δ = `slope0`,
        δ·K_e·δ = `curvature`): 1, or where the model's slope m(dx + α·δ)·δ = slope0 + α·curvature +
        c·(τ(g + α·dg) − τ)·dg, exact between the return mapping's kinks, has dropped to LINE_SEARCH_SLOPE of
        its start (`illinois`)."""
        if slope0 >= 0:
            return 1.0
        kt, cap, weighted = self.kt, self.cap, self.weight * dg
        fixed = slope0 - dot(tau, weighted)

        def slope(alpha: float) -> float:
            return fixed + alpha * curvature + dot(np.clip(kt * (g + alpha * dg - self.gp), -cap, cap), weighted)

        fb = slope(1.0)
        return 1.0 if fb <= LINE_SEARCH_SLOPE * abs(slope0) else illinois(slope, slope0, fb)

    def line_search(self, start, dx: np.ndarray, load_factor: float):
        """State at x + α·dx where the slope R·dx has dropped to LINE_SEARCH_SLOPE of its start (Illinois
        regula falsi; α = 1 if it has there). Along the line R(α)·dx = x₀·K·dx + α·dx·K·dx + c·τ(α)·(B·dx) −
        L(α), L(α) = f(x₀ + α·dx)·dx the loads' share: smooth (its kinks are in the return mapping's term), it is
        taken as the quadratic through α = 0, ½ (`loads_along`) and 1 (from R(1)·dx), so that a trial length costs
        a return mapping only. The trial lengths only choose α: the residual at x + α·dx is exact."""
        slope0 = dot(start[-1], dx)
        full = self.state(start[0] + dx, load_factor)
        if slope0 >= 0:
            return full
        fb = dot(full[-1], dx)
        if fb <= LINE_SEARCH_SLOPE * abs(slope0):
            return full
        x0, tau0, g0 = start[0], start[1], start[3]
        dg = self.slip_op @ dx
        weighted = self.weight * dg
        kin0, dkin = self.kinematics(x0), self.kinematics(dx)
        l0 = self.loads_along(kin0, dkin, load_factor)
        fixed = slope0 - dot(tau0, weighted) + l0  # x₀·K·dx − λ·f_M·dx
        curvature = dot(dx, self.bulk @ dx)

        def friction(alpha: float) -> float:
            return dot(np.clip(self.kt * (g0 + alpha * dg - self.gp), -self.cap, self.cap), weighted)

        l1 = fixed + curvature + friction(1.0) - fb
        lh = self.loads_along((kin0[0] + 0.5 * dkin[0], kin0[1] + 0.5 * dkin[1]), dkin, load_factor)
        linear, square = 4 * lh - 3 * l0 - l1, 2 * (l0 + l1) - 4 * lh

        def slope(alpha: float) -> float:
            return fixed + alpha * curvature + friction(alpha) - (l0 + alpha * (linear + alpha * square))

        return self.state(x0 + illinois(slope, slope0, fb) * dx, load_factor)

    def dissipation(self, start_cap: np.ndarray, gp: np.ndarray) -> float:
        """Friction work of a step, Σ c·τ_c·|Δg_p| with the mean of the step's first and last limit (N·mm)."""
        return float(np.sum(self.weight * 0.5 * (start_cap + self.cap) * np.abs(gp - self.gp)))

    def info(self, started: float) -> dict:
        return {**super().info(started), "contact_pressure": self.options.contact_pressure,
                "model_iterations": self.model_iterations}

    def section_forces(self, x: np.ndarray, load_factor: float, theta, px, py):
        """(N, Q, M) of the stack at the nodes (N, N, N·mm; Eq. 1–2) at equilibrium state x on the shape
        (θ, x, y): statics of the loads outboard of each section."""
        loads = self.problem.loads
        q = loads.distributed_at(self.mesh.s) if loads.has_distributed else None
        return internal_forces(self.mesh.s, theta, px, py, loads, load_factor, q, points=loads.points)

    def step_extras(self, x: np.ndarray, load_factor: float) -> dict:
        """Per-step result extras of this kind of support (none for the cantilever)."""
        return {}

    def notes(self) -> list[str]:
        """Flags of this kind of support on the whole run (none for the cantilever)."""
        return []

    # ---- contact pressure -----------------------------------------------------------------------------
    def sections(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(κ at the nodes, sheet axial forces (n, nodes)): element values averaged to the nodes."""
        mesh = self.mesh
        theta, u = mesh.nodal(x)
        kappa = np.diff(theta) / mesh.le
        forces = mesh.E * mesh.b * mesh.delta * np.diff(u, axis=1) / mesh.le
        return _to_nodes(kappa), _to_nodes(forces)

    def pressure(self, x: np.ndarray) -> np.ndarray:
        """Interface pressure p_k at every interface point (rows (node, interface)), MPa."""
        return self.law.stack_pressure(*self.sections(x)).T.ravel()

    def update_limit(self, x: np.ndarray) -> bool:
        """Set the friction limit μ·max(p_k, 0) of state x; whether it moved by more than CAP_TOLERANCE·μp."""
        pk = self.pressure(x)
        new = self.law.friction * np.maximum(pk, 0.0)
        if np.max(np.abs(new - self.cap)) <= CAP_TOLERANCE * self.law.friction_limit():
            return False  # keep the limit x was solved with
        self.cap = new
        return True


class Secant:
    """Anderson mixing of a step's Newton directions while the factors and the assumed stick set stay: the
    iteration x → x + dx then converges linearly (the tangent leaves out the reactions' change on rollers and the
    curvature law's limit is explicit), and the mixing of the last `SECANT_MEMORY` directions removes the slow
    modes, d = dx − (ΔX + ΔF)·γ with γ minimising |dx − ΔF·γ| (ΔX, ΔF differences of the iterates and of their
    directions). It shapes the direction only: the residual decides convergence."""

    def __init__(self):
        self.xs: list[np.ndarray] = []
        self.ds: list[np.ndarray] = []
        self.key = None

    def direction(self, x: np.ndarray, dx: np.ndarray, key) -> np.ndarray:
        """The mixed direction at iterate x with Newton direction dx; `key` names the tangent (a new one
        forgets the memory)."""
        if key != self.key:
            self.xs, self.ds, self.key = [], [], key
        self.xs = [*self.xs[-SECANT_MEMORY:], x]
        self.ds = [*self.ds[-SECANT_MEMORY:], dx]
        if len(self.xs) < 2:
            return dx
        steps, changes = np.diff(np.array(self.xs), axis=0).T, np.diff(np.array(self.ds), axis=0).T
        gamma = np.linalg.lstsq(changes, dx, rcond=None)[0]
        return dx - (steps + changes) @ gamma


def _to_nodes(values: np.ndarray) -> np.ndarray:
    """Element values (…, elements) to the nodes: the mean of the neighbours, the end element at the ends."""
    out = np.empty(values.shape[:-1] + (values.shape[-1] + 1,))
    out[..., 0], out[..., -1] = values[..., 0], values[..., -1]
    out[..., 1:-1] = 0.5 * (values[..., 1:] + values[..., :-1])
    return out




class LargeHistory:
    """Per-step records of a `LargeSolver` run and their assembly into a `Result`."""

    KEYS = ("load_factor", "theta", "x", "y", "tau", "slip", "layer_N", "pressure", "limit", "y_s", "state")

    def __init__(self, run: LargeSolver):
        self.run = run
        self.rows: dict[str, list] = {k: [] for k in self.KEYS}
        self.dissipated, self.energy, self.work = [0.0], [0.0], [0.0]
        self.potential = 0.0
        self.last_factor = 0.0
        self.profiles: list[Profile] = []
        self.record(0.0, np.zeros(run.mesh.ndof), np.zeros(run.slip_op.shape[0]), 0.0)

    @property
    def steps(self) -> int:
        return len(self.rows["load_factor"])

    def record(self, load_factor: float, x: np.ndarray, tau_xy: np.ndarray, dissipated: float) -> None:
        run, mesh = self.run, self.run.mesh
        n, nodes = mesh.n, mesh.elements + 1
        theta, px, py = run.positions(x)
        g = (run.slip_op @ x).reshape(nodes, n - 1).T
        t = tau_xy.reshape(nodes, n - 1).T
        cap = run.cap.reshape(nodes, n - 1).T
        slipping = np.abs(t) >= (1 - SLIP_TOLERANCE) * cap
        kappa, forces = run.sections(x)
        y_s = np.where(slipping, np.abs(mesh.interface_y)[:, None], 0.0).max(axis=0)
        count = slipping.sum(axis=0)
        state = np.where(count == 0, FULL_JAMMING, np.where(count == n - 1, FULL_SLIPPING, HALF_SLIPPING))
        for key, value in (("load_factor", load_factor), ("theta", theta), ("x", px), ("y", py), ("tau", -t),
                           ("slip", g), ("layer_N", forces), ("pressure", run.pressure(x).reshape(nodes, n - 1).T),
                           ("limit", cap), ("y_s", y_s), ("state", state.astype(np.int8)),
                           *zip(("N", "Q", "M"), run.section_forces(x, load_factor, theta, px, py), strict=True),
                           *run.step_extras(x, load_factor).items()):
            self.rows.setdefault(key, []).append(value)
        potential = run.load_potential(x)
        if self.steps > 1:
            stored = 0.5 * dot(x, run.bulk @ x) + float(np.sum(run.weight * tau_xy**2)) / (2 * run.kt)
            self.energy.append(stored)
            self.work.append(self.work[-1] + 0.5 * (self.last_factor + load_factor) * (potential - self.potential))
            self.dissipated.append(self.dissipated[-1] + dissipated)
        self.potential, self.last_factor = potential, load_factor
        if is_requested(run.problem, load_factor):
            self._profiles(load_factor, kappa, forces, -t)

    def _profiles(self, load_factor, kappa, forces, tau):
        mesh = self.run.mesh
        d = mesh.delta
        y = np.stack([mesh.layer_y - d / 2, mesh.layer_y + d / 2], axis=1).ravel()
        for station in self.run.problem.stations:
            ni = np.array([np.interp(station, mesh.s, row) for row in forces]) / (mesh.b * d)
            bend = 0.5 * d * mesh.E * np.interp(station, mesh.s, kappa)  # σ_i = E·(ε_i − (y − y_i)·κ)
            sigma = np.stack([ni + bend, ni - bend], axis=1).ravel()
            ti = np.array([np.interp(station, mesh.s, row) for row in tau])
            shear = np.concatenate([[0.0], np.repeat(ti, 2), [0.0]])
            self.profiles.append(Profile(self.steps - 1, float(station), float(load_factor), y, shear, sigma))

    def first_slip(self, load: np.ndarray, tau: np.ndarray, limit: np.ndarray) -> float:
        """Load of the first slip: linear from the last step with every point stuck (the stuck response is
        nearly proportional to the load there), also beyond the path's end when nothing slips within it (as every
        model predicts it, layerjam.verdict); inf if no interface is sheared."""
        slipping = np.abs(tau) >= (1 - SLIP_TOLERANCE) * limit
        hit = np.flatnonzero(slipping.any(axis=(1, 2)) & (np.arange(len(load)) > 0))
        if hit.size == 0:
            rising = np.abs(load[1:]) > np.abs(load[:-1])  # the first branch ends where |load| stops growing
            k = int(np.argmin(rising)) if not rising.all() else len(load) - 1
            with np.errstate(divide="ignore"):
                ratio = np.min(np.where(np.abs(tau[k]) > 0, limit[k] / np.abs(tau[k]), np.inf))
            return float(load[k] * ratio) if np.isfinite(ratio) else float("inf")
        k = int(hit[0])
        if k == 1:
            return float(load[1])
        with np.errstate(divide="ignore"):
            ratio = np.min(np.where(np.abs(tau[k - 1]) > 0, limit[k - 1] / np.abs(tau[k - 1]), np.inf))
        return float(min(load[k - 1] * ratio, load[k]) if load[k] >= 0 else max(load[k - 1] * ratio, load[k]))

    def result(self, info: dict) -> Result:
        run, rows, mesh = self.run, self.rows, self.run.mesh
        problem = run.problem
        lf = np.array(rows["load_factor"])
        theta, px, py = (np.array(rows[k]) for k in ("theta", "x", "y"))
        fields = {key: np.array(rows[key]) for key in ("theta", "x", "y", "N", "Q", "M", "y_s", "state")}
        law = SectionLaw.of(problem)
        tau, limit, pressure = np.array(rows["tau"]), np.array(rows["limit"]), np.array(rows["pressure"])
        extras = {"interface_y": mesh.interface_y, "layer_y": mesh.layer_y, "slip": np.array(rows["slip"]),
                  "tau": tau, "layer_N": np.array(rows["layer_N"]), "pressure": pressure,
                  "friction_limit": limit, "elastic_energy": np.array(self.energy),
                  "external_work": np.array(self.work),
                  **{key: np.array(rows[key]) for key in rows if key not in self.KEYS + ("N", "Q", "M")}}
        flags = self.flags(lf, pressure)
        result = Result(model="layers", problem=problem, s=mesh.s.copy(), load_factor=lf, tip_dx=px[:, -1] - mesh.s[-1],
                        tip_dy=py[:, -1], fields=fields, profiles=self.profiles, q_slip=law.q_slip, q_max=law.q_max,
                        dissipated=np.array(self.dissipated), extras=extras, flags=flags, info=info)
        result.first_slip = self.first_slip(result.load, tau, limit)
        return result

    def flags(self, lf: np.ndarray, pressure: np.ndarray) -> list[str]:
        run, mesh = self.run, self.run.mesh
        flags = run.notes()
        reference = mesh.E / mesh.delta
        if run.kt < 100 * reference:
            flags.append(f"stick stiffness k_t = {run.kt:.4g} N/mm³ is below 100·E/δ = {100 * reference:.4g} N/mm³: "
                         "the stuck stack is noticeably compliant")
        if run.law.kind == "curvature":
            separated = pressure <= 0
            if separated.any():
                step, k, j = (int(v[0]) for v in np.nonzero(separated))
                load = lf[step] * float(np.hypot(*run.problem.total_load))
                flags.append(f"contact pressure p_k ≤ 0 (the sheets would separate; friction limit set to 0) first "
                             f"at interface {k} (y = {mesh.interface_y[k]:.4g} mm), s = {mesh.s[j]:.4g} mm, load "
                             f"{load:.4g} N (load factor {lf[step]:.4g}); {int(separated[step].sum())} points then")
        return flags
