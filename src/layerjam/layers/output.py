"""Recovery of section resultants, layer stresses and interface fields at the nodes, step by step.

Shear tractions are reported with the project's sign, τ = −τ_xy, so that ∫τ·b dy = Q (positive for a
downward tip force). Everything comes from the element forces of the converged FE solution, for any support:
r_e = K_e·u_e − f_e (the element's nodal forces less its consistent distributed load). At a cut just inside an
element the outboard part receives r_e at the element's far node, so (project convention, MODEL-NOTES; Eq. 1–2 on
the initial shape) the stack's N = Σ_i r[u_i], Q = −r[w], M = r[θ] − Σ_i y_i·r[u_i] at end b, and minus these at
end a. At a node the value just beyond it is taken (as `statics.statics` does), at the last node the value just
before. Each sheet's axial force N_i is its element force; at a node it takes half the interface force lumped
there (that force stands for a traction spread over the node's tributary length), all of it at s = 0, and at
s = L the last element's end force less all of the force lumped at that node (so that N_i(L) is the sheet's share
of the applied axial load), so that dN_i/ds = b·(τ_i − τ_{i−1}) − qx/n between nodes. The moment shared
equally by the sheets' own bending is M_l = (M + Σ y_i·N_i)/n, so that σ_i(y) = N_i/(b·δ) − (y − y_i)·M_l/(b·δ³/12) and
∫σ·y·b dy = −M; each sheet's shear force is Q_i = M_l′ + (δ/2)·b·(τ_i + τ_{i−1}) with M_l′ = (Q − b·δ·Σ_k τ_k)/n
(outer faces τ = 0), so that Σ Q_i = Q.
"""

from __future__ import annotations

import numpy as np

from ..cljm.section import SectionLaw
from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING, Profile, Result
from ..schedule import is_requested
from ..statics import statics
from . import kernels
from .solver import load_targets
from .supports import rigid_mode_constraint

#: a Gauss point counts as slipping when |τ| ≥ (1 − SLIP_TOLERANCE)·μp
SLIP_TOLERANCE = 1e-9
#: values per field computed at once when the steps' fields are recovered (`History.fields`)
CHUNK = 1 << 16


class History:
    """Per-step records of a `Solver` run and their assembly into a `Result`."""

    def __init__(self, run):
        self.run = run
        mesh = run.mesh
        problem = run.problem
        self.mesh = mesh
        nodes = np.arange(mesh.elements + 1)
        self.w_dof = mesh.full_dof(nodes, mesh.slot_w)
        self.t_dof = mesh.full_dof(nodes, mesh.slot_t)
        self.u_dof = mesh.full_dof(nodes[None, :], mesh.slot_u[:, None])  # (n, nodes)
        # an element's bending forces (`Mesh.bending_matrices`) as k_v·(v·w_e)·v + k_d·(θ_a − θ_b)·d, with
        # v = (1, l_e/2, −1, l_e/2) (`Mesh.chord_vectors`) and d = (0, 1, 0, −1): from the amplitudes first, their
        # round-off is that of v·w_e, not ε·k·|w| (`Solver.bulk_product`)
        ei = mesh.n * mesh.E * mesh.layer_inertia
        self.k_v = run.chord_stiffness + 12 * ei / mesh.le**3  # N/mm
        self.k_d = ei / mesh.le  # N·mm
        self.chord = mesh.chord_vectors()
        self.axial_stiffness = mesh.E * mesh.b * mesh.delta / mesh.le  # (elements,)
        if problem.loads.has_distributed:
            qx_e, self.qy_h = mesh.distributed_moments(problem)
            self.qx_e = qx_e / mesh.n  # (elements, 2) consistent axial load of each sheet, N
        else:
            self.qx_e, self.qy_h = np.zeros((mesh.elements, 2)), np.zeros((mesh.elements, 4))
        determinate = problem.support.statically_determinate
        self.statics = statics(problem, mesh.s) if determinate else None
        rigid = rigid_mode_constraint(problem)
        self.rigid_node = None if rigid is None else mesh.node_at(rigid.s)
        self.rigid_sheets = slice(None) if rigid is None or rigid.sheets == "all" else slice(0, 1)
        self.point_x = np.zeros(mesh.elements + 1)  # axial point force on each sheet at each node, N
        for point in problem.point_loads:
            self.point_x[mesh.node_at(point.at)] += point.force[0] / mesh.n
        self.load_scale = float(np.hypot(*problem.total_load))
        self.statics_error = 0.0 if determinate else float("nan")
        self.rigid_reaction = 0.0
        self.rows: dict[str, list] = {"load_factor": [], "dissipated": []}
        # u, τ_xy and the slipping flags of every step, rows of arrays that double when full (`record`)
        capacity = len(load_targets(problem, run.options.steps)) + 1
        points = run.slip_op.shape[0]
        self.stored = {"u": np.empty((capacity, mesh.ndof)), "tau": np.empty((capacity, points)),
                       "slipping": np.empty((capacity, points), bool)}
        self.record(0.0, np.zeros(mesh.ndof), np.zeros(points), 0.0)

    @property
    def steps(self) -> int:
        return len(self.rows["load_factor"])

    def record(self, load_factor: float, u: np.ndarray, tau_xy: np.ndarray, dissipated: float) -> None:
        """Store the converged state at `load_factor`; `dissipated` is the friction work of this step. Everything
        else is recovered for all steps at once in `fields`."""
        step = self.steps
        self.rows["load_factor"].append(load_factor)
        self.rows["dissipated"].append(dissipated)
        stored = self.stored
        if step == stored["u"].shape[0]:
            for key, value in stored.items():
                stored[key] = np.concatenate([value, np.empty_like(value)])
        stored["u"][step], stored["tau"][step] = u, tau_xy
        np.greater_equal(np.abs(tau_xy), (1 - SLIP_TOLERANCE) * self.run.cap, out=stored["slipping"][step])

    def recorded(self, key: str) -> np.ndarray:
        """The stored rows of `key` ('u', 'tau', 'slipping') of the steps recorded so far."""
        return self.stored[key][:self.steps]

    def fields(self) -> dict[str, np.ndarray]:
        """Every recorded field, stacked over the steps (leading axis): nodal values, section forces, the sheets'
        forces and stresses, energies; also updates the statics check and the rigid-mode reaction. Computed for
        a few steps at a time (`CHUNK` values per field), so that the temporaries stay small."""
        rows = self.rows
        lf = np.array(rows["load_factor"])
        compiled = kernels.compiled()
        out = self.compiled_fields(compiled, lf) if compiled is not None else self.numpy_fields(lf)
        out["load_factor"] = lf
        work = 0.5 * (lf[1:] + lf[:-1]) * np.diff(out.pop("load_work"))  # trapezoidal ∫λ f·du
        out["energy"][0] = 0.0
        out["work"] = np.concatenate([[0.0], np.cumsum(work)])
        out["dissipated"] = np.cumsum(rows["dissipated"])
        return out

    def compiled_fields(self, compiled, lf) -> dict[str, np.ndarray]:
        """The fields of every step by the compiled kernel (`kernels.fields_loops`, the same as `chunk`)."""
        run, mesh = self.run, self.mesh
        dofs = mesh.index[np.concatenate([self.w_dof[None, :], self.t_dof[None, :], self.u_dof])]
        rigid = (-1, 0) if self.rigid_node is None else (self.rigid_node, mesh.n if self.rigid_sheets.stop is None
                                                         else self.rigid_sheets.stop)
        values = tuple(np.empty(shape, dtype) for shape, dtype in kernels.field_shapes(lf.size, mesh.n, mesh.s.size))
        reaction = compiled.fields(
            values, lf, self.recorded("u"), dofs, self.recorded("tau"), self.recorded("slipping"), mesh.le,
            self.axial_stiffness, self.k_v, self.k_d, self.qx_e, self.qy_h, mesh.layer_y, mesh.interface_y,
            run.weight, run.force, run.kt, (mesh.b, mesh.delta, mesh.layer_inertia), rigid, self.point_x,
            (FULL_JAMMING, HALF_SLIPPING, FULL_SLIPPING))
        out = dict(zip(kernels.FIELDS, values, strict=True))
        if self.rigid_node is not None:
            self.rigid_reaction = max(self.rigid_reaction, reaction)
        self._checks(lf, out["N"], out["Q"], out["M"])
        return out

    def numpy_fields(self, lf) -> dict[str, np.ndarray]:
        """The fields of every step by `chunk`, a few steps at a time."""
        u, tau, slipping = self.recorded("u"), self.recorded("tau"), self.recorded("slipping")
        chunk = max(1, CHUNK // tau.shape[1])
        out: dict[str, np.ndarray] = {}
        for lo in range(0, lf.size, chunk):
            part = self.chunk(lf[lo:lo + chunk], u[lo:lo + chunk], tau[lo:lo + chunk], slipping[lo:lo + chunk])
            for key, value in part.items():
                if key not in out:
                    out[key] = np.empty((lf.size, *value.shape[1:]), value.dtype)
                out[key][lo:lo + chunk] = value
        return out

    def chunk(self, lf, u, tau_xy, slipping) -> dict[str, np.ndarray]:
        """The fields of the steps with load factors `lf`, displacements u (steps, dofs), tractions τ_xy and
        slipping flags (steps, points)."""
        run, mesh = self.run, self.mesh
        n, ne = mesh.n, mesh.elements
        ue = np.zeros((lf.size, mesh.ndof_full))
        ue[:, mesh.index >= 0] = u
        w, theta, layer_u = ue[:, self.w_dof], ue[:, self.t_dof], ue[:, self.u_dof]
        t = tau_xy.reshape(lf.size, ne + 1, n - 1).transpose(0, 2, 1)  # (steps, n − 1, nodes) τ_xy
        tau = -t  # project sign: ∫τ·b dy = Q
        slipping = slipping.reshape(lf.size, ne + 1, n - 1).transpose(0, 2, 1)
        normal, shear, moment, layer_n = self.section_forces(lf, w, theta, layer_u, t)
        m_layer = (moment + np.einsum("i,sij->sj", mesh.layer_y, layer_n)) / n
        zero = np.zeros((lf.size, 1, ne + 1))
        faces = np.concatenate([zero, tau, zero], axis=1)  # τ at the bottom … top face of each sheet
        own = (shear - mesh.b * mesh.delta * tau.sum(axis=1)) / n  # M_l′, N
        q_layer = own[:, None, :] + 0.5 * mesh.delta * mesh.b * (faces[:, 1:] + faces[:, :-1])
        bend = 0.5 * mesh.delta * m_layer[:, None, :] / mesh.layer_inertia
        mean = layer_n / (mesh.b * mesh.delta)
        sigma = np.stack([mean + bend, mean - bend], axis=2)  # (steps, n, 2 = bottom, top, nodes)
        y_s = np.where(slipping, np.abs(mesh.interface_y)[None, :, None], 0.0).max(axis=1)
        count = slipping.sum(axis=1)
        state = np.where(count == 0, FULL_JAMMING, np.where(count == n - 1, FULL_SLIPPING, HALF_SLIPPING))
        # the bulk energy ½·uᵀ·K_bulk·u element by element: ½·(Σ_i EA/l·Δu_i² + k_v·(v·w_e)² + k_d·Δθ²), the
        # Hermite bending matrix being (12EI/l³)·v·vᵀ + (EI/l)·d·dᵀ (`History.__init__`); no sparse product
        amplitude = (w[:, :-1] - w[:, 1:]) + 0.5 * mesh.le * (theta[:, :-1] + theta[:, 1:])  # v·w_e
        bulk = np.einsum("sie,e->s", np.diff(layer_u, axis=2) ** 2, self.axial_stiffness) \
            + amplitude**2 @ self.k_v + np.diff(theta, axis=1) ** 2 @ self.k_d
        stored = 0.5 * bulk + (tau_xy**2 @ run.weight) / (2 * run.kt)
        self._checks(lf, normal, shear, moment)
        return {"u": layer_u.mean(axis=1), "theta": theta, "w": w, "tau": tau,
                "slip": layer_u[:, 1:] - layer_u[:, :-1] + mesh.delta * theta[:, None, :], "slipping": slipping,
                "N_layer": layer_n, "M_layer": m_layer, "Q_layer": q_layer, "sigma": sigma, "y_s": y_s,
                "state": state.astype(np.int8), "N": normal, "Q": shear, "M": moment, "energy": stored,
                "load_work": u @ run.force}

    def section_forces(self, lf, w, theta, layer_u, t):
        """(N, Q, M) of the stack (steps, nodes) and N_i of each sheet (steps, n, nodes) from the element forces,
        for the load factors `lf` (steps,)."""
        mesh = self.mesh
        n = mesh.n
        lam = lf[:, None, None]
        axial = self.axial_stiffness * np.diff(layer_u, axis=2)  # (steps, n, elements) EA·Δu/l
        r_a = -axial - lam * self.qx_e[:, 0]  # r_e at the u_i of node a
        r_b = axial - lam * self.qx_e[:, 1]
        amplitude = self.k_v * ((w[:, :-1] - w[:, 1:]) + 0.5 * mesh.le * (theta[:, :-1] + theta[:, 1:]))
        rotation = self.k_d * (theta[:, :-1] - theta[:, 1:])
        r_w = amplitude[:, :, None] * self.chord + rotation[:, :, None] * np.array([0.0, 1.0, 0.0, -1.0]) \
            - lam * self.qy_h  # (steps, elements, 4)
        y = mesh.layer_y
        # just beyond node j (element j, end a) for j < ne; just before the last node (last element, end b)
        sheet = np.concatenate([-r_a, r_b[:, :, -1:]], axis=2)  # (steps, n, nodes)
        normal = sheet.sum(axis=1)
        shear = np.concatenate([r_w[:, :, 0], -r_w[:, -1:, 2]], axis=1)
        moment = np.concatenate([-(r_w[:, :, 1] - np.einsum("i,sie->se", y, r_a)),
                                 (r_w[:, -1, 3] - r_b[:, :, -1] @ y)[:, None]], axis=1)
        pad = np.zeros((lf.size, 1, mesh.elements + 1))
        force = self.run.weight.reshape(-1, n - 1).T * t
        lumped = np.concatenate([force, pad], axis=1) - np.concatenate([pad, force], axis=1)  # on each sheet, N
        share = np.full(mesh.elements + 1, 0.5)
        share[0], share[-1] = 1.0, -1.0
        if self.rigid_node is not None:  # reaction = forces at the node − interface and point forces there
            j = self.rigid_node
            before = r_b[:, :, j - 1] if j > 0 else 0.0
            after = -r_a[:, :, j] if j < mesh.elements else 0.0
            reaction = before - after - lumped[:, :, j] - lf[:, None] * self.point_x[j]
            self.rigid_reaction = max(self.rigid_reaction, float(np.max(np.abs(reaction[:, self.rigid_sheets]))))
        return normal, shear, moment, sheet + share * lumped

    def _checks(self, lf, normal, shear, moment):
        """Largest difference between the stack's N, Q, M from the element forces and from `statics.statics`
        (determinate supports), relative to the load (N) and to the load × length (N·mm), over the steps."""
        loaded = lf != 0
        if self.statics is None or not loaded.any():
            return
        st, length = self.statics, self.mesh.length
        lam = lf[loaded, None]
        scale = np.abs(lf[loaded]) * max(self.load_scale, float(np.max(np.abs(st.M))) / length, 1e-300)
        error = np.maximum(np.maximum(np.max(np.abs(normal[loaded] - lam * st.N), axis=1),
                                      np.max(np.abs(shear[loaded] - lam * st.Q), axis=1)),
                           np.max(np.abs(moment[loaded] - lam * st.M), axis=1) / length)
        self.statics_error = max(self.statics_error, float(np.max(error / scale)))

    def profiles(self, fields) -> list[Profile]:
        """The stress profiles at every station, at every step whose load factor was requested."""
        problem, mesh = self.run.problem, self.mesh
        d = mesh.delta
        y = np.stack([mesh.layer_y - d / 2, mesh.layer_y + d / 2], axis=1).ravel()
        out = []
        for step, load_factor in enumerate(fields["load_factor"]):
            if not is_requested(problem, load_factor):
                continue
            layer_n, m_layer, tau = fields["N_layer"][step], fields["M_layer"][step], fields["tau"][step]
            for station in problem.stations:
                ni = np.array([np.interp(station, mesh.s, row) for row in layer_n])
                ml = np.interp(station, mesh.s, m_layer)
                ti = np.array([np.interp(station, mesh.s, row) for row in tau])
                bend = 0.5 * d * ml / mesh.layer_inertia
                sigma = np.stack([ni / (mesh.b * d) + bend, ni / (mesh.b * d) - bend], axis=1).ravel()
                shear = np.concatenate([[0.0], np.repeat(ti, 2), [0.0]])
                out.append(Profile(step, float(station), float(load_factor), y, shear, sigma))
        return out

    def result(self, info: dict, first_slip: float) -> Result:
        """The `Result`; `first_slip` is the |load factor| of the first slip (`Solver.first_slip_factor`)."""
        run, mesh = self.run, self.mesh
        problem = run.problem
        rows = self.fields()
        lf, w, u = rows["load_factor"], rows["w"], rows["u"]
        fields = {"theta": rows["theta"], "x": mesh.s[None, :] + u, "y": w,
                  **{key: rows[key] for key in ("N", "Q", "M", "y_s", "state")}}
        law = SectionLaw.of(problem)
        extras = {
            "interface_y": mesh.interface_y, "layer_y": mesh.layer_y,
            "slip": rows["slip"], "tau": rows["tau"], "slipping": rows["slipping"],
            "layer_N": rows["N_layer"], "layer_M": rows["M_layer"],
            "layer_Q": rows["Q_layer"], "layer_sigma": rows["sigma"],
            "elastic_energy": rows["energy"], "external_work": rows["work"],
        }
        info = dict(info, statics_check=self.statics_error)
        if self.rigid_node is not None:
            info["rigid_mode_reaction_N"] = self.rigid_reaction
        flags = []
        kt_ref = problem.beam.youngs_modulus / mesh.delta
        if run.kt < 100 * kt_ref:
            flags.append(f"stick stiffness k_t = {run.kt:.4g} N/mm³ is below 100·E/δ = {100 * kt_ref:.4g} N/mm³: "
                         "the stuck stack is noticeably compliant")
        slip_load = first_slip * self.load_scale if self.load_scale > 0 else float("nan")
        return Result(model="layers", problem=problem, s=mesh.s.copy(), load_factor=lf, tip_dx=u[:, -1],
                      tip_dy=w[:, -1], fields=fields, profiles=self.profiles(rows), q_slip=law.q_slip,
                      q_max=law.q_max, first_slip=slip_load, dissipated=rows["dissipated"], extras=extras,
                      flags=flags, info=info)
