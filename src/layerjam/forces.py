"""Shape and internal forces of a cantilever centre line under dead loads (Eq. 1–2), and the trapezoidal
integrals along s (any increasing s; a doubled section, ds = 0, is allowed).

The centre line is sampled at arc lengths s (mm, s[0] = 0 at the clamp, which sits at the origin). For dead
(fixed-direction) loads, Eq. 1–2 integrated from the free end equal the resultant F_out of all loads outboard
of s projected on the tangent t = (cos θ, sin θ) and normal n = (−sin θ, cos θ):
N = F_out·t (tension positive), Q = −F_out·n, and M the counter-clockwise moment of the outboard loads about
the point s, so that dM/ds = Q. For a straight cantilever with a downward tip force F: Q = +F, M = −F(L − s).
"""

from __future__ import annotations

import numpy as np

from .problem import Loads, PointLoad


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
