"""The CLJM section law (Eq. 3–9): equilibrium of τ with Q in every state, y_s(Q), the paper's numbers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import exact_integral
from layerjam.cljm.section import SectionLaw
from layerjam.result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING

FEA10 = SectionLaw(width=20, height=5, layers=10, friction=0.5, pressure=0.1)
FEA25 = SectionLaw(width=20, height=5, layers=25, friction=0.5, pressure=0.1)
EXPERIMENT = SectionLaw(width=20, height=5, layers=20, friction=0.55, pressure=0.06)


def shear_resultant(law: SectionLaw, q: float) -> float:
    y_s = float(law.slip_boundary(q))
    return exact_integral(lambda y: law.shear_stress(q, y) * law.width, -law.height / 2, law.height / 2,
                          breaks=(-y_s, y_s))


def test_paper_values():
    assert FEA10.q_slip == pytest.approx(3.3333, abs=1e-4)
    assert FEA10.q_max == pytest.approx(4.5185, abs=1e-4)
    assert FEA25.q_max == pytest.approx(4.8028, abs=1e-4)
    assert float(FEA10.slip_boundary(4.0)) == pytest.approx(1.3956, abs=1e-4)
    assert EXPERIMENT.q_slip == pytest.approx(2.2, abs=1e-4)
    assert EXPERIMENT.q_max == pytest.approx(3.1379, abs=1e-4)
    assert FEA10.q_admissible == pytest.approx(4.6667, abs=1e-4)
    assert FEA25.q_admissible == pytest.approx(4.8667, abs=1e-4)


@pytest.mark.parametrize("q", [0.0, 1.0, 3.0, 3.3333333333333335, 4.0, 4.5185185185185185, 4.6, 5.5, 9.0])
def test_shear_integrates_to_q(q):
    for sign in (1, -1):
        assert shear_resultant(FEA10, sign * q) == pytest.approx(sign * q, rel=1e-9, abs=1e-12)


@settings(max_examples=300, deadline=None)
@given(width=st.floats(1, 200), height=st.floats(0.1, 50), layers=st.integers(2, 2000),
       friction=st.floats(0.01, 2), pressure=st.floats(1e-4, 1), fraction=st.floats(-3, 3))
def test_shear_integrates_to_q_over_wide_parameters(width, height, layers, friction, pressure, fraction):
    law = SectionLaw(width, height, layers, friction, pressure)
    q = fraction * law.q_max
    assert shear_resultant(law, q) == pytest.approx(q, rel=1e-9, abs=1e-12 * law.q_max)


def test_slip_boundary_continuous_monotonic_even():
    for law in (FEA10, FEA25, EXPERIMENT):
        eps = 1e-9 * law.q_slip
        assert float(law.slip_boundary(law.q_slip + eps)) == pytest.approx(0.0, abs=1e-3)
        assert float(law.slip_boundary(law.q_max - eps)) == pytest.approx(law.y_s_max, abs=1e-6)
        q = np.linspace(0, 2 * law.q_max, 20001)
        y_s = law.slip_boundary(q)
        assert np.all(np.diff(y_s) >= 0)
        assert np.max(np.abs(np.diff(y_s))) < 0.03 * law.height  # no jumps on a fine grid
        np.testing.assert_array_equal(law.slip_boundary(-q), y_s)
        assert np.all((y_s >= 0) & (y_s <= law.height / 2 - law.delta))


def test_shear_stress_is_odd_in_q_and_even_in_y():
    y = np.linspace(-2.5, 2.5, 101)
    for q in (2.0, 4.0, 5.5):
        np.testing.assert_allclose(FEA10.shear_stress(-q, y), -FEA10.shear_stress(q, y), atol=1e-15)
        np.testing.assert_allclose(FEA10.shear_stress(q, -y), FEA10.shear_stress(q, y), atol=1e-15)


def test_states_and_bounds():
    law = FEA10
    q = np.array([0.0, 3.0, 3.4, 4.0, 4.6, 5.5])
    np.testing.assert_array_equal(law.state(q), [FULL_JAMMING, FULL_JAMMING, HALF_SLIPPING, HALF_SLIPPING,
                                                 FULL_SLIPPING, FULL_SLIPPING])
    y = np.linspace(-2.5, 2.5, 2001)
    for value in (3.0, 4.0, 4.6):  # admissible: |τ| ≤ μp, zero on the free faces
        tau = law.shear_stress(value, y)
        assert np.max(np.abs(tau)) <= law.mu_p * (1 + 1e-12)
        assert tau[0] == pytest.approx(0, abs=1e-12) and tau[-1] == pytest.approx(0, abs=1e-12)
    # beyond μ·p·b·(h − 2δ/3) the printed full-slip law exceeds μp (about 2 μp at 5.5 N for n = 10)
    assert np.max(law.shear_stress(5.5, y)) / law.mu_p == pytest.approx(2.04, abs=0.02)


def test_tau_continuous_at_slip_boundary_and_equal_mu_p_in_core():
    law = FEA10
    for q in (4.0, 5.0):
        y_s = float(law.slip_boundary(q))
        inner = law.shear_stress(q, y_s - 1e-9)
        outer = law.shear_stress(q, y_s + 1e-9)
        assert inner == pytest.approx(law.mu_p) and outer == pytest.approx(law.mu_p, rel=1e-6)


def test_inertia_kinds_agree_unslipped_and_differ_in_slip():
    law = FEA10
    assert float(law.inertia(0.0, "paper")) == pytest.approx(law.width * law.height**3 / 12)
    assert float(law.inertia(0.0, "blocks")) == pytest.approx(law.width * law.height**3 / 12)
    y_s = 0.25 * law.height  # u = 0.5
    ratio = float(law.inertia(y_s, "paper") / law.inertia(y_s, "blocks"))
    assert ratio == pytest.approx(3.0, rel=0.1)
    with pytest.raises(ValueError):
        law.inertia(0.0, "other")


def test_frictionless_section_is_fully_slipping():
    law = SectionLaw(20, 5, 10, 0.0, 0.1)
    assert float(law.slip_boundary(1.0)) == law.y_s_max
    assert law.state(np.array([0.5]))[0] == FULL_SLIPPING


@pytest.mark.parametrize("q", [4.6, 5.0, 5.5])
def test_full_slip_quadratic_is_eq8_with_c2_sign_corrected(q):
    law = FEA10
    mu_p, b, h, ys = law.mu_p, law.width, law.height, law.y_s_max
    cube = b * (h - 2 * ys) ** 3
    c2 = 12 * (mu_p * b * h + 2 * mu_p * b * ys - 2 * q) / cube
    c1 = 4 * (3 * q * h + 6 * q * ys - 2 * mu_p * b * h**2 - 4 * mu_p * b * h * ys - 8 * mu_p * b * ys**2) / cube
    c0 = h * (mu_p * b * h**2 + 2 * mu_p * b * h * ys + 16 * mu_p * b * ys**2 - 12 * q * ys) / cube
    y = np.linspace(ys, h / 2, 11)
    np.testing.assert_allclose(law.shear_stress(q, y), c2 * y**2 + c1 * y + c0, rtol=1e-9, atol=1e-12)
