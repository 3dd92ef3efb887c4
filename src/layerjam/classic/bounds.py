"""The elastic line of a uniform straight beam on its support at load factor 1 for E·I = 1 and E·A = 1, from
`statics` and `kinematics` (shared by the classic and the sequential models), and the first-slip shear force.

Units: s, w in mm (per 1/(N·mm²) of compliance), θ in rad, N and Q in N, M in N·mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UnsupportedFeatureError
from ..kinematics import elastic_line, elastic_redundants
from ..problem import Problem
from ..statics import cumulative, statics


@dataclass(frozen=True)
class UnitLine:
    """Internal forces (N, Q, M at load factor 1, redundants included), rotation θ and deflection w of the beam
    with E·I = 1 N·mm², and axial displacement u with E·A = 1 N, along the stations s (mm)."""

    s: np.ndarray
    N: np.ndarray
    Q: np.ndarray
    M: np.ndarray
    theta: np.ndarray
    w: np.ndarray
    u: np.ndarray

    def positions(self, bending: float, axial: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(θ, x, y) of the centre line (small rotations) scaled by a bending compliance factor (1/(E·I) times the
        load factor) and an axial one (1/(E·A) times the load factor)."""
        return bending * self.theta, self.s + axial * self.u, bending * self.w


def stations(problem: Problem, count: int) -> np.ndarray:
    """`count` even stations on 0 … L plus the supports, the point loads and the output stations (mm)."""
    beam = problem.beam
    extra = [*problem.support.ends(beam), *(p.at for p in problem.point_loads), *problem.stations]
    s = np.union1d(np.linspace(0.0, beam.length, count), np.clip(extra, 0.0, beam.length))
    return s[np.concatenate(([True], np.diff(s) > 1e-9 * beam.length))]


def unit_line(problem: Problem, s: np.ndarray, model: str) -> UnitLine:
    """The unit elastic line of `problem` on stations s; UnsupportedFeatureError (naming `model`) for what a
    uniform straight beam theory cannot represent."""
    beam, support = problem.beam, problem.support
    if not beam.is_straight:
        raise UnsupportedFeatureError(model, "an initially curved beam", "give a straight beam")
    if support.load_transfer != "shared":
        raise UnsupportedFeatureError(model, "support.load_transfer = 'surface' (it has no single sheets)",
                                      "remove load_transfer, or use model 'layers'")
    forces = statics(problem, s)
    compliance = np.ones_like(s)
    n, q, m = forces.combined(elastic_redundants(forces, compliance, support, beam))
    theta, w = elastic_line(s, m * compliance, support, beam)  # κ = M/(E·I), Eq. 19 in small rotations
    held = support.ends(beam)[0]  # the axial load goes to the first support (statics)
    u = cumulative(n, s)
    return UnitLine(s, n, q, m, theta, w, u - np.interp(held, s, u))


def first_slip_shear(law) -> float:
    """|Q| at which the first interface slips (N): Q_slip (Eq. 5) for even n, whose mid-height is an interface;
    for odd n the interfaces nearest mid-height are at y = ±δ/2, where the parabola τ = (3Q/2bh)(1 − 4y²/h²)
    (Eq. 3) is (3Q/2bh)(1 − 1/n²), so Q_first = Q_slip/(1 − 1/n²)."""
    n = law.layers
    return law.q_slip if n % 2 == 0 else law.q_slip / (1 - 1 / n**2)
