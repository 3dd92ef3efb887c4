"""The classic model against its own closed forms: the jammed and unjammed bounds on every support, the range n²,
the first-slip load of the section law (even and odd n), the bilinear curve, the exact two-sheet closed form
(also on a load cycle) and the friction work of a cycle."""

from __future__ import annotations

import numpy as np
import pytest

import layerjam as lj
from layerjam.classic import ClassicOptions

E, B, H, MU, P = 1700.0, 60.0, 2.0, 0.55, 0.068  # Caruso's paper strip, n = 20 sheets of 0.1 mm


def beam(n=20, length=180.0, height=H):
    return lj.Beam(length=length, width=B, height=height, layers=n, youngs_modulus=E, friction=MU)


def solve(support, loads, n=20, length=180.0, path=(0.0, 1.0), **options):
    problem = lj.Problem(beam=beam(n, length), pressure=P, loads=loads, support=support, path=path)
    return lj.solve(problem, "classic", ClassicOptions(**options))


def jammed(n=20):
    return B * H**3 / 12


def free(n=20):
    return n * B * (H / n) ** 3 / 12


S, A = 100.0, 30.0  # span; four-point: noses at A from the supports (load span 40 mm)
CASES = {
    "three_point": (lj.ThreePointBending(span=S), lj.Loads(force=-1.0), lambda i: 48 * E * i / S**3),
    "cantilever": (lj.Cantilever(), lj.Loads(tip_force=(0.0, -0.01)), lambda i: 3 * E * i / 180.0**3),
    "clamped": (lj.Clamped(span=S), lj.Loads(points=(lj.PointLoad(90.0, (0.0, -1.0)),)),
                lambda i: 192 * E * i / S**3),
    "simply_supported": (lj.SimplySupported(span=S), lj.Loads(points=(lj.PointLoad(90.0, (0.0, -1.0)),)),
                         lambda i: 48 * E * i / S**3),
    # the noses' own deflection, F·a²(3S − 4a)/(12EI) for the total force F (two noses of F/2)
    "four_point": (lj.FourPointBending(span=S, load_span=S - 2 * A), lj.Loads(force=-1.0),
                   lambda i: 12 * E * i / (A**2 * (3 * S - 4 * A))),
}


@pytest.mark.parametrize("name", CASES)
def test_jammed_and_unjammed_stiffness_are_the_closed_forms_and_their_range_is_n_squared(name):
    support, loads, k = CASES[name]
    r = solve(support, loads)
    assert r.extras["jammed_stiffness_N_per_mm"] == pytest.approx(k(jammed()), rel=1e-4)
    assert r.extras["unjammed_stiffness_N_per_mm"] == pytest.approx(k(free()), rel=1e-4)
    assert r.extras["range"] == pytest.approx(20**2, rel=1e-12)
    assert r.initial_stiffness == pytest.approx(k(jammed()), rel=1e-4)  # from the fields x, y through Result


def test_four_point_mid_span_deflection_is_the_peers_formula():
    support, loads, _ = CASES["four_point"]
    r = solve(support, loads)
    _, dy = r.displacement_at(90.0)
    assert -dy[-1] == pytest.approx(1.0 * A * (3 * S**2 - 4 * A**2) / (48 * E * jammed()), rel=1e-4)


@pytest.mark.parametrize("support, coefficient", [(lj.SimplySupported(), 5 / 384), (lj.Clamped(), 1 / 384)])
def test_uniform_load_mid_span_deflection(support, coefficient):
    q = -0.01
    r = solve(support, lj.Loads(distributed=(0.0, q)), length=S)
    _, dy = r.displacement_at(S / 2)
    assert -dy[-1] == pytest.approx(coefficient * -q * S**4 / (E * jammed()), rel=1e-4)


def test_three_point_deflection_line_with_overhangs_is_the_elastic_line():
    """Span part x(3S² − 4x²)·F/(48EI) from the roller; the overhang is straight with the roller's slope FS²/(16EI)."""
    r = solve(lj.ThreePointBending(span=S), lj.Loads(force=-1.0))
    ei = E * jammed()
    quarter = -r.displacement_at(40.0 + S / 4)[1][-1]
    assert quarter == pytest.approx((S / 4) * (3 * S**2 - 4 * (S / 4) ** 2) / (48 * ei), rel=1e-4)
    end = r.displacement_at(0.0)[1][-1]  # rises as the span sags
    assert end == pytest.approx(40.0 * S**2 / (16 * ei), rel=1e-4)


def test_deflection_line_converges_with_the_sections():
    support, loads, k = CASES["three_point"]
    errors = [abs(solve(support, loads, sections=m).initial_stiffness / k(jammed()) - 1) for m in (51, 101, 201)]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3


def interface_first_slip(n, width=B, height=H):
    """|Q| at which the parabola τ = (3Q/2bh)(1 − 4y²/h²) first reaches μp at one of the n − 1 interfaces."""
    y = -height / 2 + height / n * np.arange(1, n)
    return MU * P / np.max(1.5 / (width * height) * (1 - 4 * y**2 / height**2))


@pytest.mark.parametrize("n", [2, 3, 5, 10, 19, 20])
def test_first_slip_in_three_point_bending_is_twice_the_interface_shear(n):
    r = solve(lj.ThreePointBending(span=S), lj.Loads(force=-1.0), n=n)
    assert r.first_slip == pytest.approx(2 * interface_first_slip(n), rel=1e-12)
    assert r.q_slip == pytest.approx(2 / 3 * MU * P * B * H)  # Eq. 5, the same in every model
    if n % 2 == 0:
        assert r.first_slip == pytest.approx(2 * r.q_slip, rel=1e-12)


def test_first_slip_of_other_supports_follows_their_largest_shear():
    q1 = interface_first_slip(20)
    assert solve(lj.Cantilever(), lj.Loads(tip_force=(0.0, -1.0))).first_slip == pytest.approx(q1)
    # clamped–clamped, point force F at a from the left support: R_a = F·c²(3a + c)/S³ with c = S − a
    a, c = 20.0, S - 20.0  # the force sits at s = 40 + 20 mm (overhangs of 40 mm)
    r = solve(lj.Clamped(span=S), lj.Loads(points=(lj.PointLoad(60.0, (0.0, -1.0)),)))
    # the redundants come from the trapezoidal compatibility integrals: 1e-5
    assert r.first_slip == pytest.approx(q1 / (c**2 * (3 * a + c) / S**3), rel=1e-5)
    r = solve(lj.SimplySupported(), lj.Loads(distributed=(0.0, -0.01)), length=S)
    assert r.first_slip == pytest.approx(2 * q1, rel=1e-9)  # Q = qS/2 at the supports, total load qS


def test_bilinear_curve_jammed_to_first_slip_then_free_sheets():
    r = solve(lj.ThreePointBending(span=S), lj.Loads(force=-15.0), points=9)
    k_j, k_u = 48 * E * jammed() / S**3, 48 * E * free() / S**3
    load, d, state = r.load, r.deflection, r.fields["state"][:, 0]
    before, after = load <= r.first_slip * (1 + 1e-12), load > r.first_slip * (1 + 1e-12)
    assert np.allclose(d[before], load[before] / k_j, rtol=1e-4)
    assert np.allclose(d[after], r.first_slip / k_j + (load[after] - r.first_slip) / k_u, rtol=1e-4)
    assert r.first_slip in load  # the kink is a step
    assert np.all(state[before] == 0) and np.all(state[after] == 1)


def test_two_sheets_under_a_tip_load_is_the_rigid_plastic_closed_form_also_on_a_cycle():
    """PEERS.md: P_s = (2/3)μpb(2δ); after it w = (P − μpbδ)L³/(3E·I_u). Unloading sticks at the jammed stiffness;
    reverse slip, by symmetry, follows w = (P + μpbδ)L³/(3E·I_u)."""
    length, d = 100.0, H / 2
    r = solve(lj.Cantilever(), lj.Loads(tip_force=(0.0, -1.0)), n=2, length=length, path=(0.0, 1.0, -1.0, 1.0),
              points=19)
    mpb = MU * P * B * d
    ps = 2 / 3 * MU * P * B * 2 * d
    assert r.first_slip == pytest.approx(ps)
    k_j, k_u = 3 * E * B * (2 * d) ** 3 / 12 / length**3, 3 * E * 2 * B * d**3 / 12 / length**3
    first, down, up = r.branches()
    for i, j, offset in ((*first, mpb), (*down, -mpb), (*up, mpb)):
        load, w = r.load[i:j + 1], r.deflection[i:j + 1]
        stuck = r.fields["state"][i:j + 1, 0] == 0
        slipping = ~stuck
        assert np.allclose(w[slipping], (load[slipping] - offset) / k_u, rtol=1e-4)
        if i > 0:  # after a reversal: the jammed stiffness until the load has changed by 2·P_s
            change = np.abs(load - load[0])
            assert np.all(stuck == (change <= 2 * ps * (1 + 1e-9)))
            assert np.allclose(w[stuck] - w[0], (load[stuck] - load[0]) / k_j, rtol=1e-4)


def test_friction_work_of_a_cycle_is_the_loop_area():
    r = solve(lj.ThreePointBending(span=S), lj.Loads(force=-12.0), path=(0.0, 1.0, -1.0, 1.0), points=9)
    start = r.branches()[0][1]
    area = np.trapezoid(r.load[start:], r.deflection[start:])
    assert area > 0 and r.dissipated[-1] - r.dissipated[start] == pytest.approx(area, rel=1e-4)


def test_the_model_says_what_it_cannot_do():
    curved = lj.Beam(length=100, width=B, height=H, layers=20, youngs_modulus=E, friction=MU, arc_radius=200.0)
    with pytest.raises(lj.UnsupportedFeatureError, match="curved"):
        lj.solve(lj.Problem(beam=curved, pressure=P, loads=lj.Loads(tip_force=(0, -1))), "classic")
    surface = lj.ThreePointBending(span=S, load_transfer="surface")
    with pytest.raises(lj.UnsupportedFeatureError, match="load_transfer"):
        solve(surface, lj.Loads(force=-1.0))
    with pytest.raises(lj.InputError, match="solver.points"):
        ClassicOptions(points=-1)


def test_a_legs_points_are_its_equal_steps_its_events_and_its_end():
    """`schedule.steps`: the inner points of `count` equal steps and the events inside the leg (not within the
    landing tolerance of an end, nor outside), in the leg's order, then its end; `lands` to the same tolerance."""
    from layerjam.schedule import TOLERANCE, lands, steps

    assert steps(0.0, 1.0, 3, (0.6, 1.5, -0.2, 1 - 0.1 * TOLERANCE, 0.1 * TOLERANCE)) == [0.25, 0.5, 0.6, 0.75, 1.0]
    assert steps(1.0, -1.0, 1, (0.5, -0.5, -1.5)) == [0.5, 0.0, -0.5, -1.0]
    assert steps(0.0, 2.0, 0, (2 * (1 - 2 * TOLERANCE),)) == [2 * (1 - 2 * TOLERANCE), 2.0]
    assert lands(0.5 * (1 - 0.5 * TOLERANCE), 0.5) and not lands(0.5 * (1 - 2 * TOLERANCE), 0.5)
