"""An optional compiled kernel (numba, the extra `fast`) of one shape evaluation of the paper formulation in
large geometry under tip loads: θ → centre line, N, Q, M (Eq. 1–2), y_s (Eq. 9), the trapezoid's compliance
(Eq. 20 at both ends of the step) and θ0 + ∫κ (Eq. 19) in one pass over the sections instead of some 45 numpy
calls. The same operations in the same order as the numpy path of `solver._Run._trial` (a test compares the
two); without numba `kernels()` is None and the solver runs the numpy path. numba is imported, and the kernels
loaded from its cache (or compiled, about 2 s once), by the first solve that uses them (some 0.3 s).
"""

from __future__ import annotations

from functools import cache

import numpy as np


def centre_line(theta, half_ds):
    """(x, y, cos θ, sin θ) of the centre line with tangent angle θ, clamp at the origin (`forces.centre_line`)."""
    n = theta.size
    c, sn = np.cos(theta), np.sin(theta)
    x, y = np.empty(n), np.empty(n)
    x[0] = y[0] = 0.0
    for i in range(n - 1):
        x[i + 1] = x[i] + (c[i + 1] + c[i]) * half_ds[i]
        y[i + 1] = y[i] + (sn[i + 1] + sn[i]) * half_ds[i]
    return x, y, c, sn


def paper_tip_shape(theta, half_ds, fx, fy, moment, kappa_old, M_old, start, Q_o, m, theta_old, a, scale, top,
                    h3, k):
    """One evaluation at shape θ (rad) under the tip force (fx, fy) (N) and tip moment (N·mm), already scaled by
    the load factor: (θ0 + ∫κ, x, y, N, Q, M, y_s, q, κ, compliance, end compliance, cos θ, sin θ,
    max|θ_new − θ|, max|θ_new − θ_old|). `start` is the start-of-step compliance, `a, scale, top` Eq. 9's
    constants, `h3` = (h/2)³ and `k` = 3/(2·E·b) (Eq. 20)."""
    n = theta.size
    x, y, c, sn = centre_line(theta, half_ds)
    N, Q, M = np.empty(n), np.empty(n), np.empty(n)
    y_s, q, kappa = np.empty(n), np.empty(n), np.empty(n)
    compliance, end = np.empty(n), np.empty(n)
    four_a = 4 * a
    for i in range(n):
        M[i] = (x[n - 1] - x[i]) * fy - (y[n - 1] - y[i]) * fx + moment  # Eq. 1–2
        N[i] = fx * c[i] + fy * sn[i]
        Q[i] = fx * sn[i] - fy * c[i]
        q[i] = abs(Q[i] - Q_o[i]) / m
        excess = 3.0 * q[i] - a  # Eq. 9
        root = np.sqrt(max(excess, 0.0) * (excess + four_a))
        y_s[i] = min(max((root + excess) / scale, 0.0), top)
        end[i] = k / (h3 - y_s[i] * y_s[i] * y_s[i])  # Eq. 20
        compliance[i] = 0.5 * (start[i] + end[i])
        kappa[i] = kappa_old[i] + (M[i] - M_old[i]) * compliance[i]  # Eq. 19 in increments
    updated, size, change = integrated(kappa, half_ds, theta, theta_old)
    return updated, x, y, N, Q, M, y_s, q, kappa, compliance, end, c, sn, size, change


def tip_forces(theta, half_ds, fx, fy, moment, arm):
    """The shape's centre line and forces under the tip force (fx, fy) (N) and tip moment (N·mm), already scaled by
    the load factor, for any formulation: (x, y, cos θ, sin θ, N, Q, M, Q_law), Q_law the outboard mean of Q,
    (M(L) − M)/arm with `arm` = L − s (> 0; the local Q where arm = 0), or Q itself if `arm` is empty. The operations
    of `statics.centre_line`, `statics.internal_forces` and `_Run._law_shear` in their order (Eq. 1–2)."""
    n = theta.size
    x, y, c, sn = centre_line(theta, half_ds)
    N, Q, M, shear = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        value = (x[n - 1] - x[i]) * fy
        if fx != 0.0:
            value -= (y[n - 1] - y[i]) * fx
        if moment != 0.0:
            value += moment
        M[i] = value
        if fx == 0.0:  # a vertical tip force alone
            N[i], Q[i] = fy * sn[i], -fy * c[i]
        else:
            N[i], Q[i] = fx * c[i] + fy * sn[i], fx * sn[i] - fy * c[i]
    for i in range(n):
        shear[i] = (M[n - 1] - M[i]) / arm[i] if arm.size and arm[i] > 0 else Q[i]
    return x, y, c, sn, N, Q, M, shear


def integrated(kappa, half_ds, theta, theta_old):
    """The shape ∫κ (Eq. 19, trapezoidal, θ = 0 at the clamp) of a straight cantilever and its largest distances
    from the iterate θ and from the last accepted θ_old: (θ_new, max|θ_new − θ|, max|θ_new − θ_old|), as
    `statics.cumulative` and numpy's maxima give them."""
    n = kappa.size
    updated = np.empty(n)
    updated[0] = 0.0
    for i in range(n - 1):
        updated[i + 1] = updated[i] + (kappa[i + 1] + kappa[i]) * half_ds[i]
    size = change = 0.0
    for i in range(n):
        size = max(size, abs(updated[i] - theta[i]))
        change = max(change, abs(updated[i] - theta_old[i]))
    return updated, size, change


@cache
def forces_kernel():
    """(compiled `tip_forces`, compiled `integrated`), or None without numba (the optional extra 'fast')."""
    if kernels() is None:
        return None
    return njit_cached(tip_forces), integrated  # `kernels` compiled the shape integral


def njit_cached(function):
    """`function` compiled by numba (cached on disk); numba must be installed."""
    from numba import njit

    return njit(cache=True)(function)


@cache
def kernels():
    """(compiled `paper_tip_shape`, compiled `centre_line`), or None without numba (the optional extra 'fast')."""
    global centre_line, integrated  # the compiled shape evaluation calls the compiled centre line and integral
    try:
        from numba import njit
    except ImportError:
        return None
    centre_line = njit(cache=True)(centre_line)
    integrated = njit(cache=True)(integrated)
    return njit(cache=True)(paper_tip_shape), centre_line
