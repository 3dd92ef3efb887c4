"""The continuum solver's fast paths give the answers of the straightforward ones: the banded Newton step of the
large-geometry shape iteration solves the linearised shape equations (checked against finite differences of the
shape map itself), and the cached quantities of the formulations equal their direct evaluation."""

import dataclasses

import numpy as np
import pytest

from layerjam import Beam, Cantilever, Loads, PointLoad, Problem
from layerjam.cljm import CljmOptions
from layerjam.cljm.solver import _Run, _shear_measure
from layerjam.schedule import legs
from layerjam.statics import centre_line, cumulative, internal_forces


def _loaded_run(formulation: str) -> _Run:
    """A cantilever with every dead load the large geometry takes: tip force and moment, a point force, a
    distributed load; slipping at the load factor used below."""
    beam = Beam(length=100.0, width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.5)
    loads = Loads(tip_force=(0.4, -2.0), tip_moment=15.0, points=(PointLoad(at=40.0, force=(0.5, -3.0)),),
                  distributed=(0.01, -0.02))
    problem = Problem(beam=beam, pressure=0.1, loads=loads, support=Cantilever())
    return _Run(problem, CljmOptions(formulation=formulation, geometry="large", sections=61), None)


def _tip_loaded_run() -> _Run:
    """The finite-n formulation on a cantilever under a tip force and moment, large geometry, with the shear measure
    that `solve` chooses there: the outboard mean of Q (`_Run._law_shear`)."""
    beam = Beam(length=100.0, width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.5)
    loads = Loads(tip_force=(0.4, -5.0), tip_moment=15.0)  # slipping at α = 0.8
    problem = Problem(beam=beam, pressure=0.1, loads=loads, support=Cantilever())
    run = _Run(problem, CljmOptions(formulation="finite_n", geometry="large", sections=61, shear_measure="outboard"),
               None)
    return run


def _shape_map(run: _Run, theta: np.ndarray, alpha: float):
    """G(θ): the shape that the forces on θ produce, and the linearisation data the Newton step takes."""
    trig = np.cos(theta), np.sin(theta)
    x, y = centre_line(run.s, theta, half_ds=run.half_ds, trig=trig)
    loads = run.problem.loads
    N, Q, M = internal_forces(run.s, theta, x, y, loads, alpha, run.q, loads.points, trig)
    shear = run._law_shear(Q, M)
    updated, _, _, q_eff, compliance = run._response(shear, M, N, with_compliance=True)
    slope = run.form.curvature_slope(shear, M, q_eff, run.state, run.branches[-1])
    return updated, (trig, N, Q, *run._law_tangent(compliance, slope, N))


@pytest.mark.parametrize("formulation", ["finite_n", "paper", "outboard"])
def test_banded_newton_step_solves_the_linearised_shape_equations(formulation):
    """Also with the outboard shear measure, whose δQ_law = −δM/(s_F − s) the step folds into the compliance."""
    run = _tip_loaded_run() if formulation == "outboard" else _loaded_run(formulation)
    alpha = 0.8
    theta = run.theta0.copy()
    for _ in range(3):  # a bent shape near equilibrium, every section loaded
        theta = _shape_map(run, theta, alpha)[0]
    updated, (trig, N, Q, compliance, slope) = _shape_map(run, theta, alpha)
    residual = np.sin(np.linspace(0.0, 3.0, theta.size)) * 1e-3
    step = run._newton_step(trig, alpha, N, Q, compliance, slope, residual)
    h = 1e-6
    directional = (_shape_map(run, theta + h * step, alpha)[0] - _shape_map(run, theta - h * step, alpha)[0]) / (2 * h)
    # (I − ∂G/∂θ)·δθ = r
    assert np.max(np.abs(step - directional - residual)) <= 1e-6 * np.max(np.abs(residual))
    assert np.max(np.abs(step - residual)) > 1e-2 * np.max(np.abs(residual))  # the Jacobian is far from I here


def test_paper_step_start_compliance_is_that_of_the_state_it_is_called_from():
    """The paper formulation keeps the start-of-step compliance 1/(E·I_J(y_s)) (Eq. 20) between the shape
    iterations of a step: a response from another state must use that state's y_s, not the kept one."""
    run = _loaded_run("paper")
    form, origin = run.form, run.branches[-1]
    Q, M = np.full(run.s.size, 2.5), -np.linspace(200.0, 0.0, run.s.size)
    law = form.law
    for y_s in (np.zeros(run.s.size), np.linspace(0.0, law.y_s_max, run.s.size), np.full(run.s.size, 0.5)):
        old = dict(run.state, y_s=y_s)
        for _ in range(2):  # twice from the same state: the kept value
            compliance = form.response(Q, M, old, origin)[3]
            end = form.compliance(form.slip_boundary(form.measure(Q, origin)))
            np.testing.assert_allclose(compliance, 0.5 * (form.compliance(y_s) + end), rtol=1e-15)


def _plain_and_jumping(problem, geometry: str, options: dict | None = None):
    """The curve of a formulation (default the paper's) with its jumps (`_Run._free_jump`) and with the plain steps
    alone (the formulation's `bounds` hidden)."""
    from layerjam.cljm import solve

    options = CljmOptions(**(options or dict(formulation="paper", geometry=geometry)))
    measure = _shear_measure(problem, options)  # as `solve` resolves it
    plain = _Run(problem, dataclasses.replace(options, shear_measure=measure), None)
    plain.form.bounds = lambda state: None
    for _, end in legs(problem):
        plain.advance_to(end)
    return plain.result(0.0), solve(problem, options)


@pytest.mark.parametrize("geometry", ["small", "large"])
def test_paper_jumps_keep_the_plain_steps_answers_and_their_steps_through_slip(geometry):
    """In full jamming and full slipping 1/(E·I_J) is constant (Eq. 20): jumping over the plain steps there
    leaves the deflections at every requested load, and the steps from the first onset to full slip (where the
    answer depends on them) are the plain rule's, because a jump ends on its last step before the onset."""
    from layerjam import paper_experiment

    problem = paper_experiment(4.0, profile_load_factors=(0.3, 0.625, 0.75), path=(0.0, 1.0, -1.0))
    plain, jumping = _plain_and_jumping(problem, geometry)
    assert jumping.info["trial_steps"] < 0.6 * plain.info["trial_steps"]
    for a in (0.3, 0.625, 0.75, 1.0, -1.0):
        rel = 1e-6 if geometry == "large" else 1e-12
        assert jumping.tip_dy[jumping.step_at(a)] == pytest.approx(plain.tip_dy[plain.step_at(a)], rel=rel)
    first = jumping.first_slip / 4.0
    half = (plain.fields["state"] == 1).any(axis=1)  # half slipping anywhere, first branch
    end = np.flatnonzero(plain.load_factor >= 1.0)[0]
    through = plain.load_factor[:end][half[:end]]
    assert through.size > 10 and through[0] > first
    nearest = jumping.load_factor[np.abs(jumping.load_factor[:, None] - through).argmin(axis=0)]
    np.testing.assert_allclose(nearest, through, rtol=0, atol=1e-12)  # every plain step through slip is taken


@pytest.mark.parametrize(("geometry", "contact"), [("small", "vacuum"), ("large", "vacuum"), ("large", "curvature")])
def test_secant_jumps_keep_the_plain_steps_answers_and_every_step_after_first_slip(geometry, contact):
    """The finite-n (secant) law jumps over its fully jammed steps (`Formulation.bounds`), to the plain rule's last
    step before the first onset: every plain step from there on is taken, with the same answers (large geometry:
    to the shape iteration's tolerance), and the answers at the jammed steps it keeps are the plain ones."""
    from layerjam import paper_experiment

    problem = paper_experiment(4.0)
    options = dict(formulation="finite_n", geometry=geometry, contact_pressure=contact)
    plain, jumping = _plain_and_jumping(problem, geometry, options)
    assert jumping.info["accepted_steps"] < 0.7 * plain.info["accepted_steps"]
    slipped = (plain.fields["state"] > 0).any(axis=1)
    after = plain.load_factor[np.argmax(slipped) - 1:]
    assert after.size > 10
    np.testing.assert_allclose(jumping.load_factor[-after.size:], after, rtol=0, atol=1e-12)
    common = np.abs(plain.load_factor[:, None] - jumping.load_factor).argmin(axis=0)
    rel = 2e-6 if geometry == "large" else 1e-12  # large: two solves, each within 1e-6 of a tight one
    np.testing.assert_allclose(jumping.tip_dy, plain.tip_dy[common], rtol=rel, atol=0)


@pytest.mark.parametrize("geometry", ["small", "large"])
def test_secant_jumps_keep_the_energy_balance_of_a_cycle(geometry):
    """A jump's work is the midpoint rule in the load factor, exact in small geometry (jumps taken, the same
    dissipated energy to rounding); in large geometry a load cycle with its energy balance keeps the plain steps."""
    from layerjam import paper_fea

    problem = paper_fea(25, 4.0, path=(0, 1, -1, 1))
    plain, jumping = _plain_and_jumping(problem, geometry, dict(formulation="finite_n", geometry=geometry))
    if geometry == "small":
        assert jumping.info["accepted_steps"] < 0.5 * plain.info["accepted_steps"]
        assert jumping.dissipated[-1] == pytest.approx(plain.dissipated[-1], rel=1e-12)
    else:
        np.testing.assert_array_equal(jumping.load_factor, plain.load_factor)
        np.testing.assert_array_equal(jumping.dissipated, plain.dissipated)


def test_secant_bounds_are_full_jamming():
    run = _loaded_run("finite_n")
    onset = run.form.first_onset
    q = np.array([0.0, 0.5 * onset, onset * (1 - 1e-12), onset, 2 * onset])
    np.testing.assert_array_equal(run.form.bounds(dict(q_eff=q)), [-1, -1, -1, 0, 0])


def test_paper_bounds_are_full_jamming_and_full_slipping():
    run = _loaded_run("paper")
    law = run.form.law
    y_s = np.array([0.0, 1e-9, 0.3, law.y_s_max - 1e-9, law.y_s_max])
    np.testing.assert_array_equal(run.form.bounds(dict(y_s=y_s)), [-1, -1, 0, 0, 1])


@pytest.mark.parametrize("path", [(0.0, 1.0), (0.0, 1.0, -1.0, 1.0)])
def test_compiled_kernel_gives_the_numpy_paths_answers(path):
    """The optional numba kernel of the paper formulation's shape evaluation (cljm/fast.py) takes the numpy
    path's steps and gives its shapes bit for bit; without numba the solver runs the numpy path."""
    from layerjam import paper_experiment
    from layerjam.cljm import fast
    from layerjam.schedule import legs

    problem = paper_experiment(4.0, path=path)
    runs = []
    for compiled in (True, False):
        run = _Run(problem, CljmOptions(formulation="paper", geometry="large"), None)
        assert (run.kernel is not None) == (fast.kernels() is not None)
        if not compiled:
            run.kernel = None
        for _, end in legs(problem):
            run.advance_to(end)
        runs.append(run.result(0.0))
    kernel, plain = runs
    if fast.kernels() is None:
        pytest.skip("numba is not installed (the extra 'fast')")
    assert kernel.info["evaluations"] == plain.info["evaluations"]
    np.testing.assert_array_equal(kernel.load_factor, plain.load_factor)
    for key in ("theta", "x", "y", "N", "Q", "M", "y_s"):
        np.testing.assert_array_equal(kernel.fields[key], plain.fields[key])


def test_compiled_kernel_is_one_numpy_evaluation():
    """`fast.paper_tip_shape` run as plain Python (numpy) equals the solver's numpy evaluation at a slipping
    state with a horizontal tip force component and a tip moment (the terms the vertical force alone skips)."""
    from layerjam import Loads, paper_experiment
    from layerjam.cljm import fast

    problem = paper_experiment(4.0)
    problem = type(problem)(beam=problem.beam, pressure=problem.pressure,
                            loads=Loads(tip_force=(0.8, -4.0), tip_moment=20.0))
    run = _Run(problem, CljmOptions(formulation="paper", geometry="large"), None)
    run.kernel = None
    run.advance_to(0.6)  # half slipping
    alpha, theta = 0.61, run.state["theta"] * 1.01
    run.kernel = (fast.paper_tip_shape, None)  # the kernel's source, uncompiled
    got = run._kernel_shape(theta, alpha)
    trig = np.cos(theta), np.sin(theta)
    x, y = centre_line(run.s, theta, half_ds=run.half_ds, trig=trig)
    loads = problem.loads
    N, Q, M = internal_forces(run.s, theta, x, y, loads, alpha, run.q, loads.points, trig)
    updated, kappa, y_s, q_eff, compliance = run._response(Q, M, N, with_compliance=True)
    for a, b in zip(got[:10], (updated, x, y, N, Q, M, y_s, q_eff, kappa, compliance), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-300)
    assert (run.state["y_s"] > 0).any() and (y_s > 0).any()


def test_band_solve_is_lapack_gbsv():
    """`fast_band.band_solve` (run as plain Python) solves a band that needs row interchanges as LAPACK's gbsv
    does, and reports a zero pivot as gbsv's info."""
    from scipy.linalg.lapack import dgbsv

    from layerjam.cljm import fast_band

    rng = np.random.default_rng(1)
    n, kl, ku = 40, 2, 2
    ab = np.zeros((2 * kl + ku + 1, n))
    ab[kl:] = rng.uniform(-1.0, 1.0, (kl + ku + 1, n))
    ab[kl + ku, 0] = 0.0  # a zero first pivot: only row interchanges solve it
    b = rng.uniform(-1.0, 1.0, n)
    expected = dgbsv(kl, ku, ab.copy(), b.copy())[2]
    got, work = b.copy(), ab.copy()
    assert fast_band.band_solve(work, got, kl, ku) == 0
    np.testing.assert_allclose(got, expected, rtol=1e-11, atol=1e-12 * np.max(np.abs(expected)))
    singular = ab.copy()
    singular[kl:, 5] = 0.0  # a zero column
    assert fast_band.band_solve(singular, b.copy(), kl, ku) == 6


@pytest.mark.parametrize("formulation", ["finite_n", "paper"])
def test_compiled_newton_step_is_the_lapack_one(formulation, monkeypatch):
    """The shape Newton step by `fast_band` (compiled, and its source run as Python) equals the gbsv path with every
    dead load (tip force and moment, a point force, a distributed load) on a slipping, bent shape."""
    from layerjam.cljm import fast_band

    run = _loaded_run(formulation)
    alpha, theta = 0.8, run.theta0.copy()
    for _ in range(3):
        theta = _shape_map(run, theta, alpha)[0]
    updated, (trig, N, Q, compliance, slope) = _shape_map(run, theta, alpha)
    residual = updated - theta
    steps = {}
    for name, kernel in (("lapack", None), ("python", fast_band.shape_step), ("compiled", fast_band.kernel())):
        if name == "compiled" and kernel is None:
            continue  # numba is not installed (the extra 'fast')
        monkeypatch.setattr(fast_band, "kernel", lambda k=kernel: k)
        steps[name] = run._newton_step(trig, alpha, N, Q, compliance, slope, residual)
    scale = np.max(np.abs(steps["lapack"]))
    assert scale > 0 and (formulation == "paper" or np.any(slope))  # the finite-n law slips here
    for name in steps:
        np.testing.assert_allclose(steps[name], steps["lapack"], rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("measure", ["outboard", "local"])
def test_compiled_tip_forces_are_the_numpy_ones(measure):
    """`fast.tip_forces` (its source run as Python) gives the centre line, N, Q, M and the law's shear of the numpy
    path bit for bit, with a horizontal tip force component and a tip moment (the terms a vertical force skips), and
    `fast.integrated` the shape ∫κ and its distances as `statics.cumulative` and numpy's maxima."""
    from layerjam.cljm import fast

    beam = Beam(length=100.0, width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.5)
    for loads in (Loads(tip_force=(0.4, -5.0), tip_moment=15.0), Loads(tip_force=(0.0, -5.0))):
        problem = Problem(beam=beam, pressure=0.1, loads=loads, support=Cantilever())
        run = _Run(problem, CljmOptions(formulation="finite_n", geometry="large", sections=61, shear_measure=measure),
                   None)
        theta, alpha = -0.4 * np.sin(np.linspace(0.0, 1.5, run.s.size)), 0.8
        run.forces_kernel = fast.tip_forces, fast.integrated
        x, y, c, sn, N, Q, M, shear = run._tip_forces(theta, alpha)
        trig = np.cos(theta), np.sin(theta)
        expected_x, expected_y = centre_line(run.s, theta, half_ds=run.half_ds, trig=trig)
        expected = internal_forces(run.s, theta, expected_x, expected_y, loads, alpha, run.q, loads.points, trig)
        for got, want in zip((x, y, c, sn, N, Q, M, shear), (expected_x, expected_y, *trig, *expected,
                                                            run._law_shear(expected[1], expected[2])), strict=True):
            np.testing.assert_array_equal(got, want)
        assert measure == "local" or not np.allclose(shear, Q)  # the outboard mean differs from the local Q
        kappa, old = np.cos(3.0 * run.s / run.s[-1]) * 1e-3, 0.9 * theta
        updated, size, change = fast.integrated(kappa, run.half_ds, theta, old)  # Eq. 19 and the two maxima
        expected_theta = cumulative(kappa, run.s, half_ds=run.half_ds)
        np.testing.assert_array_equal(updated, expected_theta)
        assert (size, change) == (np.abs(expected_theta - theta).max(), np.abs(expected_theta - old).max())


def test_compiled_tip_forces_give_the_numpy_paths_curve():
    """The default experiment curve (finite-n, curvature contact law) with and without the compiled forces."""
    from layerjam import paper_experiment
    from layerjam.cljm import fast

    problem = paper_experiment(4.0)
    options = CljmOptions(geometry="large", contact_pressure="curvature", shear_measure="outboard")
    results = []
    for compiled in (True, False):
        run = _Run(problem, options, None)
        assert (run.forces_kernel is not None) == (fast.forces_kernel() is not None)
        if not compiled:
            run.forces_kernel = None
        for _, end in legs(problem):
            run.advance_to(end)
        results.append(run.result(0.0))
    if fast.forces_kernel() is None:
        pytest.skip("numba is not installed (the extra 'fast')")
    kernel, plain = results
    np.testing.assert_array_equal(kernel.load_factor, plain.load_factor)
    for key in ("theta", "x", "y", "N", "Q", "M", "y_s"):
        np.testing.assert_array_equal(kernel.fields[key], plain.fields[key])


def test_partial_responses_converge_with_the_shape(monkeypatch):
    """With the curvature contact law the shape iteration caps the fixed point of each response while the shape is
    far from converged (`shape.PARTIAL_RESPONSE`): fewer evaluations of the limits, the answers of full responses
    to the shape tolerance, and every accepted state's own response converged in full."""
    import layerjam as lj
    from layerjam import paper_experiment
    from layerjam.cljm import fixed_point, shape

    problem = paper_experiment(4.0)
    record = fixed_point.CurvatureLaw.record

    def checked(self, state, alpha):
        assert self.converged  # the response of the accepted shape met the tolerance of the limits
        record(self, state, alpha)

    monkeypatch.setattr(fixed_point.CurvatureLaw, "record", checked)
    partial = lj.solve(problem, "cljm")
    assert partial.info["options"]["contact_pressure"] == "curvature"
    monkeypatch.setattr(shape, "PARTIAL_RESPONSE", None)
    full = lj.solve(problem, "cljm")
    assert partial.extras["pressure_evaluations"] < 0.8 * full.extras["pressure_evaluations"]
    np.testing.assert_allclose(partial.load_factor, full.load_factor, rtol=0, atol=1e-12)
    np.testing.assert_allclose(partial.tip_dy, full.tip_dy, rtol=2e-6, atol=0)  # each within 1e-6 of a tight solve
