"""The layer-wise model in large geometry on the cantilever: elastica limits (stuck and frictionless, past 90°, a
point force inside), the small-geometry model at small rotations, energy balance on a load cycle, convergence with
mesh and steps, equilibrium on the current shape, unsupported features (two rollers: tests/test_layers_rollers.py)."""

import numpy as np
import pytest

import layerjam as lj
from elastica import continued
from layerjam import cases
from layerjam.layers import LayersOptions

E, B, H, L = 300.0, 20.0, 5.0, 40.0


def problem(layers=10, friction=0.5, force=(0.0, -5.5), moment=0.0, youngs_modulus=E, **fields):
    beam = lj.Beam(length=L, width=B, height=H, layers=layers, youngs_modulus=youngs_modulus, friction=friction)
    return lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=force, tip_moment=moment), **fields)


def large(p, **options):
    return lj.solve(p, "layers", LayersOptions(geometry="large", **options))


def tip_error(result, reference):
    """Largest tip position error relative to the tip displacement, and the tip angle error relative to θ."""
    _, theta, x, y, _ = reference
    d = np.hypot(x[-1] - L, y[-1])
    position = np.hypot(result.tip_dx[-1] - (x[-1] - L), result.tip_dy[-1] - y[-1]) / d
    return position, abs(result.fields["theta"][-1, -1] / theta[-1] - 1)


@pytest.mark.parametrize("force, moment", [((0.0, -40.0), 0.0), ((0.0, -20.0), -3000.0)])
def test_stuck_stack_is_the_elastica_of_the_solid_section(force, moment):
    result = large(problem(friction=1e4, force=force, moment=moment), elements=200, steps=20)
    reference = continued(L, E * B * H**3 / 12, E * B * H, force, moment)
    position, angle = tip_error(result, reference)
    assert position < 5e-3 and angle < 5e-3
    assert np.all(result.fields["state"] == 0)
    if moment:
        assert result.fields["theta"][-1, -1] < -np.pi / 2  # past 90°


def test_frictionless_stack_is_the_elastica_of_n_free_sheets_past_90_degrees():
    force = (-3.0, -3.0)
    result = large(problem(friction=0.0, force=force), elements=200, steps=20)
    reference = continued(L, 10 * E * B * (H / 10) ** 3 / 12, E * B * H, force)
    position, angle = tip_error(result, reference)
    assert position < 5e-3 and angle < 5e-3
    assert result.fields["theta"][-1, -1] < -np.pi / 2
    assert result.dissipated[-1] == 0


def test_small_rotations_equal_the_small_geometry_model_through_slip():
    """A stiff beam (E × 1000) slips at the same loads but rotates by 1e-4 rad: both geometries must agree."""
    p = problem(youngs_modulus=1000 * E, force=(0.0, -5.0), profile_load_factors=(0.6, 0.8, 1.0))
    small = lj.solve(p, "layers", LayersOptions(elements=400, steps=50))
    big = large(p, elements=400, steps=50)
    for factor in (0.6, 0.8, 1.0):  # 3, 4, 5 N: stuck, half slipping, past Q_max
        assert big.deflection_at(factor) == pytest.approx(small.deflection_at(factor), rel=2e-3)
    assert big.first_slip == pytest.approx(10 / 3, rel=2e-3)  # Q_slip = (2/3)·μ·p·b·h
    assert np.abs(big.fields["theta"]).max() < 1e-3


@pytest.mark.parametrize("contact", ["vacuum", "curvature"])
def test_load_cycle_closes_its_energy_balance(contact):
    """With the curvature law the friction limit changes within a step: its work is ½(limit before + after)·Δg_p."""
    result = large(problem(force=(0.0, -4.6), path=(0.0, 1.0, -0.7, 0.9, 0.0)), elements=200, steps=40,
                   contact_pressure=contact)
    work = result.extras["external_work"]
    balance = result.extras["elastic_energy"] + result.dissipated
    assert result.dissipated[-1] > 0.05 * np.max(work)  # the cycle does slip
    assert np.max(np.abs(work - balance)) <= 1e-3 * np.max(work)


def test_converges_with_mesh_and_step_size():
    p = problem(force=(0.0, -5.5))
    d = [large(p, elements=e, steps=25).tip_deflection[-1] for e in (100, 200, 400)]
    assert abs(d[1] - d[2]) < 0.5 * abs(d[0] - d[1]) + 1e-9  # the error falls with the mesh
    assert abs(d[1] / d[2] - 1) < 2e-3
    fine = large(p, elements=200, steps=100).tip_deflection[-1]
    assert fine == pytest.approx(d[1], rel=1e-4)


def test_internal_forces_are_equilibrium_on_the_current_shape():
    result = large(problem(force=(1.0, -5.5)), elements=200, steps=25)
    theta, x, y = (result.fields[k][-1] for k in ("theta", "x", "y"))
    fx, fy = 1.0, -5.5
    assert np.allclose(result.fields["N"][-1], fx * np.cos(theta) + fy * np.sin(theta))
    assert np.allclose(result.fields["Q"][-1], fx * np.sin(theta) - fy * np.cos(theta))
    assert np.allclose(result.fields["M"][-1], (x[-1] - x) * fy - (y[-1] - y) * fx)
    assert result.tip_dy[-1] < 0 and result.fields["M"][-1, 0] < 0  # down, hogging
    # the sheets carry the axial force of the section
    assert np.allclose(result.extras["layer_N"][-1].sum(axis=0)[1:-1], result.fields["N"][-1][1:-1], atol=0.05)


def test_profiles_and_first_slip_are_recorded():
    p = problem(force=(0.0, -4.0), stations=(10.0,), profile_load_factors=(1.0,))
    result = large(p, elements=200, steps=40)
    profile = result.profile(10.0, 1.0)
    assert profile.sigma[-1] > 0 > profile.sigma[0]  # top fibres in tension
    assert np.all(profile.tau[1:-1] > 0)
    assert 10 / 3 <= result.first_slip <= 10 / 3 + 4.0 / 40


def test_a_point_force_inside_the_cantilever_bends_the_elastica_of_the_part_it_loads():
    """Stuck stack, a dead force at 3/4 of the length: the elastica of a 30 mm cantilever, the rest straight."""
    at, force = 0.75 * L, (0.0, -80.0)
    p = lj.Problem(beam=problem(friction=1e4).beam, pressure=0.1, loads=lj.Loads(points=(lj.PointLoad(at, force),)))
    result = large(p, elements=200, steps=20)
    _, theta, x, y, _ = continued(at, E * B * H**3 / 12, E * B * H, force)
    tip = np.array([x[-1], y[-1]]) + (L - at) * np.array([np.cos(theta[-1]), np.sin(theta[-1])])
    assert np.hypot(result.tip_dx[-1] + L - tip[0], result.tip_dy[-1] - tip[1]) < 5e-3 * abs(tip[1])
    assert abs(theta[-1]) > 0.5 and np.allclose(result.fields["M"][-1][result.s > at + 1e-9], 0.0, atol=1e-9)


@pytest.mark.parametrize("support", [lj.ThreePointBending(), lj.Clamped(span=30.0)])
def test_other_supports_are_rejected(support):
    """Rollers without overhangs (the sliding stack would leave them) and clamps on two supports."""
    p = lj.Problem(beam=cases.paper_fea().beam, pressure=0.1, support=support,
                   loads=lj.Loads(force=1.0) if support.type == "three_point" else
                   lj.Loads(points=(lj.PointLoad(20.0, (0.0, -1.0)),)))
    with pytest.raises(lj.UnsupportedFeatureError, match="geometry = 'large'"):
        large(p)


@pytest.mark.parametrize("contact", ["vacuum", "curvature"])
def test_slip_fronts_guessed_ahead_save_iterations_not_accuracy(monkeypatch, contact):
    """`solver.slip_ahead` shapes only the tangent of the active-set search (`LargeSolver.model_direction`): the
    curve is the plain active-set search's within the tolerance, in fewer of its iterations (fronts run along s in
    large geometry)."""
    from layerjam.layers import large as large_module
    p = problem(layers=25)
    guessed = large(p, elements=200, steps=10, contact_pressure=contact)
    monkeypatch.setattr(large_module, "AHEAD_ITERATIONS", 0)
    plain = large(p, elements=200, steps=10, contact_pressure=contact)
    assert np.allclose(guessed.tip_dy, plain.tip_dy, rtol=0, atol=1e-6 * np.abs(plain.tip_dy).max())
    assert guessed.info["model_iterations"] < 0.9 * plain.info["model_iterations"]


@pytest.mark.parametrize("on_rollers", [False, True])
def test_the_line_search_slope_per_element_is_the_loads_along_the_line(on_rollers):
    """`loads_along` (the line search's load term, per element) is residual_loads(x)·dx without the tip moment's
    constant share, at points x₀ + α·dx of a bent, stretched state, on the cantilever and on two rollers."""
    from layerjam.contact import ContactLaw
    from layerjam.layers.large import LargeSolver
    from layerjam.layers.rollers import RollerSolver

    if on_rollers:
        beam = lj.Beam(length=100.0, width=B, height=H, layers=6, youngs_modulus=E, friction=0.5)
        p = lj.Problem(beam=beam, pressure=0.1, support=lj.ThreePointBending(span=80.0), loads=lj.Loads(force=-8.0))
    else:
        p = problem(layers=6, force=(0.8, -5.0), moment=-40.0)
    kind = RollerSolver if on_rollers else LargeSolver
    run = kind(p, LayersOptions(geometry="large", elements=40), ContactLaw.of(p))
    rng = np.random.default_rng(3)
    x0 = 1e-3 * rng.normal(size=run.mesh.ndof)
    x0[run.mesh.theta_dof[run.mesh.theta_dof >= 0]] = 0.2 * np.sin(np.linspace(0, 3, np.sum(run.mesh.theta_dof >= 0)))
    dx = 1e-3 * rng.normal(size=run.mesh.ndof)
    kin0, dkin = run.kinematics(x0), run.kinematics(dx)
    for alpha in (0.0, 0.3, 1.0):
        x = x0 + alpha * dx
        kin = (kin0[0] + alpha * dkin[0], kin0[1] + alpha * dkin[1])
        expected = float(run.residual_loads(x, 0.7) @ dx) - 0.7 * float(run.moment @ dx)
        assert run.loads_along(kin, dkin, 0.7) == pytest.approx(expected, rel=1e-10, abs=1e-14)


@pytest.mark.parametrize("on_rollers", [False, True])
def test_the_active_set_model_has_the_factorised_tangent_and_solves_its_own_equations(monkeypatch, on_rollers):
    """`model_direction`'s stiffness K_e (`elastic_product`) is the factorised tangent less the sticking points'
    c·k_t·Bᵀ·B, geometric part included (a bent stack under load), and its direction solves the piecewise linear
    model m(dx) = R + K_e·dx + Bᵀ·c·(τ(g + B·dx) − τ(g)) to MODEL_REDUCTION of |R| (given the iterations: the
    state here is far from equilibrium)."""
    from layerjam.contact import ContactLaw
    from layerjam.layers import large as large_module
    from layerjam.layers.rollers import RollerSolver

    if on_rollers:
        beam = lj.Beam(length=100.0, width=B, height=H, layers=6, youngs_modulus=E, friction=0.5)
        p = lj.Problem(beam=beam, pressure=0.1, support=lj.ThreePointBending(span=80.0), loads=lj.Loads(force=-8.0))
    else:
        p = problem(layers=6, force=(0.8, -5.0))
    run = (RollerSolver if on_rollers else large_module.LargeSolver)(p, LayersOptions(geometry="large", elements=40),
                                                                      ContactLaw.of(p))
    rng = np.random.default_rng(5)
    theta = run.mesh.theta_dof[run.mesh.theta_dof >= 0]
    x = 1e-4 * rng.normal(size=run.mesh.ndof)
    x[theta] = 0.1 * np.sin(np.linspace(0, 3, theta.size))
    run.load_factor = 0.8
    current = run.state(x, 0.8)
    assert np.count_nonzero(current[4]) and not np.all(current[4])  # some points slip, some stick
    rhs = rng.normal(size=run.mesh.ndof)
    v = run.solve_tangent(x, current[4], rhs, True)
    stick = run.weight * run.kt * (current[4] == 0)
    assert run.elastic_product(v) + run.slip_op_t @ (stick * (run.slip_op @ v)) == pytest.approx(rhs, abs=1e-8)
    monkeypatch.setattr(large_module, "MODEL_ITERATIONS", 200)
    dx, _ = run.model_direction(current, False)
    g = run.slip_op @ (x + dx)
    trial = run.kt * (g - run.gp)
    tau = np.clip(trial, -run.cap, run.cap)
    model = current[-1] + run.elastic_product(dx) + run.slip_op_t @ (run.weight * (tau - current[1]))
    assert np.linalg.norm(model) <= large_module.MODEL_REDUCTION * np.linalg.norm(current[-1])
