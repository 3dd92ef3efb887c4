"""One right answer from every door: the planner's `model = "auto"` against the layer-wise model on every support,
the declared trust backed by measurement, and the same number through run, compare, sweep and lj.solve."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import layerjam as lj
from layerjam import models
from layerjam.capabilities import REGIMES, features
from layerjam.cli import main
from layerjam.planner import first_slip_factor, plan

LEVELS = (0.25, 0.5, 0.75, 1.0)
STACK = lj.Beam(length=100, width=20, height=3, layers=6, youngs_modulus=10000, friction=0.35)


def _problem(support, loads, beam=STACK, pressure=0.06):
    return lj.Problem(beam=beam, pressure=pressure, loads=loads, support=support, profile_load_factors=LEVELS)


#: the cases of the issue and one of every support, each loaded past full slip
CASES = {
    "four_point": _problem(lj.FourPointBending(span=100, load_span=40), lj.Loads(force=-4.0)),
    "three_point_overhangs": _problem(lj.ThreePointBending(span=70), lj.Loads(force=-6.0)),
    "clamped": _problem(lj.Clamped(), lj.Loads(points=(lj.PointLoad(50, (0, -8.0)),))),
    "several_forces": _problem(lj.SimplySupported(), lj.Loads(points=(lj.PointLoad(30, (0, -1.7)),
                                                                     lj.PointLoad(60, (0, -2.1))))),
    "distributed": _problem(lj.SimplySupported(), lj.Loads(distributed=(0.0, -0.06))),
    "off_centre_force": _problem(lj.SimplySupported(), lj.Loads(points=(lj.PointLoad(30, (0, -4.0)),))),
}


@pytest.fixture(scope="module")
def solved():
    """(auto, layers) results of every case (the same result where auto chose layers)."""
    out = {}
    for name, problem in CASES.items():
        auto = lj.solve(problem)
        out[name] = (auto, auto if auto.model == "layers" else lj.solve(problem, "layers"))
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_the_default_is_within_2_percent_of_layers_past_full_slip(solved, name):
    auto, stack = solved[name]
    assert stack.regime == "full slipping", name  # the case reaches every regime
    for a in LEVELS:
        assert auto.deflection_at(a) == pytest.approx(stack.deflection_at(a), rel=0.02), (name, a, auto.label)
    assert plan(CASES[name]).covers_path and auto.trusted == stack.trusted, (name, auto.flags)


def test_the_continuum_model_is_chosen_only_where_it_holds(solved):
    """A declared claim of trust that the numbers do not back (e.g. finite-n on four-point bending, −58 % past
    slip) makes auto pick it and the test above go red; here: auto picks cljm on the clamped beam with a central
    force, layers on the others past first slip, and cljm on four-point bending below first slip."""
    chosen = {name: auto.model for name, (auto, _) in solved.items()}
    assert chosen == {"four_point": "layers", "three_point_overhangs": "layers", "clamped": "cljm",
                      "several_forces": "layers", "distributed": "layers", "off_centre_force": "layers"}
    below = dataclasses.replace(CASES["four_point"], loads=lj.Loads(force=-1.0))
    assert first_slip_factor(below) > 1  # the path stays below first slip
    assert plan(below).model == "cljm" and "below" in plan(below).reason


def test_finite_n_is_off_where_it_is_not_trusted():
    """What the trust data encodes, measured: the continuum section law past slip on four-point bending and under
    an off-centre force is far from the stack (so a claim there would be wrong)."""
    for name in ("four_point", "off_centre_force"):
        problem = CASES[name]
        finite = lj.solve(problem, "cljm")
        assert finite.trusted is False
        stack = lj.solve(problem, "layers")
        assert abs(finite.deflection_at(1.0) / stack.deflection_at(1.0) - 1) > 0.1, name


def test_layers_without_a_geometry_key_is_the_default_geometry_on_a_cantilever():
    problem = lj.paper_fea(10, 4.0)
    assert plan(problem, "layers").geometry == "large" == plan(problem).geometry
    assert plan(problem, "layers", {"geometry": "auto"}).options == plan(problem, "layers").options
    from layerjam.layers import LayersOptions

    options = LayersOptions(geometry="auto", contact_pressure="curvature")
    direct = models.get("layers").solve(plan(problem).solved_problem, options)  # the model resolves 'auto' alike
    assert direct.deflection[-1] == pytest.approx(lj.solve(problem, "layers").deflection[-1], rel=1e-12)
    text = ('[beam]\nlength = 40\nwidth = 20\nheight = 5\nlayers = 10\nyoungs_modulus = 300\nfriction = 0.5\n'
            '[load]\npressure = 0.1\ntip_force = [0, -4]\n[solver]\nmodel = "layers"\n')
    case = lj.config.parse_case(text)
    assert case.plan.geometry == "large"


def test_every_regime_is_covered_by_evidence():
    """Every claim of every model names its evidence, and the auto candidates are ordered by speed."""
    for name in models.names():
        caps = models.declared(name)
        for claim in caps.trust:
            assert claim.evidence and set(claim.regimes) <= set(REGIMES), name
    assert [n for n in models.names() if models.declared(n).auto] == ["cljm", "layers"]



def test_auto_falls_back_to_the_most_trusted_model_and_marks_it():
    """Where no auto candidate is trusted over the whole path (a curved gripper finger bent past slip with the
    paper's vacuum law: no model here is trusted past slip with it in large geometry), auto takes the one trusted in
    most regimes, says why, and the answer is not trusted."""
    from pathlib import Path

    from layerjam.config import load_case

    problem = load_case(Path(__file__).parents[1] / "examples" / "gripper_arc.toml").problem
    vacuum = {"contact_pressure": "vacuum"}
    chosen = plan(problem, options=vacuum)
    assert not chosen.covers_path
    assert "no model is trusted over the whole path here" in chosen.reason
    for name in (n for n in models.names() if models.declared(n).auto):
        try:
            other = plan(problem, name, vacuum)
        except lj.errors.LayerjamError:
            continue
        assert not other.covers_path and len(other.trusted_regimes) <= len(chosen.trusted_regimes), name
    result = lj.solve(problem, options=vacuum)
    assert result.regime != "full jamming" and result.trusted is False, result.regime


@pytest.mark.parametrize("name", list(CASES))
def test_the_planners_first_slip_is_the_models_first_slip_on_every_support(solved, name):
    """`first_slip_factor` (elastic redundants included) decides whether a path stays jammed: it equals the
    layer-wise model's first slip on every support (to 0.5 %: the layer-wise interfaces' finite stick stiffness
    relieves the shear within a few sheet thicknesses of a free end, +0.34 % under the distributed load, whose
    shear peaks there)."""
    problem = CASES[name]
    expected = first_slip_factor(problem) * math.hypot(*problem.total_load)
    assert solved[name][1].first_slip == pytest.approx(expected, rel=5e-3), name

# -- onsets: one meaning in every model ---------------------------------------------------------------------
def test_first_slip_is_the_same_in_every_model_and_geometry():
    """The FEA case (n = 10) loaded to 3 N, below its first slip at 3.333 N: every model predicts it."""
    problem = lj.paper_fea(10, 3.0)
    values = {spec: lj.solve(problem, spec, options).first_slip for spec, options in
              (("cljm", {"geometry": "small"}), ("cljm", {"geometry": "large"}), ("layers", {"geometry": "small"}),
               ("layers", {"geometry": "large"}), ("classic", None))}
    for spec, value in values.items():
        assert value == pytest.approx(10 / 3, rel=2e-3), (spec, value)


def test_a_tip_moment_alone_never_slips_in_any_model():
    import warnings

    problem = lj.Problem(beam=lj.paper_fea(10, 1.0).beam, pressure=0.1, loads=lj.Loads(tip_moment=-200.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in ("cljm", "layers", "classic"):
            result = lj.solve(problem, name)
            assert result.first_slip == math.inf and result.full_slip == math.inf, name


def test_full_slip_is_the_marker_and_the_summary():
    from layerjam.export import summary
    from layerjam.plot import onsets

    result = lj.solve(lj.paper_fea(10, 5.5), "cljm", {"geometry": "small"})
    assert result.full_slip == pytest.approx(result.extras["full_slip"])  # the section law's, within the path
    first, full = onsets(result)
    assert full[1] == pytest.approx(abs(result.full_slip)) and first[1] == pytest.approx(result.first_slip)
    assert summary(result)["full_slip_N"] == pytest.approx(result.full_slip)
    assert result.full_slip != pytest.approx(result.q_max)  # Q_max is the section law's shear, not a load


def test_the_drawn_curve_marks_the_onsets_of_the_result():
    """The figures draw `compare.refined` curves, solved again with more steps: their ○ and ◆ are the result's
    onsets (a layer-wise solve alone records no full-slip load; layerjam.verdict settles it)."""
    from layerjam.compare import refined
    from layerjam.plot import onsets

    result = lj.solve(lj.paper_fea(10, 5.5), "layers", {"geometry": "small"})
    first, full = onsets(refined(result))
    assert full is not None and full[1] == pytest.approx(abs(result.full_slip))
    assert first[1] == pytest.approx(result.first_slip)


# -- plausibility ----------------------------------------------------------------------------------------------
def test_a_small_geometry_answer_beyond_half_the_beam_is_not_trusted():
    problem = lj.paper_experiment(4.0)
    result = lj.solve(problem, "cljm", {"geometry": "small"})
    assert abs(result.deflection[-1]) > problem.beam.length / 2
    assert result.trusted is False
    assert any("small geometry cannot hold" in f for f in result.flags)
    from layerjam.compare import deflection_table

    row = deflection_table([result], [1.0], result)[0]
    assert row[f"{result.label} trusted"] is False
    early = deflection_table([result], [0.1], result)[0]
    assert early[f"{result.label} trusted"] is True


# -- the doors --------------------------------------------------------------------------------------------------
FINGER = """
[beam]
length = "80 mm"
width = "15 mm"
height = "3 mm"
layers = 15
youngs_modulus = "4 GPa"
friction = 0.35
[load]
pressure = "70 kPa"
tip_force = ["0 N", "-1.5 N"]
"""
THREE_POINT = """
[beam]
length = "100 mm"
width = "20 mm"
height = "3 mm"
layers = 12
youngs_modulus = "2 GPa"
friction = 0.35
[support]
type = "three_point"
[load]
pressure = "60 kPa"
force = "-2.2 N"
"""


@pytest.mark.parametrize("text", [FINGER, THREE_POINT], ids=["cantilever", "three_point"])
def test_the_doors_agree(tmp_path, text):
    """run, compare (its auto row), a one-design sweep and lj.solve give the same deflection at the case's load."""
    case = tmp_path / "case.toml"
    case.write_text(text, encoding="utf-8")
    parsed = lj.load_case(case)
    direct = lj.solve(parsed.problem).deflection_at(1.0)
    assert main(["run", str(case), "--out", str(tmp_path / "run"), "--no-figures"]) == 0
    ran = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert ran["deflection_mm"] == pytest.approx(direct, rel=1e-9)
    assert ran["plan"]["requested"] == "auto" and ran["trusted"] is True
    assert main(["compare", str(case), "--models", "auto,layers", "--out", str(tmp_path / "cmp"),
                 "--no-figures"]) == 0
    auto_summary = next((tmp_path / "cmp").glob("auto*summary.json"))
    compared = json.loads(auto_summary.read_text())
    assert compared["deflection_mm"] == pytest.approx(direct, rel=1e-9)
    table = lj.sweep(parsed.problem, {"pressure": [parsed.problem.pressure]}, workers=1)
    assert table["deflection_mm"].iloc[0] == pytest.approx(direct, rel=1e-9)
    assert bool(table["trusted"].iloc[0])
    # fit: the same plan (model and options), its curve landing on the measured loads too: the same deflection to
    # the step dependence of large geometry (1e-9 where the section law is secant: small geometry)
    from layerjam.design.fitting import _model_for

    model, options, _ = _model_for(parsed.problem, None, None, None)
    assert (model.name, dataclasses.replace(options, energy=None)) == (parsed.plan.model, parsed.plan.options)
    levels = dataclasses.replace(parsed.problem, profile_load_factors=(0.37, 0.81, 1.0))
    fitted = model.solve(levels, options)
    tolerance = 1e-9 if parsed.plan.geometry == "small" else 1e-6
    assert fitted.deflection[fitted.step_at(1.0)] == pytest.approx(direct, rel=tolerance)


def test_compare_marks_the_issue_four_point_case_as_not_trusted(tmp_path, capsys):
    """finite-n on four-point bending past first slip: no ✓ (the old rule counted it as uniform shear)."""
    result = lj.solve(CASES["four_point"], "cljm")
    from layerjam.compare import trusted

    assert not trusted(result, "half slipping", 0.75) and trusted(result, "full jamming", 0.1)


# -- advice -------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["four_point", "off_centre_force"])
def test_advice_applied_is_accepted_and_trusted(name):
    from layerjam.compare import advice

    problem = CASES[name]
    result = lj.solve(problem, "cljm")
    hint = advice(result)
    assert hint and 'model = "layers"' in hint
    better = lj.solve(problem, "layers")
    assert better.trusted and advice(better) is None


def test_a_geometry_is_advised_only_where_a_model_has_it():
    """Small geometry past what it may take: 'use geometry = "large"' on a cantilever, never on two supports."""
    cantilever = lj.solve(lj.paper_fea(10, 5.5), "cljm", {"geometry": "small"})
    assert any('use geometry = "large"' in f for f in cantilever.flags)
    beam = dataclasses.replace(STACK, length=100.0)
    bent = lj.solve(_problem(lj.ThreePointBending(), lj.Loads(force=-12.0), beam=beam), "layers")
    notes = [f for f in bent.flags if "small geometry cannot hold" in f]
    assert notes and all("large" not in n.split(";")[-1] or "no model" in n for n in notes)
    assert features(bent.problem).support == "three_point"
    for n in models.names():
        assert models.declared(n).refusal(features(bent.problem), "large") is not None
    assert np.isfinite(bent.deflection[-1])


def _same_plan(a, b) -> bool:
    first = a.first_slip_factor == b.first_slip_factor or (math.isnan(a.first_slip_factor)
                                                           and math.isnan(b.first_slip_factor))
    return first and (a.problem, a.model, a.options, a.label, a.reason, a.trusted_regimes, a.requested) == (
        b.problem, b.model, b.options, b.label, b.reason, b.trusted_regimes, b.requested)


@pytest.mark.parametrize("model, options", [("auto", None), ("auto", {"geometry": "small"}), ("cljm", {}),
                                            ("layers", {"steps": 20}), ("cljm:continuum", {"geometry": "auto"})])
def test_a_memo_gives_the_plans_of_the_planner(model, options):
    """A sweep's chunk plans its designs with one memo (what a plan resolves from the Features is resolved once):
    every plan equals the planner's own, where the Features change from design to design too (p = 0, μ = 0, a
    point force, a cycle, a curved beam, several supports)."""
    base = _problem(lj.Cantilever(), lj.Loads(tip_force=(0, -2.0)))
    designs = [base, dataclasses.replace(base, pressure=0.03), dataclasses.replace(base, pressure=0.0),
               dataclasses.replace(base, beam=dataclasses.replace(STACK, friction=0.0)),
               dataclasses.replace(base, beam=dataclasses.replace(STACK, layers=12, height=6)),
               dataclasses.replace(base, loads=lj.Loads(tip_force=(0, -200.0))),
               dataclasses.replace(base, loads=lj.Loads(points=(lj.PointLoad(60, (0, -2.0)),))),
               dataclasses.replace(base, path=(0.0, 1.0, -1.0)),
               dataclasses.replace(base, beam=dataclasses.replace(STACK, arc_radius=300.0)),
               *CASES.values(), base]
    memo = {}
    for problem in designs:
        try:
            alone = plan(problem, model, options)
        except lj.LayerjamError as exc:
            with pytest.raises(type(exc), match=None) as caught:
                plan(problem, model, options, memo)
            assert str(caught.value) == str(exc)
            continue
        assert _same_plan(plan(problem, model, options, memo), alone), problem
    assert 1 < len(memo) < len(designs)  # designs shared resolutions, and different Features got their own
