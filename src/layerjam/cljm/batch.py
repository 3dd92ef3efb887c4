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
    from ..result import initial_stiffness
    from ..statics import centre_line, internal_forces
    from . import formulations

    beam, loads = problem.beam, problem.loads
    form = formulations.make(problem, options)
    s = np.linspace(0.0, beam.length, options.sections)
    ds = np.diff(s)
    theta0 = beam.theta0(s)
    x0, y0 = centre_line(s, theta0)
    _, Q, M = internal_forces(s, theta0, x0, y0, loads, 1.0, None)
    alpha = load_factors[:, None]
    q_eff = np.abs(alpha * Q[None, :] - 0.0) / 1.0
    kappa = 0.0 + (alpha * M[None, :] - 0.0) * form.secant_compliance(q_eff)
    theta = theta0 + _cumulative_rows(kappa, ds)
    rot = theta - theta0
    tip_dy = y0[-1] + _cumulative_rows(np.cos(theta0) * rot, ds)[:, -1] - y0[-1]
    tip_dx = x0[-1] - _cumulative_rows(np.sin(theta0) * rot, ds)[:, -1] - x0[-1]
    fx, fy = loads.tip_force
    deflection = (tip_dx * fx + tip_dy * fy) / np.hypot(fx, fy)
    load = load_factors * loads.tip_force_magnitude
    first, full = form.first_onset, form.extras["q_full"]  # |Q| = the tip force all along a cantilever
    return Measures(load_factors, load, deflection, float(first), float(full),
                    initial_stiffness(load, deflection, first))


def _cumulative_rows(f: np.ndarray, ds: np.ndarray) -> np.ndarray:
    """layerjam.statics.cumulative applied to every row of a 2-D array (the same sums in the same order)."""
    out = np.empty_like(f, dtype=float)
    out[:, 0] = 0.0
    np.cumsum((f[:, 1:] + f[:, :-1]) * (0.5 * ds), axis=1, out=out[:, 1:])
    return out
