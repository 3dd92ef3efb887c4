"""An optional compiled kernel (numba, the extra `fast`) of the large-geometry shape Newton step (`shape._Shape.
_newton_step`): the banded system in δθ and δM assembled and solved in one call. LAPACK's gbsv (the numpy path)
factors a band this narrow (2 sub- and 2 superdiagonals, 2 unknowns per section) column by column through tiny BLAS
calls, some 0.1 ms for 401 sections; `band_solve` is the same partial-pivoting elimination (gbtf2, gbtrs) in plain
loops. The results agree with the numpy path to rounding (a test compares them); without numba `kernel()` is None
and the numpy path runs. Units: rad, N·mm; compliance 1/(N·mm²).
"""

from __future__ import annotations

from functools import cache

import numpy as np


def band_solve(ab, b, kl, ku):
    """Solve A·x = b for a band matrix in LAPACK's gbsv storage (`ab`: 2·kl + ku + 1 rows, A[i, j] at row
    kl + ku + i − j, the first kl rows zero for the fill-in), by Gaussian elimination with partial pivoting;
    `ab` and `b` are overwritten (b with x). Returns 0, or j + 1 if the pivot of column j is zero (gbsv's info)."""
    n = ab.shape[1]
    kv = kl + ku
    pivots = np.empty(n, dtype=np.int64)
    last = 0  # the last column the factors of U reach
    for j in range(n):
        below = min(kl, n - 1 - j)
        jp, best = 0, abs(ab[kv, j])
        for i in range(1, below + 1):
            if abs(ab[kv + i, j]) > best:
                jp, best = i, abs(ab[kv + i, j])
        pivots[j] = j + jp
        if ab[kv + jp, j] == 0.0:
            return j + 1
        last = max(last, min(j + ku + jp, n - 1))
        if jp:  # swap rows j and j + jp over columns j … last
            for col in range(j, last + 1):
                top, low = kv + j - col, kv + j + jp - col
                ab[top, col], ab[low, col] = ab[low, col], ab[top, col]
        pivot = ab[kv, j]
        for i in range(1, below + 1):
            ab[kv + i, j] /= pivot
        for col in range(j + 1, last + 1):
            factor = ab[kv + j - col, col]
            if factor != 0.0:
                for i in range(1, below + 1):
                    ab[kv + j + i - col, col] -= ab[kv + i, j] * factor
    for j in range(n - 1):  # L, with the row interchanges
        below = min(kl, n - 1 - j)
        k = pivots[j]
        if k != j:
            b[j], b[k] = b[k], b[j]
        for i in range(1, below + 1):
            b[j + i] -= ab[kv + i, j] * b[j]
    for j in range(n - 1, -1, -1):  # U, kl + ku superdiagonals
        b[j] /= ab[kv, j]
        for i in range(max(0, j - kv), j):
            b[i] -= ab[kv + i - j, j] * b[j]
    return 0


def shape_step(c, sn, ex, ey, half_ds, compliance, slope, residual):
    """δθ of `_newton_step` (its docstring gives the equations): (cos θ, sin θ) of the sections, the outboard
    resultant (ex, ey) of each interval (N), the trapezoid's half intervals (mm), ∂κ/∂M, ∂κ/∂θ and the residual.
    Returns (δθ, info), info as `band_solve`'s."""
    n = c.size
    ab = np.zeros((7, 2 * n))  # the band of `_newton_step`, row r of its `band` at row r + 2 here
    for i in range(n):
        ab[4, 2 * i] = 1.0
        ab[4, 2 * i + 1] = 1.0
    for i in range(n - 1):
        hd = half_ds[i]
        ab[4, 2 * i + 2] -= hd * slope[i + 1]
        ab[3, 2 * i + 3] = -hd * compliance[i + 1]
        ab[6, 2 * i] = -1.0 - hd * slope[i]
        ab[5, 2 * i + 1] = -hd * compliance[i]
        ab[5, 2 * i] = hd * (ex[i] * c[i] + ey[i] * sn[i])
        ab[3, 2 * i + 2] = hd * (ex[i] * c[i + 1] + ey[i] * sn[i + 1])
        ab[2, 2 * i + 3] = -1.0
    rhs = np.zeros(2 * n)
    rhs[0] = residual[0]
    for i in range(n - 1):
        rhs[2 * i + 2] = residual[i + 1] - residual[i]
    info = band_solve(ab, rhs, 2, 2)
    out = np.empty(n)
    for i in range(n):
        out[i] = rhs[2 * i]
    return out, info


@cache
def kernel():
    """The compiled `shape_step`, or None without numba (the optional extra 'fast'); loaded from numba's cache (or
    compiled, about 1 s once) by the first Newton step."""
    global band_solve  # the compiled step calls the compiled solve
    try:
        from numba import njit
    except ImportError:
        return None
    band_solve = njit(cache=True)(band_solve)
    return njit(cache=True)(shape_step)
