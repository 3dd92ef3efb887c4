"""The elastica of an extensible, shear-rigid cantilever under a dead tip force and tip moment (straight, or
initially curved: `curved`), and of a strip on two rollers, by scipy solve_bvp: the independent references of the
large-geometry layer-wise model (tests only)."""

from __future__ import annotations

import numpy as np
from scipy.integrate import cumulative_trapezoid, solve_bvp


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


def simply_supported(span: float, bending: float, axial: float, force: float, offset: float = 0.0, guess=None):
    """The elastica of a strip on two frictionless rollers `span` mm apart that it slides over, under a dead
    downward force `force` (N, > 0) at mid-length; the rollers touch the strip's face `offset` mm below the centre
    line (h/2: the bottom surface; 0: the centre line), the reaction normal to it there.

    By symmetry, the half from mid-length (θ = 0, r = 0) to the contact point at arc length ℓ, loaded there by
    F = V·(−tan θ_ℓ, 1) (V = force/2: the normal reaction); shooting on s/ℓ ∈ [0, 1] with the unknown parameters
    (θ_ℓ, ℓ) and the conditions M(ℓ) = 0, θ(ℓ) = θ_ℓ and x(ℓ) + offset·sin θ_ℓ = span/2 (solve_bvp).
    Returns (deflection of mid-length against the rollers (mm), ℓ (mm), θ_ℓ (rad), z for continuation)."""
    v = force / 2
    t = np.linspace(0.0, 1.0, 201)

    def rhs(_, z, p):
        theta, m = z[0], z[1]
        fx, fy = -v * np.tan(p[0]), v
        stretch = 1 + (fx * np.cos(theta) + fy * np.sin(theta)) / axial
        return p[1] * np.vstack([m / bending, stretch * (fx * np.sin(theta) - fy * np.cos(theta)),
                                 stretch * np.cos(theta), stretch * np.sin(theta)])

    def bc(za, zb, p):
        return np.array([za[0], za[2], za[3], zb[1], zb[0] - p[0], zb[2] + offset * np.sin(p[0]) - span / 2])

    if guess is None:
        z0, p0 = np.vstack([np.zeros_like(t), np.zeros_like(t), span / 2 * t, np.zeros_like(t)]), [0.0, span / 2]
    else:
        z0, p0 = guess
    sol = solve_bvp(rhs, bc, t, z0, p=p0, tol=1e-10, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(sol.message)
    z = sol.sol(t)
    theta_l, ell = sol.p
    return z[3, -1] + offset * (1 - np.cos(theta_l)), ell, theta_l, (z, sol.p)


def simply_supported_continued(span, bending, axial, force, offset=0.0, stages=12):
    """`simply_supported` at the full force, reached through `stages` proportional levels (continuation)."""
    guess = None
    for a in np.linspace(0, 1, stages + 1)[1:]:
        out = simply_supported(span, bending, axial, a * force, offset, guess)
        guess = out[-1]
    return out[:-1]


def four_point(span: float, load_span: float, bending: float, axial: float, force: float, offset: float = 0.0,
               guess=None):
    """The elastica of a strip in four-point bending with frictionless rollers at the supports `span` mm apart
    and at the noses `load_span` mm apart, all of which the strip slides over, under the total downward force
    `force` (N, > 0; the vertical part V = force/2 at each nose); the supports touch the face `offset` mm below the
    centre line, the noses the face `offset` mm above it (h/2: the stack's surfaces), each force normal to the
    strip there.

    By symmetry, the half from mid-length (θ = 0, r = 0, M unknown) to the support contact at arc length ℓ, with
    the nose contact at the interior arc length s_n: outboard of s_n the reaction V·(−tan θ_ℓ, 1), inboard of it
    also the nose's V·(tan θ_n, −1) (the normal force jumps there). Two segments on s/s_n and (s − s_n)/(ℓ − s_n)
    ∈ [0, 1] with the unknown parameters (θ_n, θ_ℓ, s_n, ℓ) and the conditions θ, x, y = 0 at mid-length, θ, M, x,
    y continuous at s_n, θ(s_n) = θ_n, x(s_n) − offset·sin θ_n = load_span/2, M(ℓ) = 0, θ(ℓ) = θ_ℓ and
    x(ℓ) + offset·sin θ_ℓ = span/2 (solve_bvp). Returns (the noses' vertical motion against the supports (mm),
    s_n (mm), ℓ (mm), θ_n (rad), θ_ℓ (rad), z for continuation)."""
    v = force / 2
    t = np.linspace(0.0, 1.0, 201)

    def segment(z, fx, fy, length):
        theta, m = z[0], z[1]
        stretch = 1 + (fx * np.cos(theta) + fy * np.sin(theta)) / axial
        return length * np.vstack([m / bending, stretch * (fx * np.sin(theta) - fy * np.cos(theta)),
                                   stretch * np.cos(theta), stretch * np.sin(theta)])

    def rhs(_, z, p):
        theta_n, theta_l, s_n, ell = p
        support = (-v * np.tan(theta_l), v)
        inner = segment(z[:4], support[0] + v * np.tan(theta_n), 0.0, s_n)
        return np.vstack([inner, segment(z[4:], *support, ell - s_n)])

    def bc(za, zb, p):
        theta_n, theta_l = p[0], p[1]
        return np.array([za[0], za[2], za[3], *(zb[:4] - za[4:]),
                         zb[0] - theta_n, zb[2] - offset * np.sin(theta_n) - load_span / 2,
                         zb[5], zb[4] - theta_l, zb[6] + offset * np.sin(theta_l) - span / 2])

    if guess is None:
        a, c = load_span / 2, span / 2
        z0 = np.vstack([np.zeros_like(t), np.zeros_like(t), a * t, np.zeros_like(t),
                        np.zeros_like(t), np.zeros_like(t), a + (c - a) * t, np.zeros_like(t)])
        p0 = [0.0, 0.0, a, c]
    else:
        z0, p0 = guess
    sol = solve_bvp(rhs, bc, t, z0, p=p0, tol=1e-9, max_nodes=200000)  # 1e-10: round-off grows the mesh past 137 N
    if not sol.success:
        raise RuntimeError(sol.message)
    z = sol.sol(t)
    theta_n, theta_l, s_n, ell = sol.p
    y_nose, y_support = z[3, -1] + offset * np.cos(theta_n), z[7, -1] - offset * np.cos(theta_l)
    return 2 * offset - (y_nose - y_support), s_n, ell, theta_n, theta_l, (z, sol.p)


def four_point_continued(span, load_span, bending, axial, force, offset=0.0, stages=12):
    """`four_point` at the full force, reached through `stages` proportional levels (continuation)."""
    guess = None
    for a in np.linspace(0, 1, stages + 1)[1:]:
        out = four_point(span, load_span, bending, axial, a * force, offset, guess)
        guess = out[-1]
    return out[:-1]


def curved(length: float, bending: float, axial: float, force: tuple[float, float], moment: float = 0.0,
           kappa0=lambda s: 0.0 * s, nodes: int = 401, guess=None):
    """(s, θ, x, y, M, z) of an initially curved cantilever: clamped at the origin along +x, reference curvature
    κ0(s) (1/mm; 1/R on an arc), bending stiffness EI (N·mm²) on κ − κ0, axial stiffness EA (N), dead tip force
    (N) and tip moment (N·mm, CCW): θ' = κ0 + M/EI, r' = (1 + N/EA)·t, M' = (1 + N/EA)·(fx·sin θ − fy·cos θ),
    N = F·t; started from `guess` (a previous answer's z) or from the unloaded shape."""
    fx, fy = force
    s = np.linspace(0.0, length, nodes)

    def rhs(t, z):
        theta, m = z[0], z[1]
        stretch = 1 + (fx * np.cos(theta) + fy * np.sin(theta)) / axial
        return np.vstack([kappa0(t) + m / bending, stretch * (fx * np.sin(theta) - fy * np.cos(theta)),
                          stretch * np.cos(theta), stretch * np.sin(theta)])

    def bc(za, zb):
        return np.array([za[0], zb[1] - moment, za[2], za[3]])

    if guess is None:
        theta = cumulative_trapezoid(kappa0(s), s, initial=0.0)
        guess = np.vstack([theta, np.zeros_like(s), cumulative_trapezoid(np.cos(theta), s, initial=0.0),
                           cumulative_trapezoid(np.sin(theta), s, initial=0.0)])
    sol = solve_bvp(rhs, bc, s, guess, tol=1e-10, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(sol.message)
    z = sol.sol(s)
    return s, z[0], z[2], z[3], z[1], z


def curved_continued(length, bending, axial, force, moment=0.0, kappa0=lambda s: 0.0 * s, stages=12):
    """`curved` at the full load, reached through `stages` proportional load levels; also the unloaded shape:
    ((s, θ, x, y, M) loaded, (x, y) unloaded)."""
    start = curved(length, bending, axial, (0.0, 0.0), 0.0, kappa0)
    guess = start[-1]
    for a in np.linspace(0, 1, stages + 1)[1:]:
        out = curved(length, bending, axial, (a * force[0], a * force[1]), a * moment, kappa0, guess=guess)
        guess = out[-1]
    return out[:-1], (start[2], start[3])
