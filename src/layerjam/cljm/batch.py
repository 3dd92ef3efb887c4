"""The continuum solver's batch path: the curve of a straight cantilever under a tip force in small geometry with
the finite-n or continuum formulation (a secant law κ = M·S(|Q|), so every step at once with the solver's own
operations, equal to the step-by-step solver to rounding; tests/test_sweep.py). Sweeps use it for speed.
Units: N, mm."""

from __future__ import annotations

import numpy as np

from ..measures import Measures


def applies(problem, model_name: str, options) -> bool:
    """Whether `curve` gives the same curve as the solver: the consistent formulations in small geometry
    (a secant law κ = M·S(|Q|), no step-size dependence) on a straight cantilever under a tip force alone along
    a monotonic path, without energy, under the vacuum contact law (the curvature law's limits follow κ)."""
    loads = problem.loads
    return (model_name == "cljm" and options.formulation in ("continuum", "finite_n")
            and options.geometry == "small" and options.contact_pressure == "vacuum"
            and problem.support.cantilevered and not loads.points
            and problem.beam.is_straight and not loads.has_distributed and loads.tip_moment == 0
            and problem.is_monotonic and not options.energy)


def curve(problem, options, load_factors: np.ndarray) -> Measures:
    """The solver's curve at `load_factors` (the load factors it lands on, which in small geometry with a
    secant law do not depend on the design), all steps at once with the solver's own operations."""
    return curves([(problem, options)], load_factors)[0]


def curves(designs, load_factors: np.ndarray) -> list[Measures]:
    """`curve` of every (problem, options) of `designs` at the same `load_factors`: the section law's secant
    compliance S(α|Q|) per design, the geometry's integrals once per length, sections and force. On a straight
    cantilever under a tip force |Q| is the same at every section, so κ(α, s) = α·M(s)·S(α|Q|) and the tip
    rotation-weighted integrals are α·S times those of M (the solver's trapezoid sums, factored)."""
    from ..result import initial_stiffness
    from . import formulations

    alpha = np.asarray(load_factors, dtype=float)
    shared, out = {}, []
    for problem, options in designs:
        beam, loads = problem.beam, problem.loads
        key = (beam.length, options.sections, loads.tip_force)
        if key not in shared:
            shared[key] = _geometry(problem, options.sections)
        q, unit_dx, unit_dy = shared[key]
        form = formulations.make(problem, options)
        scale = alpha * form.secant_compliance(np.abs(alpha * q))
        fx, fy = loads.tip_force
        deflection = (scale * unit_dx * fx + scale * unit_dy * fy) / np.hypot(fx, fy)
        load = alpha * loads.tip_force_magnitude
        per_shear = loads.tip_force_magnitude / q  # load per |Q|: 1 for a transverse tip force
        first, full = form.first_onset * per_shear, form.extras["q_full"] * per_shear
        out.append(Measures(alpha, load, deflection, float(first), float(full),
                            initial_stiffness(load, deflection, first)))
    return out


def _geometry(problem, sections: int) -> tuple[float, float, float]:
    """|Q| (N) at load factor 1, the same at every section, and the tip displacements (mm) per unit α·S:
    ∫ −sin θ0 ∫M and ∫ cos θ0 ∫M by the trapezoid rule (layerjam.statics.cumulative)."""
    from ..statics import centre_line, cumulative, internal_forces

    s = np.linspace(0.0, problem.beam.length, sections)
    theta0 = problem.beam.theta0(s)
    x0, y0 = centre_line(s, theta0)
    _, Q, M = internal_forces(s, theta0, x0, y0, problem.loads, 1.0, None)
    rot = cumulative(M, s)
    return float(np.abs(Q[0])), float(-cumulative(np.sin(theta0) * rot, s)[-1]), float(
        cumulative(np.cos(theta0) * rot, s)[-1])
