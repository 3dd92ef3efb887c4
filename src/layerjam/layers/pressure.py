"""The curvature contact law in the small-geometry layer-wise model (`contact_pressure = "curvature"`): each load
step is solved with a fixed friction capacity and re-solved with the capacity of its own solution, p_k in place
of p in `Solver.capacity`, until that capacity moves by less than CAP_TOLERANCE·μp (a staggered fixed point;
docs/large-deflections.md). The first pass of a step starts from p_k extrapolated from the last two steps.
p_k comes from `ContactLaw.stack_pressure` with κ = w'' and the sheets' axial forces E·b·δ·u_i' at the nodes;
where p_k ≤ 0 the sheets would separate: p_k is taken as 0 there and the result is flagged."""

from __future__ import annotations

import numpy as np

from ..contact import ContactLaw

CAP_TOLERANCE = 1e-6  # relative to μp
CAP_PASSES = 40


class Contact:
    """Contact state of a small-geometry run: the law, the pressure p_k (MPa, scalar p or one per interface
    point) that `Solver.capacity` uses, the converged (load factor, p_k) of the last two steps, the first
    separation met."""

    def __init__(self, problem, options):
        self.law = ContactLaw.of(problem, options.contact_pressure)
        self.pk = problem.pressure
        self.steps: list[tuple[float, np.ndarray]] = []
        self.separated = None

    def predict(self, load_factor: float) -> None:
        """p_k at `load_factor` by linear extrapolation of the last two steps when the load keeps its sense."""
        if len(self.steps) == 2:
            (a, pa), (b, pb) = self.steps
            if (load_factor - b) * (b - a) > 0:
                self.pk = np.maximum(pb + (load_factor - b) / (b - a) * (pb - pa), 0.0)


def small_pressure(run, u: np.ndarray) -> np.ndarray:
    """p_k (MPa) at every interface point of the small-geometry `Solver` run (rows (node, interface))."""
    mesh = run.mesh
    nodes = np.arange(mesh.elements + 1)
    ue = mesh.expand(u)
    theta = ue[mesh.full_dof(nodes, mesh.slot_t)]
    layer_u = ue[mesh.full_dof(nodes[None, :], mesh.slot_u[:, None])]
    forces = mesh.E * mesh.b * mesh.delta * np.diff(layer_u, axis=1) / mesh.le
    nodal = np.empty((mesh.n, nodes.size))
    nodal[:, 0], nodal[:, -1] = forces[:, 0], forces[:, -1]
    nodal[:, 1:-1] = 0.5 * (forces[:, 1:] + forces[:, :-1])
    return run.contact_state.law.stack_pressure(np.gradient(theta, mesh.s), nodal).T.ravel()


def contact_step(run, load_factor: float, start):
    """`run.step` at `load_factor` with the friction capacity of the contact law at its fixed point; the
    converged state or None (p_k is then restored)."""
    contact = run.contact_state
    if not contact.law.curved:
        return run.step(load_factor, start)
    kept = contact.pk
    contact.predict(load_factor)
    for _ in range(CAP_PASSES):
        state = run.step(load_factor, start)
        if state is None:
            break
        used = run.cap
        pk = small_pressure(run, state[0])
        contact.pk = np.maximum(pk, 0.0)
        if np.any(pk <= 0) and contact.separated is None:
            contact.separated = (load_factor, int(np.flatnonzero(pk <= 0)[0]), int(np.sum(pk <= 0)))
        if np.max(np.abs(run.capacity(load_factor) - used)) <= CAP_TOLERANCE * contact.law.friction_limit():
            contact.steps = [*contact.steps[-1:], (load_factor, contact.pk)]
            return state  # solved with the capacity `used`, which run.cap still holds
        start = state[0]
    contact.pk = kept
    return None


def separation_flags(run, result):
    """`result` with a flag where p_k ≤ 0 was met (interface, s, load), if it was."""
    if run.contact_state.separated is not None:
        load_factor, point, count = run.contact_state.separated
        mesh = run.mesh
        node, k = divmod(point, mesh.n - 1)
        load = load_factor * float(np.hypot(*run.problem.total_load))
        result.flags.append(f"contact pressure p_k ≤ 0 (the sheets would separate; friction limit set to 0) first "
                            f"at interface {k} (y = {mesh.interface_y[k]:.4g} mm), s = {mesh.s[node]:.4g} mm, load "
                            f"{load:.4g} N (load factor {load_factor:.4g}); {count} points then")
    return result
