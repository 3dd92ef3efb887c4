"""The demo's speed-ups give the same outputs: CSV columns formatted at once have the text of one number at a time,
refined curves split wide steps in one re-solve, and each case's note on deflections beyond L/2 is true for its
rows."""

import csv
import math

import numpy as np

import layerjam as lj
from layerjam import compare, demo, export
from layerjam.cljm import CljmOptions


def _one_at_a_time(path, header, rows):
    """The CSV writer before the speed-up: each number formatted alone."""
    def cell(value):
        if isinstance(value, int | np.integer):
            return str(int(value))
        value = float(value)
        return "" if math.isnan(value) else f"{value:.10g}"

    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in rows:
            writer.writerow([cell(v) for v in row])


def test_csv_columns_have_the_text_of_one_number_at_a_time(tmp_path, monkeypatch):
    floats = np.array([0.0, -0.0, 0.1, -1.5e-300, 123456789012.5, 1 / 3, np.nan, np.inf, -np.inf, 2.0, 1e16, -7e-5])
    ints = np.arange(len(floats), dtype=np.int32) - 3
    states = np.array([0, 1, 2] * 4)
    monkeypatch.setattr(export, "CSV_BLOCK", 5)  # blocks that do not divide the rows
    export._write_csv(tmp_path / "fast.csv", ("i", "x", "state", "y"), (ints, floats, states, floats[::-1]))
    _one_at_a_time(tmp_path / "slow.csv", ("i", "x", "state", "y"), zip(ints, floats, states, floats[::-1],
                                                                          strict=True))
    assert (tmp_path / "fast.csv").read_bytes() == (tmp_path / "slow.csv").read_bytes()
    assert b"\r\n-3,0,0,-7e-05\r\n" in (tmp_path / "fast.csv").read_bytes()
    assert b"\r\n3,,0,0.3333333333\r\n" in (tmp_path / "fast.csv").read_bytes()  # NaN is an empty cell


def test_result_files_match_the_row_by_row_writer(tmp_path):
    problem = lj.paper_fea(10, 5.5, stations=(1.0, 10.0), profile_load_factors=(0.5, 1.0))
    result = lj.solve(problem, "cljm", CljmOptions(geometry="small", sections=41))
    assert result.profiles and "state" in result.fields
    export.write_curve(result, tmp_path / "curve.csv")
    export.write_profiles(result, tmp_path / "profiles.csv")
    export.write_fields(result, tmp_path / "fields.csv")
    dissipated = result.dissipated if result.dissipated is not None else np.full(result.steps, np.nan)
    _one_at_a_time(tmp_path / "curve_ref.csv", export.CURVE_COLUMNS, zip(
        range(result.steps), result.load_factor, result.load, result.deflection, result.load, result.tip_dx,
        result.tip_dy, result.deflection, dissipated, strict=True))
    _one_at_a_time(tmp_path / "profiles_ref.csv", export.PROFILE_COLUMNS, (
        (p.step, p.s, p.load_factor, y, t, s) for p in result.profiles for y, t, s in zip(p.y, p.tau, p.sigma,
                                                                                           strict=True)))
    names = [n for n in export.FIELD_UNITS if n in result.fields]
    header = ["step", "load_factor", "s_mm"] + [f"{n}_{export.FIELD_UNITS[n]}".rstrip("_") for n in names]
    _one_at_a_time(tmp_path / "fields_ref.csv", header, (
        (k, result.load_factor[k], result.s[i], *(result.fields[n][k, i] for n in names))
        for k in range(result.steps) for i in range(len(result.s))))
    for name in ("curve", "profiles", "fields"):
        assert (tmp_path / f"{name}.csv").read_bytes() == (tmp_path / f"{name}_ref.csv").read_bytes(), name


def test_wide_steps_are_split_into_as_many_parts_as_their_deflection_change_needs():
    load_factor = np.array([0.0, 0.5, 0.6, 1.0])
    deflection = np.array([0.0, 1.0, 1.1, 4.3])  # chord 1: the first step is not wide, the last is 3.2 chords
    levels = compare.split_levels(load_factor, deflection, chord=1.0)
    parts = math.ceil(compare.SPLIT_MARGIN * 3.2)
    assert np.allclose(levels, 0.6 + 0.4 * np.arange(1, parts) / parts)
    assert compare.split_levels(load_factor, deflection, chord=3.2).size == 0
    wide = compare.split_levels(load_factor, np.array([0.0, 1.2, 1.3, 1.4]), chord=1.0)
    assert np.allclose(wide, [0.25])  # just past the chord: halved


def test_refined_curve_is_within_the_chord_tolerance_after_one_re_solve(monkeypatch):
    problem = lj.paper_fea(10, 5.5)
    result = lj.solve(problem, "layers", lj.models.get("layers").options_type(geometry="small"))
    solves = []
    real = lj.models.get

    class Counted:
        def __init__(self, name):
            self.model = real(name)

        def solve(self, problem, options):
            solves.append(problem)
            return self.model.solve(problem, options)

    monkeypatch.setattr(lj.models, "get", Counted)
    curve = compare.refined(result)
    jumps = np.abs(np.diff(curve.deflection)) / np.max(np.abs(curve.deflection))
    assert np.max(jumps) <= compare.CHORD_TOLERANCE and len(solves) == 1  # halving took 4 re-solves here


def test_a_cantilever_case_without_large_rows_says_how_to_get_them():
    result = lj.solve(lj.paper_fea(10, 5.5), "cljm", CljmOptions(geometry="small", sections=41))
    note = demo.limit_note([result], 20.0)
    assert note.startswith("no row is in large geometry (solve with geometry = \"large\"") and "20 mm" in note


def test_the_note_without_large_rows_names_the_models_that_have_large_geometry():
    """Rows all in small geometry: the note names the models with large geometry for the case, or says none has."""
    import layerjam as lj

    beam = lj.Beam(length=100, width=20, height=3, layers=6, youngs_modulus=2000, friction=0.35)
    tip = lj.Loads(tip_force=(0.0, -1.0))
    for support, loads, words in ((lj.Cantilever(), tip, "geometry = \"large\" (cljm, layers, calculix)"),
                                  (lj.Clamped(), lj.Loads(points=(lj.PointLoad(50, (0, -1.0)),)),
                                   "no model here has large geometry for support.type = \"clamped\"")):
        small = lj.solve(lj.Problem(beam=beam, pressure=0.06, loads=loads, support=support), "cljm",
                         {"geometry": "small"})
        assert words in demo.limit_note([small], 50.0), support
