"""CalculiX model without the solver: deck writer, .dat parser on a stored run, runner error paths, rejections."""

from __future__ import annotations

import dataclasses
import stat
from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from layerjam.errors import InputError, SolverError, UnsupportedFeatureError
from layerjam.fea import FeaOptions, deck, parse, runner, solve
from layerjam.models import get

DATA = Path(__file__).parent / "data" / "fea"


def fixture_problem() -> lj.Problem:
    """The problem of tests/data/fea/two_layers.{inp,dat} (ccx 2.20, written with FIXTURE_OPTIONS)."""
    return lj.paper_fea(layers=2, tip_force=4.0, stations=(10.0,), profile_load_factors=(0.5,))


FIXTURE_OPTIONS = FeaOptions(mesh_size=8.0, max_increment=0.25, stiffness_scale=1000.0)


def test_registered_and_imports_without_plotting():
    assert get("calculix").name == "calculix"
    assert get("calculix").options_type is FeaOptions


def test_deck_writer_reproduces_stored_deck():
    written = deck.write(fixture_problem(), FIXTURE_OPTIONS).text
    assert written == (DATA / "two_layers.inp").read_text()


def test_deck_contents():
    text = deck.write(fixture_problem(), FIXTURE_OPTIONS).text
    assert "TYPE=NODE TO SURFACE" in text and "*FRICTION\n0.5," in text
    assert "PRESSURE-OVERCLOSURE=LINEAR" in text and "HOLDX,1,1" in text and "ZFACE,3,3" in text
    # the clamp is seated on its bottom face while the vacuum presses the stack, then frozen in y
    assert "\nSEAT,2,2\n" in text and text.index("*BOUNDARY,FIXED\nHOLDY,2,2") > text.index("*DLOAD")
    # E scaled by b/t = 40 and by stiffness_scale 1000; p by b/t only
    assert "*ELASTIC\n12000000,0.3" in text and ",P3,4\n" in text
    frictionless = lj.Problem(beam=lj.Beam(40, 20, 5, 2, 300, 0.0), pressure=0.1, loads=lj.Loads((0, -1)))
    assert "*FRICTION" not in deck.write(frictionless, FIXTURE_OPTIONS).text


def test_legs_land_on_vertices_and_profile_levels():
    problem = lj.paper_fea(layers=2, path=(0, 1, 0.25, 1), profile_load_factors=(0.5,), stations=(1.0,))
    legs = deck.legs_of(problem)
    ends = [leg.a1 for leg in legs]
    assert ends == [0.5, 1.0, 0.5, 0.25, 0.5, 1.0]
    assert legs[0].t0 == 1.0 and legs[-1].t1 == pytest.approx(1 + 1 + 0.75 + 0.75)
    d = deck.write(problem, FIXTURE_OPTIONS)
    assert d.load_factor(0.5) is None and d.load_factor(2.25) == pytest.approx(0.75)


def test_parser_round_trip_on_stored_output():
    d = deck.write(fixture_problem(), FIXTURE_OPTIONS)
    parsed = parse.parse((DATA / "two_layers.dat").read_text(), d, (0.5,))
    np.testing.assert_allclose(parsed.load_factor, [0, 0.25, 0.5, 0.75, 1.0])
    # stuck branch: deflection proportional to load (1.3488 mm/N·4 N·load factor), then slip at 4 N
    np.testing.assert_allclose(parsed.tip_dy[:4], [0.0, -0.337091, -0.6742365, -1.011439], atol=1e-6)
    assert parsed.tip_dy[-1] == pytest.approx(-2.0355978, abs=1e-6)
    # first slip between the last stuck increment (3 N) and the first slipped one (4 N)
    assert parsed.first_slip == pytest.approx(0.76651, abs=1e-4)
    assert not parsed.state[3].any() and parsed.state[4].any()
    assert parsed.y.shape == (5, 6) and parsed.x.shape == (5, 6)
    assert parsed.y[-1, -1] == pytest.approx(parsed.tip_dy[-1], rel=0.01)
    assert np.all(parsed.friction_ratio <= 1.02) and parsed.friction_ratio[-1] == pytest.approx(1.0, abs=1e-5)
    assert parsed.slip_fraction.shape == (5, 1)
    (profile,) = parsed.profiles
    assert profile.step == 2 and profile.s == 10.0 and profile.load_factor == 0.5
    assert profile.y.shape == (4,) and np.all(np.diff(profile.y) > 0)
    # downward force: top fibres in tension, τ with the sign of Q = +F, ∫τ·b dy ≈ Q for 2 N
    assert profile.sigma[-1] > 0 > profile.sigma[0]
    assert np.all(profile.tau > 0)
    assert np.mean(profile.tau) * 20 * 5 == pytest.approx(2.0, rel=0.02)


def test_read_dat_tables():
    blocks = parse.read_dat((DATA / "two_layers.dat").read_text())
    kinds = {b.kind for b in blocks}
    assert kinds == {"U", "CSTR", "S"}
    assert {b.name for b in blocks if b.kind == "U"} == {"ZFACE", "TIP"}
    assert blocks[0].time == 0.25 and blocks[-1].time == 2.0


@pytest.mark.parametrize("change, feature", [
    (dict(beam=lj.Beam(40, 20, 5, 2, 300, 0.5, arc_radius=100.0)), "initial curvature"),
    (dict(loads=lj.Loads((0, -1), distributed=(0, -0.1))), "distributed load"),
    (dict(loads=lj.Loads((0, -1), tip_moment=1.0)), "tip moment"),
    (dict(loads=lj.Loads((1.0, -1))), "x point or tip force"),
])
def test_unsupported_features(change, feature):
    fields = dict(beam=lj.Beam(40, 20, 5, 2, 300, 0.5), pressure=0.1, loads=lj.Loads((0, -1)))
    fields.update(change)
    with pytest.raises(UnsupportedFeatureError, match=feature) as info:
        solve(lj.Problem(**fields))
    assert "calculix" in str(info.value)


def test_large_geometry_only_for_the_cantilever():
    bending = lj.Problem(beam=lj.Beam(40, 20, 5, 2, 300, 0.5), pressure=0.1, loads=lj.Loads(force=-1.0),
                         support=lj.ThreePointBending())
    with pytest.raises(UnsupportedFeatureError, match="large.*three_point"):
        solve(bending, FeaOptions(geometry="large"))


def test_options_validated():
    with pytest.raises(InputError, match="element_type"):
        FeaOptions(element_type="CPS4")
    with pytest.raises(InputError, match="stiffness_scale"):
        FeaOptions(stiffness_scale=0.5)
    assert FeaOptions(mesh_size="1 mm").mesh_size == 1.0


def test_missing_ccx_says_how_to_install(monkeypatch):
    monkeypatch.delenv("LAYERJAM_CCX", raising=False)
    monkeypatch.setattr(runner.shutil, "which", lambda name: None)
    with pytest.raises(SolverError, match="apt-get install calculix-ccx"):
        solve(fixture_problem(), FIXTURE_OPTIONS)


def _script(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "fake-ccx"
    path.write_text("#!/bin/sh\n" + body)
    path.chmod(path.stat().st_mode | stat.S_IEXEC)
    return path


def test_solver_failure_quotes_last_lines(tmp_path, monkeypatch):
    fake = _script(tmp_path, 'echo "starting"\necho " *ERROR in contact: too many cutbacks"\n'
                             'echo "best solution so far"\nexit 3\n')
    monkeypatch.setenv("LAYERJAM_CCX", str(fake))
    with pytest.raises(SolverError, match="exit code 3.*too many cutbacks"):
        solve(fixture_problem(), FIXTURE_OPTIONS)


def test_time_limit(tmp_path, monkeypatch):
    fake = _script(tmp_path, "sleep 30\n")
    monkeypatch.setenv("LAYERJAM_CCX", str(fake))
    with pytest.raises(SolverError, match="time limit of 0.5 s"):
        solve(fixture_problem(), FeaOptions(mesh_size=8.0, time_limit=0.5))


def test_stopped_run_carries_its_curve(tmp_path, monkeypatch):
    """ccx stopping with an *ERROR after converged increments: a SolverError whose partial result is the curve up
    to there (here the stored run cut after its third load increment, load factor 0.75)."""
    text = (DATA / "two_layers.dat").read_text()
    cut = text.index("and time  0.2000000E+01")
    (tmp_path / "partial.dat").write_text(text[:text.rindex("\n", 0, cut)] + "\n")
    fake = _script(tmp_path, f'cp {tmp_path / "partial.dat"} layerjam.dat\n'
                             'echo " *ERROR: increment size smaller than minimum"\nexit 201\n')
    monkeypatch.setenv("LAYERJAM_CCX", str(fake))
    with pytest.raises(SolverError, match="increment size smaller than minimum") as caught:
        solve(fixture_problem(), FIXTURE_OPTIONS)
    np.testing.assert_allclose(caught.value.partial.load_factor, [0, 0.25, 0.5, 0.75])


def test_whole_increments_of_a_run_stopped_at_any_moment():
    """The .dat of a killed ccx cut before the increment it was writing: at any cut inside the last increment
    (load factor 1.0, its stress table last) the curve ends at 0.75; the whole file is kept whole."""
    text = (DATA / "two_layers.dat").read_text()
    d = deck.write(fixture_problem(), FIXTURE_OPTIONS)
    last = text.rindex("\n", 0, text.index("and time  0.2000000E+01")) + 1
    assert runner.whole_increments(text) == text
    for cut in (last, last + 1, last + 500, len(text) - 40, len(text.rstrip()) - 1):
        kept = runner.whole_increments(text[:cut])
        assert kept == text[:last], cut
        np.testing.assert_allclose(parse.parse(kept, d).load_factor, [0, 0.25, 0.5, 0.75])
    contact_last = text[:text.index(" stresses", last)]  # the contact table of 2.0 may be cut anywhere: dropped
    assert runner.whole_increments(contact_last) == text[:last]
    assert runner.whole_increments(text[:text.index("and time  0.5000000E+00")]) == ""  # nothing to compare


def test_time_limit_keeps_the_curve_written_so_far(tmp_path, monkeypatch):
    """A ccx stopped by `solver.time_limit` after writing three load increments and part of the fourth: a
    SolverError naming the limit whose partial result is the curve to load factor 0.75."""
    text = (DATA / "two_layers.dat").read_text()
    (tmp_path / "partial.dat").write_text(text[:text.index("and time  0.2000000E+01") + 300])
    fake = _script(tmp_path, f'cp {tmp_path / "partial.dat"} layerjam.dat\nsleep 30\n')
    monkeypatch.setenv("LAYERJAM_CCX", str(fake))
    with pytest.raises(SolverError, match="time limit of 1 s") as caught:
        solve(fixture_problem(), dataclasses.replace(FIXTURE_OPTIONS, time_limit=1.0))
    np.testing.assert_allclose(caught.value.partial.load_factor, [0, 0.25, 0.5, 0.75])
    assert caught.value.load_factor == 0.75
