"""CalculiX model against beam theory limits and the independent CalculiX reference curve (needs ccx)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import layerjam as lj
from layerjam.fea import FeaOptions, deck, parse, runner, solve

pytestmark = [pytest.mark.ccx, pytest.mark.skipif(
    shutil.which("ccx") is None and shutil.which("ccx_2.20") is None,
    reason="CalculiX ccx not installed (apt-get install calculix-ccx)")]

REFERENCE = Path(__file__).resolve().parent / "data" / "reference"
E, L, B, NU = 300.0, 40.0, 20.0, 0.3


def timoshenko(force: float, height: float) -> float:
    """Tip deflection F·L³/(3·E·I) + F·L/(κ·G·A) of a solid cantilever, mm (κ = 5/6, G = E/(2(1 + ν)))."""
    inertia = B * height**3 / 12
    shear = force * L / (5 / 6 * E / (2 * (1 + NU)) * B * height)
    return force * L**3 / (3 * E * inertia) + shear


def test_solid_limit():
    """μ·p far above the interface shear: the stack is one beam, F·L³/(3EI) plus the Timoshenko shear term."""
    beam = lj.Beam(length=L, width=B, height=5.0, layers=2, youngs_modulus=E, friction=50.0)
    problem = lj.Problem(beam=beam, pressure=1.0, loads=lj.Loads((0.0, -1.0)))
    seen = []
    result = solve(problem, FeaOptions(mesh_size=1.0), progress=lambda a, message: seen.append((a, message)))
    assert result.tip_deflection[-1] == pytest.approx(timoshenko(1.0, 5.0), rel=0.02)
    assert seen and all(0 <= a <= 1 for a, _ in seen) and "increments" in seen[-1][1]
    assert not result.flags
    assert np.nanmax(result.extras["friction_ratio"]) < 0.5


def test_independent_layers_limit_and_deformed_geometry_guard():
    """μ = 0: n free layers, n·b·δ³/12; without stiffness scaling ccx's deformed-geometry contact stiffens it."""
    beam = lj.Beam(length=L, width=B, height=3.0, layers=3, youngs_modulus=E, friction=0.0)
    problem = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads((0.0, -0.3)))
    free = 0.3 * L**3 / (3 * E * beam.free_layers_inertia)
    result = solve(problem, FeaOptions(mesh_size=2.0))
    assert result.tip_deflection[-1] == pytest.approx(free, rel=0.03)
    assert np.all(result.fields["state"][-1][1:] == lj.result.FULL_SLIPPING)
    assert np.isnan(result.extras["friction_ratio"]).all()
    unscaled = solve(problem, FeaOptions(mesh_size=2.0, stiffness_scale=1.0))
    assert unscaled.tip_deflection[-1] < 0.5 * free
    assert any("stiffness_scale" in flag for flag in unscaled.flags)


def test_single_layer_plane_stress_matches_beam_theory():
    """One sheet (the deck writer supports n = 1; Beam itself needs n ≥ 2): Euler–Bernoulli within 1 %."""
    beam = lj.Beam(length=L, width=B, height=1.0, layers=2, youngs_modulus=E, friction=0.5)
    object.__setattr__(beam, "layers", 1)
    problem = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads((0.0, -0.05)))
    d = deck.write(problem, FeaOptions(mesh_size=1.0))
    out = runner.run(d.text, d.load_factor, time_limit=60)
    parsed = parse.parse(out.dat, d)
    bending = 0.05 * L**3 / (3 * E * beam.solid_inertia)
    assert -parsed.tip_dy[-1] == pytest.approx(bending, rel=0.01)
    assert -parsed.tip_dy[-1] == pytest.approx(timoshenko(0.05, 1.0), rel=0.002)


def test_unloading_path_and_profiles():
    """A load–unload–reload path: elastic unloading, reloading returns to the same point, profiles on request."""
    problem = lj.paper_fea(layers=4, tip_force=4.0, path=(0, 1, 0.25, 1), stations=(1.0, 20.0),
                           profile_load_factors=(0.5,))
    result = solve(problem, FeaOptions(mesh_size=2.0, max_increment=0.1))
    lf, d = result.load_factor, result.tip_deflection
    peak, last = np.flatnonzero(lf == 1.0)[[0, -1]]
    valley = int(np.flatnonzero(lf == 0.25)[-1])
    assert last == len(lf) - 1 and d[last] == pytest.approx(d[peak], rel=1e-3)
    # unloading to 0.25 leaves more than the loading branch's deflection there (slip is irreversible)
    assert d[valley] > 1.2 * np.interp(0.25, lf[:peak + 1], d[:peak + 1])
    assert len(result.profiles) == 6 and not result.flags
    p = result.profile(20.0, 0.5)
    assert np.mean(p.tau) * B * 5.0 == pytest.approx(2.0, rel=0.03)


@pytest.mark.slow
def test_paper_case_n10_against_reference_curve():
    """The paper FEA case, n = 10, coarse mesh (2 mm, one element per 4 of the reference's 0.5 mm), against the
    independent CalculiX curve at 1–4 N, before and through slip: within 0.6 % (measured −0.31 to −0.37 %; the
    1 mm mesh before; about 30 s alone on this machine)."""
    path = REFERENCE / "calculix_paper_fea_n10.csv"
    ref = np.loadtxt(path, delimiter=",", skiprows=1)
    forces = (1.0, 3.0, 3.5, 3.8, 4.0)
    problem = lj.paper_fea(layers=10, tip_force=4.0, profile_load_factors=tuple(f / 4.0 for f in forces))
    result = solve(problem, FeaOptions(mesh_size=2.0))  # lands on every force: one run
    assert not result.flags
    for force in forces:
        expected = np.interp(force, ref[:, 0], ref[:, 1])
        assert result.deflection_at(force / 4.0, resolve=False) == pytest.approx(expected, rel=0.006), force
