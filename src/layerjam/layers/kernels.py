"""Compiled kernels (numba, the extra `fast`) of the layer-wise models' per-step work, with their numpy twins.

Each kernel is a loop function compiled by numba (`compiled()`, `cache=True`) and a numpy function of the same
signature and result (`NUMPY`); `active()` is the compiled set when numba is installed, else the numpy one, so the
core runs with numpy and scipy alone. tests/test_layers_kernels.py holds every pair equal to 1e-12.

- `solve`: K⁻¹·rhs from the lower band of the Cholesky factor L (LAPACK pbtrf, Fortran order L[d, j] = L[j + d, j]):
  L·y = rhs and Lᵀ·x = y, both sweeping down the columns of the lower band (no transposed copy); one or several
  right-hand sides (columns of a 2-d rhs).
- `lower_band`: the lower band of a symmetric matrix from its upper band (scipy's `cholesky_banded` layout);
  `tangent_lower`: the lower band of the small model's tangent, assembled there directly.
- `interface`: the return mapping of the elastic–perfectly plastic interface law at every point (`Solver.interface`)
  and Bᵀ·(c·τ), the interface forces on the dofs.
- `bulk_product`: K_bulk·u as the sheets' own stiffness (CSR) times u plus the chord mode Vᵀ·(C·(V·u))
  (`Solver.bulk_product`).
- `stick_state`, `first_hit`: the event walk's test of a load step in which nothing changes state (`events.walk`).
- `fields` (compiled only): the output fields of every step in one pass (`output.History.fields`, whose vectorised
  `chunk` is its numpy twin).

Slip rows: the slip operator B as (points, 3) dofs `cols` and coefficients `vals` (`slip_rows`; a held dof has
coefficient 0 at dof 0). Units: N, mm, MPa.
"""

from __future__ import annotations

from functools import cache
from types import SimpleNamespace

import numpy as np
from scipy.linalg import lapack


def slip_rows(slip_op) -> tuple[np.ndarray, np.ndarray]:
    """(cols, vals), each (rows, most entries in a row), of a CSR matrix: a short row is padded by dof 0 with
    coefficient 0."""
    counts = np.diff(slip_op.indptr)
    width = int(counts.max()) if counts.size else 0
    cols = np.zeros((slip_op.shape[0], width), dtype=np.int64)
    vals = np.zeros((slip_op.shape[0], width))
    place = np.arange(slip_op.nnz) - np.repeat(slip_op.indptr[:-1], counts)
    row = np.repeat(np.arange(slip_op.shape[0]), counts)
    cols[row, place] = slip_op.indices
    vals[row, place] = slip_op.data
    return cols, vals


# ---- numpy twins ----------------------------------------------------------------------------------------------
def solve_numpy(lower: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """K⁻¹·rhs from the lower Cholesky band (LAPACK pbtrs)."""
    x, info = lapack.dpbtrs(lower, rhs, lower=1)
    return x


def lower_band_numpy(band: np.ndarray, kd: int) -> np.ndarray:
    """The lower band L[d, j] = A[j + d, j] (Fortran order) of the symmetric matrix with the upper band
    ab[kd + i − j, j] = A[i, j]; places beyond the matrix are 0."""
    n = band.shape[1]
    out = np.zeros((n, kd + 1))
    for d in range(kd + 1):
        out[:n - d, d] = band[kd - d, d:]
    return out.T


def interface_numpy(u, cols, vals, gp, kt: float, cap, weight, ndof: int):
    """(g, τ, new g_p, signed state, Bᵀ·(c·τ)) of the return mapping at displacement u: τ_trial = k_t·(g − g_p);
    stick (state 0) where |τ_trial| ≤ τ_c, else τ = ±τ_c and g_p = g − τ/k_t (state ±1)."""
    g = np.einsum("pk,pk->p", vals, u[cols])
    trial = kt * (g - gp)
    stick = np.abs(trial) <= cap
    tau = np.where(stick, trial, cap * np.sign(trial))
    new_gp = np.where(stick, gp, g - tau / kt)
    state = np.where(stick, 0, np.sign(trial)).astype(np.int8)
    forces = np.bincount(cols.ravel(), (vals * (weight * tau)[:, None]).ravel(), minlength=ndof)
    return g, tau, new_gp, state, forces


def bulk_product_numpy(u, indptr, indices, data, chord_dofs, le, chord_stiffness):
    """K_bulk·u: the sheets' own stiffness (CSR `indptr, indices, data`) times u plus Vᵀ·(C·(V·u)), with
    V·u = (w_a − w_b) + l_e/2·(θ_a + θ_b) of each element from its dofs `chord_dofs` (elements, 4; −1 = held)
    and C (N/mm) per element (`Solver.bulk_product`)."""
    n = u.size
    own = np.add.reduceat(data * u[indices], indptr[:-1]) if data.size else np.zeros(n)
    own[indptr[:-1] == indptr[1:]] = 0.0  # empty rows (reduceat repeats the next value there)
    padded = np.append(u, 0.0)
    wa, ta, wb, tb = (padded[c] for c in chord_dofs.T)
    force = chord_stiffness * ((wa - wb) + 0.5 * le * (ta + tb))
    chord = np.bincount(chord_dofs.ravel() % (n + 1), (np.stack([force, 0.5 * le * force, -force,
                                                                  0.5 * le * force], axis=1)).ravel(),
                        minlength=n + 1)
    return own + chord[:n]


def stick_state_numpy(tau, cap, tolerance: float):
    """Signed interface state (int8: 0 stick, ±1 slipping in the sense of τ) of tractions τ with capacities τ_c: a
    point slips where |τ| ≥ (1 − tolerance)·τ_c (`events.walk`)."""
    return (np.sign(tau) * (np.abs(tau) >= (1 - tolerance) * cap)).astype(np.int8)


def first_hit_numpy(tau, cap, rate, kt: float, direction: float, tolerance: float):
    """(whether a slipping point would unload, the least |Δλ| at which a stuck point reaches ±τ_c) under the slip
    rate `rate` per unit λ and constant capacities (`events.walk` and `events.hits` at the walk's first event)."""
    slipping = np.abs(tau) >= (1 - tolerance) * cap
    unloading = bool(np.any(slipping & (np.sign(tau) * rate * direction < 0)))
    a = kt * rate * direction
    towards = np.sign(a)
    with np.errstate(divide="ignore", invalid="ignore"):
        hit = np.where(slipping | (a == 0), np.inf, np.maximum((cap - towards * tau) / np.abs(a), 0.0))
    return unloading, float(hit.min()) if hit.size else np.inf


def tangent_lower_numpy(bulk, flat, coefficient, point, stiffness):
    """The lower band (Fortran order, `lower_band`) of K_bulk + Σ c·k·bᵀ·b: `bulk` the lower band of K_bulk as
    rows (n, kd + 1), `flat` the places in it of the pairs of `mesh.BandMap` with their `coefficient` and `point`,
    `stiffness` k per point (N/mm³)."""
    out = bulk + np.bincount(flat, coefficient * stiffness[point], minlength=bulk.size).reshape(bulk.shape)
    return out.T


NUMPY = SimpleNamespace(solve=solve_numpy, lower_band=lower_band_numpy, interface=interface_numpy,
                        bulk_product=bulk_product_numpy, stick_state=stick_state_numpy, first_hit=first_hit_numpy,
                        tangent_lower=tangent_lower_numpy)


# ---- loops compiled by numba ----------------------------------------------------------------------------------
def solve_vector(lower, rhs):
    """`solve_numpy` for one right-hand side, sweeping the columns of the lower band."""
    kd, n = lower.shape[0] - 1, lower.shape[1]
    x = rhs.copy()
    inverse = 1.0 / lower[0]  # the pivots' reciprocals: a product, not a division, in each sweep's chain
    for j in range(n):  # L·y = rhs
        xj = x[j] * inverse[j]
        x[j] = xj
        for d in range(1, min(kd, n - 1 - j) + 1):
            x[j + d] -= lower[d, j] * xj
    for j in range(n - 1, -1, -1):  # Lᵀ·x = y
        total = x[j]
        for d in range(1, min(kd, n - 1 - j) + 1):
            total -= lower[d, j] * x[j + d]
        x[j] = total * inverse[j]
    return x


def solve_columns(lower, rhs):
    """`solve_numpy` for the columns of rhs (n, m), all in one pass over the factor."""
    kd, n = lower.shape[0] - 1, lower.shape[1]
    m = rhs.shape[1]
    x = np.empty((m, n))  # each column contiguous
    for c in range(m):
        for j in range(n):
            x[c, j] = rhs[j, c]
    inverse = 1.0 / lower[0]
    for j in range(n):
        pivot, last = inverse[j], min(kd, n - 1 - j)
        for c in range(m):
            xj = x[c, j] * pivot
            x[c, j] = xj
            for d in range(1, last + 1):
                x[c, j + d] -= lower[d, j] * xj
    for j in range(n - 1, -1, -1):
        pivot, last = inverse[j], min(kd, n - 1 - j)
        for c in range(m):
            total = x[c, j]
            for d in range(1, last + 1):
                total -= lower[d, j] * x[c, j + d]
            x[c, j] = total * pivot
    return x.T


def lower_band_loops(band, kd):
    n = band.shape[1]
    out = np.zeros((n, kd + 1))
    for j in range(n):
        for d in range(min(kd, n - 1 - j) + 1):
            out[j, d] = band[kd - d, j + d]
    return out.T


def interface_loops(u, cols, vals, gp, kt, cap, weight, ndof):
    points, width = cols.shape
    g, tau, new_gp = np.empty(points), np.empty(points), np.empty(points)
    state = np.empty(points, np.int8)
    forces = np.zeros(ndof)
    for p in range(points):
        value = 0.0
        for k in range(width):
            value += vals[p, k] * u[cols[p, k]]
        g[p] = value
        trial = kt * (value - gp[p])
        if abs(trial) <= cap[p]:
            tau[p], new_gp[p], state[p] = trial, gp[p], 0
        else:
            sign = 1.0 if trial > 0 else -1.0
            tau[p] = cap[p] * sign
            new_gp[p] = value - tau[p] / kt
            state[p] = 1 if trial > 0 else -1
        force = weight[p] * tau[p]
        for k in range(width):
            forces[cols[p, k]] += vals[p, k] * force
    return g, tau, new_gp, state, forces


def bulk_product_loops(u, indptr, indices, data, chord_dofs, le, chord_stiffness):
    n = u.size
    out = np.empty(n)
    for i in range(n):
        total = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            total += data[k] * u[indices[k]]
        out[i] = total
    for e in range(chord_dofs.shape[0]):
        a, ta, b, tb = chord_dofs[e, 0], chord_dofs[e, 1], chord_dofs[e, 2], chord_dofs[e, 3]
        wa = u[a] if a >= 0 else 0.0
        wb = u[b] if b >= 0 else 0.0
        sa = u[ta] if ta >= 0 else 0.0
        sb = u[tb] if tb >= 0 else 0.0
        force = chord_stiffness[e] * ((wa - wb) + 0.5 * le[e] * (sa + sb))
        if a >= 0:
            out[a] += force
        if b >= 0:
            out[b] -= force
        if ta >= 0:
            out[ta] += 0.5 * le[e] * force
        if tb >= 0:
            out[tb] += 0.5 * le[e] * force
    return out


def tangent_lower_loops(bulk, flat, coefficient, point, stiffness):
    out = bulk.copy()  # added to in place (a separate sum then a combining pass took 17 times as long)
    place = out.ravel()
    for k in range(flat.size):
        place[flat[k]] += coefficient[k] * stiffness[point[k]]
    return out.T


def stick_state_loops(tau, cap, tolerance):
    state = np.zeros(tau.size, np.int8)
    for p in range(tau.size):
        if abs(tau[p]) >= (1 - tolerance) * cap[p]:
            state[p] = 1 if tau[p] > 0 else -1 if tau[p] < 0 else 0
    return state


def first_hit_loops(tau, cap, rate, kt, direction, tolerance):
    unloading, first = False, np.inf
    for p in range(tau.size):
        sense = 1.0 if tau[p] > 0 else -1.0 if tau[p] < 0 else 0.0
        if abs(tau[p]) >= (1 - tolerance) * cap[p]:
            unloading = unloading or sense * rate[p] * direction < 0
            continue
        a = kt * rate[p] * direction
        if a != 0:
            towards = 1.0 if a > 0 else -1.0
            first = min(first, max((cap[p] - towards * tau[p]) / abs(a), 0.0))
    return unloading, first


def fields_loops(out, lf, u, dofs, tau_xy, slipping, le, ea, k_v, k_d, qx, qy, y, y_int, weight, force, kt, geometry,
                 rigid, point_x, states):
    """`output.History.chunk` for every step at once, into the arrays `out` (`FIELDS`, of `field_shapes`; numpy
    allocates them: it asks the kernel for huge pages): `dofs` (n + 2, nodes) condensed dofs of w, θ, u_i (−1 held);
    `ea` E·b·δ/l_e and `k_v`, `k_d` the bending forces' factors of each element (`History`); `geometry` = (b, δ,
    sheet inertia b·δ³/12); `rigid` = (node or −1, sheets held there); `states` = (full jamming, half slipping,
    full slipping). Returns the largest rigid-mode reaction (N)."""
    steps, ndof = u.shape
    n, nodes = dofs.shape[0] - 2, dofs.shape[1]
    ne, ni = nodes - 1, n - 1
    b, delta, inertia = geometry
    u_mean, theta, w, tau, slip, slips, layer_n, m_layer, q_layer, sigma, y_s, state, normal, shear, moment, \
        energy, work = out
    sheets = np.empty((n, nodes))
    r_a, r_b, r_w = np.empty((n, ne)), np.empty((n, ne)), np.empty((ne, 4))
    total, arm, faces, count = np.empty(nodes), np.empty(nodes), np.empty(nodes), np.empty(nodes, np.int64)
    pushed, lumped = np.empty((ni, nodes)), np.empty(nodes)
    share = np.full(nodes, 0.5)
    share[0], share[ne] = 1.0, -1.0
    reaction = 0.0
    for s in range(steps):  # loops over the sheets outside, the nodes inside: the fields' memory order
        lam = lf[s]
        for j in range(nodes):
            w[s, j] = u[s, dofs[0, j]] if dofs[0, j] >= 0 else 0.0
            theta[s, j] = u[s, dofs[1, j]] if dofs[1, j] >= 0 else 0.0
            total[j], faces[j], count[j], y_s[s, j] = 0.0, 0.0, 0, 0.0
        for i in range(n):
            for j in range(nodes):
                c = dofs[2 + i, j]
                sheets[i, j] = u[s, c] if c >= 0 else 0.0
                total[j] += sheets[i, j]
        for j in range(nodes):
            u_mean[s, j] = total[j] / n
        for k in range(ni):
            for j in range(nodes):
                p = j * ni + k
                tau[s, k, j] = -tau_xy[s, p]
                faces[j] += tau[s, k, j]
                slip[s, k, j] = sheets[k + 1, j] - sheets[k, j] + delta * theta[s, j]
                slips[s, k, j] = slipping[s, p]
                if slipping[s, p]:
                    count[j] += 1
                    y_s[s, j] = max(y_s[s, j], abs(y_int[k]))
        for j in range(nodes):
            state[s, j] = states[0] if count[j] == 0 else states[2] if count[j] == ni else states[1]
        stored, loads = 0.0, 0.0  # 2 × the bulk energy, element by element (`History.chunk`)
        for i in range(n):  # element forces (`section_forces`)
            for e in range(ne):
                extension = sheets[i, e + 1] - sheets[i, e]
                axial = ea[e] * extension
                stored += axial * extension
                r_a[i, e] = -axial - lam * qx[e, 0]
                r_b[i, e] = axial - lam * qx[e, 1]
        for e in range(ne):
            half = 0.5 * le[e]
            amplitude = (w[s, e] - w[s, e + 1]) + half * (theta[s, e] + theta[s, e + 1])  # v·w_e
            turn = theta[s, e] - theta[s, e + 1]
            stored += k_v[e] * amplitude * amplitude + k_d[e] * turn * turn
            bend = k_v[e] * amplitude
            rotation = k_d[e] * turn
            r_w[e, 0] = bend - lam * qy[e, 0]
            r_w[e, 1] = bend * half + rotation - lam * qy[e, 1]
            r_w[e, 2] = -bend - lam * qy[e, 2]
            r_w[e, 3] = bend * half - rotation - lam * qy[e, 3]
        for j in range(nodes):
            total[j], arm[j] = 0.0, 0.0
        for k in range(ni):  # the interface force lumped at each node, N
            for j in range(nodes):
                pushed[k, j] = weight[j * ni + k] * tau_xy[s, j * ni + k]
        for i in range(n):
            for j in range(nodes):
                lumped[j] = (pushed[i, j] if i < ni else 0.0) - (pushed[i - 1, j] if i > 0 else 0.0)
            for j in range(ne):
                total[j] -= r_a[i, j]
                arm[j] += y[i] * r_a[i, j]
                layer_n[s, i, j] = -r_a[i, j] + share[j] * lumped[j]
            total[ne] += r_b[i, ne - 1]
            arm[ne] += y[i] * r_b[i, ne - 1]
            layer_n[s, i, ne] = r_b[i, ne - 1] + share[ne] * lumped[ne]
            j = rigid[0]
            if j >= 0 and i < rigid[1]:
                before = r_b[i, j - 1] if j > 0 else 0.0
                after = -r_a[i, j] if j < ne else 0.0
                reaction = max(reaction, abs(before - after - lumped[j] - lam * point_x[j]))
        for j in range(nodes):
            normal[s, j] = total[j]
            shear[s, j] = r_w[j, 0] if j < ne else -r_w[ne - 1, 2]
            moment[s, j] = -(r_w[j, 1] - arm[j]) if j < ne else r_w[ne - 1, 3] - arm[j]
            total[j] = 0.0
        for i in range(n):
            for j in range(nodes):
                total[j] += y[i] * layer_n[s, i, j]
        for j in range(nodes):
            m_layer[s, j] = (moment[s, j] + total[j]) / n
            arm[j] = (shear[s, j] - b * delta * faces[j]) / n  # M_l′
            total[j] = 0.5 * delta * m_layer[s, j] / inertia
        for i in range(n):
            for j in range(nodes):
                lumped[j] = (tau[s, i, j] if i < ni else 0.0) + (tau[s, i - 1, j] if i > 0 else 0.0)  # the faces
            for j in range(nodes):
                q_layer[s, i, j] = arm[j] + 0.5 * delta * b * lumped[j]
                mean = layer_n[s, i, j] / (b * delta)
                sigma[s, i, 0, j] = mean + total[j]
                sigma[s, i, 1, j] = mean - total[j]
        for r in range(ndof):
            loads += u[s, r] * force[r]
        interface = 0.0
        for p in range(tau_xy.shape[1]):
            interface += tau_xy[s, p] ** 2 * weight[p]
        energy[s], work[s] = 0.5 * stored + interface / (2 * kt), loads
    return reaction


#: the fields of `fields_loops`, in order
FIELDS = ("u", "theta", "w", "tau", "slip", "slipping", "N_layer", "M_layer", "Q_layer", "sigma", "y_s", "state",
          "N", "Q", "M", "energy", "load_work")


def field_shapes(steps: int, n: int, nodes: int) -> list[tuple[tuple[int, ...], type]]:
    """(shape, dtype) of each of `FIELDS` for `steps` steps of n sheets on `nodes` nodes."""
    nodal, sheets, faces = (steps, nodes), (steps, n, nodes), (steps, n - 1, nodes)
    return [(nodal, float), (nodal, float), (nodal, float), (faces, float), (faces, float), (faces, np.bool_),
            (sheets, float), (nodal, float), (sheets, float), ((steps, n, 2, nodes), float), (nodal, float),
            (nodal, np.int8), (nodal, float), (nodal, float), (nodal, float), ((steps,), float), ((steps,), float)]


@cache
def compiled() -> SimpleNamespace | None:
    """The compiled kernels (numba, loaded from its cache or compiled once), or None without numba."""
    try:
        from numba import njit
    except ImportError:
        return None
    jit = njit(cache=True)
    sweep = njit(cache=True, fastmath={"reassoc", "contract"})  # the sums may be vectorised
    vector, columns = sweep(solve_vector), sweep(solve_columns)

    def solve(lower, rhs):
        return vector(lower, rhs) if rhs.ndim == 1 else columns(lower, rhs)

    return SimpleNamespace(solve=solve, lower_band=jit(lower_band_loops), interface=jit(interface_loops),
                           bulk_product=jit(bulk_product_loops), stick_state=jit(stick_state_loops),
                           first_hit=jit(first_hit_loops), tangent_lower=jit(tangent_lower_loops),
                           fields=jit(fields_loops))


def active() -> SimpleNamespace:
    """The compiled kernels when numba is installed, else their numpy twins."""
    return compiled() or NUMPY
