"""The compiled kernels of the layer-wise model (`layers/kernels.py`) against their numpy twins, to 1e-12, and the
solver's answer with and without them."""

import numpy as np
import pytest

import layerjam as lj
from layerjam.layers import LayersOptions, kernels, output
from layerjam.layers.banded import Factor
from layerjam.layers.solver import Solver

COMPILED = kernels.compiled()
needs_numba = pytest.mark.skipif(COMPILED is None, reason="numba is not installed (the extra 'fast')")
FEA = dict(length=40.0, width=20.0, height=5.0, youngs_modulus=300.0)


def cantilever(layers=6, **loads):
    beam = lj.Beam(layers=layers, friction=0.5, **FEA)
    return lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(**(loads or {"tip_force": (0.0, -5.5)})))


def close(a, b, rtol=1e-12):
    """a equals b to rtol of b's largest magnitude."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and np.max(np.abs(a - b), initial=0.0) <= rtol * np.max(np.abs(b), initial=1e-300)


def solver_with_slip():
    """A `Solver` after a solve to beyond first slip: displacements, plastic slip and a mixed stick set."""
    run = Solver(cantilever(), LayersOptions(geometry="small", elements=30))
    rng = np.random.default_rng(3)
    u = run.solve_tangent(np.zeros(len(run.gp), np.int8), run.force) * 3.0 * run.first_slip_factor()
    run.gp = 0.3 * rng.standard_normal(run.gp.size) * np.max(np.abs(run.slip_op @ u))
    return run, u


@needs_numba
def test_interface_and_bulk_product_equal_their_numpy_twins():
    run, u = solver_with_slip()
    cols, vals = run.slip_rows
    args = (u, cols, vals, run.gp, run.kt, run.cap, run.weight, u.size)
    compiled, twin = COMPILED.interface(*args), kernels.NUMPY.interface(*args)
    assert 0 < np.count_nonzero(twin[3]) < twin[3].size  # some points slip, some stick
    slip = np.max(np.sum(np.abs(vals * u[cols]), axis=1))  # g is a difference of terms up to this
    for a, b, scale in zip(compiled, twin, (slip, run.kt * slip, slip, 1.0, np.max(run.weight) * run.kt * slip),
                           strict=True):
        assert a.dtype == b.dtype and np.max(np.abs(a - b)) <= 1e-12 * scale
    assert close(twin[0], run.slip_op @ u, rtol=1e-9) and close(twin[4], run.slip_op_t @ (run.weight * twin[1]))
    own = run.bulk_own
    args = (u, own.indptr, own.indices, own.data, run.chord_elements, run.mesh.le, run.chord_stiffness)
    assert close(COMPILED.bulk_product(*args), kernels.NUMPY.bulk_product(*args))
    assert close(kernels.NUMPY.bulk_product(*args), run.bulk @ u, rtol=1e-9)  # K_bulk, chord mode included


@needs_numba
def test_the_walks_quiet_step_test_equals_its_numpy_twin():
    rng = np.random.default_rng(7)
    cap = np.full(500, 0.05)
    tau = cap * rng.uniform(-1.2, 1.2, cap.size).clip(-1, 1)  # some at ±τ_c
    tau[:3] = 0.0
    rate = rng.standard_normal(cap.size)
    assert np.array_equal(COMPILED.stick_state(tau, cap, 1e-9), kernels.NUMPY.stick_state(tau, cap, 1e-9))
    state = kernels.NUMPY.stick_state(tau, cap, 1e-9)
    assert 0 < np.count_nonzero(state) < state.size
    for direction in (1.0, -1.0):
        compiled = COMPILED.first_hit(tau, cap, rate, 1e4, direction, 1e-9)
        twin = kernels.NUMPY.first_hit(tau, cap, rate, 1e4, direction, 1e-9)
        assert compiled[0] == twin[0] and compiled[1] == pytest.approx(twin[1], rel=1e-12)
    slipping = state != 0
    calm = np.where(slipping, np.sign(tau) * np.abs(rate), rate)  # no slipping point unloads
    assert kernels.NUMPY.first_hit(tau, cap, calm, 1e4, 1.0, 1e-9)[0] is False
    assert COMPILED.first_hit(tau, cap, calm, 1e4, 1.0, 1e-9)[0] is False
    stuck = ~slipping
    expected = np.min(np.maximum((cap - np.sign(calm) * tau) / np.abs(1e4 * calm), 0.0)[stuck])
    assert COMPILED.first_hit(tau, cap, calm, 1e4, 1.0, 1e-9)[1] == pytest.approx(expected, rel=1e-12)


@needs_numba
def test_band_kernels_equal_lapack():
    run, _ = solver_with_slip()
    kd = run.mesh.kd
    lower = COMPILED.lower_band(run.bulk_band, kd)
    assert close(lower, kernels.NUMPY.lower_band(run.bulk_band, kd)) and lower.flags.f_contiguous
    factor = Factor(run.bulk_band + (run.band_map @ np.full(run.gp.size, run.kt)).reshape(run.bulk_band.shape), kd,
                    np.ones(run.gp.size, bool), ValueError)
    rng = np.random.default_rng(5)
    for rhs in (rng.standard_normal(run.mesh.ndof), rng.standard_normal((run.mesh.ndof, 5))):
        assert close(COMPILED.solve(factor.cholesky, rhs), kernels.NUMPY.solve(factor.cholesky, rhs))


@needs_numba
def test_the_tangents_lower_band_equals_the_upper_assembly():
    """`kernels.tangent_lower` (both twins) is the lower band of K_bulk + Σ c·k·bᵀ·b assembled on the upper band."""
    run, _ = solver_with_slip()
    rng = np.random.default_rng(11)
    tangent = run.kt * np.where(rng.uniform(size=run.gp.size) < 0.3, 0.0, 1.0)
    upper = run.bulk_band + (run.band_map @ tangent).reshape(run.bulk_band.shape)
    expected = kernels.NUMPY.lower_band(upper, run.mesh.kd)
    for twin in (COMPILED, kernels.NUMPY):
        lower = twin.tangent_lower(*run.lower_map, tangent)
        assert close(lower, expected) and lower.flags.f_contiguous


def test_woodbury_with_the_kept_load_solve_is_exact():
    """`Factor.solve(fixed=True)` keeps K⁻¹·f for the next stick set: the rate of a changed stick set still
    equals the dense solve of its own tangent."""
    run, _ = solver_with_slip()
    stick = np.ones(run.gp.size, bool)
    band = run.bulk_band + (run.band_map @ (run.kt * stick)).reshape(run.bulk_band.shape)
    factor = Factor(band, run.mesh.kd, stick, ValueError)
    first = factor.solve(stick, run.force, run.slip_rows, run.kt * run.weight, fixed=True)
    changed = stick.copy()
    changed[[2, 9, 40]] = False
    x = factor.solve(changed, run.force, run.slip_rows, run.kt * run.weight, fixed=True)
    dense = (run.bulk + run.slip_op.T @ run.slip_op.multiply((run.weight * run.kt * changed)[:, None])).toarray()
    exact = np.linalg.solve(dense, run.force)
    assert close(x, exact, rtol=1e-9) and not close(first, exact, rtol=1e-6)


def captured_history(problem, options, monkeypatch):
    """The `output.History` of a solve."""
    seen = {}
    result = output.History.result

    def keep(self, info, first_slip):
        seen["history"] = self
        return result(self, info, first_slip)

    monkeypatch.setattr(output.History, "result", keep)
    lj.solve(problem, "layers", options)
    return seen["history"]


@needs_numba
@pytest.mark.parametrize("problem", [
    cantilever(tip_force=(0.3, -5.5), distributed=(0.01, -0.05), tip_moment=2.0),
    lj.load_case("examples/three_point.toml").problem,  # floating sheets: the rigid-mode reaction
])
def test_compiled_fields_equal_the_vectorised_ones(problem, monkeypatch):
    history = captured_history(problem, LayersOptions(geometry="small", elements=40, steps=12), monkeypatch)
    lf = np.array(history.rows["load_factor"])
    compiled, reaction = history.compiled_fields(COMPILED, lf), history.rigid_reaction
    history.rigid_reaction = 0.0
    twin = history.numpy_fields(lf)
    assert set(compiled) == set(twin) == set(kernels.FIELDS)
    for key in twin:
        assert compiled[key].dtype == twin[key].dtype and close(compiled[key], twin[key]), key
    assert reaction == pytest.approx(history.rigid_reaction, rel=1e-9, abs=1e-300)
    assert np.any(twin["state"] != twin["state"][-1, 0])  # the stick/slip states are exercised


@needs_numba
def test_the_numpy_path_gives_the_same_curve(monkeypatch):
    """Without numba (`kernels.compiled()` None) the same answer, to round-off."""
    beam = lj.Beam(layers=6, friction=0.5, **FEA)
    problem = lj.Problem(beam=beam, pressure=0.1, loads=lj.Loads(tip_force=(0.0, -5.5)), path=(0.0, 1.0, 0.0, -1.0))
    options = LayersOptions(geometry="small", elements=60, steps=20)
    fast = lj.solve(problem, "layers", options)
    monkeypatch.setattr(kernels, "compiled", lambda: None)
    plain = lj.solve(problem, "layers", options)
    assert close(fast.deflection, plain.deflection, rtol=1e-9)
    assert close(fast.extras["tau"], plain.extras["tau"], rtol=1e-7)
    assert fast.dissipated[-1] == pytest.approx(plain.dissipated[-1], rel=1e-7)
