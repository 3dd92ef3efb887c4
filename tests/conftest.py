"""Shared helpers of the test suite."""

from pathlib import Path

import numpy as np
import pytest

#: copies of shared/reference-data (OpenSees and CalculiX curves of the paper's FEA case), with their README
REFERENCE_DATA = Path(__file__).resolve().parent / "data" / "reference"

#: the paper's FEA case (n = 10, 3 N at the tip) as case-file text; tests append their own tables
FEA_CASE = """
[beam]
length = "40 mm"
width = "20 mm"
height = "5 mm"
layers = 10
youngs_modulus = "300 MPa"
friction = 0.5
[load]
pressure = "0.1 MPa"
tip_force = ["0 N", "-3 N"]
"""


def exact_integral(f, a: float, b: float, breaks=()) -> float:
    """∫_a^b f dy, exact for piecewise polynomials of degree ≤ 5 whose pieces end at `breaks`."""
    nodes, weights = np.polynomial.legendre.leggauss(3)
    points = np.unique(np.clip(np.concatenate(([a, b], np.asarray(breaks, dtype=float))), a, b))
    total = 0.0
    for lo, hi in zip(points[:-1], points[1:], strict=True):
        y = 0.5 * (hi - lo) * nodes + 0.5 * (hi + lo)
        total += 0.5 * (hi - lo) * np.sum(weights * f(y))
    return total


@pytest.fixture
def reference_data() -> Path:
    return REFERENCE_DATA
