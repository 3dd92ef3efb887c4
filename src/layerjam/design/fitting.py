"""Calibrate a case against measured load–deflection curves (`layerjam fit`, `lj.fit`).

The model is solved along a load path taken from the data (each test's turning points, so a load–unload test
follows its hysteresis) and lands exactly on every measured load (the measured loads are the problem's
`profile_load_factors`, which every model lands on), so residuals are model − measured deflection in mm at the
measured loads, without interpolation. `scipy.optimize.least_squares` minimises them in parameters scaled by
their start values; standard errors, 95 % intervals and correlations come from the Jacobian at the solution.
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

from ..errors import InputError, LayerjamError, SolverError
from ..problem import Problem
from ..units import to_core
from . import params as P
from .adapter import measures
from .data import Measured, from_arrays, read_csv

DEFAULT_MODEL = "cljm:finite_n"
DEFAULT_MODEL_NOTE = "the finite-n continuum variant (cljm, formulation = finite_n)"
TURN_FRACTION = 0.02  # a reversal of the load by more than this fraction of the largest load starts a new branch
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")
SENSITIVITY_FLOOR = 1e-6  # a parameter whose Jacobian column is below this fraction of the largest is not determined
RELATIVE_FLOOR = 0.05  # relative weighting: residuals are divided by max(|measured deflection|, this × largest)
COLLINEAR = 1e-4  # singular values of the column-normalised Jacobian below this are directions the data miss


@dataclass
class FitResult:
    """Fitted values and their statistics (core units); `problem` holds the fitted values, `start_problem` the
    start; `curves` and `start_curves` are (load N, deflection mm) per test at every solved step."""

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
    curves: list = field(default_factory=list)
    start_curves: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    loss: str = "linear"
    weighting: str = "relative"

    def to_json(self) -> dict:
        """The fit.json content (values in core units; null where undefined)."""
        from ..export import _clean

        names = list(self.parameters)
        return _clean({
            "model": self.model,
            "parameters": self.parameters,
            "correlation": {"parameters": names, "matrix": self.correlation},
            "rms_mm": self.rms, "max_residual_mm": self.max_residual,
            "points": int(self.residuals.size), "tests": [t.name for t in self.measured.tests],
            "evaluations": self.evaluations, "time_s": self.time_s, "loss": self.loss,
            "weighting": self.weighting,
            "success": self.success, "message": self.message,
            "data": {"source": self.measured.source, "columns": self.measured.columns,
                     "units": {k: v or ("N" if k == "force" else "mm") for k, v in self.measured.units.items()}},
            "sign_convention": "force and deflection positive along the case's tip force",
            "notes": list(self.measured.notes) + self.notes,
        })

    def save(self, folder, base_case: dict | None = None, figures: bool = True) -> Path:
        """Write fit.json, fitted.toml, fit.png and residuals.png to `folder`, atomically."""
        from ..export import atomic_directory

        with atomic_directory(folder) as work:
            (work / "fit.json").write_text(json.dumps(self.to_json(), indent=2), encoding="utf-8")
            (work / "fitted.toml").write_text(case_text(self.problem, self.model_spec[0].name, self.model_spec[1],
                                                        base_case), encoding="utf-8")
            if figures:
                _figures(self, work)
        return Path(folder)


def fit(problem: Problem, data, params=("youngs_modulus", "friction"), model: str | None = None, options=None,
        bounds: dict | None = None, loss: str = "linear", f_scale: float | None = None, columns: dict | None = None,
        geometry: str | None = None, restarts: int | None = None, refine: int = 2,
        weighting: str = "relative") -> FitResult:
    """Fit `params` of `problem` to measured curves.

    `data`: a CSV path, a `Measured`, or a mapping with `force` (N) and `deflection` (mm) arrays (and `test`).
    `model`: a model or variant spec such as 'layers' or 'cljm:finite_n' (default: the
    finite-n continuum variant, geometry `geometry` or 'large'); `options` overrides the variant's options.
    `bounds`: {key: (low, high)} in core units. `loss`: least_squares' loss; `f_scale` (mm, default 2 % of the
    largest measured deflection) is where a robust loss starts to discount residuals. `restarts` starts
    (default 6 per parameter) are screened around the case's values; `refine` of them (the case's own start and
    the best screened) are refined by least_squares, and the lowest cost wins.
    """
    from scipy.optimize import least_squares

    started = time.perf_counter()
    measured = _measured(data, columns)
    names = [P.check_key(p.strip(), "--params", fitting=True) for p in _listed(params)]
    if not names or len(set(names)) != len(names):
        raise InputError("--params", f"must list distinct keys such as youngs_modulus,friction, got {list(params)}")
    if measured.points <= len(names):
        raise InputError(measured.source, f"has {measured.points} points; fitting {len(names)} parameters needs at "
                         f"least {len(names) + 1}")
    if loss not in LOSSES:
        raise InputError("--loss", f"must be one of {', '.join(LOSSES)}, got {loss!r}")
    spec = _model(model, options, geometry)
    restarts = 6 * len(names) if restarts is None else int(restarts)
    loads = problem.loads
    if loads.tip_force_magnitude == 0 or loads.has_distributed or loads.tip_moment != 0:
        raise InputError("load.tip_force", "the measured force is the tip force: the case needs a nonzero tip "
                         "force (its direction) and no distributed load or tip moment")
    starts = np.array([P.value_of(problem, n) for n in names], dtype=float)
    for n, s in zip(names, starts, strict=True):
        if s == 0:
            raise InputError(f"{P.KEYS[n][0]}.{n}", "is 0 in the case; the fit starts from the case's values, give "
                             "a nonzero start")
    lo, hi = _bounds(names, starts, bounds or {})
    plan = _plan(problem, measured)
    counter = {"n": 0, "failed": 0}
    scale = float(max(np.max(np.abs(t.deflection)) for t in measured.tests))
    if weighting not in ("relative", "absolute"):
        raise InputError("--weighting", f"must be 'relative' or 'absolute', got {weighting!r}")
    measured_d = np.concatenate([t.deflection for t in measured.tests])
    weights = 1.0 / (np.maximum(np.abs(measured_d), RELATIVE_FLOOR * scale) if weighting == "relative"
                     else np.full(measured_d.size, scale))

    def evaluate(x, keep=False):
        counter["n"] += 1
        values = dict(zip(names, x * starts, strict=True))
        try:
            trial = P.apply(problem, values)
            if keep:
                r, curves = _residuals(trial, plan, measured, spec, keep)
                return r * weights, curves
            return _residuals(trial, plan, measured, spec, keep) * weights
        except (SolverError, InputError) as exc:
            if keep:
                raise
            counter["failed"] += 1
            counter["last"] = str(exc)
            # outside what the model can solve: a large, smooth penalty pushes the fit back
            return np.full(measured.points, 10.0)

    x0 = np.clip(np.ones(len(names)), lo / starts, hi / starts)
    start_res, start_curves = evaluate(x0, keep=True)
    # the response is strongly nonlinear past slip, so a local search from the case's values alone can stop in
    # a local minimum: screen a seeded Latin hypercube of starts (×1/2 … ×2 of the case's values) and refine
    # the case's start and the best screened ones
    candidates = [x0] + list(_screen_starts(len(names), restarts, lo / starts, hi / starts))
    costs = [float(start_res @ start_res)] + [float(np.sum(evaluate(c) ** 2)) for c in candidates[1:]]
    order = [0] + [i for i in np.argsort(costs, kind="stable") if i != 0][:refine - 1]
    res = None
    for i in order:
        trial = least_squares(evaluate, candidates[i], bounds=(lo / starts, hi / starts), loss=loss,
                              f_scale=f_scale / scale if f_scale is not None else 0.02, diff_step=1e-4,
                              x_scale=1.0, max_nfev=100 * len(names))
        if res is None or trial.cost < res.cost * (1 - 1e-9):
            res = trial
    values = res.x * starts
    fitted = P.apply(problem, dict(zip(names, values, strict=True)))
    residuals, curves = _residuals(fitted, plan, measured, spec, True)
    stats, correlation = _statistics(names, starts, values, res.x, res.jac, residuals * weights)
    for n, lo_n, hi_n in zip(names, lo, hi, strict=True):
        stats[n]["bounds"] = [lo_n if math.isfinite(lo_n) else None, hi_n if math.isfinite(hi_n) else None]
    notes = [f"model: {spec[2]}", f"{len(candidates)} starts screened, {len(order)} refined"]
    if counter["failed"]:
        notes.append(f"{counter['failed']} trial evaluations could not be solved (last: {counter['last']})")
    del start_res
    return FitResult(spec[2], stats, fitted, problem, (spec[0], spec[1]), measured, residuals, correlation,
                     float(np.sqrt(np.mean(residuals**2))), float(np.max(np.abs(residuals))), counter["n"],
                     time.perf_counter() - started, bool(res.success), str(res.message), curves, start_curves,
                     notes, loss, weighting)


def _screen_starts(p: int, count: int, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """`count` seeded Latin-hypercube points with factors 1/2 … 2 (log-uniform) of the scaled start 1."""
    if count <= 0:
        return np.empty((0, p))
    from scipy.stats import qmc

    unit = qmc.LatinHypercube(d=p, seed=20251).random(count)
    return np.clip(2.0 ** (2 * unit - 1), lo, hi)


def _listed(params) -> list[str]:
    return [p for p in params.split(",")] if isinstance(params, str) else list(params)


def _measured(data, columns) -> Measured:
    if isinstance(data, Measured):
        return data
    if isinstance(data, str | Path):
        return read_csv(data, columns)
    if isinstance(data, dict) or hasattr(data, "columns"):
        return from_arrays(data["force"], data["deflection"], data["test"] if "test" in data else None)
    raise InputError("data", f"must be a CSV path, a Measured or a mapping with force and deflection, got "
                     f"{type(data).__name__}")


def _model(model, options, geometry):
    """(Model, options, label) of the fit."""
    from .. import models

    base = {"geometry": geometry} if geometry else {}
    spec_text = model or DEFAULT_MODEL
    chosen, opts, label = models.parse_variant(spec_text, base)
    if options is not None:
        if not isinstance(options, chosen.options_type):
            raise InputError("options", f"must be {chosen.options_type.__name__} for model '{chosen.name}'")
        opts = options
    if getattr(opts, "energy", False) is None:
        opts = dataclasses.replace(opts, energy=False)  # the fit needs no friction work (seconds on cycles)
    label = getattr(opts, "label", label)
    if model is None:
        label = f"{label} ({DEFAULT_MODEL_NOTE}, the default)"
    return chosen, opts, label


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


# -- the load paths of the data ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _Group:
    """One solve: its load path (load factors of `reference` N) and, per test index, each point's branch."""

    path: tuple
    reference: float
    tests: tuple  # indices into measured.tests
    branches: tuple  # per test: array of branch numbers per point


def _turns(force: np.ndarray, tolerance: float) -> tuple[list[float], np.ndarray]:
    """Vertices of the load path of one test (starting at 0) and the branch number of every point."""
    vertices, branch = [0.0], np.zeros(force.size, dtype=int)
    direction, extreme, at, start = 0, 0.0, -1, 0
    cuts = []
    for i, f in enumerate(force):
        if direction == 0:
            if abs(f) > tolerance:
                direction = 1 if f > 0 else -1
                extreme, at = f, i
            continue
        if (f - extreme) * direction > 0:
            extreme, at = f, i
        elif (extreme - f) * direction > tolerance:
            cuts.append(at)
            vertices.append(extreme)
            direction, extreme, at = -direction, f, i
    for k, c in enumerate(cuts):
        branch[c + 1:] = k + 1
    last = force[-1]
    end = extreme if direction else last
    if end != vertices[-1]:
        vertices.append(end)
    del start
    if len(vertices) < 2:
        vertices.append(force[np.argmax(np.abs(force))])
    return vertices, branch


def _plan(problem: Problem, measured: Measured) -> list[_Group]:
    """Solves needed for the data: monotonic tests share one solve, every test with reversals has its own."""
    reference = max(float(np.max(np.abs(t.force))) for t in measured.tests)
    tolerance = TURN_FRACTION * reference
    monotonic, groups = [], []
    for k, test in enumerate(measured.tests):
        vertices, branch = _turns(test.force, tolerance)
        if len(vertices) == 2 and vertices[1] > 0:
            monotonic.append((k, branch, vertices[1]))
        else:
            groups.append(_Group(tuple(v / reference for v in vertices), reference, (k,), (branch,)))
    if monotonic:
        top = max(v for _, _, v in monotonic)
        groups.insert(0, _Group((0.0, top / reference), reference, tuple(k for k, _, _ in monotonic),
                                tuple(b for _, b, _ in monotonic)))
    return groups


def _group_problem(problem: Problem, group: _Group, measured: Measured) -> tuple[Problem, list]:
    """The problem of one solve (tip force of `reference` N along the case's direction, the group's path,
    landing on every measured load) and each test's load factors."""
    fx, fy = problem.loads.tip_force
    norm = math.hypot(fx, fy)
    loads = dataclasses.replace(problem.loads, tip_force=(fx / norm * group.reference, fy / norm * group.reference))
    lo, hi = min(group.path), max(group.path)
    factors = [np.clip(measured.tests[k].force / group.reference, lo, hi) for k in group.tests]
    levels = tuple(float(a) for a in np.unique(np.concatenate(factors)) if lo <= a <= hi)
    return dataclasses.replace(problem, loads=loads, path=group.path, stations=(), profile_load_factors=levels), \
        factors


def _residuals(problem: Problem, plan, measured: Measured, spec, keep: bool):
    """Model − measured deflection (mm) at every measured point, in the data's order; with `keep`, also the
    model curves (load N, deflection mm) per test."""
    model, options = spec[0], spec[1]
    out = [None] * len(measured.tests)
    curves = [None] * len(measured.tests)
    for group in plan:
        sub, factors = _group_problem(problem, group, measured)
        result = model.solve(sub, options)
        m = measures(result)
        segments = result.branches()
        for k, alpha, branch in zip(group.tests, factors, group.branches, strict=True):
            model_d = np.empty(alpha.size)
            for b in np.unique(branch):
                if b >= len(segments):
                    raise SolverError(model.name, float(m.load_factor[-1]), "the solved path has fewer branches "
                                      "than the data")
                i, j = segments[b]
                lf, d = m.load_factor[i:j + 1], m.deflection[i:j + 1]
                pick = branch == b
                model_d[pick] = _landed(lf, d, alpha[pick], model.name)
            out[k] = model_d - measured.tests[k].deflection
            if keep:
                curves[k] = (m.load, m.deflection)
    residuals = np.concatenate(out)
    return (residuals, curves) if keep else residuals


def _landed(lf: np.ndarray, d: np.ndarray, alpha: np.ndarray, name: str) -> np.ndarray:
    """Deflection at solved steps whose load factor equals each of `alpha` (the model landed on them)."""
    order = np.argsort(lf, kind="stable")
    pos = np.clip(np.searchsorted(lf[order], alpha), 0, lf.size - 1)
    hit = order[pos]
    if np.any(np.abs(lf[hit] - alpha) > 1e-9):
        bad = alpha[np.argmax(np.abs(lf[hit] - alpha))]
        raise SolverError(name, float(bad), "the model did not land on a measured load")
    return d[hit]


# -- statistics --------------------------------------------------------------------------------------------
def _statistics(names, starts, values, x, jac, residuals):
    """Per-parameter value, stderr, 95 % interval and identifiability; the correlation matrix."""
    from scipy import stats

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
    t = float(stats.t.ppf(0.975, dof)) if dof > 0 else math.nan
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


# -- outputs -----------------------------------------------------------------------------------------------
def _quantity(value: float, unit: str) -> str | float:
    return f"{value!r} {unit}" if unit else value


def case_text(problem: Problem, model_name: str, options, base: dict | None = None) -> str:
    """A case file (TOML) for `problem` solved by `model_name` with `options`; `base` is the mapping of the
    original case file, whose keys this writer cannot express (initial_angle, a distributed load) are kept."""
    beam, loads = problem.beam, problem.loads
    base = base or {}
    beam_t = {"length": _quantity(beam.length, "mm"), "width": _quantity(beam.width, "mm"),
              "height": _quantity(beam.height, "mm"), "layers": beam.layers,
              "youngs_modulus": _quantity(beam.youngs_modulus, "MPa"), "friction": beam.friction}
    if beam.arc_radius is not None:
        beam_t["arc_radius"] = _quantity(beam.arc_radius, "mm")
    if "initial_angle" in base.get("beam", {}):
        beam_t["initial_angle"] = base["beam"]["initial_angle"]
    load_t = {"pressure": _quantity(problem.pressure, "MPa"),
              "tip_force": [_quantity(loads.tip_force[0], "N"), _quantity(loads.tip_force[1], "N")]}
    if loads.tip_moment:
        load_t["tip_moment"] = _quantity(loads.tip_moment, "N*mm")
    if loads.has_distributed:
        if callable(loads.distributed):
            raise InputError("load.distributed", "is a function and cannot be written to a case file")
        load_t["distributed"] = [_quantity(v, "N/mm") for v in loads.distributed]
    load_t["path"] = list(problem.path)
    solver_t = {"model": model_name}
    for f in dataclasses.fields(options):
        value = getattr(options, f.name)
        if value is not None and value != f.default:
            solver_t[f.name] = value
    tables = {"beam": beam_t, "load": load_t, "solver": solver_t}
    if problem.stations:
        tables["output"] = {"stations": [_quantity(s, "mm") for s in problem.stations],
                            "load_factors": list(problem.profile_load_factors)}
    lines = ["# written by layerjam fit: the case with the fitted values (core units N, mm, MPa)"]
    for name, table in tables.items():
        lines.append(f"[{name}]")
        lines.extend(f"{k} = {_toml(v)}" for k, v in table.items())
        lines.append("")
    return "\n".join(lines)


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value) if isinstance(value, int) else repr(float(value))
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + " }"
    raise LayerjamError(f"cannot write {value!r} to a case file")


def _figures(result: FitResult, folder: Path) -> None:
    from ..plot import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    for k, test in enumerate(result.measured.tests):
        label = f" {test.name}" if test.name else ""
        ax.plot(test.deflection, test.force, "o", ms=3.5, mfc="none", label=f"measured{label}")
        load, d = result.curves[k]
        ax.plot(d, load, "-", lw=1.6, label=f"fitted{label}")
        load0, d0 = result.start_curves[k]
        ax.plot(d0, load0, "--", lw=1.0, color="0.5", label=f"start{label}")
    ax.set_xlabel("deflection along the load (mm)")
    ax.set_ylabel("load (N)")
    ax.set_title(result.model, fontsize=8)
    ax.legend(fontsize=7)
    fig.savefig(folder / "fit.png", dpi=130)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6.4, 3.6), constrained_layout=True)
    start = 0
    for test in result.measured.tests:
        r = result.residuals[start:start + test.force.size]
        start += test.force.size
        ax.plot(test.force, r, "o-", ms=3, lw=0.6, label=test.name or "residual")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("load (N)")
    ax.set_ylabel("model − measured deflection (mm)")
    ax.set_title(f"RMS {result.rms:.3g} mm, max {result.max_residual:.3g} mm", fontsize=9)
    ax.legend(fontsize=7)
    fig.savefig(folder / "residuals.png", dpi=130)
    plt.close(fig)
