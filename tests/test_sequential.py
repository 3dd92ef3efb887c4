"""The sequential-slip model (Caruso et al. 2023) against an independent re-derivation from its stated assumptions:
Euler–Bernoulli groups of stuck sheets sharing one curvature, rigid–plastic interfaces at μp, Jourawski shear
inside each group. The re-derivation below knows nothing of the model's formulas: it superposes the groups' shear
increments at every interface and finds, event by event, the smallest half-load increment that brings a stuck
interface to μp. Also: the corrected w2, the result's deflections at the events, the cantilever reduction, the
unsupported cases, and `layerjam compare` through the command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from layerjam.sequential import SequentialOptions, deflection_increments, event_shears, stage_inertias

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
E, B, D, MU, P, S, L = 1700.0, 60.0, 0.1, 0.55, 0.068, 100.0, 180.0  # Caruso's paper strip
EVEN = range(4, 22, 2)


def superposition(n, delta=D, width=B, mu_p=MU * P):
    """(half-load increments ΔQ_i, Σ b·t³/12 of the groups that carry them, interfaces y that slip at each event)."""
    h = n * delta
    y = -h / 2 + delta * np.arange(1, n)
    tau = np.zeros(n - 1)
    slipped = np.zeros(n - 1, dtype=bool)
    steps, inertias, events = [], [], []
    while not slipped.all():
        cuts = [-h / 2, *y[slipped], h / 2]
        groups = list(zip(cuts[:-1], cuts[1:], strict=True))
        total = sum(width * (top - bottom) ** 3 / 12 for bottom, top in groups)
        rate = np.zeros(n - 1)  # Δτ per unit ΔQ at each interface
        for bottom, top in groups:
            inside = (y > bottom + 1e-9 * h) & (y < top - 1e-9 * h)
            centre, yi = (bottom + top) / 2, y[inside]
            first_moment = width * (top - yi) * ((top + yi) / 2 - centre)  # of the group's part above y
            share = width * (top - bottom) ** 3 / 12 / total  # common curvature: ΔQ_g = ΔQ·I_g/ΣI
            rate[inside] = share * first_moment / ((width * (top - bottom) ** 3 / 12) * width)  # Jourawski
        stuck = ~slipped & (rate > 0)
        need = np.full(n - 1, np.inf)
        need[stuck] = (mu_p - tau[stuck]) / rate[stuck]
        dq = need.min()
        hit = need <= dq * (1 + 1e-9)
        tau = np.where(slipped, tau, tau + dq * rate)
        slipped |= hit
        steps.append(dq)
        inertias.append(total)
        events.append(y[hit])
    return np.array(steps), np.array(inertias), events


@pytest.mark.parametrize("n", EVEN)
def test_event_loads_are_the_superposition_and_slip_spreads_pair_by_pair_from_the_centre(n):
    steps, _, events = superposition(n)
    assert event_shears(n, MU * P * B * D) == pytest.approx(steps, rel=1e-10)
    assert np.allclose(events[0], [0.0], atol=1e-12)
    for i, ys in enumerate(events[1:], start=1):
        assert np.allclose(np.sort(ys), [-i * D, i * D], atol=1e-12)


@pytest.mark.parametrize("n", EVEN)
def test_first_two_event_loads_by_hand(n):
    """F0: (3/2)Q/(bh) = μp at mid-height. F1: at y = δ the stage-0 parabola μp(1 − 4δ²/h²) plus the top group's
    parabola (3ΔQ/2bh)(1 − 16(δ − h/4)²/h²) (each group of height h/2 carries ΔQ/2) reaches μp."""
    h, mu_p = n * D, MU * P
    f0 = mu_p * 2 * B * h / 3
    existing = mu_p * (1 - 4 * D**2 / h**2)
    per_unit = 3 / (2 * B * h) * (1 - 16 * (D - h / 4) ** 2 / h**2)
    f1 = (mu_p - existing) / per_unit
    assert event_shears(n, mu_p * B * D)[:2] == pytest.approx([f0, f1], rel=1e-12)


def increments_by_superposition(n, factor=192, modulus=E):
    """Mid-span deflection increments 2ΔQ·S³/(c·E·ΣI): c = 48 before the first slip, then `factor`."""
    steps, inertias, _ = superposition(n)
    c = np.where(np.arange(len(steps)) == 0, 48, factor)
    return 2 * steps * S**3 / (c * modulus * inertias)


@pytest.mark.parametrize("n", EVEN)
def test_deflection_increments_are_the_superposition(n):
    scale = MU * P * S**3 / (E * D**2)
    assert deflection_increments(n, scale) == pytest.approx(increments_by_superposition(n), rel=1e-10)
    assert stage_inertias(n, B, D)[:-1] == pytest.approx(superposition(n)[1], rel=1e-12)
    assert stage_inertias(n, B, D)[-1] == pytest.approx(n * B * D**3 / 12)


@pytest.mark.parametrize("n", [6, 8, 12, 20])
def test_w2_has_3_in_its_denominator_not_the_published_6(n):
    scale = MU * P * S**3 / (E * D**2)
    corrected = scale / (3 * n * (n**2 - 6 * n + 8))
    published = scale / (6 * n * (n**2 - 6 * n + 8))
    independent = increments_by_superposition(n)[2]
    assert deflection_increments(n, scale)[2] == pytest.approx(corrected, rel=1e-12)
    assert independent == pytest.approx(corrected, rel=1e-10)
    assert abs(published / independent - 1) > 0.4  # the misprint is a factor 2


def caruso(n=20, force=-12.0, span=S, length=L, **options):
    beam = lj.Beam(length=length, width=B, height=n * D, layers=n, youngs_modulus=E, friction=MU)
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(force=force), support=lj.ThreePointBending(span=span))
    return lj.solve(problem, "sequential", SequentialOptions(**options))


@pytest.mark.parametrize("overhangs, factor", [("clamps", 192), ("supports", 48)])
@pytest.mark.parametrize("n", [4, 10, 20])
def test_result_deflection_at_each_event_and_the_free_sheets_after(n, overhangs, factor):
    steps, _, _ = superposition(n)
    r = caruso(n, force=-2.2 * 2 * steps.sum(), overhangs=overhangs)
    events = 2 * np.cumsum(steps)
    assert r.first_slip == pytest.approx(2 * steps[0], rel=1e-12)  # 2·F0, the machine force
    assert r.extras["event_loads_N"] == pytest.approx(events, rel=1e-10)
    expected = np.cumsum(increments_by_superposition(n, factor))
    at_events = [r.deflection[np.argmin(np.abs(r.load - f))] for f in events]
    assert at_events == pytest.approx(expected, rel=1e-10)  # mid-span, through the fields x, y
    free = factor * E * n * B * D**3 / 12 / S**3
    slope = (r.load[-1] - events[-1]) / (r.deflection[-1] - expected[-1])
    assert slope == pytest.approx(free, rel=1e-10)
    assert r.fields["state"][-1].max() == 2 and r.fields["state"][1].max() == 0


def test_deflection_line_after_first_slip_keeps_the_overhangs_flat_with_clamps():
    r = caruso(force=-12.0, points=0)
    first = np.argmin(np.abs(r.load - r.first_slip))
    for k in (first, -1):  # the overhang end rises by its stage-0 amount only
        end = r.displacement_at(0.0)[1][k]
        assert end == pytest.approx(r.displacement_at(0.0)[1][first], rel=1e-12)
    assert r.fields["state"][-1][r.s < 40.0].max() == 0  # overhangs assumed stuck
    # the span bends as a clamped–clamped beam: w(S/4)/w(S/2) = 4x²(3S − 4x)/S³ = 1/2 at x = S/4
    change = [r.displacement_at(s)[1][-1] - r.displacement_at(s)[1][first] for s in (40.0 + S / 4, 90.0)]
    assert change[0] / change[1] == pytest.approx(0.5, rel=1e-4)


def cantilever(n, tip=-1.0, length=L / 2, **options):
    beam = lj.Beam(length=length, width=B, height=n * D, layers=n, youngs_modulus=E, friction=MU)
    problem = lj.Problem(beam=beam, pressure=P, loads=lj.Loads(tip_force=(0.0, tip)))
    return lj.solve(problem, "sequential", SequentialOptions(**options))


def test_cantilever_reduction_events_and_increments():
    n, length = 10, 90.0
    steps, inertias, _ = superposition(n)
    r = cantilever(n, tip=-1.5 * steps.sum(), length=length)
    assert r.extras["event_loads_N"] == pytest.approx(np.cumsum(steps), rel=1e-10)
    expected = np.cumsum(steps * length**3 / (3 * E * inertias))
    assert r.extras["event_deflections_mm"] == pytest.approx(expected, rel=1e-10)
    at_events = [r.deflection[np.argmin(np.abs(r.load - f))] for f in np.cumsum(steps)]
    assert at_events == pytest.approx(expected, rel=1e-10)


def test_two_sheet_cantilever_is_the_rigid_plastic_closed_form():
    r = cantilever(2, tip=-1.0, length=100.0)
    mpb, ps = MU * P * B * D, 2 / 3 * MU * P * B * 2 * D
    after = r.load > ps * (1 + 1e-9)
    assert r.first_slip == pytest.approx(ps)
    assert np.allclose(r.deflection[after], (r.load[after] - mpb) * 100.0**3 / (3 * E * 2 * B * D**3 / 12))


def test_three_point_without_overhangs_is_two_half_span_cantilevers():
    n = 12
    bending = caruso(n, force=-4.0, span=S, length=S, overhangs="supports")
    half = cantilever(n, tip=-2.0, length=S / 2)
    assert bending.deflection == pytest.approx(half.deflection, rel=1e-10)
    assert bending.load == pytest.approx(2 * half.load, rel=1e-12)


def test_plane_strain_stiffens_by_one_over_one_minus_nu_squared():
    plain, strain = caruso(), caruso(plane_strain=True, poisson_ratio=0.3)
    assert strain.first_slip == plain.first_slip
    assert strain.deflection[1:] == pytest.approx(plain.deflection[1:] * (1 - 0.3**2), rel=1e-12)


@pytest.mark.parametrize("make, match", [
    (lambda: caruso(n=19), "odd number of layers"),
    (lambda: caruso(span=S, length=S), "overhangs"),
    (lambda: lj.solve(lj.Problem(beam=lj.Beam(L, B, 2.0, 20, E, MU), pressure=P, loads=lj.Loads(force=-1.0),
                                 support=lj.FourPointBending(span=S, load_span=40.0)), "sequential"), "four_point"),
    (lambda: lj.solve(lj.Problem(beam=lj.Beam(L, B, 2.0, 20, E, MU), pressure=P,
                                 loads=lj.Loads(points=(lj.PointLoad(90.0, (0.0, -1.0)),)),
                                 support=lj.Clamped(span=S)), "sequential"), "clamped"),
    (lambda: lj.solve(lj.Problem(beam=lj.Beam(L, B, 2.0, 20, E, MU), pressure=P, loads=lj.Loads(force=-1.0),
                                 support=lj.ThreePointBending(span=S), path=(0, 1, 0)), "sequential"), "reversals"),
    (lambda: lj.solve(lj.Problem(beam=lj.Beam(90.0, B, 2.0, 20, E, MU), pressure=P,
                                 loads=lj.Loads(distributed=(0.0, -0.01))), "sequential"), "distributed"),
])
def test_what_the_model_does_not_cover_is_an_unsupported_feature_with_a_hint(make, match):
    with pytest.raises(lj.UnsupportedFeatureError, match=match) as info:
        make()
    assert "; " in str(info.value) and "\n" not in str(info.value)


def test_compare_on_the_command_line_lists_both_peer_models(tmp_path):
    out = tmp_path / "cmp"
    proc = subprocess.run([sys.executable, "-m", "layerjam.cli", "compare", str(EXAMPLES / "three_point_caruso.toml"),
                           "--models", "classic,sequential", "--out", str(out), "--no-figures"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    table = (out / "comparison.txt").read_text().splitlines()
    assert "classic" in table[0] and "sequential" in table[0]
    rows = {float(line.split()[0]): line for line in table[2:-1]}
    assert set(rows) == {4.5, 6.3, 7.2, 8.1, 9.0}  # the machine force, N
    assert "+0.00 %" in rows[4.5]  # both jammed below the first slip (5.98 N): 48·E·I_j/S³
    assert (out / "classic-bounds_curve.csv").exists() and (out / "sequential-slip_curve.csv").exists()


def test_validation_report_has_peer_rows_where_they_apply_and_a_note_where_not(tmp_path, monkeypatch):
    from layerjam import validate
    from layerjam.cases import paper_fea
    from layerjam.validate_cases import Case, Variant, caruso_case

    peers = [Variant("classic bounds", "classic", {}), Variant("sequential (Caruso 2023)", "sequential", {})]
    odd = Case("fea_n25", "FEA case, n = 25", paper_fea(25, 5.5), (3.0, 5.5))
    monkeypatch.setattr(validate, "variants", lambda quick, tag="", layers=10: peers)
    monkeypatch.setattr(validate, "cases", lambda quick: [odd, caruso_case()])
    text = validate.run_validation(tmp_path, quick=True, log=lambda message: None).read_text()
    caruso = text.split("## Caruso")[1]
    assert "| classic bounds |" in caruso and "| sequential (Caruso 2023) |" in caruso
    assert "6 N (half slipping)" in caruso  # Q = F/2 = 3 N just above Q_slip = 2.992 N
    n25 = text.split("## FEA case, n = 25")[1].split("## ")[0]
    assert "| classic bounds |" in n25 and "| sequential" not in n25
    assert "Not solved, does not apply: sequential (Caruso 2023): model 'sequential' does not support an odd" in n25
