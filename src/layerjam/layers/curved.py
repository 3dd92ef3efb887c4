"""An initially curved cantilever stack in large geometry (`beam.arc_radius` or `beam.initial_angle`,
docs/curved-stacks.md): the corotational stack of `large.LargeSolver` with a curved reference configuration.

Reference: the centre line leaves the clamp (the origin) with the tangent angle θ0(s) (s/R on an arc), the sheets at
their offsets y_i along its normal. The dofs are the rotation from the reference, ψ = θ − θ0, and the sheets'
axial displacements u_i, so that

    κ − κ0 = ψ',   ε_i = u_i',   g_k = u_{k+1} − u_k + δ·(θ − θ0) = u_{k+1} − u_k + δ·ψ

and the straight mesh's operators (bending n·E·b·δ³/12 on κ − κ0, the sheets' E·b·δ, the slip operator) hold
unchanged. Each sheet's reference length is the centre line's ds, not (R − y_i)·dφ: the thin-curved-beam reading
of the paper (r ≫ h: the straight section's shear stress, Eq. 3) and of the continuum model (its straight section
law on κ − κ0, θ = θ0 + ∫κ ds); what it drops is of relative size y_i/R in a sheet's strain (h/(2R) = 3 % on
examples/gripper_arc.toml at the outer sheets, antisymmetric over the height, so O((h/R)²) in the stack's bending
stiffness). The current shape: element chords l·(1 + ē)·(cos θ̄, sin θ̄) at the mid-element angle θ̄ = ψ̄ + θ̄0,
integrated from the clamp. The curvature contact law sees the current curvature κ = κ0 + ψ' (the sheets' axial
forces turn with the whole curve).
"""

from __future__ import annotations

import numpy as np

from ..problem import Problem
from ..result import Result
from .corotational import Mesh
from .large import LargeHistory, LargeSolver, _to_nodes

#: largest h/2·|κ0| (the relative strain the thin-curved-beam reading drops at the outer sheets) left unflagged
THIN_LIMIT = 0.1


class CurvedSolver(LargeSolver):
    """`LargeSolver` on the curved reference θ0(s) of `problem.beam`; x holds ψ = θ − θ0 and the sheets' u."""

    def make_mesh(self, problem: Problem, elements: int) -> Mesh:
        """The cantilever's mesh, and the reference angles on it: θ0 at the nodes, its element means (rad) and the
        initial curvature κ0 at the nodes (1/mm, element values averaged)."""
        mesh = super().make_mesh(problem, elements)
        self.theta0 = problem.beam.theta0(mesh.s)
        self.element_theta0 = 0.5 * (self.theta0[1:] + self.theta0[:-1])
        self.kappa0 = _to_nodes(np.diff(self.theta0) / mesh.le)
        return mesh

    def frame(self, x: np.ndarray, load_factor: float) -> tuple[np.ndarray, np.ndarray]:
        """(θ̄0 of each element, rad; the dead loads outboard of each element at `load_factor`, N)."""
        return self.element_theta0, load_factor * self.outboard

    def positions(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θ = θ0 + ψ, x, y) of the centre line at the nodes, clamp at the origin."""
        psi, px, py = super().positions(x)
        return psi + self.theta0, px, py

    def notes(self) -> list[str]:
        """A flag where the thin-curved-beam reading drops more than THIN_LIMIT of a sheet's strain (h/2 · |κ0|)."""
        ratio = 0.5 * self.mesh.h * float(np.max(np.abs(self.kappa0)))
        if ratio <= THIN_LIMIT:
            return []
        return [f"initial curvature: h/2 is {ratio:.3g} of the smallest initial radius; the sheets' reference lengths "
                "are taken along the centre line (a thin curved beam, docs/curved-stacks.md), which is off by about "
                "that fraction in the outer sheets' strains"]

    def pressure(self, x: np.ndarray) -> np.ndarray:
        """Interface pressure p_k at every interface point (rows (node, interface)), MPa, on κ = κ0 + ψ'."""
        kappa, forces = self.sections(x)
        return self.law.stack_pressure(kappa + self.kappa0, forces).T.ravel()


class CurvedHistory(LargeHistory):
    """`LargeHistory` of a `CurvedSolver`: the tip's displacements from its initial position."""

    def result(self, info: dict) -> Result:
        result = super().result(info)
        x, y = result.fields["x"], result.fields["y"]
        result.tip_dx, result.tip_dy = x[:, -1] - x[0, -1], y[:, -1] - y[0, -1]
        return result
