"""An optional compiled kernel (numba, the extra `fast`) of the curvature contact law's fixed point in one response
(`curvature.CurvatureLaw.response`): the limits from κ and the slip state, carried along s, the section law, and the
Anderson update, looped in one call instead of some 60 numpy calls per evaluation. The same steps as the numpy path
(`CurvatureLaw._iterate`), written per section; its sums run in another order (the numpy path multiplies matrices),
so the two agree to rounding, and the fixed point's stop at a tolerance can take one evaluation more or less (a test
compares them). Without numba `kernels()` is None and the numpy path runs. Units: N, mm, MPa; compliance 1/(N·mm²).

Each formulation has a pair of functions `limits(params, N, M, κ, slip)` → (sections, heights) MPa (the transpose
of the numpy path's layout: the carried sums along s then run over all heights at once) and `secant(params, q,
carried limits (heights, sections))` → (compliance, slip state), the slip state a float array (the finite-n level,
the continuum y_s; −1: jammed), and gives its constants as `params` = (vectors, matrix, table, numbers) of one
type for both (`discrete_params`, `continuum_params`), so that one compiled loop serves both.
"""

from __future__ import annotations

from functools import cache

import numpy as np


def discrete_params(form):
    """The finite-n formulation's constants: ((onsets, steps d, tangent compliances), gain, the S_j − f_j·N table
    transposed (slip levels + 1, 3m: a slip level's row contiguous), (μp, solid compliance, μ, b, p))."""
    numbers = [form.law.mu_p, form.solid, form.contact.friction, form.law.width, form.contact.pressure]
    return (np.array([form.model.onsets, form.steps, form.tangent_compliance]), np.ascontiguousarray(form.model.gain),
            np.ascontiguousarray(form.table_less_fn.T), np.array(numbers, dtype=float))


def continuum_params(form):
    """The continuum formulation's constants: ((heights, 4/3·b·t, the L̄' weights, ψ steps (one short), 1/t²),
    -, -, (h, μ, b, p, Δy, ψ rate, free-layer compliance, solid compliance))."""
    psi_step = np.append(form.psi_step.ravel(), 0.0)
    vectors = np.array([form.heights, form.block.ravel(), form.bend_central.ravel(), psi_step, 1 / form.t.ravel() ** 2])
    numbers = [form.law.height, form.contact.friction, form.law.width, form.contact.pressure, form.dy, form.psi_rate,
               form.free, form.solid]
    none = np.zeros((0, 0))
    return vectors, none, none, np.array(numbers, dtype=float)


def carry_weights(M):
    """The weights of `curvature.Carried` for the moment field M: (½|ΔM|, 1/∫|dM| (0 where none), whether a
    section's stretch runs to the right end, whether it takes its local limit)."""
    size = M.size
    half_dm = np.empty(size - 1)
    w_left = np.empty(size)
    w_left[0] = 0.0
    for i in range(size - 1):
        dm = abs(M[i + 1] - M[i])
        half_dm[i] = 0.5 * dm
        w_left[i + 1] = w_left[i] + dm
    largest = 0.0
    for i in range(size):
        largest = max(largest, abs(M[i]))
    threshold = 1e-12 * max(largest, 1e-300)
    free_left, free_right = abs(M[0]) <= threshold, abs(M[size - 1]) <= threshold
    right = np.empty(size, dtype=np.bool_)
    local = np.empty(size, dtype=np.bool_)
    inverse = np.empty(size)
    for i in range(size):
        w_right = w_left[size - 1] - w_left[i]
        if free_left or free_right:
            right[i] = free_right and (not free_left or w_right < w_left[i])
        else:
            right[i] = w_right < w_left[i]
        weight = w_right if right[i] else w_left[i]
        local[i] = weight <= 0
        inverse[i] = 1.0 / weight if weight > 0 else 0.0
    return half_dm, inverse, right, local


def carry(limits, weights, active):
    """`curvature.Carried` of limits (sections, heights) at the sections `active`: (heights, active.size)."""
    half_dm, inverse, right, local = weights
    size, levels = limits.shape
    area = np.empty((size, levels))  # ∫L·|dM| from the left end, summed for all heights at once
    area[0] = 0.0
    for i in range(1, size):
        for h in range(levels):
            area[i, h] = area[i - 1, h] + (limits[i, h] + limits[i - 1, h]) * half_dm[i - 1]
    out = np.empty((levels, active.size))
    for a in range(active.size):
        i = active[a]
        if local[i]:
            out[:, a] = limits[i]
        elif right[i]:
            for h in range(levels):
                out[h, a] = (area[size - 1, h] - area[i, h]) * inverse[i]
        else:
            for h in range(levels):
                out[h, a] = area[i, h] * inverse[i]
    return out


def discrete_limits(params, N, M, kappa, slip):
    """The finite-n limits μ·max(p_j, 0) (`CurvatureDiscreteFormulation._limits`), (sections, levels)."""
    table = params[2]
    mu, width, pressure = params[3][2], params[3][3], params[3][4]
    levels = table.shape[1] // 3
    out = np.empty((kappa.size, levels))
    base = mu * pressure
    for i in range(kappa.size):
        c = (-mu / width) * kappa[i]
        row = table[int(slip[i]) + 1]
        cn, cm, ck = c * N[i], c * M[i], c * kappa[i]
        for j in range(levels):
            value = row[j] * cn + row[levels + j] * cm + row[2 * levels + j] * ck + base
            out[i, j] = max(value, 0.0)
    return out


def discrete_secant(params, q, carried):
    """The finite-n secant compliance and slip level (`CurvatureDiscreteFormulation._secant`) for carried limits
    (levels, sections): the onsets of the lower-triangular gain, made non-decreasing, up to the first above q; level
    by level for all sections at once (the rows of `carried` are contiguous), each section's sums in the same order
    as section by section."""
    vectors, gain, numbers = params[0], params[1], params[3]
    onsets0, steps, tangent, mu_p, solid = vectors[0], vectors[1], vectors[2], numbers[0], numbers[1]
    levels, size = onsets0.size, q.size
    psi, top, onset = np.zeros(size), np.zeros(size), np.empty(size)
    level = np.full(size, -1.0)
    open_ = np.ones(size, dtype=np.bool_)  # the sections whose onsets so far are all ≤ q
    for i in range(levels):
        onset[:] = onsets0[i]
        for j in range(i + 1):
            g, row = gain[i, j], carried[j]
            for a in range(size):
                onset[a] += g * (row[a] - mu_p)
        step, more = steps[i], False
        for a in range(size):
            if open_[a]:
                highest = max(top[a], onset[a])  # non-decreasing (and ≥ 0)
                if highest > q[a]:
                    open_[a] = False
                else:
                    top[a] = highest
                    psi[a] += highest * step
                    level[a] = i
                    more = True
        if not more:
            break
    compliance = np.empty(size)
    for a in range(size):
        k = int(level[a])
        if k < 0:
            compliance[a] = solid
        else:
            total = psi[a] + q[a] * tangent[k]
            compliance[a] = total / q[a] if q[a] > 0 else tangent[k]
    return compliance, level


def continuum_limits(params, N, M, kappa, slip):
    """The continuum limits μ·max(p(y), 0) (`CurvatureContinuumFormulation._limits`), (sections, heights)."""
    heights, numbers = params[0][0], params[3]
    height, mu, width, pressure = numbers[0], numbers[1], numbers[2], numbers[3]
    out = np.empty((kappa.size, heights.size))
    base = mu * pressure
    for i in range(kappa.size):
        y_s = max(slip[i], 0.0)
        half_k = -6 * M[i] / ((height + y_s) * (height - 2 * y_s) ** 2)  # K_J·b/2 (Eq. 12)
        factor = (-mu / width) * kappa[i] * half_k
        t2 = (height / 2 - y_s) ** 2
        for j in range(heights.size):
            eta = max(heights[j] - y_s, 0.0)
            out[i, j] = max((t2 - eta * eta) * factor + base, 0.0)
    return out


def continuum_secant(params, q, carried):
    """The continuum secant compliance and slip boundary (`CurvatureContinuumFormulation._secant`) for carried
    limits (heights, sections): the onsets of `onsets`, non-decreasing, ψ integrated between them, height by height
    for all sections at once; the state of the last height whose onset is ≤ q."""
    vectors, numbers = params[0], params[3]
    heights, block, bend, psi_step, inv_t2 = vectors[0], vectors[1], vectors[2], vectors[3], vectors[4]
    height, width, dy, psi_rate, free, solid = numbers[0], numbers[2], numbers[4], numbers[5], numbers[6], numbers[7]
    levels, size = carried.shape
    area = width * dy
    integral, value = np.zeros(size), np.empty(size)
    onset, psi = np.empty((levels, size)), np.empty((levels, size))
    count = np.zeros(size, dtype=np.int64)  # of the onsets ≤ q (they are non-decreasing)
    for i in range(levels):
        row, up, down = carried[i], carried[min(i + 1, levels - 1)], carried[max(i - 1, 0)]
        if i > 0:
            for a in range(size):
                integral[a] += (row[a] + down[a]) * area
        for a in range(size):
            value[a] = integral[a] + row[a] * block[i]
        if 0 < i < levels - 1:  # L̄' by central differences, 0 at y = 0 (L̄ is even), one-sided at the top
            for a in range(size):
                value[a] += (up[a] - down[a]) * bend[i]
        elif i == levels - 1:
            for a in range(size):
                value[a] += (3 * row[a] - 4 * down[a] + carried[i - 2, a]) * bend[i]
        if i == 0:
            for a in range(size):
                onset[0, a], psi[0, a] = value[a], value[a] * solid
        else:
            for a in range(size):
                rise = max(value[a] - onset[i - 1, a], 0.0)  # non-decreasing
                onset[i, a] = onset[i - 1, a] + rise
                psi[i, a] = psi[i - 1, a] + rise * psi_step[i - 1]
        for a in range(size):
            count[a] += onset[i, a] <= q[a]
    compliance, boundary = np.empty(size), np.empty(size)
    for a in range(size):
        k = count[a] - 1
        if k < 0:
            compliance[a], boundary[a] = solid, -1.0
        elif k < levels - 1:
            below, above = onset[k, a], onset[k + 1, a]
            y_s = heights[k] + (q[a] - below) / (above - below) * dy
            rate = (above - below) / dy
            compliance[a] = (psi[k, a] + rate * psi_rate * (1 / (height / 2 - y_s) ** 2 - inv_t2[k])) / q[a]
            boundary[a] = y_s
        else:
            compliance[a] = (psi[k, a] + (q[a] - onset[k, a]) * free) / q[a]
            boundary[a] = heights[levels - 1]
    return compliance, boundary


def anderson(g, f, dg, df, count):
    """`CurvatureLaw._anderson`: x' = g − Σγ_j·Δg_j, γ of least ‖f − Σγ_j·Δf_j‖ over the first `count` pairs
    (Gaussian elimination with partial pivoting; g itself when the normal equations are singular)."""
    if count == 0:
        return g.copy()
    gram, gamma = np.empty((count, count)), np.empty(count)
    for i in range(count):
        for j in range(count):
            gram[i, j] = np.dot(df[i], df[j])
        gram[i, i] *= 1 + 1e-10
        gamma[i] = np.dot(df[i], f)
    for col in range(count):
        pivot = col
        for row in range(col + 1, count):
            if abs(gram[row, col]) > abs(gram[pivot, col]):
                pivot = row
        if gram[pivot, col] == 0:
            return g.copy()
        if pivot != col:
            for j in range(count):
                gram[col, j], gram[pivot, j] = gram[pivot, j], gram[col, j]
            gamma[col], gamma[pivot] = gamma[pivot], gamma[col]
        for row in range(col + 1, count):
            factor = gram[row, col] / gram[col, col]
            for j in range(col, count):
                gram[row, j] -= factor * gram[col, j]
            gamma[row] -= factor * gamma[col]
    for col in range(count - 1, -1, -1):
        for j in range(col + 1, count):
            gamma[col] -= gram[col, j] * gamma[j]
        gamma[col] /= gram[col, col]
    x = g.copy()
    for i in range(count):
        x -= gamma[i] * dg[i]
    return x


def fixed_point(continuum, params, arrays, scalars):
    """The loop of `CurvatureLaw._iterate` for the continuum formulation (`continuum`: y_s is continuum with κ in the
    iterate) or the finite-n one, on the sections `active` with `arrays` = (their q, ΔM = M − M_o and κ_o, active,
    N, M, κ and slip state of all sections, limits (sections, heights), start iterate x (empty: none), the pairs
    Δg, Δf) and `scalars` = (how many pairs are set, the scale of y_s, evaluations so far, at most, the tolerance
    of the limits (MPa), h (mm)); κ, the slip state and the pairs are updated in place. Returns (compliance, slip
    state, limits, x, pairs set, scale, evaluations, converged)."""
    q, dm, kappa0, active, N, M, kappa, slip, limits, x, dg, df = arrays
    count, scale, evaluations, iterations, threshold, height = scalars
    weights = carry_weights(M)
    size, memory = q.size, dg.shape[0]
    previous_g, previous_f = np.empty(0), np.empty(0)
    done = False
    while True:
        carried = carry(limits, weights, active)
        compliance, state = continuum_secant(params, q, carried) if continuum else \
            discrete_secant(params, q, carried)
        if done or evaluations >= iterations:
            break
        g = np.empty(2 * size if continuum else size)
        g[:size] = kappa0 + dm * compliance
        if continuum:  # y_s is continuous and feeds the pressure: mix it with κ (scaled to κ)
            if scale == 0:
                scale = np.max(np.abs(g[:size])) / height + 1e-300
            g[size:] = scale * np.maximum(state, 0.0)
        if x.size == 0:
            x = g
        else:
            f = g - x
            if previous_g.size:
                if count == memory:  # the oldest pair goes
                    for j in range(memory - 1):
                        dg[j], df[j] = dg[j + 1], df[j + 1]
                    count -= 1
                dg[count] = g - previous_g
                df[count] = f - previous_f
                count += 1
            previous_g, previous_f = g, f
            x = anderson(g, f, dg, df, count)
        for a in range(size):
            kappa[active[a]] = x[a]
            slip[active[a]] = x[size + a] / scale if continuum else state[a]
        new = continuum_limits(params, N, M, kappa, slip) if continuum else discrete_limits(params, N, M, kappa, slip)
        evaluations += 1
        done = True
        for i in range(new.shape[0]):
            for j in range(new.shape[1]):
                done &= abs(new[i, j] - limits[i, j]) <= threshold
        limits = new
    return compliance, state, limits, x, count, scale, evaluations, done


def pressure(continuum, params, N, M, kappa, slip, heights, levels):
    """The interface pressure p (MPa) of every section (N, M, κ, slip state) at |y| = `heights` (continuum) or at
    the finite-n `levels` (their indices), (heights, sections): what the formulation's `_pressure` gives, for the
    accepted states of a whole curve at once (`CurvatureLaw.review`)."""
    numbers = params[3]
    out = np.empty((heights.size, kappa.size))
    if continuum:
        height, width, vacuum = numbers[0], numbers[2], numbers[3]
        for i in range(kappa.size):
            y_s = max(slip[i], 0.0)
            factor = (-kappa[i] / width) * (-6 * M[i] / ((height + y_s) * (height - 2 * y_s) ** 2))  # Eq. 12
            t2 = (height / 2 - y_s) ** 2
            for j in range(heights.size):
                eta = max(heights[j] - y_s, 0.0)
                out[j, i] = vacuum + factor * (t2 - eta * eta)
        return out
    table, width, vacuum = params[2], numbers[3], numbers[4]
    count = table.shape[1] // 3
    for i in range(kappa.size):
        c, row = -kappa[i] / width, table[int(slip[i]) + 1]
        for j in range(levels.size):
            k = levels[j]
            out[j, i] = vacuum + c * (row[k] * N[i] + row[count + k] * M[i] + row[2 * count + k] * kappa[i])
    return out


@cache
def kernel():
    """{'fixed_point': compiled `fixed_point`, 'pressure': compiled `pressure`}, or None without numba (the optional
    extra 'fast'). Loaded from numba's cache (or compiled, some 5–15 s once) by the first use."""
    try:
        from numba import njit
    except ImportError:
        return None
    global carry_weights, carry, anderson, discrete_limits, discrete_secant, continuum_limits, continuum_secant
    jit = njit(cache=True)  # the compiled loop calls the compiled helpers
    carry_weights, carry, anderson = jit(carry_weights), jit(carry), jit(anderson)
    discrete_limits, discrete_secant = jit(discrete_limits), jit(discrete_secant)
    continuum_limits, continuum_secant = jit(continuum_limits), jit(continuum_secant)
    return dict(fixed_point=jit(fixed_point), pressure=jit(pressure))
