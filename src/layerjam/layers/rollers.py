"""The layer-wise model in large geometry on two rollers (`geometry = "large"`, three- and four-point bending and
simply supported beams; docs/large-deflections.md, "On two rollers").

Each roller is a fixed point C_c in space that the stack's bottom surface touches at a material point s_c, which
moves along the beam as it bends; the reaction F_c is normal to the stack there (frictionless). A bending test's
loading noses are rollers too, on the top surface: nose k stays at its x (±load_span/2 from the centre) and moves
vertically with the stack; its material contact point s_k solves x(top surface at s_k) = x_k and its force, normal
to the stack there, has the vertical part λ·F/(number of noses) (load control: the machine force F = load.force is
the sum of the noses' vertical parts, shared equally as by a pivoting load fixture), so the horizontal part
−F_k,y·tan θ(s_k). The other loads are dead forces at their material points (load.point_forces), distributed loads
lumped at the nodes. The rigid horizontal motion is removed by holding x of the material point at mid-length (a
pin there; by symmetry it carries no force on a symmetric case, else `pin_force` records what it carries).

Kinematics: the mesh of `corotational.Mesh` with its reference node at mid-length (θ = φ + ψ, ψ = 0 there, and
the sheets' u_i = v_i − y_i·φ, so that the interface slip does not see φ); given the deformation x = (ψ, v),
the rigid rotation φ, the height Y of the mid-length point and the contact points s_1, s_2 solve the four contact
conditions

    r_ref + R(φ)·q(s_c) = C_c,   q(s) = ρ(s) − d·n(ψ(s))   (c = 1, 2; d = h/2, the bottom surface),

ρ the centre line of x in the frame of the reference node; then each nose's s_k solves x_ref + [R(φ)·q⁺(s_k)]_x =
x_k, q⁺(s) = ρ(s) + d·n(ψ(s)) (the top surface; 1-D Newton). The reactions follow from moment and vertical balance
and F_c normal to the stack at s_c (to θ(s_c) interpolated, not to the chord: `reactions`), and the residual is the
gradient of the potential reduced to x (the rollers do no work; up to F_c·(chord − tangent) of order F·κ·l): the
large model's with the resultant outboard of each element (from the reference node) of the loads, the noses' forces
and the reactions (their work on θ through the offset ∓d·n of the surface, d·F·t(θ(s)), is zero: each is normal to
that tangent). The noses do the work F_k,y·Δy_k of their vertical motion (`load_potential`; the load-point
deflection `nose_dy`), the rollers none. Newton's tangent keeps the reactions and the noses' forces of the iterate
(their change with x is left out: a few more iterations, not accuracy).
"""

from __future__ import annotations

import math

import numpy as np

from ..problem import Problem
from .corotational import Mesh, marked_nodes
from .large import LargeSolver

#: tangent stiffness of a slipping point relative to k_t where the sheets other than the bottom one can float (an
#: asymmetric case, μ > 0): it keeps Newton's matrix regular when a whole interface slips; the residual does not
#: contain it
FLOATING_TANGENT = 1e-10
CONTACT_TOLERANCE = 1e-12  # of the contact conditions, relative to the span
CONTACT_ITERATIONS = 50


class ContactLost(Exception):
    """The contact conditions of an iterate have no solution on the stack (it would leave a roller)."""


def _rotation(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def _cross(a: np.ndarray, f: np.ndarray) -> np.ndarray:
    """z-component of a × f (moment of f at lever a)."""
    return a[..., 0] * f[..., 1] - a[..., 1] * f[..., 0]


class RollerSolver(LargeSolver):
    """`LargeSolver` of a stack on two rollers (see the module docstring)."""

    #: no refactorisation for slow convergence: here it comes from the reactions left out of the tangent, which a
    #: fresh geometric stiffness does not cure (Caruso's strip: 166 → 66 factorisations, 332 → 334 iterations)
    REFRESH = False
    #: Newton's linear tail (the reactions' lag) sped up by mixing its directions (Caruso: 334 → 288 iterations)
    MIXING = True

    def make_mesh(self, problem: Problem, elements: int) -> Mesh:
        """Nodes at mid-length (the reference) and the point forces (`marked_nodes`); also sets the nodal loads,
        the rollers and the contact state."""
        beam = problem.beam
        s = marked_nodes(beam.length, [beam.length / 2, *(p.at for p in problem.point_loads)], elements)
        self.ref = int(np.argmin(np.abs(s - beam.length / 2)))
        tributary = np.zeros(s.size)
        tributary[:-1] += np.diff(s) / 2
        tributary[1:] += np.diff(s) / 2
        forces = np.zeros((s.size, 2))  # (nodes, 2) at load factor 1, N: the dead loads
        for p in problem.loads.points:
            forces[int(np.argmin(np.abs(s - p.at)))] += p.force
        noses = problem.support.noses(beam) if problem.loads.force else ()
        self.nose_x = np.array(noses, dtype=float)  # x_k of the nose rollers, mm (the straight stack: s = x)
        self.nose_share = problem.loads.force / len(noses) if noses else 0.0  # F_k,y at load factor 1, N
        self.nose_s = self.nose_x.copy()  # their material contact points s_k, mm
        if problem.loads.has_distributed:
            forces += np.stack(problem.loads.distributed_at(s), axis=1) * tributary[:, None]
        self.forces = forces
        self.offset = beam.height / 2  # d: the rollers touch the bottom surface
        ends = np.asarray(problem.support.ends(beam), dtype=float)
        self.rollers = np.stack([ends, np.full(2, -self.offset)], axis=1)  # C_c, the centre line at y = 0
        self.tolerance = CONTACT_TOLERANCE * float(ends[1] - ends[0])  # of the contact conditions, mm
        self.symmetric = bool(np.allclose(s + s[::-1], beam.length, rtol=0, atol=1e-9 * beam.length)
                              and np.all(forces[:, 0] == 0) and np.allclose(forces, forces[::-1], rtol=1e-12, atol=0)
                              and abs(ends.sum() - beam.length) <= 1e-9 * beam.length)
        floating = not self.symmetric and beam.friction > 0
        self.contact = np.array([0.0, 0.0, *ends])  # (φ, Y, s_1, s_2)
        self.cache: tuple | None = None
        self.reaction_cache: tuple | None = None
        self.pin_peak = self.pull = self.lost = 0.0
        mesh = Mesh(problem, s, self.ref, [0] if floating else None)
        self.floating = floating
        return mesh

    def __init__(self, problem, options, law, progress=None):
        super().__init__(problem, options, law, progress)
        self.slip_tangent = FLOATING_TANGENT if self.floating else 0.0

    def step(self, load_factor: float, start: np.ndarray | None = None):
        """`LargeSolver.step`; None (the step is cut) if an iterate leaves a roller."""
        kept = self.contact.copy()
        kept_noses = self.nose_s.copy()
        try:
            return super().step(load_factor, start)
        except ContactLost:
            self.contact, self.nose_s, self.cache, self.reaction_cache = kept, kept_noses, None, None
            self.lost = max(self.lost, abs(load_factor))
            return None

    # ---- the contact of the rollers -------------------------------------------------------------------
    def body(self, kin):
        """(ψ at the nodes, chords (elements, 2) and nodes ρ (nodes, 2) in the reference node's frame) of the
        kinematics `kin` (`kinematics`)."""
        mesh = self.mesh
        psi, stretch = kin
        mid = 0.5 * (psi[1:] + psi[:-1])
        chords = (mesh.le * (1 + stretch))[:, None] * np.stack([np.cos(mid), np.sin(mid)], axis=1)
        rho = np.concatenate([[[0.0, 0.0]], np.cumsum(chords, axis=0)])
        return psi, chords, rho - rho[self.ref]

    def surface(self, body, s: float, top: bool = False):
        """(element, fraction t, q(s), ∂q/∂s (tuples, mm and 1), θ of x there) of the bottom-surface point at
        material s, q = ρ − d·n (the top surface's, q⁺ = ρ + d·n, if `top`; scalar arithmetic: it runs in the
        contact Newton of every iterate)."""
        psi, chords, rho = body
        mesh = self.mesh
        e = min(max(int(np.searchsorted(mesh.s, s, side="right")) - 1, 0), mesh.elements - 1)
        le = float(mesh.le[e])
        t = (s - float(mesh.s[e])) / le
        start, turn = float(psi[e]), float(psi[e + 1] - psi[e])
        angle = start + t * turn
        c, sn = math.cos(angle), math.sin(angle)
        cx, cy = float(chords[e, 0]), float(chords[e, 1])
        d = -self.offset if top else self.offset
        q = (float(rho[e, 0]) + t * cx + d * sn, float(rho[e, 1]) + t * cy - d * c)  # − d·n
        dq = (cx / le + d * turn / le * c, cy / le + d * turn / le * sn)
        return e, t, q, dq, angle

    def geometry(self, kin):
        """The contact state of the kinematics `kin` of x: (φ, Y, s_c, body, surface points, s_k, the noses'
        surface points), by Newton on the contact conditions from the last one (cached for the last kin)."""
        key = kin[0].tobytes() + kin[1].tobytes()
        if self.cache is not None and self.cache[0] == key:
            return self.cache[1]
        body = self.body(kin)
        z = self.contact.copy()
        length = self.problem.beam.length
        x_ref = float(self.mesh.s[self.ref])
        rollers = self.rollers.tolist()
        for _ in range(CONTACT_ITERATIONS):
            c0, s0 = math.cos(z[0]), math.sin(z[0])
            points = [self.surface(body, z[2 + c]) for c in range(2)]
            h = np.empty(4)
            jac = np.zeros((4, 4))
            for c, (_, _, (qx, qy), (dx, dy), _) in enumerate(points):
                h[2 * c] = x_ref + c0 * qx - s0 * qy - rollers[c][0]
                h[2 * c + 1] = z[1] + s0 * qx + c0 * qy - rollers[c][1]
                jac[2 * c, 0], jac[2 * c + 1, 0] = -(s0 * qx + c0 * qy), c0 * qx - s0 * qy  # R′(φ)·q
                jac[2 * c + 1, 1] = 1.0
                jac[2 * c, 2 + c], jac[2 * c + 1, 2 + c] = c0 * dx - s0 * dy, s0 * dx + c0 * dy  # R·∂q/∂s
            if np.max(np.abs(h)) <= self.tolerance:
                break
            try:
                z = z - np.linalg.solve(jac, h)
            except np.linalg.LinAlgError:  # both contact points at the stack's ends, or at one place
                raise ContactLost from None
            z[2:] = np.minimum(np.maximum(z[2:], 0.0), length)
        else:
            raise ContactLost
        if np.any(z[2:] <= 0.0) or np.any(z[2:] >= length):
            raise ContactLost
        noses = [self.nose_point(body, z[0], x_ref, k) for k in range(self.nose_x.size)]
        self.contact = z
        out = (z[0], z[1], z[2:], body, points, self.nose_s.copy(), noses)
        self.cache = (key, out)
        return out

    def nose_point(self, body, phi: float, x_ref: float, k: int):
        """`surface` of the top-surface point under nose k at rigid rotation φ: 1-D Newton on
        x_ref + [R(φ)·q⁺(s_k)]_x = x_k from its last s_k (stored)."""
        c0, s0 = math.cos(phi), math.sin(phi)
        s, length, tolerance = float(self.nose_s[k]), self.problem.beam.length, self.tolerance
        for _ in range(CONTACT_ITERATIONS):
            point = self.surface(body, s, top=True)
            (qx, qy), (dx, dy) = point[2], point[3]
            miss = x_ref + c0 * qx - s0 * qy - float(self.nose_x[k])
            if abs(miss) <= tolerance:
                self.nose_s[k] = s
                return point
            s = min(max(s - miss / (c0 * dx - s0 * dy), 0.0), length)
        raise ContactLost

    def reactions(self, kin, load_factor: float):
        """(F_c (2, 2) on the stack, N; nodal positions (nodes, 2); contact points P_c (2, 2); the noses' forces
        F_k (k, 2) on the stack, N; their contact points P_k (k, 2)) at the kinematics `kin` of x: F_k normal to
        θ(s_k) with the vertical part λ·F/k; moment and vertical balance and F_c normal to θ(s_c), the stack's
        tangent interpolated linearly (continuous along s; the normal of the chord ∂q/∂s jumps where s_c crosses a
        node, and Newton cycled there). Cached for the last (kin, load factor)."""
        geometry = self.geometry(kin)
        if self.reaction_cache is not None and self.reaction_cache[0] is geometry \
                and self.reaction_cache[1] == load_factor:
            return self.reaction_cache[2]
        phi, y_ref, _, body, points, _, noses = geometry
        rot = _rotation(phi)
        ref = np.array([self.mesh.s[self.ref], y_ref])
        nodes = ref + body[2] @ rot.T
        contacts = np.array([ref + rot @ p[2] for p in points])
        c0, s0, vertical = math.cos(phi), math.sin(phi), load_factor * self.nose_share
        lever_n = [(c0 * p[2][0] - s0 * p[2][1], s0 * p[2][0] + c0 * p[2][1]) for p in noses]  # P_k − r_ref
        pushes = [-vertical * math.tan(phi + p[4]) for p in noses]  # F_k,x: F_k normal to θ(s_k)
        nose_moment = math.fsum(a * vertical - b * fx for (a, b), fx in zip(lever_n, pushes, strict=True))
        pressed = ref + np.array(lever_n).reshape(-1, 2)
        nose_forces = np.array([[fx, vertical] for fx in pushes]).reshape(-1, 2)
        f = load_factor * self.forces
        a = np.zeros((4, 4))
        lever = contacts - ref
        a[0] = [-lever[0, 1], lever[0, 0], -lever[1, 1], lever[1, 0]]  # Σ (P_c − r_ref) × F_c
        a[1] = [0.0, 1.0, 0.0, 1.0]
        for c, p in enumerate(points):
            a[2 + c, 2 * c:2 * c + 2] = rot @ np.array([np.cos(p[4]), np.sin(p[4])])  # F_c·t(θ(s_c)) = 0
        rhs = np.array([-np.sum(_cross(nodes - ref, f)) - nose_moment, -np.sum(f[:, 1]) - len(noses) * vertical,
                        0.0, 0.0])
        out = np.linalg.solve(a, rhs).reshape(2, 2), nodes, contacts, nose_forces, pressed
        self.reaction_cache = (geometry, load_factor, out)
        return out

    def frame(self, kin, load_factor: float) -> tuple[float, np.ndarray]:
        """(φ, resultant outboard of each element from the reference node: the loads, the noses' forces and the
        reactions)."""
        phi, _, _, _, points, _, noses = self.geometry(kin)
        mesh, ref = self.mesh, self.ref
        f = load_factor * self.forces
        out = np.zeros((mesh.elements, 2))
        if load_factor == 0:
            return phi, out
        reaction, _, _, nose_forces, _ = self.reactions(kin, load_factor)
        out[ref:] = np.cumsum(f[::-1], axis=0)[::-1][ref + 1:]  # e ≥ ref: the nodes beyond e
        out[:ref] = -np.cumsum(f, axis=0)[:ref]  # e < ref: minus the nodes up to e
        for (e, t, *_), force in zip([*points, *noses], [*reaction, *nose_forces], strict=True):
            if e >= ref:
                out[ref:e] += force
                out[e] += t * force
            else:
                out[e + 1:ref] -= force
                out[e] -= (1 - t) * force
        return phi, out

    def load_potential(self, x: np.ndarray) -> float:
        """Work conjugate of the loads at load factor 1: Σ f_k·(r_k − r_k,0) + Σ F_k,y·Δy_k (the noses' vertical
        motion, `nose_dy`), N·mm (the rollers do no work)."""
        nodes = self.positions(x)[1:]
        moved = np.stack(nodes, axis=1) - np.stack([self.mesh.s, np.zeros_like(self.mesh.s)], axis=1)
        return float(np.sum(self.forces * moved)) + self.nose_share * float(np.sum(self.nose_dy(x)))

    def nose_dy(self, x: np.ndarray) -> np.ndarray:
        """Vertical motion of each nose (k,), mm: y of the top surface at s_k minus its start h/2."""
        phi, y_ref, _, _, _, _, noses = self.geometry(self.kinematics(x))
        c0, s0 = math.cos(phi), math.sin(phi)
        return np.array([y_ref + s0 * p[2][0] + c0 * p[2][1] - self.offset for p in noses])

    def positions(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θ, x, y) of the centre line at the nodes; the rollers at (s_c,0, −h/2), the straight stack on y = 0."""
        phi, y_ref, _, body, *_ = self.geometry(self.kinematics(x))
        nodes = np.array([self.mesh.s[self.ref], y_ref]) + body[2] @ _rotation(phi).T
        return body[0] + phi, nodes[:, 0], nodes[:, 1]

    # ---- results --------------------------------------------------------------------------------------
    def section_forces(self, x: np.ndarray, load_factor: float, theta, px, py):
        """(N, Q, M) at the nodes from the forces beyond each section (Eq. 1–2): loads, noses, reactions and the
        pin."""
        kin = self.kinematics(x)
        reaction, nodes, contacts, nose_forces, pressed = self.reactions(kin, load_factor)
        geometry = self.geometry(kin)
        f = load_factor * self.forces
        pin = -(reaction.sum(axis=0) + f.sum(axis=0) + nose_forces.sum(axis=0))  # x only: vertical balance holds
        s = self.mesh.s
        at = np.concatenate([s, geometry[2], geometry[5], [s[self.ref]]])
        where = np.concatenate([nodes, contacts, pressed, nodes[self.ref:self.ref + 1]])
        force = np.concatenate([f, reaction, nose_forces, [[pin[0], 0.0]]])
        beyond = (at[None, :] > s[:, None] + 1e-12 * s[-1]).astype(float)
        gx, gy = beyond @ force[:, 0], beyond @ force[:, 1]
        moment = beyond @ _cross(where, force) - (px * gy - py * gx)
        c, sn = np.cos(theta), np.sin(theta)
        return gx * c + gy * sn, gx * sn - gy * c, moment  # Eq. 2: N = F_out·t, Q = −F_out·n

    def step_extras(self, x: np.ndarray, load_factor: float) -> dict:
        """`contact_s` (2,) material points on the rollers (mm), `reactions` (2, 2) on the stack (N),
        `pin_force` the horizontal force of the mid-length pin (N); with noses `nose_s` (k,) their material
        contact points (mm), `nose_forces` (k, 2) on the stack (N) and `nose_dy` (k,) their vertical motion
        (mm, the load point's: `Result.deflection`)."""
        kin = self.kinematics(x)
        reaction, _, _, nose_forces, _ = self.reactions(kin, load_factor)
        pin = -float(reaction[:, 0].sum() + load_factor * self.forces[:, 0].sum() + nose_forces[:, 0].sum())
        self.pin_peak = max(self.pin_peak, abs(pin))
        self.pull = min(self.pull, float(reaction[:, 1].min()))
        geometry = self.geometry(kin)
        out = {"contact_s": geometry[2].copy(), "reactions": reaction, "pin_force": pin}
        if self.nose_x.size:
            out.update(nose_s=geometry[5].copy(), nose_forces=nose_forces, nose_dy=self.nose_dy(x))
        return out

    def info(self, started: float) -> dict:
        return {**super().info(started), "pin_force_N": self.pin_peak}

    def notes(self) -> list[str]:
        out = []
        if self.lost:
            out.append(f"an iterate at load factor {self.lost:.4g} left a roller (the contact conditions had no "
                       "solution on the stack): the step was cut; if the run stopped there, the stack slides off "
                       "(longer overhangs) or the load passed its peak (the stack is pulled through the rollers)")
        if self.pull < 0:
            out.append(f"a roller pulls on the stack (reaction {self.pull:.4g} N, against the load's sense): the "
                       "stack would lift off it, which the model does not represent")
        return out
