"""What sweeps and fits read from a solved curve (`Measures`), from a Result (`measures`) or straight from the
continuum batch path (cljm/batch.py): load, deflection, first/full slip and initial stiffness."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Measures:
    """What a design or a fit needs from one solved curve: load (N, signed by the load factor) and deflection
    (mm, along the load) at every solved step, first- and full-slip loads (N) and the initial stiffness (N/mm)."""

    load_factor: np.ndarray
    load: np.ndarray
    deflection: np.ndarray
    first_slip: float
    full_slip: float
    initial_stiffness: float


def measures(result) -> Measures:
    """Measures of `result`: `Result.load`, `deflection`, `first_slip` and `initial_stiffness`; the full-slip
    load from `extras["full_slip"]` where the model gives it (NaN otherwise)."""
    return Measures(np.asarray(result.load_factor, dtype=float), np.asarray(result.load, dtype=float),
                    np.asarray(result.deflection, dtype=float), float(result.first_slip),
                    float(result.extras.get("full_slip", np.nan)), float(result.initial_stiffness))
