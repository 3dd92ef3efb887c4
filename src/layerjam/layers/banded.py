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
pbtrf 42 ms and cholesky_banded 555 ms with threads; 2.6, 6.0, 2.6 and 3.0 ms with one thread). Of the solves
L·y = b and Lᵀ·x = y on the lower band, LAPACK's transposed sweep (pbtrs) takes 2.5 times as long as the
other, so with numba both sweep the lower band's columns in one compiled pass (`kernels.solve`, no transposed
copy); pbtrs is the numpy path.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

from . import kernels

#: largest number of interface points whose state may differ from the factorised tangent before it is refactorised
LOW_RANK = 24
#: most new Woodbury columns (one back substitution each) solved for before a factorisation is cheaper
NEW_COLUMNS = 6
#: most columns Z kept between factorisations, as a multiple of the points changed at once
KEPT_COLUMNS = 4


class Factor:
    """The factors of the symmetric banded matrix given by its upper band `band` (half-bandwidth kd), or with
    `lower` by its lower band (Fortran order, `kernels.lower_band`), for the stick set `stick`; raises
    `singular(info)` (an exception) if it is singular."""

    def __init__(self, band: np.ndarray, kd: int, stick: np.ndarray, singular, lower: bool = False):
        self.kd, self.stick = kd, stick
        self.columns: dict[int, np.ndarray] = {}  # point -> K⁻¹·b_pᵀ
        self.fixed: tuple[np.ndarray, np.ndarray] | None = None  # (rhs, K⁻¹·rhs) of the last `solve(fixed=True)`
        self.block: tuple[bytes | None, np.ndarray | None] = (None, None)  # (changed points, their columns Z)
        self.kernels = kernels.active()
        n = band.shape[1]
        self.cholesky, info = lapack.dpbtrf(band if lower else self.kernels.lower_band(band, kd), lower=1,
                                            overwrite_ab=not lower)
        self.lu = None
        if info != 0:  # not positive definite: LU with partial pivoting
            full = np.zeros((3 * kd + 1, n))
            for d in range(kd + 1):  # A[i, j] at row 2kd + i − j
                column = band[d, :n - d] if lower else band[kd - d, d:]  # A[j + d, j] = A[j, j + d]
                full[2 * kd + d, :n - d] = column
                full[2 * kd - d, d:] = column
            lu, piv, info = lapack.dgbtrf(full, kd, kd, overwrite_ab=True)
            if info != 0:
                raise singular(info)
            self.lu = lu, piv

    def base(self, rhs: np.ndarray) -> np.ndarray:
        """K⁻¹·rhs (one or several right-hand sides)."""
        if self.lu is None:
            return self.kernels.solve(self.cholesky, rhs)
        lu, piv = self.lu
        return lapack.dgbtrs(lu, self.kd, self.kd, rhs, piv)[0]

    def solve(self, stick: np.ndarray, rhs: np.ndarray, slip_op, stiffness: np.ndarray,
              fixed: bool = False) -> np.ndarray:
        """Solve the tangent of the stick set `stick` for `rhs`, where the factorised stick set differs at the
        points `changed`; `stiffness` is c·(k_stick − k_slip) per point (N/mm), `slip_op` the slip operator B (a
        CSR matrix, or its rows (cols, vals) of `kernels.slip_rows`). With `fixed`, rhs is an array that is never
        changed (the load vector): K⁻¹·rhs is kept for the next call with the same array, so that the rates of
        stick sets near the factorised one cost no sweep over the factor."""
        changed = np.flatnonzero(stick != self.stick)
        if fixed and self.fixed is not None and self.fixed[0] is rhs:
            x = self.fixed[1]
        else:
            x = self.base(rhs)
            if fixed:
                self.fixed = rhs, x
        if changed.size == 0:
            return x
        cols, vals = kernels.slip_rows(slip_op) if hasattr(slip_op, "indptr") else slip_op
        missing = [p for p in changed if p not in self.columns]
        if missing:
            if len(self.columns) + len(missing) > KEPT_COLUMNS * max(changed.size, 8):
                self.columns = {p: self.columns[p] for p in changed if p in self.columns}
            rows = np.zeros((x.size, len(missing)))  # Bᵀ of the missing points
            np.add.at(rows, (cols[missing], np.arange(len(missing))[:, None]), vals[missing])
            solved = self.base(rows)
            self.columns.update(zip(missing, solved.T, strict=True))
        key = changed.tobytes()
        if self.block[0] != key:  # Z of this set of changed points, kept for the next solves with the same set
            self.block = key, np.stack([self.columns[p] for p in changed], axis=1)
        z = self.block[1]
        c, v = cols[changed], vals[changed]
        d = np.where(stick[changed], 1.0, -1.0) * stiffness[changed]
        capacitance = np.diag(1.0 / d) + np.einsum("rk,rkc->rc", v, z[c])
        return x - z @ np.linalg.solve(capacitance, np.einsum("rk,rk->r", v, x[c]))

    def stale(self, stick: np.ndarray, most: int, new: int) -> bool:
        """Whether solving for `stick` would take more than `most` changed points or `new` columns Z not yet
        solved for (then a fresh factorisation is cheaper)."""
        changed = np.flatnonzero(stick != self.stick)
        return changed.size > most or sum(p not in self.columns for p in changed) > new
