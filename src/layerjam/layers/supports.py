"""Supports of the layer-wise model (docs/layers.md): where the mesh needs nodes, which dofs are held, the
constraint that removes the sheets' axial rigid-body modes, and the interface normal forces of loads passed in
through a surface.

Lengths in mm, forces in N, at load factor 1.
"""

from __future__ import annotations

import numpy as np

from ..problem import Constraint, Problem
from ..statics import statics

#: two positions closer than this (relative to the beam length) are one node
MERGE = 1e-9


def breakpoints(problem: Problem) -> tuple[float, ...]:
    """Arc lengths that must be nodes: the ends, every support, every point force, and mid-length when the
    rigid-mode constraint sits there."""
    beam = problem.beam
    points = [0.0, beam.length, *problem.support.ends(beam), *(p.at for p in problem.point_loads)]
    rigid = rigid_mode_constraint(problem)
    if rigid is not None:
        points.append(rigid.s)
    out: list[float] = []
    for s in sorted(points):
        if not out or s - out[-1] > MERGE * beam.length:
            out.append(s)
    return tuple(out)


def is_symmetric(problem: Problem) -> bool:
    """Whether supports and loads are mirror-symmetric about mid-length with no axial load: transverse point
    forces in mirrored pairs, and a distributed qy(s) = qy(L − s) with qx = 0 (checked on 201 stations)."""
    beam, loads = problem.beam, problem.loads
    length, tol = beam.length, MERGE * beam.length
    ends = problem.support.ends(beam)
    if problem.support.cantilevered or abs(ends[0] + ends[1] - length) > tol:
        return False
    points = [(p.at, *p.force) for p in problem.point_loads]
    for at, fx, fy in points:
        mirror = [q for q in points if abs(q[0] + at - length) <= tol and q[2] == fy]
        if fx != 0 or not mirror:
            return False
    if loads.has_distributed:
        s = np.linspace(0.0, length, 201)
        qx, qy = loads.distributed_at(s)
        if np.any(qx != 0) or not np.allclose(qy, qy[::-1], rtol=1e-12, atol=0.0):
            return False
    return True


def rigid_mode_constraint(problem: Problem) -> Constraint | None:
    """The constraint that removes the axial translations no support holds, or None if a support holds u.

    On two supports that hold only w, each sheet may translate along s wherever its interfaces slip (or μ = 0).
    For a mirror-symmetric problem every u_i is antisymmetric about mid-length, so u_i(L/2) = 0 for all sheets
    is exact and carries no force. Otherwise u is held at the first support (the pin of a simply supported beam,
    whose reaction is the axial load, zero without one): of every sheet if μ = 0 (the sheets do not touch
    tangentially, each floats on its own), else of the bottom sheet only, the global translation; holding more
    sheets there would force the interfaces' slip to zero at that point. The sheets' relative translations are then
    held by the interface points that stick (at equilibrium each interface has one: its friction forces must
    balance); `Solver.FLOATING_TANGENT` keeps Newton's matrix regular in iterations where none does.
    """
    support, beam = problem.support, problem.beam
    if any("u" in c.dofs for c in support.constraints(beam)):
        return None
    if is_symmetric(problem):
        return Constraint(beam.length / 2, ("u",), "all")
    return Constraint(support.ends(beam)[0], ("u",), "all" if beam.friction == 0 else "bottom")


def held(problem: Problem) -> tuple[Constraint, ...]:
    """Every constraint of the model: the support's own and the rigid-mode constraint."""
    rigid = rigid_mode_constraint(problem)
    return problem.support.constraints(problem.beam) + ((rigid,) if rigid is not None else ())


def pressing_forces(problem: Problem) -> list[tuple[float, float]]:
    """(s, f_y) of every transverse force that a surface passes into the stack at load factor 1: the point
    forces and, on rollers, the support reactions. Empty for `load_transfer = 'shared'`; clamps grip every
    sheet and pass nothing through a surface."""
    if problem.support.load_transfer != "surface":
        return []
    forces = [(p.at, p.force[1]) for p in problem.point_loads]
    if not problem.support.cantilevered and problem.support.statically_determinate:
        ends = np.asarray(problem.support.ends(problem.beam))
        forces += [(s, ry) for s, _, ry in statics(problem, ends).reactions]
    return forces


def transmitted(force: float, layers: int) -> np.ndarray:
    """Normal force (N, compressive, ≥ 0) that each interface j = 0 … n − 2 (0 at the bottom) passes on when a
    force f_y presses on a face of the stack and the sheets share the shear equally: a downward force presses
    the top face and interface j passes |f|·(j + 1)/n down (the j + 1 sheets below keep 1/n each); an upward
    one presses the bottom face and interface j passes |f|·(n − 1 − j)/n up."""
    j = np.arange(layers - 1)
    below = (j + 1) / layers
    return abs(force) * (below if force < 0 else 1 - below)


def on_rollers(support) -> bool:
    """Whether the support is two rollers that hold only the deflection (the stack slides over them)."""
    return not support.cantilevered and tuple(support.holds) == ("w",)
