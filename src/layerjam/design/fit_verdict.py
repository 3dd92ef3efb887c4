"""Is a fit adequate? Its residuals against the noise of the data.

The noise is given (mm, the same at every point) or estimated from the data: within each monotonic branch
every point is compared with the straight line through its two neighbours (in load), and the robust spread
(1.4826 × median) of these differences, scaled to one point in the fit's weighting, is the noise; a smooth
curve's own bending adds little where it is sampled densely, and the median ignores a knee of a few points.
A fit is adequate when the RMS of the standardised residuals is at most `RATIO`, a runs test on the residual
signs does not find fewer runs than chance would (one-sided p ≥ `RUNS_P`: no trend left in the residuals) and
no point is beyond `WORST` noise levels (without a noise, the runs test alone decides). Residuals within
`RESOLUTION` of the largest measured deflection are adequate whatever their pattern: the model reproduces the data
to its printed digits (a curve the model wrote itself). Units: mm.
"""

from __future__ import annotations

import math

import numpy as np

from .fit_path import TURN_FRACTION, turns

RATIO = 2.0  # RMS residual over the noise above which a fit misses the data
RUNS_P = 0.01  # one-sided p of the runs test below which the residuals trend
WORST = 4.0  # a point farther than this many noise levels from the model is an outlier or a misfit
RESOLUTION = 1e-6  # of the largest |deflection|: residuals below it are the data's round-off, not a misfit


def noise(measured, weights: np.ndarray) -> float:
    """The noise in the fit's weighting (residual × weight), estimated from `measured`; NaN if fewer than three
    points have two neighbours on their branch."""
    spreads, start = [], 0
    for test in measured.tests:
        n = test.force.size
        w = weights[start:start + n]
        start += n
        _, branch = turns(test.force, TURN_FRACTION * float(np.max(np.abs(test.force))))
        for b in np.unique(branch):
            idx = np.flatnonzero(branch == b)
            f, d, wb = test.force[idx], test.deflection[idx], w[idx]
            for i in range(1, idx.size - 1):
                span = f[i + 1] - f[i - 1]
                if span == 0 or not (f[i - 1] - f[i]) * (f[i + 1] - f[i]) < 0:
                    continue
                a = (f[i] - f[i - 1]) / span
                e = d[i] - ((1 - a) * d[i - 1] + a * d[i + 1])
                spreads.append(e / math.sqrt(wb[i] ** -2 + (1 - a) ** 2 * wb[i - 1] ** -2 + a ** 2 * wb[i + 1] ** -2))
    if len(spreads) < 3:
        return math.nan
    return 1.4826 * float(np.median(np.abs(spreads)))


def runs_test(r: np.ndarray) -> tuple[int, float, float]:
    """(runs of equal sign in `r`, the number expected by chance, one-sided p of so few runs)."""
    from scipy.special import ndtr  # the normal distribution's CDF (scipy.stats.norm.cdf) without scipy.stats

    s = np.sign(r[r != 0])
    n1, n2 = int(np.sum(s > 0)), int(np.sum(s < 0))
    runs = 1 + int(np.sum(s[1:] != s[:-1])) if s.size else 0
    if n1 == 0 or n2 == 0:
        return runs, 1.0 if s.size else 0.0, 0.5 ** max(s.size - 1, 0)
    n = n1 + n2
    expected = 2 * n1 * n2 / n + 1
    variance = (expected - 1) * (expected - 2) / (n - 1)
    p = float(ndtr((runs - expected) / math.sqrt(variance))) if variance > 0 else 1.0
    return runs, expected, p


def verdict(measured, residuals: np.ndarray, weights: np.ndarray, given: float | None = None) -> dict:
    """{'adequate', 'reason', 'noise_mm', 'noise_source', 'rms_over_noise', 'runs', 'runs_expected', 'runs_p',
    'worst': {'test', 'load_N', 'residual_mm', 'over_noise'}} of a fit's residuals (mm, model − measured)."""
    deflections = np.concatenate([t.deflection for t in measured.tests])
    rms = float(np.sqrt(np.mean(residuals ** 2)))
    floor = RESOLUTION * float(np.max(np.abs(deflections)))
    if rms <= floor:
        return {"adequate": True, "reason": f"RMS residual {rms:.2g} mm, within {RESOLUTION:g} of the largest "
                "deflection: the model reproduces the data to its digits", "noise_mm": given, "noise_source":
                "given" if given is not None else "not needed", "rms_over_noise": None, "runs": None,
                "runs_expected": None, "runs_p": None, "worst": None}
    if given is not None:
        scale = np.full(residuals.size, float(given))
        source = "given"
    else:
        sigma = noise(measured, weights)
        scale = sigma / weights
        source = "estimated from the data"
    z = residuals / scale
    runs, expected, p = runs_test(residuals)
    loads = np.concatenate([t.force for t in measured.tests])
    names = np.concatenate([[t.name] * t.force.size for t in measured.tests])
    noise_mm = float(np.sqrt(np.mean(scale ** 2)))
    out = {"noise_mm": noise_mm, "noise_source": source, "runs": runs, "runs_expected": expected, "runs_p": p}
    reasons, caveat = [], ""
    if np.all(np.isfinite(z)) and noise_mm > 0:
        ratio = float(np.sqrt(np.mean(z ** 2)))
        k = int(np.argmax(np.abs(z)))
        out["rms_over_noise"] = ratio
        out["worst"] = {"test": str(names[k]), "load_N": float(loads[k]), "residual_mm": float(residuals[k]),
                        "over_noise": float(abs(z[k]))}
        if ratio > RATIO:
            reasons.append(f"RMS residual {rms:.3g} mm is {ratio:.1f}× the noise ({noise_mm:.2g} mm, {source})")
        if abs(z[k]) > WORST:
            reasons.append(f"the point at {loads[k]:.4g} N is off by {residuals[k]:.3g} mm, {abs(z[k]):.1f}× the "
                           "noise")
    else:
        out["rms_over_noise"], out["worst"] = None, None
        caveat = ("; the noise cannot be estimated (fewer than three points with two neighbours on their branch, "
                  "or data without noise): give it, noise = … mm")
    if p < RUNS_P:
        reasons.append(f"the residual signs change in {runs} runs where about {expected:.0f} are expected "
                       f"(runs test p = {p:.2g}): the model misses a trend in the data")
    out["adequate"] = not reasons
    if reasons:
        out["reason"] = "; ".join(reasons) + caveat
    elif caveat:
        out["reason"] = f"residual signs random (runs test p = {p:.2g})" + caveat
    else:
        out["reason"] = (f"RMS residual {out['rms_over_noise']:.2g}× the noise ({noise_mm:.2g} mm, {source}), "
                         f"residual signs random (runs test p = {p:.2g}), worst point "
                         f"{out['worst']['over_noise']:.1f}× the noise")
    return out
