"""The classic model: the jammed bound (I_j = b·h³/12), the unjammed bound (I_u = n·b·δ³/12, n free sheets) and the
bilinear curve between them, for every support.

Up to the first-slip load the beam follows the jammed bound; beyond it every further load increment is carried by
the free sheets. On a load reversal the interfaces stick again, so the beam unloads at the jammed stiffness, and
slips the other way once the load has changed by twice the first-slip load (a frictional slider: the stick range
is centred on the back load X, which slipping drags along). For two sheets under a tip load this is the exact
rigid-plastic closed form (docs/peers.md); for more sheets it is the classic bilinear reading, whose curve after
first slip bounds the real one from below in stiffness. Small rotations, a straight beam, dead loads.

State: 0 in every section while the interfaces stick (before the first slip, or after a reversal), 1 at the steps
reached by slipping. `extras`: jammed/unjammed stiffness (N/mm, load over load-point deflection), their ratio
`range` (n²), the inertias (mm⁴), the first-slip shear force (N) and the back load factor X per step.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..cljm.section import SectionLaw
from ..result import Result
from ..schedule import legs, steps
from .bounds import first_slip_shear, stations, unit_line

NAME = "classic"


def solve(problem, options, progress=None) -> Result:
    """The classic bilinear curve of `problem` along its load path (load factors), with deflection lines."""
    started = time.perf_counter()
    beam = problem.beam
    s = stations(problem, options.sections)
    line = unit_line(problem, s, NAME)
    law = SectionLaw.of(problem)
    e, jammed, free = beam.youngs_modulus, beam.solid_inertia, beam.free_layers_inertia
    q_first = first_slip_shear(law)
    peak = float(np.max(np.abs(line.Q)))
    yield_factor = q_first / peak if peak > 0 else math.inf  # load factor of the first slip

    factors, backs, states = [0.0], [0.0], [0]
    for a, b in legs(problem):
        back = backs[-1]
        up = b > a
        event = back + yield_factor if up else back - yield_factor
        for lam in steps(a, b, options.points, (event,)):
            new = max(back, lam - yield_factor) if up else min(back, lam + yield_factor)
            states.append(int(new != back))
            factors.append(lam)
            backs.append(new)
            back = new
    lam, back = np.array(factors), np.array(backs)

    # deflection line: λ on the jammed beam plus the slipped part X on the difference of the two bounds
    bending = (lam / jammed + back * (1 / free - 1 / jammed)) / e
    axial = lam / (e * beam.area)
    theta, x, y = line.positions(bending[:, None], axial[:, None])
    work = float(np.trapezoid(line.M**2, s)) / e  # N·mm: ∫M²/E ds of the unit loads
    slipped = np.abs(np.diff(back))  # zero throughout when no load makes a shear force (yield_factor = inf)
    friction = yield_factor * slipped if math.isfinite(yield_factor) else np.zeros_like(slipped)
    dissipated = np.concatenate(([0.0], np.cumsum(friction))) * work * (1 / free - 1 / jammed)
    result = Result(
        NAME, problem, s, lam, x[:, -1] - beam.length, y[:, -1],
        fields={"theta": theta, "x": x, "y": y, "N": lam[:, None] * line.N, "Q": lam[:, None] * line.Q,
                "M": lam[:, None] * line.M, "state": np.repeat(np.array(states, dtype=np.int8)[:, None], len(s), 1)},
        q_slip=law.q_slip, q_max=law.q_max, dissipated=dissipated,
        info={"options": dataclasses.asdict(options)})
    load = float(np.hypot(*problem.total_load))
    result.first_slip = yield_factor * load if math.isfinite(yield_factor) else math.inf
    k_jammed = _stiffness(result, line, e * jammed)
    result.extras = {"jammed_stiffness_N_per_mm": k_jammed, "unjammed_stiffness_N_per_mm": k_jammed * free / jammed,
                     "range": jammed / free, "jammed_inertia_mm4": jammed, "unjammed_inertia_mm4": free,
                     "first_slip_shear_N": q_first, "back_load_factor": back}
    if problem.stations:
        result.flags.append("the classic bounds give no through-height stress profiles; none were recorded")
    if progress is not None:
        progress(float(lam[-1]), "")
    result.info["run_time_s"] = time.perf_counter() - started
    return result


def _stiffness(result: Result, line, rigidity: float) -> float:
    """Load over load-point deflection (N/mm) of the elastic beam of bending stiffness `rigidity` (N·mm²) at load
    factor 1, measured the way `Result.deflection` measures it."""
    theta, x, y = line.positions(np.array([[0.0], [1 / rigidity]]), np.zeros((2, 1)))
    probe = Result(NAME, result.problem, line.s, np.array([0.0, 1.0]), x[:, -1] - line.s[-1], y[:, -1],
                   fields={"x": x, "y": y})
    return float(probe.load[1] / probe.deflection[1]) if probe.deflection[1] else math.nan
