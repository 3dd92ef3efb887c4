"""Event-driven predictor of the small-geometry layer-wise model with the vacuum contact law.

There the incremental problem is piecewise linear in the load factor λ: while no interface point changes state,
du/dλ = v solves K_t·v = f − Σ_slip c·s·dτ_c/dλ·bᵀ (K_t the consistent tangent, s = ±1 the sense of a slipping
point, τ_c = μ·(p + |λ|·T/(b·l)) its capacity, `Solver.capacity`), the stuck tractions move by k_t·B·v and the
slipping ones follow ±τ_c. `walk` follows this path from the converged state to the next load factor, event by event
(a stuck point reaching ±τ_c), switching the points that reach it together and re-solving v (`Solver.solve_tangent`:
Woodbury for a few points, a fresh factorisation for many). The result is only Newton's start (`Solver.step`): the
return mapping and the residual decide, so the answer is that of the backward-Euler step, and where the walk would
leave it (a point reversing after an event inside the step) the walk stops and Newton takes over from there.
"""

from __future__ import annotations

import numpy as np

from .banded import LOW_RANK
from .mesh import norm

#: most events followed in one load step before Newton takes over
EVENTS = 24
#: most factorisations in one walk: further events that would need one are left to Newton (`slip_ahead`)
FACTORISATIONS = 1
#: points whose event falls within this fraction of the step after the first one switch together (Newton
#: then corrects the few switched early, usually in one iteration without a factorisation)
WINDOW = 1e-2
#: a point counts as at its capacity when |τ| ≥ (1 − AT_CAP)·τ_c
AT_CAP = 1e-9
#: most re-solves of the rate problem at one event (a slipping point that would unload sticks, and back)
RATE_PASSES = 4


def walk(run, previous, start: float, target: float) -> np.ndarray | None:
    """Displacement at `target` (or as far as the events allow, then extrapolated) along the piecewise linear
    path from the converged state of `run` at `start`. Where a slip front runs (more than `LOW_RANK` points
    reach their capacity in the step after the first event), or the step crosses λ = 0, the previous step's
    increment scaled (`extrapolate`) instead, which follows a front better; None if a rate problem does not
    settle."""
    if start * target < 0:
        return extrapolate(run.u, previous, start, target)
    direction = 1.0 if target > start else -1.0
    side = 1 if (start if start != 0 else direction) > 0 else -1
    cap_rate = side * run.mu * run.contact[side] / run.weight  # dτ_c/dλ, MPa
    kt, op = run.kt, run.slip_op
    u = run.u.copy()
    tau = np.clip(kt * (op @ u - run.gp), -run.cap, run.cap)
    lam = start
    cap = run.capacity(lam)
    sense = np.sign(tau)
    slipping = np.abs(tau) >= (1 - AT_CAP) * cap
    factorisations = run.factorisations
    v = np.zeros_like(u)
    exact = True  # no point switched before it reached its capacity

    def stop(event: int) -> np.ndarray | None:
        """Newton's start where the walk stops: the previous increment scaled before the first event, else the
        walk so far extrapolated with its last rate."""
        return extrapolate(run.u, previous, start, target) if event == 0 else u + direction * abs(target - lam) * v

    for event in range(EVENTS):
        sense = np.where(slipping, sense, np.sign(tau))
        rate = None
        for _ in range(RATE_PASSES):
            state = np.where(slipping, sense, 0).astype(np.int8)
            held = np.where(slipping, sense * cap_rate, 0.0)
            if run.factorisations - factorisations >= FACTORISATIONS and run.needs_factorisation(state == 0):
                return stop(event)  # a moving slip front: Newton does it for less
            v, rate = rates(run, state, held)
            unload = slipping & (sense * (rate - held / kt) * direction < 0)
            outward = ~slipping & (np.abs(tau) >= (1 - AT_CAP) * cap) \
                & (sense * (kt * rate - sense * cap_rate) * direction > 0)
            if not (unload.any() or outward.any()):
                break
            if event > 0 and unload.any():  # a reversal inside the step: backward Euler leaves the path here
                return stop(event)
            slipping = (slipping & ~unload) | outward
        else:
            return None
        remaining = abs(target - lam)
        a = kt * rate * direction  # stuck traction per unit |Δλ|
        e = cap_rate * direction  # capacity per unit |Δλ|
        with np.errstate(divide="ignore", invalid="ignore"):
            up = np.where(a - e > 0, (cap - tau) / (a - e), np.inf)
            down = np.where(-a - e > 0, (cap + tau) / (-a - e), np.inf)
        hit = np.where(slipping, np.inf, np.maximum(np.minimum(up, down), 0.0))
        first = float(hit.min())
        if first >= remaining:
            u += direction * remaining * v
            if exact:
                run.walked = (u, np.where(slipping, sense, 0).astype(np.int8))
            return u
        switch = hit <= first + WINDOW * remaining
        exact = exact and not np.any(switch & (hit > first * (1 + AT_CAP)))
        if np.count_nonzero(hit < remaining) - np.count_nonzero(switch) > LOW_RANK:  # a slip front
            return stop(event)
        u += direction * first * v
        lam += direction * first
        tau = np.where(slipping, sense * (cap + e * first), tau + a * first)
        cap = run.capacity(lam)
        sense = np.where(switch, np.where(up <= down, 1.0, -1.0), sense)
        tau = np.where(switch, sense * cap, tau)
        slipping |= switch
    return u + direction * abs(target - lam) * v


def rates(run, state: np.ndarray, held: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(du/dλ, dg/dλ) of the interface `state` whose slipping points' tractions change by `held` per unit λ (MPa),
    kept on `run` for the next call with the same state (most load steps change nothing). One step of iterative
    refinement on the tangent without the floating sheets' regularisation where the residual exceeds the Newton
    tolerance (the Woodbury identity leaves more than the factors alone): the walk's error grows with it."""
    key = state.tobytes() + held.tobytes()
    if getattr(run, "rate_cache", (None,))[0] != key:
        rhs = run.force - run.slip_op_t @ (run.weight * held)
        v = run.solve_tangent(state, rhs)
        stiffness = run.weight * run.kt * (state == 0)  # the tangent without FLOATING_TANGENT
        residual = rhs - run.bulk @ v - run.slip_op_t @ (stiffness * (run.slip_op @ v))
        if norm(residual) > run.options.tolerance * norm(rhs):
            v += run.solve_tangent(state, residual)
        run.rate_cache = (key, v, run.slip_op @ v)
    return run.rate_cache[1], run.rate_cache[2]


def extrapolate(u: np.ndarray, previous, current: float, target: float) -> np.ndarray | None:
    """The last step's displacement increment scaled to the step current → target when both go the same way (it
    guesses most stick/slip changes), else None (start from the converged state u)."""
    if previous is None or (target - current) * (current - previous[0]) <= 0:
        return None
    return u + (target - current) / (current - previous[0]) * (u - previous[1])
