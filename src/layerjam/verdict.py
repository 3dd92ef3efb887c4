"""What a solved result may be trusted for: the slip onsets with one meaning in every model, the plausibility of
its geometry, the caveats only the solution shows (stresses above the strength, a shape through itself or its
clamp), and the verdict of the validation report's declared trust (layerjam.capabilities) on it.

- `first_slip` (N): the load at which the first interface slips on the first branch of the path. Every model
  predicts it from the stuck (linear) response, also beyond the path's end; where the section states show the
  slip within the path but the prediction lies outside the step that shows it (large geometry, where the
  shear falls as the beam turns), the load of that step.
- `full_slip` (N): the load at which some section first slips through its whole height, by the same rule from
  the model's prediction (`extras["full_slip"]`, cljm) or, for models without one, the first solved step whose
  states show it (NaN where the path does not reach it).
- Both are inf where no load makes a shear force (a tip moment alone: no interface ever slips).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .capabilities import REGIMES, features
from .states import FULL_SLIPPING, HALF_SLIPPING, STATE_NAMES

if TYPE_CHECKING:
    from .result import Result

#: largest rotation (rad) that small geometry may take: up to it a jammed cantilever's small-geometry tip
#: deflection is within 0.5 % of the elastica (0.46 % at 0.1 rad, 1.0 % at 0.15, 1.8 % at 0.2 rad;
#: tests/test_caveats.py)
SMALL_ROTATION = 0.1
#: largest small-geometry deflection, as a fraction of the beam's (or the span's) length
SMALL_DEFLECTION = 0.5


def settle_onsets(result: Result) -> None:
    """Set `result.first_slip` and `result.full_slip` (N) by the rule of this module."""
    if features(result.problem).shear_free:
        result.first_slip = result.full_slip = math.inf
        return
    result.first_slip = _onset(result, HALF_SLIPPING, result.first_slip)
    result.full_slip = _onset(result, FULL_SLIPPING, float(result.extras.get("full_slip", math.nan)))


def _onset(result: Result, state: int, predicted: float) -> float:
    """The load of the onset of section `state` on the first branch: `predicted` if the path does not reach it
    or it lies within the step that first shows it, else that step's load."""
    states = result.fields.get("state")
    end = result.branches()[0][1]
    load = np.abs(result.load[:end + 1])
    if states is None or not states.size:
        return predicted
    shown = np.flatnonzero(np.max(states[:end + 1], axis=1) >= state)
    if not shown.size:
        return predicted
    k = int(shown[0])
    sign = math.copysign(1.0, result.load[k]) if result.load[k] else 1.0
    low = load[k - 1] if k > 0 else 0.0
    if math.isfinite(predicted) and low * (1 - 1e-9) <= abs(predicted) <= load[k] * (1 + 1e-9):
        return predicted
    return sign * float(load[k])


def implausible(result: Result) -> list[str]:
    """Notes on steps whose geometry cannot hold the answer: a small-geometry solution rotated beyond
    `SMALL_ROTATION` or deflected beyond `SMALL_DEFLECTION` of its length (or span); empty if plausible."""
    options = result.info.get("options") or {}
    if options.get("geometry", "small") != "small" or "theta" not in result.fields:
        return []
    bad = implausible_steps(result)
    if not bad.size:
        return []
    k = int(bad[0])
    span = "beam" if result.problem.support.cantilevered else "span"
    return [f"small geometry cannot hold this answer from load {result.load[k]:.4g} N (rotation up to "
            f"{_rotation(result)[k]:.3g} rad, deflection {abs(result.deflection[k]):.4g} mm on a "
            f"{_length(result):.4g} mm {span}): the numbers past it are not trusted" + _geometry_hint(result)]


def implausible_steps(result: Result) -> np.ndarray:
    """Indices of the solved steps a small-geometry result cannot hold (see `implausible`)."""
    options = result.info.get("options") or {}
    if options.get("geometry", "small") != "small" or "theta" not in result.fields:
        return np.zeros(0, dtype=int)
    far = (_rotation(result) > SMALL_ROTATION) | (np.abs(result.deflection) > SMALL_DEFLECTION * _length(result))
    return np.flatnonzero(far)


def _rotation(result: Result) -> np.ndarray:
    theta = result.fields["theta"]
    return np.max(np.abs(theta - theta[:1]), axis=1)


def _length(result: Result) -> float:
    ends = result.problem.support.ends(result.problem.beam)
    return result.problem.beam.length if result.problem.support.cantilevered else ends[1] - ends[0]


def _geometry_hint(result: Result) -> str:
    """'; use geometry = "large" …' only where some model of the case has large geometry."""
    from . import models

    facts = features(result.problem)
    able = [n for n in models.names() if models.declared(n).refusal(facts, "large") is None]
    return f"; use geometry = \"large\" (models {', '.join(able)})" if able else \
        "; no model here has large geometry for this support, so keep the deflection smaller"


def trusted_regimes(result: Result) -> frozenset[str]:
    """The regimes the validation report trusts the result's model in, on its problem (from its plan)."""
    plan = result.info.get("plan")
    return frozenset(plan["trusted_regimes"]) if plan else frozenset()


def trusted_at(result: Result, regime: str | None, load_factor: float | None = None) -> bool:
    """Whether the result is trusted in `regime` (at `load_factor`, or along the whole path when None): its model's
    declared trust covers the regime and its geometry holds the answer there."""
    if regime is None or regime not in trusted_regimes(result):
        return False
    bad = implausible_steps(result)
    if not bad.size:
        return True
    if load_factor is None:
        return False
    first_bad = abs(result.load_factor[bad[0]])
    return bool(abs(load_factor) < first_bad * (1 - 1e-12))


def reached(result: Result) -> list[str]:
    """Every regime the result's section states reach (full jamming always)."""
    states = result.fields.get("state")
    if states is None or not states.size:
        return [REGIMES[0]]
    top = int(np.nanmax(states))
    return [STATE_NAMES[k] for k in sorted(STATE_NAMES) if k <= top]


def assess(result: Result) -> None:
    """Set `result.trusted`: the declared trust covers every regime reached, and the geometry holds it."""
    result.trusted = all(trusted_at(result, regime) for regime in reached(result))


#: friction coefficients above this are implausible for sheets in a vacuum bag (a caveat, not an error)
PLAUSIBLE_FRICTION = 1.5


def result_caveats(result: Result) -> list[str]:
    """Notes on what the solution shows: stresses above beam.strength, a shape that passes through itself or
    behind its clamp, and an implausible friction coefficient."""
    beam, notes = result.problem.beam, []
    if beam.friction > PLAUSIBLE_FRICTION:
        notes.append(f"beam.friction = {beam.friction:g} is implausible for sheets in a vacuum bag (above "
                     f"{PLAUSIBLE_FRICTION:g}): measured values are about 0.2–0.6 for PET, 0.3–0.7 for paper and ~1 "
                     "for sandpaper; check the value")
    if beam.strength is not None:
        stress = peak_stress(result)
        if stress > beam.strength:
            notes.append(f"the largest normal stress, {stress:.4g} MPa, exceeds beam.strength = {beam.strength:.4g} "
                         "MPa: the sheets would yield or break before this load")
    if "x" in result.fields and result.steps:
        x, y = result.fields["x"], result.fields["y"]
        checked = sorted({*range(0, result.steps, max(1, result.steps // 50)), result.steps - 1})
        turning = _turning(x[checked], y[checked])
        crossing = next((k for k, turn in zip(checked, turning, strict=True)
                         if turn >= STRAIGHT_TURNING and _self_intersects(x[k], y[k])), None)
        if crossing is not None:
            notes.append(f"the deformed shape passes through itself from load {result.load[crossing]:.4g} N: the "
                         "models do not represent contact of the beam with itself")
        if result.problem.support.cantilevered:
            t = beam.theta0(np.zeros(1))[0]
            behind = (x - x[:1, :1]) * np.cos(t) + (y - y[:1, :1]) * np.sin(t) < -beam.height / 2
            steps = np.flatnonzero((behind & ~behind[:1]).any(axis=1))
            if steps.size:
                notes.append(f"the deformed shape passes behind the clamp from load {result.load[steps[0]]:.4g} N: the "
                             "models do not represent contact with the support")
    return notes


def peak_stress(result: Result) -> float:
    """Largest |σ| (MPa) of the recorded profiles, and at least the bending stress of the recorded M and N on
    the solid section, |N|/(bh) + 6|M|/(bh²), or, where a section slips fully, on n free sheets sharing M,
    |N|/(bh) + 6|M|/(n·b·δ²) (a lower bound in half slipping)."""
    beam = result.problem.beam
    stress = max((float(np.nanmax(np.abs(p.sigma))) for p in result.profiles if np.any(np.isfinite(p.sigma))),
                 default=0.0)
    if "M" in result.fields:
        M = np.abs(result.fields["M"])
        N = np.abs(result.fields.get("N", np.zeros_like(M)))
        modulus = np.full(M.shape, beam.width * beam.height**2 / 6)  # section modulus, mm³
        if result.fields.get("state") is not None and result.fields["state"].shape == M.shape:
            free = beam.layers * beam.width * beam.layer_thickness**2 / 6
            modulus = np.where(result.fields["state"] == FULL_SLIPPING, free, modulus)
        stress = max(stress, float(np.nanmax(N / beam.area + M / modulus)))
    return stress


#: a polyline whose segments turn through less than this (rad) in all cannot cross itself: its projection on the
#: direction of the middle tangent grows along it (`_turning`)
STRAIGHT_TURNING = np.pi - 1e-9


def _turning(x: np.ndarray, y: np.ndarray, points: int = 200) -> np.ndarray:
    """Range (rad) of the segment directions of each polyline (rows of x, y, mm) resampled to about `points`
    vertices, as `_self_intersects` samples it; a zero-length segment (doubled sections) takes the direction of
    the one before it (at the start: 0, which can only widen the range)."""
    step = max(1, x.shape[-1] // points)
    dx, dy = np.diff(x[..., ::step], axis=-1), np.diff(y[..., ::step], axis=-1)
    if dx.shape[-1] < 3:
        return np.zeros(dx.shape[:-1])
    place = np.where((dx != 0) | (dy != 0), np.arange(dx.shape[-1]), 0)
    angle = np.take_along_axis(np.arctan2(dy, dx), np.maximum.accumulate(place, axis=-1), axis=-1)
    return np.ptp(np.unwrap(angle, axis=-1), axis=-1)


def _self_intersects(x: np.ndarray, y: np.ndarray, points: int = 200) -> bool:
    """Whether the polyline (x, y), resampled to about `points` vertices, crosses itself (non-adjacent segments).
    One that turns through less than `STRAIGHT_TURNING` cannot; only the others are tested pair by pair."""
    step = max(1, len(x) // points)
    px, py = x[::step], y[::step]
    ax, ay, bx, by = px[:-1], py[:-1], px[1:], py[1:]
    if len(ax) < 3 or _turning(x, y, points) < STRAIGHT_TURNING:
        return False

    # orientation of three points, 0 within round-off: collinear stretches (a straight overhang) never "cross"
    tolerance = 1e-9 * (np.ptp(px) + np.ptp(py)) ** 2

    def side(ox, oy, p1x, p1y, p2x, p2y):
        cross = (p1x - ox) * (p2y - oy) - (p1y - oy) * (p2x - ox)
        return np.where(np.abs(cross) > tolerance, np.sign(cross), 0.0)

    d1 = side(ax[:, None], ay[:, None], bx[:, None], by[:, None], ax[None, :], ay[None, :])
    d2 = side(ax[:, None], ay[:, None], bx[:, None], by[:, None], bx[None, :], by[None, :])
    d3 = side(ax[None, :], ay[None, :], bx[None, :], by[None, :], ax[:, None], ay[:, None])
    d4 = side(ax[None, :], ay[None, :], bx[None, :], by[None, :], bx[:, None], by[:, None])
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    return bool(np.any(np.triu(crossing, k=2)))
