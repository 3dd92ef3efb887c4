"""Right by default: the finite-n formulation is the default, compare works without --models, run says the
regime reached and which model to use where the chosen one is poor, a stopped solver leaves a partial curve."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from layerjam.cli import main
from layerjam.cljm import CljmOptions
from layerjam.errors import InputError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FINGER = """
[beam]
length = "80 mm"
width = "15 mm"
height = "3 mm"          # 15 sheets of 0.2 mm PET
layers = 15
youngs_modulus = "4 GPa"
friction = 0.35
[load]
pressure = "70 kPa"
tip_force = ["0 N", "-1.2 N"]
"""


def finger(geometry="small"):
    beam = lj.Beam(length="80 mm", width="15 mm", height="3 mm", layers=15, youngs_modulus="4 GPa", friction=0.35)
    return lj.Problem(beam=beam, pressure="70 kPa", loads=lj.Loads(tip_force=("0 N", "-1.2 N")))


def test_default_formulation_is_finite_n_and_old_spellings_map():
    assert CljmOptions().formulation == "finite_n" and CljmOptions().discrete_layers
    assert CljmOptions(formulation="consistent").formulation == "continuum"
    assert CljmOptions(formulation="consistent", discrete_layers=True).formulation == "finite_n"
    assert CljmOptions(discrete_layers=False).formulation == "continuum"
    assert CljmOptions(formulation="paper").label == "paper CLJM"
    with pytest.raises(InputError, match="solver.discrete_layers"):
        CljmOptions(formulation="paper", discrete_layers=True)


def test_default_model_on_the_finger_is_within_2_percent_of_layers():
    problem = finger()
    default = lj.solve(problem, "cljm", CljmOptions(geometry="small"))
    stack = lj.solve(problem, "layers", {"geometry": "small"})
    assert default.deflection_at(force=1.2) == pytest.approx(stack.deflection_at(force=1.2), rel=0.02)
    # the paper's CLJM, no longer the default, is the 23-times-too-stiff answer of the issue
    paper = lj.solve(problem, "cljm", CljmOptions(geometry="small", formulation="paper"))
    assert paper.deflection_at(force=1.2) < 0.1 * stack.deflection_at(force=1.2)


def test_compare_without_models_on_a_large_geometry_case(tmp_path, capsys):
    case = tmp_path / "finger.toml"
    case.write_text(FINGER + '[solver]\ngeometry = "large"\n')
    assert main(["compare", str(case), "--out", str(tmp_path / "cmp"), "--no-figures"]) == 0
    table = (tmp_path / "cmp" / "comparison.txt").read_text()
    head, rows = table.splitlines()[0], table.splitlines()[2:6]
    assert "auto: finite-n (layers = 15)" in head and "paper CLJM" in head and "regime" in head
    # the most trusted model that solved it
    assert "differences relative to layer-wise, large, curvature contact" in table
    assert any("half slipping" in r for r in rows) and any("full jamming" in r for r in rows)
    # trusted: all five in full jamming; past first slip in large geometry the default row, finite-n and layers with
    # the curvature law (docs/VALIDATION.md, "Large deflections"), not the continuum or the paper's CLJM
    expected = {"full jamming": 5, "half slipping": 3, "full slipping": 3}
    assert all(r.count("✓") == expected[next(k for k in expected if k in r)] for r in rows)


def test_compare_without_models_skips_a_model_that_cannot_solve_the_case(tmp_path, capsys):
    case = tmp_path / "unpressed_arc.toml"  # layers: no large geometry at p = 0, no small geometry on an arc
    case.write_text((EXAMPLES / "gripper_arc.toml").read_text().replace('"80 kPa"', '"0 kPa"'))
    assert main(["compare", str(case), "--out", str(tmp_path / "cmp"), "--no-figures"]) == 0
    printed = capsys.readouterr().out
    assert "note: layers skipped: model 'layers' does not support geometry = 'large' with load.pressure = 0" in printed
    table = (tmp_path / "cmp" / "comparison.txt").read_text()
    assert "differences relative to auto: finite-n (layers = 12)" in table and "note: layers skipped" in table
    # asked for explicitly, a model that cannot solve the case is an error (exit code 2)
    assert main(["compare", str(case), "--models", "cljm,layers", "--out",
                 str(tmp_path / "cmp3"), "--no-figures"]) == 2


def test_compare_reference_and_tabulated_loads_are_solved_steps(tmp_path, capsys):
    case = tmp_path / "finger.toml"
    case.write_text(FINGER)
    assert main(["compare", str(case), "--models", "cljm,layers", "--reference", "cljm", "--out",
                 str(tmp_path / "cmp"), "--no-figures"]) == 0
    table = (tmp_path / "cmp" / "comparison.txt").read_text()
    assert "differences relative to finite-n (layers = 15), curvature contact" in table
    curve = (tmp_path / "cmp" / "layer-wise-large-curvature-contact_curve.csv").read_text().splitlines()
    loads = {round(float(line.split(",")[2]), 9) for line in curve[1:]}
    assert {0.3, 0.6, 0.9, 1.2} <= loads  # 1/4, 1/2, 3/4 and all of 1.2 N are solved steps
    with pytest.raises(InputError, match="--reference"):
        from layerjam.compare import reference_of
        reference_of([lj.solve(finger(), "cljm")], "nope")


def test_run_prints_regime_and_advice_and_steps_agree_with_summary(tmp_path, capsys):
    assert main(["run", str(EXAMPLES / "experiment.toml"), "--out", str(tmp_path / "paper"), "--no-figures"]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((tmp_path / "paper" / "summary.json").read_text())
    assert "regime reached: full slipping" in printed
    assert "NOT trusted" in printed and "model cljm (paper CLJM)" in printed
    assert 'use model = "cljm" with its default options (finite-n (layers = 20), curvature contact)' in printed
    assert f"{summary['steps']} solved steps" in printed and summary["partial"] is False
    case = tmp_path / "finger.toml"
    case.write_text(FINGER)
    assert main(["run", str(case), "--out", str(tmp_path / "default"), "--no-figures"]) == 0
    printed = capsys.readouterr().out
    assert "regime reached: " in printed and "; trusted by docs/VALIDATION.md" in printed and "use model" not in printed


def test_a_stopped_solver_writes_the_partial_curve(tmp_path, capsys):
    case = tmp_path / "finger.toml"
    case.write_text(FINGER + '[solver]\nmax_steps = 12\n')
    assert main(["run", str(case), "--out", str(tmp_path / "res")]) == 3
    assert "solver.max_steps" in capsys.readouterr().err
    summary = json.loads((tmp_path / "res" / "summary.json").read_text())
    assert summary["partial"] is True and any(f.startswith("partial:") for f in summary["flags"])
    rows = (tmp_path / "res" / "curve.csv").read_text().splitlines()
    assert len(rows) - 1 == summary["steps"] >= 2 and 0 < summary["final"]["load_factor"] < 1


def test_gitignore_matches_the_folders_the_readme_writes():
    root = Path(__file__).resolve().parents[1]
    ignored = (root / ".gitignore").read_text().split()
    readme = (root / "README.md").read_text()
    assert "/layerjam-demo/" in ignored and "layerjam demo" in readme
    folders = set(re.findall(r"--out (\w[\w-]*)/", readme)) - {"docs"}  # docs/: the validation report, committed
    assert {"results", "cmp"} <= folders
    for folder in folders:
        assert f"/{folder}/" in ignored, folder


def test_deflection_at_solves_again_once_or_not_at_all():
    result = lj.solve(lj.paper_fea(10, 4.0), "cljm", CljmOptions(geometry="small"))
    assert not np.any(np.abs(result.load - 3.21) < 1e-9)
    with pytest.raises(ValueError, match="no solved step lands"):
        result.deflection_at(force=3.21, resolve=False)
    again = result.resolved_at(3.21 / 4.0)
    assert result.deflection_at(force=3.21) == again.deflection_at(force=3.21, resolve=False)
