"""The load factors every model lands on, in one place with one tolerance: the vertices of the load path, each
requested load factor (`Problem.profile_load_factors`) every time a path segment passes it, and within a leg the
steps of a model and its events (a slip, a closing loop): `steps` writes a leg's points once, `lands` tells a step
that reaches its target, `at_level` finds the solved steps at a level."""

from __future__ import annotations

import math

import numpy as np

from .problem import Problem

#: load factors closer than this, relative to the length of the leg (or step) that ends at one of them, are that
#: end: a requested level or an event that close to a leg's end is the end, and a step that close to its target
#: lands on it
TOLERANCE = 1e-9


def within(a: float, b: float, factor: float) -> bool:
    """Whether `factor` lies inside the leg a → b, further than the tolerance from both ends."""
    tol = TOLERANCE * abs(b - a)
    return min(a, b) + tol < factor < max(a, b) - tol


def legs(problem: Problem) -> list[tuple[float, float]]:
    """(start, end) load factors of the path cut at every requested level it passes, in path order."""
    out = []
    for a, b in zip(problem.path[:-1], problem.path[1:], strict=True):
        inner = sorted({f for f in problem.profile_load_factors if within(a, b, f)}, reverse=b < a)
        ends = [a, *inner, b]
        out.extend(zip(ends[:-1], ends[1:], strict=True))
    return out


def steps(a: float, b: float, count: int, events=()) -> list[float]:
    """The load factors a model solves on the leg a → b after a: `count` equal steps' inner points, the `events`
    that lie inside it (`within`), in the leg's order, and b."""
    inner = [a + (b - a) * k / (count + 1) for k in range(1, count + 1)]
    inner += [e for e in events if within(a, b, e)]
    return [*sorted(inner, reverse=b < a), b]


def lands(step: float, remaining: float) -> bool:
    """Whether a step of `step` (load factor) reaches the target `remaining` away (to the tolerance)."""
    return step >= remaining * (1 - TOLERANCE)


#: a solved step this close to a load factor, relative to the path's largest |load factor|, is at it: the one
#: rule by which results, tables, figures and files find the step of a level (every model lands on its requested
#: levels to round-off; CalculiX prints its times with 7 digits, so its levels come back within about 1e-7)
LANDED = 1e-6


def at_level(problem: Problem, load_factors, level: float) -> np.ndarray:
    """Mask of the `load_factors` (solved steps) that are at `level` (`LANDED`)."""
    scale = max(abs(v) for v in problem.path)
    return np.abs(np.asarray(load_factors, dtype=float) - level) <= LANDED * scale


def is_requested(problem: Problem, load_factor: float) -> bool:
    """Whether the step at `load_factor` is at one of the requested levels (`at_level`)."""
    return bool(np.any(at_level(problem, problem.profile_load_factors, load_factor)))


#: the steps of a round number, as matplotlib's MaxNLocator takes them for the figures' axes
ROUND_STEPS = (1.0, 2.0, 2.5, 5.0, 10.0)


def round_loads(peak: float, count: int = 5) -> np.ndarray:
    """Round loads from 0 up to `peak` (> 0), at most about `count` intervals of 1, 2, 2.5 or 5 × 10^k, and `peak`
    itself (the load levels the shape figures draw and every door lands on)."""
    if peak <= 0:
        return np.zeros(1)
    raw = peak / count
    magnitude = 10.0 ** math.floor(math.log10(raw))
    step = next(s * magnitude for s in ROUND_STEPS if s * magnitude >= raw * (1 - 1e-12))
    ticks = step * np.arange(0, math.floor(peak / step * (1 + 1e-12)) + 1)
    ticks = ticks[ticks < peak * (1 - 1e-3)]
    return np.append(ticks, peak)
