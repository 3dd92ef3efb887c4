"""Finite-element discretisation of a stack of n Euler–Bernoulli layers sharing one deflection w(s).

Elements of length l_e along s (mm): Hermite cubics for w (dofs w, θ = w' at each node), linear elements for
each layer's centroid axial displacement u_i (mm). Layer i (0 at the bottom) has its centroid at
y_i = −h/2 + (i + ½)δ. Interface k (between layers k and k+1, at y = −h/2 + (k + 1)δ) slips by

    g_k = u_{k+1} − u_k + δ·w'   (the rotation terms ±δ/2·w' of the two contact faces)

and carries the shear traction τ_k = k_t·(g_k − g_p) (MPa), integrated at the nodes. The layer on top
of the interface is pushed by −τ_k·b per unit length, the one below by +τ_k·b.

The clamped node 0 is removed; the remaining dofs are ordered node by node, [w, θ, u_0 … u_{n−1}] within a
node, so that the half-bandwidth is n + 3.
All matrices are assembled in the upper banded storage of `scipy.linalg.cholesky_banded`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..problem import Problem


def dot(a: np.ndarray, b: np.ndarray) -> float:
    """a·b without BLAS: OpenBLAS threads its level-1 kernels, which is up to a hundred times slower on a busy
    multi-core machine than this single pass."""
    return float(np.einsum("i,i", a, b))


def norm(a: np.ndarray) -> float:
    return dot(a, a) ** 0.5


def hermite(t: np.ndarray, le: float) -> np.ndarray:
    """Hermite shape functions of (w_a, θ_a, w_b, θ_b) at t = (s − s_a)/l_e, shape (4, len(t))."""
    t = np.asarray(t, dtype=float)
    return np.stack([1 - 3 * t**2 + 2 * t**3, le * (t - 2 * t**2 + t**3), 3 * t**2 - 2 * t**3,
                     le * (t**3 - t**2)])


class Mesh:
    """Uniform mesh of `elements` elements on a cantilever of `problem.beam`, with its dof numbering."""

    def __init__(self, problem: Problem, elements: int):
        beam = problem.beam
        self.n = n = beam.layers
        self.elements = elements
        self.length = beam.length
        self.le = beam.length / elements
        self.s = np.linspace(0.0, beam.length, elements + 1)
        self.b, self.h, self.delta, self.E = beam.width, beam.height, beam.layer_thickness, beam.youngs_modulus
        self.layer_y = -self.h / 2 + (np.arange(n) + 0.5) * self.delta
        self.interface_y = -self.h / 2 + np.arange(1, n) * self.delta
        self.m = n + 2  # dofs per node
        self.slot_w, self.slot_t, self.slot_u = 0, 1, np.arange(2, n + 2)
        self.ndof = elements * self.m
        self.kd = self.m + 1  # half-bandwidth: w at one node couples with θ at the next
        self.layer_inertia = self.b * self.delta**3 / 12

    def dof(self, node, slot):
        """Global dof number of `slot` at `node` (arrays broadcast); −1 at the clamped node 0."""
        node = np.asarray(node)
        return np.where(node == 0, -1, (node - 1) * self.m + np.asarray(slot))

    # ---- element matrices ---------------------------------------------------------------------------
    def element_dofs(self) -> np.ndarray:
        """(elements, 2m) global dofs of each element: node a then node b, each in slot order."""
        e = np.arange(self.elements)[:, None]
        slots = np.arange(self.m)[None, :]
        return np.hstack([self.dof(e, slots), self.dof(e + 1, slots)])

    def bulk_matrix(self) -> tuple[np.ndarray, sp.csr_matrix]:
        """Stiffness of the layers alone (axial E·b·δ per layer, bending n·E·b·δ³/12 of the shared w):
        (upper band, full CSR)."""
        le, m = self.le, self.m
        ke = np.zeros((2 * m, 2 * m))
        ei = self.n * self.E * self.layer_inertia
        kb = ei / le**3 * np.array([[12, 6 * le, -12, 6 * le], [6 * le, 4 * le**2, -6 * le, 2 * le**2],
                                    [-12, -6 * le, 12, -6 * le], [6 * le, 2 * le**2, -6 * le, 4 * le**2]])
        wt = [self.slot_w, self.slot_t, m + self.slot_w, m + self.slot_t]
        ke[np.ix_(wt, wt)] += kb
        ea = self.E * self.b * self.delta / le
        for slot in self.slot_u:
            ke[np.ix_([slot, m + slot], [slot, m + slot])] += ea * np.array([[1, -1], [-1, 1]])
        dofs = self.element_dofs()
        rows = np.repeat(dofs, 2 * m, axis=1).ravel()
        cols = np.tile(dofs, (1, 2 * m)).ravel()
        vals = np.broadcast_to(ke.ravel(), (self.elements, ke.size)).ravel()
        keep = (rows >= 0) & (cols >= 0)
        full = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(self.ndof, self.ndof))
        return self.to_band(full), full

    def to_band(self, matrix: sp.spmatrix) -> np.ndarray:
        """Upper banded storage ab[kd + i − j, j] = A[i, j] (i ≤ j) of a symmetric sparse matrix."""
        coo = sp.triu(matrix).tocoo()
        band = np.zeros((self.kd + 1, self.ndof))
        np.add.at(band, (self.kd + coo.row - coo.col, coo.col), coo.data)
        return band

    def interface_operator(self) -> tuple[sp.csr_matrix, np.ndarray, sp.csr_matrix]:
        """Slip operator B (g = B·u at every interface point, rows ordered (node, interface)), the
        integration weights c = b·l_e (b·l_e/2 at the ends; mm²) per row, and the sparse map P from the stick
        stiffness per point (N/mm³) to the upper band of Σ c·k·Bᵀ·B (flattened).

        The interface points are the nodes (two-point Gauss–Lobatto rule per element): with the interior
        Gauss points a stiff stick law shows spurious traction oscillations near the clamp that reach μp
        before the beam-theory traction does (Schellekens & de Borst 1993)."""
        n, nodes = self.n, self.elements + 1
        j = np.arange(nodes)[:, None]
        k = np.arange(n - 1)[None, :]
        shape = (nodes, n - 1)
        cols = [self.dof(j, self.slot_t), self.dof(j, self.slot_u[k + 1]), self.dof(j, self.slot_u[k])]
        cols = np.stack([np.broadcast_to(c, shape).ravel() for c in cols], axis=1)  # (rows, 3)
        vals = np.where(cols >= 0, np.array([self.delta, 1.0, -1.0])[None, :], 0.0)
        rows = cols.shape[0]
        r = np.repeat(np.arange(rows), 3)
        keep = cols.ravel() >= 0
        slip = sp.csr_matrix((vals.ravel()[keep], (r[keep], cols.ravel()[keep])), shape=(rows, self.ndof))
        tributary = np.full(nodes, self.le)
        tributary[[0, -1]] = self.le / 2
        weight = np.repeat(self.b * tributary, n - 1)
        ci, cj = cols[:, :, None], cols[:, None, :]
        pair = (ci >= 0) & (cj >= 0) & (ci <= cj)
        ci, cj = np.broadcast_to(ci, pair.shape)[pair], np.broadcast_to(cj, pair.shape)[pair]
        pv = (weight[:, None, None] * vals[:, :, None] * vals[:, None, :])[pair]
        pr = np.broadcast_to(np.arange(rows)[:, None, None], pair.shape)[pair]
        flat = (self.kd + ci - cj) * self.ndof + cj
        band_map = sp.csr_matrix((pv, (flat, pr)), shape=((self.kd + 1) * self.ndof, rows))
        return slip, weight, band_map

    # ---- loads --------------------------------------------------------------------------------------
    def load_vector(self, problem: Problem) -> np.ndarray:
        """Consistent nodal loads at load factor 1 (N, N·mm): tip force (fx shared equally by the layer ends,
        fy on the shared w), tip moment as the solid section's linear end stress σ = −M·y/(b·h³/12), and the
        distributed load (qy on w, qx shared equally by the layers)."""
        loads = problem.loads
        f = np.zeros(self.ndof)
        tip = self.elements
        fx, fy = loads.tip_force
        solid = self.b * self.h**3 / 12
        f[self.dof(tip, self.slot_u)] += fx / self.n - loads.tip_moment * self.layer_y * self.b * self.delta / solid
        f[self.dof(tip, self.slot_w)] += fy
        f[self.dof(tip, self.slot_t)] += loads.tip_moment * self.n * self.layer_inertia / solid
        if loads.has_distributed:
            qx_e, qy_h = self.distributed_moments(problem)
            dofs = self.element_dofs()
            wt = np.stack([dofs[:, self.slot_w], dofs[:, self.slot_t], dofs[:, self.m + self.slot_w],
                           dofs[:, self.m + self.slot_t]], axis=1)
            keep = wt >= 0
            np.add.at(f, wt[keep], qy_h[keep])
            for side, node_shift in ((0, 0), (1, 1)):
                ud = self.dof(np.arange(self.elements)[:, None] + node_shift, self.slot_u[None, :])
                share = np.broadcast_to(qx_e[:, side, None] / self.n, ud.shape)
                keep = ud >= 0
                np.add.at(f, ud[keep], share[keep])
        return f

    def distributed_moments(self, problem: Problem) -> tuple[np.ndarray, np.ndarray]:
        """Per element: ∫qx·(1 − t, t) ds (elements, 2) and ∫qy·H ds (elements, 4), by 4-point Gauss."""
        x, w = np.polynomial.legendre.leggauss(4)
        t = 0.5 * (x + 1)
        s = self.s[:-1, None] + t[None, :] * self.le
        qx, qy = problem.loads.distributed_at(s)
        hv = hermite(t, self.le)
        wj = 0.5 * w * self.le
        qx_e = np.stack([(qx * (1 - t) * wj).sum(1), (qx * t * wj).sum(1)], axis=1)
        qy_h = np.einsum("eg,ig,g->ei", qy, hv, wj)
        return qx_e, qy_h

    def distributed_axial(self, problem: Problem) -> np.ndarray:
        """Consistent nodal axial loads of qx/n on each layer, (n, nodes), N."""
        out = np.zeros((self.n, self.elements + 1))
        if problem.loads.has_distributed:
            qx_e, _ = self.distributed_moments(problem)
            out[:, :-1] += qx_e[:, 0] / self.n
            out[:, 1:] += qx_e[:, 1] / self.n
        return out
