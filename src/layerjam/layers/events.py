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
#: fewest load steps that `stretch` takes as one segment (a single step is as cheap by `quiet`)
STRETCH_STEPS = 2


def walk(run, previous, start: float, target: float) -> np.ndarray | None:
    """Displacement at `target` (or as far as the events allow, then extrapolated) along the piecewise linear
    path from the converged state of `run` at `start`. Where a slip front runs (more than `LOW_RANK` points
    reach their capacity in the step after the first event), or the step crosses λ = 0, the previous step's
    increment scaled (`extrapolate`) instead, which follows a front better; None if a rate problem does not
    settle.

    An event that needs a factorisation switches, with its own points, those that reach their capacity later in
    the step at the rate before it (at most `LOW_RANK`): each point that the factors leave out costs a Woodbury
    column (a back substitution, a sixth of a factorisation) at its event (FEA case n = 25: the clamp-end nodes of
    each slipping interface pair, four events of two points after each pair, now one). Such a walk's end is not
    exact: Newton, which corrects it in one iteration, decides."""
    if start * target < 0:
        return extrapolate(run.u, previous, start, target)
    direction = 1.0 if target > start else -1.0
    side = 1 if (start if start != 0 else direction) > 0 else -1
    surface = run.transfers
    cap_rate = side * run.mu * run.contact[side] / run.weight if surface else None  # dτ_c/dλ, MPa
    kt = run.kt
    tau, lam = run.tau, start
    cap = run.capacity(lam)
    if not surface:  # most steps: no point changes state, the rate is known and refined (`quiet`)
        u = quiet(run, tau, cap, direction, abs(target - start))
        if u is not None:
            return u
    u = run.u.copy()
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
        at_cap = np.flatnonzero(~slipping & (np.abs(tau) >= (1 - AT_CAP) * cap))
        rate = None
        for _ in range(RATE_PASSES):
            state = (sense * slipping).astype(np.int8)
            held = sense * cap_rate * slipping if surface else None
            if not cached(run, state, held) and run.factorisations - factorisations >= FACTORISATIONS \
                    and run.needs_factorisation(state == 0):
                return stop(event)  # a moving slip front: Newton does it for less
            v, rate = rates(run, state, held)
            plastic = rate - held / kt if surface else rate
            unload = slipping & (sense * plastic * direction < 0)
            grows = kt * rate[at_cap] - sense[at_cap] * (cap_rate[at_cap] if surface else 0.0)
            outward = at_cap[sense[at_cap] * grows * direction > 0]
            if not (outward.size or unload.any()):
                break
            if event > 0 and unload.any():  # a reversal inside the step: backward Euler leaves the path here
                return stop(event)
            slipping = slipping & ~unload
            slipping[outward] = True
            at_cap = np.setdiff1d(at_cap, outward)
        else:
            return None
        remaining = abs(target - lam)
        a = kt * rate * direction  # stuck traction per unit |Δλ|
        hit, towards = hits(tau, cap, a, cap_rate * direction if surface else None, slipping)
        first = float(hit.min())
        if first >= remaining:
            v, _ = rates(run, state, held, refine=True)
            u += direction * remaining * v
            if exact:
                run.walked = (u, (sense * slipping).astype(np.int8))
            return u
        switch = hit <= first + WINDOW * remaining
        if np.count_nonzero(hit < remaining) - np.count_nonzero(switch) > LOW_RANK:  # a slip front
            return stop(event)
        if np.count_nonzero(switch) > LOW_RANK and run.needs_factorisation(~(slipping | switch)):
            switch = hit < remaining  # the factorisation takes the step's later events with it (`walk`)
        exact = exact and not np.any(switch & (hit > first * (1 + AT_CAP)))
        u += direction * first * v
        lam += direction * first
        tau = np.where(slipping, tau, tau + a * first)
        cap = run.capacity(lam)
        if surface:
            tau = np.where(slipping, sense * cap, tau)
        sense = np.where(switch, towards, sense)
        tau = np.where(switch, sense * cap, tau)
        slipping |= switch
    return u + direction * abs(target - lam) * v


def quiet(run, tau: np.ndarray, cap: np.ndarray, direction: float, remaining: float) -> np.ndarray | None:
    """`walk`'s answer, in two compiled passes (`kernels.stick_state`, `kernels.first_hit`), for a step with
    constant capacities in which no point changes state and whose rate `rates` has at hand, refined; else None."""
    state = run.kernels.stick_state(tau, cap, AT_CAP)
    if not (cached(run, state, None) and run.rate_cache[3]):
        return None
    v, rate = run.rate_cache[1], run.rate_cache[2]
    unloading, first = run.kernels.first_hit(tau, cap, rate, run.kt, direction, AT_CAP)
    if unloading or first < remaining:
        return None
    u = run.u + direction * remaining * v
    run.walked = (u, state)
    return u


def stretch(run, targets: list[float], start: float):
    """The quiet stretch ahead of the converged state of `run` at `start`: the leading `targets` (at least
    STRETCH_STEPS, one sense of loading) up to which no interface point changes state under the rate that `rates`
    has at hand, refined, with constant capacities (the vacuum law without surface transfer), as (their load
    factors, an iterator of the converged (u, τ, g_p, friction work) of each); None where there is none.

    Along such a stretch u, τ and g_p are affine in λ (u = u₀ + (λ − λ₀)·v; a stuck point's τ and a slipping
    point's g_p move with g), so its steps are the points of one segment: only its end is solved, by the return
    mapping from the start's g_p, which equals the steps' one by one, and it is accepted as `Solver.step` accepts
    an exact walk (the same stick set, the residual within round-off). Between the ends the residual, affine in λ
    too, is no larger than at one of them, and the friction work of each step is its share of the stretch's."""
    if run.transfers or len(targets) < STRETCH_STEPS:
        return None
    direction = 1.0 if targets[0] > start else -1.0
    loads = np.asarray(targets)
    sense = np.diff(np.concatenate([[start], loads])) * direction > 0  # one sense of loading
    count = int(np.argmin(sense)) if not sense.all() else loads.size
    if count < STRETCH_STEPS or start * loads[count - 1] < 0:
        return None
    state = run.kernels.stick_state(run.tau, run.cap, AT_CAP)
    if not (cached(run, state, None) and run.rate_cache[3]):
        return None
    v, rate = run.rate_cache[1], run.rate_cache[2]
    unloading, first = run.kernels.first_hit(run.tau, run.cap, rate, run.kt, direction, AT_CAP)
    count = min(count, int(np.searchsorted(np.abs(loads[:count] - start), first, side="right")))
    if unloading or count < STRETCH_STEPS:
        return None
    loads = loads[:count]
    end = loads[-1]
    run.load_factor = end
    u_end, tau_end, gp_end, _, end_state, residual = run.state(run.u + (end - start) * v, end)
    if not (np.array_equal(end_state, state)
            and run.within_roundoff(u_end, residual, run.options.tolerance * run.force_norm)):
        return None
    return loads, stretch_rows(run, loads, start, v, (u_end, tau_end, gp_end))


def stretch_rows(run, loads: np.ndarray, start: float, v: np.ndarray, end):
    """(u, τ, g_p, friction work) of the steps to `loads` of a quiet stretch from the converged state of `run` at
    `start` with rate v to the converged state `end` = (u, τ, g_p) at its last load factor (`stretch`)."""
    u0, tau0, gp0 = run.u, run.tau, run.gp
    span = loads[-1] - start
    work = run.dissipation(run.cap, end[2])  # Σ c·τ_c·|Δg_p| of the whole stretch, N·mm
    before = 0.0
    for load in loads[:-1]:
        t = (load - start) / span
        yield u0 + (load - start) * v, tau0 + t * (end[1] - tau0), gp0 + t * (end[2] - gp0), (t - before) * work
        before = t
    yield *end, (1.0 - before) * work


def hits(tau, cap, a, e, slipping) -> tuple[np.ndarray, np.ndarray]:
    """(|Δλ| at which each stuck point reaches ±τ_c, inf where never or slipping; the sign it reaches), for
    stuck tractions τ + a·|Δλ| and capacities τ_c + e·|Δλ| (e None: constant)."""
    if e is None:
        towards = np.sign(a)
        with np.errstate(divide="ignore", invalid="ignore"):
            hit = np.where(slipping | (a == 0), np.inf, np.maximum((cap - towards * tau) / np.abs(a), 0.0))
        return hit, towards
    with np.errstate(divide="ignore", invalid="ignore"):
        up = np.where(a - e > 0, (cap - tau) / (a - e), np.inf)
        down = np.where(-a - e > 0, (cap + tau) / (-a - e), np.inf)
    hit = np.where(slipping, np.inf, np.maximum(np.minimum(up, down), 0.0))
    return hit, np.where(up <= down, 1.0, -1.0)


def cached(run, state: np.ndarray, held: np.ndarray | None) -> bool:
    """Whether `rates` has the rates of this state at hand."""
    return getattr(run, "rate_cache", (None,))[0] == key_of(state, held)


def key_of(state: np.ndarray, held: np.ndarray | None) -> bytes:
    return state.tobytes() + (b"" if held is None else held.tobytes())


def rates(run, state: np.ndarray, held: np.ndarray | None, refine: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(du/dλ, dg/dλ) of the interface `state` whose slipping points' tractions change by `held` per unit λ (MPa;
    None: constant), kept on `run` for the next call with the same state (most load steps change nothing). With
    `refine`, one step of iterative refinement on the tangent without the floating sheets' regularisation where the
    residual exceeds the Newton tolerance (the Woodbury identity leaves more than the factors alone): the rate that
    reaches a step's end (and serves the next steps); between events inside a step the error it would remove is
    that times a fraction of the step."""
    key = key_of(state, held)
    rhs = run.force if held is None else run.force - run.slip_op_t @ (run.weight * held)
    if getattr(run, "rate_cache", (None,))[0] != key:
        v = run.solve_tangent(state, rhs, fixed=held is None)
        run.rate_cache = (key, v, run.slip_op @ v, False)
    if refine and not run.rate_cache[3]:
        v = run.rate_cache[1]
        stiffness = run.weight * run.kt * (state == 0)  # the tangent without FLOATING_TANGENT
        residual = rhs - run.bulk_product(v) - run.slip_op_t @ (stiffness * (run.slip_op @ v))
        if norm(residual) > run.options.tolerance * norm(rhs):
            v = v + run.solve_tangent(state, residual)
        run.rate_cache = (key, v, run.slip_op @ v, True)
    return run.rate_cache[1], run.rate_cache[2]


def extrapolate(u: np.ndarray, previous, current: float, target: float) -> np.ndarray | None:
    """The last step's displacement increment scaled to the step current → target when both go the same way (it
    guesses most stick/slip changes), else None (start from the converged state u)."""
    if previous is None or (target - current) * (current - previous[0]) <= 0:
        return None
    return u + (target - current) / (current - previous[0]) * (u - previous[1])
