"""The curvature contact law in the finite-n and continuum formulations (docs/cljm.md, issue 10): exact reductions
to the vacuum law, agreement with the layer-wise model under the same law, the continuum law as the n → ∞ limit of
the finite-n one, and the accelerated fixed point against plain iteration."""

import dataclasses

import numpy as np
import pytest

import layerjam as lj
from layerjam import cases
from layerjam.cljm import curvature, formulations
from layerjam.cljm.options import CljmOptions
from layerjam.cljm.solver import _Run
from layerjam.contact import force_above
from layerjam.errors import InputError, UnsupportedFeatureError
from layerjam.layers.options import LayersOptions

SMALL = dict(geometry="small")
#: the finite-n variant against `layers` (400 elements, 100 steps) under the vacuum law on the cases below: the
#: largest difference measured is 0.26 % (experiment, 2.8 N); the curvature law must agree as well
AGREEMENT = 0.003


def curve(problem, contact, **options):
    return lj.solve(problem, "cljm", CljmOptions(contact_pressure=contact, **SMALL, **options))


FORMULATIONS = ("finite_n", "continuum")


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_frictionless_is_the_vacuum_law(formulation):
    problem = dataclasses.replace(cases.paper_fea(10, 0.5),
                                  beam=dataclasses.replace(cases.paper_fea(10).beam, friction=0.0))
    a, b = (curve(problem, law, formulation=formulation) for law in ("vacuum", "curvature"))
    assert np.array_equal(a.deflection, b.deflection)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_pure_axial_load_is_the_vacuum_law(formulation):
    problem = cases.paper_fea(10, 0.0)
    problem = dataclasses.replace(problem, loads=dataclasses.replace(problem.loads, tip_force=(50.0, 0.0)))
    options = dict(contact_pressure="curvature", geometry="large", formulation=formulation)
    b = lj.solve(problem, "cljm", CljmOptions(**options))
    assert np.all(b.fields["N"][-1] == 50.0)  # the sheets carry N (the law sees S_k and f_k·N) ...
    assert np.all(b.extras["pressure"] == problem.pressure)  # ... and κ = 0: p_k = p exactly
    a = lj.solve(problem, "cljm", CljmOptions(geometry="large", formulation=formulation))
    assert np.array_equal(a.fields["theta"], b.fields["theta"])


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_full_jamming_is_the_vacuum_law(formulation):
    problem = cases.paper_fea(10, 3.2)  # first slip at 3.33 N
    a, b = (curve(problem, law, formulation=formulation) for law in ("vacuum", "curvature"))
    assert np.array_equal(a.deflection, b.deflection)
    assert b.extras["pressure"].max() > 1.02 * problem.pressure  # the pressure rose, the jammed stack ignores it
    assert b.first_slip == pytest.approx(a.first_slip)  # the tip (M = 0, p_k = p) slips first


@pytest.mark.parametrize("case, loads", [("fea", (4.0, 5.5)), ("experiment", (2.8, 3.0))])
def test_agrees_with_layers(case, loads):
    problem = cases.paper_fea(10, loads[-1]) if case == "fea" else cases.paper_experiment(loads[-1])
    for contact in ("vacuum", "curvature"):
        cl = curve(problem, contact)
        ly = lj.solve(problem, "layers", LayersOptions(contact_pressure=contact, elements=400, steps=100))
        for force in loads:
            a, b = (r.deflection_at(force=force) for r in (cl, ly))  # at solved steps (landed on demand)
            assert a == pytest.approx(b, rel=AGREEMENT), (contact, force)
    vacuum = float(np.interp(loads[-1], curve(problem, "vacuum").load, curve(problem, "vacuum").deflection))
    assert float(np.interp(loads[-1], cl.load, cl.deflection)) < 0.8 * vacuum  # the law matters here


def continuum(problem):
    return formulations.make(problem, CljmOptions(formulation="continuum", contact_pressure="curvature"))


def test_continuum_section_law_is_the_vacuum_law_at_the_uniform_limit():
    """With L̄ = μp everywhere the grid law gives |Q| = (2/3)μpb(h + y_s), the I_b secant and the free layers
    above μpb(h − 2δ/3) of `ConsistentLaw`: the onset integral, the tangent parabola and ψ reduce exactly."""
    form = continuum(cases.paper_fea(10))
    q = np.linspace(0.05, 2.2 * form.model.q_full, 400)
    compliance, y_s = form._secant(q, np.full((form.heights.size, q.size), form.law.mu_p))
    assert np.allclose(compliance, form.secant_compliance(q), rtol=1e-12, atol=0)
    assert np.allclose(np.maximum(y_s, 0), form.slip_boundary(q), rtol=0, atol=1e-12)
    assert np.array_equal(y_s < 0, q < form.q_slip)


def test_continuum_section_law_is_the_limit_of_the_finite_n_one():
    """With a limit that falls with height the continuum onset law (core ∫L̄, blocks tangent to L̄ at y_s) and
    its ψ are the finite-n gain law's for many layers: n = 400, L̄ = μp(1.3 − 0.3(2y/h)²), y_s up to 1.75 mm."""
    problem = cases.paper_fea(400)
    cont = continuum(problem)
    finite = formulations.make(problem, CljmOptions(formulation="finite_n", contact_pressure="curvature"))
    q = np.linspace(3.5, 5.5, 30)
    profile = [np.repeat(cont.law.mu_p * (1.3 - 0.3 * (2 * f.heights / problem.beam.height) ** 2)[:, None], q.size, 1)
               for f in (cont, finite)]
    (a, y_a), (b, level) = cont._secant(q, profile[0]), finite._secant(q, profile[1])
    assert np.all(y_a[q > 4.4] > 0.1) and np.all(y_a[q < 4.3] < 0)  # the first onset moved up to 4.33 N
    assert np.allclose(a, b, rtol=2e-3, atol=0)  # measured 1.2e-3 at the top (the finite-n core layers)
    assert np.allclose(np.maximum(y_a, 0), finite._boundary(level), rtol=0, atol=2 * problem.beam.height / 400)


def test_continuum_pressure_is_the_force_above_of_its_own_sigma():
    """p(y) = p + Eκ²(t² − (|y| − y_s)₊²)/2 is p − κ(S(y) − f·N)/b with S the force above y of the formulation's
    σ (Eq. 10 with K_J = −Eκ: M = E·I_b·κ, Eq. 12), integrated numerically."""
    form = continuum(cases.paper_fea(10))
    q = np.array([2.0, 3.5, 4.2, 4.8])  # jammed and half slipping
    M = np.array([-30.0, -60.0, -90.0, -120.0])
    kappa, y_s = M * form.secant_compliance(q), form.slip_boundary(q)
    y = np.linspace(-form.law.height / 2, form.law.height / 2, 20001)
    sigma = form.sigma_field(y, np.zeros(4), M, kappa, q)
    above = force_above(y, sigma, form.law.width, form.heights)
    expected = form.contact.pressure_at(kappa[:, None], above, 0.0, form.fraction[:, 0])
    slip = np.where(q < form.q_slip, -1.0, y_s)
    assert np.allclose(form._pressure(np.zeros(4), M, kappa, slip).T, expected, rtol=1e-7, atol=0)
    assert np.all(expected[:, 0] > form.contact.pressure)  # bending presses every height


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_limits_are_the_pressure_of_the_contact_law(formulation):
    """The fixed point's limits (the f·N terms cancelled analytically, or folded into the finite-n table) are
    μ·max(p, 0) of `_pressure` (through `ContactLaw.pressure_at`), with an axial force, jammed, half-slipping and
    fully slipped sections."""
    form = formulations.make(cases.paper_fea(10), CljmOptions(formulation=formulation, contact_pressure="curvature"))
    M = np.array([-30.0, -60.0, -90.0, -120.0, -150.0])
    N = np.array([5.0, -3.0, 0.0, 12.0, 1.0])
    if formulation == "continuum":
        slip = np.array([-1.0, 0.2, 0.9, 1.4, form.heights[-1]])
    else:
        slip = np.array([-1, 0, 1, 3, form.heights.size - 1])
    kappa = M * form.secant_compliance(np.array([2.0, 4.4, 4.8, 5.2, 9.0]))
    expected = form.contact.friction * np.maximum(form._pressure(N, M, kappa, slip), 0.0)
    assert np.allclose(form._limits(N, M, kappa, slip), expected, rtol=1e-13, atol=0)


def test_continuum_onsets_are_made_non_decreasing():
    """The onsets and ψ of the grid's matrix product equal the formulas (`_onset_rows`) made non-decreasing and
    ψ integrated over the non-decreasing onsets, here with a limit that drops steeply with height (the tangent term
    L̄'·t² makes the raw onsets fall) and with a uniform one (no pass)."""
    form = continuum(cases.paper_fea(10))
    y = form.heights[:, None] / form.law.height
    for limits in (form.law.mu_p * (1.0 + 20 * np.exp(-((y - 0.2) / 0.03) ** 2)) * np.ones((1, 3)),
                   np.full((form.heights.size, 3), form.law.mu_p)):
        raw = form._onset_rows(limits)
        onset, psi = form.onsets(limits)
        expected = np.maximum.accumulate(raw, axis=0)
        assert np.allclose(onset, expected, rtol=1e-12, atol=0)
        assert np.allclose(psi, form._psi_rows(expected), rtol=1e-12, atol=0)
    assert np.any(np.diff(form._onset_rows(form.law.mu_p * (1.0 + 20 * np.exp(-((y - 0.2) / 0.03) ** 2))), axis=0) < 0)


def test_continuum_is_the_limit_of_finite_n():
    """The FEA case (small geometry) at 4 and 5 N: the gap between the continuum and finite-n formulations under
    the curvature law closes as n grows (measured 7.9/1.1/0.07 % at 4 N, 22/3.4/0.18 % at 5 N for n = 10/25/100)."""
    gaps = []
    for n in (10, 25, 100):
        problem = cases.paper_fea(n, 5.0)
        a, b = (curve(problem, "curvature", formulation=f) for f in FORMULATIONS)
        gaps.append([abs(float(np.interp(F, b.load, b.deflection) / np.interp(F, a.load, a.deflection)) - 1)
                     for F in (4.0, 5.0)])
    gaps = np.array(gaps)
    assert np.all(np.diff(gaps, axis=0) < 0)
    assert np.all(gaps[-1] < 0.006) and np.all(gaps[0] > 0.05)


@pytest.mark.parametrize("formulation", FORMULATIONS)
@pytest.mark.parametrize("compiled", [False, True])
def test_response_is_the_plain_fixed_point(formulation, compiled):
    """The accelerated, warm-started response with the jammed sections left out (numpy, or compiled with the extra
    `fast`) equals the plain staggered fixed point (limits from κ and the slip state, carried, section law) iterated
    here to 1e-12·μp. A distributed load: |Q| falls to 0 at the tip, so the sections near it are left out (jammed)."""
    problem = dataclasses.replace(cases.paper_fea(10), loads=lj.Loads(distributed=(0.0, -0.125)))  # Q = 5 N at s = 0
    run = _Run(problem, CljmOptions(formulation=formulation, geometry="small", contact_pressure="curvature"), None)
    if compiled and run.form.kernel is None:
        pytest.skip("numba is not installed (the extra 'fast')")
    if not compiled:
        run.form.kernel = None
    run.advance_to(0.9)
    form, old, origin = run.form, run.state, run.branches[-1]
    N, Q, M = (1.02 * f for f in (old["N"], old["Q"], old["M"]))  # the next load
    kappa, y_s, q, _ = form.response(Q, M, old, origin, N)
    assert form.last[1] > 0 and q.min() < form.q_slip < q.max()  # iterated, some sections left out
    carried = curvature.Carried(M)
    slip, k = form._jammed(q.size), old["kappa"]
    limits = form._limits(N, M, k, slip)
    for _ in range(200):
        compliance, slip = form._secant(q, carried(limits))
        k = origin.kappa + (M - origin.M) * compliance
        new = form._limits(N, M, k, slip)
        if np.max(np.abs(new - limits)) < 1e-12 * form.law.mu_p:
            break
        limits = new
    assert np.max(np.abs(kappa - k)) < 1e-7 * np.max(np.abs(k))  # measured 3e-10 and 1e-9 (tolerance 1e-6·μp)
    assert np.allclose(y_s, form._boundary(slip), rtol=0, atol=1e-5 * problem.beam.height)


def test_the_design_fast_path_is_not_taken():
    """`cljm.batch.curve` evaluates the vacuum secant law for all steps at once: with the curvature law
    it would give the vacuum curve (17.07 against 9.94 mm at 5 N, FEA case n = 10), so the sweep must solve."""
    from layerjam.cljm.batch import applies as fast_applies

    for formulation in FORMULATIONS:
        options = CljmOptions(geometry="small", formulation=formulation)
        assert fast_applies(cases.paper_fea(10, 5.0), "cljm", options)
        curved = dataclasses.replace(options, contact_pressure="curvature")
        assert not fast_applies(cases.paper_fea(10, 5.0), "cljm", curved)


def test_options():
    with pytest.raises(InputError, match="solver.contact_pressure"):
        CljmOptions(formulation="paper", contact_pressure="curvature")
    for formulation in FORMULATIONS:
        with pytest.raises(UnsupportedFeatureError):
            lj.solve(cases.paper_fea(10, 4.0, path=(0, 1, 0)), "cljm",
                     CljmOptions(formulation=formulation, contact_pressure="curvature"))


@pytest.mark.parametrize("compiled", [False, True])
def test_clamped_redundants_converge_at_the_response_accuracy(compiled):
    """A clamped–clamped beam past first slip: the redundants' Newton stalls where the iterated response does
    (about 1e-7 of the compatibility scale with the 1e-6·μp fixed point) and accepts there instead of cutting the
    step (with a 1e-11 target: 3 failed steps with numpy, 195 with the compiled loop); the deflections are those of
    a response iterated to 1e-10·μp within 1e-4 (measured 5.8e-5, and 4e-8 at 1e-8·μp)."""
    from layerjam.problem import PointLoad

    problem = dataclasses.replace(cases.paper_fea(10), support=lj.Clamped(),
                                  loads=lj.Loads(points=(PointLoad(at=20.0, force=(0.0, -12.0)),)))
    results = []
    for tolerance in (1e-6, 1e-10):
        run = _Run(problem, CljmOptions(geometry="small", contact_pressure="curvature"), None)
        if compiled and run.form.kernel is None:
            pytest.skip("numba is not installed (the extra 'fast')")
        if not compiled:
            run.form.kernel = None
        run.form.tolerance = tolerance
        run.advance_to(1.0)
        results.append(run.result(0.0))
    default, tight = results
    assert default.info["trial_steps"] == default.info["accepted_steps"]  # no step was cut
    assert default.extras["pressure_evaluations"] > 100 and default.fields["state"].max() > 0  # slipping
    assert np.array_equal(default.load_factor, tight.load_factor)
    y, y_ref = default.fields["y"], tight.fields["y"]
    assert np.max(np.abs(y - y_ref)) < 1e-4 * np.max(np.abs(y_ref))
