"""The load factors every model lands on, in one place with one tolerance: the vertices of the load path and
each requested load factor (`Problem.profile_load_factors`) every time a path segment passes it."""

from __future__ import annotations

from .problem import Problem

#: a requested load factor closer than this (relative to its segment's length) to a segment's end is that end
TOLERANCE = 1e-9


def legs(problem: Problem) -> list[tuple[float, float]]:
    """(start, end) load factors of the path cut at every requested level it passes, in path order."""
    out = []
    for a, b in zip(problem.path[:-1], problem.path[1:], strict=True):
        tol = TOLERANCE * abs(b - a)
        lo, hi = min(a, b), max(a, b)
        inner = sorted({f for f in problem.profile_load_factors if lo + tol < f < hi - tol}, reverse=b < a)
        ends = [a, *inner, b]
        out.extend(zip(ends[:-1], ends[1:], strict=True))
    return out


def is_requested(problem: Problem, load_factor: float) -> bool:
    """Whether `load_factor` is one of the requested levels (to the same tolerance)."""
    scale = max(abs(v) for v in problem.path)
    return any(abs(load_factor - f) <= TOLERANCE * scale for f in problem.profile_load_factors)
