"""The Python API: quantities with units wherever numbers are, load_case, short reprs, to_frame, and values at a
load that are solved, never interpolated."""

from pathlib import Path

import numpy as np
import pint
import pytest

import layerjam as lj
from layerjam.cljm import CljmOptions
from layerjam.result import REPR_LIMIT

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_unit_strings_and_pint_quantities_in_the_api():
    ureg = pint.UnitRegistry()
    beam = lj.Beam(length="80 mm", width="1.5 cm", height=3 * ureg.mm, layers=15, youngs_modulus="4 GPa",
                   friction=0.35, strength="60 MPa")
    assert (beam.length, beam.width, beam.height, beam.youngs_modulus, beam.strength) == (80, 15, 3, 4000, 60)
    loads = lj.Loads(tip_force=("0 N", "-1200 mN"), tip_moment="0 N*m", distributed=("0 N/mm", "0 N/m"))
    assert loads.tip_force == (0.0, -1.2)
    problem = lj.Problem(beam=beam, pressure=70 * ureg.kPa, loads=loads)
    assert problem.pressure == pytest.approx(0.07)
    assert lj.ThreePointBending(span="6 cm").span == 60.0
    assert lj.PointLoad(at="3 cm", force=("0 N", "-2 N")).at == 30.0
    with pytest.raises(lj.InputError, match="beam.length"):
        lj.Beam(length="4 GPa", width=15, height=3, layers=15, youngs_modulus=4000, friction=0.35)
    with pytest.raises(lj.InputError, match="load.pressure"):
        lj.Problem(beam=beam, pressure="-70 kPa")


def test_load_case_is_exported():
    case = lj.load_case(EXAMPLES / "fea_n10.toml")
    assert case.problem.beam.layers == 10 and case.model.name == "cljm"


def test_reprs_are_short_and_say_what_matters():
    problem = lj.paper_fea(25, 5.5, path=tuple(np.linspace(0, 1, 40)) + (0.0,))
    result = lj.solve(problem, "cljm", CljmOptions(geometry="small"))
    text, problem_text = repr(result), repr(problem)
    assert len(text) <= REPR_LIMIT and len(problem_text) <= REPR_LIMIT
    assert "finite-n" in text and "full slipping" in text and "5.5 N" in text
    assert f"q_slip = {result.q_slip:.4g} N" in text
    assert "25 sheets" in problem_text and "p = 100 kPa" in problem_text and "…" in problem_text
    result.label = "x" * 1000
    assert len(repr(result)) == REPR_LIMIT


def test_to_frame():
    result = lj.solve(lj.paper_fea(10, 4.0), "cljm")
    frame = result.to_frame()
    assert list(frame.columns[:3]) == ["load_factor", "load_N", "deflection_mm"] and len(frame) == result.steps
    assert frame["deflection_mm"].iloc[-1] == result.deflection[-1]


def test_deflection_at_a_force_between_steps_is_a_solve_that_lands_there():
    problem = lj.paper_fea(10, 5.5)
    for model, options in (("cljm", CljmOptions(geometry="small")), ("layers", None)):
        result = lj.solve(problem, model, options)
        force = 4.123456
        assert not np.any(np.isclose(result.load, force, rtol=0, atol=1e-9))  # between two solved steps
        landed = lj.solve(lj.Problem(beam=problem.beam, pressure=problem.pressure, loads=problem.loads,
                                     profile_load_factors=(force / 5.5,)), model, options)
        expected = landed.deflection[int(np.flatnonzero(np.isclose(landed.load, force, rtol=0, atol=1e-9))[0])]
        assert result.deflection_at(force=force) == pytest.approx(expected, rel=1e-12)
        assert result.deflection_at(force / 5.5) == pytest.approx(expected, rel=1e-12)
        step = result.steps // 2  # at a solved step: that step's value
        assert result.deflection_at(result.load_factor[step]) == result.deflection[step]
    with pytest.raises(ValueError, match="either"):
        result.deflection_at(0.5, force=1.0)
