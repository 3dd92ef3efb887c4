"""CalculiX as a reference in which the contact pressure emerges (issue 21): two-sheet stacks against closed forms
in small deflection and against the elastica in NLGEOM, the bag's film over the stepped free end, and the contact
pressure output against the curvature law where the stack bends most (needs ccx)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import layerjam as lj
from elastica import continued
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


def test_four_sheets_past_slip_follow_the_curvature_law():
    """The paper's FEA case with four sheets in NLGEOM under displacement control to 4.2 N (past the first slip,
    most of the interfaces slipping): the tip deflection within 2 % of the layer-wise model with the curvature law
    (measured −0.8 %) and at least 4 % below the vacuum law's (measured −6.7 %; the laws differ by 6.4 %); the
    contact pressure along s = 4–16 mm exceeds p as the curvature law's p_k does (mean excess within 40 % of the
    law's; with the pressure not emerging the excess would be 0). About 35 s."""
    problem = lj.paper_fea(layers=4, tip_force=4.2)
    fe = solve(problem, FeaOptions(mesh_size=2.0, geometry="large", control="displacement"))
    assert fe.load[-1] == pytest.approx(4.2)
    laws = {law: lj.solve(problem, "layers", LayersOptions(geometry="large", contact_pressure=law))
            for law in ("vacuum", "curvature")}
    assert fe.deflection[-1] == pytest.approx(laws["curvature"].deflection[-1], rel=0.02)
    assert fe.deflection[-1] < 0.96 * laws["vacuum"].deflection[-1]
    cp = fe.extras["contact_pressure"]
    near = (cp["s"] >= 4) & (cp["s"] <= 16)
    curvature = laws["curvature"]
    law = np.array([np.interp(cp["s"][near], curvature.s, pk) for pk in curvature.extras["pressure"][-1]])
    excess_fe = cp["pressure"][-1][:, near].mean() - problem.pressure
    excess_law = law.mean() - problem.pressure
    assert excess_law > 0.03 * problem.pressure
    assert excess_fe == pytest.approx(excess_law, rel=0.4)
