"""The sequential-slip model: a piecewise-linear load–deflection curve between the slip events of the central
interface and of the symmetric interface pairs next to it (events.py), then the free sheets.

Three-point bending: deflection = mid-span deflection relative to the rollers; stage 0 bends the stack on simple
supports, later stages bend it clamped at the rollers (overhangs = 'clamps') or on simple supports ('supports'),
and the deflection line is the sum of those elastic lines. The tip-loaded cantilever is the same model with the
shear Q = P and Δw_i = F_i·L³/(3E·I_i). N, Q, M are the test's statics. State: 0 before the first slip, 1 while
some interfaces are stuck, 2 once all have slipped (overhangs stay 0: they are assumed stuck). `extras`: event
loads (N, machine or tip force), event deflections (mm), stiffness of each stage (N/mm), slipped interfaces per step.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..classic.bounds import stations, unit_line
from ..cljm.section import SectionLaw
from ..errors import UnsupportedFeatureError
from ..problem import Loads, PointLoad
from ..result import Result
from ..schedule import legs, steps
from .events import deflection_increments, event_shears, stage_inertias

NAME = "sequential"


def solve(problem, options, progress=None) -> Result:
    """The sequential-slip curve of `problem` (three-point bending or a tip-loaded cantilever, even n)."""
    started = time.perf_counter()
    bending = _check(problem, options)
    beam = problem.beam
    n, delta, width = beam.layers, beam.layer_thickness, beam.width
    modulus = beam.youngs_modulus / (1 - options.poisson_ratio**2) if options.plane_strain else beam.youngs_modulus
    law = SectionLaw.of(problem)
    shears = event_shears(n, law.mu_p * width * delta)
    inertias = stage_inertias(n, width, delta)
    s = stations(problem, options.sections)
    line = unit_line(problem, s, NAME)
    if bending:
        span = problem.support.span_of(beam)
        factor = 192 if options.overhangs == "clamps" else 48
        increments = deflection_increments(n, law.mu_p * span**3 / (modulus * delta**2))
        increments[1:] *= 192 / factor
        # mm per N of half-load in each stage; the free sheets: 2·S³/(factor·E·n·b·δ³/12)
        compliance = np.append(increments / shears, 2 * span**3 / (factor * modulus * inertias[-1]))
        shear_per_load = 0.5  # the span's shear is half the machine force
        later = _clamped_shape(problem, s) if factor == 192 else _shape(problem, s)
    else:
        compliance = beam.length**3 / (3 * modulus * inertias)  # PEERS.md cantilever reduction
        shear_per_load = 1.0
        later = _shape(problem, s)
    first = _shape(problem, s)
    load = float(np.hypot(*problem.total_load))
    unit_shear = load * shear_per_load
    bounds = np.cumsum(shears)  # |Q| at the events
    knots = np.concatenate(([0.0], bounds))
    events = bounds / unit_shear if unit_shear > 0 else np.full(bounds.shape, math.inf)

    lam = [0.0]
    for a, b in legs(problem):
        lam += steps(a, b, options.points, [e * sign for e in events for sign in (1, -1)])
    lam = np.array(lam)
    q = np.abs(lam) * unit_shear
    done = np.clip(q[:, None] - knots[None, :], 0.0, np.append(shears, math.inf)[None, :])  # N per stage
    per_stage = done * compliance[None, :]  # mm per stage
    sign = np.sign(lam)[:, None]
    d_first, d_later = per_stage[:, 0], per_stage[:, 1:].sum(axis=1)
    theta = sign * (d_first[:, None] * first[0] + d_later[:, None] * later[0])
    y = sign * (d_first[:, None] * first[1] + d_later[:, None] * later[1])
    x = np.broadcast_to(s, y.shape).copy()
    slipped = np.sum(q[:, None] > bounds[None, :] * (1 + 1e-12), axis=1)
    code = np.where(slipped == 0, 0, np.where(slipped == len(bounds), 2, 1)).astype(np.int8)
    loaded = np.abs(line.Q) > 0
    result = Result(
        NAME, problem, s, lam, np.zeros(len(lam)), y[:, -1],
        fields={"theta": theta, "x": x, "y": y, "N": lam[:, None] * line.N, "Q": lam[:, None] * line.Q,
                "M": lam[:, None] * line.M, "state": np.where(loaded[None, :], code[:, None], 0).astype(np.int8)},
        q_slip=law.q_slip, q_max=law.q_max, first_slip=float(bounds[0] / shear_per_load),
        info={"options": dataclasses.asdict(options), "modulus_MPa": modulus})
    stage_stiffness = 1 / (shear_per_load * compliance)
    result.extras = {
        "event_loads_N": bounds / shear_per_load,
        "event_deflections_mm": np.cumsum(shears * compliance[:-1]),
        "stage_stiffness_N_per_mm": stage_stiffness,
        "jammed_stiffness_N_per_mm": float(stage_stiffness[0]),
        "unjammed_stiffness_N_per_mm": float(stage_stiffness[-1]),
        "range": float(stage_stiffness[0] / stage_stiffness[-1]),
        "slipped_interfaces": np.where(slipped == 0, 0, 2 * slipped - 1),
    }
    if problem.stations:
        result.flags.append("the sequential-slip model gives no through-height stress profiles; none were recorded")
    if progress is not None:
        progress(float(lam[-1]), "")
    result.info["run_time_s"] = time.perf_counter() - started
    return result


def _check(problem, options) -> bool:
    """True for three-point bending, False for the tip-loaded cantilever; UnsupportedFeatureError otherwise."""
    beam, support, loads = problem.beam, problem.support, problem.loads
    bending = len(support.noses(beam)) == 1  # three-point bending: one nose at mid-span
    if not (bending or support.cantilevered):
        raise UnsupportedFeatureError(NAME, f"support.type = '{support.type}'", "it covers three-point bending "
                                      "and the tip-loaded cantilever; use model 'classic' or 'layers'")
    if beam.layers % 2:
        raise UnsupportedFeatureError(NAME, f"an odd number of layers (n = {beam.layers})", "slip starts at a "
                                      "mid-height interface, which needs even n; use n ± 1 or model 'classic'")
    if not problem.is_monotonic:
        raise UnsupportedFeatureError(NAME, "a load path with reversals", "give a monotonic path such as [0, 1]; "
                                      "model 'classic' follows load cycles")
    if loads.has_distributed or loads.points or loads.tip_moment or loads.tip_force[0]:
        raise UnsupportedFeatureError(NAME, "distributed loads, point forces, tip moments or axial forces",
                                      "give load.force (three-point bending) or a transverse load.tip_force")
    if bending and options.overhangs == "clamps" and not support.has_overhangs(beam):
        raise UnsupportedFeatureError(NAME, "overhangs = 'clamps' on a beam without overhangs (span = length)",
                                      "set solver.overhangs = \"supports\"")
    return bending


def _clamped_shape(problem, s) -> tuple[np.ndarray, np.ndarray]:
    """`_shape` of the same beam clamped at the rollers under the machine force at the nose (the stuck overhangs
    as clamps). The line is integrated on the span alone, where the support moments' jumps sit at its ends, and
    is zero on the overhangs (unloaded and held flat by the clamps)."""
    beam, support = problem.beam, problem.support
    (nose,) = support.noses(beam)
    clamped = dataclasses.replace(problem, support=support.clamps(beam),
                                  loads=Loads(points=(PointLoad(nose, (0.0, problem.loads.force)),)),
                                  stations=(), profile_load_factors=())
    a, b = clamped.support.ends(beam)
    span = support.span_of(beam)
    inside = (s >= a - 1e-9 * span) & (s <= b + 1e-9 * span)
    theta, w = np.zeros_like(s), np.zeros_like(s)
    theta[inside], w[inside] = _shape(clamped, s[inside])
    return theta, w


def _shape(problem, s) -> tuple[np.ndarray, np.ndarray]:
    """(θ, w) of the unit elastic line of `problem`, scaled to a unit deflection along the load at the load point
    (mid-span or tip)."""
    line = unit_line(problem, s, NAME)
    (point,) = problem.point_loads
    w = float(np.interp(point.at, s, line.w))
    along = w * point.force[1] / abs(point.force[1]) if point.force[1] else 0.0
    if along == 0:
        return np.zeros_like(s), np.zeros_like(s)
    return line.theta / along, line.w / along
