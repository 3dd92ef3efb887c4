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


def _references(text: str) -> set[str]:
    """Dotted names `layerjam.x.y` a docstring points to."""
    import re

    return {m.rstrip(".") for m in re.findall(r"layerjam(?:\.[A-Za-z_]\w*)+", text)}


def _exists(dotted: str) -> bool:
    import importlib

    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        try:
            for name in parts[cut:]:
                obj = getattr(obj, name)
        except AttributeError:
            return False
        return True
    return False


def test_help_of_the_package_and_of_solve_is_an_entry_point():
    import pydoc

    from layerjam import models

    package, solve = pydoc.render_doc(lj, renderer=pydoc.plaintext), lj.solve.__doc__
    for name in ("solve(", "fit(", "sweep(", "load_case(", "N, mm and MPa", "docs/VALIDATION.md", "layerjam --help"):
        assert name in lj.__doc__, name
    for name in models.names():
        options = models.get(name).options_type
        dotted = f"{options.__module__.rpartition('.options')[0]}.{options.__name__}"
        for text in (lj.__doc__, solve):
            assert f'"{name}"' in text or f"    {name} " in text, (name, text[:80])
            assert dotted in text, dotted
        assert f'"{name}"' in (options.__doc__ or "") or f"`{name}`" in options.__doc__, options  # names its model
    assert '"auto"' in solve and "valid ones" in solve
    for dotted in _references(lj.__doc__ + solve + lj.fit.__doc__ + lj.sweep.__doc__):
        assert _exists(dotted), dotted
    assert "layerjam.sequential.SequentialOptions" in pydoc.render_doc(lj.solve, renderer=pydoc.plaintext)
    assert len(package) > 3000


def test_every_public_name_has_a_docstring_with_its_units():
    import inspect
    import re

    for name in lj.__all__:
        doc = inspect.getdoc(getattr(lj, name)) or ""
        assert len(doc) >= 30, name
    for name in ("Beam", "Loads", "PointLoad", "Problem", "Profile", "Result", "solve", "fit", "sweep", "Constraint",
                 "FourPointBending", "SimplySupported", "ThreePointBending", "paper_fea", "paper_experiment"):
        doc = inspect.getdoc(getattr(lj, name))
        assert re.search(r"\b(mm|N|MPa)\b", doc), name


def test_options_as_a_dict_are_the_models_options_class_and_unknown_keys_are_named():
    from layerjam.layers import LayersOptions

    problem = lj.paper_fea(10, 2.0)
    result = lj.solve(problem, "layers", {"geometry": "small", "elements": 120, "steps": 10})
    assert result.info["plan"]["model"] == "layers" and result.info["elements"] == 120
    assert result.info["options"]["steps"] == 10
    from layerjam.planner import plan

    planned = plan(problem, "layers", {"geometry": "small", "elements": 120})
    assert planned.options == LayersOptions(geometry="small", elements=120)
    for model, typo, key, valid in (("layers", "elemnts", "elements", "contact_pressure, elements, geometry"),
                                    ("auto", "elemnts", "elements", "elements"),
                                    ("classic", "pints", "points", "points, sections"),
                                    (None, "formulaton", "formulation", "formulation")):
        with pytest.raises(lj.InputError) as err:
            lj.solve(problem, model, {typo: 120})
        text = str(err.value)
        assert text.startswith(f"options.{typo} is not an option of model '{model or 'auto'}'") and "\n" not in text
        assert valid in text.partition("(valid keys: ")[2] and text.endswith(f"did you mean '{key}'?"), text
    with pytest.raises(lj.InputError, match="solver.elements must be an integer"):
        lj.solve(problem, "layers", {"elements": 1.5})


def test_every_public_object_has_a_short_informative_repr(tmp_path):
    from layerjam.classic import ClassicOptions
    from layerjam.design.data import from_arrays
    from layerjam.design.fitting import fit
    from layerjam.fea import FeaOptions
    from layerjam.layers import LayersOptions
    from layerjam.planner import plan
    from layerjam.sequential import SequentialOptions

    problem = lj.paper_fea(10, 4.0, stations=(0.0, 10.0), profile_load_factors=(0.5, 1.0))
    result = lj.solve(problem, "cljm", {"geometry": "small"})
    loads = np.linspace(0.2, 4.0, 12)
    measured = from_arrays(loads, np.interp(loads, result.load, result.deflection))
    fitted = fit(problem, measured, model="cljm:finite_n+geometry=small", restarts=0, refine=1)
    case = lj.load_case(EXAMPLES / "fea_n10.toml")
    objects = [problem.beam, problem.loads, problem.support, lj.ThreePointBending(span=30), lj.Clamped(),
               lj.FourPointBending(span=30, load_span=10), lj.SimplySupported(), lj.PointLoad(at=10, force=(0, -1)),
               problem, result, case, plan(problem), CljmOptions(), LayersOptions(), FeaOptions(), ClassicOptions(),
               SequentialOptions(), fitted, measured, measured.tests[0], *result.profiles]
    for obj in objects:
        text = repr(obj)
        assert len(text) <= 2 * REPR_LIMIT and text.count("\n") <= 3, (type(obj).__name__, len(text))
        assert "array(" not in text and "[[" not in text, type(obj).__name__
    profile = repr(result.profiles[-1])
    assert profile.startswith("Profile(s = 10 mm, step") and "load factor 1," in profile and "max |τ|" in profile
    assert "E = 300 MPa" in repr(problem) and "10 sheets" in repr(result) and "4 N" in repr(result)
    fit_text = repr(fitted)
    assert fit_text.startswith("FitResult('finite-n (layers = 10), small geometry': youngs_modulus = 29")
    assert "MPa, friction = 0.5" in fit_text and "; 12 points, RMS " in fit_text and "adequate" in fit_text
    assert repr(measured) == "Measured('<arrays>', 1 tests, 12 points, 0 notes)"


@pytest.mark.parametrize("friction, noted", [(3.0, True), (1.5, False)])
def test_friction_above_1_5_is_a_caveat_of_layerjam_run_not_an_error(tmp_path, capsys, friction, noted):
    import json

    from layerjam.cli import main

    case = tmp_path / "case.toml"
    case.write_text(f'[beam]\nlength = "40 mm"\nwidth = "20 mm"\nheight = "5 mm"\nlayers = 10\n'
                    f'youngs_modulus = "300 MPa"\nfriction = {friction}\n[load]\npressure = "100 kPa"\n'
                    'tip_force = ["0 N", "-2 N"]\n[solver]\nmodel = "cljm"\ngeometry = "small"\n')
    assert main(["run", str(case), "--out", str(tmp_path / "out"), "--no-figures"]) == 0
    printed = capsys.readouterr().out
    flags = json.loads((tmp_path / "out" / "summary.json").read_text())["flags"]
    words = "implausible for sheets in a vacuum bag"
    assert (f"note: beam.friction = {friction:g} is {words}" in printed) is noted
    assert any(words in f and "0.2–0.6 for PET" in f for f in flags) is noted
