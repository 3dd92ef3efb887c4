"""Internal forces of a beam (Eq. 1–2), and the trapezoidal integrals along s (any increasing s; a doubled
section, ds = 0, is allowed).

With the project's convention (MODEL-NOTES): N = F_out·t (tension positive), Q = −F_out·n and M the
counter-clockwise moment about s of everything outboard of s (loads and support reactions beyond s), so that
dM/ds = Q, with t = (cos θ, sin θ) and n = (−sin θ, cos θ). Units: s in mm, N and Q in N, M in N·mm.

- `internal_forces`: a cantilevered centre line (clamp at s = 0 at the origin, free tip) under dead
  (fixed-direction) loads on any shape (θ, x, y): the resultant F_out of all loads outboard of s. For a straight
  cantilever with a downward tip force F: Q = +F, M = −F(L − s).
- `statics`: a straight beam on any support in small geometry (forces on the initial shape, N = F_out,x,
  Q = −F_out,y, M(s) = Σ_outboard (x_i − s)·F_y,i), at load factor 1. A statically determinate support is solved
  outright; one with redundants (`Support.redundants`: the clamped beam's support moments) gives the
  determinate part of the same supports holding w alone and a basis of the redundants: the internal forces are
  N + Σ r_k·N_k, Q + Σ r_k·Q_k, M + Σ r_k·M_k, and a model finds r from its compatibility conditions
  (`kinematics.compatibility`). A point force at s_i counts as outboard for s < s_i: at s_i itself Q takes the
  value just beyond it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .beam import Loads, PointLoad
from .errors import UnsupportedFeatureError
from .problem import Problem


def cumulative(f: np.ndarray, s: np.ndarray, ds: np.ndarray | None = None,
               half_ds: np.ndarray | None = None) -> np.ndarray:
    """∫_0^s f dξ by the trapezoidal rule, same length as s (first entry 0); `ds` = np.diff(s) or
    `half_ds` = 0.5·np.diff(s) if known (a solver that integrates often keeps the latter)."""
    out = np.empty(len(f))
    out[0] = 0.0
    terms = np.add(f[1:], f[:-1], out=out[1:])
    terms *= half_ds if half_ds is not None else 0.5 * (np.diff(s) if ds is None else ds)
    np.add.accumulate(terms, out=out[1:])
    return out


def outboard(f: np.ndarray, s: np.ndarray, ds: np.ndarray | None = None) -> np.ndarray:
    """∫_s^L f dξ by the trapezoidal rule (last entry 0)."""
    c = cumulative(f, s, ds)
    return c[-1] - c


def centre_line(s: np.ndarray, theta: np.ndarray, ds: np.ndarray | None = None,
                half_ds: np.ndarray | None = None, trig: tuple[np.ndarray, np.ndarray] | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """Positions (x, y) in mm of the centre line with tangent angle θ(s), clamp at the origin; `trig` =
    (cos θ, sin θ) if known."""
    if trig is None:
        trig = np.cos(theta), np.sin(theta)
    if half_ds is None:
        half_ds = 0.5 * (np.diff(s) if ds is None else ds)
    out = np.empty((2, len(s)))
    out[:, 0] = 0.0
    np.add(trig[0][1:], trig[0][:-1], out=out[0, 1:])
    np.add(trig[1][1:], trig[1][:-1], out=out[1, 1:])
    np.multiply(out[:, 1:], half_ds, out=out[:, 1:])
    np.add.accumulate(out[:, 1:], axis=1, out=out[:, 1:])  # the two trapezoidal integrals at once
    return out[0], out[1]


def point_section(s: np.ndarray, at: float) -> int:
    """Index of the section at which a point force at arc length `at` (mm) acts: the last one at or before it
    (the right-hand one where a section is doubled to carry both values of Q)."""
    return int(np.searchsorted(s, at, side="right")) - 1


def point_outboard(s: np.ndarray, k: int) -> np.ndarray:
    """Sections for which a point force at section k is outboard: those before it, and all at the free end."""
    return np.arange(len(s)) < k if k < len(s) - 1 else np.ones(len(s), dtype=bool)


def internal_forces(s: np.ndarray, theta: np.ndarray, x: np.ndarray, y: np.ndarray, loads: Loads,
                    alpha: float, q: tuple[np.ndarray, np.ndarray] | None = None,
                    points: tuple[PointLoad, ...] = (), trig: tuple[np.ndarray, np.ndarray] | None = None):
    """N, Q (N) and M (N·mm) along s for the loads scaled by load factor `alpha` on the shape (θ, x, y).

    `q` are the distributed load's global components at s (N/mm) at load factor 1, if any; `points` are dead
    point forces at any s besides the tip force (each acts at `point_section` and is outboard of the sections
    before it, so that a doubled section carries Q on both sides of the load) (Eq. 1–2); `trig` = (cos θ, sin θ)
    if known.
    """
    fx, fy = alpha * loads.tip_force[0], alpha * loads.tip_force[1]
    gx, gy = fx, fy  # the outboard resultant: a scalar while only the tip force acts
    moment = (x[-1] - x) * fy  # terms of zero loads skipped: the solvers call this in every shape iteration
    if fx:
        moment -= (y[-1] - y) * fx
    if loads.tip_moment:
        moment += alpha * loads.tip_moment
    for point in points:
        k = point_section(s, point.at)
        beyond = point_outboard(s, k)
        px, py = alpha * point.force[0], alpha * point.force[1]
        gx = gx + np.where(beyond, px, 0.0)
        gy = gy + np.where(beyond, py, 0.0)
        moment = moment + np.where(beyond, (x[k] - x) * py - (y[k] - y) * px, 0.0)
    if q is not None:
        qx, qy = alpha * q[0], alpha * q[1]
        gx = gx + outboard(qx, s)
        gy = gy + outboard(qy, s)
        # moment about s of the outboard distributed load: ∫ (r(ξ) − r(s)) × q(ξ) dξ
        moment = moment + outboard(x * qy - y * qx, s) - (x * outboard(qy, s) - y * outboard(qx, s))
    c, sn = trig if trig is not None else (np.cos(theta), np.sin(theta))
    if np.isscalar(gx) and gx == 0:  # a vertical tip force alone
        return gy * sn, -gy * c, moment  # Eq. 2: N = F_out·t, Q = −F_out·n
    normal = gx * c + gy * sn  # Eq. 2: N = F_out·t
    shear = gx * sn - gy * c  # Eq. 2: Q = −F_out·n
    return normal, shear, moment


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
    if not beam.is_straight and not support.cantilevered:
        raise UnsupportedFeatureError("statics", "an initially curved beam on two supports", "give a straight beam")
    s = np.asarray(s, dtype=float)
    points = [(p.at, *p.force) for p in problem.point_loads]
    q = loads.distributed_at(s) if loads.has_distributed else None
    reactions: list[tuple[float, float, float]] = []
    if not support.cantilevered:
        a, b = support.ends(beam)
        fx, fy, moment_a = _resultant(points, q, s, a)
        if fx and "u" in support.holds:
            raise UnsupportedFeatureError("statics", "axial loads on a beam clamped at both supports",
                                          "give transverse loads only")
        # moments about a: R_b·(b − a) + Σ (x_i − a)·F_y,i = 0; the axial load goes to the left support
        r_b = -moment_a / (b - a)
        reactions = [(a, -fx, -fy - r_b), (b, 0.0, r_b)]
    n, shear, m = _outboard_forces(s, points + reactions, q, beam.length)
    if loads.tip_moment:  # the cantilever's load alone
        m = m + loads.tip_moment
    basis: tuple = ()
    if support.redundants:  # the support moments M(a) = 1 and M(b) = 1 of a beam clamped at both supports
        a, b = support.ends(beam)
        inside = (s >= a) & (s <= b)
        span = b - a
        zero = np.zeros_like(s)
        basis = ((zero, np.where(inside, -1 / span, 0.0), np.where(inside, (b - s) / span, 0.0)),
                 (zero, np.where(inside, 1 / span, 0.0), np.where(inside, (s - a) / span, 0.0)))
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
