"""The compiled fixed point of the curvature contact law (cljm/fast_contact.py, the extra `fast`) computes what the
numpy path of `curvature.CurvatureLaw` computes: each of its functions, run as plain Python (so also without
numba), against the formulation's numpy method on a slipping response, and whole curves with the compiled kernel
against the numpy path."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import layerjam as lj
from layerjam import cases
from layerjam.cljm import CljmOptions, curvature, fast_contact, formulations
from layerjam.cljm.solver import _Run
from layerjam.schedule import legs

FORMULATIONS = ("finite_n", "continuum")


def plain(function):
    """The Python source of a kernel function (`kernel()` replaces the module's helpers by compiled ones)."""
    return getattr(function, "py_func", function)


def slipping(formulation: str, kernel: bool = False):
    """A numpy-path formulation after a response past first slip in the FEA case (n = 10) at 5.05 N, small geometry:
    (formulation, N, M, q, κ, slip state, limits (heights, sections), the state and branch origin it started from)."""
    run = _Run(cases.paper_fea(10, 5.5), CljmOptions(formulation=formulation, geometry="small",
                                                      contact_pressure="curvature"), None)
    if not kernel:
        run.form.kernel = None
    run.advance_to(0.9)
    form, old, origin = run.form, run.state, run.branches[-1]
    N, Q, M = (1.02 * f for f in (old["N"], old["Q"], old["M"]))
    kappa, _, q, _ = form.response(Q, M, old, origin, N)
    assert form.last[1] > 1  # iterated past first slip
    return form, N, M, q, kappa, form.last[0], form.latest, old, origin


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_limits_carried_limits_and_section_law(formulation):
    form, N, M, q, kappa, slip, limits, _, _ = slipping(formulation)
    assert formulation != "finite_n" or np.unique(slip).size > 1  # more than one slip level along the beam
    name = "discrete" if formulation == "finite_n" else "continuum"
    kernel_limits = plain(getattr(fast_contact, f"{name}_limits"))(form.params, N, M, kappa, slip.astype(float))
    assert np.allclose(kernel_limits.T, form._limits(N, M, kappa, slip), rtol=1e-13, atol=0)
    heights = np.abs(-form.law.height / 2 + form.law.delta * np.arange(1, form.law.layers))  # the interfaces
    levels = form._levels_at(heights) if formulation == "finite_n" else np.zeros(0, dtype=int)
    kernel_pressure = plain(fast_contact.pressure)(form.mixed_slip, form.params, N, M, kappa, slip.astype(float),
                                                   heights, levels)
    assert np.allclose(kernel_pressure, form._pressure(N, M, kappa, slip, heights), rtol=1e-12, atol=0)
    assert kernel_pressure.max() > 1.01 * form.contact.pressure  # the curvature raised the pressure
    active = np.flatnonzero(q >= form.model.q_slip)[5:]  # (not all: the sections left out are skipped)
    carried = plain(fast_contact.carry)(np.ascontiguousarray(limits.T), plain(fast_contact.carry_weights)(M), active)
    expected = curvature.Carried(M)(limits)[:, active]
    assert np.allclose(carried, expected, rtol=1e-13, atol=0)
    compliance, state = plain(getattr(fast_contact, f"{name}_secant"))(form.params, q[active], expected)
    numpy_compliance, numpy_state = form._secant(q[active], expected)
    assert np.allclose(compliance, numpy_compliance, rtol=1e-12, atol=0)
    assert np.allclose(state, numpy_state, rtol=0, atol=1e-9 * form.law.height)
    assert np.unique(form._code(numpy_state)).size >= 2  # more than one stage among the sections compared


@pytest.mark.parametrize("shape", ["cantilever", "simply supported", "clamped"])
def test_carried_limits_from_either_end(shape):
    """`carry` takes each section's stretch from the end of zero moment nearer along |dM| (or the only one), as
    `curvature.Carried`: a cantilever's free end, a simply supported beam's two ends, a clamped beam's ends where
    M ≠ 0 (then the lighter stretch)."""
    s = np.linspace(0.0, 1.0, 41)
    M = {"cantilever": -(1 - s) ** 2, "simply supported": np.sin(np.pi * s),
         "clamped": 1 - 6 * s * (1 - s)}[shape]
    rng = np.random.default_rng(1)
    limits = 0.1 + 0.02 * rng.random((7, s.size))
    active = np.arange(s.size)
    carried = plain(fast_contact.carry)(np.ascontiguousarray(limits.T), plain(fast_contact.carry_weights)(M), active)
    assert np.allclose(carried, curvature.Carried(M)(limits), rtol=1e-13, atol=0)
    assert not np.allclose(carried, limits)  # the carried mean is not the local limit


def test_anderson_update():
    rng = np.random.default_rng(2)
    g, f = rng.random(30), rng.random(30)
    dg, df = rng.random((4, 30)), rng.random((4, 30))
    for count in (0, 1, 3, 4):
        x = plain(fast_contact.anderson)(g, f, dg, df, count)
        assert np.allclose(x, curvature.CurvatureLaw._anderson(g, f, dg[:count], df[:count]), rtol=1e-10, atol=0)
    df[1] = 0.0  # a zero difference: the normal equations are singular, the update is g itself
    assert np.array_equal(plain(fast_contact.anderson)(g, f, dg, df, 2), g)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_the_loop_is_the_numpy_fixed_point(formulation):
    """`fixed_point` (as plain Python) from the start of a slipping response gives the numpy path's κ, slip state,
    limits and evaluations."""
    form, N, M, q, _, _, _, old, origin = slipping(formulation)
    form.latest = None  # start again from the last accepted states
    start, x = form._start(M)
    active = np.flatnonzero(q >= form.model.q_slip)
    dm = M - origin.M
    results, (dg, df, count) = [], form.pairs
    for path in ("numpy", "loop"):
        kappa = origin.kappa + dm * form.solid
        slip = form._jammed(q.size)
        form.pairs = (dg.copy(), df.copy(), count)  # both start from the same pairs
        if path == "numpy":
            c, state, limits, _, evaluations, done = form._iterate(q, M, N, dm, origin.kappa, active, kappa, slip,
                                                                   start.copy(), x, 0)
        else:
            arrays = (q[active], dm[active], origin.kappa[active], active, N, M, kappa, slip.astype(float),
                      np.ascontiguousarray(start.T), x, *form.pairs[:2])
            c, state, limits, _, _, _, evaluations, done = plain(fast_contact.fixed_point)(
                form.mixed_slip, form.params, arrays,
                (count, form.scale, 0, form.iterations, form.tolerance * form.law.mu_p, form.law.height))
            limits = limits.T
        results.append((c, state, limits, evaluations, done))
    (c0, s0, l0, e0, d0), (c1, s1, l1, e1, d1) = results
    assert d0 and d1 and e0 == e1 > 1
    assert np.allclose(c1, c0, rtol=1e-10, atol=0)
    assert np.allclose(s1, s0, rtol=0, atol=1e-9 * form.law.height)
    assert np.allclose(l1, l0, rtol=1e-10, atol=0)


@pytest.mark.skipif(fast_contact.kernel() is None, reason="numba is not installed (the extra 'fast')")
@pytest.mark.parametrize("formulation", FORMULATIONS)
@pytest.mark.parametrize("geometry", ["small", "large"])
def test_compiled_curves_are_the_numpy_curves(formulation, geometry, monkeypatch):
    """Whole curves to 5.5 N (FEA case n = 10) with the compiled fixed point and with the numpy path: the same steps
    and evaluations, tip deflections within 1e-9 (measured ≤ 6e-11)."""
    problem = cases.paper_fea(10, 5.5)
    options = CljmOptions(formulation=formulation, geometry=geometry, contact_pressure="curvature")
    assert formulations.make(problem, options).kernel is fast_contact.kernel() is not None  # the compiled loop runs
    compiled = lj.solve(problem, "cljm", options)
    monkeypatch.setattr(fast_contact, "kernel", lambda: None)
    numpy = lj.solve(problem, "cljm", options)
    assert np.array_equal(compiled.load_factor, numpy.load_factor)
    assert compiled.extras["pressure_evaluations"] == numpy.extras["pressure_evaluations"]
    assert np.allclose(compiled.tip_dy, numpy.tip_dy, rtol=1e-9, atol=1e-12)
    assert np.allclose(compiled.extras["pressure"], numpy.extras["pressure"], rtol=1e-9, atol=0)
    assert compiled.flags == numpy.flags


def test_other_supports_use_the_compiled_loop_too():
    """A simply supported beam under a distributed load (both ends free of moment, sections left out near the
    supports) with and without the compiled loop."""
    if fast_contact.kernel() is None:
        pytest.skip("numba is not installed (the extra 'fast')")
    problem = dataclasses.replace(cases.paper_fea(10), support=lj.SimplySupported(),
                                  loads=lj.Loads(distributed=(0.0, -0.2)))
    options = CljmOptions(geometry="small", contact_pressure="curvature")
    compiled = lj.models.get("cljm").solve(problem, options)  # the model itself, on the same steps as the run below
    run = _Run(problem, options, None)
    run.form.kernel = None
    for _, end in legs(problem):
        run.advance_to(end)
    numpy = run.result(0.0)
    assert compiled.extras["pressure_evaluations"] > 0 and compiled.fields["state"].max() > 0  # slipping
    assert np.allclose(compiled.fields["y"], numpy.fields["y"], rtol=1e-9, atol=1e-12)
    assert np.allclose(compiled.fields["M"], numpy.fields["M"], rtol=1e-9, atol=1e-9)
