"""The small-geometry mesh of the layer-wise model: the chord-free element (a jammed stack is the monolithic beam,
a frictionless one n free sheets, at the default mesh on every support), the remaining error bound (l_e/(2a))² of
slipped sheets, and the automatic element count (docs/layers.md, "Mesh convergence")."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from layerjam import cases
from layerjam.layers import LayersOptions
from layerjam.layers.mesh import mesh_error, shear_span
from layerjam.layers.options import AUTO_ELEMENTS, AUTO_MESH_ERROR

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SECTION = dict(width=20.0, height=5.0, youngs_modulus=755.0)


def deflection(problem, **options):
    return lj.solve(problem, "layers", LayersOptions(**{"geometry": "small", **options})).deflection[-1]


def beam(layers, friction, length=100.0):
    return lj.Beam(length=length, layers=layers, friction=friction, **SECTION)


def stiffness_factor(problem, free: bool) -> float:
    """Deflection per unit load per 1/EI of the closed form of `problem`'s support (mm³), EI of the solid section
    (jammed) or of n free sheets."""
    support, length = problem.support, problem.beam.length
    if isinstance(support, lj.Cantilever):
        factor = length**3 / 3
    elif isinstance(support, lj.Clamped):
        factor = length**3 / 192
    elif isinstance(support, lj.FourPointBending):
        span = support.span_of(problem.beam)
        a = (span - support.load_span) / 2
        factor = a**2 * (3 * span - 4 * a) / 12  # at the noses: two of F/2 at a from the rollers
    else:
        factor = support.span_of(problem.beam) ** 3 / 48
    b, h, n = problem.beam.width, problem.beam.height, problem.beam.layers
    inertia = n * b * (h / n) ** 3 / 12 if free else b * h**3 / 12
    return factor / (problem.beam.youngs_modulus * inertia)


def problems(layers, friction):
    force = lj.Loads(force=-1.0)
    yield lj.Problem(beam=beam(layers, friction, 40.0), pressure=0.1, loads=lj.Loads(tip_force=(0.0, -1.0)))
    yield lj.Problem(beam=beam(layers, friction), pressure=0.1, loads=force, support=lj.ThreePointBending())
    yield lj.Problem(beam=beam(layers, friction, 180.0), pressure=0.1, loads=force,
                     support=lj.ThreePointBending(span=100.0))  # overhangs, as Caruso's strip
    yield lj.Problem(beam=beam(layers, friction), pressure=0.1, loads=force,
                     support=lj.FourPointBending(span=90.0, load_span=30.0))
    clamped = lj.load_case(EXAMPLES / "clamped.toml").problem  # a central point force
    yield lj.Problem(beam=beam(layers, friction), pressure=0.1, loads=clamped.loads, support=clamped.support)


@pytest.mark.parametrize("layers", [10, 20])
@pytest.mark.parametrize("free", [False, True])
def test_default_mesh_meets_the_closed_forms_on_every_support(layers, free):
    """Jammed (μ = 1e4, the stick law's compliance about 1e-4) the stack is the monolithic beam, frictionless (μ = 0)
    n free sheets: cantilever F·L³/(3EI), three-point F·S³/(48EI) without and with overhangs, four-point, clamped
    at both ends F·L³/(192EI), all within 0.2 % at the default mesh (200 elements; 448 to 896 with the old element
    were not enough for the clamped span)."""
    for problem in problems(layers, 0.0 if free else 1e4):
        load = 1e-3 if free else 1.0  # the frictionless stack below its small-geometry range either way
        problem = dataclasses.replace(problem, path=(0.0, load))
        assert LayersOptions().element_count(problem) == AUTO_ELEMENTS
        closed = load * float(np.hypot(*problem.total_load)) * stiffness_factor(problem, free)
        assert abs(deflection(problem, steps=1)) / closed - 1 == pytest.approx(0.0, abs=2e-3), problem.support


STRAIGHT = [p for p in sorted(EXAMPLES.glob("*.toml")) if lj.load_case(p).problem.beam.is_straight]


@pytest.mark.parametrize("path", STRAIGHT, ids=lambda p: p.stem)
def test_every_example_jammed_at_the_default_mesh_matches_four_times_finer(path):
    """Every example with a straight beam (the model rejects an arc) jammed (μ = 1e4): the default mesh within
    0.2 % of four times as many elements."""
    problem = lj.load_case(path).problem
    jammed = dataclasses.replace(problem, beam=dataclasses.replace(problem.beam, friction=1e4), path=(0.0, 1.0))
    count = LayersOptions().element_count(jammed)
    coarse, fine = (deflection(jammed, elements=e, steps=1) for e in (count, 4 * count))
    assert coarse == pytest.approx(fine, rel=2e-3)


def test_slipped_sheets_error_is_second_order_within_its_bound():
    """Frictionless cantilever (n = 10, a = L): the only mesh error left, the slip kept linear inside an element,
    stiffens the sheets' chord mode; it is second order and equals (1 − 1/n²)·(l_e/(2a))² (measured: 0.99 of the
    bound, to 2e-5)."""
    problem = lj.Problem(beam=beam(10, 0.0, 40.0), pressure=0.1, loads=lj.Loads(tip_force=(0.0, -1e-3)))
    closed = 1e-3 * stiffness_factor(problem, True)
    errors = np.array([1 - abs(deflection(problem, elements=e, steps=1)) / closed for e in (10, 20, 40)])
    assert np.all(errors > 0)
    assert errors[:-1] / errors[1:] == pytest.approx(4.0, rel=0.05)
    bound = np.array([mesh_error(40.0 / e, 40.0) for e in (10, 20, 40)])
    assert errors == pytest.approx((1 - 1 / 10**2) * bound, rel=1e-3)


def test_large_geometry_has_no_chord_mode():
    """The co-rotational mesh (linear θ) has none either: 200 elements within 1e-5 of 800 for n = 25."""
    problem = cases.paper_fea(25, 2.0)
    coarse, fine = (deflection(problem, geometry="large", elements=e, steps=2) for e in (200, 800))
    assert coarse == pytest.approx(fine, rel=1e-5)
    assert LayersOptions(geometry="large").element_count(problem) == AUTO_ELEMENTS


@pytest.mark.parametrize("problem, span", [(cases.paper_fea(10), 40.0), (cases.paper_fea(25), 40.0),
                                           (cases.paper_experiment(), 100.0), (cases.caruso_strip(), 50.0)])
def test_automatic_count_meets_its_bound(problem, span):
    """`elements = 0` (the default): the fewest elements, at least 200, with (l_e/(2a))² ≤ 2e-3: 200 on the paper's
    cases, whatever n (Caruso's strip took 805 with the old element)."""
    length = problem.beam.length
    assert shear_span(problem) == span
    options = LayersOptions()
    assert options.elements == 0 and options.element_count(problem) == AUTO_ELEMENTS
    assert mesh_error(length / AUTO_ELEMENTS, span) <= AUTO_MESH_ERROR
    assert LayersOptions(elements=123).element_count(problem) == 123


CARUSO_FINE = 1600


@pytest.mark.slow
def test_caruso_strip_default_slipping():
    """Caruso's strip at 9 N (half slipping, 1.5 × first slip): the default mesh within 0.5 % of 1600 elements
    (measured +0.42 %: the slip fronts' resolution; the old element's 805 were +0.15 %, its 200 +0.33 %)."""
    problem = cases.caruso_strip(9.0)
    default = deflection(problem, steps=12)
    assert default == pytest.approx(deflection(problem, elements=CARUSO_FINE, steps=12), rel=5e-3)
