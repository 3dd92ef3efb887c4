"""Where a fit starts: E and μ estimated from the data, and the starts of the global stage.

Before slip the stiffness of a jammed stack is proportional to E, and the load at which a curve leaves its
initial line is proportional to μ (the shear stress grows with the load, the friction limit is μ·p). So
E ≈ E₀·k_data/k_model, from the initial slopes of the data and of the model at the case's values, and
μ ≈ μ₀·F_data/F_model, from the loads at which the data and the model (noise-free, at the same E) first
exceed their initial line by `DEPARTURE`. When the model at μ₀ does not leave its line within the data, μ₀ is
lowered until it does, so a start on the no-slip side has a slip load to compare with. The global stage then
screens starts on both sides of the estimated slip boundary (μ × `MU_FACTORS`), the case's own values and a
Latin hypercube around the estimate. Units: N, mm, MPa.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import InputError, SolverError
from ..measures import measures
from ..problem import Problem
from . import params as P
from .data import Measured
from .fit_path import TURN_FRACTION, scaled_loads, turns

DEPARTURE = 0.05  # a curve has left its initial line where its deflection exceeds the line's by this fraction
MU_FACTORS = (0.5, 0.7, 0.85, 1.2, 1.5, 2.0)  # the μ line of the global stage, × the estimate
PROBE_DIVISOR, PROBES = 3.0, 4  # μ₀ divided by this, at most this many times, until the model slips


def loading_branch(test) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and deflection (mm) of the first loading branch of a test, positive points only."""
    reference = float(np.max(np.abs(test.force)))
    _, branch = turns(test.force, TURN_FRACTION * reference)
    pick = (branch == 0) & (test.force > 0) & (test.deflection > 0)
    order = np.argsort(test.force[pick], kind="stable")
    return test.force[pick][order], test.deflection[pick][order]


def departure(force: np.ndarray, deflection: np.ndarray, initial: float | None = None) -> tuple[float, float]:
    """(initial stiffness N/mm, load N where the deflection first exceeds the initial line's by `DEPARTURE`,
    NaN if it never does). Without `initial`, the stiffness is the mean secant of the points before departure."""
    secant = force / deflection
    k = float(initial) if initial is not None else float(np.mean(secant[:2]))
    excess_before = 0.0
    for j in range(1 if initial is not None else 2, force.size):
        excess = k / secant[j] - 1
        if excess > DEPARTURE:
            a = (DEPARTURE - excess_before) / (excess - excess_before)
            return k, float(force[j - 1] + a * (force[j] - force[j - 1]))
        excess_before = max(excess, 0.0)
        if initial is None:
            k = float(np.mean(secant[:j + 1]))
    return k, math.nan


def estimate(problem: Problem, names, measured: Measured, sets, spec) -> tuple[dict, list[str]]:
    """Data-based starting values {key: value} for youngs_modulus and friction (those in `names`) and notes."""
    wanted = [n for n in ("youngs_modulus", "friction") if n in names]
    if not wanted:
        return {}, []
    e_ratios, mu_values, bounded = [], [], []
    for curve_set in sets:
        case = P.apply(problem, curve_set.case) if curve_set.case else problem
        for k in curve_set.tests:
            force, deflection = loading_branch(measured.tests[k])
            if force.size < 3:
                continue
            k_data, f_data = departure(force, deflection)
            try:
                probe = _probe(case, force, spec, "friction" in wanted)
            except (SolverError, InputError):
                continue
            if probe is None:
                continue
            mu_probe, k_model, f_model = probe
            e_ratios.append(k_data / k_model)
            if math.isfinite(f_data) and math.isfinite(f_model):
                mu_values.append(mu_probe * f_data / f_model)
            elif math.isfinite(f_model):
                bounded.append(mu_probe * force[-1] / f_model)
    out, notes = {}, []
    if "youngs_modulus" in wanted and e_ratios:
        out["youngs_modulus"] = problem.beam.youngs_modulus * float(np.median(e_ratios))
    if "friction" in wanted:
        if mu_values:
            out["friction"] = float(np.median(mu_values))
        elif bounded:
            out["friction"] = float(np.max(bounded))
            notes.append(f"the data never leave their initial line: friction ≥ {out['friction']:.3g} is all "
                         "they say about it")
    if out:
        notes.append("start estimated from the data: " + ", ".join(f"{n} {v:.4g}" for n, v in out.items()))
    return out, notes


def _probe(case: Problem, force: np.ndarray, spec, need_slip: bool):
    """(μ probed, the model's initial stiffness N/mm, the model's departure load N) at the case's values, μ
    lowered until the model leaves its line within the data's largest load (if `need_slip`)."""
    model, options = spec
    top = float(force[-1])
    loads = scaled_loads(case.loads, top / math.hypot(*case.total_load))
    levels = tuple(np.linspace(0.02, 1.0, 50))
    mu = case.beam.friction
    for _ in range(PROBES + 1):
        trial = dataclasses.replace(case, beam=dataclasses.replace(case.beam, friction=mu), loads=loads,
                                    path=(0.0, 1.0), stations=(), profile_load_factors=levels)
        m = measures(model.solve(trial, options))
        pick = (m.load > 0) & (m.deflection > 0)
        if not math.isfinite(m.initial_stiffness) or m.initial_stiffness <= 0 or not pick.any():
            return None
        k_model, f_model = departure(m.load[pick], m.deflection[pick], m.initial_stiffness)
        if math.isfinite(f_model) or not need_slip or mu == 0:
            return mu, k_model, f_model
        mu /= PROBE_DIVISOR
    return mu, k_model, f_model


def candidates(names, center: np.ndarray, case_start: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               count: int) -> np.ndarray:
    """Scaled starts (1 = `center`) of the global stage: the center, the μ line across the slip boundary, the
    case's own values and `count` seeded Latin-hypercube points with factors 1/2 … 2."""
    out = [np.ones(len(names)), case_start / center]
    if "friction" in names:
        i = names.index("friction")
        for f in MU_FACTORS:
            x = np.ones(len(names))
            x[i] = f
            out.append(x)
    if count > 0:
        from scipy.stats import qmc

        unit = qmc.LatinHypercube(d=len(names), seed=20251).random(count)
        out.extend(2.0 ** (2 * unit - 1))
    return np.clip(np.array(out), lo / center, hi / center)
