"""The CLJM solver: sign convention, closed forms and limits, equilibrium of σ, convergence."""

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from conftest import exact_integral
from layerjam import Beam, Loads, Problem, paper_experiment, paper_fea
from layerjam.cljm import CljmOptions, solve
from layerjam.cljm.normal import normal_stress
from layerjam.result import FULL_JAMMING, HALF_SLIPPING


def solid_beam(force=(0.0, -1.0), length=40.0, friction=1e6, **kw):
    beam = Beam(length=length, width=20, height=5, layers=10, youngs_modulus=300, friction=friction, **kw)
    return Problem(beam=beam, pressure=0.1, loads=Loads(tip_force=force))


def test_sign_convention_downward_tip_force():
    F = 3.0
    result = solve(paper_fea(10, F, stations=(0.0,), profile_load_factors=(1.0,)),
                   CljmOptions(formulation="paper", geometry="small"))
    s, L = result.s, result.problem.beam.length
    assert result.tip_dy[-1] < 0
    np.testing.assert_allclose(result.fields["Q"][-1], F, rtol=1e-12)
    np.testing.assert_allclose(result.fields["M"][-1], -F * (L - s), atol=1e-9)
    profile = result.profile(0.0, 1.0)
    assert profile.sigma[np.argmax(profile.y)] > 0 > profile.sigma[np.argmin(profile.y)]


def test_solid_limit_small_load_matches_closed_form():
    F = 0.01
    result = solve(solid_beam((0.0, -F)), CljmOptions(formulation="paper", geometry="small"))
    beam = result.problem.beam
    expected = F * beam.length**3 / (3 * beam.youngs_modulus * beam.solid_inertia)
    assert -result.tip_dy[-1] == pytest.approx(expected, rel=1e-4)
    large = solve(solid_beam((0.0, -F)), CljmOptions(formulation="paper"))
    assert -large.tip_dy[-1] == pytest.approx(expected, rel=1e-4)


def elastica_tip(P: float, L: float, EI: float) -> tuple[float, float]:
    """Tip (x, y) of a clamped elastica under a dead downward tip force P: EI·θ'' = P·cos θ."""

    def rhs(s, z):
        theta, kappa, x, y = z
        return np.vstack((kappa, P / EI * np.cos(theta), np.cos(theta), np.sin(theta)))

    def bc(za, zb):
        return np.array([za[0], za[2], za[3], zb[1]])

    s = np.linspace(0, L, 201)
    guess = np.zeros((4, s.size))
    guess[2] = s
    sol = solve_bvp(rhs, bc, s, guess, tol=1e-10, max_nodes=100000)
    assert sol.success
    return float(sol.sol(L)[2]), float(sol.sol(L)[3])


def test_solid_limit_large_load_matches_elastica():
    problem = solid_beam((0.0, -60.0))
    beam = problem.beam
    x_tip, y_tip = elastica_tip(60.0, beam.length, beam.youngs_modulus * beam.solid_inertia)
    result = solve(problem, CljmOptions(formulation="paper"))
    assert y_tip < -0.3 * beam.length  # a genuinely large deflection
    assert beam.length + result.tip_dx[-1] == pytest.approx(x_tip, rel=5e-3)
    assert result.tip_dy[-1] == pytest.approx(y_tip, rel=5e-3)


def test_quarter_circle_full_jamming_matches_castigliano():
    R, F = 50.0, 0.005
    beam = Beam(length=np.pi * R / 2, width=20, height=5, layers=10, youngs_modulus=300, friction=0.5,
                arc_radius=R)
    problem = Problem(beam=beam, pressure=0.1, loads=Loads(tip_force=(0.0, -F)))
    EI = beam.youngs_modulus * beam.solid_inertia
    for geometry in ("small", "large"):
        result = solve(problem, CljmOptions(formulation="paper", geometry=geometry, sections=2001))
        assert result.fields["state"].max() == FULL_JAMMING
        assert result.tip_dy[-1] == pytest.approx(-F * R**3 / EI * (3 * np.pi / 4 - 2), rel=1e-3)
        assert result.tip_dx[-1] == pytest.approx(F * R**3 / (2 * EI), rel=1e-3)


def test_equilibrium_of_normal_stress_on_jammed_and_slipping_sections():
    """∫σ·b dy = N and ∫σ·y·b dy = −M on never-slipped sections; on half-slipping sections the moment still
    balances exactly and the axial residual N − N_J − ∫σ_S·b dy stays small."""
    beam = paper_experiment().beam
    problem = Problem(beam=beam, pressure=0.06, loads=Loads(tip_force=(0.0, -1.0), distributed=(0.0, -0.03)),
                      stations=tuple(np.linspace(0, 100, 21)), profile_load_factors=(1.0,))
    result = solve(problem, CljmOptions(formulation="paper"))
    beam = result.problem.beam
    b, h = beam.width, beam.height
    step = result.step_at(1.0)
    N, M, y_s = (np.interp(problem.stations, result.s, result.fields[k][step]) for k in ("N", "M", "y_s"))
    assert np.ptp(N) > 0.1  # large deflection: a real axial force
    jammed = half = 0
    for i, station in enumerate(problem.stations):
        profile = result.profile(station, 1.0)
        tol = 1e-6 * (abs(N[i]) + abs(M[i]) / h)
        if y_s[i] == 0:
            jammed += 1
            axial = exact_integral(lambda y, p=profile: np.interp(y, p.y, p.sigma) * b, -h / 2, h / 2,
                                   profile.y)
            moment = exact_integral(lambda y, p=profile: np.interp(y, p.y, p.sigma) * y * b, -h / 2, h / 2,
                                    profile.y)
            assert axial == pytest.approx(N[i], abs=tol)
            assert moment == pytest.approx(-M[i], abs=tol)
        else:
            half += 1
    assert jammed >= 3 and half >= 3
    residual = result.extras["snapshots"][step]["axial_residual"]
    slipping = result.fields["state"][step] == HALF_SLIPPING
    assert slipping.any()
    assert np.max(np.abs(residual[slipping])) <= 2e-3 * np.max(np.abs(result.fields["N"][step]))


def test_moment_balance_of_jamming_blocks_in_half_slipping():
    b, h = 20.0, 5.0
    for y_s in (0.3, 1.0, 2.0):
        def jammed_sigma(y, ys=y_s):
            return normal_stress(y, 0.7, -12.0, ys, b, h) * (np.abs(y) >= ys)

        moment = exact_integral(lambda y, f=jammed_sigma: f(y) * y * b, -h / 2, h / 2, breaks=(-y_s, y_s))
        axial = exact_integral(lambda y, f=jammed_sigma: f(y) * b, -h / 2, h / 2, breaks=(-y_s, y_s))
        assert moment == pytest.approx(12.0, rel=1e-12)
        assert axial == pytest.approx(0.7, rel=1e-12)


def test_half_slipping_deflection_converges_with_sections():
    beam = Beam(length=40, width=20, height=5, layers=25, youngs_modulus=300, friction=0.5)
    problem = Problem(beam=beam, pressure=0.1, loads=Loads(distributed=(0.0, -0.2)))  # Q(0) = 8 N
    fine_steps = dict(geometry="small", slip_step=0.02, slip_step_floor=0.001, max_step=0.01)
    tips = [-solve(problem, CljmOptions(formulation="paper", sections=n, **fine_steps)).tip_dy[-1]
            for n in (51, 101, 201, 401, 801)]
    changes = np.abs(np.diff(tips))
    assert np.all(changes[1:] < changes[:-1])
    assert changes[-1] / tips[-1] < 1e-3


@pytest.mark.parametrize("geometry", ["small", "large"])
def test_default_steps_are_converged(geometry):
    problem = paper_experiment(4.0, profile_load_factors=(0.625, 0.75, 0.875))
    coarse = solve(problem, CljmOptions(formulation="paper", geometry=geometry))
    fine = solve(problem, CljmOptions(formulation="paper", geometry=geometry, slip_step=0.02, slip_step_floor=0.001,
                                      max_step=0.005,
                                      max_rotation_step=0.002))
    for a in (0.625, 0.75, 0.875, 1.0):
        assert coarse.deflection_at(a) == pytest.approx(fine.deflection_at(a), rel=5e-3)


def test_lands_exactly_on_requested_load_factors():
    problem = paper_fea(10, 5.5, stations=(1.0, 10.0, 30.0), profile_load_factors=(3 / 5.5, 4 / 5.5, 1.0))
    result = solve(problem, CljmOptions(formulation="paper"))
    for a in problem.profile_load_factors:
        step = result.step_at(a)
        assert result.load_factor[step] == a
        for s in problem.stations:
            profile = result.profile(s, a)
            assert profile.step == step
    assert result.load_factor[-1] == 1.0
    assert np.all(np.diff(result.load_factor) > 0)


def test_known_paper_numbers_small_geometry():
    """Tangent law at 5 N for n = 10 (about 2.0 mm, MODEL-NOTES), and the elastic deflection at 3 N."""
    result = solve(paper_fea(10, 5.0), CljmOptions(formulation="paper", geometry="small"))
    assert -result.tip_dy[-1] == pytest.approx(2.0, rel=0.02)
    assert result.deflection_at(0.6) == pytest.approx(3 * 40**3 / (3 * 300 * 20 * 5**3 / 12), rel=1e-4)


def test_blocks_inertia_is_softer_in_half_slipping():
    problem = paper_fea(10, 4.0)
    paper = solve(problem, CljmOptions(formulation="paper", geometry="small"))
    blocks = solve(problem, CljmOptions(formulation="paper", geometry="small", inertia="blocks"))
    assert paper.deflection_at(0.75) == pytest.approx(blocks.deflection_at(0.75), rel=1e-12)  # 3 N, jammed
    assert blocks.tip_deflection[-1] > paper.tip_deflection[-1] * 1.05


def test_flags_full_slipping_beyond_admissible_shear():
    result = solve(paper_fea(10, 5.5), CljmOptions(formulation="paper", geometry="small"))
    assert any("full slipping" in f for f in result.flags)
    assert any("|τ| > μp" in f for f in result.flags)
    assert result.extras["inadmissible"][-1].all()
    assert not result.extras["inadmissible"][result.step_at(result.load_factor[result.load_factor <= 4 / 5.5][-1])
                                             ].any()


def test_thin_layers_cost_about_the_same():
    few = solve(paper_fea(10, 5.0), CljmOptions(formulation="paper")).info["trial_steps"]
    many = solve(paper_fea(1000, 5.0), CljmOptions(formulation="paper")).info["trial_steps"]
    assert many < 2 * few


def test_the_cljm_modules_import_each_other_without_a_circle():
    """No module of layerjam.cljm imports (at any depth, also inside functions) a module that imports it back."""
    import ast
    import pathlib

    import layerjam.cljm

    root = pathlib.Path(layerjam.cljm.__file__).parent
    graph = {}
    for path in root.glob("*.py"):
        imports = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                imports |= {node.module} if node.module else {a.name for a in node.names}
        graph[path.stem] = imports & {p.stem for p in root.glob("*.py")} - {"__init__"}

    def reach(start):
        seen, todo = set(), list(graph[start])
        while todo:
            name = todo.pop()
            if name not in seen:
                seen.add(name)
                todo += graph[name]
        return seen

    for name in graph:
        if name != "__init__":
            assert name not in reach(name), name
