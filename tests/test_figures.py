"""Figures a researcher can publish: every format opens, loads on the axes for every load type, μp on shear
profiles, curves fine enough near slip onsets, measured curves overlaid with their RMS difference."""

import csv
import dataclasses
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import layerjam as lj  # noqa: E402
from layerjam.cli import main  # noqa: E402
from layerjam.cljm import CljmOptions  # noqa: E402
from layerjam.compare import CHORD_TOLERANCE, refined  # noqa: E402
from layerjam.levels import shape_levels  # noqa: E402
from layerjam.plot import comparison_figures, plot_curve, plot_profiles  # noqa: E402

CASE = """
[beam]
length = "40 mm"
width = "20 mm"
height = "5 mm"
layers = 10
youngs_modulus = "300 MPa"
friction = 0.5
[load]
pressure = "0.1 MPa"
tip_force = ["0 N", "-5 N"]
[solver]
geometry = "small"
sections = 81
[output]
stations = ["10 mm"]
load_factors = [0.6, 1.0]
"""


def test_every_format_opens(tmp_path, capsys):
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    assert main(["run", str(case), "--out", str(tmp_path / "res"), "--format", "png,svg,pdf", "--dpi", "80"]) == 0
    for name in ("curve", "shapes", "states", "profiles_tau", "profiles_sigma"):
        image = mpimg.imread(tmp_path / "res" / f"{name}.png")
        assert image.ndim == 3 and min(image.shape[:2]) > 50
        assert ET.parse(tmp_path / "res" / f"{name}.svg").getroot().tag.endswith("svg")
        assert (tmp_path / "res" / f"{name}.pdf").read_bytes().startswith(b"%PDF")
    assert main(["run", str(case), "--out", str(tmp_path / "bad"), "--format", "jpeg"]) == 2


def test_curvature_contact_writes_the_pressure_along_the_beam(tmp_path, capsys):
    """A run with the curvature contact law also draws p_k/p along s (at the requested load factors); a vacuum run,
    whose p_k is p everywhere, does not."""
    case = tmp_path / "case.toml"
    case.write_text(CASE.replace('geometry = "small"', 'geometry = "small"\ncontact_pressure = "curvature"'))
    assert main(["run", str(case), "--out", str(tmp_path / "curved"), "--dpi", "80"]) == 0
    image = mpimg.imread(tmp_path / "curved" / "contact_pressure.png")
    assert image.ndim == 3 and image.shape[1] > 1.5 * image.shape[0]  # a panel per load factor (2), side by side
    plain = tmp_path / "plain.toml"
    plain.write_text(CASE)
    assert main(["run", str(plain), "--out", str(tmp_path / "plain"), "--dpi", "80"]) == 0
    assert not (tmp_path / "plain" / "contact_pressure.png").exists()


@pytest.mark.parametrize("loads, label, peak", [
    (lj.Loads(distributed=(0.0, -0.1)), "load (resultant of q) (N)", 4.0),  # 0.1 N/mm over 40 mm
    (lj.Loads(tip_moment=-30.0), "tip moment (N·mm)", 30.0),
    (lj.Loads(tip_force=(0.0, -5.0)), "load (N)", 5.0),
])
def test_the_applied_load_is_on_the_curve_axis(loads, label, peak):
    problem = lj.Problem(beam=lj.paper_fea(10).beam, pressure=0.1, loads=loads)
    result = lj.solve(problem, "cljm", CljmOptions(geometry="small", sections=81))
    ax = plot_curve(result)
    assert ax.get_ylabel() == label and ax.get_xlabel() == "deflection at the load point (mm)"
    assert np.max(np.abs(ax.lines[0].get_ydata())) == pytest.approx(peak, rel=1e-9)
    assert ax.lines[0].get_xdata()[-1] == result.deflection[-1] > 0


def test_shear_profiles_show_mu_p_and_human_labels():
    problem = lj.paper_fea(10, 5.0, stations=(10.0,), profile_load_factors=(1.0,))
    results = [lj.solve(problem, "cljm", CljmOptions(geometry="small")), lj.solve(problem, "layers")]
    fig = plot_profiles(results, "tau")
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[0] == "finite-n (layers = 10), small geometry" and "±μp (friction limit)" in labels
    ax = fig.axes[0]
    assert any(np.allclose(line.get_xdata(), 0.5 * 0.1) for line in ax.lines)  # μp = 0.05 MPa


def test_curves_are_refined_near_slip_onsets_and_shapes_land_on_round_loads(tmp_path):
    problem = lj.paper_fea(25, 5.5)
    for formulation in ("finite_n", "continuum"):
        result = lj.solve(problem, "cljm", CljmOptions(geometry="small", formulation=formulation))
        curve = refined(result)
        jumps = np.abs(np.diff(curve.deflection)) / np.max(np.abs(curve.deflection))
        assert np.max(np.abs(np.diff(result.deflection))) / np.max(np.abs(result.deflection)) > CHORD_TOLERANCE
        assert np.max(jumps) <= CHORD_TOLERANCE
        fine = lj.solve(problem, "cljm", CljmOptions(geometry="small", formulation=formulation, max_step=0.001))
        chord = np.interp(fine.load, curve.load, curve.deflection)
        assert np.max(np.abs(chord - fine.deflection)) <= CHORD_TOLERANCE * np.max(fine.deflection)
    levels = shape_levels(problem)
    assert [round(5.5 * a, 9) for a in levels] == [2.0, 4.0, 5.5]
    written = comparison_figures([result], tmp_path, formats=("svg",))
    assert all(p.suffix == ".svg" for p in written)


def test_measured_curve_is_overlaid_with_its_rms_difference(tmp_path, capsys):
    case = tmp_path / "case.toml"
    case.write_text(CASE)
    stack = lj.solve(lj.load_case(case).problem, "layers", {"geometry": "small"})  # the case's geometry
    data = tmp_path / "measured.csv"
    with data.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["deflection_mm", "load_N"])
        writer.writerows(zip(stack.deflection[::5] + 0.1, stack.load[::5], strict=True))
    assert main(["compare", str(case), "--models", "cljm,cljm:formulation=paper", "--out", str(tmp_path / "cmp"),
                 "--data", str(data)]) == 0
    printed = capsys.readouterr().out
    rms = {line.split(":")[0]: float(line.split("difference to measured.csv ")[1].split()[0])
           for line in printed.splitlines() if "RMS difference" in line}
    assert rms["finite-n (layers = 10), small geometry"] == pytest.approx(0.1, abs=0.02)
    assert rms["paper CLJM, small geometry"] > 1.0
    assert (tmp_path / "cmp" / "curve.png").exists()
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n3,4\n")
    assert main(["run", str(case), "--out", str(tmp_path / "r"), "--data", str(bad)]) == 2


def _classic_strip():
    from layerjam.cases import caruso_strip

    problem = caruso_strip(9.0)
    return lj.solve(lj.Problem(beam=problem.beam, pressure=problem.pressure, loads=problem.loads,
                               support=problem.support, profile_load_factors=shape_levels(problem)), "classic")


def test_bending_shapes_mark_the_supports_and_the_loading_point():
    from layerjam.plot import plot_shapes

    result = _classic_strip()
    ax = plot_shapes(result)
    marks = {line.get_marker(): line for line in ax.get_lines() if line.get_marker() in ("^", "v")}
    assert sorted(marks["^"].get_xdata()) == pytest.approx([40.0, 140.0], abs=1e-6)  # rollers 100 mm apart
    assert list(marks["v"].get_xdata()) == pytest.approx([90.0], abs=1e-6)
    matplotlib.pyplot.close(ax.figure)


def test_large_geometry_noses_are_marked_where_they_touch_the_loaded_stack():
    """Four-point bending on rollers in large geometry: ▲ at the rollers' contact points on the unloaded shape,
    ▼ at the noses' contact points (extras `nose_s`) on the shape at the largest load drawn, which travels with
    the noses (their vertical motion is the load point's deflection)."""
    from layerjam.layers import LayersOptions
    from layerjam.plot import plot_shapes

    beam = lj.Beam(length=100.0, width=20.0, height=5.0, layers=5, youngs_modulus=755.0, friction=0.5)
    problem = lj.Problem(beam=beam, pressure=0.06, support=lj.FourPointBending(span=80.0, load_span=40.0),
                         loads=lj.Loads(force=-12.0))
    result = lj.solve(problem, "layers", LayersOptions(geometry="large", elements=100, steps=5))
    ax = plot_shapes(result)
    marks = {line.get_marker(): line for line in ax.get_lines() if line.get_marker() in ("^", "v")}
    last = result.steps - 1
    at = result.extras["nose_s"][last]
    assert marks["v"].get_xdata() == pytest.approx(np.interp(at, result.s, result.fields["x"][last]), abs=1e-9)
    assert marks["v"].get_ydata() == pytest.approx(np.interp(at, result.s, result.fields["y"][last]), abs=1e-9)
    assert np.mean(marks["v"].get_ydata()) < -0.5 * result.deflection[-1]  # on the loaded shape, not at y = 0
    assert sorted(marks["^"].get_xdata()) == pytest.approx([10.0, 90.0], abs=1e-6)  # the rollers stay put
    matplotlib.pyplot.close(ax.figure)


def test_small_geometry_shapes_beyond_half_the_length_are_not_drawn_as_real():
    from layerjam.cases import paper_experiment
    from layerjam.plot import plot_shapes

    problem = paper_experiment(4.0)
    result = lj.solve(dataclasses.replace(problem, profile_load_factors=shape_levels(problem)), "cljm",
                      CljmOptions(geometry="small"))
    ax = plot_shapes(result)
    drawn = [line for line in ax.get_lines() if len(line.get_ydata())]
    assert drawn and max(np.max(np.abs(line.get_ydata())) for line in drawn) <= 50.0
    labels = ax.figure.legends[0].get_texts()
    assert any("beyond L/2 not drawn" in t.get_text() for t in labels)
    matplotlib.pyplot.close(ax.figure)


def test_a_curve_running_far_past_its_slip_onsets_gets_a_panel_on_the_first_part():
    result = _classic_strip()
    ax = plot_curve([result], deflection_limit=90.0)
    assert len(ax.figure.axes) == 2
    zoom = ax.figure.axes[1]
    assert ax.get_xlim()[1] == 90.0 and zoom.get_xlim()[1] < 0.25 * 90.0
    matplotlib.pyplot.close(ax.figure)


WRITE_ONCE = """
import sys
import matplotlib.figure
import layerjam as lj
from layerjam.cljm import CljmOptions
from layerjam.plot import comparison_figures
draws = []
real = matplotlib.figure.Figure.draw
matplotlib.figure.Figure.draw = lambda fig, renderer: (draws.append(fig), real(fig, renderer))[1]
problem = lj.paper_fea(10, 5.0, stations=(10.0,), profile_load_factors=(1.0,))
written = comparison_figures([lj.solve(problem, "cljm", CljmOptions(geometry="small"))], sys.argv[1],
                             formats=("png", "svg"), dpi=60)
print(len(written), len(draws), "matplotlib.pyplot" in sys.modules)
"""


def test_written_figures_are_drawn_once_per_file_without_pyplot(tmp_path):
    """`comparison_figures` (what `layerjam run` writes) never imports pyplot and draws each file once: the
    layout runs once per figure, not in a draw of its own inside every savefig."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", WRITE_ONCE, str(tmp_path)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    files, draws, pyplot = proc.stdout.split()
    assert int(files) == 10 and int(draws) == 10 and pyplot == "False"  # 5 figures × (png, svg)


def test_write_figure_places_the_axes_where_constrained_layout_does(tmp_path):
    """`write_figure` lays a grid of panels out as constrained layout does (within 2.5 px at 200 dpi), with
    nothing overlapping or cut: profile panels with a legend below, the zoomed curve's two panels, shapes with
    equal axes, and (by constrained layout itself) the state map with its colorbar."""
    from figure_check import problems
    from layerjam.plot import bare_figures, plot_profiles, plot_shapes, plot_state_map, write_figure

    problem = lj.paper_fea(10, 5.0, stations=(1.0, 10.0), profile_load_factors=(0.6, 1.0))
    result = lj.solve(problem, "cljm", CljmOptions(geometry="small"))
    strip = _classic_strip()
    figures = {"profiles": lambda: plot_profiles(result, "tau"), "shapes": lambda: plot_shapes(result).figure,
               "zoom": lambda: plot_curve([strip], deflection_limit=90.0).figure,
               "states": lambda: plot_state_map(result).figure}
    with bare_figures():
        for name, draw in figures.items():
            fig, reference = draw(), draw()
            write_figure(fig, tmp_path / name, dpi=200)
            reference.set_dpi(200)
            reference.canvas.draw()  # laid out by its constrained layout
            placed = np.array([ax.get_window_extent().extents for ax in fig.axes])
            expected = np.array([ax.get_window_extent().extents for ax in reference.axes])
            assert np.max(np.abs(placed - expected)) <= 2.5, name
            assert problems(fig) == [], name


def test_grid_layout_measures_again_where_the_new_size_changes_the_ticks(tmp_path):
    """Shrunk under a tall legend, the axes get other y ticks (steps of 0.25, wider labels, instead of 0.2): the
    first measurement is stale, and the layout, measured again, still lands where constrained layout puts it."""
    from matplotlib import rc_context

    from layerjam.plot import STYLE, bare_figures, new_figure, write_figure

    def draw():
        with rc_context(STYLE):
            fig = new_figure((3.5, 2.6))
            ax = fig.subplots()
            for k in range(3):
                ax.plot([0, 1], [0, 1.1 * (k + 1) / 3], label=f"line {k}")
            fig.legend(loc="outside lower center", frameon=False)
        return fig, ax

    with bare_figures():
        (fig, ax), (reference, expected) = draw(), draw()
        default = list(ax.get_yticks())
        write_figure(fig, tmp_path / "shrunk", dpi=200)
        reference.set_dpi(200)
        reference.canvas.draw()
    assert list(ax.get_yticks()) != default and list(ax.get_yticks()) == list(expected.get_yticks())
    assert np.max(np.abs(ax.get_window_extent().extents - expected.get_window_extent().extents)) <= 0.5
