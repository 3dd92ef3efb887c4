"""The state at a trial load factor within a step of the CLJM solver (`solver._Run`, of which this is a part): the
forces and the section response, the shape iterated to equilibrium on itself in large geometry (plain iterations,
then Newton on a banded system) or the elastic line on the supports in small geometry, and the redundants of an
indeterminate support by Newton on their compatibility. Units: N, mm, rad; compliance 1/(N·mm²).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dgbsv

from ..kinematics import compatibility, elastic_line
from ..statics import centre_line, cumulative, internal_forces
from . import fast_band

SHAPE_TOLERANCE = 1e-9  # rad, absolute part of the convergence test of the shape iteration within a step
# and its relative part, of the step's largest change of θ: 1e-4 moves tip deflections by < 1e-6 of their value
# (1e-6 before: one more iteration in most slipping steps, docs/cljm.md); a formulation may ask for its own
# (`Formulation.shape_relative`)
SHAPE_RELATIVE = 1e-4
# the fixed point of an iterated response (the curvature contact law) takes at most this many evaluations while the
# shape is still this many times its tolerance away: the shape iteration converges both (docs/cljm.md)
PARTIAL_RESPONSE, PARTIAL_ABOVE = 1, 10.0
PREDICTOR_POINTS = 4  # accepted states of the branch the large-geometry predictor extrapolates θ from (cubic)
FIXED_POINT_ITERATIONS = 8  # plain iterations of the shape before Newton takes over (soft or slipped stacks)
LAG = 0.3  # Newton takes over as soon as a plain iteration shrinks the residual by less than this factor
REDUNDANT_TOLERANCE = 1e-11  # relative residual of the compatibility conditions of the clamped redundants (or, once
# Newton stalls, the formulation's `accuracy`: the curvature law's iterated response stalls it at about 1e-7)


class _Shape:
    """The trial state of a run (a part of `solver._Run`, whose attributes it uses)."""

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
            relative = 0.0 if jump else self.form.shape_relative or SHAPE_RELATIVE
            self.form.budget = None  # the first response of a step in full
            for iteration in range(self.options.max_iterations):
                if self.kernel is not None:  # the compiled evaluation (cljm/fast.py): the same operations
                    updated, x, y, N, Q, M, y_s, q_eff, kappa, compliance, size, change, trig = \
                        self._kernel_shape(theta, alpha)
                    shear = Q
                elif self.forces_kernel is not None:  # compiled (cljm/fast.py): the numpy path's operations
                    x, y, *trig, N, Q, M, shear = self._tip_forces(theta, alpha)
                    kappa, y_s, q_eff, compliance = self.form.response(shear, M, self.state, self.branches[-1], N)
                    self.evaluations += 1
                    updated, size, change = self.forces_kernel[1](kappa, self.half_ds, theta, old["theta"])  # Eq. 19
                else:
                    trig = np.cos(theta), np.sin(theta)
                    x, y = centre_line(self.s, theta, half_ds=self.half_ds, trig=trig)
                    N, Q, M = internal_forces(self.s, theta, x, y, self.problem.loads, alpha, self.q,
                                              self.problem.loads.points, trig)  # Eq. 1–2
                    shear = self._law_shear(Q, M)
                    updated, kappa, y_s, q_eff, compliance = self._response(shear, M, N, with_compliance=True)
                    size, change = np.abs(updated - theta).max(), np.abs(updated - old["theta"]).max()
                residual = updated - theta
                tolerance = SHAPE_TOLERANCE + relative * change
                if size <= tolerance:
                    if self.form.budget is None or self.form.converged:
                        theta = updated
                        break
                    self.form.budget = None  # an accepted shape's response converged in full
                else:
                    self.form.budget = PARTIAL_RESPONSE if size > PARTIAL_ABOVE * tolerance else None
                # plain iteration while it contracts fast; Newton once it diverges or lags
                newton = newton or size > LAG * last or iteration >= FIXED_POINT_ITERATIONS
                if not newton:
                    theta = updated
                else:  # Newton on θ − G(θ) = 0, G the shape that the forces on θ produce
                    slope = self.form.curvature_slope(shear, M, q_eff, self.state, self.branches[-1])
                    theta = theta + self._newton_step(trig, alpha, N, Q, *self._law_tangent(compliance, slope, N),
                                                      residual)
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

    def _tip_forces(self, theta: np.ndarray, alpha: float):
        """(x, y, cos θ, sin θ, N, Q, M, Q_law) on the shape θ under the tip loads at load factor α by the compiled
        `fast.tip_forces` (a straight cantilever under tip loads alone, large geometry)."""
        loads = self.problem.loads
        fx, fy = alpha * loads.tip_force[0], alpha * loads.tip_force[1]
        return self.forces_kernel[0](theta, self.half_ds, fx, fy, alpha * loads.tip_moment, self.arm)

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
        compiled = fast_band.kernel()
        if compiled is not None:  # the same band, assembled and solved in plain loops (cljm/fast_band.py)
            step, info = compiled(c, sn, ex, ey, hd, compliance, slope, residual)
            if info:
                raise np.linalg.LinAlgError(f"singular shape Jacobian (band_solve info = {info})")
            return step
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

    def _law_tangent(self, compliance: np.ndarray, slope: np.ndarray, N: np.ndarray):
        """(∂κ/∂M, ∂κ/∂θ of the section itself) for `_newton_step`, from the compliance and ∂κ/∂Q_law (`slope`).
        Local Q: ∂Q_i/∂θ_i = N_i for dead loads (Eq. 1–2). Outboard measure: Q_law = (M(s_F) − M)/(s_F − s) with
        M(s_F) dead (the loads beyond s_F are a couple), so δQ_law = −δM/(s_F − s) and the slope joins the
        compliance (the banded system stays exact); the local term beyond s_F."""
        if not self.outboard:
            return compliance, slope * N
        arm = self.s[self.load_end] - self.s
        inside = arm > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(inside, compliance - slope / arm, compliance), np.where(inside, 0.0, slope * N)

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
