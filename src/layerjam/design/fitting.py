"""Calibrate a case against measured load–deflection curves (`layerjam fit`, `lj.fit`).

Residuals are model − measured deflection (mm) at the measured loads, the model solved along each test's own
load path (`fit_path`). The fit starts from E and μ estimated from the data (`fit_start`), screens starts on
both sides of the slip boundary, and refines the best by `scipy.optimize.least_squares` in parameters scaled by
the estimate; standard errors, 95 % intervals and correlations come from the Jacobian at the solution, and a
verdict (`fit_verdict`) says whether the model describes the data to within their noise. Several curves (the
same stack at several pressures, say) are fitted at once with shared parameters, each with its own case keys.
Units: N, mm, MPa.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, SolverError
from ..problem import Problem
from ..units import to_core
from . import params as P
from .data import Curve, Measured, Test, from_arrays, read_csv
from .fit_case import case_text
from .fit_path import CurveSet, plan
from .fit_path import residuals as model_residuals
from .fit_start import candidates, estimate
from .fit_verdict import verdict

LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")
SENSITIVITY_FLOOR = 1e-6  # a parameter whose Jacobian column is below this fraction of the largest is not determined
RELATIVE_FLOOR = 0.05  # relative weighting: residuals are divided by max(|measured deflection|, this × largest)
DRAWN = 200  # load levels per solve added to the fitted and start curves that the figures draw
COLLINEAR = 1e-4  # singular values of the column-normalised Jacobian below this are directions the data miss


@dataclass(repr=False)
class FitResult:
    """Fitted values and their statistics (core units); `problem` holds the fitted values, `start_problem` the
    case's; `curves` and `start_curves` are (load N, deflection mm) per test at every solved step (None where
    the model could not solve the case's values), solved with `DRAWN` levels more on first use (the figures):
    the fit itself needs neither; `sets` the curve sets (one per case); `adequate` and `reason` the verdict
    (`verdict` its numbers)."""

    model: str
    parameters: dict
    problem: Problem
    start_problem: Problem
    model_spec: tuple
    measured: Measured
    residuals: np.ndarray
    correlation: np.ndarray
    rms: float
    max_residual: float
    evaluations: int
    time_s: float
    success: bool
    message: str
    notes: list = field(default_factory=list)
    loss: str = "linear"
    weighting: str = "relative"
    sets: tuple = ()
    verdict: dict = field(default_factory=dict)
    drawn: dict = field(default_factory=dict)  # the curves, once solved: {"fitted": [...], "start": [...]}

    @property
    def curves(self) -> list:
        """(load N, deflection mm) per test of the fitted model at every solved step."""
        if "fitted" not in self.drawn:
            self.drawn["fitted"] = model_residuals(self.problem, self.sets, self.measured, self.model_spec, True,
                                                   DRAWN)[1]
        return self.drawn["fitted"]

    @property
    def start_curves(self) -> list:
        """(load N, deflection mm) per test of the model at the case's values (None where it cannot solve them)."""
        if "start" not in self.drawn:
            try:
                self.drawn["start"] = model_residuals(self.start_problem, self.sets, self.measured, self.model_spec,
                                                      True, DRAWN)[1]
            except (SolverError, InputError):
                self.drawn["start"] = [None] * len(self.measured.tests)
        return self.drawn["start"]

    @property
    def adequate(self) -> bool:
        """Whether the model describes the data to within their noise (see `fit_verdict`)."""
        return bool(self.verdict.get("adequate", False))

    @property
    def reason(self) -> str:
        """Why the fit is (in)adequate, one line."""
        return str(self.verdict.get("reason", ""))

    def __repr__(self) -> str:
        values = ", ".join(f"{n} = {p['value']:.5g}{' ' + p['unit'] if p['unit'] else ''}"
                           + ("" if p["identifiable"] else " (not identifiable)") for n, p in self.parameters.items())
        curves = f", {len(self.sets)} curves" if len(self.sets) > 1 else ""
        return (f"FitResult({self.model!r}: {values}; {self.residuals.size} points{curves}, RMS {self.rms:.3g} mm, "
                f"{'adequate' if self.adequate else 'NOT adequate'}, {self.evaluations} evaluations, "
                f"{self.time_s:.3g} s)")

    def to_json(self) -> dict:
        """The fit.json content (values in core units; null where undefined)."""
        from ..export import _clean

        names = list(self.parameters)
        return _clean({
            "model": self.model,
            "parameters": self.parameters,
            "adequate": self.adequate, "reason": self.reason, "verdict": self.verdict,
            "correlation": {"parameters": names, "matrix": self.correlation},
            "rms_mm": self.rms, "max_residual_mm": self.max_residual,
            "points": int(self.residuals.size), "tests": [t.name for t in self.measured.tests],
            "curves": [{"name": s.name, "case": s.case, "tests": [self.measured.tests[k].name for k in s.tests]}
                       for s in self.sets],
            "evaluations": self.evaluations, "time_s": self.time_s, "loss": self.loss,
            "weighting": self.weighting,
            "success": self.success, "message": self.message,
            "data": {"source": self.measured.source, "columns": self.measured.columns,
                     "units": {k: v or ("N" if k == "force" else "mm") for k, v in self.measured.units.items()}},
            "sign_convention": "force and deflection positive along the case's tip force",
            "notes": list(self.measured.notes) + self.notes,
        })

    def save(self, folder, base_case: dict | None = None, figures: bool = True) -> Path:
        """Write fit.json, fitted.toml, the fit figures (fit.png, or fit_<curve>.png per curve of a joint fit)
        and residuals.png to `folder`, atomically."""
        from ..files import atomic_directory

        with atomic_directory(folder) as work:
            (work / "fit.json").write_text(json.dumps(self.to_json(), indent=2), encoding="utf-8")
            (work / "fitted.toml").write_text(case_text(self.problem, self.model_spec[0].name, self.model_spec[1],
                                                        base_case), encoding="utf-8")
            if figures:
                from .fit_figures import fit_figures

                fit_figures(self, work)
        return Path(folder)


def fit(problem: Problem, data, params=("youngs_modulus", "friction"), model: str | None = None, options=None,
        bounds: dict | None = None, loss: str = "linear", f_scale: float | None = None, columns: dict | None = None,
        geometry: str | None = None, restarts: int | None = None, refine: int = 2,
        weighting: str = "relative", noise: float | None = None) -> FitResult:
    """Fit `params` of `problem` to measured curves.

    `data`: a CSV path, a `Measured`, a mapping with `force` (N) and `deflection` (mm) arrays (and `test`), or a
    list of `Curve`s (curves of the same stack under different case keys, fitted with shared parameters).
    `model`: "auto" (default) or a model or variant spec such as 'layers' or 'cljm:finite_n', and `options` (a
    mapping of [solver] keys or the model's options object) and `geometry`: planned once at the case's values as
    `layerjam run` plans the case (layerjam.planner).
    `bounds`: {key: (low, high)} in core units. `loss`: least_squares' loss; `f_scale` (mm, default 2 % of the
    largest measured deflection) is where a robust loss starts to discount residuals. The global stage screens
    the data-based start, starts across the slip boundary, the case's values and `restarts` Latin-hypercube
    points (default 2 per parameter with a data-based start, else 6). The data-based start is refined first; if
    the verdict finds it not adequate, every start is screened and the best `refine` (the data-based one
    included) are refined in order of their cost until one is adequate; the lowest cost wins. Each point is
    solved once.
    `noise` (mm): the measurement noise for the verdict (default: estimated from the data).
    """
    from scipy.optimize import least_squares

    started = time.perf_counter()
    measured, sets = _sets(data, columns, problem)
    names = [P.check_key(p.strip(), "--params", fitting=True) for p in _listed(params)]
    if not names or len(set(names)) != len(names):
        raise InputError("--params", f"must list distinct keys such as youngs_modulus,friction, got {list(params)}")
    for s in sets:
        if set(s.case) & set(names):
            raise InputError(f"curve {s.name!r}", f"sets {', '.join(set(s.case) & set(names))}, which is fitted")
    if measured.points <= len(names):
        raise InputError(measured.source, f"has {measured.points} points; fitting {len(names)} parameters needs at "
                         f"least {len(names) + 1}")
    if loss not in LOSSES:
        raise InputError("--loss", f"must be one of {', '.join(LOSSES)}, got {loss!r}")
    if weighting not in ("relative", "absolute"):
        raise InputError("--weighting", f"must be 'relative' or 'absolute', got {weighting!r}")
    if noise is not None and not (math.isfinite(noise) and noise > 0):
        raise InputError("noise", f"must be a positive deflection in mm, got {noise!r}")
    spec = _model_for(problem, model, options, geometry)
    loads = problem.loads
    if not problem.point_loads or loads.has_distributed or loads.tip_moment != 0:
        raise InputError("load", "the measured force is the machine force (a cantilever's tip force, a bending "
                         "test's load.force, or the sum of load.point_forces): the case needs one, and no distributed "
                         "load or tip moment")
    starts = np.array([P.value_of(problem, n) for n in names], dtype=float)
    for n, s in zip(names, starts, strict=True):
        if s == 0:
            raise InputError(f"{P.KEYS[n][0]}.{n}", "is 0 in the case; the fit starts from the case's values, give "
                             "a nonzero start")
    lo, hi = _bounds(names, starts, bounds or {})
    estimated, notes = estimate(problem, names, measured, sets, spec[:2])
    restarts = (2 if estimated else 6) * len(names) if restarts is None else int(restarts)
    center = np.clip(np.array([estimated.get(n, s) for n, s in zip(names, starts, strict=True)]), lo, hi)
    center = np.where(center == 0, starts, center)
    counter = {"n": 0, "failed": 0}
    measured_d = np.concatenate([t.deflection for t in measured.tests])
    scale = float(np.max(np.abs(measured_d)))
    weights = 1.0 / (np.maximum(np.abs(measured_d), RELATIVE_FLOOR * scale) if weighting == "relative"
                     else np.full(measured_d.size, scale))

    solved = {}  # x (bytes) -> model − measured (mm), or None where the model could not solve it

    def evaluate(x):
        key = x.tobytes()
        if key not in solved:  # least_squares starts where the screen has been: one model call per point
            counter["n"] += 1
            try:
                trial = P.apply(problem, dict(zip(names, x * center, strict=True)))
                solved[key] = model_residuals(trial, sets, measured, spec, False)
            except (SolverError, InputError) as exc:
                counter["failed"] += 1
                counter["last"] = str(exc)
                solved[key] = None
        # outside what the model can solve: a large, smooth penalty pushes the fit back
        return np.full(measured.points, 10.0) if solved[key] is None else solved[key] * weights

    def refined(x0):
        return least_squares(evaluate, x0, bounds=(lo / center, hi / center), loss=loss,
                             f_scale=f_scale / scale if f_scale is not None else 0.02, diff_step=1e-4,
                             x_scale=1.0, max_nfev=100 * len(names))

    def adequate(fit) -> bool:
        best = solved.get(fit.x.tobytes())
        return best is not None and bool(verdict(measured, best, weights, noise)["adequate"])

    res = refined(candidates(names, center, starts, lo, hi, 0)[0])  # from the data-based start: where that is
    screened, tried = 1, 1  # adequate, no global stage is needed
    if not adequate(res):
        starts_x = candidates(names, center, starts, lo, hi, restarts)
        screened = len(starts_x)
        costs = [float(np.sum(evaluate(c) ** 2)) for c in starts_x]
        for i in [i for i in np.argsort(costs, kind="stable") if i != 0][:max(refine, 1) - 1]:
            trial = refined(starts_x[i])
            tried += 1
            if trial.cost < res.cost * (1 - 1e-9):
                res = trial
            if adequate(res):
                break  # the model describes the data to within their noise: the other starts are not needed
    values = res.x * center
    fitted = P.apply(problem, dict(zip(names, values, strict=True)))
    r = solved.get(res.x.tobytes())
    if r is None:  # not solved at the solution: the model's own error says why
        r = model_residuals(fitted, sets, measured, spec, False)
    stats, correlation = _statistics(names, center, values, res.jac, r * weights)
    for n, lo_n, hi_n, s0, case_value in zip(names, lo, hi, center, starts, strict=True):
        stats[n]["start"] = float(case_value)
        stats[n]["bounds"] = [lo_n if math.isfinite(lo_n) else None, hi_n if math.isfinite(hi_n) else None]
        stats[n]["estimated_start"] = float(s0) if n in estimated else None
    notes = [f"model: {spec[2]}"] + notes + [f"{tried} start{'s' if tried > 1 else ''} refined" + (
        f" of {screened} screened" if screened > 1 else " (the data-based start was adequate)")]
    if counter["failed"]:
        notes.append(f"{counter['failed']} trial evaluations could not be solved (last: {counter['last']})")
    judged = verdict(measured, r, weights, noise)
    return FitResult(spec[2], stats, fitted, problem, (spec[0], spec[1]), measured, r, correlation,
                     float(np.sqrt(np.mean(r**2))), float(np.max(np.abs(r))), counter["n"],
                     time.perf_counter() - started, bool(res.success), str(res.message), notes, loss, weighting,
                     sets, judged)


def _listed(params) -> list[str]:
    return [p for p in params.split(",")] if isinstance(params, str) else list(params)


def _measured(data, columns) -> Measured:
    if isinstance(data, Measured):
        return data
    if isinstance(data, str | Path):
        return read_csv(data, columns)
    if isinstance(data, dict) or hasattr(data, "columns"):
        return from_arrays(data["force"], data["deflection"], data["test"] if "test" in data else None)
    raise InputError("data", f"must be a CSV path, a Measured, a mapping with force and deflection or a list of "
                     f"Curve, got {type(data).__name__}")


def _sets(data, columns, problem: Problem) -> tuple[Measured, tuple[CurveSet, ...]]:
    """All tests as one Measured (test names prefixed by their curve's name when there are several curves) and
    the curve sets."""
    items = list(data) if isinstance(data, list | tuple) else [Curve(data)]
    items = [c if isinstance(c, Curve) else Curve(c) for c in items]
    if not items:
        raise InputError("data", "lists no curves")
    tests, sets, notes, sources, read = [], [], [], [], []
    for j, curve in enumerate(items):
        m = _measured(curve.data, columns)
        read.append(m)
        for key in curve.case:
            P.check_key(key, f"curve {j + 1} case")
        name = curve.name or (", ".join(f"{k} {v:g} {P.KEYS[k][2]}".rstrip() for k, v in curve.case.items())
                              or (Path(m.source).stem if m.source.endswith(".csv") else f"curve {j + 1}"))
        P.apply(problem, curve.case)  # a bad value fails here, naming the key
        first = len(tests)
        for t in m.tests:
            label = (f"{name} {t.name}".strip() if t.name else name) if len(items) > 1 else t.name
            tests.append(Test(label, t.force, t.deflection, t.rows))
        notes.extend(m.notes)
        sources.append(m.source)
        sets.append((name, dict(curve.case), tuple(range(first, len(tests)))))
    measured = Measured(tuple(tests), "; ".join(dict.fromkeys(sources)), read[0].columns, read[0].units,
                        tuple(notes))
    return measured, tuple(CurveSet(n, c, idx, plan(measured, idx)) for n, c, idx in sets)


def _model_for(problem: Problem, model, options, geometry):
    """(Model, options, label) of the fit, planned as `layerjam run` plans the case (layerjam.planner): `model`
    ('auto' by default, or a model or variant spec), `options` (None, a mapping of [solver] keys or the model's
    options object) and `geometry` (a [solver] key, where given). The plan is made once, at the case's values, and
    every trial of the fit is solved with it (a fit does not switch models between its trials)."""
    from .. import models
    from ..planner import plan

    given = options
    if geometry is not None and (given is None or isinstance(given, dict)):
        given = {**(given or {}), "geometry": geometry}
    planned = plan(problem, model or "auto", given)
    opts = planned.options
    if getattr(opts, "energy", False) is None:
        opts = dataclasses.replace(opts, energy=False)  # the fit needs no friction work (seconds on cycles)
    label = planned.label if planned.requested != "auto" else f"{planned.label} (model = \"auto\": {planned.reason})"
    return models.get(planned.model), opts, label


def _bounds(names, starts, given: dict) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = [], []
    for n, s in zip(names, starts, strict=True):
        positive = n not in ("friction", "arc_radius")
        low, high = (0.0 if n == "friction" else 1e-6 * abs(s) if positive else -math.inf), math.inf
        if n in given:
            low, high = (float(v) for v in given[n])
            if not low < high:
                raise InputError("--bounds", f"{n} needs low < high, got {low:g}:{high:g}")
        lo.append(low)
        hi.append(high)
    for k in given:
        if k not in names:
            raise InputError("--bounds", f"{k!r} is not one of the fitted parameters {', '.join(names)}")
    return np.array(lo), np.array(hi)


def parse_bounds(texts) -> dict:
    """['friction=0.1:1.5', 'youngs_modulus=100MPa:2GPa'] -> {key: (low, high)} in core units."""
    out = {}
    for text in texts:
        for item in filter(None, (t.strip() for t in text.split(","))):
            key, eq, rng = item.partition("=")
            key = P.check_key(key.strip(), "--bounds", fitting=True)
            parts = rng.split(":")
            if not eq or len(parts) != 2:
                raise InputError("--bounds", f"must be key=low:high such as friction=0.1:1.5, got {item!r}")
            dim = P.KEYS[key][1]
            out[key] = tuple(to_core(v.strip(), dim, f"--bounds {key}") if dim else _number(v, "--bounds")
                             for v in parts)
    return out


def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(where, f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise InputError(where, f"must be finite, got {text!r}")
    return value


# -- statistics --------------------------------------------------------------------------------------------
def _statistics(names, starts, values, jac, residuals):
    """Per-parameter value, stderr, 95 % interval and identifiability; the correlation matrix."""
    from scipy.special import stdtrit

    m, p = jac.shape
    J = np.asarray(jac, dtype=float) * 1.0
    norms = np.linalg.norm(J, axis=0)
    reasons = {}
    largest = norms.max() if norms.size else 0.0
    for i, n in enumerate(names):
        if not largest > 0 or norms[i] <= SENSITIVITY_FLOOR * largest:
            reasons[n] = "the data do not depend on it (zero sensitivity at the solution)"
    keep = [i for i, n in enumerate(names) if n not in reasons]
    if len(keep) > 1:
        Jn = J[:, keep] / norms[keep]
        _, sv, vt = np.linalg.svd(Jn, full_matrices=False)
        for k in np.flatnonzero(sv < COLLINEAR * sv[0]):
            involved = [keep[i] for i in np.flatnonzero(np.abs(vt[k]) > 0.1)]
            for i in involved:
                others = ", ".join(names[j] for j in involved if j != i)
                reasons[names[i]] = f"only a combination with {others} is determined by the data"
        keep = [i for i in keep if names[i] not in reasons]
    dof = m - len(keep)
    sigma2 = float(residuals @ residuals) / dof if dof > 0 else math.nan
    cov = np.full((p, p), math.nan)
    if keep and dof > 0:
        Jk = J[:, keep]
        inv = np.linalg.pinv(Jk.T @ Jk)
        scaled = inv * sigma2 * np.outer(starts[keep], starts[keep])
        for a, i in enumerate(keep):
            for b, j in enumerate(keep):
                cov[i, j] = scaled[a, b]
    t = float(stdtrit(dof, 0.975)) if dof > 0 else math.nan  # Student's t quantile (scipy.stats.t.ppf)
    out = {}
    for i, n in enumerate(names):
        stderr = math.sqrt(cov[i, i]) if math.isfinite(cov[i, i]) and cov[i, i] >= 0 else math.nan
        ci = [values[i] - t * stderr, values[i] + t * stderr] if math.isfinite(stderr) else None
        if n not in reasons and ci is not None and t * stderr > abs(values[i]):
            reasons[n] = "the 95 % interval is wider than the value itself"
        identifiable = n not in reasons
        out[n] = {"value": float(values[i]), "unit": P.KEYS[n][2], "start": float(starts[i]),
                  "stderr": stderr if identifiable else None, "ci95": ci if identifiable else None,
                  "identifiable": identifiable}
        if not identifiable:
            out[n]["note"] = reasons[n]
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.sqrt(np.diag(cov))
        corr = cov / np.outer(d, d)
    return out, corr


