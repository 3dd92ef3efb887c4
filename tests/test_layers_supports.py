"""The layer-wise model on every support: closed forms, the three-point/cantilever symmetry, overhangs, first slip,
surface load transfer, and the recovery of section forces from element forces."""

import numpy as np
import pytest

import layerjam as lj
from layerjam.layers import LayersOptions
from layerjam.layers.solver import Solver

N, L, B, H, E = 5, 100.0, 20.0, 2.5, 300.0
SOLID = E * B * H**3 / 12
FREE = E * N * B * (H / N) ** 3 / 12  # n·E·b·δ³/12


def beam(friction, length=L, layers=N, height=H):
    return lj.Beam(length=length, width=B, height=height, layers=layers, youngs_modulus=E, friction=friction)


def solve(problem, **options):
    return lj.solve(problem, "layers", LayersOptions(**{"elements": 400, "steps": 2, **options}))


def sag(result, s):
    """Downward displacement at s relative to the supports at the last step, mm."""
    return -result.displacement_at(s)[1][-1]


def point(at, force):
    return lj.Loads(points=(lj.PointLoad(at, (0.0, -force)),))


A_NOSE, AT = 30.0, 30.0  # four-point: support–nose distance; simply supported: load position
CASES = {  # name: (support, loads for a total force F, station, closed-form deflection × EI / F)
    "three_point": (lj.ThreePointBending(), lambda f: lj.Loads(force=-f), L / 2, L**3 / 48),
    "four_point": (lj.FourPointBending(load_span=L - 2 * A_NOSE), lambda f: lj.Loads(force=-f), L / 2,
                   A_NOSE * (3 * L**2 - 4 * A_NOSE**2) / 48),
    "simply_supported_point": (lj.SimplySupported(), lambda f: point(AT, f), AT, AT**2 * (L - AT) ** 2 / (3 * L)),
    "clamped_point": (lj.Clamped(), lambda f: point(L / 2, f), L / 2, L**3 / 192),
    "simply_supported_uniform": (lj.SimplySupported(), lambda f: lj.Loads(distributed=(0.0, -f / L)), L / 2,
                                 5 * L**3 / 384),  # 5qL⁴/(384EI) with q = F/L
    "clamped_uniform": (lj.Clamped(), lambda f: lj.Loads(distributed=(0.0, -f / L)), L / 2, L**3 / 384),
}


@pytest.mark.parametrize("name", list(CASES))
@pytest.mark.parametrize("friction, stiffness, force", [(1e4, SOLID, 1.0), (0.0, FREE, 0.01)],
                         ids=["jammed", "free_layers"])
def test_closed_forms(name, friction, stiffness, force):
    support, loads, station, factor = CASES[name]
    result = solve(lj.Problem(beam=beam(friction), pressure=0.1, loads=loads(force), support=support))
    assert sag(result, station) == pytest.approx(force * factor / stiffness, rel=1e-3)
    if support.type != "clamped":
        assert result.info["statics_check"] < 1e-6  # N, Q, M from element forces = the determinate statics
        assert result.info["rigid_mode_reaction_N"] < 1e-6 * force  # the rigid-mode constraint carries no force


FEA = dict(width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.5)


def test_three_point_without_overhangs_is_two_cantilevers():
    """Mid-span of a three-point beam (span = length = 2ℓ, force F) is the clamp of two cantilevers of length ℓ
    under F/2: its deflection relative to the supports is their tip deflection, through slip and a load cycle."""
    path = (0.0, 1.0, -1.0, 1.0)
    force = 9.0  # F/2 = 4.5 N, past first slip (Q_slip = 3.33 N)
    cantilever = solve(lj.Problem(beam=lj.Beam(length=40.0, **FEA), pressure=0.1,
                                  loads=lj.Loads(tip_force=(0.0, -force / 2)), path=path), elements=100, steps=20)
    bending = solve(lj.Problem(beam=lj.Beam(length=80.0, **FEA), pressure=0.1, loads=lj.Loads(force=-force),
                               support=lj.ThreePointBending(), path=path), elements=200, steps=20)
    assert np.array_equal(bending.load_factor, cantilever.load_factor)
    d_c, d_b = cantilever.deflection, bending.deflection
    assert np.max(np.abs(d_b - d_c)) <= 1e-7 * np.max(np.abs(d_c))
    assert np.max(cantilever.fields["state"]) >= 1  # the comparison runs through slip
    assert cantilever.deflection_at(0.0, branch=1) > 0.05 * d_c[cantilever.step_at(1.0)]  # slip left a residual
    assert bending.dissipated[-1] == pytest.approx(2 * cantilever.dissipated[-1], rel=1e-6)  # two halves slip
    assert bending.first_slip == pytest.approx(2 * cantilever.first_slip, rel=1e-9)


def caruso(layers, overhang, force, path=(0.0, 1.0)):
    """Caruso et al. 2023 strips: δ = 0.1 mm, b = 60 mm, E = 1.7 GPa, μ = 0.55, p = 68 kPa, 100 mm span."""
    strip = lj.Beam(length=100.0 + 2 * overhang, width=60.0, height=0.1 * layers, layers=layers,
                    youngs_modulus=1700.0, friction=0.55)
    return lj.Problem(beam=strip, pressure=0.068, loads=lj.Loads(force=-force),
                      support=lj.ThreePointBending(span=100.0), path=path)


def test_stuck_overhangs_stiffen_the_slipped_beam():
    n = 8
    q_slip = 2 / 3 * 0.55 * 0.068 * 60.0 * 0.1 * n  # Eq. 5
    results = {oh: solve(caruso(n, oh, 3 * q_slip), elements=4 * (100 + 2 * oh), steps=60) for oh in (0, 20, 40)}
    slip = [r.first_slip / (2 * q_slip) for r in results.values()]
    assert slip == pytest.approx([1.0] * 3, rel=1e-6)  # unloaded overhangs: first slip 2·Q_slip in every case
    final = [r.deflection[-1] for r in results.values()]
    assert final[0] > 2 * final[1]  # at 1.5·F_slip: the stuck overhangs restrain the slip at the supports
    assert final[2] <= final[1] * (1 + 1e-6)  # the slip enters less than 20 mm into the overhang
    stiff = [r.initial_stiffness for r in results.values()]
    assert stiff == pytest.approx([stiff[0]] * 3, rel=2e-3)  # before slip the overhangs carry nothing


@pytest.mark.parametrize("layers", [10, 9])
def test_first_slip_in_three_point_bending(layers):
    problem = lj.Problem(beam=beam(0.5, layers=layers, height=5.0), pressure=0.1, loads=lj.Loads(force=-9.0),
                         support=lj.ThreePointBending())
    result = solve(problem, steps=4)
    q_slip = 2 / 3 * 0.5 * 0.1 * B * 5.0  # Eq. 5
    expected = 2 * q_slip if layers % 2 == 0 else 2 * q_slip / (1 - 1 / layers**2)  # interfaces at y = ±δ/2
    assert result.first_slip == pytest.approx(expected, rel=1e-6)
    assert result.q_slip == pytest.approx(q_slip, rel=1e-12)


def cycle_problem(span=60.0, **fields):
    return lj.Problem(beam=lj.Beam(length=80.0, **FEA), pressure=0.1, loads=lj.Loads(force=-9.0),
                      support=lj.ThreePointBending(span=span), **fields)


def test_sheet_axial_forces_balance_the_interface_shear():
    result = solve(cycle_problem(), steps=10)
    tau, n_sheet, s = result.extras["tau"][-1], result.extras["layer_N"][-1], result.s
    faces = np.vstack([np.zeros(len(s)), tau, np.zeros(len(s))])  # bottom face … top face
    jump = FEA["width"] * (faces[1:] - faces[:-1])  # b·(τ_i − τ_{i−1}), N/mm
    slope = np.diff(n_sheet, axis=1) / np.diff(s)
    assert np.max(np.abs(jump)) > 0.1
    assert np.max(np.abs(slope - 0.5 * (jump[:, 1:] + jump[:, :-1]))) <= 1e-6 * np.max(np.abs(jump))
    assert np.allclose(n_sheet.sum(axis=0), 0.0, atol=1e-8)
    assert np.allclose(result.extras["layer_Q"][-1].sum(axis=0), result.fields["Q"][-1], rtol=1e-12, atol=1e-9)


def test_sigma_is_linear_through_the_jammed_stack():
    problem = cycle_problem(stations=(25.0,), profile_load_factors=(1.0,))
    jammed = lj.Problem(beam=lj.Beam(length=80.0, **{**FEA, "friction": 1e4}), pressure=0.1,
                        loads=problem.loads, support=problem.support, stations=(25.0,), profile_load_factors=(1.0,))
    result = solve(jammed)
    profile = result.profile(25.0, 1.0)
    moment = float(np.interp(25.0, result.s, result.fields["M"][-1]))
    assert moment == pytest.approx(4.5 * (25.0 - 10.0), rel=1e-9)  # sagging, reaction F/2 at s = 10 mm
    expected = -moment * profile.y / (20.0 * 5.0**3 / 12)
    assert np.max(np.abs(profile.sigma - expected)) <= 1e-3 * np.max(np.abs(expected))
    assert profile.sigma[-1] < 0 < profile.sigma[0]  # sagging: top in compression


def test_profiles_on_a_load_cycle():
    """Masing (no overhangs, so no point re-sticks while the load grows): the state at −1 mirrors the one at +1,
    and coming back to +1 restores it; at 0.5 unloading and loading differ by the residual stresses of slip."""
    problem = cycle_problem(span=None, path=(0.0, 1.0, -1.0, 1.0), stations=(25.0,),
                            profile_load_factors=(1.0, 0.5, -1.0))
    result = solve(problem, steps=20)
    at = {}
    for p in result.profiles:
        at.setdefault(p.load_factor, []).append(p)
    first, back = at[1.0]
    (reverse,) = at[-1.0]
    scale = np.max(np.abs(first.tau))
    assert np.max(np.abs(reverse.tau + first.tau)) <= 1e-6 * scale
    assert np.max(np.abs(back.tau - first.tau)) <= 1e-6 * scale
    assert np.max(np.abs(reverse.sigma + first.sigma)) <= 1e-6 * np.max(np.abs(first.sigma))
    loading, unloading, _ = at[0.5]
    assert np.max(np.abs(unloading.tau - loading.tau)) > 0.1 * scale
    assert np.max(np.abs(first.tau)) == pytest.approx(0.05, rel=1e-9)  # capped at μp where it slips


def test_surface_load_transfer_pins_slip_under_the_noses():
    """Four-point bending, noses on the top sheet, rollers under the bottom one: interface j passes (F/2)·(j + 1)/n
    of a nose's force down (and (F/2)·(n − 1 − j)/n of a roller's up), which adds the point capacity μ·T at those
    nodes; just past first slip (uniform shear between roller and nose) it keeps them stuck."""
    q_slip = 2 / 3 * 0.5 * 0.1 * 20.0 * 5.0
    loads = lj.Loads(force=-1.1 * 2 * q_slip)
    runs = {}
    for transfer in ("shared", "surface"):
        support = lj.FourPointBending(span=60.0, load_span=20.0, load_transfer=transfer)
        problem = lj.Problem(beam=lj.Beam(length=80.0, **FEA), pressure=0.1, loads=loads, support=support)
        runs[transfer] = (problem, solve(problem, steps=10))
    s = runs["shared"][1].s
    roller, middle, nose = (int(np.argmin(np.abs(s - x))) for x in (10.0, 20.0, 30.0))
    shared, surface = (runs[k][1].extras["slipping"][-1] for k in ("shared", "surface"))
    for node in (roller, nose):
        assert shared[:, node].sum() >= 3 and not surface[:, node].any()
    assert shared[:, middle].sum() >= 3 and np.array_equal(shared[:, middle], surface[:, middle])  # local
    assert runs["surface"][1].deflection[-1] < runs["shared"][1].deflection[-1]
    assert runs["surface"][1].first_slip == pytest.approx(2 * q_slip, rel=1e-6)  # the shear span slips at once
    solver = Solver(runs["surface"][0], LayersOptions(elements=400))
    mu_p, half = 0.05, 1.1 * q_slip
    j = np.arange(9)
    for at, passed in ((30.0, half * (j + 1) / 10), (10.0, half * (9 - j) / 10)):
        node = solver.mesh.node_at(at)
        point = (solver.capacity(1.0) - mu_p).reshape(-1, 9)[node] * solver.weight.reshape(-1, 9)[node]  # N
        assert point == pytest.approx(0.5 * passed, rel=1e-12)  # μ·T
    assert np.all(Solver(runs["shared"][0], LayersOptions(elements=400)).capacity(1.0) == mu_p)


def test_large_geometry_on_two_supports_is_rejected():
    problem = lj.Problem(beam=beam(0.5), pressure=0.1, loads=lj.Loads(force=-1.0), support=lj.ThreePointBending())
    with pytest.raises(lj.UnsupportedFeatureError, match="geometry = 'large' on two supports without overhangs"):
        solve(problem, geometry="large")
