"""Internal forces of a straight beam on any support in small geometry (forces on the initial shape, Eq. 1–2).

With the project's convention (MODEL-NOTES): N = F_out·t, Q = −F_out·n and M the counter-clockwise moment
about s of everything outboard of s (loads and support reactions beyond s), so that dM/ds = Q. On the straight
beam t = x̂ and n = ŷ: N = F_out,x, Q = −F_out,y, M(s) = Σ_outboard (x_i − s)·F_y,i.

The cantilever, three- and four-point bending and the simply supported beam are statically determinate; the
beam clamped at both supports has two redundants, the support moments. `statics` returns the determinate
part (for `clamped`, that of the simply supported beam of the same span) and a basis of the redundants: the
internal forces are N + Σ r_k·N_k, Q + Σ r_k·Q_k, M + Σ r_k·M_k, and a model finds r from its compatibility
conditions (clamped: the rotation and the deflection of the right support relative to the left one vanish).
A point force at s_i counts as outboard for s < s_i: at s_i itself Q takes the value just beyond it.
Units: s in mm, N and Q in N, M in N·mm, all at load factor 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import UnsupportedFeatureError
from .forces import outboard
from .problem import Cantilever, Clamped, Problem


@dataclass(frozen=True)
class Statics:
    """N, Q, M (load factor 1) along `s`, the redundant basis `redundants` [(N_k, Q_k, M_k), …] and the support
    reactions (s, Rx, Ry) of the determinate part (N)."""

    s: np.ndarray
    N: np.ndarray
    Q: np.ndarray
    M: np.ndarray
    redundants: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...] = ()
    reactions: tuple[tuple[float, float, float], ...] = ()

    def combined(self, r=()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(N, Q, M) with redundants r (N·mm for the clamped support moments)."""
        n, q, m = self.N.copy(), self.Q.copy(), self.M.copy()
        for value, (nk, qk, mk) in zip(r, self.redundants, strict=True):
            n += value * nk
            q += value * qk
            m += value * mk
        return n, q, m


def statics(problem: Problem, s: np.ndarray) -> Statics:
    """Small-geometry internal forces of `problem` (a straight beam) on the stations `s` (mm, increasing)."""
    beam, loads, support = problem.beam, problem.loads, problem.support
    if not beam.is_straight and not isinstance(support, Cantilever):
        raise UnsupportedFeatureError("statics", "an initially curved beam on two supports", "give a straight beam")
    s = np.asarray(s, dtype=float)
    points = [(p.at, *p.force) for p in problem.point_loads]
    q = loads.distributed_at(s) if loads.has_distributed else None
    reactions: list[tuple[float, float, float]] = []
    if not isinstance(support, Cantilever):
        a, b = support.ends(beam)
        fx, fy, moment_a = _resultant(points, q, s, a)
        if fx and isinstance(support, Clamped):
            raise UnsupportedFeatureError("statics", "axial loads on a beam clamped at both supports",
                                          "give transverse loads only")
        # moments about a: R_b·(b − a) + Σ (x_i − a)·F_y,i = 0; the axial load goes to the left support
        r_b = -moment_a / (b - a)
        reactions = [(a, -fx, -fy - r_b), (b, 0.0, r_b)]
    n, shear, m = _outboard_forces(s, points + reactions, q, beam.length)
    if isinstance(support, Cantilever):
        m = m + loads.tip_moment
    basis: tuple = ()
    if isinstance(support, Clamped):
        a, b = support.ends(beam)
        inside = (s >= a) & (s <= b)
        span = b - a
        zero = np.zeros_like(s)
        basis = ((zero, np.where(inside, -1 / span, 0.0), np.where(inside, (b - s) / span, 0.0)),  # M(a) = 1
                 (zero, np.where(inside, 1 / span, 0.0), np.where(inside, (s - a) / span, 0.0)))  # M(b) = 1
    return Statics(s, n, shear, m, basis, tuple(reactions))


def _resultant(points, q, s, about):
    """Total x and y force and the moment about s = `about` of the applied loads."""
    fx = sum(p[1] for p in points)
    fy = sum(p[2] for p in points)
    moment = sum((p[0] - about) * p[2] for p in points)
    if q is not None:
        fx += float(np.trapezoid(q[0], s))
        fy += float(np.trapezoid(q[1], s))
        moment += float(np.trapezoid((s - about) * q[1], s))
    return fx, fy, moment


def _outboard_forces(s, forces, q, length):
    """N, Q, M of the forces [(at, fx, fy)] and the distributed load outboard of each s."""
    n = np.zeros_like(s)
    shear = np.zeros_like(s)
    m = np.zeros_like(s)
    for at, fx, fy in forces:
        beyond = at > s + 1e-9 * length if at < length else s < at + 1e-12 * length
        n += np.where(beyond, fx, 0.0)
        shear -= np.where(beyond, fy, 0.0)  # Eq. 2: Q = −F_out·n
        m += np.where(beyond, (at - s) * fy, 0.0)
    if q is not None:
        qx, qy = q
        n += outboard(qx, s)
        shear -= outboard(qy, s)
        m += outboard(s * qy, s) - s * outboard(qy, s)
    return n, shear, m
