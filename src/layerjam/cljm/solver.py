"""The paper's incremental large-deformation Algorithm (Section 4) with bounded step control.

Each step raises the load factor α, computes N, Q, M on the shape (Eq. 1–2), y_s from Q (Eq. 9), and adds
Δθ(s) = ∫₀ˢ ΔM/(E·I_J) dξ (Eq. 19–20 applied to increments: a tangent law, since slip is irreversible).
Geometry 'large' iterates the shape within the step so that each accepted state is in equilibrium on its own
shape; 'small' takes the forces on the initial shape and uses linear kinematics. A step is accepted when
max|Δy_s| ≤ max(β_δ·δ, floor·h), max|Δθ| ≤ the rotation bound and Δα ≤ the largest step; it then grows by
β_α, and a rejected step shrinks by β_α down to the smallest step, where the solver stops with a SolverError.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..errors import SolverError, UnsupportedFeatureError
from ..forces import centre_line, cumulative, internal_forces
from ..problem import Problem
from ..result import FULL_SLIPPING, Profile, Result
from .normal import axial_residual, jamming_axial_force, normal_stress, sliding_stress
from .options import CljmOptions
from .section import SectionLaw

PROFILE_POINTS = 201
SHAPE_TOLERANCE = 1e-9  # rad, absolute part of the convergence test of the shape iteration within a step


def solve(problem: Problem, options: CljmOptions | None = None, progress=None) -> Result:
    """Solve `problem` with the continuum layer jamming model; see the module docstring."""
    options = options or CljmOptions()
    if not problem.is_monotonic:
        raise UnsupportedFeatureError("cljm", "a load path with unloading or reversal in the paper formulation",
                                      "give a monotonic load.path such as [0, 1]")
    started = time.perf_counter()
    run = _Run(problem, options, progress)
    for target in problem.path[1:]:
        run.advance_to(target)
    return run.result(time.perf_counter() - started)


class _Run:
    """State and history of one incremental solve."""

    def __init__(self, problem: Problem, options: CljmOptions, progress):
        beam = problem.beam
        self.problem, self.options, self.progress = problem, options, progress
        self.law = SectionLaw.of(problem)
        self.s = np.linspace(0.0, beam.length, options.sections)
        self.theta0 = beam.theta0(self.s)
        self.x0, self.y0 = centre_line(self.s, self.theta0)
        loads = problem.loads
        self.q = loads.distributed_at(self.s) if loads.has_distributed else None
        self.small = options.geometry == "small"
        if self.small:
            self.unit_forces = internal_forces(self.s, self.theta0, self.x0, self.y0, loads, 1.0, self.q)
        self.slip_tolerance = max(options.slip_step * self.law.delta, options.slip_step_floor * beam.height)
        zero = np.zeros_like(self.s)
        self.alpha = 0.0
        self.state = dict(theta=self.theta0.copy(), x=self.x0, y=self.y0, N=zero, Q=zero, M=zero, y_s=zero)
        self.last_increment = zero
        self.compliance = self._end_compliance(zero)
        self.step = options.initial_step
        self.trials = 0
        self.history: dict[str, list] = {k: [] for k in ("theta", "x", "y", "N", "Q", "M", "y_s", "state")}
        self.load_factor: list[float] = []
        self.profiles: list[Profile] = []
        self.snapshots: dict[int, dict] = {}
        self._record()

    # -- the Algorithm --------------------------------------------------------------------------------
    def advance_to(self, end: float) -> None:
        """Load monotonically from the current load factor to `end`, landing on requested profile levels."""
        direction = np.sign(end - self.alpha)
        levels = [a for a in self.problem.profile_load_factors if (a - self.alpha) * direction > 0
                  and (end - a) * direction > 0]
        for target in sorted(levels, key=lambda a: abs(a - self.alpha)) + [end]:
            while self.alpha != target:
                self._one_step(target, direction)

    def _one_step(self, target: float, direction: float) -> None:
        opts = self.options
        self.trials += 1
        if self.trials > opts.max_steps:
            raise SolverError("cljm", self.alpha, f"more than solver.max_steps = {opts.max_steps} trial steps",
                              "raise solver.max_steps or solver.max_step")
        remaining = abs(target - self.alpha)
        size = min(self.step, remaining, opts.max_step)
        alpha = target if size >= remaining * (1 - 1e-12) else self.alpha + direction * size
        trial, ratio = self._trial(alpha)
        if ratio > 1:
            # shrink by at least β_α, more when the trial overshot the bounds by far
            self.step = size * min(1 / opts.step_factor, 0.9 / ratio)
            if self.step < opts.min_step:
                reason = "the shape iteration within the step did not converge" if trial is None else \
                    "the slip boundary or the rotation moves too fast"
                raise SolverError("cljm", self.alpha, f"the load step fell below solver.min_step = "
                                  f"{opts.min_step:g} ({reason})",
                                  "the load may exceed what the beam can carry; lower the load or relax "
                                  "solver.slip_step / solver.max_rotation_step")
            return
        self.last_increment = (trial["theta"] - self.state["theta"]) / size
        self.state, self.alpha = trial, alpha
        self.compliance = self._end_compliance(trial["y_s"])
        # grow by at most β_α, less when the accepted step came close to its bounds
        self.step = min(size * min(opts.step_factor, 0.9 / max(ratio, 1e-12)), opts.max_step)
        self._record()
        if alpha in self.problem.profile_load_factors and self.problem.stations:
            self._record_profiles()
        if self.progress is not None:
            self.progress(alpha, "cljm")

    def _trial(self, alpha: float):
        """The state at load factor α reached from the current one and the ratio of its largest change of
        y_s and θ to their bounds (> 1: the step is too big; infinite when the shape iteration fails)."""
        old = self.state
        loads = self.problem.loads
        if self.small:
            N, Q, M = (alpha * f for f in self.unit_forces)
            y_s = self.law.slip_boundary(Q)  # Eq. 9
            compliance = self._compliance(y_s)
            theta = old["theta"] + cumulative((M - old["M"]) * compliance, self.s)  # Eq. 19
            x, y = self._linear_positions(theta)
        else:
            theta = old["theta"] + self.last_increment * abs(alpha - self.alpha)  # predictor
            for _ in range(self.options.max_iterations):
                x, y = centre_line(self.s, theta)
                N, Q, M = internal_forces(self.s, theta, x, y, loads, alpha, self.q)  # Eq. 1–2
                y_s = self.law.slip_boundary(Q)  # Eq. 9
                compliance = self._compliance(y_s)
                updated = old["theta"] + cumulative((M - old["M"]) * compliance, self.s)  # Eq. 19
                change = np.max(np.abs(updated - theta))
                theta = updated
                if change <= SHAPE_TOLERANCE + 1e-6 * np.max(np.abs(theta - old["theta"])):
                    break
            else:
                return None, np.inf
            x, y = centre_line(self.s, theta)
        ratio = max(np.max(np.abs(y_s - old["y_s"])) / self.slip_tolerance,
                    np.max(np.abs(theta - old["theta"])) / self.options.max_rotation_step)
        return dict(theta=theta, x=x, y=y, N=N, Q=Q, M=M, y_s=y_s), ratio

    def _compliance(self, y_s: np.ndarray) -> np.ndarray:
        """1/(E·I_J) over the step to slip boundary y_s (Eq. 20), 1/(N·mm²)."""
        if self.options.step_rule == "trapezoid":
            return 0.5 * (self.compliance + self._end_compliance(y_s))
        return self.compliance

    def _end_compliance(self, y_s: np.ndarray) -> np.ndarray:
        return 1.0 / (self.problem.beam.youngs_modulus * self.law.inertia(y_s, self.options.inertia))  # Eq. 20

    def _linear_positions(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rot = theta - self.theta0
        return (self.x0 - cumulative(np.sin(self.theta0) * rot, self.s),
                self.y0 + cumulative(np.cos(self.theta0) * rot, self.s))

    # -- recording --------------------------------------------------------------------------------------
    def _record(self) -> None:
        st = self.state
        for key in self.history.keys() - {"state"}:
            self.history[key].append(st[key])
        self.history["state"].append(self.law.state(st["Q"]))
        self.load_factor.append(self.alpha)

    def _record_profiles(self) -> None:
        st, law, beam = self.state, self.law, self.problem.beam
        step = len(self.load_factor) - 1
        n_j = jamming_axial_force(st["N"], st["y_s"], beam.height)
        level, sigma_s = sliding_stress(st["N"], n_j, st["y_s"], beam.width, beam.height)
        residual = axial_residual(st["N"], n_j, st["y_s"], level, sigma_s, beam.width, beam.height)
        self.snapshots[step] = dict(N_J=n_j, axial_residual=residual)
        for station in self.problem.stations:
            Q, M, N_J = (float(np.interp(station, self.s, v)) for v in (st["Q"], st["M"], n_j))
            y_s = float(law.slip_boundary(Q))
            y = np.unique(np.concatenate((np.linspace(-beam.height / 2, beam.height / 2, PROFILE_POINTS),
                                          [-y_s, y_s])))
            row = sigma_s[int(np.argmin(np.abs(self.s - station)))]
            sigma = normal_stress(y, N_J, M, y_s, beam.width, beam.height, level, row)
            self.profiles.append(Profile(step, float(station), self.alpha, y, law.shear_stress(Q, y), sigma))

    def _force(self, step: int) -> str:
        """'load factor α (tip force F N)' of a recorded step, for messages."""
        alpha = self.load_factor[step]
        force = self.problem.loads.tip_force_magnitude
        return f"load factor {alpha:.4g}" + (f" (tip force {alpha * force:.4g} N)" if force else "")

    def result(self, run_time: float) -> Result:
        fields = {k: np.array(v) for k, v in self.history.items()}
        law = self.law
        inadmissible = (fields["state"] == FULL_SLIPPING) & (np.abs(fields["Q"]) > law.q_admissible)
        flags = []
        slipping = np.flatnonzero((fields["state"] == FULL_SLIPPING).any(axis=1))
        if slipping.size:
            flags.append(f"full slipping from {self._force(slipping[0])}: the CLJM is known to be poor there "
                         "(see docs/cljm.md)")
        bad = np.flatnonzero(inadmissible.any(axis=1))
        if bad.size:
            flags.append(f"|Q| above μ·p·b·(h − 2δ/3) = {law.q_admissible:.4g} N from {self._force(bad[0])}: the "
                         "paper's full-slip shear law gives |τ| > μp in the outer layers there")
        rotation = np.max(np.abs(fields["theta"] - self.theta0))
        if self.small and rotation > 0.1:
            flags.append(f"geometry 'small' with rotations up to {rotation:.3g} rad: use geometry 'large'")
        return Result(
            model=self.options.label, problem=self.problem, s=self.s, load_factor=np.array(self.load_factor),
            tip_dx=fields["x"][:, -1] - self.x0[-1], tip_dy=fields["y"][:, -1] - self.y0[-1], fields=fields,
            profiles=self.profiles, q_slip=law.q_slip, q_max=law.q_max,
            extras=dict(inadmissible=inadmissible, snapshots=self.snapshots), flags=flags,
            info=dict(run_time_s=run_time, options=dataclasses.asdict(self.options),
                      accepted_steps=len(self.load_factor) - 1, trial_steps=self.trials),
        )

