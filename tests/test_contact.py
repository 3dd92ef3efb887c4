"""The contact law (vacuum, curvature) on its own and in the layer-wise model: where it must reduce to the vacuum
law, the two-sheet ODE solved independently, and the size of the curvature pressure on the paper's FEA case."""

import numpy as np
import pytest
from scipy.integrate import solve_bvp

import layerjam as lj
from layerjam import cases
from layerjam.cljm import CljmOptions
from layerjam.contact import ContactLaw, force_above
from layerjam.layers import LayersOptions

LAW = ContactLaw("curvature", friction=0.5, pressure=0.1, width=20.0)


def solve(problem, geometry="large", **options):
    return lj.solve(problem, "layers", LayersOptions(geometry=geometry, **options))


def test_law_sign_side_independence_and_no_negative_limit():
    # downward tip force: hogging (κ < 0), upper sheets in tension (S > 0): the interface is pressed harder
    assert LAW.pressure_at(-0.01, 30.0) == pytest.approx(0.1 + 0.01 * 30.0 / 20.0)
    # the same pressure from the free body below the interface: p + κ·(S_below − f_below·N)/b
    kappa, above, below, fraction = -0.02, 12.0, -7.0, 0.3
    total = above + below
    from_below = 0.1 + kappa * (below - (1 - fraction) * total) / 20.0
    assert LAW.pressure_at(kappa, above, total, fraction) == pytest.approx(from_below)
    assert LAW.limit(0.05, 100.0) == 0.0  # p_k < 0: separated, limit 0 (never negative)
    assert LAW.limit(0.0, 1e6) == pytest.approx(0.05)  # κ = 0: μ·p
    vacuum = ContactLaw("vacuum", 0.5, 0.1, 20.0)
    assert np.all(vacuum.limit(np.array([-0.1, 0.1]), np.array([1e3, 1e3])) == 0.05)
    with pytest.raises(lj.InputError, match="contact_pressure"):
        ContactLaw("bag", 0.5, 0.1, 20.0)


def test_force_above_integrates_a_section():
    y = np.linspace(-2.5, 2.5, 11)
    sigma = 3.0 * y + 1.0  # linear: S(y_k) = b·[1.5·y² + y] from y_k to 2.5
    for yk in (-2.5, -0.7, 0.0, 1.3, 2.5):
        exact = 20.0 * ((1.5 * 2.5**2 + 2.5) - (1.5 * yk**2 + yk))
        assert force_above(y, sigma, 20.0, [yk])[0] == pytest.approx(exact, abs=1e-9)


def test_reduces_to_the_vacuum_law_without_friction():
    p0 = lj.Problem(beam=lj.Beam(40.0, 20.0, 5.0, 4, 300.0, 0.0), pressure=0.1, loads=lj.Loads(tip_force=(0, -0.3)))
    a, b = solve(p0, elements=100, steps=10), solve(p0, elements=100, steps=10, contact_pressure="curvature")
    assert np.array_equal(a.tip_dy, b.tip_dy) and np.array_equal(a.extras["tau"], b.extras["tau"])


def test_reduces_to_the_vacuum_law_without_curvature():
    """Pure axial tension: κ = 0 everywhere, p_k = p exactly, and the same answer."""
    beam = cases.paper_fea().beam
    p = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(50.0, 0.0)))
    a, b = solve(p, elements=50, steps=4), solve(p, elements=50, steps=4, contact_pressure="curvature")
    assert np.all(b.extras["pressure"] == 0.1)
    assert np.array_equal(a.tip_dx, b.tip_dx)
    assert b.tip_dx[-1] == pytest.approx(50.0 * 40.0 / (300.0 * 100.0), rel=1e-9)


@pytest.mark.parametrize("geometry", ["small", "large"])
def test_same_curve_in_full_jamming_and_stiffer_after_slip(geometry):
    p = cases.paper_fea(layers=10, tip_force=4.5)
    a = solve(p, geometry, elements=200, steps=45)
    b = solve(p, geometry, elements=200, steps=45, contact_pressure="curvature")
    stuck = a.load < a.q_slip  # Q_slip = 10/3 N: the first slip of the mid-height interface, both geometries
    assert stuck.sum() > 20
    assert np.allclose(a.tip_dy[stuck], b.tip_dy[stuck], rtol=1e-9, atol=0)  # to the solver's tolerance
    assert np.allclose(a.extras["tau"][stuck], b.extras["tau"][stuck], rtol=1e-7, atol=1e-12)
    assert b.deflection[-1] < 0.97 * a.deflection[-1]
    assert not [f for f in b.flags if "small geometry cannot hold" not in f]  # (it rotates past 0.1 rad)


def two_sheet_ode(force, law, elements, geometry):
    """Two sheets in full slip: θ' = (M + δ·D)/(2·E·I_δ), M' = (1 + ε)·(fx·sin θ − fy·cos θ),
    r' = (1 + ε)·t, D' = −b·μ·max(p_1, 0) with p_1 = p − κ·D/b (curvature law; p for the vacuum law), D the
    top sheet's axial force above its share N/2 of the section's force, ε = N/(E·b·h); in small geometry
    θ = 0 in the loads and y' = θ. Solved by solve_bvp."""
    E, b, h, length = 300.0, 20.0, 5.0, 40.0
    delta = h / 2
    bending = 2 * E * b * delta**3 / 12
    fx, fy = force

    def rhs(_, z):
        theta, m, _x, _y, d = z
        kappa = (m + delta * d) / bending
        p1 = law.pressure - (kappa * d / b if law.kind == "curvature" else 0.0 * d)
        slide = -b * law.friction * np.maximum(p1, 0.0)
        if geometry == "small":
            return np.vstack([kappa, -fy + 0 * d, 1 + 0 * d, theta, slide])
        stretch = 1 + (fx * np.cos(theta) + fy * np.sin(theta)) / (E * b * h)
        return np.vstack([kappa, stretch * (fx * np.sin(theta) - fy * np.cos(theta)), stretch * np.cos(theta),
                          stretch * np.sin(theta), slide])

    def bc(za, zb):
        return np.array([za[0], zb[1], za[2], za[3], zb[4]])

    s = np.linspace(0.0, length, elements + 1)
    z0 = np.vstack([np.zeros_like(s), fy * (length - s), s, 0 * s, 0 * s])
    sol = solve_bvp(rhs, bc, s, z0, tol=1e-10, max_nodes=100000)
    assert sol.success
    return sol.sol(s)


@pytest.mark.parametrize("geometry", ["small", "large"])
@pytest.mark.parametrize("kind", ["vacuum", "curvature"])
def test_two_sheets_match_the_ode_along_the_beam(kind, geometry):
    force = (0.0, -8.0)
    p = lj.Problem(beam=lj.Beam(40.0, 20.0, 5.0, 2, 300.0, 0.5), pressure=0.1, loads=lj.Loads(tip_force=force))
    result = solve(p, geometry, elements=400, steps=20, contact_pressure=kind)
    z = two_sheet_ode(force, ContactLaw.of(p, kind), 400, geometry)
    assert np.all(result.fields["state"][-1][1:] == 2)  # the interface slips everywhere but at the clamp
    forces = result.extras["layer_N"][-1]
    d = forces[1] - forces.sum(axis=0) / 2
    assert np.max(np.abs(d - z[4])) < 5e-3 * z[4][0]
    assert result.tip_dy[-1] == pytest.approx(z[3][-1], rel=1e-3)
    assert result.fields["theta"][-1][-1] == pytest.approx(z[0][-1], rel=1e-3)
    if kind == "curvature":  # the effect is there, and of the size the ODE gives
        assert z[4][0] > 1.05 * 0.5 * 0.1 * 20.0 * 40.0


def test_two_sheets_finite_n_continuum_model_matches_the_ode():
    """The finite-n continuum formulation with n = 2 (one interface, its block force the friction carried from the
    tip, `cljm/curvature.py`) against the same ODE: small geometry within 1e-5 with both laws (measured 1.6e-6 and
    1.8e-6: the section law is exact for two sheets); in large geometry the model is 0.7 % off with both laws (no
    axial stretch in the CLJM), but the curvature law's effect, curvature/vacuum, matches within 1e-3 (3e-4)."""
    force = (0.0, -8.0)
    p = lj.Problem(beam=lj.Beam(40.0, 20.0, 5.0, 2, 300.0, 0.5), pressure=0.1, loads=lj.Loads(tip_force=force))
    ratios = []
    for geometry in ("small", "large"):
        tips = {}
        for kind in ("vacuum", "curvature"):
            z = two_sheet_ode(force, ContactLaw.of(p, kind), 400, geometry)
            result = lj.solve(p, "cljm", CljmOptions(geometry=geometry, contact_pressure=kind))
            tips[kind] = result.tip_dy[-1], z[3][-1]
            if geometry == "small":
                assert result.tip_dy[-1] == pytest.approx(z[3][-1], rel=1e-5)
                assert result.fields["theta"][-1][-1] == pytest.approx(z[0][-1], rel=1e-5)
        ratios.append([tips["curvature"][k] / tips["vacuum"][k] for k in (0, 1)])
    assert ratios[1][0] == pytest.approx(ratios[1][1], abs=1e-3)
    assert ratios[0][1] < 0.98  # the law matters here


def curvature_pressure(result, step):
    """p_k/p − 1 after the fact (interfaces × nodes) from a layer-wise result's sheet forces and θ(s)."""
    law = ContactLaw.of(result.problem, "curvature")
    kappa = np.gradient(result.fields["theta"][step], result.s)
    return law.stack_pressure(kappa, result.extras["layer_N"][step]) / law.pressure - 1


def test_curvature_pressure_on_the_paper_fea_case_has_the_size_the_issue_states():
    """After the fact on the vacuum-law solution (small geometry, n = 10): κ·S/b at the clamp is about 10 % of p
    at 4 N and 120 % at 5.5 N (issue 10); it vanishes at the tip."""
    p = cases.paper_fea(layers=10, tip_force=5.5, profile_load_factors=(4.0 / 5.5,))
    result = solve(p, "small", elements=320, steps=55)
    at4 = curvature_pressure(result, result.step_at(4.0 / 5.5))
    at55 = curvature_pressure(result, -1)
    assert at4[:, 0].max() == pytest.approx(0.10, abs=0.02)
    assert at55[:, 0].max() == pytest.approx(1.2, rel=0.1)
    assert np.all(at55[:, 0] >= 0) and np.abs(at55[:, -1]).max() < 0.01


@pytest.mark.parametrize("geometry, force, moment", [("large", 5.0, 80.0), ("small", 3.0, 60.0)])
def test_separation_is_flagged_and_the_limit_never_negative(geometry, force, moment):
    """Sheet forces set by a tip moment (the solid section's end stress, barely changed by μ = 0.05) on a stack
    that a tip force bends the other way near the clamp: κ·(S_k − f_k·N) > 0 there, p_k falls below zero."""
    beam = lj.Beam(length=40.0, width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.05)
    p = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0.0, -force), tip_moment=moment))
    result = solve(p, geometry, elements=100, steps=20, contact_pressure="curvature")
    assert any("p_k ≤ 0" in flag and "s = 0 mm" in flag for flag in result.flags)
    vacuum = solve(p, geometry, elements=100, steps=20)
    assert not [f for f in vacuum.flags if "small geometry cannot hold" not in f]
    if geometry == "large":
        separated = result.extras["pressure"] <= 0
        assert separated.any()
        assert np.all(result.extras["friction_limit"] >= 0) and np.all(result.extras["friction_limit"][separated] == 0)
