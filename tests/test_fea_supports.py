"""CalculiX model on every support: node sets from the constraints, closed forms in full jamming and with μ = 0,
first slip in three-point bending, the symmetric three-point beam against the half-span cantilever (needs ccx)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import layerjam as lj
from layerjam.fea import FeaOptions, deck, solve

pytestmark = [pytest.mark.ccx, pytest.mark.skipif(
    shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
    reason="CalculiX ccx not installed (apt-get install calculix-ccx)")]

E, B, NU = 300.0, 20.0, 0.3
G, KAPPA = E / (2 * (1 + NU)), 5 / 6
S = 80.0
COARSE = FeaOptions(mesh_size=2.0)


def beam(length: float, height: float, layers: int, friction: float) -> lj.Beam:
    return lj.Beam(length=length, width=B, height=height, layers=layers, youngs_modulus=E, friction=friction)


def jammed(support: lj.Support, loads: lj.Loads, length: float = 100.0) -> lj.Problem:
    """Two sheets, h = 5 mm, μ·p far above the interface shear: one solid beam."""
    return lj.Problem(beam=beam(length, 5.0, 2, 50.0), pressure=1.0, loads=loads, support=support)


def free(support: lj.Support, loads: lj.Loads) -> lj.Problem:
    """Three frictionless sheets of 1 mm on an 80 mm beam."""
    return lj.Problem(beam=beam(80.0, 3.0, 3, 0.0), pressure=0.1, loads=loads, support=support)


def node_set(text: str, name: str) -> list[int]:
    """Ids of *NSET `name` in a deck."""
    lines = text.split(f"*NSET,NSET={name}\n", 1)[1].split("\n")
    ids = []
    for line in lines:
        if line.startswith("*"):
            break
        ids += [int(v) for v in line.split(",")]
    return ids


def test_node_sets_come_from_the_constraints():
    """Rollers shared: one mean-u_y equation per support; surface: the bottom-face nodes; mid-span x hold for a
    symmetric problem, one node per sheet (μ = 0) or one node (μ > 0) otherwise; a clamp holds whole columns."""
    options = FeaOptions(mesh_size=4.0)
    shared = lj.Problem(beam=beam(100.0, 3.0, 3, 0.5), pressure=0.1, loads=lj.Loads(force=-1.0),
                        support=lj.ThreePointBending(span=S))
    d = deck.write(shared, options)
    assert {10.0, 50.0, 90.0} <= set(np.round(d.x, 9)) and np.max(np.diff(d.x)) <= 4.0 + 1e-9
    text = d.text
    assert text.count("*EQUATION\n12\n") == 2 and "HOLDY" not in text and "SEAT" not in text
    mid = int(np.flatnonzero(np.isclose(d.x, 50.0))[0])
    assert node_set(text, "HOLDX") == sorted(d.whole_columns[mid])  # the whole mid-span column, every sheet
    cload = text.split("*CLOAD\n", 1)[1].split("\n*")[0].splitlines()
    assert len(cload) == 12 and sum(float(c.split(",")[2]) for c in cload) == pytest.approx(-1.0 * d.legs[0].a1)

    surface = lj.Problem(beam=shared.beam, pressure=0.1, loads=lj.Loads(force=-1.0),
                         support=lj.ThreePointBending(span=S, load_transfer="surface"))
    text = deck.write(surface, options).text
    assert "*EQUATION" not in text and len(node_set(text, "HOLDY")) == 4 and "SEAT,2,2" in text
    assert len(text.split("*CLOAD\n", 1)[1].split("\n*")[0].splitlines()) == 2

    off = lj.Loads(points=(lj.PointLoad(30.0, (0.0, -1.0)),))
    assert len(node_set(deck.write(free(lj.SimplySupported(), off), options).text, "HOLDX")) == 3
    frictional = lj.Problem(beam=beam(80.0, 3.0, 3, 0.5), pressure=0.1, loads=off, support=lj.SimplySupported())
    assert len(node_set(deck.write(frictional, options).text, "HOLDX")) == 1

    clamped = deck.write(jammed(lj.Clamped(span=S), lj.Loads(points=(lj.PointLoad(50.0, (0.0, -1.0)),))), options)
    ends = [int(np.flatnonzero(np.isclose(clamped.x, s))[0]) for s in (10.0, 90.0)]
    both = sorted(clamped.whole_columns[ends[0]] + clamped.whole_columns[ends[1]])
    assert node_set(clamped.text, "HOLDX") == both == node_set(clamped.text, "HOLDY")
    assert "*BOUNDARY,FIXED\nHOLDY,2,2" in clamped.text




def shear(force: float, area: float) -> float:
    """Timoshenko shear deflection over a half-span under a central force: F·S/(4·κ·G·A), mm."""
    return force * S / (4 * KAPPA * G * area)


# (label, problem, closed-form load-point deflection (mm), relative tolerance). Mesh error (2 mm elements, one
# per sheet thickness): full jamming 0.3 % below Timoshenko beam theory in three- and four-point bending and the
# simply supported beam (1 mm: 0.2 %); clamped at both ends 1.5 % stiffer (1 mm: 1.0 %; the clamped columns
# cannot warp); frictionless sheets within 0.1 % of n free Euler–Bernoulli sheets.
I_SOLID, A_SOLID = B * 5.0**3 / 12, B * 5.0
I_FREE = 3 * B * 1.0**3 / 12
CASES = [
    ("three-point jammed, overhangs", jammed(lj.ThreePointBending(span=S), lj.Loads(force=-1.0)),
     S**3 / (48 * E * I_SOLID) + shear(1.0, A_SOLID), 0.006),
    ("three-point frictionless", free(lj.ThreePointBending(), lj.Loads(force=-0.1)),
     0.1 * S**3 / (48 * E * I_FREE) + shear(0.1, 3 * B * 1.0), 0.006),
    ("four-point jammed", jammed(lj.FourPointBending(span=S, load_span=40.0), lj.Loads(force=-1.0)),
     0.5 * 20.0**2 * (3 * S - 4 * 20.0) / (6 * E * I_SOLID) + 0.5 * 20.0 / (KAPPA * G * A_SOLID), 0.006),
    ("simply supported off centre, frictionless", free(lj.SimplySupported(),
                                                        lj.Loads(points=(lj.PointLoad(30.0, (0.0, -0.1)),))),
     0.1 * 30.0**2 * 50.0**2 / (3 * E * I_FREE * S), 0.003),
    ("simply supported off centre, jammed",
     jammed(lj.SimplySupported(), lj.Loads(points=(lj.PointLoad(30.0, (0.0, -1.0)),)), length=S),
     30.0**2 * 50.0**2 / (3 * E * I_SOLID * S) + 30 * 50 / S / (KAPPA * G * A_SOLID), 0.006),
    ("clamped jammed", jammed(lj.Clamped(span=S), lj.Loads(points=(lj.PointLoad(50.0, (0.0, -1.0)),))),
     S**3 / (192 * E * I_SOLID) + shear(1.0, A_SOLID), 0.025),
]


@pytest.mark.parametrize("label, problem, expected, tolerance", CASES, ids=[c[0] for c in CASES])
def test_closed_forms(label, problem, expected, tolerance):
    """Load-point deflection relative to the supports against beam theory (Timoshenko where jammed)."""
    result = solve(problem, COARSE)
    assert result.deflection[-1] == pytest.approx(expected, rel=tolerance)
    assert result.load[-1] == pytest.approx(abs(problem.total_load[1]))
    assert not result.flags
    if problem.beam.friction == 0:
        assert result.first_slip == 0.0
    else:  # μ·p = 50 MPa: nothing slips (the clamp's local shear concentration included)
        assert result.first_slip > 5 * result.load[-1]


@pytest.mark.parametrize("layers, tolerance", [(4, 0.025), (3, 0.02)])
def test_first_slip_three_point(layers, tolerance):
    """First slip at 2·Q_slip (even n) or 2·Q_slip/(1 − 1/n²) (odd n: the interfaces at ±δ/2), Eq. 5; measured
    0.979 (n = 4) and 0.984 (n = 3) of it with 2 mm elements, 0.995 and 0.982 with 1 mm. One pre-slip increment
    suffices: the response is linear before slip."""
    mu, p, h = 0.5, 0.1, 4.0
    q_slip = 2 / 3 * mu * p * B * h  # Eq. 5
    expected = 2 * q_slip / (1 - 1 / layers**2) if layers % 2 else 2 * q_slip
    problem = lj.Problem(beam=beam(100.0, h, layers, mu), pressure=p, loads=lj.Loads(force=-0.5 * expected),
                         support=lj.ThreePointBending(span=S))
    result = solve(problem, FeaOptions(mesh_size=2.0, max_increment=1.0))
    assert result.first_slip == pytest.approx(expected, rel=tolerance)
    assert result.q_slip == pytest.approx(q_slip)
    assert not result.fields["state"].any()


def test_symmetric_three_point_is_the_half_span_cantilever():
    """Three-point bending with span = length against the cantilever of half the span under half the force (two
    FE runs) and against `layers` on that cantilever (exact by symmetry), through slip and back down: within
    0.4 % (FE three-point vs FE cantilever: the nose spreads F over its column where the clamp holds it) and
    0.3 % (FE cantilever vs layers)."""
    stack = dict(width=B, height=4.0, layers=4, youngs_modulus=E, friction=0.5)
    path, levels = (0.0, 1.0, 0.5), (0.25, 0.5, 0.7, 0.8, 0.9)  # every model lands on the levels: one solve each
    three = lj.Problem(beam=lj.Beam(length=80.0, **stack), pressure=0.1, loads=lj.Loads(force=-8.0),
                       support=lj.ThreePointBending(), path=path, profile_load_factors=levels)
    half = lj.Problem(beam=lj.Beam(length=40.0, **stack), pressure=0.1, loads=lj.Loads((0.0, -4.0)), path=path,
                      profile_load_factors=levels)
    options = FeaOptions(mesh_size=2.0, max_increment=0.05)
    fe3, fe1, lay = solve(three, options), solve(half, options), lj.solve(half, "layers", {"geometry": "small"})
    for branch, levels in ((0, (0.25, 0.5, 0.7, 0.8, 0.9, 1.0)), (1, (0.9, 0.7, 0.5))):
        for a in levels:
            d3, d1 = (r.deflection_at(a, branch, resolve=False) for r in (fe3, fe1))
            assert d3 == pytest.approx(d1, rel=0.005), (branch, a)
            assert d1 == pytest.approx(lay.deflection_at(a, branch, resolve=False), rel=0.004), (branch, a)
    assert fe3.deflection_at(1.0) > 3 * fe3.deflection_at(0.5)  # well past first slip
    assert fe3.first_slip == pytest.approx(2 * fe1.first_slip, rel=0.2)  # cantilever: clamp concentration
    assert not fe3.flags and not fe1.flags


def test_surface_transfer_close_to_shared_in_full_jamming():
    """Rollers on the bottom sheet and the nose on the top sheet: the beam bends as with shared transfer (the
    local indentation under two nodal forces is small), but the point forces start slipping the interfaces
    early (a point force in a continuum: the first slip is mesh dependent)."""
    shared = solve(jammed(lj.ThreePointBending(span=S), lj.Loads(force=-1.0)), COARSE)
    surface = solve(jammed(lj.ThreePointBending(span=S, load_transfer="surface"), lj.Loads(force=-1.0)), COARSE)
    assert surface.deflection[-1] == pytest.approx(shared.deflection[-1], rel=0.003)
    assert surface.first_slip < 0.5 * shared.first_slip
