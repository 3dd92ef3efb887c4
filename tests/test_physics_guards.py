"""Guards found by the mutation audit: each test goes red when a line of the physics it names is broken on purpose
(docs/mutation-audit.md). Closed forms, limits and equilibrium identities only; every test runs in
well under a second unless it says otherwise. Units: N, mm, MPa."""

from types import SimpleNamespace

import numpy as np
import pytest

import layerjam as lj
from conftest import exact_integral
from layerjam.cljm import CljmOptions
from layerjam.cljm.consistent import ConsistentLaw, DiscreteLaw
from layerjam.cljm.formulations import make
from layerjam.cljm.normal import axial_residual, jamming_axial_force, normal_stress, sliding_stress
from layerjam.cljm.section import SectionLaw
from layerjam.contact import ContactLaw
from layerjam.design.metrics import result_row
from layerjam.kinematics import elastic_line
from layerjam.layers import LayersOptions
from layerjam.layers.large import LargeSolver
from layerjam.layers.pressure import small_pressure
from layerjam.layers.solver import Solver
from layerjam.result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING
from layerjam.statics import centre_line, internal_forces, statics

E = 300.0
B, H, MU, P = 20.0, 5.0, 0.5, 0.1  # the paper's FEA section


def section(layers: int = 10) -> SectionLaw:
    return SectionLaw(B, H, layers, MU, P)


# ---- section laws: the state code agrees with the slip boundary (Eq. 5, 6, 9) --------------------------------
@pytest.mark.parametrize("make_law", [lambda s: s, lambda s: ConsistentLaw(s, E), lambda s: DiscreteLaw(s, E)])
@pytest.mark.parametrize("layers", [3, 10, 25])
def test_state_code_is_the_slip_boundary(make_law, layers):
    """Full jamming ⇔ |Q| ≤ first onset, full slipping ⇔ y_s = h/2 − δ, half slipping in between (Eq. 5, 6, 9)."""
    sec = section(layers)
    law = make_law(sec)
    q = np.linspace(0.0, 8.0, 8001)
    y_s, state = law.slip_boundary(q), law.state(q)
    gap = np.minimum(y_s, sec.y_s_max - y_s)
    clear = gap > 1e-9 * H  # leave out the |Q| within round-off of a threshold
    np.testing.assert_array_equal(state[clear], HALF_SLIPPING)
    np.testing.assert_array_equal(state[q < law.q_slip * (1 - 1e-9)], FULL_JAMMING)
    assert np.all(state[q > law.q_slip * (1 + 1e-9)] != FULL_JAMMING)
    full = np.isclose(y_s, sec.y_s_max, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(state[full], FULL_SLIPPING)
    assert full.any() and (clear.any() or layers == 3)  # n = 3: the one level of interfaces is the outer one
    # the paper's section reaches h/2 − δ exactly at Q_max (Eq. 6 meets Eq. 9)
    if law is sec:
        assert law.state(sec.q_max * (1 + 1e-6)) == FULL_SLIPPING
        assert law.state(sec.q_max * (1 - 1e-6)) == HALF_SLIPPING


# ---- consistent and finite-n laws -----------------------------------------------------------------------------
@pytest.mark.parametrize("make_law", [ConsistentLaw, DiscreteLaw])
@pytest.mark.parametrize("layers", [4, 10, 25])
def test_fully_slipped_stack_keeps_the_stiffness_of_n_free_layers(make_law, layers):
    """Above the full-slip threshold ψ = q·S(q) grows by 1/(E·n·b·δ³/12) per newton, continuously."""
    law = make_law(section(layers), E)
    free = layers * B * (H / layers) ** 3 / 12
    q = law.q_full * np.array([1.0, 1.2, 1.7, 3.0])
    psi = q * law.secant_compliance(q)
    np.testing.assert_allclose(np.diff(psi) / np.diff(q), 1 / (E * free), rtol=1e-9)
    below = law.q_full * (1 - 1e-9)
    assert below * float(law.secant_compliance(below)) == pytest.approx(psi[0], rel=1e-6)


@pytest.mark.parametrize("layers", [3, 5, 11, 25])
def test_finite_n_first_onset_for_odd_n(layers):
    """For odd n the first interfaces sit at ±δ/2: τ of Eq. 3 reaches μp there at Q_slip/(1 − 1/n²) (PEERS.md)."""
    sec = section(layers)
    law = DiscreteLaw(sec, E)
    assert law.q_slip == pytest.approx(sec.q_slip / (1 - 1 / layers**2), rel=1e-12)
    assert float(sec.shear_stress(law.q_slip * (1 - 1e-9), sec.delta / 2)) == pytest.approx(sec.mu_p, rel=1e-8)


@pytest.mark.parametrize("layers", [2, 3, 4, 10, 25])
def test_finite_n_gain_reproduces_the_onsets_at_the_uniform_limit(layers):
    """onsets = G·L (docs/cljm.md): with every interface at the vacuum limit μp, G·(μp, …, μp) is the onsets."""
    law = DiscreteLaw(section(layers), E)
    np.testing.assert_allclose(law.gain @ np.full(len(law.onsets), MU * P), law.onsets, rtol=1e-12)
    # and it is linear in the limits: doubling μ doubles every onset
    double = DiscreteLaw(SectionLaw(B, H, layers, 2 * MU, P), E)
    np.testing.assert_allclose(law.gain @ np.full(len(law.onsets), 2 * MU * P), double.onsets, rtol=1e-12)


# ---- normal stress (Eq. 10–18) --------------------------------------------------------------------------------
def _eq18_run(growing: bool = True):
    """A cantilever whose every section half-slips (a run from the clamp, Eq. 18) under a constant axial force."""
    s = np.linspace(0.0, 40.0, 81)
    N = np.full(s.size, 2.0)
    y_s = np.linspace(0.5, 1.5, s.size)
    return s, N, y_s if growing else y_s[::-1].copy()


@pytest.mark.parametrize("growing", [True, False])
def test_eq18_run_carries_the_whole_axial_force(growing):
    """Where the whole beam half-slips the run starts at the clamp with Eq. 18: N_J = N·(1 − 2y_s/h), the sliding
    region at N/(b·h); with N constant along s, N_J + ∫σ_S·b dy = N on every section (no residual)."""
    s, N, y_s = _eq18_run(growing)
    n_j = jamming_axial_force(N, y_s, H)
    assert n_j[0] == pytest.approx(N[0] * (1 - 2 * y_s[0] / H), rel=1e-12)  # Eq. 18
    level, sigma_s = sliding_stress(N, n_j, y_s, B, H)
    np.testing.assert_allclose(sigma_s[0][level < y_s[0]], N[0] / (B * H), rtol=1e-12)
    residual = axial_residual(N, n_j, y_s, level, sigma_s, B, H)
    assert np.max(np.abs(residual)) <= 1e-9 * N[0]
    assert np.all(np.isnan(sigma_s[level[None, :] >= y_s[:, None]]))  # σ_S only inside the sliding region
    assert not np.any(np.isnan(sigma_s[level[None, :] < y_s[:, None]]))
    # and the section's σ(y) integrates to N and to −M (Eq. 10, 12) at a station
    i, M = 40, -30.0
    y = np.linspace(-H / 2, H / 2, 4001)
    sigma = normal_stress(y, n_j[i], M, y_s[i], B, H, level, sigma_s[i])
    breaks = (-y_s[i], y_s[i])
    axial = exact_integral(lambda v: np.interp(v, y, sigma) * B, -H / 2, H / 2, np.concatenate((y, breaks)))
    moment = exact_integral(lambda v: np.interp(v, y, sigma) * v * B, -H / 2, H / 2, np.concatenate((y, breaks)))
    assert axial == pytest.approx(N[0], rel=2e-3)  # the frozen stress is tracked on LEVELS heights
    assert moment == pytest.approx(-M, rel=1e-6)


@pytest.mark.parametrize("formulation", ["paper", "continuum"])
def test_energy_sigma_field_balances_the_section_forces(formulation):
    """The σ field of the energy balance (Eq. 10 with Eq. 12's K_J and N_J of Eq. 16–18): ∫σ·b dy = N and
    ∫σ·y·b dy = −M on every section, jammed or half slipping."""
    problem = lj.paper_fea(10, 4.0)
    form = make(problem, CljmOptions(formulation=formulation, geometry="small"))
    s = np.linspace(0.0, 40.0, 41)
    q = np.linspace(2.0, 4.3, s.size)  # jammed near s = 0, half slipping beyond: a run from a jamming neighbour
    N = np.full(s.size, 1.5)
    M = -4.0 * (40.0 - s) - 3.0
    y_s = form.slip_boundary(q)
    y = np.unique(np.concatenate((np.linspace(-H / 2, H / 2, 2001), y_s, -y_s)))
    sigma = form.sigma_field(y, N, M, np.zeros_like(s), q)
    assert (y_s == 0).any() and (y_s > 0.5).any()
    for k in range(s.size):
        pts = np.concatenate((y, [y_s[k], -y_s[k]]))
        axial = exact_integral(lambda v, r=sigma[k]: np.interp(v, y, r) * B, -H / 2, H / 2, pts)
        moment = exact_integral(lambda v, r=sigma[k]: np.interp(v, y, r) * v * B, -H / 2, H / 2, pts)
        assert moment == pytest.approx(-M[k], rel=1e-6)
        assert axial == pytest.approx(N[k], rel=1e-6)


# ---- statics and the elastic line -----------------------------------------------------------------------------
STRIP = lj.Beam(length=180.0, width=60.0, height=2.0, layers=20, youngs_modulus=1700.0, friction=0.55)


def test_uniform_load_with_overhangs_reactions_and_mid_span_moment():
    """A uniform load q on a beam with overhangs c = (L − S)/2 on simple supports: each reaction is −q·L/2, the
    overhangs hog by q·c²/2 at the supports, mid-span M = q·L·(L/8 − S/4) (dM/ds = Q, M > 0 sagging)."""
    q, span = -0.01, 100.0
    problem = lj.Problem(beam=STRIP, pressure=0.068, loads=lj.Loads(distributed=(0.0, q)),
                         support=lj.SimplySupported(span=span))
    s = np.linspace(0.0, 180.0, 3601)
    st = statics(problem, s)
    for _, rx, ry in st.reactions:
        assert ry == pytest.approx(-q * 180.0 / 2, rel=1e-9) and rx == 0
    c = (180.0 - span) / 2
    assert float(np.interp(90.0, s, st.M)) == pytest.approx(q * 180.0 * (180.0 / 8 - span / 4), rel=1e-6)
    assert float(np.interp(c, s, st.M)) == pytest.approx(q * c**2 / 2, rel=1e-6)


def test_simply_supported_rotation_is_the_slope_of_the_deflection():
    """θ of the elastic line is w′ with the rigid-body rotation removed: a central load F on simple supports gives
    θ(a) = F·S²/(16EI) at the left support and θ = 0 at mid-span."""
    force, span = -2.0, 100.0
    ei = STRIP.youngs_modulus * STRIP.solid_inertia
    problem = lj.Problem(beam=STRIP, pressure=0.068, loads=lj.Loads(force=force),
                         support=lj.ThreePointBending(span=span))
    s = np.linspace(0.0, 180.0, 3601)
    theta, w = elastic_line(s, statics(problem, s).M / ei, problem.support, STRIP)
    assert float(np.interp(40.0, s, theta)) == pytest.approx(force * span**2 / (16 * ei), rel=1e-5)
    assert float(np.interp(90.0, s, theta)) == pytest.approx(0.0, abs=1e-9 * abs(force * span**2 / ei))
    np.testing.assert_allclose(np.gradient(w, s)[5:-5], theta[5:-5], atol=1e-6 * abs(force * span**2 / ei))


@pytest.mark.parametrize("which", ["tip", "vertical tip", "point", "distributed"])
def test_internal_forces_on_a_curved_shape_obey_eq1(which):
    """Eq. 1–2 on a bent centre line (an arc, θ = κ0·s) under oblique dead loads: dM/ds = Q,
    dN/ds = −Q·θ′ − q·t and dQ/ds = N·θ′ + q·n, with N = F_out·t, Q = −F_out·n (central differences, O(ds²))."""
    s = np.linspace(0.0, 40.0, 8001)
    kappa0 = 0.03
    theta = kappa0 * s
    x, y = centre_line(s, theta)
    tip = {"tip": (0.7, -1.3), "vertical tip": (0.0, -1.3)}.get(which, (0.0, 0.0))
    q = (0.02, -0.05) if which == "distributed" else (0.0, 0.0)
    points = (lj.PointLoad(25.0, (0.9, -0.4)),) if which == "point" else ()
    loads = lj.Loads(tip_force=tip, distributed=q, points=points)
    qs = loads.distributed_at(s) if which == "distributed" else None
    N, Q, M = internal_forces(s, theta, x, y, loads, 1.0, qs, points)
    assert np.ptp(M) > 1.0
    ds = s[1] - s[0]
    inner = np.abs(s[1:-1] - 25.0) > 2 * ds  # away from the point force
    d = {k: (v[2:] - v[:-2]) / (2 * ds) for k, v in (("N", N), ("Q", Q), ("M", M))}
    t = np.stack([np.cos(theta), np.sin(theta)])[:, 1:-1]
    n = np.stack([-np.sin(theta), np.cos(theta)])[:, 1:-1]
    qt, qn = q[0] * t[0] + q[1] * t[1], q[0] * n[0] + q[1] * n[1]
    scale = np.max(np.abs(Q)) + np.max(np.abs(N)) + 1e-3
    np.testing.assert_allclose(d["M"][inner], Q[1:-1][inner], atol=1e-6 * scale)
    np.testing.assert_allclose(d["N"][inner], (-Q[1:-1] * kappa0 - qt)[inner], atol=1e-6 * scale)
    np.testing.assert_allclose(d["Q"][inner], (N[1:-1] * kappa0 + qn)[inner], atol=1e-6 * scale)


# ---- layer-wise model ----------------------------------------------------------------------------------------
def _soft_stack(layers: int = 4, force: float = 2.0):
    beam = lj.Beam(layers=layers, friction=MU, length=40.0, width=B, height=H, youngs_modulus=E)
    return lj.Problem(beam=beam, pressure=P, loads=lj.Loads(tip_force=(0.0, -force)))


@pytest.mark.parametrize("geometry", ["small", "large"])
def test_stuck_stack_stores_all_the_work_clapeyron(geometry):
    """While nothing slips the stack is elastic: the stored energy (sheets + stick springs τ²/(2k_t)) equals the
    work of the loads, ½·F·w in small geometry (Clapeyron). A soft k_t = E/(20δ) makes the springs' share large."""
    problem = _soft_stack()
    kt = 0.05 * E / (H / 4)
    result = lj.solve(problem, "layers", LayersOptions(geometry=geometry, stick_stiffness=kt, elements=80, steps=4))
    assert result.fields["state"].max() == 0
    work, stored = result.extras["external_work"], result.extras["elastic_energy"]
    np.testing.assert_allclose(stored[1:], work[1:], rtol=1e-4)
    if geometry == "small":
        clapeyron = 0.5 * result.tip_force * result.tip_deflection
        np.testing.assert_allclose(work, clapeyron, rtol=1e-9, atol=1e-15)
    # the springs hold a real share: the sheets alone store less than the work
    rigid = lj.solve(problem, "layers", LayersOptions(geometry=geometry, stick_stiffness=1e3 * kt, elements=80,
                                                      steps=4))
    assert work[-1] > 1.02 * rigid.extras["external_work"][-1]


def test_sheet_stresses_carry_the_section_forces():
    """σ at the bottom and top face of every sheet (linear across it) integrates to N and to −M of the section
    (∫σ·b dy = N, ∫σ·y·b dy = −M), before and after slip, with an axial tip force too."""
    problem = lj.Problem(beam=_soft_stack(layers=5).beam, pressure=P, loads=lj.Loads(tip_force=(1.5, -4.5)))
    result = lj.solve(problem, "layers", LayersOptions(elements=100, steps=10))
    assert result.fields["state"][-1].max() > 0
    sigma = result.extras["layer_sigma"]  # (steps, n, bottom/top, nodes)
    y_i = result.extras["layer_y"][None, :, None]
    d = H / 5
    bottom, top = sigma[:, :, 0], sigma[:, :, 1]
    axial = (B * d * 0.5 * (bottom + top)).sum(axis=1)
    moment = (B * d * (y_i * 0.5 * (bottom + top) + d * (top - bottom) / 12)).sum(axis=1)
    scale = np.max(np.abs(result.fields["M"]))
    np.testing.assert_allclose(axial, result.fields["N"], atol=1e-6 * scale / H)
    np.testing.assert_allclose(moment, -result.fields["M"], atol=1e-6 * scale)


def test_large_geometry_loads_are_the_gradient_of_their_potential():
    """Dead loads are conservative: the generalised forces of the large model (tip force, distributed load, tip
    moment, on θ and on every sheet) are ∂/∂x of the load's work Σ F_e·Δr_e + f_M·x, at a stretched, bent state."""
    problem = lj.Problem(beam=_soft_stack(layers=3).beam, pressure=P,
                         loads=lj.Loads(tip_force=(0.8, -1.0), distributed=(0.02, -0.03), tip_moment=-5.0))
    run = LargeSolver(problem, LayersOptions(geometry="large", elements=12), ContactLaw.of(problem))
    rng = np.random.default_rng(7)
    x = rng.normal(size=run.mesh.ndof)
    x[run.mesh.theta_dof[1:]] = np.cumsum(rng.uniform(-0.3, 0.1, run.mesh.elements))  # rotations up to ~1 rad
    x[run.mesh.u_dof[:, 1:].ravel()] *= 0.3  # sheet strains of order 0.1: the chords stretch visibly
    forces = run.residual_loads(x, 1.0)
    h = 1e-6
    numeric = np.array([(run.load_potential(x + h * e) - run.load_potential(x - h * e)) / (2 * h)
                        for e in np.eye(run.mesh.ndof)])
    np.testing.assert_allclose(forces, numeric, rtol=1e-6, atol=1e-7 * np.max(np.abs(forces)))


def test_sheet_axial_forces_at_the_free_end_are_the_applied_share():
    """At a free tip each sheet carries its share fx/n of the axial tip force, whatever the interfaces did: the
    recovery's lumped interface force belongs to the element before the last node, not to the tip."""
    problem = lj.Problem(beam=_soft_stack(layers=5).beam, pressure=P, loads=lj.Loads(tip_force=(1.5, -4.5)))
    result = lj.solve(problem, "layers", LayersOptions(elements=100, steps=10))
    assert result.fields["state"][-1].max() > 0
    expected = np.broadcast_to(result.load_factor[:, None] * 1.5 / 5, (result.steps, 5))
    np.testing.assert_allclose(result.extras["layer_N"][:, :, -1], expected, atol=1e-9)


def test_recorded_slip_of_a_stuck_interface_is_its_spring_stretch():
    """While an interface sticks, g = u_{k+1} − u_k + δ·w′ is the stick spring's stretch: k_t·g = τ_xy = −τ."""
    kt = 0.5 * E / (H / 4)
    result = lj.solve(_soft_stack(), "layers", LayersOptions(stick_stiffness=kt, elements=80, steps=4))
    assert result.fields["state"].max() == 0
    tau, slip = result.extras["tau"], result.extras["slip"]
    assert np.max(np.abs(tau)) > 0.3 * MU * P
    np.testing.assert_allclose(kt * slip, -tau, atol=1e-9 * MU * P)


def test_large_geometry_profiles_carry_the_moment_of_free_sheets():
    """A frictionless stack in large geometry bends each sheet on its own: the recorded σ profile (linear across
    each sheet, σ_i = E·(ε_i − (y − y_i)·κ)) integrates to −M at every station."""
    beam = lj.Beam(layers=3, friction=0.0, length=40.0, width=B, height=H, youngs_modulus=E)
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(tip_force=(0.0, -2.0)), stations=(5.0, 20.0),
                         profile_load_factors=(1.0,))
    result = lj.solve(problem, "layers", LayersOptions(geometry="large", elements=200, steps=5))
    step = result.step_at(1.0)
    for station in (5.0, 20.0):
        profile = result.profile(station, 1.0)
        y, sigma = profile.y.reshape(-1, 2), profile.sigma.reshape(-1, 2)  # bottom/top face of each sheet
        moment = np.sum(B * (y[:, 1] - y[:, 0]) * (0.5 * (sigma[:, 0] + sigma[:, 1]) * y.mean(axis=1)
                                                    + (sigma[:, 1] - sigma[:, 0]) * (y[:, 1] - y[:, 0]) / 12))
        m = float(np.interp(station, result.s, result.fields["M"][step]))
        assert moment == pytest.approx(-m, rel=1e-5)
    assert abs(result.fields["theta"][step][-1]) > 0.2  # a finite rotation


# ---- what a machine reads: the deflection along the load ------------------------------------------------------
def _jammed_cantilever(loads: lj.Loads) -> lj.Result:
    beam = lj.Beam(length=40.0, width=B, height=H, layers=10, youngs_modulus=E, friction=MU)
    return lj.solve(lj.Problem(beam=beam, pressure=P, loads=loads), "classic")


def test_deflection_of_an_oblique_tip_force_is_along_the_force():
    """A jammed cantilever under F = |F|·(cos φ, sin φ) at the tip moves by (F_x·L/(E·A), F_y·L³/(3E·I)); what a
    machine reads is that displacement projected on the force: |F|·(cos²φ·L/(E·A) + sin²φ·L³/(3E·I))."""
    fx, fy = 2.0, -0.05
    result = _jammed_cantilever(lj.Loads(tip_force=(fx, fy)))
    area, inertia = B * H, B * H**3 / 12
    expected = (fx**2 * 40.0 / (E * area) + fy**2 * 40.0**3 / (3 * E * inertia)) / np.hypot(fx, fy)
    assert result.fields["state"][-1].max() == 0
    assert result.deflection[-1] == pytest.approx(expected, rel=1e-4)
    assert fx**2 * 40.0 / (E * area) > 0.3 * expected  # the axial part matters here


def test_deflection_under_a_distributed_load_is_its_work_conjugate_mean():
    """A distributed load q = (qx, qy) alone: the deflection is ∫q·d ds/|∫q ds|; on a jammed cantilever the means
    are qx·L²/(3E·A) along s and qy·L⁴/(20E·I) across, so it is (qx²·L²/(3EA) + qy²·L⁴/(20EI))/|q|."""
    qx, qy = 0.05, -0.001
    result = _jammed_cantilever(lj.Loads(distributed=(qx, qy)))
    area, inertia = B * H, B * H**3 / 12
    along, across = qx**2 * 40.0**2 / (3 * E * area), qy**2 * 40.0**4 / (20 * E * inertia)
    assert result.deflection[-1] == pytest.approx((along + across) / np.hypot(qx, qy), rel=1e-4)
    assert along > 0.3 * across


@pytest.mark.parametrize("friction", [0.0, MU])
def test_large_geometry_tip_moment_bends_any_stack_into_the_solid_arc(friction):
    """Pure bending has no shear: a tip moment M, applied as the solid section's linear end stress, bends a stack
    of any friction like the solid beam, into a circular arc κ = M/(E·b·h³/12) with nothing slipping; the tip at
    (sin(κL)/κ, (1 − cos κL)/κ)."""
    beam = lj.Beam(layers=4, friction=friction, length=40.0, width=B, height=H, youngs_modulus=E)
    moment = 400.0  # κL ≈ 0.26 rad
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(tip_moment=moment))
    result = lj.solve(problem, "layers", LayersOptions(geometry="large", elements=100, steps=4))
    kappa = moment / (E * B * H**3 / 12)
    step = -1
    assert result.fields["theta"][step][-1] == pytest.approx(kappa * 40.0, rel=1e-6)
    assert result.fields["x"][step][-1] == pytest.approx(np.sin(kappa * 40.0) / kappa, rel=1e-5)
    assert result.fields["y"][step][-1] == pytest.approx((1 - np.cos(kappa * 40.0)) / kappa, rel=1e-4)


@pytest.mark.parametrize("geometry", ["small", "large"])
def test_uniform_load_on_a_frictionless_stack_is_n_free_cantilevers(geometry):
    """A frictionless stack under a small uniform load q bends as n free sheets: w_tip = q·L⁴/(8E·n·b·δ³/12), in
    both geometries (the large one at a tip rotation of 3e-4 rad). Small geometry within 1e-5: its element keeps
    each slip linear inside an element, which stiffens free sheets by about (l_e/(2L))² (measured 7.9e-6)."""
    beam = lj.Beam(layers=4, friction=0.0, length=40.0, width=B, height=H, youngs_modulus=E)
    q = -1e-4
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(distributed=(0.0, q)))
    result = lj.solve(problem, "layers", LayersOptions(geometry=geometry, elements=200, steps=2))
    free = 4 * B * (H / 4) ** 3 / 12
    rel = 1e-5 if geometry == "small" else 1e-6
    assert result.tip_dy[-1] == pytest.approx(q * 40.0**4 / (8 * E * free), rel=rel)


# ---- two sheets: closed forms of the interface law (PEERS.md) -------------------------------------------------
TWO = dict(layers=2, length=40.0, width=B, height=H, youngs_modulus=E)


@pytest.mark.parametrize("support", ["cantilever", "three_point"])
@pytest.mark.parametrize("kt", [1.0, 10.0])
def test_two_stuck_sheets_are_newmarks_partial_interaction(support, kt):
    """Two sheets glued by an elastic interface of slip modulus K = k_t·b (no friction limit reached): Newmark,
    Siess & Viest (1951). Cantilever: w = PL³/(3EI∞) + (P/K)(EA_p·r/EI∞)²·[L − tanh(αL)/α]; simply supported,
    central load: w = PS³/(48EI∞) + (P/2K)(EA_p·r/EI∞)²·[S/2 − tanh(αS/2)/α]."""
    beam = lj.Beam(friction=1e6, **TWO)
    d, force, length = H / 2, 1.0, 40.0
    if support == "cantilever":
        loads, holder = lj.Loads(tip_force=(0.0, -force)), lj.Cantilever()
    else:
        loads, holder = lj.Loads(force=-force), lj.ThreePointBending()
    result = lj.solve(lj.Problem(beam=beam, pressure=P, loads=loads, support=holder), "layers",
                      LayersOptions(stick_stiffness=kt, elements=200, steps=1))
    K = kt * B
    ei0, ea_p, r = E * B * d**3 / 6, E * B * d / 2, d
    ei = 4 * ei0
    alpha = np.sqrt(K * ei / (ea_p * ei0))
    coupling = (ea_p * r / ei) ** 2
    if support == "cantilever":
        expected = force * length**3 / (3 * ei) + force / K * coupling * (length - np.tanh(alpha * length) / alpha)
    else:
        half = length / 2
        expected = force * length**3 / (48 * ei) + force / (2 * K) * coupling * (half - np.tanh(alpha * half) / alpha)
    assert result.deflection[-1] == pytest.approx(expected, rel=1e-4)
    rigid = force * length**3 / ((3 if support == "cantilever" else 48) * ei)
    assert expected > 1.02 * rigid  # the interface's compliance shows


def test_two_slipping_sheets_are_the_rigid_plastic_closed_form():
    """Two sheets under a tip load slip all along at P_s = (2/3)μpb(2δ); after it w = (P − μpbδ)·L³/(3E·I_u),
    I_u = 2bδ³/12: the free-sheet slope with the friction force μpbδ per sheet pair as an offset."""
    beam = lj.Beam(friction=MU, **TWO)
    d, length = H / 2, 40.0
    p_slip = 2 / 3 * MU * P * B * 2 * d
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(tip_force=(0.0, -1.6 * p_slip)))
    result = lj.solve(problem, "layers", LayersOptions(elements=200, steps=20))
    assert result.first_slip == pytest.approx(p_slip, rel=1e-6)
    after = result.load > 1.01 * p_slip
    free = (result.load[after] - MU * P * B * d) * length**3 / (3 * E * 2 * B * d**3 / 12)
    np.testing.assert_allclose(result.deflection[after], free, rtol=1e-4)


# ---- the continuum formulations' Jacobian and flags -----------------------------------------------------------
@pytest.mark.parametrize("formulation", ["paper", "continuum", "finite_n"])
def test_curvature_slope_is_the_derivative_of_the_response(formulation):
    """∂κ/∂Q at fixed M that Newton uses (shape and redundants) is the derivative of the section response, on
    the virgin branch from a half-slipping state (central differences)."""
    form = make(lj.paper_fea(10, 4.0), CljmOptions(formulation=formulation, geometry="small"))
    origin = SimpleNamespace(alpha=0.0, Q=np.zeros(3), M=np.zeros(3), kappa=np.zeros(3), m=1.0)
    q0 = np.array([3.6, 3.9, 4.2])
    zero = np.zeros(3)
    m_old = -40.0 * 0.97 * q0  # the last accepted state: 3 % below, on the same sections
    k_old, y_old, q_old, _ = form.response(0.97 * q0, m_old, dict(M=zero, kappa=zero, y_s=zero, q_eff=zero), origin)
    old = dict(M=m_old, kappa=k_old, y_s=y_old, q_eff=q_old)
    M = -40.0 * q0
    h = 1e-5
    slope = form.curvature_slope(q0, M, form.response(q0, M, old, origin)[2], old, origin)
    plus = form.response(q0 + h, M, old, origin)[0]
    minus = form.response(q0 - h, M, old, origin)[0]
    np.testing.assert_allclose(slope, (plus - minus) / (2 * h), rtol=1e-4)
    assert np.all(np.abs(slope) > 0)


def test_inadmissible_sections_are_those_whose_printed_shear_law_exceeds_mu_p():
    """The paper's full-slip quadratic keeps |τ| ≤ μp only up to |Q| = μ·p·b·(h − 2δ/3): exactly the sections the
    result marks `inadmissible` have a τ profile above μp (checked on the profile itself)."""
    sec = section(10)
    y = np.linspace(-H / 2, H / 2, 4001)
    peak = lambda q: np.max(np.abs(sec.shear_stress(q, y))) / sec.mu_p  # noqa: E731
    assert peak(sec.q_admissible * (1 - 1e-3)) <= 1 + 1e-9 < peak(sec.q_admissible * (1 + 1e-3))
    problem = lj.Problem(beam=lj.paper_fea(10).beam, pressure=P,
                         loads=lj.Loads(tip_force=(0.0, -4.0), distributed=(0.0, -0.03)))  # |Q| from 4 to 5.2 N
    result = lj.solve(problem, "cljm", CljmOptions(formulation="paper", geometry="small"))
    step = result.step_at(1.0)
    marked = result.extras["inadmissible"][step]
    above = np.array([peak(q) > 1 + 1e-9 for q in result.fields["Q"][step]])
    np.testing.assert_array_equal(marked, above)
    assert marked.any() and not marked.all() and any("h − 2δ/3" in flag for flag in result.flags)


@pytest.mark.parametrize("jammed_side", ["clamp", "tip"])
def test_runs_from_a_jamming_neighbour_keep_the_axial_force(jammed_side):
    """A half-slipping run starts at its jamming neighbour, where N_J = N (Eq. 16–17 integrated away from it),
    whichever side that is; where y_s grows away from it the frozen sliding stress (Eq. 13–14) and N_J add up to
    N exactly, with N varying along s."""
    s = np.linspace(0.0, 40.0, 41)
    N = 1.0 + 0.05 * s
    y_s = np.clip((s - 8.0) / 20.0 if jammed_side == "clamp" else (30.0 - s) / 20.0, 0.0, 1.5)
    n_j = jamming_axial_force(N, y_s, H)
    level, sigma_s = sliding_stress(N, n_j, y_s, B, H)
    residual = axial_residual(N, n_j, y_s, level, sigma_s, B, H)
    assert (y_s > 0).sum() > 10 and (y_s == 0).sum() > 5
    np.testing.assert_allclose(n_j[y_s == 0], N[y_s == 0], rtol=1e-15)
    assert np.max(np.abs(residual)) <= 1e-9 * np.max(N)


def test_curvature_pressure_of_a_stuck_stack_is_the_closed_form():
    """A stuck cantilever carries the solid section's stresses: N_i = −M·y_i·b·δ/I, κ = M/(E·I), so the curvature
    contact law gives p_k = p + M²·δ·Σ_{j>k} y_j/(E·I²) ≥ p at every interface (layers/pressure.py, small
    geometry, from the all-stick solution at load factor 1)."""
    n, force = 4, -2.0
    problem = lj.Problem(beam=_soft_stack(layers=n).beam, pressure=P, loads=lj.Loads(tip_force=(0.0, force)))
    run = Solver(problem, LayersOptions(contact_pressure="curvature", elements=100))
    u = run.solve_tangent(np.zeros(len(run.gp), np.int8), run.force)
    pk = small_pressure(run, u).reshape(-1, n - 1).T  # (interfaces, nodes)
    inertia = B * H**3 / 12
    M = (40.0 - run.mesh.s) * force
    above = np.cumsum(run.mesh.layer_y[::-1])[::-1][1:]  # Σ_{j>k} y_j
    exact = P + M[None, :] ** 2 * (H / n) * above[:, None] / (E * inertia**2)
    inner = slice(2, -2)  # the end nodes take the end element's force (half an element off)
    np.testing.assert_allclose(pk[:, inner], exact[:, inner], atol=1e-5 * np.max(exact - P))
    assert np.max(exact - P) > 1e-3


@pytest.mark.parametrize("geometry", ["small", "large"])
def test_energy_balance_with_soft_stick_springs_on_a_cycle(geometry):
    """Work of the loads = stored energy (sheets + stick springs) + friction work Σ τ_c·|Δg_p|, on a load cycle
    through slip, with a stick stiffness soft enough (k_t = E/(10δ)) that the springs' share and the return
    mapping's plastic slip g_p = g − τ/k_t both count."""
    kt = 0.1 * E / (H / 4)
    beam = lj.Beam(layers=4, friction=MU, length=40.0, width=B, height=H, youngs_modulus=E)
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(tip_force=(0.0, -4.5)), path=(0.0, 1.0, -0.8, 0.6))
    result = lj.solve(problem, "layers", LayersOptions(geometry=geometry, stick_stiffness=kt, elements=80, steps=40))
    work, stored = result.extras["external_work"], result.extras["elastic_energy"]
    assert result.fields["state"].max() > 0 and result.dissipated[-1] > 0.2 * work.max()
    np.testing.assert_allclose(stored + result.dissipated, work, atol=1e-3 * work.max())  # trapezoidal work


@pytest.mark.parametrize("case", ["cantilever", "surface three-point"])
def test_layer_state_and_slip_boundary_follow_the_slipping_interfaces(case):
    """The section state and y_s that the layer-wise model reports: full jamming where no interface slips, full
    slipping where all n − 1 do, and y_s the largest |y| of a slipping interface (h/2 − δ in full slip). Slip comes
    in symmetric pairs unless a surface presses one face (the roller and the nose: n − 2 interfaces slip there)."""
    if case == "cantilever":
        problem, elements = _soft_stack(layers=6, force=5.2), 120
    else:
        beam = lj.Beam(layers=6, friction=MU, length=80.0, width=B, height=H, youngs_modulus=E)
        problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(force=-12.0),
                             support=lj.ThreePointBending(span=60.0, load_transfer="surface"))
        elements = 160
    result = lj.solve(problem, "layers", LayersOptions(elements=elements, steps=10))
    slipping, y_k = result.extras["slipping"], np.abs(result.extras["interface_y"])
    count = slipping.sum(axis=1)
    state, y_s = result.fields["state"], result.fields["y_s"]
    np.testing.assert_array_equal(state == FULL_JAMMING, count == 0)
    np.testing.assert_array_equal(state == FULL_SLIPPING, count == 5)
    np.testing.assert_allclose(y_s, np.where(slipping, y_k[None, :, None], 0.0).max(axis=1))
    assert (state == FULL_SLIPPING).any() and (state == HALF_SLIPPING).any()
    assert np.all(y_s[state == FULL_SLIPPING] == pytest.approx(H / 2 - H / 6))


def test_displacements_are_relative_to_the_supports():
    """Result.displacement_at removes what the two supports do (interpolated linearly between them, a rigid motion
    in small rotations): a beam that translates and tilts as a whole and bends by a bump has the bump left."""
    problem = lj.Problem(beam=STRIP, pressure=0.068, loads=lj.Loads(force=-1.0),
                         support=lj.ThreePointBending(span=100.0))
    s = np.linspace(0.0, 180.0, 181)
    bump = np.where((s > 40) & (s < 140), -np.sin(np.pi * (s - 40) / 100), 0.0)
    y = np.stack([np.zeros_like(s), 0.3 + 0.01 * s + bump])
    x = np.stack([s, s + 0.2])
    result = lj.Result("classic", problem, s, np.array([0.0, 1.0]), np.zeros(2), y[:, -1],
                       fields={"x": x, "y": y})
    dx, dy = result.displacement_at(90.0)
    assert dy[1] == pytest.approx(-1.0, rel=1e-9) and dx[1] == pytest.approx(0.0, abs=1e-12)
    assert result.deflection[1] == pytest.approx(1.0, rel=1e-9)  # along the downward machine force


def test_friction_work_per_cycle_is_one_loop_area():
    """The design metric `dissipated_per_cycle_Nmm` is the friction work of the path's last closed cycle: on a
    path of two cycles it is the area of one load–deflection loop (classic bilinear model, exact slider)."""
    problem = lj.Problem(beam=STRIP, pressure=0.068, loads=lj.Loads(force=-12.0),
                         support=lj.ThreePointBending(span=100.0), path=(0.0, 1.0, -1.0, 1.0, -1.0, 1.0))
    result = lj.solve(problem, "classic")
    start = result.branches()[3][0]  # the last cycle starts at the second visit of +1
    area = np.trapezoid(result.load[start:], result.deflection[start:])
    row = result_row(result, problem, None, 1000.0)
    assert area > 0
    assert row["dissipated_per_cycle_Nmm"] == pytest.approx(area, rel=1e-4)  # work from ∫M²ds, area from w


def test_frictionless_stack_ignores_the_contact_law_on_a_reversal():
    """Without friction nothing is pressed into a limit: the curvature contact law is the vacuum law, also on a
    load path with a reversal (which the curvature law alone refuses), and the continuum stack is n free sheets,
    w = F·L³/(3E·n·b·δ³/12)."""
    beam = lj.Beam(layers=10, friction=0.0, length=40.0, width=B, height=H, youngs_modulus=E)
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(tip_force=(0.0, -0.05)), path=(0.0, 1.0, -1.0))
    curved = lj.solve(problem, "cljm", CljmOptions(geometry="small", contact_pressure="curvature"))
    vacuum = lj.solve(problem, "cljm", CljmOptions(geometry="small"))
    np.testing.assert_allclose(curved.tip_dy, vacuum.tip_dy, rtol=1e-12)
    free = 0.05 * 40.0**3 / (3 * E * 10 * B * (H / 10) ** 3 / 12)
    assert curved.tip_dy[-1] == pytest.approx(free, rel=1e-5)
