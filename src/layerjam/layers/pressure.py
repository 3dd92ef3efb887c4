"""The curvature contact law in the small-geometry layer-wise model (`contact_pressure = "curvature"`): each load
step is solved with a fixed friction limit and re-solved with the limit μ·max(p_k, 0) of its own solution until
that limit moves by less than CAP_TOLERANCE·μp (a staggered fixed point; docs/large-deflections.md). p_k comes
from `ContactLaw.stack_pressure` with κ = w'' and the sheets' axial forces E·b·δ·u_i' at the nodes."""

from __future__ import annotations

import numpy as np

CAP_TOLERANCE = 1e-6  # relative to μp
CAP_PASSES = 40


def small_pressure(run, u: np.ndarray) -> np.ndarray:
    """p_k (MPa) at every interface point of the small-geometry `Solver` run (rows (node, interface))."""
    mesh = run.mesh
    nodes = np.arange(mesh.elements + 1)
    ue = np.append(u, 0.0)
    theta = ue[mesh.dof(nodes, mesh.slot_t)]
    layer_u = ue[mesh.dof(nodes[None, :], mesh.slot_u[:, None])]
    forces = mesh.E * mesh.b * mesh.delta * np.diff(layer_u, axis=1) / mesh.le
    nodal = np.empty((mesh.n, nodes.size))
    nodal[:, 0], nodal[:, -1] = forces[:, 0], forces[:, -1]
    nodal[:, 1:-1] = 0.5 * (forces[:, 1:] + forces[:, :-1])
    return run.law.stack_pressure(np.gradient(theta, mesh.s), nodal).T.ravel()


def contact_step(run, load_factor: float, start):
    """`run.step` at `load_factor` with the friction limit of the contact law `run.options.contact_pressure`
    at its fixed point; the converged state or None (the limit is then restored)."""
    if not run.law.curved:
        return run.step(load_factor, start)
    cap = run.mu_p
    for _ in range(CAP_PASSES):
        state = run.step(load_factor, start)
        if state is None:
            break
        new = run.law.friction * np.maximum(small_pressure(run, state[0]), 0.0)
        if np.max(np.abs(new - run.mu_p)) <= CAP_TOLERANCE * run.law.friction_limit():
            return state  # (solved with the limit it was checked against)
        run.mu_p, start = new, state[0]
    run.mu_p = cap
    return None
