"""Discretisation of the layer-wise stack in large geometry (docs/large-deflections.md): a shared centre line of
finite rotation θ(s), each sheet's axial displacement u_i(s) along the current tangent, small strains.

Per element (length l): θ and u_i linear, so κ = Δθ/l, ε_i = Δu_i/l; the centre line's stretch is the mean
sheet strain ē and its chord Δr = l·(1 + ē)·(cos θ̄, sin θ̄) at the mid-element angle θ̄. Interface k slips by

    g_k = u_{k+1} − u_k + δ·(θ − θ0)   (θ0 = 0: straight beams)

at the nodes (two-point Gauss–Lobatto rule, weight b·l, b·l/2 at the ends). Dead loads enter through their
potential −λ·Σ_e F_e·Δr_e, F_e the resultant of all loads outboard of element e (tip force plus the
distributed load lumped at the nodes beyond it), and the tip moment as the small model applies it (the solid
section's linear end stress: axial end forces on the sheets, the rest on θ).

Dofs: node j holds [θ, u_0 … u_{n−1}] (m = n + 1 dofs), numbered node by node; the reference node's θ and the
`held` sheets' u there are removed (a cantilever: node 0, the clamp, all sheets; on rollers the node at mid-length,
layers/rollers.py), which keeps the half-bandwidth at m.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..problem import Problem
from .mesh import BandMap, interface_matrices


class Mesh:
    """Mesh of the nodes `s` (mm) on `problem.beam`, its operators and loads, with θ and the u of the sheets
    `held` removed at node `reference` (`cantilever`: the clamp at node 0)."""

    def __init__(self, problem: Problem, s: np.ndarray, reference: int = 0, held=None):
        beam = problem.beam
        self.n = n = beam.layers
        self.s = np.asarray(s, dtype=float)
        self.le = np.diff(self.s)
        self.elements = ne = self.le.size
        self.b, self.h, self.delta, self.E = beam.width, beam.height, beam.layer_thickness, beam.youngs_modulus
        self.layer_y = -self.h / 2 + (np.arange(n) + 0.5) * self.delta
        self.interface_y = -self.h / 2 + np.arange(1, n) * self.delta
        self.layer_inertia = self.b * self.delta**3 / 12
        self.m = m = n + 1
        self.kd = m
        self.reference = reference
        keep = np.ones((ne + 1) * m, dtype=bool)
        keep[reference * m + np.concatenate([[0], 1 + np.arange(n)[held if held is not None else slice(None)]])] = False
        self.keep = keep
        self.index = np.where(keep, np.cumsum(keep) - 1, -1)  # full dof → dof, −1 where held
        self.ndof = int(keep.sum())
        node = np.arange(ne + 1)
        self.theta_dof = self.dof(node, 0)  # (nodes,)
        self.u_dof = self.dof(node[None, :], 1 + np.arange(n)[:, None])  # (n, nodes)
        self.tributary = np.zeros(ne + 1)  # length of s each node's interface point stands for, mm
        self.tributary[:-1] += self.le / 2
        self.tributary[1:] += self.le / 2

    @classmethod
    def cantilever(cls, problem: Problem, elements: int) -> Mesh:
        """About `elements` elements with nodes at the point forces (`marked_nodes`), clamped at node 0."""
        return cls(problem, marked_nodes(problem.beam.length, [p.at for p in problem.loads.points], elements))

    def dof(self, node, slot):
        """Global dof of `slot` (0 θ, 1 + i sheet i) at `node`; −1 where held."""
        return self.index[np.asarray(node) * self.m + np.asarray(slot)]

    def nodal(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(θ at the nodes, u (n, nodes)) of the dof vector x (zeros where held)."""
        xe = np.append(x, 0.0)
        return xe[self.theta_dof], xe[self.u_dof]

    def kinematics_operator(self) -> sp.csr_matrix:
        """The (nodes + elements) × dofs matrix A of [θ at the nodes; ē per element] = A·x, ē the mean of the
        sheets' strains Δu_i/l (its transpose maps generalised forces on θ and ē back to the dofs)."""
        nodes, ne, n = self.elements + 1, self.elements, self.n
        e = np.arange(ne)
        rows = np.concatenate([np.arange(nodes), np.repeat(nodes + e, n), np.repeat(nodes + e, n)])
        cols = np.concatenate([self.theta_dof, self.u_dof[:, 1:].T.ravel(), self.u_dof[:, :-1].T.ravel()])
        vals = np.concatenate([np.ones(nodes), np.repeat(1 / (n * self.le), n), np.repeat(-1 / (n * self.le), n)])
        keep = cols >= 0
        return sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(nodes + ne, self.ndof))

    def add_theta_pairs(self, band: np.ndarray, k: np.ndarray) -> None:
        """Add k_e·(½, ½)ᵀ(½, ½)·4 per element, k_e on (θ_a, θ_a), (θ_b, θ_b) and (θ_a, θ_b), to the upper band."""
        a, b = self.theta_dof[:-1], self.theta_dof[1:]
        for i, j in ((a, a), (b, b), (a, b)):
            ok = (i >= 0) & (j >= 0)
            np.add.at(band, (self.kd + i[ok] - j[ok], j[ok]), k[ok])

    def to_band(self, matrix: sp.spmatrix) -> np.ndarray:
        """Upper banded storage ab[kd + i − j, j] = A[i, j] (i ≤ j) of a symmetric sparse matrix."""
        coo = sp.triu(matrix).tocoo()
        band = np.zeros((self.kd + 1, self.ndof))
        np.add.at(band, (self.kd + coo.row - coo.col, coo.col), coo.data)
        return band

    def bulk_matrix(self) -> tuple[np.ndarray, sp.csr_matrix]:
        """Linear stiffness: sheets' axial E·b·δ and the shared bending n·E·b·δ³/12 (upper band, CSR)."""
        ne, m, le = self.elements, self.m, self.le
        e = np.arange(ne)[:, None]
        slots = np.arange(m)[None, :]
        a, b = self.dof(e, slots), self.dof(e + 1, slots)  # (ne, m)
        stiff = np.repeat(self.E * self.b * self.delta / le[:, None], m, axis=1)  # (ne, m)
        stiff[:, 0] = self.n * self.E * self.layer_inertia / le
        rows = np.concatenate([a, b, a, b], axis=1).ravel()
        cols = np.concatenate([a, b, b, a], axis=1).ravel()
        vals = np.concatenate([stiff, stiff, -stiff, -stiff], axis=1).ravel()
        keep = (rows >= 0) & (cols >= 0)
        full = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(self.ndof, self.ndof))
        return self.to_band(full), full

    def interface_operator(self) -> tuple[sp.csr_matrix, np.ndarray, BandMap]:
        """Slip operator B (g = B·x, rows ordered (node, interface)), weights c = b·l (b·l/2 at the ends, mm²) and
        the map P from a stick stiffness per point (N/mm³) to the upper band of Σ c·k·Bᵀ·B (flattened)."""
        nodes = self.elements + 1
        j = np.arange(nodes)[:, None]
        k = np.arange(self.n - 1)[None, :]
        return interface_matrices([self.dof(j, 0), self.dof(j, k + 2), self.dof(j, k + 1)], self.delta,
                                  self.b * self.tributary, self.kd, self.ndof)

    def outboard_forces(self, problem: Problem) -> np.ndarray:
        """(elements, 2) dead resultant (N, global x, y) at load factor 1 of the loads outboard of each element:
        the tip force, the point forces beyond it and the distributed load lumped at the nodes beyond it
        (trapezoidal weights)."""
        loads = problem.loads
        out = np.broadcast_to(np.asarray(loads.tip_force, dtype=float), (self.elements, 2)).copy()
        for point in loads.points:
            out[:int(np.argmin(np.abs(self.s - point.at)))] += point.force
        if loads.has_distributed:
            qx, qy = loads.distributed_at(self.s)
            nodal = np.stack([qx * self.tributary, qy * self.tributary], axis=1)[1:]  # nodes 1 … ne
            out += np.cumsum(nodal[::-1], axis=0)[::-1]  # element e: nodes e + 1 … ne
        return out

    def moment_vector(self, problem: Problem) -> np.ndarray:
        """Generalised load of the tip moment at load factor 1 (the solid section's linear end stress
        σ = −M·y/(b·h³/12): axial forces on the sheet ends, the sheets' own share on θ)."""
        f = np.zeros(self.ndof)
        moment = problem.loads.tip_moment
        solid = self.b * self.h**3 / 12
        tip = self.elements
        f[self.u_dof[:, tip]] -= moment * self.layer_y * self.b * self.delta / solid
        f[self.theta_dof[tip]] += moment * self.n * self.layer_inertia / solid
        return f


def marked_nodes(length: float, marks, elements: int) -> np.ndarray:
    """Nodes (mm) of about `elements` elements on [0, length] with a node at every mark: each piece between two
    marks divided equally."""
    marks = np.unique(np.round([0.0, length, *marks], 9))
    counts = np.maximum(np.round(np.diff(marks) * elements / length), 1).astype(int)
    parts = [np.linspace(a, b, c + 1)[:-1] for a, b, c in zip(marks[:-1], marks[1:], counts, strict=True)]
    return np.append(np.concatenate(parts), length)
