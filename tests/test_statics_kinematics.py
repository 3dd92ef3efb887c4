"""Statics of every support and the elastic line against closed forms (Euler–Bernoulli, small deflections)."""

import numpy as np
import pytest

import layerjam as lj
from layerjam.kinematics import elastic_line, elastic_redundants
from layerjam.statics import statics

BEAM = lj.Beam(length=180.0, width=60.0, height=2.0, layers=20, youngs_modulus=1700.0, friction=0.55)
EI = BEAM.youngs_modulus * BEAM.solid_inertia
S = np.linspace(0.0, 180.0, 3601)  # 0.05 mm sections: nodes at the supports and noses below


def line(support, loads):
    problem = lj.Problem(beam=BEAM, pressure=0.068, loads=loads, support=support)
    forces = statics(problem, S)
    r = elastic_redundants(forces, np.full_like(S, 1 / EI), support, BEAM)
    n, q, m = forces.combined(r)
    theta, w = elastic_line(S, m / EI, support, BEAM)
    return forces, (n, q, m), theta, w


def at(w, x):
    return float(np.interp(x, S, w))


def test_three_point_bending_with_overhangs():
    span, force = 100.0, -5.0
    forces, (_, q, m), _, w = line(lj.ThreePointBending(span=span), lj.Loads(force=force))
    assert at(w, 90.0) == pytest.approx(force * span**3 / (48 * EI), rel=1e-5)  # 48EI/S³
    assert at(m, 90.0) == pytest.approx(-force * span / 4, rel=1e-9)  # sagging: M > 0
    assert at(q, 60.0) == pytest.approx(-force / 2) and at(q, 120.0) == pytest.approx(force / 2)
    assert np.allclose(m[S < 40.0], 0, atol=1e-12) and np.allclose(q[S < 40.0], 0, atol=1e-12)  # free overhangs
    assert sum(r[2] for r in forces.reactions) == pytest.approx(-force)
    assert np.allclose(np.gradient(m, S)[(S > 41) & (S < 89)], q[(S > 41) & (S < 89)])  # dM/ds = Q


def test_four_point_bending():
    span, load_span, force = 100.0, 40.0, -5.0
    a = (span - load_span) / 2
    _, (_, _, m), _, w = line(lj.FourPointBending(span=span, load_span=load_span), lj.Loads(force=force))
    assert at(w, 90.0) == pytest.approx(force * a * (3 * span**2 - 4 * a**2) / (48 * EI), rel=1e-5)
    assert at(m, 80.0) == pytest.approx(-force / 2 * a, rel=1e-9)  # constant moment between the noses


def test_simply_supported_point_load_off_centre():
    force, at_s = -2.0, 30.0  # 30 mm from the left end of a 180 mm beam on its full length
    _, _, _, w = line(lj.SimplySupported(), lj.Loads(points=(lj.PointLoad(at_s, (0.0, force)),)))
    a, b = at_s, 180.0 - at_s
    assert at(w, at_s) == pytest.approx(force * a**2 * b**2 / (3 * EI * 180.0), rel=1e-5)


def test_clamped_point_load_and_distributed_loads():
    span = 100.0
    _, (_, _, m), theta, w = line(lj.Clamped(span=span), lj.Loads(points=(lj.PointLoad(90.0, (0.0, -2.0)),)))
    assert at(w, 90.0) == pytest.approx(-2.0 * span**3 / (192 * EI), rel=1e-5)
    assert at(theta, 40.0) == pytest.approx(0.0, abs=1e-12) and at(theta, 140.0) == pytest.approx(0.0, abs=1e-12)
    assert at(m, 40.0) == pytest.approx(2.0 * span / 8 * -1, rel=1e-6)  # hogging support moment −FS/8
    assert np.all(w[(S < 40.0) | (S > 140.0)] == 0) and np.all(theta[(S < 40.0) | (S > 140.0)] == 0)  # held overhangs
    assert at(w, 140.0) == pytest.approx(0.0, abs=1e-9 * abs(at(w, 90.0)))
    q = -0.01
    _, _, _, w = line(lj.SimplySupported(), lj.Loads(distributed=(0.0, q)))
    assert at(w, 90.0) == pytest.approx(5 * q * 180.0**4 / (384 * EI), rel=1e-5)
    _, _, _, w = line(lj.Clamped(), lj.Loads(distributed=(0.0, q)))
    assert at(w, 90.0) == pytest.approx(q * 180.0**4 / (384 * EI), rel=1e-5)


def test_cantilever_statics_equal_the_large_geometry_forces_on_the_straight_shape():
    from layerjam.statics import internal_forces

    loads = lj.Loads(tip_force=(0.3, -2.0), distributed=(0.0, -0.01), tip_moment=5.0)
    problem = lj.Problem(beam=BEAM, pressure=0.068, loads=loads)
    forces = statics(problem, S)
    zero = np.zeros_like(S)
    n, q, m = internal_forces(S, zero, S, zero, loads, 1.0, loads.distributed_at(S))
    assert np.allclose(forces.N, n) and np.allclose(forces.Q, q) and np.allclose(forces.M, m)
    _, w = elastic_line(S, forces.M / EI, problem.support, BEAM)
    assert w[-1] == pytest.approx(-2.0 * 180.0**3 / (3 * EI) - 0.01 * 180.0**4 / (8 * EI) + 5.0 * 180.0**2 / (2 * EI),
                                  rel=1e-5)


@pytest.mark.parametrize("case", [
    (lj.ThreePointBending(span=200.0), lj.Loads(force=-1.0), "support.span"),
    (lj.FourPointBending(span=100.0, load_span=120.0), lj.Loads(force=-1.0), "support.load_span"),
    (lj.SimplySupported(span=100.0), lj.Loads(points=(lj.PointLoad(20.0, (0.0, -1.0)),)), "load.point_forces[0].at"),
    (lj.ThreePointBending(), lj.Loads(tip_force=(0.0, -1.0)), "load.tip_force"),
    (lj.Cantilever(), lj.Loads(force=-1.0), "load.force"),
])
def test_bad_support_input_names_the_key(case):
    support, loads, key = case
    with pytest.raises(lj.InputError) as info:
        lj.Problem(beam=BEAM, pressure=0.068, loads=loads, support=support)
    assert str(info.value).startswith(key)
