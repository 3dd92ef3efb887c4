"""The continuum solver's fast paths give the answers of the straightforward ones: the banded Newton step of the
large-geometry shape iteration solves the linearised shape equations (checked against finite differences of the
shape map itself), and the cached quantities of the formulations equal their direct evaluation."""

import numpy as np
import pytest

from layerjam import Beam, Cantilever, Loads, PointLoad, Problem
from layerjam.cljm import CljmOptions
from layerjam.cljm.solver import _Run
from layerjam.forces import centre_line, internal_forces


def _loaded_run(formulation: str) -> _Run:
    """A cantilever with every dead load the large geometry takes: tip force and moment, a point force, a
    distributed load; slipping at the load factor used below."""
    beam = Beam(length=100.0, width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.5)
    loads = Loads(tip_force=(0.4, -2.0), tip_moment=15.0, points=(PointLoad(at=40.0, force=(0.5, -3.0)),),
                  distributed=(0.01, -0.02))
    problem = Problem(beam=beam, pressure=0.1, loads=loads, support=Cantilever())
    return _Run(problem, CljmOptions(formulation=formulation, geometry="large", sections=61), None)


def _shape_map(run: _Run, theta: np.ndarray, alpha: float):
    """G(θ): the shape that the forces on θ produce, and the linearisation data the Newton step takes."""
    trig = np.cos(theta), np.sin(theta)
    x, y = centre_line(run.s, theta, half_ds=run.half_ds, trig=trig)
    loads = run.problem.loads
    N, Q, M = internal_forces(run.s, theta, x, y, loads, alpha, run.q, loads.points, trig)
    updated, _, _, q_eff, compliance = run._response(Q, M, N, with_compliance=True)
    slope = run.form.curvature_slope(Q, M, q_eff, run.state, run.branches[-1]) * N
    return updated, (trig, N, Q, compliance, slope)


@pytest.mark.parametrize("formulation", ["finite_n", "paper"])
def test_banded_newton_step_solves_the_linearised_shape_equations(formulation):
    run = _loaded_run(formulation)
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
