"""layerjam fit: recovery of known parameters across models, identifiability, hysteresis, files, bad data."""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

import layerjam as lj
from layerjam.cli import main
from layerjam.cljm import CljmOptions
from layerjam.design.data import from_arrays, read_csv
from layerjam.design.fitting import fit

FINITE_N_SMALL = "cljm:finite_n+geometry=small"
TRUTH = dict(youngs_modulus=300.0, friction=0.5)
BEAM = lj.Beam(length=40, width=20, height=5, layers=10, **TRUTH)  # the paper's FEA case, n = 10


def synthetic(model: str, branches, path=(0.0, 1.0), noise=0.01, seed=1):
    """Deflections (mm) of the true beam by `model` at the loads (N) of each branch of `path` (`branches`: one
    array of loads per monotonic segment of the path, in recorded order; the path is in load factors of the
    largest load), with `noise` relative Gaussian noise (the 95 % intervals covered the truth in 19 of 20
    seeds)."""
    branches = [np.asarray(b, dtype=float) for b in ([branches] if np.ndim(branches[0]) == 0 else branches)]
    loads = np.concatenate(branches)
    top = float(np.max(np.abs(loads)))
    problem = lj.Problem(beam=BEAM, pressure=0.1, loads=lj.Loads(tip_force=(0, -top)), path=path,
                         profile_load_factors=tuple(np.unique(loads / top)))
    if model == "layers":
        result = lj.solve(problem, "layers", {"geometry": "small"})
    else:
        result = lj.solve(problem, "cljm", CljmOptions(formulation="finite_n", geometry="small"))
    lf, d = result.load_factor, result.tip_deflection
    out = []
    for (i, j), b in zip(result.branches(), branches, strict=True):
        for a in b / top:
            hits = np.flatnonzero(np.abs(lf[i:j + 1] - a) < 1e-12)
            out.append(d[i + hits[0]])
    rng = np.random.default_rng(seed)
    return np.array(out) * (1 + noise * rng.standard_normal(loads.size))


def start_problem():
    beam = dataclasses.replace(BEAM, youngs_modulus=400.0, friction=0.7)
    return lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0, -4)))


def check_recovered(result):
    for name, truth in TRUTH.items():
        p = result.parameters[name]
        assert p["identifiable"], p
        assert p["value"] == pytest.approx(truth, rel=0.02), (name, p)
        lo, hi = p["ci95"]
        assert lo <= truth <= hi, (name, p)


def test_layers_data_fitted_with_finite_n_continuum():
    loads = np.linspace(0.2, 4.6, 23)  # through first slip (3.33 N) into half slipping
    result = fit(start_problem(), from_arrays(loads, synthetic("layers", loads)), model=FINITE_N_SMALL)
    check_recovered(result)
    assert result.rms < 0.05 and result.evaluations > 5
    assert abs(result.correlation[0, 1]) <= 1


def test_the_drawn_curves_are_the_fitted_and_the_start_models():
    """fit() leaves the figures' curves to their first use: they are then the model at the fitted values (through
    the data's points: measured + residual) and at the case's values, each drawn at DRAWN levels more."""
    from layerjam.design.fitting import DRAWN

    loads = np.linspace(0.2, 4.6, 23)
    result = fit(start_problem(), from_arrays(loads, synthetic("cljm", loads)), model=FINITE_N_SMALL)
    assert result.drawn == {}
    (load, deflection), = result.curves
    assert load.size > DRAWN and result.drawn["fitted"] is result.curves
    model = result.measured.tests[0].deflection + result.residuals
    np.testing.assert_allclose(np.interp(loads, load, deflection), model, rtol=1e-9)
    (load0, deflection0), = result.start_curves
    start = lj.solve(dataclasses.replace(start_problem(), loads=lj.Loads(tip_force=(0, -4.6))), "cljm",
                     CljmOptions(formulation="finite_n", geometry="small"))
    np.testing.assert_allclose(np.interp(2.0, load0, deflection0), start.deflection_at(2.0 / 4.6), rtol=1e-9)


def test_finite_n_continuum_data_fitted_with_layers():
    loads = np.linspace(0.25, 4.5, 18)
    result = fit(start_problem(), from_arrays(loads, synthetic("cljm", loads, seed=3)), model="layers:geometry=small")
    check_recovered(result)


def test_load_unload_data_fit_the_hysteresis():
    up, down = np.linspace(0.3, 4.5, 15), np.linspace(4.2, 0.3, 14)
    loads = np.concatenate((up, down))
    d = synthetic("cljm", [up, down], path=(0.0, 1.0, 0.0), seed=11)
    assert d[-1] > 0.05  # a residual deflection after unloading: the data hold a hysteresis
    result = fit(start_problem(), from_arrays(loads, d), model=FINITE_N_SMALL)
    check_recovered(result)


def test_pre_slip_curve_reports_friction_not_identifiable():
    loads = np.linspace(0.2, 3.0, 15)  # first slip is at 3.33 N
    result = fit(start_problem(), from_arrays(loads, synthetic("layers", loads)), model=FINITE_N_SMALL)
    mu, e = result.parameters["friction"], result.parameters["youngs_modulus"]
    assert mu["identifiable"] is False and mu["ci95"] is None and mu["stderr"] is None
    assert "do not depend" in mu["note"]
    assert e["identifiable"] and e["value"] == pytest.approx(300, rel=0.02)


CASE = """
[beam]
length = "40 mm"
width = "20 mm"
height = "5 mm"
layers = 10
youngs_modulus = "400 MPa"
friction = 0.7
[load]
pressure = "0.1 MPa"
tip_force = ["0 N", "-4 N"]
[solver]
geometry = "small"
"""


def test_cli_fit_writes_files_handles_units_and_signs_and_fitted_case_runs(tmp_path):
    loads = np.linspace(0.2, 4.6, 23)
    d = synthetic("layers", loads)
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    data = tmp_path / "m.csv"  # kN and cm, deflection y-up (negative)
    rows = "".join(f"{float(f) / 1000!r},{float(-x) / 10!r}\n" for f, x in zip(loads, d, strict=True))
    data.write_text("Load [kN],Displacement (cm)\n" + rows)
    out = tmp_path / "fit"
    proc = subprocess.run([sys.executable, "-m", "layerjam.cli", "fit", case, data, "--params",
                           "youngs_modulus,friction", "--out", out, "--bounds", "friction=0.1:1.5"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "model finite-n (layers = 10), small geometry (model = \"auto\"" in proc.stdout
    assert "geometry" not in proc.stderr
    assert "\nadequate: RMS residual" in proc.stdout
    report = json.loads((out / "fit.json").read_text())
    assert report["model"].startswith("finite-n (layers = 10), small geometry")
    e = report["parameters"]["youngs_modulus"]
    assert e["unit"] == "MPa" and e["start"] == 400 and e["identifiable"] is True
    assert e["value"] == pytest.approx(300, rel=0.02) and e["ci95"][0] <= 300 <= e["ci95"][1]
    assert report["parameters"]["friction"]["bounds"] == [0.1, 1.5]
    assert report["rms_mm"] < 0.05 and report["evaluations"] > 0 and report["time_s"] > 0
    assert any("deflection negated" in n for n in report["notes"])
    for png in ("fit.png", "residuals.png"):
        assert (out / png).stat().st_size > 1000
    run = subprocess.run([sys.executable, "-m", "layerjam.cli", "run", out / "fitted.toml", "--out",
                          tmp_path / "run", "--no-figures"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["inputs"]["beam"]["youngs_modulus_MPa"] == pytest.approx(e["value"], rel=1e-12)
    assert summary["inputs"]["options"]["discrete_layers"] is True


def test_header_units_and_test_column(tmp_path):
    data = tmp_path / "m.csv"
    data.write_text("specimen,force (N),deflection [mm]\nA,0,0\nA,1,0.5\nB,-0.5,-0.2\nB,-1,-0.45\n")
    m = read_csv(data)
    assert [t.name for t in m.tests] == ["A", "B"]
    assert list(m.tests[1].force) == [0.5, 1.0] and list(m.tests[1].deflection) == [0.2, 0.45]
    assert any("force negated" in n for n in m.notes)


BAD = {
    "missing": ("force [N],deflection [mm]\n1,0.5\n2,\n3,1.5\n", "row 3, column 'deflection [mm]'"),
    "non-numeric": ("force [N],deflection [mm]\n1,0.5\n2,abc\n3,1.5\n", "row 3, column 'deflection [mm]'"),
    "nan": ("force [N],deflection [mm]\n1,0.5\nnan,1\n3,1.5\n", "row 3, column 'force [N]'"),
    "too few points": ("force [N],deflection [mm]\n1,0.5\n2,1\n", "fitting 2 parameters needs at least 3"),
    "no column": ("F,w\n1,0.5\n2,1\n3,1.5\n", "has no force column"),
    "not a force": ("force [mm],deflection [mm]\n1,0.5\n2,1\n3,1.5\n", "must be a force"),
    "never leaves zero": ("force [N],deflection [mm]\n0,0\n0,0\n0,0\n", "never leaves zero"),
}


@pytest.mark.parametrize("kind", list(BAD))
def test_bad_data_one_line_exit_2(tmp_path, capsys, kind):
    text, expected = BAD[kind]
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    data = tmp_path / "m.csv"
    data.write_text(text)
    code = main(["fit", str(case), str(data), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("layerjam: error:"), err
    assert expected in err, err
    assert not (tmp_path / "out").exists()


def test_a_three_point_bending_test_is_fitted_and_its_case_written(tmp_path):
    """Bending tests are what users measure: a three-point curve made by `layers` (with overhangs, past first
    slip) is fitted with the finite-n continuum model, and fitted.toml keeps the support and runs."""
    from layerjam.config import load_case

    beam = lj.Beam(length=120.0, width=20.0, height=2.0, layers=10, youngs_modulus=1700.0, friction=0.5)
    truth = lj.Problem(beam=beam, pressure=0.06, loads=lj.Loads(force=-3.0), support=lj.ThreePointBending(span=120.0),
                       profile_load_factors=tuple(np.linspace(0.1, 1.0, 10)))
    made = lj.solve(truth, "layers")
    steps = [made.step_at(a) for a in truth.profile_load_factors]
    start = lj.Problem(beam=dataclasses.replace(beam, youngs_modulus=1200.0, friction=0.7), pressure=0.06,
                       loads=lj.Loads(force=-3.0), support=lj.ThreePointBending(span=120.0))
    fitted = fit(start, from_arrays(made.load[steps], made.deflection[steps]), params=["youngs_modulus", "friction"],
                 model=FINITE_N_SMALL)
    assert fitted.parameters["youngs_modulus"]["value"] == pytest.approx(1700.0, rel=0.02)
    assert fitted.parameters["friction"]["value"] == pytest.approx(0.5, rel=0.02)
    fitted.save(tmp_path / "fit")
    case = load_case(tmp_path / "fit" / "fitted.toml")
    assert case.problem.support == truth.support and case.problem.loads.force == pytest.approx(-3.0)


def test_the_models_own_curve_is_fitted_adequately(tmp_path, capsys):
    """Noise-free data (a curve.csv the model wrote): residuals at the data's round-off are adequate, not a
    misfit 10⁶ times the (zero) noise (design/fit_verdict.RESOLUTION)."""
    problem = lj.paper_fea(10, 5.5)
    lj.solve(problem, "cljm", {"geometry": "small"}).save(tmp_path / "truth", figures=False)
    case = tmp_path / "start.toml"
    case.write_text('[beam]\nlength = "40 mm"\nwidth = "20 mm"\nheight = "5 mm"\nlayers = 10\n'
                    'youngs_modulus = "200 MPa"\nfriction = 0.3\n[load]\npressure = "0.1 MPa"\n'
                    'tip_force = ["0 N", "-5.5 N"]\n[solver]\nmodel = "cljm"\ngeometry = "small"\n')
    assert main(["fit", str(case), str(tmp_path / "truth" / "curve.csv"), "--out", str(tmp_path / "fit"),
                 "--no-figures"]) == 0
    report = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert report["adequate"] is True and "not adequate" not in capsys.readouterr().out
    assert report["parameters"]["youngs_modulus"]["value"] == pytest.approx(300, rel=1e-6)
