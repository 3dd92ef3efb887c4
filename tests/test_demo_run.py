"""`layerjam demo`, run once for every check of what it prints and writes (a demo run takes about a minute): the
paper's cases and Caruso et al.'s strip, the tables in summary.md, each case's note on deflections beyond L/2, and
every figure passing the overlap checker (tests/figure_check.py) as it is saved."""

import contextlib
import io
from pathlib import Path

import matplotlib.figure
import pytest

from figure_check import problems
from layerjam import plot
from layerjam.cli import main


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """(exit code, printed text, output folder, {figure file: overlap problems}, {case folder: deflection limit of
    its figures}) of one `layerjam demo --out …`."""
    out = tmp_path_factory.mktemp("demo") / "demo"
    found, limits = {}, {}
    save, draw = matplotlib.figure.Figure.savefig, plot.comparison_figures

    def checked(fig, path, *args, **kwargs):
        found[f"{Path(path).parent.name}/{Path(path).name}"] = problems(fig)
        return save(fig, path, *args, **kwargs)

    def drawn(results, folder, **kwargs):
        limits[Path(folder).name] = kwargs["deflection_limit"]
        return draw(results, folder, **kwargs)

    patch = pytest.MonkeyPatch()
    patch.setattr(matplotlib.figure.Figure, "savefig", checked)
    patch.setattr(plot, "comparison_figures", drawn)
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed):
            code = main(["demo", "--out", str(out)])
    finally:
        patch.undo()
    return code, printed.getvalue(), out, found, limits


def test_demo_runs_the_paper_cases(demo_run):
    code, printed, out, _, _ = demo_run
    assert code == 0
    assert "Q_slip = 3.3333 N" in printed and "Q_max = 4.5185 N" in printed and "Q_max = 4.8028 N" in printed
    assert "Q_slip = 2.2000 N" in printed and "layers" in printed
    for tag in ("fea_n10", "fea_n25", "experiment", "three_point"):
        assert (out / tag / "curve.png").stat().st_size > 1000
    # in large geometry the finite-n variant (outboard shear measure) meets the layer-wise model past slip
    block = printed[printed.index("FEA case, n = 10"):printed.index("FEA case, n = 25")]
    at_peak = {line[2:36].strip(): float(line[36:].split()[4]) for line in block.splitlines()[2:]
               if line.startswith("  ") and "mm" in line and not line.startswith("  notes:")}  # d(5.5 N)
    for continuum, stack in (("finite-n, large", "layers, large"),
                             ("finite-n, large, curvature contact", "layers, large, curvature contact")):
        assert at_peak[continuum] == pytest.approx(at_peak[stack], rel=0.01)


def test_demo_writes_its_tables_to_summary_md(demo_run):
    _, printed, out, _, _ = demo_run
    text = (out / "summary.md").read_text()
    assert "Q_slip = 3.3333 N" in text and "d(5.5 N)" in text and text.count("\n  finite-n, small   ") >= 3
    assert "summary.md" in printed


def test_each_case_says_what_is_physical_beyond_half_the_length(demo_run):
    _, printed, _, _, limits = demo_run
    notes = [line for line in printed.splitlines() if line.startswith("  notes:")]
    assert len(notes) == 4
    for note in notes:  # the cantilevers' large rows; three-point: the default, layers on rollers
        assert "read the large-geometry rows" in note and "no row" not in note
    assert "L/2 = 20 mm" in notes[0] and "L/2 = 50 mm" in notes[2] and "L/2 = 90 mm" in notes[3]
    assert limits == {"fea_n10": 20.0, "fea_n25": 20.0, "experiment": 50.0, "three_point": 90.0}


def test_every_demo_figure_is_clean(demo_run):
    found = demo_run[3]
    assert len(found) >= 20
    bad = {name: p for name, p in found.items() if p}
    assert not bad, "\n".join(f"{name}: {'; '.join(p[:3])}" for name, p in sorted(bad.items()))
