"""Every model side by side: `layerjam compare`, the demo, and the reduced validation report that CI runs."""

import csv
from pathlib import Path

import numpy as np
import pytest

from layerjam.cli import main
from layerjam.validate import run_validation

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_compare_writes_side_by_side_results_and_an_error_table(tmp_path, capsys):
    out = tmp_path / "cmp"
    code = main(["compare", str(EXAMPLES / "fea_n10.toml"), "--models",
                 "cljm:formulation=paper,cljm:formulation=paper+blocks,cljm:consistent,"
                 "cljm:consistent+discrete_layers=true,layers", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "layers" in printed and "%" in printed
    table = (out / "comparison.txt").read_text()
    assert table.splitlines()[0].split()[:2] == ["load", "(N)"]
    curves = sorted(out.glob("*_curve.csv"))
    assert len(curves) == 5
    finals = {}
    for path in curves:
        with path.open() as f:
            rows = list(csv.DictReader(f))
        finals[path.name] = float(rows[-1]["tip_deflection_mm"])
    # the finite-n variant and the layer-wise stack agree; the paper's CLJM is far stiffer at 5.5 N
    discrete = next(v for k, v in finals.items() if k.startswith("finite-n"))
    stack = next(v for k, v in finals.items() if k.startswith("layer-wise"))
    paper = next(v for k, v in finals.items() if k.startswith("paper-CLJM-small-geometry_"))
    assert discrete == pytest.approx(stack, rel=1e-2) and paper < 0.2 * stack
    assert (out / "curve.png").exists() and (out / "profiles_tau.png").exists()


def test_unknown_variant_is_a_one_line_error(tmp_path, capsys):
    code = main(["compare", str(EXAMPLES / "fea_n10.toml"), "--models", "cljm:nonsense", "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nonsense" in err[0]
    assert not (tmp_path / "o").exists()


def test_reduced_validation_report(tmp_path):
    """What CI runs so that the report cannot rot: n = 10, coarse FE mesh, every model."""
    path = run_validation(tmp_path, quick=True, log=lambda message: None)
    text = path.read_text()
    for label in ("CLJM paper (Eq. 20)", "CLJM paper, blocks I", "CLJM consistent", "CLJM finite-n", "layer-wise",
                  "CalculiX", "CLJM paper, large", "layer-wise, large, curvature contact",
                  "layer-wise, large, vacuum contact", "CLJM finite-n, large, curvature contact"):
        assert f"| {label} |" in text
    assert "full jamming" in text and "half slipping" in text and "full slipping" in text
    for name in ("fea_n10_curve.png", "fea_n10_profiles_tau.png", "fea_n10_profiles_sigma.png",
                 "fea_n10_large_curve.png", "fea_n10_large_pressure.png"):
        assert (tmp_path / "images" / "validation" / name).stat().st_size > 1000
    # large deflections: past slip the curved sheets press the interfaces (p_k/p well above 1 at 5.5 N) and the
    # vacuum law alone is markedly softer than the curvature law
    large = text[text.index("## Large deflections"):]
    vacuum = next(line for line in large.splitlines() if line.startswith("| layer-wise, large, vacuum contact |"))
    assert float(vacuum.split("|")[-3].split("(")[1].split("%")[0]) > 10
    pressed = next(line for line in large.splitlines() if line.startswith("| layer-wise, large, curvature contact |")
                   and "/" in line)
    assert float(pressed.split("|")[-2].split("/")[0]) > 1.2
    assert "| large deflections, past first slip |" in text
    # the contact-law verdict of the FE reference (validate_contact.py): four sheets, the curvature law closest
    contact = text[text.index("## Contact law in large deflection: the FE reference"):]
    assert "**Verdict: the FE reference supports the curvature law.**" in contact
    # the numbers behind the verdict: FE and the finite-n variant agree with the stack, the paper's CLJM does not
    row = next(line for line in text.splitlines() if line.startswith("| CalculiX |"))
    differences = [float(cell.split("(")[1].split("%")[0]) for cell in row.split("|")[2:-2]]
    assert np.max(np.abs(differences)) < 2.0



def test_the_report_large_curve_has_one_legend_outside_its_data(tmp_path, monkeypatch):
    """The large-deflection curve figure of the report: the curves' legend once, below the axes (it was drawn twice,
    beside and below, and squeezed the axes)."""
    import matplotlib.image as mpimg

    import layerjam as lj
    from layerjam import plot
    from layerjam import validate_large as vl

    case = vl.large_cases(True)[0]
    chosen = (vl.REFERENCE, "layer-wise, large, vacuum contact", "CLJM finite-n, large, curvature contact")
    solved = []
    for v in (v for v in vl.large_variants(True, 10) if v.label in chosen):
        result = lj.solve(case.problem, v.model, v.options)
        result.info["wall_time_s"] = 0.0
        solved.append((v, result))
    drawn, real = [], plot.plot_curve
    monkeypatch.setattr(plot, "plot_curve", lambda *a, **k: drawn.append(real(*a, **k)) or drawn[-1])
    vl.large_section(case, solved, [], [], tmp_path)
    fig = drawn[0].figure
    assert len(fig.legends) + sum(a.get_legend() is not None for a in fig.axes) == 1
    width = mpimg.imread(tmp_path / f"{case.tag}_curve.png").shape[1]
    assert width > 350  # the axes keep the figure's width (a second legend beside them squeezed them: 480 px wide
    # of which the axes 90 px)
