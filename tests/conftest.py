"""Shared helpers of the test suite."""

from pathlib import Path

import numpy as np
import pytest

REFERENCE_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "reference-data"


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
    if not REFERENCE_DATA.is_dir():
        pytest.skip(f"the shared reference data are not at {REFERENCE_DATA}")
    return REFERENCE_DATA
