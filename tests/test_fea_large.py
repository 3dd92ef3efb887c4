"""CalculiX in large geometry (NLGEOM): one pressed sheet and a frictionless pressed stack against the elastica,
the deck's hydrostatic vacuum, and a rerun of the stored large-deflection curve (needs ccx)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from elastica import continued
from layerjam.fea import FeaOptions, deck, parse, runner, solve

pytestmark = [pytest.mark.ccx, pytest.mark.skipif(
    shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
    reason="CalculiX ccx not installed (apt-get install calculix-ccx)")]

LARGE = Path(__file__).resolve().parent / "data" / "fea_large"
E, L, B, DELTA = 300.0, 40.0, 20.0, 0.5
EI_SHEET = E * B * DELTA**3 / 12


def elastica_tip(force: float, length: float, rigidity: float) -> tuple[float, float]:
    """Tip (x, y) of the inextensible clamped elastica under a dead downward tip force (N)."""
    _, _, x, y, _ = continued(length, rigidity, 1e12, (0.0, -force))
    return float(x[-1]), float(y[-1])


def test_deck_is_nlgeom_at_real_scale_with_pressed_ends():
    problem = lj.Problem(beam=lj.Beam(L, B, 1.0, 2, E, 0.5), pressure=0.1, loads=lj.Loads((0.0, -0.1)))
    text = deck.write(problem, FeaOptions(mesh_size=4.0, geometry="large")).text
    assert text.count("*STEP,NLGEOM") == 2 and "*STEP,INC" not in text
    assert f"*ELASTIC\n{E * B / 0.5:.12g},0.3" in text  # stiffness_scale is not applied
    pressed_ends = [line for line in text.splitlines() if ",P4," in line]
    assert len(pressed_ends) == 4  # the film: one chord of each set and the two end faces, at half pressure
    sheets = deck.write(problem, FeaOptions(mesh_size=4.0, geometry="large", free_end="sheets")).text
    assert len([line for line in sheets.splitlines() if ",P4," in line]) == 2  # each sheet's free end


def test_one_pressed_sheet_is_the_elastica():
    """One sheet (δ = 0.5 mm) under p = 1e-3 MPa, tip deflection 0.42 L: the elastica within 0.8 % (measured
    −0.58 %; without p −0.07 %). With p on the faces only (the ends unpressed) it came out 1.1 % softer: a
    follower pressure on faces alone is a hydrostatic state plus a follower pull p·b·δ on the free end."""
    beam = lj.Beam(length=L, width=B, height=DELTA * 2, layers=2, youngs_modulus=E, friction=0.0)
    object.__setattr__(beam, "layers", 1)
    object.__setattr__(beam, "height", DELTA)
    problem = lj.Problem(beam=beam, pressure=1e-3, loads=lj.Loads((0.0, -0.06)))
    d = deck.write(problem, FeaOptions(mesh_size=1.0, geometry="large"))
    parsed = parse.parse(runner.run(d.text, d.load_factor, time_limit=120).dat, d)
    x_tip, y_tip = elastica_tip(0.06, L, EI_SHEET)
    assert -parsed.tip_dy[-1] == pytest.approx(-y_tip, rel=0.008)
    assert parsed.tip_dx[-1] == pytest.approx(x_tip - L, rel=0.02)


def test_frictionless_pressed_stack_is_two_elasticas():
    """Two frictionless sheets under p = 1e-4 MPa: each sheet the elastica under half the force, within 1 %
    (measured −0.57 %). The stack stiffens in proportion to p (−4.4 % at 1e-3 MPa), see docs/fea.md."""
    problem = lj.Problem(beam=lj.Beam(L, B, 2 * DELTA, 2, E, 0.0), pressure=1e-4, loads=lj.Loads((0.0, -0.12)))
    result = solve(problem, FeaOptions(mesh_size=1.0, geometry="large"))
    _, y_tip = elastica_tip(0.06, L, EI_SHEET)
    assert result.tip_deflection[-1] == pytest.approx(-y_tip, rel=0.01)
    assert abs(result.fields["theta"][-1, -1]) > 0.6  # large rotation at the tip (rad)


def test_rerun_of_the_stored_paper_case_curve():
    """The first 2.2 N (load factor 0.4 of 5.5 N, the same increments) of tests/data/fea_large/paper_fea_n10.csv,
    rerun with the settings of its README."""
    curve = np.loadtxt(LARGE / "paper_fea_n10.csv", delimiter=",", skiprows=1)
    problem = lj.paper_fea(layers=10, tip_force=5.5, path=(0.0, 0.4))
    result = solve(problem, FeaOptions(mesh_size=2.0, geometry="large"))
    assert result.load[-1] == pytest.approx(2.2)
    stored = np.interp(result.load[1:], curve[:, 0], curve[:, 1])
    np.testing.assert_allclose(result.deflection[1:], stored, rtol=1e-3)
    assert result.deflection[-1] > 0.7


@pytest.mark.slow
def test_displacement_control_runs_the_paper_case_past_where_force_control_stops():
    """With each sheet's end pressed alone (free_end = 'sheets', the deck of the stored curves, too stiff past
    slip: docs/fea.md) the FEA case (n = 10, 2 mm mesh) under displacement control reaches 5.5 N (force control
    stops at 3.60 N); up to there it is the force-controlled curve within 0.5 % (at 1–3.6 N within 0.05 %; the
    stored force curve, 0.275 N apart, is interpolated across the slip onset), and the stored
    displacement-controlled curve within 0.1 % (about 60 s)."""
    force = np.loadtxt(LARGE / "paper_fea_n10.csv", delimiter=",", skiprows=1)
    stored = np.loadtxt(LARGE / "paper_fea_n10_displacement.csv", delimiter=",", skiprows=1)
    result = solve(lj.paper_fea(layers=10, tip_force=5.5),
                   FeaOptions(mesh_size=2.0, geometry="large", control="displacement", free_end="sheets"))
    assert result.load[-1] == pytest.approx(5.5)
    check = (result.load > 0.5) & (result.load < force[-1, 0])
    np.testing.assert_allclose(result.deflection[check], np.interp(result.load[check], force[:, 0], force[:, 1]),
                               rtol=5e-3)
    np.testing.assert_allclose(result.deflection[1:], np.interp(result.load[1:], stored[:, 0], stored[:, 1]),
                               rtol=1e-3)
