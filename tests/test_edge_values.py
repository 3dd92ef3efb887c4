"""Edge values (Q at Q_slip and Q_max, n = 2 and 1000, p tiny and huge, one profile level, zero load) and
properties of solved beams over wide ranges (closed-form Q and M, y_s within bounds, monotonic loading)."""

import json
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import FEA_CASE
from layerjam import Beam, Loads, Problem, paper_fea
from layerjam.cli import main
from layerjam.cljm import CljmOptions, SectionLaw, solve
from layerjam.config import parse_case
from layerjam.result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING

SMALL = CljmOptions(geometry="small", formulation="paper", sections=41)


def law(layers: int, pressure: float = 0.1) -> SectionLaw:
    return SectionLaw(width=20, height=5, layers=layers, friction=0.5, pressure=pressure)


@pytest.mark.parametrize("layers", [2, 3, 10, 25, 1000])
def test_slip_boundary_and_state_at_q_slip_and_q_max(layers):
    section = law(layers)
    eps = 1e-9 * section.q_max
    assert float(section.slip_boundary(section.q_slip)) == 0.0
    assert int(section.state(section.q_slip)) == FULL_JAMMING
    assert float(section.slip_boundary(section.q_max)) == pytest.approx(section.y_s_max, abs=1e-12)
    if section.q_max > section.q_slip * (1 + 1e-12):  # with n = 2 they coincide and jamming wins
        assert int(section.state(section.q_max)) == FULL_SLIPPING
    # y_s(Q) is continuous at both ends of half slipping
    assert float(section.slip_boundary(section.q_slip + eps)) == pytest.approx(0.0, abs=1e-3 * section.height)
    near_max = float(section.slip_boundary(section.q_max - eps))
    assert near_max == pytest.approx(section.y_s_max, abs=1e-3 * section.height)
    if section.q_max > section.q_slip + 2 * eps:
        assert int(section.state(0.5 * (section.q_slip + section.q_max))) == HALF_SLIPPING
    for q in (section.q_slip, section.q_max):
        tau = section.shear_stress(q, np.linspace(-2.5, 2.5, 101))
        assert np.all(np.isfinite(tau)) and np.max(np.abs(tau)) <= section.mu_p * (1 + 1e-9) + 1.5 * q / 100


def test_two_layers_slip_at_once():
    section = law(2)
    assert section.y_s_max == 0.0 and section.q_max == pytest.approx(section.q_slip)


@pytest.mark.parametrize("layers", [2, 1000])
def test_extreme_layer_counts_solve(layers):
    problem = paper_fea(layers, 6.0)
    result = solve(problem, SMALL)
    assert np.all(np.isfinite(result.tip_dy)) and result.tip_dy[-1] < 0
    assert np.all(result.fields["y_s"] <= SectionLaw.of(problem).y_s_max + 1e-12)
    assert any("full slipping" in f for f in result.flags)  # 6 N is above Q_max for both


def test_tiny_pressure_slips_everywhere_and_huge_pressure_is_the_solid_beam():
    tiny = solve(paper_fea(10, 1.0).__class__(beam=paper_fea().beam, pressure=1e-9,
                                              loads=Loads(tip_force=(0.0, -1.0))), SMALL)
    assert np.all(tiny.fields["state"][-1] == FULL_SLIPPING) and tiny.flags
    huge = Problem(beam=paper_fea().beam, pressure=1e3, loads=Loads(tip_force=(0.0, -1.0)))
    result = solve(huge, SMALL)
    beam = huge.beam
    assert np.all(result.fields["state"] == FULL_JAMMING)
    assert result.tip_dy[-1] == pytest.approx(-beam.length**3 / (3 * beam.youngs_modulus * beam.solid_inertia),
                                              rel=1e-3)
    assert any("load.pressure" in c for c in huge.caveats)


CASE = FEA_CASE + """
[solver]
geometry = "small"
sections = 41
[output]
stations = ["10 mm"]
load_factors = [0.5]
figures = false
"""


def test_one_profile_level():
    case = parse_case(CASE)
    result = solve(case.problem, case.options)
    assert [(p.s, p.load_factor) for p in result.profiles] == [(10.0, 0.5)]
    assert result.load_factor[-1] == 1.0


def test_zero_load_solves_to_zero_deflection(tmp_path, capsys):
    case = parse_case(CASE.replace('["0 N", "-3 N"]', '["0 N", "0 N"]'))
    assert any("every load is zero" in c for c in case.problem.caveats)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no division by zero anywhere
        result = solve(case.problem, case.options)
        for geometry in ("small", "large"):
            solve(case.problem, CljmOptions(geometry=geometry, sections=41))
    assert np.all(result.tip_dx == 0) and np.all(result.tip_dy == 0) and np.all(result.tip_deflection == 0)
    assert np.all(result.fields["state"] == FULL_JAMMING)
    file = tmp_path / "zero.toml"
    file.write_text(CASE.replace('["0 N", "-3 N"]', '["0 N", "0 N"]'))
    assert main(["run", str(file), "--out", str(tmp_path / "out")]) == 0
    assert "every load is zero" in capsys.readouterr().out
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["final"]["tip_dy_mm"] == 0 and summary["caveats"]


# -- properties of solved beams (geometry 'small', 41 sections) --------------------------------------------

beams = st.builds(
    lambda length, width, height, layers, modulus, friction: Beam(length, width, height, layers, modulus, friction),
    st.floats(10, 500), st.floats(1, 100), st.floats(0.5, 20), st.integers(2, 200), st.floats(1, 1e5),
    st.floats(0.05, 2))


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(beams, st.floats(1e-4, 1.0), st.floats(0, 3), st.floats(-np.pi, np.pi), st.floats(-1, 1))
def test_solved_forces_are_the_closed_forms_and_y_s_stays_in_bounds(beam, pressure, load, angle, moment):
    """Q = −α·F_y, N = α·F_x, M = α·(F_y·(L − s) + M_tip) along s at every step; 0 ≤ y_s ≤ h/2 − δ."""
    section = SectionLaw(beam.width, beam.height, beam.layers, beam.friction, pressure)
    force = load * section.q_max
    loads = Loads(tip_force=(force * np.cos(angle), force * np.sin(angle)), tip_moment=moment * force * beam.height)
    problem = Problem(beam=beam, pressure=pressure, loads=loads)
    result = solve(problem, SMALL)
    alpha = result.load_factor[:, None]
    fx, fy = loads.tip_force
    scale = max(abs(force), 1e-300)
    np.testing.assert_allclose(result.fields["Q"], -alpha * fy * np.ones_like(result.s), atol=1e-9 * scale)
    np.testing.assert_allclose(result.fields["N"], alpha * fx * np.ones_like(result.s), atol=1e-9 * scale)
    np.testing.assert_allclose(result.fields["M"], alpha * (fy * (beam.length - result.s) + loads.tip_moment),
                               atol=1e-9 * scale * (beam.length + beam.height))
    y_s = result.fields["y_s"]
    assert np.all(y_s >= 0) and np.all(y_s <= beam.height / 2 - beam.layer_thickness + 1e-12 * beam.height)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(beams, st.floats(1e-4, 1.0), st.floats(0.05, 0.999))
def test_full_jamming_loading_is_monotonic_and_linear(beam, pressure, load):
    """Below Q_slip the tip deflection grows monotonically with the load, as the solid cantilever's FL³/(3EI)."""
    force = load * SectionLaw(beam.width, beam.height, beam.layers, beam.friction, pressure).q_slip
    problem = Problem(beam=beam, pressure=pressure, loads=Loads(tip_force=(0.0, -force)))
    result = solve(problem, SMALL)
    assert np.all(result.fields["state"] == FULL_JAMMING)
    deflection = result.tip_deflection
    assert np.all(np.diff(deflection) > 0)
    expected = result.load_factor * force * beam.length**3 / (3 * beam.youngs_modulus * beam.solid_inertia)
    np.testing.assert_allclose(deflection, expected, rtol=2e-3)


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(beams, st.floats(1e-4, 1.0), st.floats(0.05, 3.0))
def test_monotonic_loading_gives_monotonic_deflection_in_every_state(beam, pressure, load):
    force = load * SectionLaw(beam.width, beam.height, beam.layers, beam.friction, pressure).q_max
    result = solve(Problem(beam=beam, pressure=pressure, loads=Loads(tip_force=(0.0, -force))), SMALL)
    assert np.all(np.diff(result.tip_deflection) > 0)


def test_caveats_name_what_the_models_do_not_represent():
    stocky = Problem(beam=Beam(20, 20, 5, 10, 300, 0.5), pressure=0.1, loads=Loads(tip_force=(0, -1)))
    curled = Problem(beam=Beam(400, 20, 5, 10, 300, 0.5, arc_radius=50), pressure=0.1, loads=Loads(tip_moment=1))
    assert [c.split(" ")[0] for c in stocky.caveats] == ["beam.length"]
    assert any("full circle" in c for c in curled.caveats)
    assert paper_fea().caveats == []
