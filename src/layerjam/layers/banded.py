"""Factors of the layer-wise models' banded tangent and its exact solves after a few stick/slip changes.

The tangent is K = K_bulk + Σ_p c_p·k_p·b_pᵀ·b_p (+ the large model's geometric stiffness), b_p the slip-operator
row of interface point p, k_p = k_t while it sticks. It is factorised for one stick set by the banded Cholesky
(LAPACK pbtrf, lower storage) or, if it is not positive definite (a compressed large-geometry stack), by the
banded LU (gbtrf). A tangent whose stick set differs at r points, K' = K + Bᵀ·D·B (B those rows, D their change
of c·k), is solved exactly by the Woodbury identity, x = y − Z·(D⁻¹ + B·Z)⁻¹·B·y with y = K⁻¹·rhs and
Z = K⁻¹·Bᵀ, whose columns are kept until the next factorisation.

Why these LAPACK routines: the Cholesky with the upper band (pbtrf 'U', also behind scipy's cholesky_banded)
runs 15 to 200 times slower under OpenBLAS's threads on a busy multi-core machine; the lower band and gbtrf do
not (measured: n = 25, 400 elements, 10 400 dofs, half-bandwidth 26: lower pbtrf 2.7 ms, gbtrf 4.8 ms, upper
pbtrf 42 ms and cholesky_banded 555 ms with threads; 2.6, 6.0, 2.6 and 3.0 ms with one thread). The solves
L·y = b (lower band) and Lᵀ·x = y (Lᵀ copied to the upper band) both sweep by columns (LAPACK tbtrs 'N'); the
transposed sweep of pbtrs on the lower band takes 2.5 times as long.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

#: largest number of interface points whose state may differ from the factorised tangent before it is refactorised
LOW_RANK = 24
#: most new Woodbury columns (one back substitution each) solved for before a factorisation is cheaper
NEW_COLUMNS = 6
#: most columns Z kept between factorisations, as a multiple of the points changed at once
KEPT_COLUMNS = 4


def lower_band(band: np.ndarray, kd: int) -> np.ndarray:
    """The lower band L[d, j] = A[j + d, j] (Fortran order, for LAPACK) of the symmetric matrix with the upper
    band ab[kd + i − j, j] = A[i, j], one diagonal at a time; places beyond the matrix are 0."""
    n = band.shape[1]
    out = np.zeros((n, kd + 1))
    for d in range(kd + 1):
        out[:n - d, d] = band[kd - d, d:]
    return out.T


def transposed_band(lower: np.ndarray, kd: int) -> np.ndarray:
    """The upper band of Lᵀ (Fortran order) from the lower band of L: Lᵀ[j − d, j] = L[j, j − d]."""
    n = lower.shape[1]
    out = np.zeros((n, kd + 1))
    for d in range(kd + 1):
        out[d:, kd - d] = lower[d, :n - d]
    return out.T


class Factor:
    """The factors of the symmetric banded matrix given by its upper band `band` (half-bandwidth kd), for the
    stick set `stick`; raises `singular(info)` (an exception) if it is singular."""

    def __init__(self, band: np.ndarray, kd: int, stick: np.ndarray, singular):
        self.kd, self.stick = kd, stick
        self.columns: dict[int, np.ndarray] = {}  # point -> K⁻¹·b_pᵀ
        n = band.shape[1]
        self.cholesky, info = lapack.dpbtrf(lower_band(band, kd), lower=1, overwrite_ab=True)
        self.lu = None
        if info == 0:  # Lᵀ in upper storage: both triangular solves then run column by column (2.5 times faster)
            self.transposed = transposed_band(self.cholesky, kd)
        else:  # not positive definite: LU with partial pivoting
            full = np.zeros((3 * kd + 1, n))
            full[kd:2 * kd + 1] = band  # A[i, j] at row 2kd + i − j for i ≤ j
            for d in range(1, kd + 1):
                full[2 * kd + d, :n - d] = band[kd - d, d:]
            lu, piv, info = lapack.dgbtrf(full, kd, kd, overwrite_ab=True)
            if info != 0:
                raise singular(info)
            self.lu = lu, piv

    def base(self, rhs: np.ndarray) -> np.ndarray:
        """K⁻¹·rhs (one or several right-hand sides)."""
        if self.lu is None:
            return lapack.dtbtrs(self.transposed, lapack.dtbtrs(self.cholesky, rhs, uplo="L")[0], uplo="U")[0]
        lu, piv = self.lu
        return lapack.dgbtrs(lu, self.kd, self.kd, rhs, piv)[0]

    def solve(self, stick: np.ndarray, rhs: np.ndarray, slip_op, stiffness: np.ndarray) -> np.ndarray:
        """Solve the tangent of the stick set `stick` for `rhs`, where the factorised stick set differs at the
        points `changed`; `stiffness` is c·(k_stick − k_slip) per point (N/mm), `slip_op` the slip operator B."""
        changed = np.flatnonzero(stick != self.stick)
        x = self.base(rhs)
        if changed.size == 0:
            return x
        missing = [p for p in changed if p not in self.columns]
        if missing:
            if len(self.columns) + len(missing) > KEPT_COLUMNS * max(changed.size, 8):
                self.columns = {p: self.columns[p] for p in changed if p in self.columns}
            solved = self.base(np.asfortranarray(slip_op[missing].T.toarray()))
            self.columns.update(zip(missing, solved.T, strict=True))
        z = np.stack([self.columns[p] for p in changed], axis=1)
        rows = slip_op[changed]
        d = np.where(stick[changed], 1.0, -1.0) * stiffness[changed]
        capacitance = np.diag(1.0 / d) + rows @ z
        return x - z @ np.linalg.solve(capacitance, rows @ x)

    def stale(self, stick: np.ndarray, most: int, new: int) -> bool:
        """Whether solving for `stick` would take more than `most` changed points or `new` columns Z not yet
        solved for (then a fresh factorisation is cheaper)."""
        changed = np.flatnonzero(stick != self.stick)
        return changed.size > most or sum(p not in self.columns for p in changed) > new
