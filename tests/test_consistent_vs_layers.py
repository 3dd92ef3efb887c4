"""The consistent formulation and its finite-n variant against the project's layer-wise model (paper FEA case,
geometry "small"): monotonic curves and a load cycle."""

import numpy as np
import pytest

import layerjam as lj
from layerjam.cljm import CljmOptions, solve
from layerjam.cljm.consistent import DiscreteLaw
from layerjam.cljm.section import SectionLaw

CONSISTENT = CljmOptions(geometry="small", formulation="consistent")
DISCRETE = CljmOptions(geometry="small", formulation="consistent", discrete_layers=True)


def landing(n: int, loads, peak: float, **fields):
    return lj.paper_fea(n, peak, profile_load_factors=tuple(f / peak for f in loads), **fields)


def layer_wise(problem):
    return lj.solve(problem, "layers", lj.models.get("layers").options_type(geometry="small"))


def test_consistent_tracks_the_stack_for_many_layers():
    """n = 25: within 3 % from Q_slip to 45 % of the way to μpb(h − 2δ/3) (4.0 N), within 6 % up to 60 %."""
    n, peak = 25, 4.5
    q_slip, q_full = 10 / 3, 0.05 * 20 * (5 - 2 * 0.2 / 3)
    near = [q_slip + f * (q_full - q_slip) for f in (0.05, 0.15, 0.25, 0.35, 0.45)]
    far = [q_slip + f * (q_full - q_slip) for f in (0.5, 0.55, 0.6)]
    problem = landing(n, near + far, peak)
    reference, consistent = layer_wise(problem), solve(problem, CONSISTENT)
    for loads, tolerance in ((near, 0.03), (far, 0.06)):
        for f in loads:
            a = f / peak
            assert consistent.deflection_at(a) == pytest.approx(reference.deflection_at(a), rel=tolerance), f


@pytest.mark.parametrize("n", [10, 25])
def test_finite_n_variant_within_one_percent_away_from_onsets(n):
    onsets = DiscreteLaw(SectionLaw(20, 5, n, 0.5, 0.1), 300.0).onsets
    loads = [f for f in np.arange(3.0, 5.45, 0.1) if np.min(np.abs(f / onsets - 1)) > 0.03]
    problem = landing(n, loads, 5.5)
    reference, finite = layer_wise(problem), solve(problem, DISCRETE)
    for f in loads:
        a = f / 5.5
        assert finite.deflection_at(a) == pytest.approx(reference.deflection_at(a), rel=1e-2), f


@pytest.mark.parametrize("n, options", [(25, CONSISTENT), (10, DISCRETE), (25, DISCRETE)])
def test_load_cycle_against_the_stack(n, options):
    """Path 0 → 1 → 0 → −1 → 0 → 1 at 4 N: Masing residual within 1 %, loop area within 5 % of the stack's."""
    problem = lj.paper_fea(n, 4.0, path=(0, 1, 0, -1, 0, 1), profile_load_factors=(0.5,))
    result, reference = solve(problem, options), layer_wise(problem)
    for r in (result, reference):
        lf, d = r.load_factor, r.tip_deflection
        peak = r.step_at(1.0)
        unloaded = peak + int(np.argmax(lf[peak:] == 0))
        assert d[unloaded] == pytest.approx(d[peak] - 2 * r.deflection_at(0.5), rel=1e-2)

    def loop_area(r):
        start = r.step_at(1.0)
        return abs(np.trapezoid(r.tip_force[start:], r.tip_deflection[start:]))

    assert loop_area(result) == pytest.approx(loop_area(reference), rel=0.05)
    assert result.dissipated[-1] - result.dissipated[result.step_at(1.0)] == pytest.approx(loop_area(result), rel=2e-3)


@pytest.mark.parametrize("n, elements", [(10, 200), (25, 800)])
def test_full_jamming_agrees_with_the_continuum_model(n, elements):
    """Below Q_slip the stack is the solid beam: layer-wise and CLJM within 1e-3 (n = 25 needs a finer mesh)."""
    problem = lj.paper_fea(n, 3.0, profile_load_factors=(0.5,))
    options = lj.models.get("layers").options_type(geometry="small", elements=elements)
    stack, continuum = lj.solve(problem, "layers", options), solve(problem, CljmOptions(geometry="small"))
    for a in (0.5, 1.0):
        assert stack.deflection_at(a) == pytest.approx(continuum.deflection_at(a), rel=1e-3)
