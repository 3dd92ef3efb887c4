"""Fits from any reasonable start, the verdict, several curves at once, cycles and layerjam's own curve.csv.

The data are the issue's (issue 20): L 60, b 15, h 4 mm, n 8, E 1000 MPa, μ 0.4, 80 kPa, 16 points to 1.6 N,
made by the `layers` model with 1 % seeded noise; and a ±3 N cycle of the paper's experiment beam (n 20,
E 755 MPa, μ 0.55, 60 kPa). Starts lie on both sides of the truth, including ones where the model does not slip
within the data (μ 0.6 and 0.8: first slip above 1.6 N).
"""

import dataclasses
import json

import numpy as np
import pytest

import layerjam as lj
from layerjam.design.data import Curve, from_arrays, read_csv
from layerjam.design.fitting import fit
from layerjam.export import write_curve

BEAM = lj.Beam(length=60, width=15, height=4, layers=8, youngs_modulus=1000, friction=0.4)
LOADS = np.linspace(0.1, 1.6, 16)
EXPERIMENT = lj.Beam(length=100, width=20, height=5, layers=20, youngs_modulus=755, friction=0.55)


def made(beam, pressure, branches, path, seed, noise=0.01, geometry="small"):
    """Deflections (mm) by `layers` (small geometry unless told) at the loads (N) of each branch of `path` (load
    factors of the largest load), with `noise` relative Gaussian noise."""
    loads = np.concatenate(branches)
    top = float(np.max(np.abs(loads)))
    problem = lj.Problem(beam=beam, pressure=pressure, loads=lj.Loads(tip_force=(0, -top)), path=path,
                         profile_load_factors=tuple(np.unique(loads / top)))
    result = lj.solve(problem, "layers", {"geometry": geometry})
    out = []
    for (i, j), b in zip(result.branches(), branches, strict=True):
        for a in b / top:
            out.append(result.deflection[i + np.flatnonzero(np.abs(result.load_factor[i:j + 1] - a) < 1e-12)[0]])
    rng = np.random.default_rng(seed)
    return np.array(out) * (1 + noise * rng.standard_normal(loads.size))


def case(beam, youngs_modulus, friction, pressure=0.08, top=1.6):
    return lj.Problem(beam=dataclasses.replace(beam, youngs_modulus=youngs_modulus, friction=friction),
                      pressure=pressure, loads=lj.Loads(tip_force=(0, -top)))


@pytest.fixture(scope="module")
def issue_data():
    """In large geometry with the curvature law: the physics of the default model on this cantilever."""
    return from_arrays(LOADS, made(BEAM, 0.08, [LOADS], (0.0, 1.0), seed=1, geometry="large"))


@pytest.mark.parametrize("start", [(700, 0.3), (1400, 0.25), (700, 0.6), (1400, 0.8)])
def test_the_issue_data_are_fitted_from_starts_on_both_sides(issue_data, start):
    result = fit(case(BEAM, *start), issue_data)
    e, mu = result.parameters["youngs_modulus"], result.parameters["friction"]
    assert e["value"] == pytest.approx(1000, rel=0.02) and mu["value"] == pytest.approx(0.4, rel=0.02)
    assert mu["identifiable"] and e["start"] == start[0]
    assert result.adequate, result.reason
    assert result.max_residual < 0.1


def test_a_systematic_misfit_is_flagged(issue_data, tmp_path):
    """μ held at 0.6 (no slip within the data): E alone cannot follow the knee, the verdict says so."""
    result = fit(case(BEAM, 700, 0.6), issue_data, params=["youngs_modulus"])
    assert not result.adequate
    assert "× the noise" in result.reason and "runs test" in result.reason
    result.save(tmp_path / "fit")
    report = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert report["adequate"] is False and report["reason"] == result.reason
    assert report["verdict"]["worst"]["load_N"] == pytest.approx(1.6)


def test_a_given_noise_decides_the_verdict(issue_data):
    """The same good fit judged against a noise 100× smaller than the data's is not adequate."""
    assert not fit(case(BEAM, 1000, 0.4), issue_data, noise=1e-4, refine=1).adequate


@pytest.mark.parametrize("start", [(500, 0.3), (600, 0.45), (1000, 0.7), (1200, 1.0)])
def test_a_load_unload_cycle_is_fitted_from_starts_on_both_sides(start):
    up, down, back = np.linspace(0.25, 3, 12), np.linspace(2.5, -3, 12), np.linspace(-2.5, 3, 12)
    d = made(EXPERIMENT, 0.06, [up, down, back], (0.0, 1.0, -1.0, 1.0), seed=2)
    result = fit(case(EXPERIMENT, *start, pressure=0.06, top=3.0), from_arrays(np.concatenate([up, down, back]), d),
                 geometry="small")
    assert result.parameters["youngs_modulus"]["value"] == pytest.approx(755, rel=0.02)
    assert result.parameters["friction"]["value"] == pytest.approx(0.55, rel=0.02)
    assert result.adequate, result.reason


def test_three_pressures_fitted_at_once(tmp_path):
    pressures = (0.04, 0.06, 0.08)
    curves = [Curve(from_arrays(LOADS, made(BEAM, p, [LOADS], (0.0, 1.0), seed=5 + k)), {"pressure": p})
              for k, p in enumerate(pressures)]
    result = fit(case(BEAM, 700, 0.6), curves, geometry="small")  # data in small geometry: 40 kPa slips fully
    assert result.parameters["youngs_modulus"]["value"] == pytest.approx(1000, rel=0.02)
    assert result.parameters["friction"]["value"] == pytest.approx(0.4, rel=0.02)
    assert result.adequate, result.reason
    assert [s.case for s in result.sets] == [{"pressure": p} for p in pressures]
    result.save(tmp_path / "fit")
    report = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert [c["name"] for c in report["curves"]] == ["pressure 0.04 MPa", "pressure 0.06 MPa", "pressure 0.08 MPa"]
    assert sorted(p.name for p in (tmp_path / "fit").glob("fit_*.png")) == [
        "fit_pressure-0-04-MPa.png", "fit_pressure-0-06-MPa.png", "fit_pressure-0-08-MPa.png"]


def test_a_fitted_key_cannot_be_set_per_curve():
    with pytest.raises(lj.InputError, match="which is fitted"):
        fit(case(BEAM, 700, 0.6), [Curve({"force": LOADS, "deflection": LOADS}, {"friction": 0.3})])


def test_layerjams_own_cycle_curve_csv_is_read_in_path_order_and_fitted(tmp_path):
    truth = lj.Problem(beam=BEAM, pressure=0.08, loads=lj.Loads(tip_force=(0, -1.6)), path=(0.0, 1.0, -1.0))
    run = lj.solve(truth, "layers")
    write_curve(run, tmp_path / "curve.csv")
    measured = read_csv(tmp_path / "curve.csv")
    assert measured.columns == {"force": "load_N", "deflection": "deflection_mm"}
    assert np.allclose(measured.tests[0].force, run.load, rtol=1e-9, atol=0)  # in path order, both branches
    result = fit(case(BEAM, 700, 0.6), measured, model="layers", restarts=0)
    assert result.parameters["youngs_modulus"]["value"] == pytest.approx(1000, rel=1e-3)
    assert result.parameters["friction"]["value"] == pytest.approx(0.4, rel=1e-3)


def test_the_cli_warns_of_an_inadequate_fit(issue_data, tmp_path, capsys):
    from layerjam.cli import main

    case_file = tmp_path / "case.toml"
    case_file.write_text('[beam]\nlength = "60 mm"\nwidth = "15 mm"\nheight = "4 mm"\nlayers = 8\n'
                         'youngs_modulus = "700 MPa"\nfriction = 0.6\n[load]\npressure = "80 kPa"\n'
                         'tip_force = ["0 N", "-1.6 N"]\n')
    data = tmp_path / "m.csv"
    test = issue_data.tests[0]
    data.write_text("force [N],deflection [mm]\n" + "".join(f"{f:.17g},{d:.17g}\n" for f, d in
                                                              zip(test.force, test.deflection, strict=True)))
    assert main(["fit", str(case_file), str(data), "--params", "youngs_modulus", "--out", str(tmp_path / "o"),
                 "--no-figures"]) == 0
    assert "warning: the fit is not adequate: RMS residual" in capsys.readouterr().out


def test_the_cli_fits_three_pressures_at_once(tmp_path, capsys):
    """`--data PATH:load.pressure=VALUE` repeated: one joint fit, one fit.json, a figure per curve."""
    from layerjam.cli import main

    case_file = tmp_path / "case.toml"
    case_file.write_text('[beam]\nlength = "60 mm"\nwidth = "15 mm"\nheight = "4 mm"\nlayers = 8\n'
                         'youngs_modulus = "700 MPa"\nfriction = 0.6\n[load]\npressure = "80 kPa"\n'
                         'tip_force = ["0 N", "-1.6 N"]\n[solver]\ngeometry = "small"\n')
    specs = []
    for k, kpa in enumerate((40, 60, 80)):
        path = tmp_path / f"p{kpa}.csv"
        d = made(BEAM, kpa / 1000, [LOADS], (0.0, 1.0), seed=5 + k)
        path.write_text("force [N],deflection [mm]\n" + "".join(f"{f:.17g},{x:.17g}\n" for f, x in
                                                                zip(LOADS, d, strict=True)))
        specs += ["--data", f"{path}:load.pressure={kpa}kPa"]
    out = tmp_path / "fit"
    assert main(["fit", str(case_file), *specs, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "3 curves fitted at once: pressure 0.04 MPa; pressure 0.06 MPa; pressure 0.08 MPa" in printed
    report = json.loads((out / "fit.json").read_text())
    assert report["parameters"]["youngs_modulus"]["value"] == pytest.approx(1000, rel=0.02)
    assert report["parameters"]["friction"]["value"] == pytest.approx(0.4, rel=0.02)
    assert [c["case"] for c in report["curves"]] == [{"pressure": 0.04}, {"pressure": 0.06}, {"pressure": 0.08}]
    assert sorted(p.name for p in out.glob("fit_*.png")) == [
        "fit_pressure-0-04-MPa.png", "fit_pressure-0-06-MPa.png", "fit_pressure-0-08-MPa.png"]


@pytest.mark.parametrize("spec, message", [
    ("a.csv:load.pressure=fast", "--data load.pressure"),
    ("a.csv:load.colour=red", "'colour' is not a numeric case key"),
    ("a.csv:beam.pressure=40kPa", "beam.pressure in 'a.csv:beam.pressure=40kPa' is not a case key; write "
                                  "load.pressure"),
    ("a.csv:load.pressure", "must be PATH or PATH:table.key=VALUE"),
    ("a.csv:beam.layers=8.5", "--data beam.layers must be an integer"),
    (":load.pressure=40kPa", "must be PATH or PATH:table.key=VALUE"),
])
def test_a_bad_data_spec_is_one_line(tmp_path, capsys, spec, message):
    from layerjam.cli import main

    case_file = tmp_path / "case.toml"
    case_file.write_text('[beam]\nlength = "60 mm"\nwidth = "15 mm"\nheight = "4 mm"\nlayers = 8\n'
                         'youngs_modulus = "700 MPa"\nfriction = 0.6\n[load]\npressure = "80 kPa"\n'
                         'tip_force = ["0 N", "-1.6 N"]\n')
    assert main(["fit", str(case_file), "--data", spec, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
