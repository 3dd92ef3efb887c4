"""The curvature contact law in the small-geometry layer-wise model (`contact_pressure = "curvature"`): the
friction capacity of every interface point uses p_k in place of p in `Solver.capacity`, re-evaluated from every
Newton iterate of a step (explicit in the return mapping, as in the large model) until it moves by less than
CAP_TOLERANCE·μp (docs/large-deflections.md). A step starts from p_k extrapolated from the last two steps.
p_k comes from `ContactLaw.stack_pressure` with κ = w'' and the sheets' axial forces E·b·δ·u_i' at the nodes;
where p_k ≤ 0 the sheets would separate: p_k is taken as 0 there and the result is flagged."""

from __future__ import annotations

import numpy as np

from ..contact import ContactLaw

CAP_TOLERANCE = 1e-6  # relative to μp


class Contact:
    """Contact state of a small-geometry run: the law, the pressure p_k (MPa, scalar p or one per interface
    point) that `Solver.capacity` uses, the converged (load factor, p_k) of the last two steps, the first
    separation met."""

    def __init__(self, problem, options):
        self.law = ContactLaw.of(problem, options.contact_pressure)
        self.pk = problem.pressure
        self.raw = None  # p_k before the cut at 0 of the last update
        self.steps: list[tuple[float, np.ndarray]] = []
        self.separated = None

    def predict(self, load_factor: float) -> None:
        """p_k at `load_factor` by linear extrapolation of the last two steps when the load keeps its sense."""
        if len(self.steps) == 2:
            (a, pa), (b, pb) = self.steps
            if (load_factor - b) * (b - a) > 0:
                self.pk = np.maximum(pb + (load_factor - b) / (b - a) * (pb - pa), 0.0)

    def update(self, run, u: np.ndarray, load_factor: float) -> bool:
        """Set p_k and the run's capacity from displacement u; whether the capacity moved by more than
        CAP_TOLERANCE·μp (False, and nothing changes, for the vacuum law)."""
        if not self.law.curved:
            return False
        self.raw = small_pressure(run, u)
        pk = np.maximum(self.raw, 0.0)
        cap = run.mu * (pk + abs(load_factor) * run.contact[1 if load_factor >= 0 else -1] / run.weight)
        if np.max(np.abs(cap - run.cap)) <= CAP_TOLERANCE * self.law.friction_limit():
            return False  # keep the capacity u was solved with
        self.pk, run.cap = pk, cap
        return True

    def accept(self, load_factor: float) -> None:
        """Record the converged p_k of the step at `load_factor` (and the first separation)."""
        if not self.law.curved:
            return
        self.steps = [*self.steps[-1:], (load_factor, self.pk)]
        if self.separated is None and self.raw is not None and np.any(self.raw <= 0):
            self.separated = (load_factor, int(np.flatnonzero(self.raw <= 0)[0]), int(np.sum(self.raw <= 0)))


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
