"""The load levels every door lands on: the quarter points of the path's peak (compare's table), the round loads
the figures draw, and the load a figure or table shows (its name, its magnitude at load factor 1, its unit)."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from .problem import Problem
from .schedule import is_requested, round_loads

if TYPE_CHECKING:
    from .result import Result


def applied_load(problem: Problem) -> tuple[str, float, str]:
    """(name, magnitude at load factor 1, unit) of the load a figure or table shows: the resultant of the point
    forces or of the distributed load (N), or the tip moment (N·mm) when that is the only load."""
    magnitude = float(np.hypot(*problem.total_load))
    if magnitude > 0:
        return ("load" if problem.point_loads else "load (resultant of q)"), magnitude, "N"
    if problem.loads.tip_moment:
        return "tip moment", abs(problem.loads.tip_moment), "N·mm"
    return "load factor", 1.0, "-"


def round_levels(problem: Problem, peak_factor: float, count: int = 5) -> np.ndarray:
    """Round loads (in the units of `applied_load`) from 0 to |`peak_factor`| times the applied load, about
    `count` of them, and that largest one."""
    return round_loads(abs(peak_factor) * applied_load(problem)[1], count)


def shape_levels(problem: Problem) -> tuple[float, ...]:
    """Load factors of the round loads (about five from 0 to the path's peak) that `plot.plot_shapes` draws."""
    peak = max(problem.path, key=abs)
    magnitude = applied_load(problem)[1]
    sign = np.sign(peak) or 1.0
    return tuple(float(sign * t / magnitude) for t in round_levels(problem, peak) if t > 0)


def default_levels(problem: Problem) -> np.ndarray:
    """A quarter, half, three quarters and all of the path's largest load factor."""
    peak = max(problem.path, key=abs)
    return np.array([0.25, 0.5, 0.75, 1.0]) * peak


def landing_levels(problem: Problem) -> tuple[float, ...]:
    """The load factors every door lands on besides the case's own: `default_levels` and `shape_levels`."""
    return tuple(dict.fromkeys((*map(float, default_levels(problem)), *shape_levels(problem))))


def with_levels(problem: Problem, levels) -> Problem:
    """`problem` asked to land on `levels` too (the load factors a table reports)."""
    wanted = tuple(dict.fromkeys((*problem.profile_load_factors, *(float(a) for a in levels))))
    return dataclasses.replace(problem, profile_load_factors=wanted)


def keep_profiles(result: Result, problem: Problem) -> Result:
    """Keep only the profiles at the load factors `problem` requests (drop those of levels added for figures)."""
    result.profiles = [p for p in result.profiles if is_requested(problem, p.load_factor)]
    return result


def shape_steps(result: Result, count: int = 5) -> list[int]:
    """Indices of the solved steps of the first branch nearest to the round loads of `round_levels` (up to the
    largest load reached): the shapes a figure draws."""
    load = np.abs(result.load_factor) * applied_load(result.problem)[1]
    end = result.branches()[0][1] + 1
    rounds = round_levels(result.problem, float(np.max(np.abs(result.load_factor))), count)
    return list(dict.fromkeys(int(np.argmin(np.abs(load[:end] - t))) for t in rounds))
