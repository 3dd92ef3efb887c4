"""The curvature contact law (`contact.ContactLaw`, kind 'curvature') in the CLJM: the finite-n and continuum
formulations with a friction limit L(y) = μ·max(p(y), 0) that follows the interface pressure
p = p_vac − κ(S(y) − f(y)·N)/b of the deformed section (docs/cljm.md, "The curvature contact law").

Both are local section laws with the section's own limits (carried along s from the end of zero moment), solved
per response by one fixed point on κ shared here (`CurvatureLaw`). Units: N, mm, MPa; compliance 1/(N·mm²).
"""

from __future__ import annotations

import numpy as np

from ..result import FULL_JAMMING, FULL_SLIPPING, HALF_SLIPPING
from . import fast_contact
from .formulations import ConsistentFormulation, DiscreteFormulation
from .section import SectionLaw

#: continuum formulation: heights of the limit grid on 0 ≤ y ≤ h/2 − δ (the slip boundary's range); the
#: deflection changes by < 1e-5 relative from 65 to 257 (docs/cljm.md)
GRID = 33
#: difference pairs of the Anderson update, kept across responses (2: 265 evaluations of the limits in the FEA
#: continuum large-geometry run, 4: 210, 6: 211, 8: 208; finite-n 243/225/239/247)
MEMORY = 4


class Carried:
    """The limit each section's sheet forces have accumulated: L̄ = ∫L·|dM| / ∫|dM| from the end of zero
    moment (the free end, a support) to the section (sheets slipped all the way, dF/ds = b·L), the local L
    where |M| = 0. Built once per moment field M (sections), called with limits (heights, sections) in MPa;
    with a uniform L it is L."""

    def __init__(self, M):
        dm = np.abs(np.diff(M))
        self.half_dm = 0.5 * dm
        w_left = np.concatenate([[0.0], np.cumsum(dm)])
        w_right = w_left[-1] - w_left
        free = np.abs(M[[0, -1]]) <= 1e-12 * max(float(np.max(np.abs(M))), 1e-300)
        use_right = free[1] & (~free[0] | (w_right < w_left)) if free.any() else w_right < w_left
        weight = np.where(use_right, w_right, w_left)
        self.right, self.local = use_right, np.flatnonzero(weight <= 0)
        self.all_right = bool(use_right.all())
        with np.errstate(divide="ignore"):
            self.inverse = np.where(weight > 0, 1.0 / weight, 0.0)

    def __call__(self, limits):
        area = np.empty(limits.shape)
        area[:, 0] = 0.0
        np.add(limits[:, 1:], limits[:, :-1], out=area[:, 1:])
        area[:, 1:] *= self.half_dm
        np.cumsum(area[:, 1:], axis=1, out=area[:, 1:])
        if self.all_right:  # (the usual case: a cantilever, from its free end)
            np.subtract(area[:, -1:], area, out=area)
        else:
            area = np.where(self.right, area[:, -1:] - area, area)
        area *= self.inverse
        area[:, self.local] = limits[:, self.local]
        return area


class CurvatureLaw:
    """The fixed point of a formulation with the curvature contact law, mixed into a consistent formulation.

    Per response: the limits L (heights, sections) from κ and the slip state (`_limits`), carried along s
    (`Carried`), give each section's secant compliance and slip state (`_secant`) and so κ, until no limit moves
    by more than `tolerance`·μp (at most `iterations` evaluations of the limits). Started from the limits of the
    last response of the step or else extrapolated from the last two accepted states (with the iterate they come
    from), and accelerated by an Anderson update on κ of the sections that may slip, whose difference pairs are
    kept from one response to the next; a section below the vacuum law's first onset q_slip is
    fully jammed whatever its limit (p ≥ p_vac on a monotonic path: docs/cljm.md), so its κ is the solid one and
    is not iterated. The pressure of the accepted states is evaluated once, in `review`.
    Monotonic load paths only (no Masing branches)."""

    heights: np.ndarray  # |y| (mm) at which the limits are evaluated
    mixed_slip = False  # whether the slip state is a continuous y_s that the Anderson update mixes with κ
    kernel = None  # `fast_contact.kernel()`: the compiled fixed point and pressure (numba), or None: numpy
    params: tuple  # the formulation's constants for the kernel

    def _fixed_point(self, contact, tolerance: float, iterations: int):
        self.contact, self.tolerance, self.iterations = contact, tolerance, iterations
        self.kernel = fast_contact.kernel()
        self.solid = float(self.model.secant_compliance(np.zeros(1))[0])  # the vacuum law's, bit for bit
        self.accepted = []  # (max|M|, limits (heights, sections) MPa) of the last two accepted states
        self.latest = None  # the limits of the last response since the last accepted state, if any
        self.last = None  # (slip, evaluations, converged) of the last response
        self.slope_at = (None, None)  # (slip state, secant compliance 1/(N·mm²)) of the last response
        self.records: list[tuple] = []  # (N, M, κ, slip state) of every accepted state
        self.loads: list[float] = []
        self.worst_iterations = 0
        self.unconverged: list[float] = []
        self.evaluations = 0  # evaluations of the limits in all responses (benchmarks)
        self.pairs = (np.empty((MEMORY, 0)), np.empty((MEMORY, 0)), 0)  # (Δg, Δf) rows of the last iterates of the
        # fixed point, kept across responses, and how many rows are set
        self.latest_x = None  # the iterate (κ, scaled y_s) `latest` was evaluated at
        self.scale = 0.0  # of y_s against κ in the iterate (continuum): fixed at the first slip

    @property
    def accuracy(self) -> float:
        """The fixed point's relative tolerance on the limits: the response is the same function of the forces
        only to about this (the start differs from one call to the next)."""
        return self.tolerance

    def _pressure(self, N, M, kappa, slip, heights=None) -> np.ndarray:
        """p (MPa) at |y| = `heights` (mm; default `self.heights`, finite-n: levels only) of every section with the
        slip state `slip`, (heights, sections)."""
        raise NotImplementedError

    def _secant(self, q, limits):
        """(secant compliance, slip state) of sections with shear measure q and carried limits (heights, q.size)."""
        raise NotImplementedError

    def _code(self, slip) -> np.ndarray:
        """The stage code (FULL_JAMMING, HALF_SLIPPING, FULL_SLIPPING) of a slip state."""
        raise NotImplementedError

    def _boundary(self, slip) -> np.ndarray:
        """The slip boundary y_s (mm) of a slip state."""
        raise NotImplementedError

    def _tangent(self, slip) -> np.ndarray:
        """dψ/dq (1/(N·mm²)) of a slip state: the stiffness that carries a further dQ·ds of moment."""
        raise NotImplementedError

    def _jammed(self, size: int):
        """The slip state of fully jammed sections."""
        raise NotImplementedError

    def _vacuum_slip(self, q):
        """The slip state of the vacuum law at shear measure q."""
        raise NotImplementedError

    def _limits(self, N, M, kappa, slip) -> np.ndarray:
        return self.contact.friction * np.maximum(self._pressure(N, M, kappa, slip), 0.0)  # never negative

    def response(self, Q, M, old, origin, N=None):
        q = np.maximum(self.measure(Q, origin), old["q_eff"])
        N = np.zeros_like(q) if N is None else N
        compliance = np.full(q.shape, self.solid)
        slip = self._jammed(q.size)
        active = np.flatnonzero(q >= self.model.q_slip)  # below q_slip no limit ≥ μp can make a section slip
        evaluations, done, limits = 0, True, None
        if active.size:
            dm = M - origin.M
            kappa = origin.kappa + dm * compliance
            limits, x = self._start(M)  # and the iterate (κ, scaled y_s) they come from
            if limits is None:  # the first slip: the limits at the vacuum law's κ and slip state
                kappa[active] += dm[active] * (self.secant_compliance(q[active]) - self.solid)
                slip[active] = self._vacuum_slip(q[active])
                limits, evaluations = self._limits(N, M, kappa, slip), 1
                if self.kernel is not None:
                    limits = np.ascontiguousarray(limits.T)  # the kernel's layout: (sections, heights)
            size = (2 if self.mixed_slip else 1) * active.size
            if x is not None and x.size != size:
                x = None  # another set of sections may slip
            if x is None or self.pairs[0].shape[1] != size:
                self.pairs = (np.empty((MEMORY, size)), np.empty((MEMORY, size)), 0)  # (Δg, Δf, how many)
            c_a, s_a, limits, x, evaluations, done = self._iterate(q, M, N, dm, origin.kappa, active, kappa, slip,
                                                                   limits, x, evaluations)
            self.latest_x = x
            compliance[active], slip[active] = c_a, s_a
        self.evaluations += evaluations
        self.latest = limits
        self.slope_at = (slip, compliance)
        self.last = (slip, evaluations, done)
        kappa = origin.kappa + (M - origin.M) * compliance
        return kappa, self._boundary(slip), q, compliance

    def _iterate(self, q, M, N, dm, kappa0, active, kappa, slip, limits, x, evaluations):
        """The fixed point of one response on the sections `active` from `limits` and the iterate `x` (None: none):
        until no limit moves by more than `tolerance`·μp, then the section law at the last limits (the response is
        then the same function of the forces whatever the start, to the tolerance: the redundants' Newton needs it).
        (compliance, slip state of the active sections, limits, x, evaluations, converged); the compiled
        `fast_contact.fixed_point` when numba is installed, else numpy."""
        dg, df, count = self.pairs
        threshold = self.tolerance * self.law.mu_p
        if self.kernel is not None:
            arrays = (q[active], dm[active], kappa0[active], active, N, M, kappa, slip.astype(float), limits,
                      np.empty(0) if x is None else x, dg, df)
            scalars = (count, self.scale, evaluations, self.iterations, threshold, self.law.height)
            c_a, s_a, limits, x, count, self.scale, evaluations, done = self.kernel["fixed_point"](
                self.mixed_slip, self.params, arrays, scalars)
            self.pairs = (dg, df, count)
            return c_a, s_a.astype(slip.dtype), limits, x, evaluations, done
        if active.size == q.size:
            active = slice(None)  # (a slice indexes faster)
        q_a, dm_a, k0_a = q[active], dm[active], kappa0[active]
        carried, previous, done = Carried(M), None, False
        while True:
            c_a, s_a = self._secant(q_a, carried(limits)[:, active])
            if done or evaluations >= self.iterations:
                break
            g = k0_a + dm_a * c_a
            if self.mixed_slip:  # y_s is continuous and feeds the pressure: mix it with κ (scaled to κ)
                self.scale = self.scale or float(np.max(np.abs(g))) / self.law.height + 1e-300
                g = np.concatenate([g, self.scale * np.maximum(s_a, 0.0)])
            if x is None:
                x = g
            else:
                f = g - x
                if previous is not None:
                    if count == MEMORY:  # the oldest pair goes
                        dg[:-1], df[:-1], count = dg[1:].copy(), df[1:].copy(), count - 1
                    dg[count], df[count], count = g - previous[0], f - previous[1], count + 1
                previous = (g, f)
                x = self._anderson(g, f, dg[:count], df[:count])
            kappa[active] = x[:c_a.size]
            slip[active] = x[c_a.size:] / self.scale if self.mixed_slip else s_a
            new = self._limits(N, M, kappa, slip)
            evaluations += 1
            done = np.max(np.abs(new - limits)) <= threshold
            limits = new
        self.pairs = (dg, df, count)
        return c_a, s_a, limits, x, evaluations, done

    def curvature_slope(self, Q, M, q, old, origin):
        """∂κ/∂Q at fixed M of the last response (limits held): (M − M_o)·dS/dq with dS/dq = (dψ/dq − S)/q, dψ/dq
        the tangent compliance of the slip state, where the section is on its virgin branch, else 0."""
        slip, secant = self.slope_at
        tangent = self._tangent(slip)
        with np.errstate(divide="ignore", invalid="ignore"):
            ds = np.where(q > 0, (tangent - secant) / q, 0.0)
        virgin = self.measure(Q, origin) >= old["q_eff"]
        return np.where(virgin, (M - origin.M) * ds * np.sign(Q - origin.Q) / origin.m, 0.0)

    def _start(self, M):
        """(limits, iterate) the fixed point starts from: the last response's since the last accepted state, else
        the last two accepted states' extrapolated linearly in max|M| (at most one step ahead); None before any."""
        if self.latest is not None:
            return self.latest, self.latest_x
        if not self.accepted:
            return None, None
        if len(self.accepted) == 1:
            return self.accepted[0][1:]
        (m0, l0, x0), (m1, l1, x1) = self.accepted
        ratio = min(max((float(np.max(np.abs(M))) - m1) / (m1 - m0) if m1 > m0 else 0.0, 0.0), 1.0)
        x = x1 + ratio * (x1 - x0) if x0 is not None and x1 is not None and x0.size == x1.size else None
        return l1 + ratio * (l1 - l0), x

    @staticmethod
    def _anderson(g, f, dg, df):
        """The next iterate of x = G(x) from g = G(x) and f = g − x (Anderson mixing: the combination of the
        residuals of least norm, x' = g − Σγ_j·Δg_j) with the differences (Δg, Δf) (rows of `dg`, `df`) of earlier
        iterates, of this response and the last ones (their secants of G carry over: the map changes little)."""
        if not dg.shape[0]:
            return g
        gram = df @ df.T  # the normal equations, regularised against nearly dependent differences
        gram.flat[::dg.shape[0] + 1] *= 1 + 1e-10
        try:
            gamma = np.linalg.solve(gram, df @ f)
        except np.linalg.LinAlgError:  # a zero difference
            return g
        return g - gamma @ dg

    def section_state(self, state):
        if self.last is None:  # the unloaded start
            return self.state(state["q_eff"])
        return self._code(self.last[0])

    def record(self, state, alpha):
        slip = self._jammed(state["M"].size) if self.last is None else self.last[0]  # None: the unloaded start
        self.records.append((state["N"], state["M"], state["kappa"], slip))
        if self.latest is None:  # no section could slip: no limits to start from
            self.accepted = []
        else:
            self.accepted = [*self.accepted[-1:], (float(np.max(np.abs(state["M"]))), self.latest, self.latest_x)]
        self.latest = None
        if self.last is not None:
            self.worst_iterations = max(self.worst_iterations, self.last[1])
            if not self.last[2]:
                self.unconverged.append(alpha)
        self.loads.append(alpha)

    def review(self, fields, at):
        flags, extras = super().review(fields, at)
        N, M, kappa, slip = (np.concatenate(v) for v in zip(*self.records, strict=True))
        steps = len(self.records)
        interface_y = -self.law.height / 2 + self.law.delta * np.arange(1, self.law.layers)  # bottom to top
        # the stack's interfaces (the two halves' |y| once each) and the ends of the grid, where p is lowest: p is
        # monotonic in |y| (continuum: p + c·(t² − (|y| − y_s)₊²)); the finite-n levels are the interfaces
        wanted = np.concatenate([np.abs(interface_y), self.heights[[0, -1]]])
        _, first, index = np.unique(np.round(wanted, 9), return_index=True, return_inverse=True)
        heights = wanted[first]
        if self.kernel is not None:
            levels = self._levels_at(heights) if not self.mixed_slip else np.zeros(0, dtype=np.int64)
            pressure = self.kernel["pressure"](self.mixed_slip, self.params, N, M, kappa, slip.astype(float), heights,
                                               levels)
        else:
            pressure = self._pressure(N, M, kappa, slip, heights)
        pressure = pressure.reshape(heights.size, steps, -1).transpose(1, 0, 2)
        if np.any(pressure <= 0):  # (steps, heights, sections)
            step, level, section = np.argwhere(pressure <= 0)[0]
            flags.append(f"the sheets would separate (p_k ≤ 0, friction limit 0 there) at |y| = "
                         f"{heights[level]:.4g} mm, section {section}, from {at(step)}")
        if self.unconverged:
            flags.append(f"the curvature-pressure fixed point did not converge in {self.iterations} iterations "
                         f"at {len(self.unconverged)} steps, first at load factor {self.unconverged[0]:.4g}")
        at_interfaces = pressure[:, index[:interface_y.size], :]  # the layers model's layout
        extras.update(pressure=at_interfaces, interface_y=interface_y, pressure_iterations=self.worst_iterations,
                      pressure_evaluations=self.evaluations)
        return flags, extras


class CurvatureDiscreteFormulation(CurvatureLaw, DiscreteFormulation):
    """The finite-n variant with the curvature contact law: each interface level j slips at its own limit
    L_j = μ·max(p_j, 0), p_j = p − κ·(S_j − f_j·N)/b with S_j the force of the sheets above it from this
    formulation's σ (`_layers_sigma` at the sheet centroids, whose force it is exactly: σ is linear within each
    sheet; tabulated per slip level, since σ is linear in N, M and κ). The onsets are `DiscreteLaw.gain` applied
    to the section's own carried limits, and ψ and S(q) follow from them as in the vacuum law."""

    def __init__(self, section: SectionLaw, youngs_modulus: float, contact, tolerance: float = 1e-6,
                 iterations: int = 50):
        super().__init__(section, youngs_modulus)
        self._fixed_point(contact, tolerance, iterations)
        n, d, h = section.layers, section.delta, section.height
        model, E = self.model, youngs_modulus
        self.heights = model.levels
        upper = np.rint((model.levels + h / 2) / d).astype(int) - 1  # interface (0 at the bottom) of level j
        self.fraction = ((n - 1 - upper) / n)[:, None]  # f_j of that interface
        # S_j = T_N·N + T_M·M + T_κ·κ at slip level k (row k + 1), from the sheets' forces at unit N, M, κ
        centres = -h / 2 + (np.arange(n) + 0.5) * d
        levels = np.arange(-1, len(model.levels))[:, None]
        table = []
        for unit in np.eye(3):
            forces = self._layers_sigma(centres[None, :], *unit, 0.0, levels) * section.width * d
            table.append(np.cumsum(forces[:, ::-1], axis=1)[:, ::-1][:, upper + 1].T)
        self.table = np.concatenate(table)  # (3m, levels + 1): N per N, N·mm and 1/mm
        self.table_less_fn = self.table.copy()  # S_j − f_j·N per N in its first m rows
        self.table_less_fn[:len(model.levels)] -= self.fraction
        # ψ(q) = Σ_{i ≤ k} onset_i·d_i + q·c_k past onset k, c = 1/(E·I_k) the tangent compliances
        self.tangent_compliance = 1.0 / (E * model.tangent)
        self.steps = np.concatenate([[self.solid], self.tangent_compliance[:-1]]) - self.tangent_compliance  # d
        self.params = fast_contact.discrete_params(self)

    def _limits(self, N, M, kappa, slip):
        """μ·max(p_j, 0) with p_j of `_pressure`, the f_j·N term folded into the table: p − κ·(S_j − f_j·N)/b."""
        m = self.heights.size
        rows = np.take(self.table_less_fn, slip + 1, axis=1)  # (3m, sections)
        c = (-self.contact.friction / self.law.width) * kappa
        out = rows[:m] * (c * N)
        out += rows[m:2 * m] * (c * M)
        out += rows[2 * m:] * (c * kappa)
        out += self.contact.friction * self.contact.pressure
        return np.maximum(out, 0.0, out=out)

    def _levels_at(self, heights):
        """The indices of the levels at |y| = `heights` (mm; the interfaces' heights)."""
        return np.argmin(np.abs(self.heights[:, None] - heights), axis=0)

    def _pressure(self, N, M, kappa, slip, heights=None):
        m = self.heights.size
        j = np.arange(m) if heights is None else self._levels_at(heights)
        rows = np.take(self.table, slip + 1, axis=1)  # (3m, sections)
        above = rows[j] * N + rows[m + j] * M + rows[2 * m + j] * kappa
        return self.contact.pressure_at(kappa, above, N, self.fraction[j])

    def _secant(self, q, limits):
        """S(q) = ψ(q)/q and the slip level with the onsets of `DiscreteLaw.gain` at the carried limits (made
        non-decreasing: a level whose onset falls below the one inside it slips with it)."""
        model = self.model
        onsets = model.onsets[:, None] + model.gain @ (limits - self.law.mu_p)
        np.maximum.accumulate(np.maximum(onsets, 0.0, out=onsets), axis=0, out=onsets)
        level = np.sum(onsets <= q, axis=0) - 1
        kk = np.maximum(level, 0)
        tangent = self.tangent_compliance[kk]
        psi = np.cumsum(onsets * self.steps[:, None], axis=0)[kk, np.arange(q.size)] + q * tangent
        positive = q > 0  # q = 0 past an onset only when μp = 0: the tangent there
        secant = np.where(positive, psi / np.where(positive, q, 1.0), tangent)
        return np.where(level < 0, self.solid, secant), level

    def _code(self, slip):
        code = np.where(slip < 0, FULL_JAMMING, HALF_SLIPPING)
        return np.where(slip == len(self.model.onsets) - 1, FULL_SLIPPING, code).astype(np.int8)

    def _boundary(self, slip):
        return np.where(slip >= 0, self.model.levels[np.maximum(slip, 0)], 0.0)

    def _tangent(self, slip):
        return np.where(slip >= 0, self.tangent_compliance[np.maximum(slip, 0)], self.solid)

    def _jammed(self, size):
        return np.full(size, -1)

    def _vacuum_slip(self, q):
        return self.model._level(q)


class CurvatureContinuumFormulation(CurvatureLaw, ConsistentFormulation):
    """The continuum formulation with the curvature contact law, the n → ∞ limit of the finite-n one
    (docs/cljm.md derives it). Each height y slips at L(y) = μ·max(p(y), 0) with the σ of Eq. 10 (blocks
    σ = N/(bh) + K_J(|y| − y_s)·sign y, core N/(bh); K_J = −Eκ below the full-slip threshold, Eq. 12), whose
    force above y gives p(y) = p − κ(S(y) − f(y)·N)/b = p + E·κ²·(t² − (|y| − y_s)₊²)/2, t = h/2 − y_s.
    With the carried limit L̄(y) on a grid of `GRID` heights 0 ≤ y ≤ h/2 − δ the vertex-at-boundary blocks
    become blocks whose shear parabola is tangent to L̄ at y_s, so the slip boundary reaches y_s at
        q(y_s) = b·∫_{−y_s}^{y_s} L̄ dy + (4/3)·b·L̄(y_s)·t + (1/3)·b·L̄'(y_s)·t²
    ((2/3)·μ·p·b·(h + y_s) when L̄ = μp), made non-decreasing; ψ(q) = ∫dq/(E·b·t³/6) (the blocks' own bending)
    exactly for q piecewise linear between grid heights, and above the last height the n free layers."""

    mixed_slip = True

    def __init__(self, section: SectionLaw, youngs_modulus: float, contact, tolerance: float = 1e-6,
                 iterations: int = 50, grid: int = GRID):
        super().__init__(section, youngs_modulus)
        self._fixed_point(contact, tolerance, iterations)
        h, b = section.height, section.width
        self.heights = np.linspace(0.0, section.y_s_max, grid)
        self.dy = self.heights[1] - self.heights[0]
        self.t = (h / 2 - self.heights)[:, None]  # block thickness at each grid height, mm
        self.fraction = self.t / h  # f(y) = (h/2 − y)/h
        # ψ between grid heights i − 1 and i per unit dq/dy: ∫ 6/(E·b·t³) dy = 3/(E·b)·(1/t_i² − 1/t_{i−1}²)
        self.psi_rate = 3 / (youngs_modulus * b)
        self.psi_step = self.psi_rate / self.dy * np.diff(1 / self.t**2, axis=0)
        self.block = 4 / 3 * b * self.t
        self.bend_central = b * self.t**2 / 3 * (0.5 / self.dy)  # (1/3)·b·t² over the differences' 2Δy
        self.free = 1.0 / (youngs_modulus * section.layers * b * section.delta**3 / 12)
        unit = np.eye(grid)
        self.psi_map = self._psi_rows(unit)
        onset_map = self._onset_rows(unit)
        self.onset_psi = np.concatenate([onset_map, self.psi_map @ onset_map])  # (2·grid, grid)
        self.params = fast_contact.continuum_params(self)

    def _limits(self, N, M, kappa, slip):
        """μ·max(p(y), 0) with p(y) of `_pressure`, its f·N terms cancelled: p − κ·K_J·b·(t² − (y − y_s)₊²)/(2b)."""
        h = self.law.height
        y_s = np.maximum(slip, 0.0)
        half_k = -6 * M / ((h + y_s) * (h - 2 * y_s) ** 2)  # K_J·b/2, N/mm³ (Eq. 12)
        out = self.heights[:, None] - y_s
        np.maximum(out, 0.0, out=out)
        out *= out
        np.subtract((h / 2 - y_s) ** 2, out, out=out)
        out *= (-self.contact.friction / self.law.width) * kappa * half_k
        out += self.contact.friction * self.contact.pressure
        return np.maximum(out, 0.0, out=out)

    def _pressure(self, N, M, kappa, slip, heights=None):
        """p(y) with S(y) = f·N + K_J·b·(t² − (y − y_s)₊²)/2 of Eq. 10 with N_J/A_J → N/(bh) (uniform: it cancels
        against f·N) and K_J = −12M/(b(h + y_s)(h − 2y_s)²) (Eq. 12; = −Eκ below the full-slip threshold)."""
        h = self.law.height
        y = (self.heights if heights is None else np.asarray(heights))[:, None]
        fraction = (h / 2 - y) / h  # f(y)
        y_s = np.maximum(slip, 0.0)
        half_k = -6 * M / ((h + y_s) * (h - 2 * y_s) ** 2)  # K_J·b/2, N/mm³
        above = np.maximum(y - y_s, 0.0)  # η₊, then S(y) of Eq. 10 integrated above y, in place (all steps at once)
        above *= above
        np.subtract((h / 2 - y_s) ** 2, above, out=above)
        above *= half_k
        above += fraction * N
        return self.contact.pressure_at(kappa, above, N, fraction)

    def onsets(self, limits):
        """(q(y), ψ(y)) at the grid heights for carried limits (heights, sections): the shear force at which the
        slip boundary reaches each height (N, non-decreasing) and ψ there (1/(N·mm)). Both are linear in the limits
        while the onsets rise: one product with the matrix of `_onset_rows` and `_psi_rows`."""
        m = self.heights.size
        both = self.onset_psi @ limits
        onset, psi = both[:m], both[m:]
        if np.any(onset[1:] < onset[:-1]):  # made non-decreasing
            onset = np.maximum.accumulate(onset, axis=0)
            psi = self.psi_map @ onset
        return onset, psi

    def _onset_rows(self, limits):
        """The onsets before they are made non-decreasing, linear in the limits (heights, ...)."""
        onset = np.empty_like(limits)  # b·∫_{−y}^{y} L̄ dy (trapezoid) ...
        onset[0] = 0.0
        np.add(limits[1:], limits[:-1], out=onset[1:])
        onset[1:] *= self.law.width * self.dy
        np.cumsum(onset[1:], axis=0, out=onset[1:])
        onset += limits * self.block  # ... + (4/3)·b·L̄·t + (1/3)·b·L̄'·t², L̄'(y): 0 at mid-height (L̄ is even),
        onset[1:-1] += (limits[2:] - limits[:-2]) * self.bend_central[1:-1]  # central inside, one-sided at the top
        onset[-1] += (3 * limits[-1] - 4 * limits[-2] + limits[-3]) * self.bend_central[-1, 0]
        return onset

    def _psi_rows(self, onset):
        """ψ at the grid heights for non-decreasing onsets (heights, ...), linear in them."""
        psi = np.empty_like(onset)
        psi[0] = onset[0] * self.solid
        np.cumsum(np.diff(onset, axis=0) * self.psi_step, axis=0, out=psi[1:])
        psi[1:] += psi[0]
        return psi

    def _secant(self, q, limits):
        onset, psi = self.onsets(limits)
        inv_t2, dy, m = 1 / self.t**2, self.dy, self.heights.size
        k = np.sum(onset <= q, axis=0) - 1
        kk, up = np.clip(k, 0, m - 1), np.clip(k + 1, 0, m - 1)
        cols = np.arange(q.size)
        at, nxt = onset[kk, cols], onset[up, cols]
        with np.errstate(divide="ignore", invalid="ignore"):
            y_s = np.where(k < m - 1, self.heights[kk] + (q - at) / (nxt - at) * dy, self.heights[-1])
            rate = (nxt - at) / dy
            inside = psi[kk, cols] + rate * self.psi_rate * (1 / (self.law.height / 2 - y_s) ** 2 - inv_t2[kk, 0])
            full = psi[-1] + (q - onset[-1]) * self.free
            secant = np.where(k < m - 1, inside, full) / q
        return np.where(k < 0, self.solid, secant), np.where(k < 0, -1.0, y_s)

    def _code(self, slip):
        code = np.where(slip < 0, FULL_JAMMING, HALF_SLIPPING)
        return np.where(slip >= self.heights[-1], FULL_SLIPPING, code).astype(np.int8)

    def _boundary(self, slip):
        return np.maximum(slip, 0.0)

    def _tangent(self, slip):
        blocks = 2 * self.psi_rate / (self.law.height / 2 - np.maximum(slip, 0.0)) ** 3  # 1/(E·b·t³/6)
        return np.where(slip < 0, self.solid, np.where(slip >= self.heights[-1], self.free, blocks))

    def _jammed(self, size):
        return np.full(size, -1.0)

    def _vacuum_slip(self, q):
        return self.model.slip_boundary(q)
