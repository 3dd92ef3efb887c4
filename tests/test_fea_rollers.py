"""CalculiX in large geometry on two rollers (issue 21): symmetric three-point bending with the stack's bottom face
sliding over rigid frictionless rollers (fea/deck.py `roller_blocks`), its jammed and frictionless limits against
the elastica of a strip on rollers (tests/elastica.py, offset h/2), and the deck (needs ccx for the runs)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import layerjam as lj
from elastica import simply_supported_continued
from layerjam.errors import UnsupportedFeatureError
from layerjam.fea import FeaOptions, check_supported, deck, solve

E, B, H, L, SPAN, LAYERS = 1000.0, 20.0, 4.0, 100.0, 80.0, 2
OPTIONS = FeaOptions(mesh_size=2.0, geometry="large", out_of_plane="held")
needs_ccx = pytest.mark.skipif(shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
                               reason="CalculiX ccx not installed (apt-get install calculix-ccx)")


def problem(friction: float, force: float, pressure: float = 0.06, **support) -> lj.Problem:
    beam = lj.Beam(length=L, width=B, height=H, layers=LAYERS, youngs_modulus=E, friction=friction)
    return lj.Problem(beam=beam, pressure=pressure, support=lj.ThreePointBending(span=SPAN, **support),
                      loads=lj.Loads(force=-force))


def test_the_deck_seats_the_stack_on_roller_contact_and_presses_both_ends():
    text = deck.write(problem(0.5, 10.0), OPTIONS).text
    assert "SEAT" not in text and "*EQUATION" not in text  # no held nodes under the rollers
    assert "*CONTACT PAIR,INTERACTION=ROLLER,TYPE=NODE TO SURFACE\nROLLERTOP,BOT1" in text
    roller = text[text.index("*SURFACE INTERACTION,NAME=ROLLER"):text.index("*CONTACT PAIR,INTERACTION=ROLLER")]
    assert "*FRICTION" not in roller
    assert "ROLLERNODES,1,3" in text
    apexes = [line for line in text.splitlines() if line.count(",") == 3 and line.split(",")[2] == f"{-H / 2:.12g}"
              and float(line.split(",")[1]) in (10.0, 90.0) and int(line.split(",")[0]) > 2 * LAYERS * 51 * 2]
    assert len(apexes) == 4  # the apex line of each roller (both slab faces) on the bottom face, under the supports
    assert len([line for line in text.splitlines() if ",P6," in line or ",P4," in line]) == 2 * LAYERS


def test_large_geometry_is_refused_off_symmetric_three_point_bending():
    with pytest.raises(UnsupportedFeatureError, match="geometry 'large'"):
        check_supported(problem(0.5, 10.0, load_transfer="surface"), OPTIONS)
    with pytest.raises(UnsupportedFeatureError, match="geometry 'large'"):  # no overhangs
        check_supported(lj.Problem(beam=problem(0.5, 10.0).beam, pressure=0.06, support=lj.ThreePointBending(),
                                   loads=lj.Loads(force=-10.0)), OPTIONS)
    beam = lj.Beam(length=L, width=B, height=H, layers=LAYERS, youngs_modulus=E, friction=0.5)
    four = lj.Problem(beam=beam, pressure=0.06, support=lj.FourPointBending(span=SPAN, load_span=40.0),
                      loads=lj.Loads(force=-10.0))
    with pytest.raises(UnsupportedFeatureError, match="geometry 'large'"):
        check_supported(four, OPTIONS)


@pytest.mark.slow
@pytest.mark.ccx
@needs_ccx
@pytest.mark.parametrize("friction, force, pressure, tolerance", [(100.0, 67.0, 0.06, (0.004, 0.012)),
                                                                  (0.0, 16.7, 1e-3, (-0.004, 0.004))])
def test_jammed_and_frictionless_limits_are_the_elastica_on_rollers(friction, force, pressure, tolerance):
    """0.26 rad at the rollers. Jammed (μ = 100): the solid strip E·b·h³/12, FE +0.84 % (its shear, +0.7 % at
    small loads, which the elastica leaves out); frictionless at p = 1e-3 MPa: two free sheets, +0.06 % (at
    0.06 MPa the pressed pair is 3 % stiffer, docs/fea.md). The contact points where the elastica's are."""
    result = solve(problem(friction, force, pressure), OPTIONS)
    bending = E * B * H**3 / 12 if friction else LAYERS * E * B * (H / LAYERS)**3 / 12
    deflection, ell, theta = simply_supported_continued(SPAN, bending, E * B * H, force, H / 2)
    assert theta > 0.25
    assert tolerance[0] < result.deflection[-1] / deflection - 1 < tolerance[1]
    assert result.extras["contact_s"][-1] == pytest.approx([L / 2 - ell, L / 2 + ell], abs=0.1)
    middle = int(np.argmin(np.abs(result.s - L / 2)))
    assert result.deflection[-1] == pytest.approx(-result.fields["y"][-1, middle] + result.fields["y"][0, middle])
