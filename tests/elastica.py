"""The elastica of an extensible, shear-rigid cantilever under a dead tip force and tip moment, by scipy
solve_bvp: the independent reference of the large-geometry layer-wise model (tests only)."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_bvp


def elastica(length: float, bending: float, axial: float, force: tuple[float, float], moment: float = 0.0,
             nodes: int = 401, guess=None):
    """(s, θ, x, y, M) of the cantilever clamped at the origin along +x with bending stiffness EI (N·mm²), axial
    stiffness EA (N), dead tip force (N) and tip moment (N·mm, CCW): θ' = M/EI, r' = (1 + N/EA)·t,
    M' = (1 + N/EA)·(fx·sin θ − fy·cos θ) (dM/ds = Q), N = F·t; continued in `guess` (a previous answer)."""
    fx, fy = force
    s = np.linspace(0.0, length, nodes)

    def rhs(_, z):
        theta, m = z[0], z[1]
        stretch = 1 + (fx * np.cos(theta) + fy * np.sin(theta)) / axial
        return np.vstack([m / bending, stretch * (fx * np.sin(theta) - fy * np.cos(theta)),
                          stretch * np.cos(theta), stretch * np.sin(theta)])

    def bc(za, zb):
        return np.array([za[0], zb[1] - moment, za[2], za[3]])

    z0 = np.vstack([np.zeros_like(s), np.zeros_like(s), s, np.zeros_like(s)]) if guess is None else guess
    sol = solve_bvp(rhs, bc, s, z0, tol=1e-10, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(sol.message)
    z = sol.sol(s)
    return s, z[0], z[2], z[3], z[1], z


def continued(length, bending, axial, force, moment=0.0, stages=12):
    """The elastica at the full load, reached through `stages` proportional load levels (continuation)."""
    guess = None
    for a in np.linspace(0, 1, stages + 1)[1:]:
        out = elastica(length, bending, axial, (a * force[0], a * force[1]), a * moment, guess=guess)
        guess = out[-1]
    return out[:-1]
