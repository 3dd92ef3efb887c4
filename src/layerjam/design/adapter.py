"""The one place where design/ reads a Result: load, deflection, first/full slip and initial stiffness.

Result is about to gain `load` (N), `deflection` (mm), `first_slip` (N) and `initial_stiffness` (N/mm); until it
does, they are derived here from `tip_force`, `tip_deflection`, `q_slip` and `q_max`, so that switching is a
change of this function only.
"""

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
    """Measures of `result` (a cantilever with a transverse tip load: the shear force is the load, so the
    section law's Q_slip and Q_max are the first- and full-slip loads)."""
    load = np.asarray(result.tip_force, dtype=float)
    deflection = np.asarray(result.tip_deflection, dtype=float)
    initial = load[1] / deflection[1] if len(load) > 1 and deflection[1] != 0 else float("nan")
    return Measures(np.asarray(result.load_factor, dtype=float), load, deflection, float(result.q_slip),
                    float(result.q_max), float(initial))
