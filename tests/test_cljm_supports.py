"""The continuum model on every support: closed forms in full jamming and for n free layers, the exact symmetry of
three-point bending and the cantilever, first slip, profiles on a load cycle, point loads in large geometry,
and the comparison with the layer-wise model (overhangs, clamped ends)."""

import numpy as np
import pytest

import layerjam as lj
from layerjam.cljm import CljmOptions, solve
from layerjam.cljm.section import SectionLaw

E, B, H = 300.0, 20.0, 5.0
FORMULATIONS = {"paper": dict(formulation="paper"), "consistent": dict(formulation="consistent"),
                "finite-n": dict(formulation="consistent", discrete_layers=True)}
SMALL = {name: CljmOptions(geometry="small", **o) for name, o in FORMULATIONS.items()}
SOLID, FREE = B * H**3 / 12, 10 * B * (H / 10) ** 3 / 12  # n = 10
#: (formulation, μ, inertia): full jamming (μ = 1e4) in every formulation, n free layers (μ = 0) in the
#: consistent ones (the paper's CLJM keeps its outer layers jammed at μ = 0, docs/cljm.md)
LIMITS = [(name, 1e4, SOLID) for name in SMALL] + [(name, 0.0, FREE) for name in ("consistent", "finite-n")]


def problem(length, support, friction=0.5, layers=10, **loads):
    fields = {k: loads.pop(k) for k in ("path", "stations", "profile_load_factors") if k in loads}
    beam = lj.Beam(length, B, H, layers, E, friction)
    return lj.Problem(beam, 0.1, lj.Loads(**loads), support, **fields)


@pytest.mark.parametrize("name, mu, inertia", LIMITS)
def test_point_loads_on_every_support_match_the_closed_forms(name, mu, inertia):
    """L = 100 mm on an 80 mm span (10 mm overhangs): 3-point F·S³/48EI, 4-point at the noses
    (F/2)·a²(3S − 4a)/(6EI), simply supported off-centre P·a²·b²/(3EI·S), clamped F·S³/192EI, within 1e-3."""
    span, force, options = 80.0, 2.0, SMALL[name]
    a = 20.0  # four-point: noses a from the supports; off-centre load: a from the left support
    cases = [
        (lj.ThreePointBending(span=span), dict(force=-force), force * span**3 / 48),
        (lj.FourPointBending(span=span, load_span=span - 2 * a), dict(force=-force),
         force / 2 * a**2 * (3 * span - 4 * a) / 6),
        (lj.SimplySupported(span=span), dict(points=(lj.PointLoad(10.0 + a, (0.0, -force)),)),
         force * a**2 * (span - a) ** 2 / (3 * span)),
        (lj.Clamped(span=span), dict(points=(lj.PointLoad(50.0, (0.0, -force)),)), force * span**3 / 192),
    ]
    for support, loads, closed in cases:
        result = solve(problem(100.0, support, mu, **loads), options)
        assert result.deflection[-1] == pytest.approx(closed / (E * inertia), rel=1e-3), support.type
        assert result.load[-1] == pytest.approx(force)


@pytest.mark.parametrize("name, mu, inertia", LIMITS)
def test_distributed_loads_match_the_closed_forms(name, mu, inertia):
    """Uniform q on a simply supported and a clamped span: 5qS⁴/384EI and qS⁴/384EI at mid-span."""
    span, q = 80.0, 0.02
    for support, factor in ((lj.SimplySupported(), 5 / 384), (lj.Clamped(), 1 / 384)):
        result = solve(problem(span, support, mu, distributed=(0.0, -q)), SMALL[name])
        _, dy = result.displacement_at(span / 2)
        assert -dy[-1] == pytest.approx(factor * q * span**4 / (E * inertia), rel=1e-3), support.type


def test_clamped_redundants_are_the_support_moments():
    """Clamped–clamped with a central point load in full jamming: M = −FS/8 at the supports, +FS/8 at mid-span;
    with overhangs the clamps' moments jump to 0 at the supports and the overhangs stay put, past slip too."""
    span, force = 80.0, 2.0
    result = solve(problem(span, lj.Clamped(), 1e4, points=(lj.PointLoad(40.0, (0.0, -force)),)), SMALL["paper"])
    m = result.fields["M"][-1]
    assert m[0] == pytest.approx(-force * span / 8, rel=1e-6)
    assert m[-1] == pytest.approx(-force * span / 8, rel=1e-6)
    assert np.interp(40.0, result.s, m) == pytest.approx(force * span / 8, rel=1e-6)
    for name, options in SMALL.items():
        result = solve(problem(100.0, lj.Clamped(span=span), points=(lj.PointLoad(50.0, (0.0, -9.0)),)), options)
        outside = (result.s <= 10.0) | (result.s >= 90.0)
        assert result.fields["state"][-1].max() >= 1, name
        assert np.max(np.abs(result.fields["y"][-1][outside])) <= 1e-12 * np.max(np.abs(result.fields["y"][-1]))
        assert np.all(result.fields["M"][-1][(result.s < 10.0) | (result.s > 90.0)] == 0)


@pytest.mark.parametrize("name", SMALL)
def test_symmetric_three_point_bending_is_two_cantilevers(name):
    """A three-point beam without overhangs (span = length = 80 mm, force 10 N) equals the cantilever of 40 mm
    under 5 N, past slip and on the cycle [0, 1, −1, 1]: the load point's deflection, and the stress profiles
    (τ equal, σ of the opposite sign: the cantilever hogs where the span sags)."""
    path, levels = (0, 1, -1, 1), (0.8, 1.0, -1.0)
    half = problem(40.0, lj.Cantilever(), tip_force=(0.0, -5.0), path=path, stations=(10.0,),
                   profile_load_factors=levels)
    full = problem(80.0, lj.ThreePointBending(), force=-10.0, path=path, stations=(30.0,), profile_load_factors=levels)
    cantilever = solve(half, SMALL[name])
    bending = solve(full, CljmOptions(geometry="small", sections=801, **FORMULATIONS[name]))
    assert bending.fields["state"].max() == 2  # past full slip
    assert np.allclose(bending.load, 2 * cantilever.load, rtol=1e-12)
    assert np.allclose(bending.deflection, cantilever.deflection, rtol=1e-9, atol=1e-12)
    assert bending.first_slip == pytest.approx(2 * cantilever.first_slip)
    # the work of the nose force and the stored energy are those of the two halves
    work, stored = (bending.extras[k] for k in ("external_work", "stored_energy"))
    assert np.allclose(work, 2 * cantilever.extras["external_work"], rtol=1e-9, atol=1e-12 * np.max(work))
    assert np.allclose(stored, 2 * cantilever.extras["stored_energy"], rtol=1e-6, atol=1e-9 * np.max(stored))
    assert len(bending.profiles) == len(cantilever.profiles) == 6  # 0.8 three times
    for p, q in zip(bending.profiles, cantilever.profiles, strict=True):
        assert np.allclose(p.tau, q.tau, atol=1e-9) and np.allclose(p.sigma, -q.sigma, atol=1e-9)


@pytest.mark.parametrize("layers", [10, 11])
@pytest.mark.parametrize("name", SMALL)
def test_first_slip_in_three_point_bending(name, layers):
    """2·Q_slip for even n; for odd n 2·Q_slip/(1 − 1/n²) in the finite-n variant (no interface at mid-height),
    2·Q_slip in the continuum ones; no section slips just below it, one does just above."""
    section = SectionLaw(B, H, layers, 0.5, 0.1)
    expected = 2 * section.q_slip / (1 - 1 / layers**2 if name == "finite-n" and layers % 2 else 1)
    peak = 1.2 * expected
    below, above = 0.999 * expected / peak, 1.001 * expected / peak
    result = solve(problem(100.0, lj.ThreePointBending(span=80.0), layers=layers, force=-peak,
                           profile_load_factors=(below, above)), SMALL[name])
    assert result.first_slip == pytest.approx(expected, rel=1e-12)
    assert result.fields["state"][result.step_at(below)].max() == 0
    assert result.fields["state"][result.step_at(above)].max() >= 1
    assert result.q_slip == section.q_slip and result.q_max == section.q_max  # Eq. 5, 6 in every formulation


def test_first_slip_of_an_off_centre_load_is_set_by_the_short_side():
    """Simply supported, P at a = 20 mm of an 80 mm span: |Q| = P·(S − a)/S on the short side, so first slip at
    Q_slip·S/(S − a); the two copies of the section under the load carry Q on either side of it."""
    span, a, force = 80.0, 20.0, 6.0
    section = SectionLaw(B, H, 10, 0.5, 0.1)
    result = solve(problem(100.0, lj.SimplySupported(span=span), points=(lj.PointLoad(10.0 + a, (0.0, -force)),)),
                   SMALL["consistent"])
    assert result.first_slip == pytest.approx(section.q_slip * span / (span - a), rel=1e-12)
    k = int(np.flatnonzero((np.diff(result.s) == 0) & (result.s[:-1] == 10.0 + a))[0])
    assert result.fields["Q"][-1][k] == pytest.approx(force * (span - a) / span)
    assert result.fields["Q"][-1][k + 1] == pytest.approx(-force * a / span)
    assert result.fields["state"][-1][k] > result.fields["state"][-1][k + 1]


@pytest.mark.parametrize("name", SMALL)
def test_profiles_on_a_load_cycle(name):
    """On [0, 1, −1, 1] past slip, the first reversal branch meets the virgin curve mirrored: the profiles at
    −1 are those at +1 with the sign changed, and the loop closes on the profiles at the second +1; every τ
    profile integrates to the section's Q."""
    p = problem(100.0, lj.ThreePointBending(span=80.0), force=-9.0, path=(0, 1, -1, 1), stations=(25.0, 40.0),
                profile_load_factors=(1.0, -1.0))
    result = solve(p, SMALL[name])
    by = {}
    for profile in result.profiles:
        by.setdefault((profile.s, profile.load_factor), []).append(profile)
    for station in (25.0, 40.0):
        (first, second), (mirror,) = by[station, 1.0], by[station, -1.0]
        assert np.max(np.abs(first.tau)) > 0.9 * 0.05  # slipped: |τ| reaches μp
        for a, b, sign in ((mirror, first, -1), (second, first, 1)):
            assert np.allclose(a.tau, sign * b.tau, atol=1e-9 * np.max(np.abs(b.tau)))
            assert np.allclose(a.sigma, sign * b.sigma, atol=1e-9 * np.max(np.abs(b.sigma)))
        for profile in (first, second, mirror):
            q = np.interp(station, result.s, result.fields["Q"][result.step_at(profile.load_factor)])
            assert np.trapezoid(profile.tau, profile.y) * B == pytest.approx(q, rel=2e-3)


@pytest.mark.parametrize("name", FORMULATIONS)
def test_point_load_inside_a_cantilever_in_large_geometry(name):
    """A point force at mid-length of a 40 mm cantilever in large geometry: the loaded half is the 20 mm
    cantilever under that force as a tip load (stuck and slipped), the rest stays straight; a point force at
    s = L is the tip force."""
    force = (0.0, -6.0)
    for mu in (1e4, 0.5):
        inner = solve(problem(40.0, lj.Cantilever(), mu, points=(lj.PointLoad(20.0, force),)),
                      CljmOptions(**FORMULATIONS[name]))
        short = solve(problem(20.0, lj.Cantilever(), mu, tip_force=force), CljmOptions(sections=201,
                                                                                     **FORMULATIONS[name]))
        k = int(np.argmin(np.abs(inner.s - 20.0)))
        assert inner.fields["y"][-1][k] == pytest.approx(short.fields["y"][-1][-1], rel=1e-9)
        assert inner.fields["x"][-1][k] == pytest.approx(short.fields["x"][-1][-1], rel=1e-9)
        assert inner.info["trial_steps"] == short.info["trial_steps"]  # the same Newton path (Jacobian)
        theta = inner.fields["theta"][-1]
        assert np.allclose(theta[k:], theta[-1], rtol=1e-12)
        if mu < 1 and name != "paper":
            assert abs(theta[-1]) > 0.3  # slipped: a genuinely large rotation (Newton on the shape)
    tip = problem(40.0, lj.Cantilever(), 0.5, tip_force=force)
    point = problem(40.0, lj.Cantilever(), 0.5, points=(lj.PointLoad(40.0, force),))
    options = CljmOptions(**FORMULATIONS[name])
    assert solve(point, options).tip_dy[-1] == pytest.approx(solve(tip, options).tip_dy[-1], rel=1e-12)


def test_what_the_continuum_model_cannot_do_is_named():
    bending = problem(100.0, lj.ThreePointBending(span=80.0), force=-2.0)
    with pytest.raises(lj.UnsupportedFeatureError, match="geometry = 'large' with support.type = 'three_point'"):
        solve(bending, CljmOptions(geometry="large"))
    auto = solve(bending)  # the default geometry, 'auto', is small on two supports and large for a cantilever
    assert auto.info["options"]["geometry"] == "small"
    assert auto.deflection[-1] == pytest.approx(solve(bending, CljmOptions(geometry="small")).deflection[-1], rel=1e-12)
    assert solve(problem(40.0, lj.Cantilever(), 0.5, tip_force=(0.0, -2.0))).info["options"]["geometry"] == "large"
    surface = problem(100.0, lj.ThreePointBending(span=80.0, load_transfer="surface"), force=-2.0)
    with pytest.raises(lj.UnsupportedFeatureError, match="load_transfer = 'surface'"):
        solve(surface, SMALL["paper"])


@pytest.mark.parametrize("name", SMALL)
def test_initial_stiffness_of_three_point_bending_is_48_EI_over_S3(name):
    result = solve(problem(100.0, lj.ThreePointBending(span=80.0), force=-12.0), SMALL[name])
    assert result.first_slip < 12.0
    assert result.initial_stiffness == pytest.approx(48 * E * SOLID / 80.0**3, rel=1e-3)
    assert result.deflection[-1] > 12.0 / result.initial_stiffness * 1.01  # softer once it slips


# -- against the layer-wise model -------------------------------------------------------------------------------
def layer_wise(p, elements=200):
    return lj.solve(p, "layers", lj.models.get("layers").options_type(geometry="small", elements=elements))


@pytest.mark.parametrize("name", SMALL)
def test_clamped_central_load_past_slip_is_a_quarter_of_three_point_bending(name):
    """Under a central load |Q| = F/2 on the whole span of both beams, so every section has the same compliance
    history and the clamped beam's deflection is exactly 48/192 of the three-point beam's past slip and on a
    cycle; the Newton on the support moments keeps θ = 0 at the clamps and M(a) = −FS/8."""
    span, force, path = 80.0, 9.0, (0, 1, -1, 1)
    clamped = solve(problem(span, lj.Clamped(), points=(lj.PointLoad(40.0, (0.0, -force)),), path=path), SMALL[name])
    three = solve(problem(span, lj.ThreePointBending(), force=-force, path=path), SMALL[name])
    assert clamped.fields["state"].max() >= 1
    assert np.allclose(clamped.deflection, three.deflection / 4, rtol=1e-4, atol=1e-12)  # grids differ: O(ds²)
    peak = clamped.step_at(1.0)
    theta = clamped.fields["theta"][peak]
    assert np.max(np.abs(theta[[0, -1]])) <= 1e-9 * np.max(np.abs(theta))
    assert clamped.fields["M"][peak][0] == pytest.approx(-force * span / 8, rel=1e-6)


@pytest.mark.parametrize("name", SMALL)
def test_clamped_uniform_load_redistributes_the_moment_past_slip(name):
    """Uniform q = 0.2 N/mm on an 80 mm clamped span: the ends (largest |Q|) slip first and soften, so the support
    moment falls below qS²/12 while the clamps keep θ = 0 and statics M(S/2) − M(a) = qS²/8 holds."""
    span, q = 80.0, 0.2
    result = solve(problem(span, lj.Clamped(), distributed=(0.0, -q)), SMALL[name])
    theta, m = result.fields["theta"][-1], result.fields["M"][-1]
    assert result.fields["state"][-1].max() == 2
    assert np.max(np.abs(theta[[0, -1]])) <= 1e-9 * np.max(np.abs(theta))
    assert -m[0] < 0.95 * q * span**2 / 12
    assert np.interp(span / 2, result.s, m) - m[0] == pytest.approx(q * span**2 / 8, rel=1e-6)


LEVELS = tuple(np.round(np.arange(0.05, 1.0001, 0.05), 4))  # the loads compared: 0.7 … 14 N in steps of 0.7 N


def bending(length, span=80.0, force=14.0):
    """Three-point bending of the FEA case's section (n = 10) on an 80 mm span, landing on LEVELS."""
    return problem(length, lj.ThreePointBending(span=span), force=-force, profile_load_factors=LEVELS)


def ratios(result, reference, levels=LEVELS):
    return np.array([result.deflection_at(a) / reference.deflection_at(a) for a in levels])


def test_three_point_bending_without_overhangs_agrees_with_layers():
    """Span = length: the finite-n variant within 0.5 % of the layer-wise stack before and past slip (as for the
    cantilever, whose mirror image this is)."""
    p = bending(80.0)
    r = ratios(solve(p, SMALL["finite-n"]), layer_wise(p))
    assert np.all(np.abs(r - 1) < 5e-3), r


def test_clamped_point_load_agrees_with_layers():
    """Clamped–clamped 80 mm span, central 14 N: the finite-n variant within 1.5 % of the stack at every load (the
    stack's elastic stick makes it 1 % softer before slip)."""
    p = problem(80.0, lj.Clamped(), points=(lj.PointLoad(40.0, (0.0, -14.0)),), profile_load_factors=LEVELS)
    result, reference = solve(p, SMALL["finite-n"]), layer_wise(p)
    assert result.first_slip == pytest.approx(reference.first_slip, rel=1e-3)
    assert np.all(np.abs(ratios(result, reference) - 1) < 1.5e-2)


def test_clamped_uniform_load_against_layers():
    """Clamped, uniform load: before slip within 1.5 %, first slip within 2 % (the stack slips first next to the
    clamps, 1.8 % later than the section law says). Past slip the local section law misses the sheet forces that
    a slip zone starting at a clamp carries through the inflection points (docs/cljm.md: up to 2× softer, then
    40 % stiffer); only the pre-slip part is asserted."""
    p = problem(80.0, lj.Clamped(), distributed=(0.0, -0.25), profile_load_factors=LEVELS)
    result, reference = solve(p, SMALL["finite-n"]), layer_wise(p)
    assert result.first_slip == pytest.approx(reference.first_slip, rel=2e-2)
    before = [a for a in LEVELS if a * 20.0 < 0.99 * result.first_slip]
    assert np.all(np.abs(ratios(result, reference, before) - 1) < 1.5e-2)


@pytest.mark.parametrize("length", [100.0, 180.0])
def test_overhangs_bracket_the_layer_wise_stack(length):
    """Overhangs of 10 and 50 mm on an 80 mm span (finite-n variant): the same first slip (2·Q_slip) and the same
    curve before it as the stack (within 1.5 %); past slip the stuck overhangs restrain the slip at the supports
    in the stack, so the unrestrained continuum reading ('free') is softer than the stack (1.6–3× from 8.4 N on)
    and the clamped reading ('restrain', Caruso et al.) stiffer (by 4–40 %): the stack lies between them."""
    p = bending(length)
    reference = layer_wise(p)
    free = solve(p, SMALL["finite-n"])
    restrained = solve(p, CljmOptions(geometry="small", overhangs="restrain", **FORMULATIONS["finite-n"]))
    assert free.first_slip == pytest.approx(reference.first_slip, rel=1e-3)
    before = [a for a in LEVELS if a * 14.0 < free.first_slip]
    past = [a for a in LEVELS if a * 14.0 >= 8.4]
    for result in (free, restrained):
        assert np.all(np.abs(ratios(result, reference, before) - 1) < 1.5e-2)
    assert np.all((ratios(free, reference, past) > 1.6) & (ratios(free, reference, past) < 3.2))
    assert np.all((ratios(restrained, reference, past) > 0.6) & (ratios(restrained, reference, past) < 0.97))


@pytest.mark.parametrize("name", SMALL)
def test_restrained_overhangs_clamp_the_increments_after_first_slip(name):
    """overhangs = 'restrain' (Caruso et al.): up to first slip the simply supported curve (48EI/S³), then the
    increments of the clamped beam (192EI/S³ while jammed): with |Q| = F/2 on the whole span of both beams,
    w(F) = w_3pt(F_slip) + w_clamped(F) − w_clamped(F_slip) exactly, past slip."""
    span, force = 80.0, 10.0
    p = problem(100.0, lj.ThreePointBending(span=span), force=-force, profile_load_factors=(0.7, 0.85, 1.0))
    restrained = solve(p, CljmOptions(geometry="small", overhangs="restrain", **FORMULATIONS[name]))
    free = solve(p, SMALL[name])
    clamped = solve(problem(span, lj.Clamped(), points=(lj.PointLoad(40.0, (0.0, -force)),),
                            profile_load_factors=(0.7, 0.85, 1.0)), SMALL[name])
    start = free.first_slip / force
    assert restrained.first_slip == free.first_slip and start < 0.7
    jammed = free.first_slip * span**3 / (E * SOLID)  # F_slip·S³/EI: the jammed beams are linear up to first slip
    assert restrained.deflection_at(start) == pytest.approx(jammed / 48, rel=1e-4)
    for a in (0.7, 0.85, 1.0):
        expected = jammed / 48 + clamped.deflection_at(a) - jammed / 192
        # the paper's tangent law carries its step-size error (0.03 %, the runs take different steps)
        assert restrained.deflection_at(a) == pytest.approx(expected, rel=1e-3 if name == "paper" else 1e-4)
        assert restrained.deflection_at(a) < free.deflection_at(a)
    overhang = restrained.s <= 10.0
    theta = restrained.fields["theta"][-1]
    assert np.ptp(theta[overhang]) <= 1e-12 * np.max(np.abs(theta))  # M = 0 there: straight


def test_restrained_free_layers_are_a_clamped_span():
    """μ = 0 with overhangs = 'restrain': the span slips from the first load on, so it is clamped from the start:
    F·S³/(192·E·n·b·δ³/12)."""
    p = problem(100.0, lj.ThreePointBending(span=80.0), 0.0, force=-0.05)
    for name in ("consistent", "finite-n"):
        result = solve(p, CljmOptions(geometry="small", overhangs="restrain", **FORMULATIONS[name]))
        assert result.deflection[-1] == pytest.approx(0.05 * 80.0**3 / (192 * E * FREE), rel=1e-3)
