"""What a model asks a support (its holds, redundants, overhangs, noses, clamps, uniform shear) against hand values,
that no model tests a support's class or type, and solved curves of every model family kept to 1e-12 through
the refactoring that put the support mathematics on the Support types."""

import ast
import pathlib

import pytest

import layerjam as lj
from layerjam.classic import ClassicOptions
from layerjam.classic import solve as classic
from layerjam.cljm import CljmOptions
from layerjam.cljm import solve as cljm
from layerjam.sequential import SequentialOptions
from layerjam.sequential import solve as sequential

BEAM = lj.Beam(100.0, 20.0, 5.0, 10, 300.0, 0.5)
TIP = lj.Loads(tip_force=(0.0, -6.0))
SPAN = 80.0  # mm: overhangs of 10 mm on the 100 mm beam


def test_the_cantilever_is_one_clamp_at_the_origin_with_large_geometry():
    support = lj.Cantilever()
    assert support.cantilevered and support.large_geometry and support.statically_determinate
    assert support.holds == ("w", "theta", "u") and support.redundants == ()
    assert support.ends(BEAM) == (0.0,)
    assert support.overhangs(BEAM) == (0.0, 0.0) and not support.has_overhangs(BEAM)
    assert support.noses(BEAM) == ()
    assert support.clamps(BEAM) is support
    assert support.constraints(BEAM) == (lj.Constraint(0.0, ("w", "theta", "u"), "all"),)


@pytest.mark.parametrize("support", [lj.SimplySupported(span=SPAN), lj.ThreePointBending(span=SPAN),
                                     lj.FourPointBending(span=SPAN, load_span=30.0), lj.Clamped(span=SPAN)])
def test_two_supports_have_small_geometry_overhangs_and_clamps(support):
    assert not support.cantilevered and not support.large_geometry
    assert support.ends(BEAM) == (10.0, 90.0)
    assert support.overhangs(BEAM) == (10.0, 10.0) and support.has_overhangs(BEAM)
    assert support.clamps(BEAM) == lj.Clamped(span=SPAN)
    clamped = support.type == "clamped"
    assert support.holds == (("w", "theta", "u") if clamped else ("w",))
    assert support.redundants == (("M_a", "M_b") if clamped else ())
    assert support.statically_determinate is not clamped


def test_overhangs_vanish_when_the_span_is_the_length():
    """Span = length (the default) has no overhangs, nor has one shorter by 1e-13 of it (rounding)."""
    for span in (None, 100.0, 100.0 * (1 - 1e-13)):
        support = lj.ThreePointBending(span=span)
        assert not support.has_overhangs(BEAM), span
    assert lj.ThreePointBending(span=100.0 - 1e-9).has_overhangs(BEAM)
    assert lj.SimplySupported().overhangs(BEAM) == (0.0, 0.0)


def test_noses_are_the_test_machines_only():
    assert lj.ThreePointBending(span=SPAN).noses(BEAM) == (50.0,)
    assert lj.FourPointBending(span=SPAN, load_span=30.0).noses(BEAM) == (35.0, 65.0)
    for support in (lj.Cantilever(), lj.SimplySupported(span=SPAN), lj.Clamped(span=SPAN)):
        assert support.noses(BEAM) == (), support.type


def test_rollers_take_a_surface_load_on_the_bottom_sheet_and_clamps_on_all():
    for support, sheets in ((lj.SimplySupported(span=SPAN, load_transfer="surface"), "bottom"),
                            (lj.ThreePointBending(span=SPAN, load_transfer="surface"), "bottom"),
                            (lj.Clamped(span=SPAN, load_transfer="surface"), "all"),
                            (lj.SimplySupported(span=SPAN), "all")):
        assert {c.sheets for c in support.constraints(BEAM)} == {sheets}, support
        assert [c.s for c in support.constraints(BEAM)] == [10.0, 90.0]


def point(at, fy=-1.0):
    return lj.PointLoad(at, (0.0, fy))


@pytest.mark.parametrize("support, loads, uniform", [
    (lj.Cantilever(), TIP, True),
    (lj.Cantilever(), lj.Loads(tip_force=(0.0, -6.0), tip_moment=10.0), True),
    (lj.Cantilever(), lj.Loads(tip_moment=10.0), True),
    (lj.Cantilever(), lj.Loads(points=(point(40.0),)), True),
    (lj.Cantilever(), lj.Loads(tip_force=(0.0, -6.0), points=(point(40.0),)), False),
    (lj.Cantilever(), lj.Loads(distributed=(0.0, -0.1)), False),
    (lj.ThreePointBending(span=SPAN), lj.Loads(force=-10.0), True),
    (lj.FourPointBending(span=SPAN, load_span=30.0), lj.Loads(force=-10.0), False),  # no shear between the noses
    (lj.SimplySupported(span=SPAN), lj.Loads(points=(point(30.0),)), True),
    (lj.SimplySupported(span=SPAN), lj.Loads(points=(point(30.0), point(30.0, -2.0))), True),
    (lj.SimplySupported(span=SPAN), lj.Loads(points=(point(30.0), point(60.0))), False),
    (lj.SimplySupported(span=SPAN), lj.Loads(distributed=(0.0, -0.1)), False),
    (lj.Clamped(span=SPAN), lj.Loads(points=(point(50.0),)), True),
])
def test_uniform_shear(support, loads, uniform):
    assert support.uniform_shear(BEAM, loads) is uniform


MODELS = ("statics.py", "kinematics.py", "schedule.py", "cljm", "classic", "sequential")
SUPPORT_CLASSES = {"Cantilever", "Clamped", "SimplySupported", "ThreePointBending", "FourPointBending"}


def test_no_model_tests_a_support_class_or_type():
    """The models import no support class and never read `.type` of anything (a support's case-file name)."""
    root = pathlib.Path(lj.__file__).parent
    files = [p for name in MODELS for p in ([root / name] if name.endswith(".py") else (root / name).glob("*.py"))]
    for path in files:
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert not SUPPORT_CLASSES & {a.name for a in node.names}, f"{path.name}:{node.lineno}"
            if isinstance(node, ast.Compare) and isinstance(node.left, ast.Attribute):
                assert node.left.attr != "type", f"{path.name}:{node.lineno}"


def case(length, support, path=(0.0, 1.0), **loads):
    return lj.Problem(lj.Beam(length, 20.0, 5.0, 10, 300.0, 0.5), 0.1, lj.Loads(**loads), support, path=path)


#: name: (model, problem, options, [accepted steps + 1, deflection at the middle step and at the last one (mm),
#: Σ M (N·mm), Σ θ (rad), Σ y (mm) over the sections at the last step]) from main before the refactoring
CURVES = {
    "cljm cantilever large finite-n": (
        cljm, case(100.0, lj.Cantilever(), tip_force=(0.0, -6.0)), CljmOptions(),
        [32, 33.91672391272103, 61.73458685995044, -82151.33036500672, -274.5516437895279, -10346.513421722859]),
    "cljm cantilever large paper cycle": (
        cljm, case(100.0, lj.Cantilever(), tip_force=(0.0, -6.0), path=(0, 1, -1, 0.5)),
        CljmOptions(formulation="paper"),
        [159, -2.856871910627776, 9.981689009774632, -59648.19668112139, -40.10735488284688, -1492.5034764345608]),
    "cljm cantilever small continuum q": (
        cljm, case(100.0, lj.Cantilever(), distributed=(0.0, -0.05)), CljmOptions(geometry="small",
                                                                                   formulation="continuum"),
        [20, 5.02595283160705, 36.51193724253623, -33458.43749999956, -315.75364292975144, -14644.190107570164]),
    "cljm three-point": (
        cljm, case(100.0, lj.ThreePointBending(span=80.0), force=-20.0), CljmOptions(),
        [37, 66.5593500000001, 187.73150000000004, 64400.0, 0.0, -34847.41150000003]),
    "cljm four-point restrained": (
        cljm, case(100.0, lj.FourPointBending(span=80.0, load_span=30.0), force=-20.0),
        CljmOptions(overhangs="restrain"),
        [38, 4.757687629245472, 12.29142011390887, 15221.822541966423, 0.0, -2734.451371402877]),
    "cljm three-point restrained paper": (
        cljm, case(100.0, lj.ThreePointBending(span=80.0), force=-20.0),
        CljmOptions(overhangs="restrain", formulation="paper"),
        [19, 1.157390860058211, 2.2239876850131663, 21466.666666666588, 0.0, -386.0780172871196]),
    "cljm simply supported q": (
        cljm, case(80.0, lj.SimplySupported(), distributed=(0.0, -0.2)), CljmOptions(),
        [33, 0.8712129796054563, 3.8095772990629952, 42666.40000000024, 0.0, -1523.830919625198]),
    "cljm clamped point": (
        cljm, case(100.0, lj.Clamped(span=80.0), points=(lj.PointLoad(40.0, (0.0, -30.0)),)), CljmOptions(),
        [46, 24.402420057751844, 69.59260549547956, 1203.4560349560143, -0.9405171298993196, -11706.018620718512]),
    "cljm clamped q paper": (
        cljm, case(80.0, lj.Clamped(), distributed=(0.0, -0.4)), CljmOptions(formulation="paper"),
        [196, 0.17215803434589122, 0.5144613200877126, 6478.573580645224, 0.0, -205.7845280350847]),
    "classic four-point cycle": (
        classic, case(100.0, lj.FourPointBending(span=80.0, load_span=30.0), force=-20.0, path=(0, 1, -1)),
        ClassicOptions(), [13, 156.33193750000004, -156.33193750000004, -55000.0, 0.0, 35178.85250000001]),
    "classic clamped": (
        classic, case(100.0, lj.Clamped(span=80.0), points=(lj.PointLoad(40.0, (0.0, -30.0)),)), ClassicOptions(),
        [7, 25.214948502893336, 88.49334480376055, -281.2499999999909, 0.0, -15102.915967267574]),
    "classic cantilever": (
        classic, case(100.0, lj.Cantilever(), tip_force=(1.0, -6.0), tip_moment=20.0), ClassicOptions(),
        [7, 16.659374423014068, 1349.3852164126683, -112280.0, -5482.071, -207083.968875]),
    "sequential three-point clamps": (
        sequential, case(100.0, lj.ThreePointBending(span=80.0), force=-20.0), SequentialOptions(overhangs="clamps"),
        [11, 1.588965517241379, 47.786666666666655, 64000.0, 0.0, -7673.882940263085]),
    "sequential three-point supports": (
        sequential, case(100.0, lj.ThreePointBending(span=80.0), force=-20.0), SequentialOptions(overhangs="supports"),
        [11, 2.942528735632182, 187.73333333333326, 64000.0, 0.0, -34660.01847674292]),
    "sequential cantilever": (
        sequential, case(100.0, lj.Cantilever(), tip_force=(0.0, -6.0)), SequentialOptions(),
        [11, 24.61538461538459, 799.9999999999994, -120300.0, -3206.0000093750114, -120400.18750029284]),
}


@pytest.mark.parametrize("name", CURVES)
def test_solved_curves_are_those_before_the_refactoring(name):
    """Every support and model family to 1e-12 (sums that vanish by symmetry to 1e-9 of rounding)."""
    solve, problem, options, expected = CURVES[name]
    r = solve(problem, options)
    k = len(r.load_factor) // 2
    got = [len(r.load_factor), r.deflection[k], r.deflection[-1], r.fields["M"][-1].sum(),
           r.fields["theta"][-1].sum(), r.fields["y"][-1].sum()]
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-9)
