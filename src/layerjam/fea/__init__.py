"""The `calculix` model: a 2D finite-element check of a layer jamming beam on any support with frictional
contact, solved by CalculiX ccx (2.20), geometrically linear (`geometry = "large"`: NLGEOM, the cantilever and
symmetric three-point bending on rigid frictionless rollers the stack slides over).

Each layer is its own mesh of bricks (a plane-stress slab, see `deck`); adjacent layers touch through
node-to-surface contact with a linear penalty and Coulomb friction μ; the vacuum pressure p acts on the top and
bottom faces, is applied first and held; supports hold node columns and point forces (y only) load node columns
(`problem.support.load_transfer`, see `deck`), ramped along the load path, or (`control = "displacement"`) the
load column's mean deflection is ramped through a load cell whose reaction is the load. See docs/fea.md for what a user
must know (scaling, defaults, limits).

Result: `tip_dx`, `tip_dy` (mm, mean of the nodes at s = L), `first_slip` (N, exact from the linear
pre-slip contact tractions, see `parse.first_slip`), fields `x`, `y` (mm, mean over the layers at each
node column), `theta` (rad, dy/dx, small rotations) and `state` (0 no interface slips at that x, 1 some, 2 all),
profiles of σ_xx and τ_xy (MPa) at the integration-point heights of the elements at each station.
extras: `friction_ratio` (per step, the largest |τ|/(μ·p_c) over slave nodes in contact; NaN for μ = 0),
`slip_fraction` (steps × interfaces, share of each interface's slave nodes that slip), `contact_pressure`: a dict
with `s` (mm, the node columns along the undeformed beam), `load_factor` (per step, as `result.load_factor`) and
`pressure` (MPa, steps × interfaces × columns; interface 0 is the lowest; the contact pressure ccx prints (CSTR)
at the slave nodes of the upper sheet's bottom face, mean over the two slab faces; 0 out of contact).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..capabilities import REGIMES, Capabilities, Claim
from ..cljm.section import SectionLaw
from ..errors import SolverError, UnsupportedFeatureError
from ..models import Model
from ..problem import Problem
from ..result import Result
from . import deck as deck_module
from . import parse as parse_module
from .options import FeaOptions
from .runner import MODEL as NAME
from .runner import run

#: a result whose friction ratio exceeds this is flagged
FRICTION_TOLERANCE = 1.02
#: largest rotation (rad) inside the scaled ccx model before the deformed-geometry contact artefact matters
ROTATION_LIMIT = 2e-4


def check_supported(problem: Problem, options: FeaOptions) -> None:
    """Raise UnsupportedFeatureError for what the FE model does not represent."""
    beam, loads = problem.beam, problem.loads
    if problem.pressure == 0:
        raise UnsupportedFeatureError(NAME, "load.pressure = 0 (unpressed sheets give the penalty contact nothing to "
                                      "start from)", "use model = \"layers\" or \"cljm\" for the unjammed stack")
    if options.geometry == "large" and not (problem.support.large_geometry or on_rollers(problem)):
        raise UnsupportedFeatureError(NAME, f"geometry 'large' with support.type = '{problem.support.type}'",
                                      "large deflections are run for the cantilever and for symmetric "
                                      "three-point bending on rollers only; other bending tests use "
                                      "geometry = 'small'")
    if not beam.is_straight:
        raise UnsupportedFeatureError(NAME, "initial curvature (beam.arc_radius / beam.initial_angle)",
                                      "the deck meshes a straight stack")
    if loads.has_distributed:
        raise UnsupportedFeatureError(NAME, "a distributed load (load.distributed)", "use a tip force")
    if loads.tip_moment != 0:
        raise UnsupportedFeatureError(NAME, "a tip moment (load.tip_moment)", "use a tip force")
    if any(point.force[0] != 0 for point in problem.point_loads):
        raise UnsupportedFeatureError(NAME, "an x point or tip force (load.tip_force[0], load.point_forces)",
                                      "only transverse (y) point forces are modelled")
    if options.control == "displacement":
        steps = np.diff(problem.path)
        if len(problem.point_loads) != 1 or problem.path[0] != 0 or not np.all(steps * steps[0] > 0):
            raise UnsupportedFeatureError(NAME, "control = 'displacement' with several point loads or an unloading "
                                          "path", "use control = 'force'")


def on_rollers(problem: Problem) -> bool:
    """Symmetric three-point bending with shared load transfer and overhangs (a roller under the stack's very end
    would let it slide off): the case run in large geometry on rigid frictionless rollers that the stack's bottom
    face slides over (`deck.roller_blocks`)."""
    support = problem.support
    return (len(support.noses(problem.beam)) == 1 and support.statically_determinate
            and support.has_overhangs(problem.beam)
            and support.load_transfer == "shared" and deck_module.is_symmetric(problem))


def contact_points(problem: Problem, s: np.ndarray, parsed) -> np.ndarray:
    """(steps, 2) arc lengths (mm) of the stack's bottom-face points on the two rollers: where the bottom face's
    x, x(s) + (h/2)·sin θ(s) of the mean column position, reaches each roller's x (each half monotonic)."""
    beam = problem.beam
    ends = problem.support.ends(beam)
    out = np.empty((len(parsed.x), 2))
    for step, (x, theta) in enumerate(zip(parsed.x, parsed.theta, strict=True)):
        bottom = x + beam.height / 2 * np.sin(theta)
        left, right = s <= beam.length / 2, s >= beam.length / 2
        out[step] = (np.interp(ends[0], bottom[left], s[left]), np.interp(ends[1], bottom[right], s[right]))
    return out


def solve(problem: Problem, options: FeaOptions | None = None, progress=None) -> Result:
    """Solve `problem` with ccx; `progress(load_factor, message)` is called while ccx runs."""
    options = options or FeaOptions()
    check_supported(problem, options)
    start = time.perf_counter()
    deck = deck_module.write(problem, options)
    watch = parse_module.LoadWatch(deck.cell_force, problem.path[-1]) if deck.cell_force else None
    output = run(deck.text, deck.load_factor, time_limit=options.time_limit, threads=options.threads,
                 progress=progress, keep=options.keep_files, watch=watch)  # stopped once the load is reached
    parsed = parse_module.parse(output.dat, deck, problem.profile_load_factors)
    if parsed.load_factor.size == 0:
        raise SolverError(NAME, 0.0, output.error or "ccx stopped before the first load step", "see the ccx log")
    if deck.cell_force:  # the curve ends where the load cell's reaction reaches the end of the path
        parsed = parse_module.cut(parsed, problem.path[-1])
    result = _result(problem, options, deck, parsed, output, start)
    if abs(parsed.load_factor[-1] - problem.path[-1]) > 1e-9:
        why = output.error or ("the prescribed deflection was reached first; raise solver.target_deflection"
                               if deck.cell_force else "ccx stopped before the end of the load path")
        raise SolverError(NAME, float(parsed.load_factor[-1]), why, "see docs/fea.md (where the runs stop)",
                          partial=result)
    return result


def _result(problem: Problem, options: FeaOptions, deck, parsed, output, start: float) -> Result:
    """The Result of a parsed ccx run (up to where ccx got)."""
    law = SectionLaw.of(problem)
    flags = []
    ratio = parsed.friction_ratio
    if np.any(ratio > FRICTION_TOLERANCE):
        flags.append(f"friction law violated: |τ|/(μ·p_c) reaches {np.nanmax(ratio):.3f} > {FRICTION_TOLERANCE} "
                     f"(first at load factor {parsed.load_factor[np.argmax(ratio > FRICTION_TOLERANCE)]:.4g}); "
                     "not trustworthy, refine solver.max_increment or raise solver.stick_slope")
    rotation = float(np.nanmax(np.abs(parsed.theta), initial=0.0)) / deck.length_scale
    if options.geometry == "small" and rotation > ROTATION_LIMIT:
        flags.append(f"rotations inside the ccx model reach {rotation:.2g} rad > {ROTATION_LIMIT:g}: contact on the "
                     "deformed geometry couples the layers artificially; raise solver.stiffness_scale")
    rolling = {"contact_s": contact_points(problem, deck.x, parsed)} if deck.rollers else {}
    return Result(
        model=NAME, problem=problem, s=deck.x.copy(), load_factor=parsed.load_factor, tip_dx=parsed.tip_dx,
        tip_dy=parsed.tip_dy,
        fields={"x": parsed.x, "y": parsed.y, "theta": parsed.theta, "state": parsed.state},
        profiles=parsed.profiles, q_slip=law.q_slip, q_max=law.q_max,
        first_slip=parsed.first_slip * float(np.hypot(*problem.total_load)),
        extras={"friction_ratio": ratio, "slip_fraction": parsed.slip_fraction,
                "contact_pressure": {"s": deck.x.copy(), "load_factor": parsed.load_factor.copy(),
                                     "pressure": parsed.pressure}, **rolling}, flags=flags,
        info={"run_time_s": time.perf_counter() - start, "ccx_time_s": output.seconds,
              "increments": output.increments, "options": dataclasses.asdict(options),
              "elements": (len(deck.x) - 1) * problem.beam.layers * options.elements_per_layer,
              **({"workdir": str(output.workdir)} if output.workdir else {})},
    )


CAPABILITIES = Capabilities(
    large_geometry=frozenset({"cantilever", "three_point"}), large_rollers=frozenset({"three_point"}),
    loads=frozenset({"tip_force", "point_forces", "force"}),
    unpressed=False, surface=True, axial=False, speed=2, reference=True,
    trust=(Claim(frozenset(REGIMES), "docs/VALIDATION.md: an independent FE check with frictional contact in small "
                 "deflections (docs/fea.md)", geometries=frozenset({"small"})),
           Claim(frozenset({"full jamming"}), "docs/VALIDATION.md, 'Large deflections': NLGEOM is a check before first "
                 "slip only (docs/fea.md)", supports=frozenset({"cantilever"}), geometries=frozenset({"large"}))))
MODEL = Model(name=NAME, options_type=FeaOptions, solve=solve,
              summary="CalculiX 2D FE with frictional contact between layers (any support; "
                      "NLGEOM for the cantilever and three-point bending on rollers)", capabilities=CAPABILITIES)

__all__ = ["MODEL", "FeaOptions", "solve", "check_supported"]
