"""The layer-wise model in large geometry on two rollers (layers/rollers.py): the elastica of a simply supported
strip sliding over frictionless rollers (jammed and frictionless limits), the four-point elastica with rollers at
the supports and the noses, the three-point nose roller equal to a dead force at mid-length, the small-geometry
model at small rotations (three-point through slip, four-point, an off-centre force), a case through slip (Caruso
et al.'s strips), energy balance with both contact laws, equilibrium, the mid-length pin, what it refuses."""

import dataclasses

import numpy as np
import pytest

import layerjam as lj
from elastica import four_point, four_point_continued, simply_supported, simply_supported_continued
from layerjam.config import load_case
from layerjam.errors import SolverError
from layerjam.layers import LayersOptions

E, B, H, L, SPAN = 755.0, 20.0, 5.0, 100.0, 80.0
EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


def problem(layers=10, friction=0.55, force=-5.0, support=None, youngs_modulus=E, loads=None, **fields):
    beam = lj.Beam(length=L, width=B, height=H, layers=layers, youngs_modulus=youngs_modulus, friction=friction)
    return lj.Problem(beam=beam, pressure=0.06, support=support or lj.ThreePointBending(span=SPAN),
                      loads=loads or lj.Loads(force=force), **fields)


def large(p, **options):
    return lj.solve(p, "layers", LayersOptions(geometry="large", **options))


@pytest.mark.parametrize("offset", [0.0, H / 2])
def test_the_simply_supported_elastica_meets_48_EI_at_small_loads(offset):
    bending = E * B * H**3 / 12
    deflection, ell, _, _ = simply_supported(SPAN, bending, E * B * H, 0.01, offset)
    assert deflection == pytest.approx(0.01 * SPAN**3 / (48 * bending), rel=1e-5)
    assert ell == pytest.approx(SPAN / 2, rel=1e-5)


def test_the_elastica_on_the_centre_line_softens_as_the_strip_slides_in():
    """At 0.27 rad the strip is 9 % softer than 48EI/S³ (the span it spans grows as it slides over the rollers)."""
    bending = E * B * H**3 / 12
    deflection, ell, theta, = simply_supported_continued(SPAN, bending, E * B * H, 100.0)
    assert theta > 0.25 and ell > SPAN / 2 + 0.5
    assert deflection / (100.0 * SPAN**3 / (48 * bending)) == pytest.approx(1.09, abs=0.01)


@pytest.mark.parametrize("friction, force, contact", [(1e4, 100.0, "vacuum"), (1e4, 100.0, "curvature"),
                                                      (0.0, 1.0, "vacuum")])
def test_jammed_and_frictionless_stacks_are_the_elastica_of_a_strip_sliding_over_rollers(friction, force, contact):
    """0.27 rad at the rollers: the stuck stack is the solid strip (E·b·h³/12), the frictionless one n free sheets
    (n·E·b·δ³/12), both touching the rollers with the bottom surface (offset h/2)."""
    layers = 10
    p = problem(layers=layers, friction=friction, force=-force)
    result = large(p, elements=200, steps=10, contact_pressure=contact)
    bending = E * B * H**3 / 12 if friction else layers * E * B * (H / layers) ** 3 / 12
    deflection, ell, theta = simply_supported_continued(SPAN, bending, E * B * H, force, H / 2)
    assert theta > 0.25
    assert result.deflection[-1] == pytest.approx(deflection, rel=5e-3)
    assert result.extras["contact_s"][-1] == pytest.approx([L / 2 - ell, L / 2 + ell], rel=1e-4)
    assert np.all(result.fields["state"] == (0 if friction else 2))
    # reactions normal to the stack at the contact, their vertical parts F/2; the pin carries nothing
    reaction = result.extras["reactions"][-1]
    assert reaction[:, 1] == pytest.approx([force / 2] * 2, rel=1e-9)
    assert reaction[1, 0] / reaction[1, 1] == pytest.approx(-np.tan(theta), rel=1e-3)
    assert result.info["pin_force_N"] < 1e-9 * force


def test_the_four_point_elastica_meets_the_beam_formula_at_small_loads():
    """The noses' deflection F·a²·(3S − 4a)/(12EI) (a = 20 mm from the supports), the contacts where they start."""
    bending = E * B * H**3 / 12
    deflection, s_n, ell, _, _, _ = four_point(SPAN, 40.0, bending, E * B * H, 0.01, H / 2)
    a = (SPAN - 40.0) / 2
    assert deflection == pytest.approx(0.01 * a**2 * (3 * SPAN - 4 * a) / (12 * bending), rel=1e-5)
    assert (s_n, ell) == pytest.approx((20.0, SPAN / 2), rel=1e-5)


@pytest.mark.parametrize("friction, force, contact", [(1e4, 120.0, "vacuum"), (1e4, 120.0, "curvature"),
                                                      (0.0, 1.2, "vacuum")])
def test_four_point_stacks_are_the_elastica_of_a_strip_on_rollers_at_supports_and_noses(friction, force, contact):
    """0.16 rad at the noses, 0.23 rad at the supports: the noses roll on the top surface (their contact points
    slide out by 0.48 mm, their forces normal to the stack), the supports on the bottom one; the load point's
    deflection is the noses' vertical motion. Vertical nose forces at the sliding contacts give 0.71 % more
    deflection (so the 1e-3 here catches a nose force that is not normal), dead vertical forces at the noses'
    material points 3.9 % (docs/large-deflections.md)."""
    layers = 10
    p = problem(layers=layers, friction=friction, force=-force, support=lj.FourPointBending(span=SPAN, load_span=40.0))
    result = large(p, elements=200, steps=10, contact_pressure=contact)
    bending = E * B * H**3 / 12 if friction else layers * E * B * (H / layers) ** 3 / 12
    deflection, s_n, ell, theta_n, theta_l = four_point_continued(SPAN, 40.0, bending, E * B * H, force, H / 2)
    assert theta_n > 0.15 and theta_l > 0.22
    assert result.deflection[-1] == pytest.approx(deflection, rel=1e-3)
    assert result.extras["nose_s"][-1] == pytest.approx([L / 2 - s_n, L / 2 + s_n], abs=1e-4)
    assert result.extras["contact_s"][-1] == pytest.approx([L / 2 - ell, L / 2 + ell], abs=1e-4)
    assert np.all(result.fields["state"] == (0 if friction else 2))
    nose = result.extras["nose_forces"][-1]  # normal to the stack at the contact, the vertical parts F/2
    assert nose[:, 1] == pytest.approx([-force / 2] * 2, rel=1e-12)
    assert nose[1, 0] / nose[1, 1] == pytest.approx(-np.tan(theta_n), rel=1e-3)
    assert result.info["pin_force_N"] < 1e-9 * force


def test_the_three_point_nose_roller_is_a_dead_force_at_mid_length():
    """By symmetry the stack is horizontal under the nose: its contact stays at mid-length and its force vertical,
    so three-point bending gives the answer of a dead point force there (E = 30 MPa: 0.3 rad, through slip)."""
    nose = problem(force=-4.5, youngs_modulus=30.0)
    dead = problem(youngs_modulus=30.0, support=lj.SimplySupported(span=SPAN),
                   loads=lj.Loads(points=(lj.PointLoad(L / 2, (0.0, -4.5)),)))
    rolled, fixed = large(nose, elements=200, steps=10), large(dead, elements=200, steps=10)
    assert np.abs(rolled.fields["theta"][-1]).max() > 0.25 and rolled.dissipated[-1] > 0
    assert np.allclose(rolled.extras["nose_s"], L / 2, rtol=0, atol=1e-9)
    assert np.abs(rolled.extras["nose_forces"][:, 0, 0]).max() < 1e-9
    assert np.allclose(rolled.deflection, fixed.deflection, rtol=0, atol=1e-9)
    for key in ("theta", "y", "M"):
        assert np.allclose(rolled.fields[key], fixed.fields[key], rtol=0, atol=1e-9 * np.abs(fixed.fields[key]).max())
    assert np.allclose(rolled.extras["contact_s"], fixed.extras["contact_s"], rtol=0, atol=1e-9)


@pytest.mark.parametrize("support, loads", [
    (lj.ThreePointBending(span=SPAN), lj.Loads(force=-5.0)),
    (lj.FourPointBending(span=SPAN, load_span=40.0), lj.Loads(force=-5.0)),
    (lj.SimplySupported(span=SPAN), lj.Loads(points=(lj.PointLoad(35.0, (0.0, -4.0)),))),
])
def test_small_rotations_equal_the_small_geometry_model_through_slip(support, loads):
    """A stiff stack (E × 1000) slips at the same loads but rotates by 1e-4 rad: both geometries agree through
    first slip and past it (0.7, 0.9, 1.0 of a load past the first slip)."""
    p = problem(youngs_modulus=1000 * E, support=support, loads=loads, profile_load_factors=(0.7, 0.9, 1.0))
    small = lj.solve(p, "layers", LayersOptions(elements=800, steps=40))
    big = large(p, elements=400, steps=40)
    assert small.first_slip < 0.9 * np.abs(small.load[-1])
    for factor in (0.7, 0.9, 1.0):
        assert big.deflection_at(factor) == pytest.approx(small.deflection_at(factor), rel=5e-3)
    assert big.first_slip == pytest.approx(small.first_slip, rel=5e-3)
    assert np.abs(big.fields["theta"]).max() < 1e-3


def test_caruso_strips_match_small_geometry_at_small_loads_and_soften_past_slip():
    """Caruso et al.'s 20 paper strips (examples/three_point_caruso.toml) to 9 N: within 0.3 % of the small
    model at 0.9 N, slipping from the same load, softer past slip as the rotations grow (0.18 rad at 8.1 N), and
    at 9 N (0.48 rad) without a step cut (the reaction's direction is continuous where the contact crosses a node:
    normal to the chord, Newton cycled at 8.80 N)."""
    p = dataclasses.replace(load_case(EXAMPLES / "three_point_caruso.toml").problem, profile_load_factors=())
    small = lj.solve(p, "layers", LayersOptions(steps=20))
    big = large(p, elements=200, steps=20)
    assert big.load[-1] == pytest.approx(9.0) and big.info["step_cuts"] == 0
    assert big.deflection_at(0.1) == pytest.approx(small.deflection_at(0.1), rel=3e-3)
    assert big.first_slip == pytest.approx(small.first_slip, rel=5e-3)
    ratio = [big.deflection_at(f) / small.deflection_at(f) for f in (0.7, 0.8, 0.9)]
    assert 1.0 < ratio[0] < ratio[1] < ratio[2] and ratio[2] > 1.03
    assert np.abs(big.fields["theta"][big.step_at(0.9)]).max() > 0.15
    assert not big.flags


@pytest.mark.parametrize("contact, support", [("vacuum", lj.ThreePointBending(span=SPAN)),
                                              ("curvature", lj.ThreePointBending(span=SPAN)),
                                              ("vacuum", lj.FourPointBending(span=SPAN, load_span=40.0))])
def test_a_load_cycle_on_rollers_closes_its_energy_balance(contact, support):
    """The rollers do no work (frictionless, the reaction normal to the sliding stack), the noses F·Δy of their
    vertical motion, which is the reported deflection; E = 30 MPa: 0.3 rad."""
    p = problem(layers=10, force=-4.5, youngs_modulus=30.0, path=(0.0, 1.0, 0.3, 1.0), support=support)
    result = large(p, elements=200, steps=20, contact_pressure=contact)
    work = result.extras["external_work"]
    trapezoid = np.concatenate([[0.0], np.cumsum(0.5 * (result.load[1:] + result.load[:-1])
                                                 * np.diff(result.deflection))])
    assert np.allclose(work, trapezoid, rtol=0, atol=1e-9 * np.max(work))  # load·d(deflection): one meaning
    balance = result.extras["elastic_energy"] + result.dissipated
    assert result.dissipated[-1] > 0.005 * np.max(work)  # it slips
    assert np.max(np.abs(work - balance)) <= 2e-3 * np.max(work)
    assert np.abs(result.fields["theta"][-1]).max() > 0.1


def test_section_forces_are_the_sheets_forces_on_the_current_shape():
    """M from the statics of the loads and reactions equals the sheets' Σ N_i·y_i + n·E·I_l·κ; N is Σ N_i."""
    p = problem(layers=10, friction=1e4, loads=lj.Loads(points=(lj.PointLoad(35.0, (0.0, -80.0)),)),
                support=lj.SimplySupported(span=SPAN))
    result = large(p, elements=400, steps=10)
    s, theta = result.s, result.fields["theta"][-1]
    layer_n = result.extras["layer_N"][-1]
    kappa = np.gradient(theta, s)
    sheets = (layer_n * result.extras["layer_y"][:, None]).sum(axis=0) - 10 * E * B * (H / 10) ** 3 / 12 * kappa
    inside = (s > 15) & (s < 85) & (np.abs(s - 35) > 2) & (np.abs(s - 50) > 2)  # off the load and the pin
    moment = result.fields["M"][-1]
    assert np.allclose(-sheets[inside], moment[inside], atol=5e-3 * np.abs(moment).max())
    assert np.allclose(layer_n.sum(axis=0)[inside], result.fields["N"][-1][inside], atol=0.05)
    assert result.info["pin_force_N"] > 0.1  # asymmetric: the pin at mid-length holds the stack horizontally


def test_without_overhangs_the_stack_would_leave_its_rollers():
    p = problem(support=lj.ThreePointBending())
    with pytest.raises(lj.UnsupportedFeatureError, match="without overhangs"):
        large(p)
    short = problem(friction=0.0, force=-3.0, support=lj.ThreePointBending(span=99.0))
    with pytest.raises(lj.SolverError) as stopped:
        large(short, elements=100, steps=10, max_cuts=2)
    assert any("left a roller" in flag for flag in stopped.value.partial.flags)
    assert stopped.value.partial.extras["contact_s"][-1][1] > 99.0  # at the end of the 0.5 mm overhang


def test_mixed_newton_directions_save_iterations_not_accuracy(monkeypatch):
    """`large.Secant` shapes only the direction of Newton's linear tail on rollers (the tangent leaves out the
    reactions' change): Caruso's strip with the curvature law gives the unmixed curve within the tolerance, in
    fewer iterations."""
    from layerjam.layers.rollers import RollerSolver

    p = dataclasses.replace(load_case(EXAMPLES / "three_point_caruso.toml").problem, profile_load_factors=())
    mixed = large(p, elements=100, steps=10, contact_pressure="curvature")
    monkeypatch.setattr(RollerSolver, "MIXING", False)
    plain = large(p, elements=100, steps=10, contact_pressure="curvature")
    assert np.allclose(mixed.deflection, plain.deflection, rtol=0, atol=1e-6 * np.abs(plain.deflection).max())
    assert mixed.info["newton_iterations"] < 0.9 * plain.info["newton_iterations"]


def test_past_its_peak_load_a_stack_drawn_through_the_rollers_stops_and_says_so():
    """Ten frictionless sheets (n·E·b·δ³/12) on rollers 80 mm apart: the elastica of the strip sliding over them
    holds 1.775 N with a slope of 5 % of its first (and finds no solution at 1.78 N: its limit load); under
    load control to 3 N the run stops between 1.77 and 1.78 N with the peak named, not Newton's limits."""
    beam = lj.Beam(length=160.0, width=B, height=H, layers=10, youngs_modulus=E, friction=0.0)
    p = lj.Problem(beam=beam, pressure=0.06, support=lj.ThreePointBending(span=SPAN), loads=lj.Loads(force=-3.0))
    with pytest.raises(SolverError, match="the load is at its peak") as caught:
        large(p, elements=100, steps=20)
    assert 1.77 <= abs(caught.value.partial.load[-1]) <= 1.78
    bending = 10 * E * B * (H / 10) ** 3 / 12
    below, at = (simply_supported_continued(SPAN, bending, E * B * H, f, H / 2)[0] for f in (1.77, 1.775))
    assert 0.005 / (at - below) < 0.06 * 48 * bending / SPAN**3  # the elastica's slope there: 5 % of its first
