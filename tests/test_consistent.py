"""The consistent formulation, its finite-n variant, and unloading/cycles in every continuum formulation."""

import numpy as np
import pytest

from conftest import exact_integral
from layerjam import paper_fea
from layerjam.cljm import CljmOptions, solve
from layerjam.cljm.consistent import ConsistentLaw, DiscreteLaw
from layerjam.cljm.section import SectionLaw
from layerjam.errors import InputError

CONSISTENT = dict(geometry="small", formulation="consistent")
DISCRETE = dict(CONSISTENT, discrete_layers=True)


def test_full_jamming_equals_the_paper_formulation():
    problem = paper_fea(10, 3.0, stations=(1.0, 20.0), profile_load_factors=(0.5, 1.0))
    for geometry in ("small", "large"):
        paper = solve(problem, CljmOptions(geometry=geometry, formulation="paper"))
        for extra in (dict(), dict(discrete_layers=True)):
            other = solve(problem, CljmOptions(geometry=geometry, formulation="consistent", **extra))
            assert other.fields["state"].max() == 0
            np.testing.assert_allclose(other.deflection_at(1.0), paper.deflection_at(1.0), rtol=1e-12)
            np.testing.assert_allclose(other.deflection_at(0.5), paper.deflection_at(0.5), rtol=1e-9)
            for p, o in zip(paper.profiles, other.profiles, strict=True):
                np.testing.assert_allclose(o.tau, p.tau, atol=1e-12)
                np.testing.assert_allclose(o.sigma, p.sigma, atol=1e-9)


def test_consistent_slip_boundary_is_the_block_parabola():
    law = ConsistentLaw(SectionLaw(20, 5, 25, 0.5, 0.1), 300.0)
    assert float(law.slip_boundary(4.0)) == pytest.approx(1.0)  # MODEL-NOTES: 1.0 mm at 4 N
    assert law.q_full == pytest.approx(0.05 * 20 * (5 - 2 * 0.2 / 3))
    q = np.linspace(0, 6, 601)
    assert np.all(np.diff(law.slip_boundary(q)) >= 0)
    # the secant stiffness keeps M = M_J of Eq. 12: S = 1/(E·I_b)
    y_s = 1.0
    assert float(law.secant_compliance(4.0)) == pytest.approx(1 / (300 * 20 / 12 * (5 + y_s) * (5 - 2 * y_s) ** 2))


@pytest.mark.parametrize("make", [ConsistentLaw, DiscreteLaw])
@pytest.mark.parametrize("layers", [2, 3, 10, 25])
def test_shear_integrates_to_q(make, layers):
    law = make(SectionLaw(20, 5, layers, 0.5, 0.1), 300.0)
    delta = 5 / layers
    breaks = np.arange(-2.5, 2.5 + 1e-9, delta)  # every interface: the layer-wise τ is smooth between them
    for q in (1.0, 3.4, 3.9, 4.4, 4.9, 5.5, 8.0, -4.2):
        y_s = float(law.slip_boundary(q))
        total = exact_integral(lambda y, ll=law, qq=q: ll.shear_stress(qq, y) * 20, -2.5, 2.5,
                               breaks=np.concatenate((breaks, [-y_s, y_s])))
        assert total == pytest.approx(q, rel=1e-9)
        # |τ| ≤ μp wherever sheets meet: every interface of the stack, every height of the continuum
        y = breaks[1:-1] if make is DiscreteLaw else np.linspace(-2.5, 2.5, 2001)
        assert np.max(np.abs(law.shear_stress(q, y))) <= 0.05 * (1 + 1e-9) or abs(q) > law.q_full


def test_discrete_onsets_match_the_layer_wise_slip_sequence(reference_data):
    """The OpenSees stack (n = 10) starts slipping new interfaces at 3.34, 3.55, 3.91, 4.31 and 4.92 N."""
    law = DiscreteLaw(SectionLaw(20, 5, 10, 0.5, 0.1), 300.0)
    data = np.loadtxt(reference_data / "opensees_paper_fea_n10.csv", delimiter=",", skiprows=1)
    force, slipped = data[:, 0], data[:, 2]
    onsets = [force[np.argmax(slipped >= count)] for count in (200, 600, 1000, 1400, 1800)]
    np.testing.assert_allclose(law.onsets, onsets, atol=0.011)


def test_discrete_variant_matches_the_opensees_curve(reference_data):
    data = np.loadtxt(reference_data / "opensees_paper_fea_n10.csv", delimiter=",", skiprows=1)
    levels = (3.0, 3.5, 3.8, 4.0, 4.2, 4.5, 5.0, 5.5)
    problem = paper_fea(10, 5.5, profile_load_factors=tuple(f / 5.5 for f in levels[:-1]))
    result = solve(problem, CljmOptions(**DISCRETE))
    for f in levels:
        assert result.deflection_at(f / 5.5) == pytest.approx(np.interp(f, data[:, 0], data[:, 1]), rel=5e-3)


@pytest.mark.parametrize("options", [CONSISTENT, DISCRETE, dict(geometry="small")])
@pytest.mark.parametrize("layers", [10, 25])
def test_masing_cycle(options, layers):
    """Path 0 → 1 → 0 → −1 → 0 → 1 at 4 N: residual = d_max − 2·d_virgin(F/2); the loop closes on itself."""
    problem = paper_fea(layers, 4.0, path=(0, 1, 0, -1, 0, 1), profile_load_factors=(0.5,))
    result = solve(problem, CljmOptions(**options))
    d, lf = result.tip_deflection, result.load_factor
    peak = result.step_at(1.0)
    unloaded = peak + int(np.argmax(lf[peak:] == 0))
    d_max, d_virgin = d[peak], result.deflection_at(0.5)
    exact = 1e-9 if options.get("formulation") == "consistent" else 1e-3  # the tangent law has step errors
    assert d[unloaded] == pytest.approx(d_max - 2 * d_virgin, rel=1e-2)
    assert d[result.step_at(-1.0)] == pytest.approx(-d_max, rel=exact)
    assert d[-1] == pytest.approx(d_max, rel=exact)


@pytest.mark.parametrize("options", [CONSISTENT, DISCRETE])
def test_energy_balance_over_cycles(options):
    problem = paper_fea(25, 4.0, path=(0, 1, 0, -1, 0, 1, 0, -1, 0, 1))
    result = solve(problem, CljmOptions(**options))
    work, stored, friction = (result.extras["external_work"], result.extras["stored_energy"], result.dissipated)
    assert np.all(np.diff(friction) >= -1e-4 * friction.max())  # friction only dissipates
    ends = np.flatnonzero(result.load_factor == 1.0)
    np.testing.assert_allclose(stored[ends], stored[ends[0]], rtol=1e-6)  # stabilised cycles
    per_cycle = np.diff(friction[ends])
    np.testing.assert_allclose(per_cycle, per_cycle[0], rtol=1e-6)
    # the loop area of the force–deflection curve is the friction work of the cycle
    i, j = ends[0], ends[1]
    area = abs(np.trapezoid(result.tip_force[i:j + 1], result.tip_deflection[i:j + 1]))
    assert area == pytest.approx(per_cycle[0], rel=2e-3)
    assert work[-1] == pytest.approx(stored[-1] + friction[-1], rel=1e-12)


def test_paper_formulation_stores_more_energy_than_the_loads_put_in():
    """A finding, not a feature: Eq. 10's stresses with Eq. 9's y_s are softer than Eq. 20's stiffness."""
    result = solve(paper_fea(10, 4.0, path=(0, 1, 0)), CljmOptions(geometry="small", formulation="paper"))
    assert result.dissipated[result.step_at(1.0)] < 0


def test_options_of_one_formulation_are_rejected_with_the_other():
    with pytest.raises(InputError, match="solver.inertia"):
        CljmOptions(formulation="consistent", inertia="blocks")
    with pytest.raises(InputError, match="solver.discrete_layers"):
        CljmOptions(formulation="paper", discrete_layers=True)


def test_cost_no_more_than_the_paper_formulation():
    """Steps past the first slip (before it the paper formulation jumps over the fully jammed steps)."""
    problem = paper_fea(25, 4.5)

    def slipping_steps(result):
        return int(np.sum(result.load_factor > result.first_slip / 4.5))

    paper = slipping_steps(solve(problem, CljmOptions(geometry="small", formulation="paper")))
    for options in (CONSISTENT, DISCRETE):
        assert slipping_steps(solve(problem, CljmOptions(**options))) <= paper


def test_consistent_large_geometry_solid_limit_is_the_elastica():
    """The secant path's shape iteration (and Newton) reproduces the elastica of a stuck stack."""
    from test_cljm import elastica_tip, solid_beam

    problem = solid_beam((0.0, -60.0))
    beam = problem.beam
    x_tip, y_tip = elastica_tip(60.0, beam.length, beam.youngs_modulus * beam.solid_inertia)
    for extra in (dict(), dict(discrete_layers=True)):
        result = solve(problem, CljmOptions(formulation="consistent", **extra))
        assert beam.length + result.tip_dx[-1] == pytest.approx(x_tip, rel=5e-3)
        assert result.tip_dy[-1] == pytest.approx(y_tip, rel=5e-3)


@pytest.mark.parametrize("loads", [dict(tip_force=(0.0, -4.0)), dict(distributed=(0.0, -0.08))])
def test_fully_slipped_stack_in_large_geometry(loads):
    """Past full slip the stack is n² times softer than the solid: Newton on the shape must take over and the
    answer must not depend on the step size. (The local shear measure: with the outboard mean of Q the sections of
    the tip-loaded stack stay half slipping at 4 N, while the layer-wise model's clamp sections slip fully.)"""
    from layerjam import Loads, Problem, paper_experiment

    problem = Problem(beam=paper_experiment().beam, pressure=0.06, loads=Loads(**loads))
    options = dict(formulation="consistent", discrete_layers=True, shear_measure="local")
    coarse = solve(problem, CljmOptions(**options))
    fine = solve(problem, CljmOptions(max_rotation_step=0.01, max_step=0.01, **options))
    assert coarse.fields["state"][-1].max() == 2
    assert -coarse.tip_dy[-1] > 0.3 * problem.beam.length  # a genuinely large deflection
    assert coarse.tip_dy[-1] == pytest.approx(fine.tip_dy[-1], rel=2e-3)
    assert coarse.tip_dx[-1] == pytest.approx(fine.tip_dx[-1], rel=5e-3)
