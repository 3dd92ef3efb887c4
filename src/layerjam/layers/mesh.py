"""Finite-element discretisation of a stack of n Euler–Bernoulli layers sharing one deflection w(s).

Nodes at every breakpoint (beam ends, supports, point forces; `supports.breakpoints`) and, between two
breakpoints, equal elements of about L/`elements` (mm). Hermite cubics for w (dofs w, θ = w' at each node),
linear elements for each layer's centroid axial displacement u_i (mm). Layer i (0 at the bottom) has its centroid
at y_i = −h/2 + (i + ½)δ. Interface k (between layers k and k+1, at y = −h/2 + (k + 1)δ) slips by

    g_k = u_{k+1} − u_k + δ·w'   (the rotation terms ±δ/2·w' of the two contact faces)

and carries the shear traction τ_k = k_t·(g_k − g_p) (MPa), integrated at the nodes. The layer on top
of the interface is pushed by −τ_k·b per unit length, the one below by +τ_k·b.

Every dof is numbered node by node, [w, θ, u_0 … u_{n−1}] within a node; the dofs held by the supports
(`supports.held`) are condensed out (homogeneous constraints: their rows and columns are dropped, as scikit-fem's
`condense`), which keeps the half-bandwidth at n + 3. All matrices are assembled in the upper banded storage of
`scipy.linalg.cholesky_banded`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from ..problem import Problem
from .supports import MERGE, breakpoints, held


def dot(a: np.ndarray, b: np.ndarray) -> float:
    """a·b without BLAS: OpenBLAS threads its level-1 kernels, which is up to a hundred times slower on a busy
    multi-core machine than this single pass."""
    return float(np.einsum("i,i", a, b))


def norm(a: np.ndarray) -> float:
    return dot(a, a) ** 0.5


def hermite(t: np.ndarray, le) -> np.ndarray:
    """Hermite shape functions of (w_a, θ_a, w_b, θ_b) at t = (s − s_a)/l_e: shape (4, len(t)), or
    (elements, 4, len(t)) for element lengths `le` of shape (elements, 1)."""
    t = np.asarray(t, dtype=float)
    return np.stack(np.broadcast_arrays(1 - 3 * t**2 + 2 * t**3, le * (t - 2 * t**2 + t**3), 3 * t**2 - 2 * t**3,
                                        le * (t**3 - t**2)), axis=-2)


class BandMap:
    """The linear map from a stiffness per interface point (N/mm³) to the flattened upper band (half-bandwidth
    `kd`) of Σ c·k·Bᵀ·B, for slip rows with dofs `cols` (rows, k; −1 = held) and coefficients `vals`, weights c
    (`band_map @ k`, as a sparse matrix would be applied; a weighted bincount, cheap to build)."""

    def __init__(self, cols: np.ndarray, vals: np.ndarray, weight: np.ndarray, kd: int, ndof: int):
        ci, cj = cols.T[:, None, :], cols.T[None, :, :]  # (a, b, row): numpy's loops run along the rows
        pair = ((ci >= 0) & (cj >= 0) & (ci <= cj)).transpose(2, 0, 1)
        point, a, b = np.nonzero(pair)  # the pairs (a, b) of each row's dofs, row by row
        ci, cj = cols[point, a], cols[point, b]
        self.coefficient = weight[point] * vals[point, a] * vals[point, b]
        self.point = point
        self.flat = (kd + ci - cj) * ndof + cj
        self.size = (kd + 1) * ndof

    def __matmul__(self, stiffness: np.ndarray) -> np.ndarray:
        return np.bincount(self.flat, self.coefficient * stiffness[self.point], minlength=self.size)


def interface_matrices(columns, delta: float, weight: np.ndarray, kd: int, ndof: int):
    """(slip operator B, weights c per point, `BandMap` P) of interfaces whose slip at node j of interface k is
    δ·θ + u_{k+1} − u_k, from the dofs `columns` = [θ (nodes, 1), u_{k+1} (nodes, n − 1), u_k (nodes, n − 1)]
    (−1 = held; rows ordered (node, interface)) and the integration weight per node `weight` (mm²)."""
    shape = np.broadcast_shapes(*(np.shape(c) for c in columns))
    cols = np.stack([np.broadcast_to(c, shape).ravel() for c in columns], axis=1)  # (rows, 3)
    vals = np.where(cols >= 0, np.array([delta, 1.0, -1.0])[None, :], 0.0)
    rows = cols.shape[0]
    r = np.repeat(np.arange(rows), 3)
    keep = cols.ravel() >= 0
    slip = sp.csr_matrix((vals.ravel()[keep], (r[keep], cols.ravel()[keep])), shape=(rows, ndof))
    weights = np.repeat(weight, shape[1])
    return slip, weights, BandMap(cols, vals, weights, kd, ndof)


class Mesh:
    """Mesh of about `elements` elements on `problem.beam` with nodes at its breakpoints, and its dof numbering
    with the supports' dofs condensed out."""

    def __init__(self, problem: Problem, elements: int):
        beam = problem.beam
        self.n = n = beam.layers
        self.length = beam.length
        self.s, self.le = nodes(beam.length, breakpoints(problem), elements)
        self.elements = len(self.le)
        self.b, self.h, self.delta, self.E = beam.width, beam.height, beam.layer_thickness, beam.youngs_modulus
        self.layer_y = -self.h / 2 + (np.arange(n) + 0.5) * self.delta
        self.interface_y = -self.h / 2 + np.arange(1, n) * self.delta
        self.m = n + 2  # dofs per node
        self.slot_w, self.slot_t, self.slot_u = 0, 1, np.arange(2, n + 2)
        self.ndof_full = (self.elements + 1) * self.m
        self.fixed = self.held_dofs(problem)
        keep = np.ones(self.ndof_full, dtype=bool)
        keep[self.fixed] = False
        self.index = np.where(keep, np.cumsum(keep) - 1, -1)  # full dof → condensed dof, −1 where held
        self.ndof = int(keep.sum())
        self.kd = self.m + 1  # half-bandwidth: w at one node couples with θ at the next
        self.layer_inertia = self.b * self.delta**3 / 12
        trib = np.zeros(self.elements + 1)
        trib[:-1] += self.le / 2
        trib[1:] += self.le / 2
        self.tributary = trib  # length of s that each node's interface point stands for, mm

    def node_at(self, s: float) -> int:
        """Index of the node at arc length s (mm); s must be a breakpoint."""
        j = int(np.argmin(np.abs(self.s - s)))
        if abs(self.s[j] - s) > 1e-9 * self.length:
            raise InputError("layers mesh", f"has no node at s = {s:g} mm")
        return j

    def held_dofs(self, problem: Problem) -> np.ndarray:
        """Full dof numbers held by the supports and the rigid-mode constraint (`supports.held`)."""
        slots = {"w": [self.slot_w], "theta": [self.slot_t]}
        out = []
        for c in held(problem):
            node = self.node_at(c.s)
            for name in c.dofs:
                chosen = slots.get(name, list(self.slot_u if c.sheets == "all" else self.slot_u[:1]))
                out += [node * self.m + slot for slot in chosen]
        return np.unique(np.asarray(out, dtype=int))

    def full_dof(self, node, slot):
        """Full (uncondensed) dof number of `slot` at `node` (arrays broadcast)."""
        return np.asarray(node) * self.m + np.asarray(slot)

    def dof(self, node, slot):
        """Condensed dof number of `slot` at `node` (arrays broadcast); −1 where a support holds it."""
        return self.index[self.full_dof(node, slot)]

    def expand(self, u: np.ndarray) -> np.ndarray:
        """The full dof vector of condensed displacements u (0 at the held dofs)."""
        full = np.zeros(self.ndof_full)
        full[self.index >= 0] = u
        return full

    # ---- element matrices ---------------------------------------------------------------------------
    def element_dofs(self) -> np.ndarray:
        """(elements, 2m) global dofs of each element: node a then node b, each in slot order."""
        e = np.arange(self.elements)[:, None]
        slots = np.arange(self.m)[None, :]
        return np.hstack([self.dof(e, slots), self.dof(e + 1, slots)])

    def bending_matrices(self, chord: bool = True) -> np.ndarray:
        """(elements, 4, 4) stiffness of the shared w on the element dofs (w_a, θ_a, w_b, θ_b): the layers' own
        bending n·E·b·δ³/12 (Hermite cubic), plus (`chord`) the stack's share of the chord mode
        (`chord_vectors`)."""
        le = self.le[:, None, None]
        ei = self.n * self.E * self.layer_inertia
        one, two = np.ones_like(le), le
        own = ei / le**3 * np.block([[12 * one, 6 * two, -12 * one, 6 * two],
                                     [6 * two, 4 * two**2, -6 * two, 2 * two**2],
                                     [-12 * one, -6 * two, 12 * one, -6 * two],
                                     [6 * two, 2 * two**2, -6 * two, 4 * two**2]])
        if not chord:
            return own
        v = self.chord_vectors()
        return own + 12 * self.stack_inertia_e / le**3 * v[:, :, None] * v[:, None, :]

    def chord_dofs(self) -> np.ndarray:
        """(elements, 4) condensed dofs (w_a, θ_a, w_b, θ_b) of each element, −1 where held."""
        e = np.arange(self.elements)
        return np.stack([self.dof(e, self.slot_w), self.dof(e, self.slot_t), self.dof(e + 1, self.slot_w),
                         self.dof(e + 1, self.slot_t)], axis=1)

    def chord_operator(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """(V, C): V (elements × dofs) maps u to each element's v·w_e (`chord_vectors`), C = 12·E·Σb·δ·y_i²/l_e³
        (N/mm), so that the stack's share of the chord mode is Vᵀ·C·V (condensed dofs)."""
        cols = self.chord_dofs()
        rows = np.repeat(np.arange(self.elements)[:, None], 4, axis=1)
        keep = cols >= 0
        op = sp.csr_matrix((self.chord_vectors()[keep], (rows[keep], cols[keep])), shape=(self.elements, self.ndof))
        return op, 12 * self.stack_inertia_e / self.le**3

    def chord_band(self, stiffness: np.ndarray) -> np.ndarray:
        """Upper band (`to_band`) of Vᵀ·C·V, the stack's share of the chord mode, for C = `stiffness` per element
        (N/mm, `chord_operator`): C·v_a·v_b of each element at the pairs of its dofs, assembled without a sparse
        matrix."""
        dofs, v = self.chord_dofs(), self.chord_vectors()
        a, b = dofs[:, :, None], dofs[:, None, :]
        pair = np.broadcast_to((a >= 0) & (b >= 0) & (a <= b), (self.elements, 4, 4))
        a, b = np.broadcast_to(a, pair.shape)[pair], np.broadcast_to(b, pair.shape)[pair]
        values = (stiffness[:, None, None] * v[:, :, None] * v[:, None, :])[pair]
        return np.bincount((self.kd + a - b) * self.ndof + b, values,
                           minlength=(self.kd + 1) * self.ndof).reshape(self.kd + 1, self.ndof)

    @property
    def stack_inertia_e(self) -> float:
        """E·Σ b·δ·y_i² (N·mm²): the stack's bending stiffness beyond the sheets' own, E·b·(h³ − n·δ³)/12."""
        return self.E * self.b * self.delta * float(np.sum(self.layer_y**2))

    def chord_vectors(self) -> np.ndarray:
        """(elements, 4) v with v·(w_a, θ_a, w_b, θ_b) = −(2·l_e/3)·β, β the chord mode of the element: w′ =
        θ_a·(1 − t) + θ_b·t + 4·β·t·(1 − t), β = (3/(2·l_e))·(w_b − w_a − l_e·(θ_a + θ_b)/2).

        The chord-free interpolation: the slip g_k of every interface is linear inside an element (between the
        nodal values the interface rule sees), so each sheet's axial displacement is linear plus the bubble
        −y_i·4·β·t·(1 − t) slaved to w. Its axial energy ½·E·Σ b·δ·y_i²·(16/(3·l_e))·β² is the stack's share of
        the chord mode, 12·E·Σ b·δ·y_i²/l_e³·(v·w_e)²/2: a jammed stack is the monolithic Hermite beam of
        E·b·h³/12 (docs/layers.md, "The chord mode")."""
        le = self.le
        return np.stack([np.ones_like(le), le / 2, -np.ones_like(le), le / 2], axis=1)

    def bulk_matrix(self, chord: bool = True) -> tuple[np.ndarray, sp.csr_matrix]:
        """Stiffness of the layers alone (axial E·b·δ per layer, bending n·E·b·δ³/12 of the shared w and, with
        `chord`, the stack's share of the chord mode): (upper band, full CSR), condensed. Only the nonzero entries
        are assembled: 16 of the shared bending and 4 per sheet of its bar, per element."""
        n = self.n
        e = np.arange(self.elements)
        wt = np.stack([self.dof(e, self.slot_w), self.dof(e, self.slot_t), self.dof(e + 1, self.slot_w),
                       self.dof(e + 1, self.slot_t)], axis=1)  # (elements, 4)
        bars = np.stack([self.dof(e[:, None], self.slot_u[None, :]), self.dof(e[:, None] + 1, self.slot_u[None, :])],
                        axis=2)  # (elements, n, 2)
        ea = self.E * self.b * self.delta / self.le
        bar = ea[:, None, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]])  # (elements, 1, 2, 2)
        rows = np.concatenate([np.repeat(wt, 4, axis=1).ravel(), np.repeat(bars, 2, axis=2).ravel()])
        cols = np.concatenate([np.tile(wt, (1, 4)).ravel(), np.tile(bars, (1, 1, 2)).ravel()])
        vals = np.concatenate([self.bending_matrices(chord).ravel(),
                               np.broadcast_to(bar, (self.elements, n, 2, 2)).ravel()])
        keep = (rows >= 0) & (cols >= 0)
        full = sp.csr_matrix((vals[keep], (rows[keep], cols[keep])), shape=(self.ndof, self.ndof))
        return self.to_band(full), full

    def to_band(self, matrix: sp.spmatrix) -> np.ndarray:
        """Upper banded storage ab[kd + i − j, j] = A[i, j] (i ≤ j) of a symmetric sparse matrix."""
        coo = matrix.tocoo()
        upper = coo.row <= coo.col
        flat = (self.kd + coo.row[upper] - coo.col[upper]) * self.ndof + coo.col[upper]
        return np.bincount(flat, coo.data[upper], minlength=(self.kd + 1) * self.ndof).reshape(self.kd + 1, self.ndof)

    def interface_operator(self) -> tuple[sp.csr_matrix, np.ndarray, BandMap]:
        """Slip operator B (g = B·u at every interface point, rows ordered (node, interface)), the
        integration weights c = b·(tributary length of the node) per row (mm²), and the map P (`BandMap`) from the
        stick stiffness per point (N/mm³) to the upper band of Σ c·k·Bᵀ·B (flattened).

        The interface points are the nodes (two-point Gauss–Lobatto rule per element): with the interior
        Gauss points a stiff stick law shows spurious traction oscillations near the clamp that reach μp
        before the beam-theory traction does (Schellekens & de Borst 1993)."""
        j = np.arange(self.elements + 1)[:, None]
        k = np.arange(self.n - 1)[None, :]
        columns = [self.dof(j, self.slot_t), self.dof(j, self.slot_u[k + 1]), self.dof(j, self.slot_u[k])]
        return interface_matrices(columns, self.delta, self.b * self.tributary, self.kd, self.ndof)

    # ---- loads --------------------------------------------------------------------------------------
    def load_vector(self, problem: Problem) -> np.ndarray:
        """Consistent nodal loads at load factor 1 (N, N·mm): point forces at their nodes (fx shared equally by
        the layers, fy on the shared w), a cantilever's tip moment as the solid section's linear end stress
        σ = −M·y/(b·h³/12), and the distributed load (qy on w, qx shared equally by the layers)."""
        loads = problem.loads
        f = np.zeros(self.ndof)
        solid = self.b * self.h**3 / 12
        for point in problem.point_loads:
            node = self.node_at(point.at)
            fx, fy = point.force
            self._add(f, self.dof(node, self.slot_u), fx / self.n)
            self._add(f, self.dof(node, self.slot_w), fy)
        if loads.tip_moment:
            tip = self.elements
            self._add(f, self.dof(tip, self.slot_u), -loads.tip_moment * self.layer_y * self.b * self.delta / solid)
            self._add(f, self.dof(tip, self.slot_t), loads.tip_moment * self.n * self.layer_inertia / solid)
        if loads.has_distributed:
            qx_e, qy_h = self.distributed_moments(problem)
            dofs = self.element_dofs()
            wt = np.stack([dofs[:, self.slot_w], dofs[:, self.slot_t], dofs[:, self.m + self.slot_w],
                           dofs[:, self.m + self.slot_t]], axis=1)
            self._add(f, wt, qy_h)
            for side, node_shift in ((0, 0), (1, 1)):
                ud = self.dof(np.arange(self.elements)[:, None] + node_shift, self.slot_u[None, :])
                self._add(f, ud, np.broadcast_to(qx_e[:, side, None] / self.n, ud.shape))
        return f

    @staticmethod
    def _add(f: np.ndarray, dofs, values) -> None:
        """f[dofs] += values where the dof is free (a held dof takes its load as a reaction)."""
        dofs = np.asarray(dofs)
        values = np.broadcast_to(values, dofs.shape)
        keep = dofs >= 0
        np.add.at(f, dofs[keep], values[keep])

    def distributed_moments(self, problem: Problem) -> tuple[np.ndarray, np.ndarray]:
        """Per element: ∫qx·(1 − t, t) ds (elements, 2) and ∫qy·H ds (elements, 4), by 4-point Gauss."""
        x, w = np.polynomial.legendre.leggauss(4)
        t = 0.5 * (x + 1)
        le = self.le[:, None]
        s = self.s[:-1, None] + t[None, :] * le
        qx, qy = problem.loads.distributed_at(s)
        hv = hermite(t, le)  # (elements, 4, gauss)
        wj = 0.5 * w * le
        qx_e = np.stack([(qx * (1 - t) * wj).sum(1), (qx * t * wj).sum(1)], axis=1)
        qy_h = np.einsum("eg,eig,eg->ei", qy, hv, wj)
        return qx_e, qy_h


def shear_span(problem: Problem) -> float:
    """The lever arm a of `mesh_error` (mm): the shortest distance between two consecutive supports or point forces,
    or the beam length if there is one of them only (a cantilever's clamp); half of it between two clamps (support
    `clamped`), whose span deflects 4 times less than a simply supported one under the same shear."""
    points = sorted({*problem.support.ends(problem.beam), *(p.at for p in problem.point_loads)})
    gaps = np.diff(points)
    gaps = gaps[gaps > MERGE * problem.beam.length]
    arm = float(gaps.min()) if gaps.size else problem.beam.length
    return arm / 2 if "theta" in problem.support.holds and not problem.support.cantilevered else arm


def mesh_error(element: float, arm: float) -> float:
    """Bound of the relative deflection error of elements of `element` mm over a shear span `arm` (mm):
    (l_e/(2a))². A jammed stack has none (`Mesh.chord_vectors`: it is the monolithic Hermite beam); where
    interfaces slip, the slip that the element keeps linear stiffens the sheets' chord mode, whose share of their
    compliance is (l_e/(2a))², by (1 − 1/n²) of it (docs/layers.md, "Mesh convergence")."""
    return (element / (2 * arm)) ** 2


def automatic_elements(problem: Problem, error: float, least: int) -> int:
    """The element count (at least `least`) whose `mesh_error` is at most `error`."""
    element = 2 * shear_span(problem) * error**0.5
    return max(least, int(np.ceil(problem.beam.length / element)))


def nodes(length: float, breaks: tuple[float, ...], elements: int) -> tuple[np.ndarray, np.ndarray]:
    """Node positions (mm) and element lengths (mm): `elements` elements in all (at least one per piece), each
    piece between two breakpoints divided equally into its share of about length/`elements` (largest
    remainders)."""
    pieces = np.diff(breaks)
    share = pieces * elements / length
    count = np.maximum(np.floor(share), 1).astype(int)
    short = elements - count.sum()
    if short > 0:
        count[np.argsort(count - share, kind="stable")[:short]] += 1
    parts = [np.linspace(a, b, c + 1)[:-1] for a, b, c in zip(breaks[:-1], breaks[1:], count, strict=True)]
    return np.append(np.concatenate(parts), length), np.repeat(pieces / count, count)
