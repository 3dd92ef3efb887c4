"""Physics of the layer-wise stick–slip model: limits, first slip, energy, Masing, independent references."""

from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from layerjam import cases
from layerjam.layers import LayersOptions

REFERENCE = Path(__file__).resolve().parent / "data" / "reference"
FEA = dict(length=40.0, width=20.0, height=5.0, youngs_modulus=300.0)


def stack(layers=10, friction=0.5, pressure=0.1, tip_force=5.5, **problem_fields):
    beam = lj.Beam(layers=layers, friction=friction, **FEA)
    return lj.Problem(beam=beam, pressure=pressure, loads=lj.Loads(tip_force=(0.0, -tip_force)), **problem_fields)


def solve(problem, **options):
    return lj.solve(problem, "layers", LayersOptions(**options))


def test_very_large_friction_gives_the_solid_beam():
    result = solve(stack(friction=1e4, tip_force=4.0), elements=400, steps=2)
    solid = 4.0 * 40.0**3 / (3 * 300.0 * 20.0 * 5.0**3 / 12)
    assert result.tip_deflection[-1] == pytest.approx(solid, rel=1e-3)
    assert np.all(result.fields["state"] == 0)


def test_no_friction_gives_independent_layers():
    result = solve(stack(friction=0.0, tip_force=0.05), steps=2)
    free = 0.05 * 40.0**3 / (3 * 300.0 * 10 * 20.0 * 0.5**3 / 12)
    assert result.tip_deflection[-1] == pytest.approx(free, rel=1e-3)
    assert np.all(result.fields["state"][1:] == 2)
    assert result.dissipated[-1] == 0  # no friction, no friction work


@pytest.mark.parametrize("layers", [10, 9, 4])
def test_first_slip_at_the_interface_nearest_mid_height(layers):
    b, h, mu_p = 20.0, 5.0, 0.05
    y = -h / 2 + np.arange(1, layers) * h / layers
    nearest = np.flatnonzero(np.isclose(np.abs(y), np.abs(y).min()))
    onset = mu_p * b * h / (1.5 * (1 - 4 * y[nearest[0]] ** 2 / h**2))  # 3F/(2bh)(1 − 4y²/h²) = μp
    steps = 400
    result = solve(stack(layers=layers, tip_force=1.2 * onset), steps=steps)
    slipping = np.abs(result.extras["tau"]) >= mu_p * (1 - 1e-9)  # (steps, interfaces, nodes)
    first = int(np.flatnonzero(slipping.any(axis=(1, 2)))[0])
    force = result.tip_force
    assert force[first - 1] < onset <= force[first] + 1e-9
    assert force[first] - onset <= 1.2 * onset / steps
    assert set(np.flatnonzero(slipping[first].any(axis=1))) <= set(nearest)


def test_sign_convention_and_profiles():
    problem = stack(tip_force=4.0, stations=(10.0,), profile_load_factors=(1.0,))
    result = solve(problem)
    s = result.s
    assert result.tip_dy[-1] < 0
    assert np.allclose(result.fields["Q"][-1], 4.0)
    assert np.allclose(result.fields["M"][-1], -4.0 * (40.0 - s))
    profile = result.profile(10.0, 1.0)
    assert profile.sigma[-1] > 0 > profile.sigma[0]  # top fibres in tension
    assert np.all(profile.tau[1:-1] > 0) and profile.tau[0] == profile.tau[-1] == 0  # τ has the sign of Q
    # ∫σ·y·b dy = −M, layer by layer (σ is linear in each layer)
    y, sigma = profile.y.reshape(-1, 2), profile.sigma.reshape(-1, 2)
    moment = sum(20.0 * np.polyval(np.polyint(np.polymul(np.polyfit(yy, ss, 1), [1, 0])), yy) @ [-1, 1]
                 for yy, ss in zip(y, sigma, strict=True))
    assert moment == pytest.approx(4.0 * 30.0, rel=1e-9)
    assert result.info["statics_check"] < 1e-7  # N, Q, M from the element forces equal the cantilever's statics


def test_energy_balance_on_a_reversed_path():
    result = solve(stack(tip_force=4.6, path=(0.0, 1.0, -0.7, 0.9, 0.0)), steps=60)
    force, d = result.tip_force, result.tip_deflection
    work = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(d))])
    assert work == pytest.approx(result.extras["external_work"], rel=1e-9, abs=1e-12)
    balance = result.extras["elastic_energy"] + result.dissipated
    assert np.max(np.abs(work - balance)) <= 1e-3 * np.max(work)
    assert np.all(np.diff(result.dissipated) >= -1e-15)


def test_stabilised_cycle_loop_area_is_the_friction_work():
    result = solve(stack(tip_force=4.4, path=(0.0, 1.0, -1.0, 1.0, -1.0, 1.0)), steps=60)
    branches = result.branches()  # 0 → 1, then two cycles 1 → −1 → 1
    assert len(branches) == 5
    start = branches[3][0]
    force, d = result.tip_force[start:], result.tip_deflection[start:]
    area = float(np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(d)))
    friction = result.dissipated[-1] - result.dissipated[start]
    assert area > 0
    assert area == pytest.approx(friction, rel=1e-3)
    first = result.dissipated[start] - result.dissipated[branches[1][0]]
    assert first == pytest.approx(friction, rel=1e-3)  # the first cycle was already stable


def test_masing_unloading_branch():
    result = solve(stack(tip_force=4.4, path=(0.0, 1.0, 0.0), profile_load_factors=(0.5,)), steps=80)
    d_max = result.tip_deflection[result.step_at(1.0)]
    d_half = result.tip_deflection[result.step_at(0.5)]
    residual = result.tip_deflection[-1]
    assert residual > 0.01 * d_max
    assert residual == pytest.approx(d_max - 2 * d_half, rel=1e-2)


def test_against_opensees_paper_fea_n10():
    path = REFERENCE / "opensees_paper_fea_n10.csv"
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    forces = (3.0, 3.5, 4.0, 4.5)
    result = lj.solve(cases.paper_fea(layers=10, tip_force=4.5, profile_load_factors=tuple(f / 4.5 for f in forces)),
                      "layers", {"geometry": "small"})  # the OpenSees stack is geometrically linear
    for f in forces:
        reference = np.interp(f, data[:, 0], data[:, 1])
        assert result.tip_deflection[result.step_at(f / 4.5)] == pytest.approx(reference, rel=1e-2)


def tip_at_4n(**options):
    return solve(stack(tip_force=4.0), **options).tip_deflection[-1]


def test_converges_with_elements():
    d = [tip_at_4n(elements=e) for e in (50, 100, 200, 400)]
    change = np.abs(np.diff(d)) / d[-1]
    assert change[-1] < 2e-3
    assert change[-1] < change[0]


def test_converges_with_stick_stiffness():
    scale = 300.0 / 0.5  # E/δ
    d = [tip_at_4n(stick_stiffness=f * scale) for f in (3.0, 30.0, 300.0, 3000.0)]
    change = np.abs(np.diff(d)) / d[-1]
    assert np.all(np.diff(change) < 0)
    assert change[-1] < 5e-4
    default = tip_at_4n()
    assert default == pytest.approx(d[-1], rel=1e-3)


def test_tip_moment_and_distributed_load_in_the_stuck_limit():
    beam = lj.Beam(layers=5, friction=1e4, **FEA)
    solid = 300.0 * 20.0 * 5.0**3 / 12
    moment = solve(lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_moment=-50.0)), elements=400)
    assert moment.tip_dy[-1] == pytest.approx(-50.0 * 40.0**2 / (2 * solid), rel=1e-3)
    uniform = solve(lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(distributed=(0.0, -0.1))), elements=400)
    assert uniform.tip_dy[-1] == pytest.approx(-0.1 * 40.0**4 / (8 * solid), rel=1e-3)
    assert np.allclose(uniform.fields["M"][-1], -0.05 * (40.0 - uniform.s) ** 2)


def test_axial_tip_force_stretches_the_layers():
    beam = lj.Beam(layers=4, friction=0.5, **FEA)
    result = solve(lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(30.0, 0.0))), steps=2)
    assert result.tip_dx[-1] == pytest.approx(30.0 * 40.0 / (300.0 * 100.0), rel=1e-9)
    assert np.allclose(result.fields["N"][-1], 30.0)
    assert np.allclose(result.extras["layer_N"][-1], 7.5)


def test_every_path_vertex_and_profile_factor_is_landed_on():
    problem = stack(tip_force=4.0, path=(0.0, 1.0, -0.5, 0.25), stations=(1.0, 30.0),
                    profile_load_factors=(0.3, -0.25))
    result = solve(problem, steps=7)
    for factor in (1.0, -0.5, 0.25):
        assert np.any(np.abs(result.load_factor - factor) <= 1e-12)
    passes = {0.3: 2, -0.25: 2}  # 0.3 on 0 → 1 and 1 → −0.5; −0.25 on 1 → −0.5 and −0.5 → 0.25
    for factor, count in passes.items():
        hits = [p for p in result.profiles if p.load_factor == factor]
        assert len(hits) == 2 * count
        assert len({p.step for p in hits}) == count
    assert result.extras["tau"].shape == (result.steps, 9, 201)
    assert result.extras["layer_sigma"].shape == (result.steps, 10, 2, 201)


def test_curved_beam_is_rejected():
    beam = lj.Beam(layers=4, friction=0.5, arc_radius=100.0, **FEA)
    with pytest.raises(lj.UnsupportedFeatureError, match="layers"):
        solve(lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0.0, -1.0))))


def test_solver_error_names_model_and_load_factor():
    with pytest.raises(lj.SolverError, match=r"model 'layers' stopped at load factor .*max_iterations"):
        solve(stack(tip_force=5.0), steps=1, max_iterations=1, max_cuts=0, contact_pressure="curvature")


def test_banded_factor_solves_stick_changes_exactly_and_indefinite_matrices():
    """`banded.Factor`: the Woodbury solve of a tangent whose stick set differs at a few points, and the LU
    fallback of a matrix that is not positive definite, against dense solves."""
    from layerjam.layers.banded import Factor
    from layerjam.layers.solver import Solver
    run = Solver(stack(layers=4), LayersOptions(elements=12))
    points = run.slip_op.shape[0]
    stick = np.ones(points, dtype=bool)

    def band_of(stiffness):
        return run.bulk_band + (run.band_map @ stiffness).reshape(run.bulk_band.shape)

    def dense(stiffness):
        return (run.bulk + run.slip_op.T @ (run.slip_op.multiply((run.weight * stiffness)[:, None]))).toarray()

    factor = Factor(band_of(run.kt * stick), run.mesh.kd, stick, ValueError)
    assert factor.lu is None  # positive definite: Cholesky
    changed = stick.copy()
    changed[[3, 4, 17]] = False
    rhs = np.random.default_rng(1).standard_normal(run.mesh.ndof)
    x = factor.solve(changed, rhs, run.slip_op, run.kt * run.weight)
    assert np.allclose(x, np.linalg.solve(dense(run.kt * changed), rhs), rtol=1e-9, atol=0)
    shifted = band_of(run.kt * stick)
    shifted[run.mesh.kd] -= 0.5 * np.median(shifted[run.mesh.kd])  # some negative eigenvalues
    indefinite = Factor(shifted, run.mesh.kd, stick, ValueError)
    assert indefinite.lu is not None
    matrix = dense(run.kt * stick) - np.diag(np.full(run.mesh.ndof, 0.5 * np.median(band_of(run.kt * stick)[
        run.mesh.kd])))
    assert np.allclose(indefinite.base(rhs), np.linalg.solve(matrix, rhs), rtol=1e-8, atol=0)


@pytest.mark.parametrize("problem", [
    stack(layers=6, path=(0.0, 1.0, 0.2, -1.0, 0.0)),  # slip, reversals, unloading
    lj.load_case("examples/three_point.toml").problem,
])
def test_quiet_stretches_give_the_step_by_step_answer(problem, monkeypatch):
    """`follow` takes the steps of a quiet stretch at once (`events.stretch`, affine in λ): the same u, τ, slip
    flags and friction work as solving them one by one."""
    from layerjam.layers import events, solver

    taken = []
    monkeypatch.setattr(solver, "stretch", lambda *a: taken.append(events.stretch(*a)) or taken[-1])
    options = dict(geometry="small", elements=60, steps=40)
    fast = solve(problem, **options)
    assert sum(len(t[0]) for t in taken if t is not None) > 20  # many steps are taken in stretches
    monkeypatch.setattr(solver.Solver, "walks", property(lambda self: False))
    plain = solve(problem, **options)
    assert np.array_equal(fast.load_factor, plain.load_factor)
    scale = np.max(np.abs(plain.deflection))
    assert np.max(np.abs(fast.deflection - plain.deflection)) <= 1e-9 * scale
    for key in ("tau", "slip", "layer_N", "elastic_energy"):
        assert np.max(np.abs(fast.extras[key] - plain.extras[key])) <= 1e-7 * np.max(np.abs(plain.extras[key])), key
    assert np.array_equal(fast.extras["slipping"], plain.extras["slipping"])
    assert np.max(np.abs(fast.dissipated - plain.dissipated)) <= 1e-9 * max(plain.dissipated[-1], 1e-300)
