"""The small-geometry mesh of the layer-wise model: its error in full jamming, (n·l_e/(2a))², the chord mode of
the Hermite elements over linear u_i (docs/layers.md, "Mesh convergence"), and the automatic element count."""

import numpy as np
import pytest

import layerjam as lj
from layerjam import cases
from layerjam.layers import LayersOptions
from layerjam.layers.mesh import mesh_error, shear_span
from layerjam.layers.options import AUTO_ELEMENTS, AUTO_MESH_ERROR


def deflection(problem, **options):
    return lj.solve(problem, "layers", LayersOptions(**options)).deflection[-1]


@pytest.mark.parametrize("layers", [10, 20])  # n = 5: 200/400 ratio 4.2, the chord mode no longer dominates
def test_full_jamming_error_is_the_chord_mode_estimate(layers):
    """Stuck FEA stack (2 N, below first slip): the error is second order, finer is closer, and equals
    (n·l_e/(2a))² within 3 % of itself (a = L) once the reference's own error is added back."""
    problem = cases.paper_fea(layers, 2.0)
    fine = 1600
    ref = deflection(problem, elements=fine, steps=1)
    own = mesh_error(layers, 40.0 / fine, 40.0)  # the reference's own error
    errors = np.array([deflection(problem, elements=e, steps=1) / ref - 1 for e in (100, 200, 400)]) + own
    assert np.all(errors > 0) and np.all(np.diff(errors) < 0)
    assert errors[:-1] / errors[1:] == pytest.approx(4.0, rel=0.03)  # second order
    assert errors == pytest.approx([mesh_error(layers, 40.0 / e, 40.0) for e in (100, 200, 400)], rel=0.03)


def test_large_geometry_has_no_chord_mode():
    """The co-rotational mesh (linear θ) has no such error: 200 elements within 1e-5 of 800 for n = 25."""
    problem = cases.paper_fea(25, 2.0)
    coarse, fine = (deflection(problem, geometry="large", elements=e, steps=2) for e in (200, 800))
    assert coarse == pytest.approx(fine, rel=1e-5)
    assert LayersOptions(geometry="large").element_count(problem) == AUTO_ELEMENTS


@pytest.mark.parametrize("problem, span, count", [
    (cases.paper_fea(10), 40.0, 200), (cases.paper_fea(25), 40.0, 280), (cases.paper_experiment(), 100.0, 224),
    (cases.caruso_strip(), 50.0, 805)])
def test_automatic_count_meets_its_error(problem, span, count):
    """`elements = 0` (the default): the fewest elements, at least 200, with (n·l_e/(2a))² ≤ 2e-3."""
    n, length = problem.beam.layers, problem.beam.length
    assert shear_span(problem) == span
    options = LayersOptions()
    assert options.elements == 0 and options.element_count(problem) == count
    assert mesh_error(n, length / count, span) <= AUTO_MESH_ERROR
    assert count == AUTO_ELEMENTS or mesh_error(n, length / (count - 1), span) > AUTO_MESH_ERROR
    assert LayersOptions(elements=123).element_count(problem) == 123


CARUSO_FINE = 1600  # 0.11 mm elements: (20·0.1125/100)² = 5e-4 of their own


def test_caruso_strip_default_within_three_per_mille_of_a_fine_mesh():
    """Caruso's strip jammed (3 N, first slip at 6 N): the default mesh (805 elements) within 0.3 % of 1600
    uniform elements and above them (the chord mode is a compliance); the old default of 200 was 3.1 % above."""
    problem = cases.caruso_strip(3.0)
    default = lj.solve(problem, "layers", LayersOptions(steps=1))
    assert default.info["elements"] == 805
    ref = deflection(problem, elements=CARUSO_FINE, steps=1)
    assert 0 < default.deflection[-1] / ref - 1 < 3e-3
    assert deflection(problem, elements=200, steps=1) / ref - 1 > 0.03


@pytest.mark.slow
def test_caruso_strip_default_slipping():
    """Caruso's strip at 9 N (half slipping, 1.5 × first slip): the default mesh within 0.3 % of 1600 elements."""
    problem = cases.caruso_strip(9.0)
    default = deflection(problem, steps=12)
    assert default == pytest.approx(deflection(problem, elements=CARUSO_FINE, steps=12), rel=3e-3)
