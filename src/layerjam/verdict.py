"""What a solved result may be trusted for: the slip onsets with one meaning in every model, the plausibility of
its geometry, and the verdict of the validation report's declared trust (layerjam.capabilities) on it.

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

import numpy as np

from .capabilities import REGIMES, features
from .result import FULL_SLIPPING, HALF_SLIPPING, STATE_NAMES, Result

#: largest rotation (rad) that small geometry may take: beyond it the shortening of the span and the turning of
#: the loads change the answer by more than about 1 % (docs/cljm.md)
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
