"""The load factors every model lands on, in one place with one tolerance: the vertices of the load path, each
requested load factor (`Problem.profile_load_factors`) every time a path segment passes it, and within a leg the
steps of a model and its events (a slip, a closing loop): `steps` writes a leg's points once, `lands` tells a step
that reaches its target."""

from __future__ import annotations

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


def is_requested(problem: Problem, load_factor: float) -> bool:
    """Whether `load_factor` is one of the requested levels (to the same tolerance)."""
    scale = max(abs(v) for v in problem.path)
    return any(abs(load_factor - f) <= TOLERANCE * scale for f in problem.profile_load_factors)
