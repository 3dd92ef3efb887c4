"""CalculiX under displacement control: the deck's load cell, and the same curve as force control where both
converge (needs ccx for the runs)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

import layerjam as lj
from layerjam.errors import InputError, UnsupportedFeatureError
from layerjam.fea import FeaOptions, deck, parse, solve

needs_ccx = pytest.mark.skipif(shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
                               reason="CalculiX ccx not installed (apt-get install calculix-ccx)")


def test_deck_prescribes_the_load_columns_mean_displacement_through_a_load_cell():
    problem = lj.paper_fea(layers=2, tip_force=2.0)
    options = FeaOptions(mesh_size=10.0, control="displacement")
    d = deck.write(problem, options)
    load_steps = d.text.split("*STEP")[2:]
    assert "*CLOAD" not in d.text and len(load_steps) == 1
    # free sheets: F·L³/(3·E·n·b·δ³/12) = 2·40³/(3·300·2·20·2.5³/12), model scale k = 10⁴, downward
    free = 2.0 * 40**3 / (3 * 300 * 2 * 20 * 2.5**3 / 12)
    assert f"DRIVER,2,2,{-free / 1e4:.12g}" in load_steps[0]
    assert d.cell_force == -2.0 and "*ELEMENT,TYPE=SPRING2" in d.text
    equation = d.text.split("*EQUATION\n")[1].split("\n*")[0].splitlines()
    terms = [t for line in equation[1:] for t in zip(*[iter(line.split(","))] * 3, strict=True)]
    assert int(equation[0]) == len(terms) == len(d.tip_nodes) + 1  # every tip node and the reference node
    assert sorted(int(n) for n, _, c in terms if float(c) == 1) == sorted(d.tip_nodes)
    assert [float(c) for _, _, c in terms if float(c) != 1] == [-len(d.tip_nodes)]
    heavy = lj.paper_fea(layers=2, tip_force=50.0)  # free sheets 68 mm on a 40 mm beam: capped at 0.9 L
    large = deck.write(heavy, FeaOptions(mesh_size=10.0, control="displacement", geometry="large"))
    assert f"DRIVER,2,2,{-0.9 * 40:.12g}" in large.text


def test_displacement_control_refuses_what_it_cannot_do():
    with pytest.raises(UnsupportedFeatureError, match="unloading"):
        solve(lj.paper_fea(layers=2, tip_force=2.0, path=(0.0, 1.0, 0.5)), FeaOptions(control="displacement"))
    with pytest.raises(InputError, match="target_deflection"):
        four = lj.Problem(beam=lj.Beam(100.0, 20.0, 4.0, 4, 300.0, 0.5), pressure=0.1, loads=lj.Loads(force=-10.0),
                          support=lj.FourPointBending(span=80.0, load_span=40.0))
        deck.write(four, FeaOptions(control="displacement"))
    with pytest.raises(UnsupportedFeatureError, match="several point loads"):
        solve(four, FeaOptions(control="displacement"))


def test_cut_lands_on_the_end_of_the_path():
    p = parse.Parsed(load_factor=np.array([0.0, 0.5, 0.9, 1.3]), tip_dx=np.zeros(4), tip_dy=-np.array([0, 1, 2, 4.]),
                     x=np.zeros((4, 2)), y=np.zeros((4, 2)), theta=np.zeros((4, 2)), state=np.zeros((4, 2)),
                     friction_ratio=np.zeros(4), slip_fraction=np.zeros((4, 1)), profiles=[])
    cut = parse.cut(p, 1.0)
    np.testing.assert_allclose(cut.load_factor, [0, 0.5, 0.9, 1.0])
    np.testing.assert_allclose(cut.tip_dy, [0, -1, -2, -2.5])
    assert parse.cut(p, 2.0) is p


def test_deflection_steps_do_not_shrink_with_the_legs_of_the_path():
    """A path cut at requested levels (0.3, 0.7) gets the same largest deflection step in every leg: a fraction of
    the target, which is the solver time (it was multiplied by each leg's load-factor span)."""
    problem = lj.paper_fea(layers=4, tip_force=4.0, profile_load_factors=(0.3, 0.7))
    options = FeaOptions(mesh_size=10.0, control="displacement")
    largest = deck.displacement_increment(problem, options)
    statics = [block.split("\n")[1].split(",") for block in deck.write(problem, options).text.split("*STATIC")[2:]]
    assert len(statics) == 3
    assert [float(s[3]) for s in statics] == pytest.approx([largest] * 3, rel=1e-9)
    assert float(statics[0][0]) == pytest.approx(largest / 10, rel=1e-9)


def test_load_watch_stops_after_the_increment_that_reaches_the_load_is_written():
    def increment(time, reaction):
        return (f" forces (fx,fy,fz) for set DRIVER and time  {time:.7E}\n\n      9  0.0 {reaction:.6E} 0.0\n\n"
                f" displacements (vx,vy,vz) for set TIP and time  {time:.7E}\n\n      1  0.0 -1.0 0.0\n\n")
    text = "".join(increment(t, r) for t, r in ((1.1, -1.0), (1.2, -1.9), (1.3, -2.1), (1.4, -2.5)))
    lines = text.splitlines(keepends=True)
    watch = parse.LoadWatch(-2.0, 1.0)
    answers = [watch(line) for line in lines]  # one line at a time: any chunking of whole lines
    at = next(a for a in answers if a is not None)
    assert text[at:].startswith(" forces (fx,fy,fz) for set DRIVER and time  1.4")
    assert parse.LoadWatch(-2.0, 1.0)(text) == at
    assert parse.LoadWatch(-3.0, 1.0)(text) is None  # never reached: ccx runs on


@pytest.mark.ccx
@needs_ccx
@pytest.mark.parametrize("geometry", ["small", "large"])
def test_displacement_control_is_force_control_where_both_converge(geometry):
    """n = 4 sheets, 2 mm mesh, `max_increment` 0.1, to 4 N (small) and 3.3 N (large; force control stops at
    3.41 N), first slip 2.8 N: before slip the same to 1e-6 (large 1e-4), the same first slip (large within
    1e-3); past it within 0.1 % (measured 0.02 % small, 0.006 % large: the displacement-controlled curve is
    interpolated between its increments at the requested loads)."""
    problem = lj.paper_fea(layers=4, tip_force=4.0 if geometry == "small" else 3.3)
    force = solve(problem, FeaOptions(mesh_size=2.0, geometry=geometry, max_increment=0.1))
    disp = solve(problem, FeaOptions(mesh_size=2.0, geometry=geometry, max_increment=0.1, control="displacement"))
    assert disp.load[-1] == pytest.approx(force.load[-1], rel=1e-12)
    # ccx stopped at the load (.sta rows count cutback attempts and the vacuum step; the watch polls every 0.2 s);
    # run on to the free sheets' deflection it would take over 160 increments (steps of 0.1/n² of it)
    assert disp.info["increments"] <= len(disp.load) + 15
    exact = 1e-6 if geometry == "small" else 1e-4  # large: the pre-slip curve is not quite straight (NLGEOM)
    assert np.interp(1.0, disp.load, disp.deflection) == pytest.approx(force.deflection_at(force=1.0), rel=exact)
    # first slip: extrapolated from the last stuck increment, which differs between the two runs (large: 2e-4)
    assert disp.first_slip == pytest.approx(force.first_slip, rel=1e-6 if geometry == "small" else 1e-3)
    for f in (3.0, force.load[-1]):
        assert np.interp(f, disp.load, disp.deflection) == pytest.approx(force.deflection_at(force=f), rel=1e-3)
