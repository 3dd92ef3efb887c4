"""The command line: run a case file, outputs, bad values, demo."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import FEA_CASE

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def layerjam(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "layerjam.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def test_run_writes_curve_profiles_summary_and_figures(tmp_path):
    out = tmp_path / "res"
    proc = layerjam("run", EXAMPLES / "experiment.toml", "--out", out)
    assert proc.returncode == 0, proc.stderr
    with (out / "curve.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert {"step", "load_factor", "tip_dx_mm", "tip_dy_mm"} <= set(rows[0])
    assert float(rows[-1]["load_factor"]) == 1.0 and float(rows[-1]["tip_dy_mm"]) < 0
    with (out / "profiles.csv").open() as f:
        profiles = list(csv.DictReader(f))
    assert {"step", "s_mm", "load_factor", "y_mm", "tau_MPa", "sigma_MPa"} <= set(profiles[0])
    assert {(p["s_mm"], p["load_factor"]) for p in profiles} == {(s, a) for s in ("1", "10", "30")
                                                                    for a in ("0.5", "1")}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["q_slip_N"] == pytest.approx(2.2)
    assert summary["q_max_N"] == pytest.approx(3.1379, abs=1e-4)
    assert summary["inputs"]["load"]["pressure_MPa"] == pytest.approx(0.06)
    assert summary["inputs"]["beam"]["youngs_modulus_MPa"] == pytest.approx(755)
    for name in ("curve", "shapes", "states", "profiles_tau", "profiles_sigma"):
        assert (out / f"{name}.png").stat().st_size > 1000
    assert not list(tmp_path.glob(".res.*"))  # no temporary folders left behind


CASE = FEA_CASE


@pytest.mark.parametrize("old, new, key", [
    ("layers = 10", "layers = 1", "beam.layers"),
    ('length = "40 mm"', 'length = "-40 mm"', "beam.length"),
    ('length = "40 mm"', 'length = "5 kg"', "beam.length"),
    ("friction = 0.5", "friction = 0.5\nfrction = 0.4", "beam.frction"),
])
def test_bad_values_give_one_line_error_naming_the_key(tmp_path, old, new, key):
    case = tmp_path / "bad.toml"
    case.write_text(CASE.replace(old, new))
    out = tmp_path / "out"
    proc = layerjam("run", case, "--out", out)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in proc.stderr
    assert not out.exists()


def test_failed_run_leaves_earlier_results_untouched(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    out = tmp_path / "out"
    assert layerjam("run", case, "--out", out, "--no-figures").returncode == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    case.write_text(CASE.replace("layers = 10", "layers = 1"))
    assert layerjam("run", case, "--out", out).returncode == 2
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_unknown_solver_key_names_the_model_it_belongs_to(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(CASE + '[solver]\nmodel = "cljm"\ninertai = "paper"\n')
    proc = layerjam("run", case, "--out", tmp_path / "o")
    assert proc.returncode == 2 and "solver.inertai" in proc.stderr and "inertia" in proc.stderr


def test_options_lists_every_model_option():
    proc = layerjam("options", "cljm")
    assert proc.returncode == 0
    for key in ("inertia", "geometry", "sections", "slip_step", "step_factor", "initial_step"):
        assert key in proc.stdout


@pytest.mark.parametrize("case", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_every_example_case_file_is_valid(case):
    from layerjam import models
    from layerjam.config import load_case

    parsed = load_case(case)
    assert parsed.problem.beam.layers >= 2 and parsed.model.name in models.names()


def test_result_draws_and_saves_itself(tmp_path):
    import layerjam as lj

    result = lj.solve(lj.paper_fea(10, 4.0, stations=(10.0,), profile_load_factors=(1.0,)))
    for ax in (result.plot_curve(), result.plot_shapes(), result.plot_state_map()):
        assert ax.has_data()
    assert result.plot_profiles("sigma").axes
    folder = result.save(tmp_path / "saved", figures=False)
    assert {"curve.csv", "profiles.csv", "fields.csv", "summary.json"} <= {p.name for p in folder.iterdir()}
