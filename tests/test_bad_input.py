"""A corpus of bad inputs: each gives one specific one-line message naming the key, through the API
(case files and the dataclasses) and through the command line (exit code 2, nothing written)."""

import copy
import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import FEA_CASE
from layerjam import models
from layerjam.cli import main
from layerjam.cljm import CljmOptions
from layerjam.config import parse_case
from layerjam.errors import InputError
from layerjam.problem import Beam, Cantilever, Loads, Problem
from test_fuzz_config import to_toml

BASE = {
    "beam": {"length": "40 mm", "width": "20 mm", "height": "5 mm", "layers": 10, "youngs_modulus": "300 MPa",
             "friction": 0.5},
    "load": {"pressure": "0.1 MPa", "tip_force": ["0 N", "-3 N"]},
    "solver": {"model": "cljm", "geometry": "small", "sections": 41},
    "output": {"stations": ["1 mm", "10 mm"], "load_factors": [0.5, 1.0], "figures": False},
}
DROP = object()


def edited(**edits) -> str:
    """The TOML text of BASE with `table__key=value` edits (DROP removes the key, `table=DROP` the table)."""
    data = copy.deepcopy(BASE)
    for name, value in edits.items():
        table, _, key = name.partition("__")
        if not key:
            data.pop(table) if value is DROP else data.__setitem__(table, value)
        elif value is DROP:
            data[table].pop(key)
        else:
            data[table][key] = value
    return to_toml(data)


def other_models_key() -> tuple[str, str] | None:
    """(key, model) of an option that another registered model has and the CLJM has not."""
    own = {f.name for f in dataclasses.fields(CljmOptions)}
    for name in models.names():
        try:
            fields = dataclasses.fields(models.get(name).options_type)
        except InputError:  # that model is not installed
            continue
        for f in fields:
            if f.name not in own:
                return f.name, name
    return None


PLAIN = FEA_CASE

CORPUS = [  # (case text, key named in the message, fragment of the reason)
    (edited(beam__layers=1), "beam.layers", "integer ≥ 2, got 1"),
    (edited(beam__layers=0), "beam.layers", "integer ≥ 2"),
    (edited(beam__layers=-3), "beam.layers", "integer ≥ 2"),
    (edited(beam__layers=2.5), "beam.layers", "integer ≥ 2, got 2.5"),
    (edited(beam__layers="10"), "beam.layers", "integer"),
    (edited(beam__layers=True), "beam.layers", "integer"),
    (edited(beam__length="-40 mm"), "beam.length", "> 0"),
    (edited(beam__length="0 mm"), "beam.length", "> 0"),
    (edited(beam__length="5 kg"), "beam.length", "must be a length"),
    (edited(beam__length="nan mm"), "beam.length", "finite"),
    (edited(beam__length="inf mm"), "beam.length", "finite"),
    (edited(beam__length=math.nan), "beam.length", "finite"),
    (edited(beam__length=math.inf), "beam.length", "finite"),
    (edited(beam__length=1e400), "beam.length", "finite"),
    (edited(beam__length="forty mm"), "beam.length", "quantity such as"),
    (edited(beam__length="40 zorks"), "beam.length", "unknown unit"),
    (edited(beam__length="10**10**10 mm"), "beam.length", "quantity such as"),
    (edited(beam__width=[20]), "beam.width", "quantity"),
    (edited(beam__width="0 mm"), "beam.width", "> 0"),
    (edited(beam__height="-5 mm"), "beam.height", "> 0"),
    (edited(beam__height="5 N"), "beam.height", "must be a length"),
    (edited(beam__youngs_modulus="300 mm"), "beam.youngs_modulus", "must be a pressure"),
    (edited(beam__youngs_modulus="0 MPa"), "beam.youngs_modulus", "> 0"),
    (edited(beam__youngs_modulus=-300), "beam.youngs_modulus", "> 0"),
    (edited(beam__friction=-0.5), "beam.friction", "≥ 0"),
    (edited(beam__friction="0.5"), "beam.friction", "finite number"),
    (edited(beam__friction=math.nan), "beam.friction", "finite number"),
    (edited(beam__friction=math.inf), "beam.friction", "finite number"),
    (edited(beam__arc_radius="1 mm"), "beam.arc_radius", "half the height"),
    (edited(beam__arc_radius="0 mm"), "beam.arc_radius", "half the height"),
    (edited(beam__arc_radius="50 N"), "beam.arc_radius", "must be a length"),
    (edited(beam__initial_angle=5), "beam.initial_angle", "must be a table"),
    (edited(beam__initial_angle={"s": [0, 40], "angle": [0]}), "beam.initial_angle", "as many angles"),
    (edited(beam__initial_angle={"s": ["0 mm", "20 mm"], "angle": ["0 deg", "1 deg"]}), "beam.initial_angle.s",
     "cover 0 … 40 mm"),
    (edited(beam__initial_angle={"s": [0, 40], "angle": ["0 mm", "1 mm"]}), "beam.initial_angle.angle[0]",
     "must be an angle"),
    (edited(beam__initial_angle={"s": [0, 40], "angle": [0, 1], "x": 1}), "beam.initial_angle.x", "not a key"),
    (edited(beam__initial_angle={"s": [0, 40]}), "beam.initial_angle.angle", "is missing"),
    (edited(beam__frction=0.4), "beam.frction", "did you mean 'friction'"),
    (edited(beam__length=DROP), "beam.length", "is missing"),
    (edited(beam__friction=DROP), "beam.friction", "is missing"),
    (edited(beam=DROP), "beam", "is missing"),
    (edited(load=DROP), "load", "is missing"),
    (edited(load__pressure=DROP), "load.pressure", "is missing"),
    (edited(load__pressure="-60 kPa"), "load.pressure", "≥ 0"),
    (edited(load__pressure="-0.001 kPa"), "load.pressure", "≥ 0"),
    (edited(load__pressure="60 kg"), "load.pressure", "must be a pressure"),
    (edited(load__pressure="nan kPa"), "load.pressure", "finite"),
    (edited(load__tip_force=["0 N"]), "load.tip_force", "two components"),
    (edited(load__tip_force="4 N"), "load.tip_force", "must be a list"),
    (edited(load__tip_force=["0 N", "-4 mm"]), "load.tip_force[1]", "must be a force"),
    (edited(load__tip_force=["0 N", "inf N"]), "load.tip_force[1]", "finite"),
    (edited(load__distributed=["0 N/mm", "1 N"]), "load.distributed[1]", "force per length"),
    (edited(load__tip_moment="1 N"), "load.tip_moment", "must be a moment"),
    (edited(load__path=[0]), "load.path", "at least two load factors"),
    (edited(load__path=[1, 0]), "load.path", "must start at load factor 0"),
    (edited(load__path=[0, 1, 1]), "load.path", "must not repeat"),
    (edited(load__path=[0, "1"]), "load.path[1]", "finite number"),
    (edited(load__path=[]), "load.path", "at least two load factors such as [0, 1], got []"),
    (edited(load__path=[0, math.nan]), "load.path[1]", "finite number"),
    (edited(load__path=[0, 1e400]), "load.path[1]", "finite number"),
    (edited(load__path="0, 1"), "load.path", "must be a list"),
    (edited(load__presure="1 MPa"), "load.presure", "did you mean 'pressure'"),
    (edited(output__stations=[]), "output.stations", "must not be an empty list"),
    (edited(output__load_factors=[]), "output.load_factors", "must not be an empty list"),
    (edited(output__stations=["50 mm"]), "output.stations[0]", "must lie on the beam"),
    (edited(output__stations=["-1 mm"]), "output.stations[0]", "must lie on the beam"),
    (edited(output__stations=["1 kg"]), "output.stations[0]", "must be a length"),
    (edited(output__load_factors=[2.0]), "output.load_factors[0]", "within the load path"),
    (edited(output__load_factors=DROP), "output.load_factors", "is missing"),
    (edited(output__figures="yes"), "output.figures", "true or false"),
    (edited(output__figure=True), "output.figure", "did you mean 'figures'"),
    (edited(solver__model="cljmm"), "solver.model", "did you mean 'cljm'"),
    (edited(solver__model=3), "solver.model", "model name"),
    (edited(solver__sections=2), "solver.sections", "≥ 3"),
    (edited(solver__sections=300000), "solver.sections", "≤ 200001"),
    (edited(solver__sections=10.5), "solver.sections", "must be an integer"),
    (edited(solver__initial_step=0), "solver.initial_step", "> 0"),
    (edited(solver__initial_step=2), "solver.initial_step", "≤ 1"),
    (edited(solver__step_factor=1), "solver.step_factor", "> 1"),
    (edited(solver__max_step=-0.1), "solver.max_step", "> 0"),
    (edited(solver__min_step=0.1), "solver.min_step", "must not exceed solver.max_step"),
    (edited(solver__max_steps=0), "solver.max_steps", "≥ 1"),
    (edited(solver__geometry="huge"), "solver.geometry", "must be one of"),
    (edited(solver__inertia=1), "solver.inertia", "must be one of"),
    (edited(solver__slip_step=math.nan), "solver.slip_step", "finite number"),
    (edited(solver__inertai="paper"), "solver.inertai", "did you mean 'inertia'"),
    (edited(bean={"length": 1}), "bean", "did you mean 'beam'"),
    (edited(solver=5), "solver", "must be a table"),
    (PLAIN.replace('"40 mm"', '"40 mm'), "case file", "not valid TOML"),
    (PLAIN + '[beam]\nlength = "1 mm"\n', "case file", "not valid TOML"),
    (PLAIN.replace("[beam]", "[beam"), "case file", "not valid TOML"),
    (PLAIN.replace("layers = 10", "layers = 10 10"), "case file", "not valid TOML"),
    ("", "beam", "is missing"),
    ("a = " + "[" * 3000 + "]" * 3000, "case file", "too deeply"),
]


IDS = [f"{i}-{key}" for i, (_, key, _) in enumerate(CORPUS)]


def check_message(message: str, key: str, fragment: str) -> None:
    assert "\n" not in message and "Traceback" not in message, message
    assert key in message and fragment in message, message


def test_the_corpus_is_large_and_its_base_is_valid():
    assert len(CORPUS) >= 60
    parse_case(edited())
    parse_case(PLAIN)


@pytest.mark.parametrize("text, key, fragment", CORPUS, ids=IDS)
def test_case_file_gives_its_message(text, key, fragment):
    with pytest.raises(InputError) as info:
        parse_case(text)
    check_message(str(info.value), key, fragment)


def test_a_key_of_another_model_names_that_model():
    found = other_models_key()
    if found is None:
        pytest.skip("no other model with options of its own is installed")
    key, owner = found
    with pytest.raises(InputError) as info:
        parse_case(edited(**{f"solver__{key}": 1}))
    check_message(str(info.value), f"solver.{key}", f"is an option of model '{owner}', not of 'cljm'")


def run_cli(capsys, *args) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize("text, key, fragment", CORPUS, ids=IDS)
def test_cli_prints_one_line_exits_2_and_writes_nothing(tmp_path, capsys, text, key, fragment):
    case = tmp_path / "case.toml"
    case.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    code, stdout, stderr = run_cli(capsys, "run", case, "--out", out)
    assert code == 2 and stdout == ""
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    check_message(lines[0], key, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


@pytest.mark.parametrize("index", [0, 8, 40, 85])
def test_cli_subprocess(tmp_path, index):
    text, key, fragment = CORPUS[index]
    case = tmp_path / "case.toml"
    case.write_text(text, encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "layerjam.cli", "run", str(case), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("layerjam: error: "), proc.stderr
    check_message(lines[0], key, fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.toml"]


def test_cli_usage_and_paths(tmp_path, capsys):
    case = tmp_path / "case.toml"
    case.write_text(edited(), encoding="utf-8")
    a_file = tmp_path / "a_file"
    a_file.write_text("keep me")
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("keep me too")
    cases = [
        (("run", case), "--out", "Missing option"),
        (("run", case, "--out", tmp_path / "o", "--colour"), "--colour", "No such option"),
        (("run", tmp_path / "none.toml", "--out", tmp_path / "o"), "case file", "does not exist"),
        (("run", tmp_path, "--out", tmp_path / "o"), "", "is a directory"),
        (("run", case, "--out", a_file), "", "a_file"),
        (("run", case, "--out", foreign), "output folder", "not layerjam results"),
        (("compare", case, "--models", "cljm,,cljm", "--out", tmp_path / "o"), "--models", "must list models"),
        (("compare", case, "--models", "cljm:huge", "--out", tmp_path / "o"), "--models", "variant 'huge'"),
        (("compare", case, "--models", "cljm:sections=1", "--out", tmp_path / "o"), "sections", "≥ 3"),
        (("compare", case, "--models", "nope", "--out", tmp_path / "o"), "solver.model", "must be one of"),
        (("options", "nope"), "solver.model", "must be one of"),
        (("frobnicate",), "frobnicate", "No such command"),
    ]
    for args, key, fragment in cases:
        code, _, stderr = run_cli(capsys, *args)
        lines = stderr.strip().splitlines()
        assert code == 2 and len(lines) == 1, (args, stderr)
        check_message(lines[0], key, fragment)
    assert a_file.read_text() == "keep me" and [p.name for p in foreign.iterdir()] == ["thesis.tex"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "case.toml", "foreign"]


def test_cli_refuses_to_replace_the_current_folder(tmp_path, capsys, monkeypatch):
    case = tmp_path / "case.toml"
    case.write_text(edited(), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    code, _, stderr = run_cli(capsys, "run", "case.toml", "--out", ".")
    assert code == 2 and "current folder" in stderr and case.exists()


BEAM = dict(length=40.0, width=20.0, height=5.0, layers=10, youngs_modulus=300.0, friction=0.5)
GOOD_BEAM = Beam(**BEAM)

API = [  # (constructor, keyword arguments, key, fragment)
    (Beam, {**BEAM, "layers": 1}, "beam.layers", "must be an integer ≥ 2, got 1"),
    (Beam, {**BEAM, "layers": 10.0}, "beam.layers", "integer"),
    (Beam, {**BEAM, "layers": True}, "beam.layers", "integer"),
    (Beam, {**BEAM, "length": -1.0}, "beam.length", "> 0 (mm), got -1.0"),
    (Beam, {**BEAM, "length": math.nan}, "beam.length", "finite"),
    (Beam, {**BEAM, "width": math.inf}, "beam.width", "finite"),
    (Beam, {**BEAM, "height": 0}, "beam.height", "> 0"),
    (Beam, {**BEAM, "height": "5 N"}, "beam.height", "must be a length"),
    (Beam, {**BEAM, "youngs_modulus": 10**400}, "beam.youngs_modulus", "finite"),
    (Beam, {**BEAM, "friction": -0.1}, "beam.friction", "≥ 0"),
    (Beam, {**BEAM, "friction": None}, "beam.friction", "finite number"),
    (Beam, {**BEAM, "arc_radius": 2.0}, "beam.arc_radius", "half the height"),
    (Beam, {**BEAM, "arc_radius": math.nan}, "beam.arc_radius", "finite"),
    (Beam, {**BEAM, "initial_angle": 0.1}, "beam.initial_angle", "function"),
    (Beam, {**BEAM, "arc_radius": 50.0, "initial_angle": np.sin}, "beam.initial_angle", "together"),
    (Loads, {"tip_force": 5}, "load.tip_force", "two components"),
    (Loads, {"tip_force": (1, 2, 3)}, "load.tip_force", "two components"),
    (Loads, {"tip_force": "ab"}, "load.tip_force", "two components"),
    (Loads, {"tip_force": (0, math.nan)}, "load.tip_force[1]", "finite"),
    (Loads, {"distributed": 1.0}, "load.distributed", "two components"),
    (Loads, {"distributed": (0, "one")}, "load.distributed[1]", "quantity"),
    (Loads, {"tip_moment": math.inf}, "load.tip_moment", "finite"),
    (Problem, {"beam": GOOD_BEAM, "pressure": -1e-12}, "load.pressure", "≥ 0"),
    (Problem, {"beam": GOOD_BEAM, "pressure": -0.1}, "load.pressure", "≥ 0"),
    (Problem, {"beam": "beam", "pressure": 0.1}, "beam", "layerjam.Beam"),
    (Problem, {"beam": GOOD_BEAM, "pressure": 0.1, "loads": (0, -1)}, "loads", "layerjam.Loads"),
    (Problem, {"beam": GOOD_BEAM, "pressure": 0.1, "support": "clamped"}, "support", "Cantilever"),
    (Problem, {"beam": GOOD_BEAM, "pressure": 0.1, "path": 1.0}, "load.path", "list of numbers"),
    (Problem, {"beam": GOOD_BEAM, "pressure": 0.1, "path": (0,)}, "load.path", "at least two"),
    (Problem, {"beam": GOOD_BEAM, "pressure": 0.1, "path": (0.5, 1)}, "load.path", "start at load factor 0"),
    (Problem, {"beam": GOOD_BEAM, "pressure": 0.1, "stations": (41.0,)}, "output.stations[0]", "on the beam"),
    (Problem, {"beam": GOOD_BEAM, "pressure": 0.1, "profile_load_factors": (1.5,)}, "output.load_factors[0]",
     "within the load path"),
    (CljmOptions, {"sections": 2}, "solver.sections", "≥ 3"),
    (CljmOptions, {"sections": np.int64(2)}, "solver.sections", "≥ 3"),
    (CljmOptions, {"inertia": np.array(["paper", "blocks"])}, "solver.inertia", "must be one of"),
    (CljmOptions, {"inertia": ["paper"]}, "solver.inertia", "must be one of"),
    (CljmOptions, {"max_step": 10**400}, "solver.max_step", "finite number"),
    (CljmOptions, {"max_iterations": 0}, "solver.max_iterations", "≥ 1"),
]


@pytest.mark.parametrize("make, kwargs, key, fragment", API)
def test_dataclasses_give_their_message(make, kwargs, key, fragment):
    with pytest.raises(InputError) as info:
        make(**kwargs)
    check_message(str(info.value), key, fragment)


def test_dataclasses_accept_numpy_numbers():
    beam = Beam(np.float32(40), np.float64(20), 5, np.int64(10), 300, np.float32(0.5))
    assert beam.layers == 10 and isinstance(beam.layers, int) and beam.length == 40.0
    assert CljmOptions(sections=np.int64(41)).sections == 41
    assert Problem(beam=beam, pressure=np.float32(0.1), support=Cantilever()).pressure == pytest.approx(0.1)
