"""The load paths of measured curves and the model's deflections on them (the residuals of a fit).

The model is solved along a load path taken from the data (each test's turning points, so a load–unload test
follows its hysteresis) and lands exactly on every measured load (the measured loads are the problem's
`profile_load_factors`, which every model lands on), so residuals are model − measured deflection in mm at the
measured loads, without interpolation. Units: N, mm.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from ..measures import measures
from ..problem import Problem
from . import params as P
from .data import Measured

TURN_FRACTION = 0.02  # a reversal of the load by more than this fraction of the largest load starts a new branch


@dataclass(frozen=True)
class Group:
    """One solve: its load path (load factors of `reference` N) and, per test index, each point's branch."""

    path: tuple
    reference: float
    tests: tuple  # indices into the fit's measured.tests
    branches: tuple  # per test: array of branch numbers per point


@dataclass(frozen=True)
class CurveSet:
    """Tests measured on one case: the case keys that differ from the fitted case (core units), the indices of
    its tests in the fit's data and the solves they need."""

    name: str
    case: dict
    tests: tuple
    plan: tuple


def turns(force: np.ndarray, tolerance: float) -> tuple[list[float], np.ndarray]:
    """Vertices of the load path of one test (N, starting at 0) and the branch number of every point."""
    vertices, branch = [0.0], np.zeros(force.size, dtype=int)
    direction, extreme, at = 0, 0.0, -1
    cuts = []
    for i, f in enumerate(force):
        if direction == 0:
            if abs(f) > tolerance:
                direction = 1 if f > 0 else -1
                extreme, at = f, i
            continue
        if (f - extreme) * direction > 0:
            extreme, at = f, i
        elif (extreme - f) * direction > tolerance:
            cuts.append(at)
            vertices.append(extreme)
            direction, extreme, at = -direction, f, i
    for k, c in enumerate(cuts):
        branch[c + 1:] = k + 1
    end = extreme if direction else force[-1]
    if end != vertices[-1]:
        vertices.append(end)
    if len(vertices) < 2:
        vertices.append(force[np.argmax(np.abs(force))])
    return vertices, branch


def plan(measured: Measured, indices) -> tuple[Group, ...]:
    """Solves needed for the tests `indices` of `measured`: monotonic tests share one solve, every test with
    reversals has its own."""
    reference = max(float(np.max(np.abs(measured.tests[k].force))) for k in indices)
    tolerance = TURN_FRACTION * reference
    monotonic, groups = [], []
    for k in indices:
        vertices, branch = turns(measured.tests[k].force, tolerance)
        if len(vertices) == 2 and vertices[1] > 0:
            monotonic.append((k, branch, vertices[1]))
        else:
            groups.append(Group(tuple(v / reference for v in vertices), reference, (k,), (branch,)))
    if monotonic:
        top = max(v for _, _, v in monotonic)
        groups.insert(0, Group((0.0, top / reference), reference, tuple(k for k, _, _ in monotonic),
                               tuple(b for _, b, _ in monotonic)))
    return tuple(groups)


def group_problem(problem: Problem, group: Group, measured: Measured, dense: int = 0) -> tuple[Problem, list]:
    """The problem of one solve (tip force of `reference` N along the case's direction, the group's path,
    landing on every measured load and on `dense` more levels between its extremes) and each test's load
    factors."""
    loads = scaled_loads(problem.loads, group.reference / math.hypot(*problem.total_load))
    lo, hi = min(group.path), max(group.path)
    factors = [np.clip(measured.tests[k].force / group.reference, lo, hi) for k in group.tests]
    extra = [np.linspace(lo, hi, dense)] if dense else []
    levels = tuple(float(a) for a in np.unique(np.concatenate(factors + extra)) if lo <= a <= hi)
    return dataclasses.replace(problem, loads=loads, path=group.path, stations=(), profile_load_factors=levels), \
        factors


def scaled_loads(loads, factor: float):
    """`loads` with every point force (tip force, machine force, load.point_forces) times `factor`."""
    points = tuple(dataclasses.replace(p, force=(p.force[0] * factor, p.force[1] * factor)) for p in loads.points)
    return dataclasses.replace(loads, tip_force=(loads.tip_force[0] * factor, loads.tip_force[1] * factor),
                               force=loads.force * factor, points=points)


def residuals(problem: Problem, sets, measured: Measured, spec, keep: bool, dense: int = 0):
    """Model − measured deflection (mm) at every measured point, tests in the order of `measured`; with `keep`,
    also the model curves (load N, deflection mm at every solved step) per test; `dense` levels more per solve
    make those curves smooth."""
    model, options = spec[0], spec[1]
    out = [None] * len(measured.tests)
    curves = [None] * len(measured.tests)
    for curve_set in sets:
        case = P.apply(problem, curve_set.case) if curve_set.case else problem
        for group in curve_set.plan:
            sub, factors = group_problem(case, group, measured, dense)
            result = model.solve(sub, options)
            m = measures(result)
            segments = result.branches()
            for k, alpha, branch in zip(group.tests, factors, group.branches, strict=True):
                model_d = np.empty(alpha.size)
                for b in np.unique(branch):
                    if b >= len(segments):
                        raise SolverError(model.name, float(m.load_factor[-1]), "the solved path has fewer "
                                          "branches than the data")
                    i, j = segments[b]
                    pick = branch == b
                    model_d[pick] = _landed(m.load_factor[i:j + 1], m.deflection[i:j + 1], alpha[pick], model.name)
                out[k] = model_d - measured.tests[k].deflection
                if keep:
                    curves[k] = (m.load, m.deflection)
    r = np.concatenate(out)
    return (r, curves) if keep else r


def _landed(lf: np.ndarray, d: np.ndarray, alpha: np.ndarray, name: str) -> np.ndarray:
    """Deflection at solved steps whose load factor equals each of `alpha` (the model landed on them)."""
    order = np.argsort(lf, kind="stable")
    pos = np.clip(np.searchsorted(lf[order], alpha), 0, lf.size - 1)
    hit = order[pos]
    if np.any(np.abs(lf[hit] - alpha) > 1e-9):
        bad = alpha[np.argmax(np.abs(lf[hit] - alpha))]
        raise SolverError(name, float(bad), "the model did not land on a measured load")
    return d[hit]
