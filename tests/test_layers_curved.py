"""The layer-wise model on initially curved cantilevers in large geometry (layers/curved.py, docs/curved-stacks.md):
the curved-strip elastica (itself against Castigliano) in the stuck and frictionless limits, the continuum model's
curved results at small loads and through slip, the curvature law on the current curvature, other loads, the
planner's choice and the refusals."""

from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from elastica import curved_continued
from layerjam.config import load_case
from layerjam.layers import LayersOptions, curved
from layerjam.layers import solve as layers_solve
from layerjam.planner import plan

E, B, H, N_LAYERS, R = 300.0, 20.0, 5.0, 10, 50.0
L = np.pi * R / 2  # a quarter circle: the tip at (R, R), its tangent along +y
SOLID = E * B * H**3 / 12
FREE = N_LAYERS * E * B * (H / N_LAYERS) ** 3 / 12
GRIPPER = Path(__file__).parents[1] / "examples" / "gripper_arc.toml"


def arc(friction=0.5, force=(0.0, -1.0), moment=0.0, path=(0.0, 1.0), **beam):
    fields = dict(length=L, width=B, height=H, layers=N_LAYERS, youngs_modulus=E, friction=friction, arc_radius=R)
    return lj.Problem(beam=lj.Beam(**{**fields, **beam}), pressure=0.1,
                      loads=lj.Loads(tip_force=force, tip_moment=moment), path=path)


def large(problem, **options):
    return lj.solve(problem, "layers", LayersOptions(geometry="large", **{"elements": 200, "steps": 20, **options}))


def tip_errors(result, reference):
    """(tip position error relative to the tip displacement, tip angle error relative to the rotation)."""
    (_, theta, x, y, _), (x0, y0) = reference
    dx, dy = x[-1] - x0[-1], y[-1] - y0[-1]
    position = np.hypot(result.tip_dx[-1] - dx, result.tip_dy[-1] - dy) / np.hypot(dx, dy)
    rotation = theta[-1] - L / R
    return position, abs(result.fields["theta"][-1, -1] - L / R - rotation) / abs(rotation)


def arc_curvature(s):
    return np.full_like(s, 1 / R)


def test_curved_elastica_is_castigliano_on_the_arc_at_a_small_load():
    """The reference itself: a quarter circle under a small downward tip force, inextensible (EA → ∞):
    Castigliano's δy = −F·R³/EI·(3π/4 − 2), δx = F·R³/(2EI) (as in tests/test_cljm.py)."""
    force = 5e-5
    (_, _, x, y, _), (x0, y0) = curved_continued(L, SOLID, 1e12, (0.0, -force), kappa0=arc_curvature, stages=1)
    assert x0[-1] == pytest.approx(R, rel=1e-9) and y0[-1] == pytest.approx(R, rel=1e-9)
    assert y[-1] - y0[-1] == pytest.approx(-force * R**3 / SOLID * (3 * np.pi / 4 - 2), rel=1e-5)
    assert x[-1] - x0[-1] == pytest.approx(force * R**3 / (2 * SOLID), rel=1e-5)


@pytest.mark.parametrize("force, moment", [((0.0, -20.0), 0.0), ((5.0, -10.0), -2000.0), ((0.0, 0.0), 2000.0)])
def test_stuck_curved_stack_is_the_elastica_of_the_solid_section(force, moment):
    """μ = 1e4: opening the arc by 0.93 rad, a force and a moment unbending it past straight, a moment curling it
    past 180° (4.08 rad at the tip)."""
    result = large(arc(friction=1e4, force=force, moment=moment))
    reference = curved_continued(L, SOLID, E * B * H, force, moment, kappa0=arc_curvature)
    position, angle = tip_errors(result, reference)
    assert position < 1e-3 and angle < 1e-3
    assert np.all(result.fields["state"] == 0)
    assert abs(reference[0][1][-1] - L / R) > 0.5


@pytest.mark.parametrize("force", [(0.0, -0.2), (-0.2, 0.0)])
def test_frictionless_curved_stack_is_the_elastica_of_n_free_sheets(force):
    result = large(arc(friction=0.0, force=force))
    reference = curved_continued(L, FREE, E * B * H, force, kappa0=arc_curvature)
    position, angle = tip_errors(result, reference)
    assert position < 1e-3 and angle < 1e-3
    assert abs(reference[0][1][-1] - L / R) > 0.5
    assert result.dissipated[-1] == 0


def test_a_general_initial_angle_is_the_elastica_with_its_curvature():
    """beam.initial_angle θ0(s) = a·s² (κ0 = 2a·s), stuck."""
    a = 4e-4

    def initial(s):
        return a * s**2

    result = large(lj.Problem(beam=lj.Beam(length=60.0, width=B, height=H, layers=N_LAYERS, youngs_modulus=E,
                                           friction=1e4, initial_angle=initial),
                              pressure=0.1, loads=lj.Loads(tip_force=(0.0, -30.0))))
    reference = curved_continued(60.0, SOLID, E * B * H, (0.0, -30.0), kappa0=lambda s: 2 * a * s)
    (_, theta, x, y, _), (x0, y0) = reference
    dx, dy = x[-1] - x0[-1], y[-1] - y0[-1]
    assert np.hypot(result.tip_dx[-1] - dx, result.tip_dy[-1] - dy) < 1e-3 * np.hypot(dx, dy)
    assert result.fields["theta"][-1, -1] == pytest.approx(theta[-1], abs=1e-3 * abs(theta[-1] - a * 3600))


def gripper(force=-1.5, factors=(0.1, 0.6, 0.8, 0.9, 1.0)):
    """examples/gripper_arc.toml (12 PET sheets on a quarter circle of R = 50 mm, μ 0.4, 80 kPa) under a tip force
    along −x (closing the arc), landing on `factors`."""
    case = load_case(GRIPPER).problem
    return lj.Problem(beam=case.beam, pressure=case.pressure, loads=lj.Loads(tip_force=(force, 0.0)),
                      profile_load_factors=factors)


def test_small_loads_and_the_vacuum_law_through_slip_equal_the_continuum_model_on_the_arc():
    """The continuum model's curved cantilever (finite-n, θ = θ0 + ∫κ ds) with the paper's vacuum law: 0.15 N
    jammed, 1.2 N just past first slip (0.96 N), 1.35 and 1.5 N (6.7 mm, fully slipped at the clamp)."""
    problem = gripper()
    layers = lj.solve(problem, "layers", {"contact_pressure": "vacuum"})
    cljm = lj.solve(problem, "cljm", {"contact_pressure": "vacuum"})
    assert layers.model == "layers" and layers.info["contact_pressure"] == "vacuum"
    assert layers.first_slip == pytest.approx(cljm.first_slip, rel=2e-3)
    for factor, tolerance in ((0.1, 1e-3), (0.8, 2e-3), (0.9, 2e-3), (1.0, 2e-3)):
        assert layers.deflection_at(factor) == pytest.approx(cljm.deflection_at(factor), rel=tolerance), factor
    assert layers.deflection_at(1.0) > 5 * layers.deflection_at(0.6)  # far past slip


def test_the_curvature_law_presses_with_the_current_curvature_not_its_change():
    """p_k = p − κ·(S_k − f_k·N)/b with κ = θ' of the current shape (κ0 + ψ'), from the result's θ and sheet forces;
    the continuum model's curvature law takes its section law's κ − κ0 instead: with that reading the layer-wise
    model is its curve within 1 % (1.35 N), with the current curvature it deflects 44 % less there (the initial
    curvature 1/R presses the compressed concave sheets on the interfaces below them, 1.2–1.6 p at the clamp)."""
    problem = gripper(-1.35, (0.6, 1.0))
    result = lj.solve(problem, "layers", {})
    assert result.info["contact_pressure"] == "curvature"
    theta, forces = result.fields["theta"][-1], result.extras["layer_N"][-1]
    kappa = np.diff(theta) / np.diff(result.s)
    kappa = np.concatenate([[kappa[0]], 0.5 * (kappa[1:] + kappa[:-1]), [kappa[-1]]])
    n, b = problem.beam.layers, problem.beam.width
    above = np.array([forces[k + 1:].sum(axis=0) for k in range(n - 1)])
    share = ((n - 1 - np.arange(n - 1)) / n)[:, None]
    expected = problem.pressure - kappa * (above - share * forces.sum(axis=0)) / b
    np.testing.assert_allclose(result.extras["pressure"][-1], expected, atol=1e-9)
    assert result.extras["pressure"][-1][:, 0].max() > 1.2 * problem.pressure

    cljm = lj.solve(problem, "cljm", {})
    assert result.deflection_at(1.0) < 0.6 * cljm.deflection_at(1.0)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(curved.CurvedSolver, "pressure",
                      lambda self, x: self.law.stack_pressure(*self.sections(x)).T.ravel())  # κ − κ0
        change = lj.solve(problem, "layers", {})
    assert change.deflection_at(1.0) == pytest.approx(cljm.deflection_at(1.0), rel=1e-2)


@pytest.mark.parametrize("contact", ["vacuum", "curvature"])
def test_an_arc_curving_down_is_the_mirror_image_of_one_curving_up(contact):
    """R < 0 under the mirrored load: the mirrored answer through slip, the pressure of the mirrored interfaces."""
    up = large(arc(force=(0.0, -4.0)), contact_pressure=contact)
    down = large(arc(force=(0.0, 4.0), arc_radius=-R), contact_pressure=contact)
    assert up.fields["state"].max() > 0
    np.testing.assert_allclose(down.tip_dx, up.tip_dx, atol=1e-9)
    np.testing.assert_allclose(down.tip_dy, -up.tip_dy, atol=1e-9)
    np.testing.assert_allclose(down.fields["theta"], -up.fields["theta"], atol=1e-12)
    np.testing.assert_allclose(down.extras["pressure"], up.extras["pressure"][:, ::-1], atol=1e-9)


@pytest.mark.parametrize("contact", ["vacuum", "curvature"])
def test_a_load_cycle_on_the_arc_closes_its_energy_balance(contact):
    """The load potential on the curved reference: work of the loads = stored energy + friction work."""
    result = large(arc(force=(0.0, -4.0), path=(0.0, 1.0, -0.7, 0.9, 0.0)), steps=40, contact_pressure=contact)
    work = result.extras["external_work"]
    balance = result.extras["elastic_energy"] + result.dissipated
    assert result.dissipated[-1] > 0.05 * np.max(work)
    assert np.max(np.abs(work - balance)) <= 1e-3 * np.max(work)


def test_distributed_load_and_point_force_are_equilibrium_on_the_curved_shape():
    """Any load of the straight cantilever: a distributed load and a point force inside the arc, through slip;
    the sheets' moment Σ N_i·y_i + n·E·I_δ·(κ − κ0) is the statics' M (Eq. 1–2 on the current shape)."""
    problem = lj.Problem(beam=arc().beam, pressure=0.1,
                         loads=lj.Loads(distributed=(0.0, -0.05), points=(lj.PointLoad(0.5 * L, (-1.5, -1.0)),)))
    result = large(problem, contact_pressure="curvature")
    assert result.fields["state"][-1].max() > 0  # slipping
    mesh_y = result.extras["layer_y"]
    theta, s = result.fields["theta"][-1], result.s
    mechanical = np.diff(theta - s / R) / np.diff(s)
    sheets = (mesh_y[:, None] * 0.5 * (result.extras["layer_N"][-1][:, 1:] + result.extras["layer_N"][-1][:, :-1])).sum(
        axis=0)
    moment = -sheets + FREE * mechanical  # the sheets' axial forces: tension above (y > 0) bends negatively
    statics = 0.5 * (result.fields["M"][-1][1:] + result.fields["M"][-1][:-1])
    inner = slice(5, -5)
    assert np.allclose(moment[inner], statics[inner], atol=3e-3 * np.abs(statics).max())  # 7e-4 measured


def test_auto_picks_the_layer_wise_model_on_a_curved_finger_past_slip():
    """The continuum model is trusted on curved stacks before first slip only; the layer-wise model with the
    curvature law through slip (the limits above, the straight cantilever's contact FE check)."""
    chosen = plan(load_case(GRIPPER).problem)
    assert chosen.model == "layers" and chosen.geometry == "large" and chosen.contact_pressure == "curvature"
    assert chosen.covers_path
    vacuum = plan(load_case(GRIPPER).problem, "layers", {"contact_pressure": "vacuum"})
    assert vacuum.trusted_regimes == {"full jamming"}


def test_a_tight_arc_is_flagged_as_beyond_the_thin_curved_beam_reading():
    assert not any("initial curvature" in f for f in large(arc(), steps=2).flags)  # h/(2R) = 0.05
    tight = large(arc(arc_radius=20.0, length=np.pi * 10), steps=2)  # h/(2R) = 0.125
    assert any("initial curvature: h/2 is 0.125 of the smallest initial radius" in f for f in tight.flags)


def test_curved_beams_on_two_supports_and_in_small_geometry_are_refused():
    beam = arc().beam
    rollers = lj.Problem(beam=lj.Beam(length=100.0, width=B, height=H, layers=N_LAYERS, youngs_modulus=E,
                                      friction=0.5, arc_radius=200.0),
                         pressure=0.1, support=lj.ThreePointBending(span=80.0), loads=lj.Loads(force=1.0))
    with pytest.raises(lj.UnsupportedFeatureError, match="curved"):
        large(rollers)
    small = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0.0, -1.0)))
    with pytest.raises(lj.UnsupportedFeatureError, match="curved beam in geometry = 'small'"):
        lj.solve(small, "layers", LayersOptions(geometry="small"))
    with pytest.raises(lj.UnsupportedFeatureError, match="give geometry = 'large'"):
        layers_solve(small, LayersOptions(geometry="small"))  # the model's own check, past the planner
