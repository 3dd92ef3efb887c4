"""CalculiX as a reference in which the contact pressure emerges (issue 21): two-sheet stacks against closed forms
in small deflection and against the elastica in NLGEOM, the bag's film over the stepped free end, the contact
pressure output against the curvature law where the stack bends most and the report's contact-law verdict (needs
ccx)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import layerjam as lj
from elastica import continued
from layerjam import validate_contact
from layerjam.fea import FeaOptions, deck, solve
from layerjam.layers import LayersOptions

pytestmark = [pytest.mark.ccx, pytest.mark.skipif(
    shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
    reason="CalculiX ccx not installed (apt-get install calculix-ccx)")]

E, L, B = 300.0, 40.0, 20.0


@pytest.mark.parametrize("friction, inertia", [(50.0, 2.0**3 / 12), (0.0, 2 * 1.0**3 / 12)])
def test_two_sheets_small_deflection_closed_forms(friction, inertia):
    """Two sheets (h = 2 mm): stuck, I = b·h³/12; frictionless, I = 2·b·(h/2)³/12 (`inertia` = I/b, mm³); tip
    deflection F·L³/(3·E·I) within 1.5 % (the stuck beam's shear adds about 0.2 %)."""
    problem = lj.Problem(beam=lj.Beam(L, B, 2.0, 2, E, friction), pressure=1.0, loads=lj.Loads((0.0, -0.2)))
    result = solve(problem, FeaOptions(mesh_size=2.0))
    expected = 0.2 * L**3 / (3 * E * B * inertia)
    assert result.tip_deflection[-1] == pytest.approx(expected, rel=0.015)


def test_film_makes_a_frictionless_pressed_stack_two_elasticas():
    """Two frictionless sheets (δ = 0.5 mm) at p = 1e-3 MPa, tip deflection 0.42 L: each sheet is the elastica under
    half the force, within 1 % (measured −0.33 %). With each end face pressed alone (free_end = 'sheets') the strip
    of face that slip uncovers at the tip is unpressed and the stack comes out 4.4 % too stiff."""
    problem = lj.Problem(beam=lj.Beam(L, B, 1.0, 2, E, 0.0), pressure=1e-3, loads=lj.Loads((0.0, -0.12)))
    result = solve(problem, FeaOptions(mesh_size=1.0, geometry="large"))
    _, _, _, y, _ = continued(L, E * B * 0.5**3 / 12, 1e12, (0.0, -0.06))
    assert result.tip_deflection[-1] == pytest.approx(-y[-1], rel=0.01)


def test_film_deck_presses_the_envelope_once():
    """The film's chord pressures and the two outer end faces add up to the whole end, p·b·h (half the pressure on
    2(n − 1) chords of height δ and on two end faces)."""
    problem = lj.paper_fea(layers=4, tip_force=1.0)
    text = deck.write(problem, FeaOptions(mesh_size=10.0, geometry="large")).text
    step = text.split("*STEP")[1].splitlines()
    half = 0.1 * B / 0.5 / 2  # model pressure (b/t scaled), halved
    assert sum(line.endswith(f",P4,{half:.12g}") for line in step) == 2 * (4 - 1) + 2
    assert not any(line.endswith(f",P4,{2 * half:.12g}") for line in step)  # no end face pressed in full


def test_jammed_pair_is_the_solid_elastica():
    """Two stuck sheets (μ = 50, L = 80, h = 5, p = 0.03 MPa) in NLGEOM under 9.8 N (tip angle −0.46 rad): tip
    deflection within 1 % of the elastica of E·b·h³/12 (measured −0.6 %: shear and the 2 mm mesh); before the load
    the contact pressure is p."""
    problem = lj.Problem(beam=lj.Beam(80.0, B, 5.0, 2, E, 50.0), pressure=0.03, loads=lj.Loads((0.0, -9.8)))
    fe = solve(problem, FeaOptions(mesh_size=2.0, geometry="large"))
    _, _, _, y, _ = continued(80.0, E * B * 5.0**3 / 12, E * B * 5.0, (0.0, -9.8))
    assert fe.tip_deflection[-1] == pytest.approx(-y[-1], rel=0.01)
    assert fe.fields["theta"][-1, -1] < -0.4
    cp = fe.extras["contact_pressure"]
    assert cp["pressure"].shape == (len(fe.load_factor), 1, len(cp["s"]))
    np.testing.assert_allclose(cp["pressure"][0, 0, 1:-1], problem.pressure, rtol=1e-3)


def test_held_slab_runs_the_four_sheets_through_full_slip():
    """`out_of_plane = "held"` (u_z held on every node, E and ν mapped to the plane-stress response) on the FEA case
    with four sheets in NLGEOM under displacement control, 2 mm mesh: before slip (1 N) the tip deflection within
    0.3 % of the small-geometry run (measured +0.14 %; unmapped constants, plane strain, would be 9 % stiffer);
    it reaches the full 5.5 N with more than 90 % of the contact nodes slipping (the free slab stops at 4.28 N,
    "increment size smaller than minimum"), between the laws and closer to the curvature law (measured +4.7 % /
    −7.7 %; on a 0.5 mm mesh +0.7 % / −11.2 %)."""
    problem = lj.paper_fea(layers=4, tip_force=5.5)
    held = FeaOptions(mesh_size=2.0, geometry="large", control="displacement", out_of_plane="held")
    fe = solve(problem, held)
    small = solve(lj.paper_fea(layers=4, tip_force=1.0), FeaOptions(mesh_size=2.0))
    assert float(np.interp(1.0, fe.load, fe.deflection)) == pytest.approx(small.deflection[-1], rel=0.003)
    assert fe.load[-1] == pytest.approx(5.5) and fe.extras["slip_fraction"][-1].mean() > 0.9
    laws = {law: lj.solve(problem, "layers", LayersOptions(geometry="large", contact_pressure=law)).deflection[-1]
            for law in ("vacuum", "curvature")}
    assert fe.deflection[-1] == pytest.approx(laws["curvature"], rel=0.06)
    assert fe.deflection[-1] < 0.95 * laws["vacuum"]


@pytest.fixture(scope="module")
def four_sheets():
    """The contact-law verdict's CI case (`validate_contact`, quick): the paper's FEA case with four sheets in NLGEOM
    under displacement control to 4.2 N on a 2 mm mesh with u_z held (about 6 s of ccx), both laws beside it."""
    return validate_contact.verdict(validate_contact.contact_cases(quick=True)[0])


def test_four_sheets_past_slip_follow_the_curvature_law(four_sheets):
    """Past the first slip, most of the interfaces slipping at 4.2 N: the tip deflection within 3 % of the
    layer-wise model with the curvature law (measured +1.95 %, of which +0.8 % is the FE's shear compliance, there
    before slip) and at least 3 % below the vacuum law's (measured −4.2 %; the laws differ by 6.4 %); the contact
    pressure along s = 4–16 mm exceeds p as the curvature law's p_k does (mean excess within 40 % of the law's; with
    the pressure not emerging the excess would be 0)."""
    problem, fe, laws = four_sheets.case.problem, four_sheets.comparison.fe, four_sheets.comparison.laws
    assert fe.load[-1] == pytest.approx(4.2)
    assert fe.deflection[-1] == pytest.approx(laws["curvature"].deflection[-1], rel=0.03)
    assert fe.deflection[-1] < 0.97 * laws["vacuum"].deflection[-1]
    cp = fe.extras["contact_pressure"]
    near = (cp["s"] >= 4) & (cp["s"] <= 16)
    curvature = laws["curvature"]
    k = int(np.argmin(abs(curvature.load - fe.load[-1])))
    law = np.array([np.interp(cp["s"][near], curvature.s, pk) for pk in curvature.extras["pressure"][k]])
    excess_fe = cp["pressure"][-1][:, near].mean() - problem.pressure
    excess_law = law.mean() - problem.pressure
    assert excess_law > 0.03 * problem.pressure
    assert excess_fe == pytest.approx(excess_law, rel=0.4)


def test_contact_law_verdict_of_the_report(four_sheets):
    """`layerjam validate`'s contact-law section on its CI case: the FE supports the curvature law past slip (within
    3 %, measured 1.95 %; the vacuum law off by more than 3.5 %, measured 4.2 %), through first slip, half and full
    slipping of the FE's contact nodes, with the pressure profiles."""
    v = four_sheets
    shares = [row[2] for row in v.comparison.rows]
    assert shares[0] == 0 and 0 < min(s for s in shares if s) < 0.5 < shares[-1]
    assert v.law == "curvature" and v.worst["curvature"] < 0.03 < 0.035 < v.worst["vacuum"]
    stations = {row[1] for row in v.comparison.profiles}
    assert len(v.comparison.profiles) == 3 * len(stations) and 0 not in stations
    text = validate_contact.section_of([v])
    assert "**Verdict: the FE reference supports the curvature law.**" in text
    assert text.count("| 4.2 |") == 1 + len(stations)
