"""The event walk of the small-geometry layer-wise model (`layers/events.py`): it changes the work, not the answer.
No timings: counters only."""

import numpy as np
import pytest

import layerjam as lj
from layerjam.layers import LayersOptions, events, solver

FEA = dict(length=40.0, width=20.0, height=5.0, youngs_modulus=300.0)


def cantilever(layers=10, path=(0.0, 1.0)):
    beam = lj.Beam(layers=layers, friction=0.5, **FEA)
    return lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0.0, -5.5)), path=path)


def without_walk(monkeypatch):
    monkeypatch.setattr(solver, "walk", lambda run, previous, a, b: events.extrapolate(run.u, previous, a, b))


@pytest.mark.parametrize("problem", [cantilever(path=(0.0, 1.0, 0.0, -1.0, 0.5)),
                                     lj.load_case("examples/three_point.toml").problem])
def test_the_walk_leaves_the_answer_unchanged(problem, monkeypatch):
    """Same curve, tractions and friction work with and without the walk (both are backward-Euler steps solved to
    the Newton tolerance)."""
    options = LayersOptions(geometry="small", elements=120, steps=20)
    walked = lj.solve(problem, "layers", options)
    without_walk(monkeypatch)
    plain = lj.solve(problem, "layers", options)
    scale = np.max(np.abs(plain.deflection))
    assert np.max(np.abs(walked.deflection - plain.deflection)) <= 1e-7 * scale
    assert np.max(np.abs(walked.extras["tau"] - plain.extras["tau"])) <= 1e-6 * 0.05
    assert walked.dissipated[-1] == pytest.approx(plain.dissipated[-1], rel=1e-6)
    assert np.array_equal(walked.extras["slipping"], plain.extras["slipping"])


def test_a_cantilever_slips_interface_by_interface_one_factorisation_each(monkeypatch):
    """Uniform shear: the n − 1 interfaces slip in mirrored pairs (5 events for n = 10 … 5.5 N beyond full slip,
    plus the all-stick factor); each event costs one factorisation, a step without one costs no Newton iteration.
    Without the walk Newton needs more of both."""
    problem = cantilever()
    options = LayersOptions(geometry="small", elements=200, steps=100)
    walked = lj.solve(problem, "layers", options).info
    without_walk(monkeypatch)
    plain = lj.solve(problem, "layers", options).info
    assert walked["factorisations"] <= 5 + 1 + 2
    assert walked["newton_iterations"] <= 2 * 5
    assert plain["factorisations"] > walked["factorisations"] and plain["newton_iterations"] > 2 * 5


def test_unloading_reuses_the_all_stick_factor():
    """0 → 1 → 0: the unloading stack sticks everywhere, the first factor serves it again."""
    options = LayersOptions(geometry="small", elements=200, steps=50)
    loaded = lj.solve(cantilever(), "layers", options).info
    cycled = lj.solve(cantilever(path=(0.0, 1.0, 0.0)), "layers", options).info
    assert cycled["factorisations"] == loaded["factorisations"]


def test_default_mesh_of_a_clamped_span_meets_the_closed_form():
    """Clamped at both ends, central force, full jamming (μ = 1e4): the default mesh (200 elements) within 0.03 % of
    F·L³/(192·EI), EI = E·b·h³/12, and above it (the stick law's compliance, about 0.012 %; the chord-free element
    adds none: the old one was 0.80 % off with 224 elements, 0.21 % with 448)."""
    problem = lj.load_case("examples/clamped.toml").problem
    beam = lj.Beam(length=100.0, width=20.0, height=5.0, layers=10, youngs_modulus=755.0, friction=1e4)
    problem = lj.Problem(beam=beam, pressure=problem.pressure, loads=problem.loads, support=problem.support)
    options = LayersOptions(geometry="small", steps=2)
    assert options.element_count(problem) == 200
    stiffness = 5.0 / abs(lj.solve(problem, "layers", options).deflection[-1])
    closed = 192 * 755.0 * 20.0 * 5.0**3 / 12 / 100.0**3
    assert 0 < closed / stiffness - 1 <= 3e-4
