"""Small-rotation kinematics of a straight beam on its supports: from the curvature κ(s) to the rotation θ(s) and
the deflection w(s) that meet the support conditions, and the compatibility conditions that fix the redundants of
an indeterminate support.

θ' = κ and w' = θ (κ = M/EI for an elastic section with the convention of MODEL-NOTES: M > 0 sagging). A
cantilevered support holds θ = w = 0 at s = 0; two supports hold w = 0 at s = a and s = b, and clamps (θ in
`Support.holds`) hold θ = 0 at both too, which their two support moments (`Support.redundants`) must make true:
θ(b) − θ(a) = ∫_a^b κ ds = 0 and w(b) − w(a) − θ(a)·(b − a) = ∫_a^b κ·(b − ξ) dξ = 0. Units: s, w in mm, κ in
1/mm, θ in rad.
"""

from __future__ import annotations

import numpy as np

from .beam import Beam
from .statics import Statics, cumulative
from .supports import Support


def elastic_line(s: np.ndarray, kappa: np.ndarray, support: Support, beam: Beam) -> tuple[np.ndarray, np.ndarray]:
    """(θ, w) along s for curvature κ(s), with the rigid-body motion that the supports leave free removed.

    κ may carry leading axes (…, len(s)); the integration runs along the last one."""
    kappa = np.asarray(kappa, dtype=float)
    theta = _cumulative_last(kappa, s)
    w = _cumulative_last(theta, s)
    if support.cantilevered:  # clamped at s = 0, where both integrals start at 0
        return theta, w
    a, b = support.ends(beam)
    if "theta" in support.holds:  # held at both clamps: the overhangs stay put, the span starts level at a
        inside = (s >= a) & (s <= b)
        theta = np.where(inside, theta - _at(theta, s, a)[..., None], 0.0)
        w = _cumulative_last(theta, s)
        return theta, np.where(inside, w - _at(w, s, a)[..., None], 0.0)
    wa, wb = (_at(w, s, x) for x in (a, b))
    slope = (wb - wa) / (b - a)
    return theta - slope[..., None], w - wa[..., None] - slope[..., None] * (s - a)


def compatibility(s: np.ndarray, kappa: np.ndarray, support: Support, beam: Beam) -> np.ndarray:
    """Residuals that the redundants of a support must make vanish (its clamps' support moments: [∫_a^b κ ds,
    ∫_a^b κ·(b − ξ) dξ], in rad and mm, the rotation and deflection of the second clamp relative to the first);
    an empty array for a statically determinate support."""
    if support.statically_determinate:
        return np.zeros(np.shape(kappa)[:-1] + (0,))
    a, b = support.ends(beam)
    theta = _cumulative_last(np.asarray(kappa, dtype=float), s)
    w = _cumulative_last(theta, s)
    turn = _at(theta, s, b) - _at(theta, s, a)
    rise = _at(w, s, b) - _at(w, s, a) - _at(theta, s, a) * (b - a)
    return np.stack([turn, rise], axis=-1)


def elastic_redundants(forces: Statics, compliance: np.ndarray, support: Support, beam: Beam) -> np.ndarray:
    """The redundants r that make an elastic beam with κ = M·compliance(s) compatible (compliance 1/(E·I) in
    1/(N·mm²)); compatibility is linear in r, so one solve gives them exactly."""
    if not forces.redundants:
        return np.zeros(0)
    base = compatibility(forces.s, forces.M * compliance, support, beam)
    columns = [compatibility(forces.s, mk * compliance, support, beam) for _, _, mk in forces.redundants]
    return np.linalg.solve(np.stack(columns, axis=-1), -base)


def _cumulative_last(f: np.ndarray, s: np.ndarray) -> np.ndarray:
    if f.ndim == 1:
        return cumulative(f, s)
    return np.apply_along_axis(cumulative, -1, f, s)


def _at(f: np.ndarray, s: np.ndarray, x: float) -> np.ndarray:
    """f linearly interpolated at s = x along the last axis."""
    i = int(np.clip(np.searchsorted(s, x) - 1, 0, len(s) - 2))
    t = (x - s[i]) / (s[i + 1] - s[i])
    return f[..., i] * (1 - t) + f[..., i + 1] * t
