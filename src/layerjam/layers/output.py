"""Recovery of section resultants, layer stresses and interface fields at the nodes, step by step.

Shear tractions are reported with the project's sign, τ = −τ_xy, so that ∫τ·b dy = Q (positive for a
downward tip force). Layer axial forces come from equilibrium of each layer with its interface tractions,
summed from the free end: N_i(s) = N_i(L) + ∫_s^L [b·(τ_xy,i − τ_xy,i−1) + qx/n] dξ, each nodal force spread
over its node's tributary length. N, Q, M of the
cantilever are statically determinate (Eq. 1–2 on the initial shape); the moment shared equally by the layers'
own bending is M_l = (M + Σ y_i·N_i)/n, so that σ_i(y) = N_i/(b·δ) − (y − y_i)·M_l/(b·δ³/12) and
∫σ·y·b dy = −M.
"""

from __future__ import annotations

import numpy as np

from ..cljm.section import SectionLaw
from ..forces import internal_forces
from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING, Profile, Result
from .mesh import dot

#: a Gauss point counts as slipping when |τ| ≥ (1 − SLIP_TOLERANCE)·μp
SLIP_TOLERANCE = 1e-9


class History:
    """Per-step records of a `Solver` run and their assembly into a `Result`."""

    def __init__(self, run):
        self.run = run
        mesh = run.mesh
        problem = run.problem
        self.mesh = mesh
        nodes = np.arange(mesh.elements + 1)
        self.w_dof = mesh.dof(nodes, mesh.slot_w)
        self.t_dof = mesh.dof(nodes, mesh.slot_t)
        self.u_dof = mesh.dof(nodes[None, :], mesh.slot_u[:, None])  # (n, nodes)
        zero = np.zeros_like(mesh.s)
        q = problem.loads.distributed_at(mesh.s) if problem.loads.has_distributed else None
        self.unit_nqm = internal_forces(mesh.s, zero, mesh.s, zero, problem.loads, 1.0, q)
        solid = mesh.b * mesh.h**3 / 12
        fx = problem.loads.tip_force[0]
        self.tip_axial = fx / mesh.n - problem.loads.tip_moment * mesh.layer_y * mesh.b * mesh.delta / solid
        self.axial_loads = mesh.distributed_axial(problem)  # (n, nodes) consistent nodal qx/n per layer, N
        self.rows: dict[str, list] = {k: [] for k in ("load_factor", "u", "theta", "w", "tau", "slip", "N_layer",
                                                      "sigma", "y_s", "state")}
        self.dissipated = [0.0]
        self.energy = [0.0]
        self.work = [0.0]
        self.moment_error = 0.0
        self.profiles: list[Profile] = []
        self.previous = (0.0, np.zeros(mesh.ndof))
        self.record(0.0, np.zeros(mesh.ndof), np.zeros(run.slip_op.shape[0]), 0.0)

    @property
    def steps(self) -> int:
        return len(self.rows["load_factor"])

    def record(self, load_factor: float, u: np.ndarray, tau_xy: np.ndarray, dissipated: float) -> None:
        """Store the converged state at `load_factor`; `dissipated` is the friction work of this step."""
        run, mesh, rows = self.run, self.mesh, self.rows
        n, ne = mesh.n, mesh.elements
        ue = np.append(u, 0.0)  # dof −1 (clamped) reads 0
        w, theta, layer_u = ue[self.w_dof], ue[self.t_dof], ue[self.u_dof]
        slip = layer_u[1:] - layer_u[:-1] + mesh.delta * theta  # g_k at the nodes, mm
        t = tau_xy.reshape(ne + 1, n - 1).T  # (n − 1, nodes) τ_xy at the interface points (the nodes)
        tau = -t  # project sign: ∫τ·b dy = Q
        slipping = np.abs(t) >= (1 - SLIP_TOLERANCE) * np.broadcast_to(run.mu_p, tau_xy.shape).reshape(t.T.shape).T
        # layer axial forces by equilibrium from the free end: nodal forces on each layer spread over the
        # node's tributary length (the mean of the two neighbouring element forces)
        pad = np.zeros((1, ne + 1))
        force = run.weight.reshape(ne + 1, n - 1).T * t
        nodal = np.vstack([force, pad]) - np.vstack([pad, force]) + load_factor * self.axial_loads  # (n, nodes)
        beyond = np.cumsum(nodal[:, ::-1], axis=1)[:, ::-1] - nodal  # Σ over nodes j' > j
        share = np.full(ne + 1, 0.5)
        share[0], share[-1] = 1.0, 0.0
        layer_n = load_factor * self.tip_axial[:, None] + beyond + share * nodal  # (n, nodes)
        moment = load_factor * self.unit_nqm[2]
        m_layer = (moment + np.einsum("i,ij->j", mesh.layer_y, layer_n)) / n
        bend = 0.5 * mesh.delta * m_layer / mesh.layer_inertia
        mean = layer_n / (mesh.b * mesh.delta)
        sigma = np.stack([mean + bend, mean - bend], axis=1)  # (n, 2 = bottom, top, nodes)
        y_abs = np.abs(mesh.interface_y)[:, None]
        y_s = np.where(slipping, y_abs, 0.0).max(axis=0)
        count = slipping.sum(axis=0)
        state = np.where(count == 0, FULL_JAMMING, np.where(count == n - 1, FULL_SLIPPING, HALF_SLIPPING))
        for key, value in (("load_factor", load_factor), ("u", layer_u.mean(axis=0)), ("theta", theta),
                           ("w", w), ("tau", tau), ("slip", slip), ("N_layer", layer_n), ("sigma", sigma),
                           ("y_s", y_s), ("state", state.astype(np.int8))):
            rows[key].append(value)
        self._energy(load_factor, u, tau_xy, dissipated)
        self._moment_check(u, moment)
        self._profiles(load_factor, layer_n, m_layer, tau)

    def _energy(self, load_factor, u, tau_xy, dissipated):
        run = self.run
        stored = 0.5 * dot(u, run.bulk @ u) + float(np.sum(run.weight * tau_xy**2)) / (2 * run.kt)
        last_factor, last_u = self.previous
        work = 0.5 * (last_factor + load_factor) * dot(run.force, u - last_u)  # trapezoidal ∫λ f·du
        if self.steps > 1:
            self.energy.append(stored)
            self.work.append(self.work[-1] + work)
            self.dissipated.append(self.dissipated[-1] + dissipated)
        self.previous = (load_factor, u)

    def _moment_check(self, u, moment):
        """Largest |M from the element strains − M from statics| at element midpoints, relative to max|M|."""
        mesh = self.mesh
        ue = np.append(u, 0.0)
        lu = ue[self.u_dof]
        strain = np.diff(lu, axis=1) / mesh.le  # (n, ne)
        th = ue[self.t_dof]
        curvature = (th[1:] - th[:-1]) / mesh.le  # w'' at the element midpoint of the Hermite cubic
        axial = mesh.E * mesh.b * mesh.delta * np.einsum("i,ij->j", mesh.layer_y, strain)
        m_fe = -axial + mesh.n * mesh.E * mesh.layer_inertia * curvature
        m_mid = 0.5 * (moment[1:] + moment[:-1])
        scale = np.max(np.abs(moment))
        if scale > 0:
            self.moment_error = max(self.moment_error, float(np.max(np.abs(m_fe - m_mid)) / scale))

    def _profiles(self, load_factor, layer_n, m_layer, tau):
        problem, mesh = self.run.problem, self.mesh
        if not any(abs(load_factor - f) <= 1e-12 for f in problem.profile_load_factors):
            return
        d = mesh.delta
        y = np.stack([mesh.layer_y - d / 2, mesh.layer_y + d / 2], axis=1).ravel()
        for station in problem.stations:
            ni = np.array([np.interp(station, mesh.s, row) for row in layer_n])
            ml = np.interp(station, mesh.s, m_layer)
            ti = np.array([np.interp(station, mesh.s, row) for row in tau])
            bend = 0.5 * d * ml / mesh.layer_inertia
            sigma = np.stack([ni / (mesh.b * d) + bend, ni / (mesh.b * d) - bend], axis=1).ravel()
            shear = np.concatenate([[0.0], np.repeat(ti, 2), [0.0]])
            self.profiles.append(Profile(self.steps - 1, float(station), float(load_factor), y, shear, sigma))

    def result(self, info: dict) -> Result:
        run, mesh, rows = self.run, self.mesh, self.rows
        problem = run.problem
        lf = np.array(rows["load_factor"])
        nqm = [lf[:, None] * f[None, :] for f in self.unit_nqm]
        w = np.array(rows["w"])
        u = np.array(rows["u"])
        fields = {"theta": np.array(rows["theta"]), "x": mesh.s[None, :] + u, "y": w, "N": nqm[0], "Q": nqm[1],
                  "M": nqm[2], "y_s": np.array(rows["y_s"]), "state": np.array(rows["state"])}
        law = SectionLaw.of(problem)
        extras = {
            "interface_y": mesh.interface_y, "layer_y": mesh.layer_y,
            "slip": np.array(rows["slip"]), "tau": np.array(rows["tau"]),
            "layer_N": np.array(rows["N_layer"]), "layer_sigma": np.array(rows["sigma"]),
            "elastic_energy": np.array(self.energy), "external_work": np.array(self.work),
        }
        info = dict(info, moment_check=self.moment_error)
        flags = []
        kt_ref = problem.beam.youngs_modulus / mesh.delta
        if run.kt < 100 * kt_ref:
            flags.append(f"stick stiffness k_t = {run.kt:.4g} N/mm³ is below 100·E/δ = {100 * kt_ref:.4g} N/mm³: "
                         "the stuck stack is noticeably compliant")
        return Result(model="layers", problem=problem, s=mesh.s.copy(), load_factor=lf, tip_dx=u[:, -1],
                      tip_dy=w[:, -1], fields=fields, profiles=self.profiles, q_slip=law.q_slip, q_max=law.q_max,
                      dissipated=np.array(self.dissipated), extras=extras, flags=flags, info=info)


def _to_nodes(t: np.ndarray) -> np.ndarray:
    """Gauss-point values (elements, interfaces, 2) to nodes (interfaces, nodes): the mean of the two
    neighbouring points, the nearest point at the ends."""
    ne = t.shape[0]
    out = np.empty((t.shape[1], ne + 1))
    out[:, 0] = t[0, :, 0]
    out[:, -1] = t[-1, :, 1]
    out[:, 1:-1] = 0.5 * (t[:-1, :, 1] + t[1:, :, 0]).T
    return out
