"""The fixed point on κ that the CLJM formulations with the curvature contact law share (curvature.py): the limits
carried along s (`Carried`) and the iteration with its Anderson update (`CurvatureLaw`, mixed into a consistent
formulation). Units: N, mm, MPa; compliance 1/(N·mm²).
"""

from __future__ import annotations

import numpy as np

from . import fast_contact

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
    by more than `tolerance`·μp (at most `iterations` evaluations of the limits, or `budget` when the solver sets
    it: the large-geometry shape iteration lets the fixed point converge along with the shape). Started from the
    limits of the last response of the step or else extrapolated from the last two accepted states (with the
    iterate they come from), and accelerated by an Anderson update on κ of the sections that may slip, whose
    difference pairs are kept from one response to the next; a section below the vacuum law's first onset q_slip is
    fully jammed whatever its limit (p ≥ p_vac on a monotonic path: docs/cljm.md), so its κ is the solid one and
    is not iterated. The pressure of the accepted states is evaluated once, in `review`.
    Monotonic load paths only (no Masing branches)."""

    heights: np.ndarray  # |y| (mm) at which the limits are evaluated
    mixed_slip = False  # whether the slip state is a continuous y_s that the Anderson update mixes with κ
    kernel = None  # `fast_contact.kernel()`: the compiled fixed point and pressure (numba), or None: numpy
    # the limits are not in the shape Newton's Jacobian, so the shape iteration converges linearly: a tighter stop
    # keeps tip deflections within 1e-6 of a solve converged to 1e-13 rad (1e-4: 2–4e-6; docs/cljm.md)
    shape_relative = 3e-5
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
    def converged(self) -> bool:
        """Whether the last response's limits met the tolerance (before any: the unloaded start, nothing to solve)."""
        return self.last is None or bool(self.last[2])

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
            if active.size == q.size:  # every section may slip (the arrays are the fixed point's own)
                compliance, slip = c_a, s_a
            else:
                compliance[active], slip[active] = c_a, s_a
        self.evaluations += evaluations
        self.latest = limits
        self.slope_at = (slip, compliance)
        self.last = (slip, evaluations, done)
        kappa = origin.kappa + (dm if active.size else M - origin.M) * compliance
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
            picked = (q, dm, kappa0) if active.size == q.size else (q[active], dm[active], kappa0[active])
            arrays = (*picked, active, N, M, kappa, slip.astype(float), limits, np.empty(0) if x is None else x, dg,
                      df)  # (the kernel reads q, ΔM, κ_o and writes κ, the slip state and the pairs)
            scalars = (count, self.scale, evaluations, self.budget or self.iterations, threshold, self.law.height)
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
            if done or evaluations >= (self.budget or self.iterations):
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
