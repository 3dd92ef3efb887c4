"""Sanity checks as caveats: each fires on its input and not on the paper's cases."""

import math

import numpy as np
import pytest

import layerjam as lj
from layerjam.cljm import CljmOptions

PAPER_CASES = [lj.paper_fea(10, 5.5), lj.paper_fea(25, 5.5), lj.paper_experiment(4.0)]


def beam(**changes):
    values = dict(length=80.0, width=15.0, height=3.0, layers=15, youngs_modulus=4000.0, friction=0.35)
    return lj.Beam(**{**values, **changes})


def problem(pressure=0.07, force=1.2, **changes):
    return lj.Problem(beam=beam(**changes), pressure=pressure, loads=lj.Loads(tip_force=(0.0, -force)))


@pytest.mark.parametrize("case", PAPER_CASES, ids=["fea_n10", "fea_n25", "experiment"])
def test_no_caveat_on_the_papers_cases(case):
    assert case.caveats == []
    strong = lj.Problem(beam=lj.Beam(**{**case.beam.__dict__, "strength": 1000.0}), pressure=case.pressure,
                        loads=case.loads)
    result = lj.solve(strong, "cljm", CljmOptions(geometry="large"))
    assert not [f for f in result.flags if "strength" in f or "passes" in f]


@pytest.mark.parametrize("kwargs, words", [
    (dict(pressure=0.2), "above one atmosphere"),
    (dict(pressure=60.0), "did you mean 60 kPa"),
    (dict(pressure=60000.0), "looks like pascals"),
    (dict(youngs_modulus=3e9), "looks like pascals"),
    (dict(height=0.2), "height of the whole stack"),
    (dict(pressure=0.0), "unjammed stack"),
])
def test_each_input_caveat_fires_on_its_input(kwargs, words):
    assert not any(words in note for note in problem().caveats)
    assert any(words in note for note in problem(**kwargs).caveats)


def test_stress_above_strength_is_noted_with_the_result():
    from layerjam.verdict import peak_stress

    weak = lj.solve(problem(strength=20.0), "cljm", CljmOptions())
    strong = lj.solve(problem(strength=500.0), "cljm", CljmOptions())
    assert any("exceeds beam.strength = 20 MPa" in f for f in weak.flags)
    assert not any("strength" in f for f in strong.flags)
    # fully slipped at the clamp: 15 free sheets of 0.2 mm share M = P·L (small geometry): 6·P·L/(n·b·δ²)
    small = lj.solve(problem(strength=500.0), "cljm", CljmOptions(geometry="small"))
    assert peak_stress(small) == pytest.approx(6 * 1.2 * 80 / (15 * 15 * 0.2**2), rel=1e-6)


def moment_problem(turns: float):
    """A solid-like stack (high friction) curled by a tip moment to `turns` full turns at the tip (M = θ·EI/L)."""
    b = beam(friction=10.0, layers=2, height=1.0, length=100.0, width=10.0)
    moment = 2 * math.pi * turns * b.youngs_modulus * b.solid_inertia / b.length
    return lj.Problem(beam=b, pressure=0.1, loads=lj.Loads(tip_moment=moment))


def test_self_intersection_of_polylines():
    """Crossings are found whatever the turning; a curve that turns through less than π never crosses (the quick
    answer), one that turns further is tested pair by pair: a spiral does not cross, a loop does."""
    from layerjam.verdict import _self_intersects

    t = np.linspace(0.0, 1.0, 401)
    for turning, crosses in ((0.9 * math.pi, False), (1.5 * math.pi, False), (2.3 * math.pi, True)):
        circle = (np.sin(turning * t), 1 - np.cos(turning * t))  # a circular arc turning through `turning`
        assert _self_intersects(*circle) is crosses
    spiral = np.exp(0.3 * 4 * math.pi * t)  # radius growing while it turns twice
    assert not _self_intersects(spiral * np.cos(4 * math.pi * t), spiral * np.sin(4 * math.pi * t))
    assert not _self_intersects(t, np.zeros_like(t)) and not _self_intersects(np.r_[t, t[-1]], np.r_[t, 0 * t[-1]])


def test_shape_through_itself_or_behind_the_clamp_is_noted():
    for turns, words in ((1.15, "passes through itself"), (0.6, "passes behind the clamp")):
        result = lj.solve(moment_problem(turns), "cljm", CljmOptions(formulation="paper"))
        assert np.max(result.fields["theta"][-1]) == pytest.approx(2 * math.pi * turns, rel=0.02)
        assert any(words in f for f in result.flags), result.flags
    result = lj.solve(moment_problem(0.4), "cljm", CljmOptions(formulation="paper"))
    assert not [f for f in result.flags if "passes" in f]


@pytest.mark.parametrize("model, options", [("cljm", CljmOptions(geometry="small")),
                                            ("cljm", CljmOptions(geometry="small", formulation="continuum")),
                                            ("layers", None)])
def test_pressure_zero_is_the_stack_of_free_sheets(model, options):
    p = problem(pressure=0.0, force=0.01)
    result = lj.solve(p, model, options)
    free = 0.01 * p.beam.length**3 / (3 * p.beam.youngs_modulus * p.beam.free_layers_inertia)
    assert result.deflection[-1] == pytest.approx(free, rel=1e-3)
    paper = lj.solve(p, "cljm", CljmOptions(geometry="small", formulation="paper"))
    assert np.isfinite(paper.deflection[-1])  # solves (the paper's CLJM does not tend to free sheets: docs/cljm.md)


def test_bending_tests_with_overhangs_trust_only_layers_past_first_slip_and_raise_no_false_caveat():
    """Caruso's strip: the continuum models are marked untrusted past first slip (the stuck overhangs), `run`
    says to use layers, and the straight overhangs are no self-intersection (collinear stretches)."""
    from layerjam.cases import caruso_strip
    from layerjam.compare import advice, trusted

    problem = caruso_strip(9.0)
    finite_n = lj.solve(problem, "cljm", CljmOptions(geometry="small"))
    stack = lj.solve(problem, "layers")
    assert trusted(finite_n, "full jamming", 0.3) and not trusted(finite_n, "half slipping", 0.6)
    assert trusted(stack, "half slipping", 0.6) and 'model = "layers"' in advice(finite_n)
    paper = lj.solve(problem, "cljm", CljmOptions(geometry="small", formulation="paper"))
    assert not any("itself" in f for f in paper.flags + finite_n.flags + stack.flags)


def test_the_continuum_model_is_not_trusted_where_its_section_law_does_not_hold():
    """Past first slip: in large geometry with the local shear measure or the vacuum law alone (the default
    outboard measure with the curvature law is trusted), and under a distributed load."""
    from layerjam.capabilities import features
    from layerjam.compare import advice, trusted

    local = lj.solve(lj.paper_fea(10, 5.5), "cljm", {"shear_measure": "local"})
    assert not trusted(local, local.regime) and 'model = "cljm" with its default options' in advice(local)
    assert trusted(local, "full jamming", load_factor=3.0 / 5.5)
    vacuum = lj.solve(lj.paper_fea(10, 5.5), "cljm", {"contact_pressure": "vacuum"})
    assert not vacuum.trusted and "vacuum law" in advice(vacuum)
    default = lj.solve(lj.paper_fea(10, 5.5), "cljm")
    assert default.info["options"]["shear_measure"] == "outboard" and trusted(default, default.regime)
    beam = lj.paper_fea(10).beam
    uniform = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(distributed=(0.0, -0.28)))
    assert not features(uniform).single_force and features(lj.paper_fea(10)).single_force
    spread = lj.solve(uniform, "cljm", CljmOptions(geometry="small"))
    assert spread.regime != "full jamming" and "distributed load" in advice(spread)
