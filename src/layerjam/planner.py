"""One resolution step from a case to what is solved: model, options (geometry and contact law resolved), label
and why, for every door (`layerjam run`, `compare`, `sweep`, `fit`, the demo, `validate`, `layerjam.solve`, the
explorer). It reads each model's declared `Capabilities` (layerjam.capabilities) and nothing else.

Rules (docs/case-files.md, "How a case is resolved"):
- `model = "auto"` (the default): the fastest model that `auto` may pick whose declared trust covers the whole
  load path — every regime, or only full jamming when the path stays below the first slip (the first-slip load of
  a straight beam is the elastic one, the same in every model: `first_slip_factor`). If none does, the most
  trusted one that can solve the case, marked untrusted.
- `geometry = "auto"` (what a missing key means for `cljm` and `layers`): large where the model has large geometry
  for the support and loads, small elsewhere (CalculiX's default stays "small": its NLGEOM is a full-jamming
  check). An options object is taken as given (`LayersOptions()` is small geometry).
- `contact_pressure` not given: the curvature law in large geometry where the model has it for the path
  (docs/VALIDATION.md, "Large deflections": the vacuum law alone is up to 49 % too soft past first slip there),
  the vacuum law (the paper's) in small geometry.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from . import models
from .capabilities import REGIMES, Features, features
from .errors import InputError, SolverError, UnsupportedFeatureError, shown
from .levels import keep_profiles, landing_levels, with_levels
from .options import parse_options, suggest
from .problem import Problem
from .verdict import assess, implausible, result_caveats, settle_onsets

FULL_JAMMING = REGIMES[0]
#: a path whose peak stays below this fraction of the elastic first-slip load counts as never slipping (the
#: large-geometry first slip comes later than the small-geometry one, so the margin only guards round-off)
BELOW_FIRST_SLIP = 1 - 1e-9


@dataclass(frozen=True)
class Plan:
    """What will be solved: `model` (registry name), `options` (its options, every automatic choice resolved),
    `label` (for legends and tables), `reason` (why this model, geometry and contact law), `trusted_regimes` (where
    the validation report trusts this model on this problem), `requested` (the model asked for: 'auto' or a
    name), `first_slip_factor` (the elastic first-slip load factor where the planner needed it, else NaN)."""

    problem: Problem
    model: str
    options: Any
    label: str
    reason: str
    trusted_regimes: frozenset[str]
    requested: str = "auto"
    first_slip_factor: float = math.nan

    @property
    def solved_problem(self) -> Problem:
        """The problem as solved: asked to land on `landing_levels` too, so that every door (run with or without
        figures, compare's table, a sweep, lj.solve) solves the very same steps."""
        return with_levels(self.problem, landing_levels(self.problem))

    @property
    def geometry(self) -> str:
        return getattr(self.options, "geometry", "small")

    @property
    def contact_pressure(self) -> str:
        return getattr(self.options, "contact_pressure", "vacuum")

    @property
    def covers_path(self) -> bool:
        """Whether the trust covers every regime the path can reach."""
        return set(REGIMES) <= self.trusted_regimes or (
            FULL_JAMMING in self.trusted_regimes and _below(self.problem, self.first_slip_factor))

    def record(self) -> dict:
        """The plan as summary.json writes it."""
        return {"requested": self.requested, "model": self.model, "label": self.label, "geometry": self.geometry,
                "contact_pressure": self.contact_pressure, "reason": self.reason,
                "trusted_regimes": [r for r in REGIMES if r in self.trusted_regimes]}

    def __repr__(self) -> str:
        return f"Plan({self.model!r}, {self.label!r}: {self.reason})"


def plan(problem: Problem, model: str = "auto", options=None, memo: dict | None = None) -> Plan:
    """Resolve `problem` with `model` ('auto' or a registry name, variants as 'cljm:continuum') and `options`
    (None, a mapping of [solver] keys, or a model's options dataclass, taken as given). `memo`: a dict kept across
    the plans of a batch (a sweep's chunk): what a plan resolves from the case's `Features`, the model and the
    keys (options, contact law, trust) is resolved once per distinct key there; the plans are the same."""
    if not isinstance(problem, Problem):
        raise InputError("problem", f"must be a layerjam.Problem, got {shown(problem)}")
    if model is None:
        model = "auto"
    if not isinstance(model, str):
        raise InputError("solver.model", f"must be a model name such as \"auto\" or \"layers\", got {shown(model)}")
    facts = features(problem)
    if memo is None or not (options is None or isinstance(options, dict)):
        return _plan_of(problem, _choices(facts, model, options))
    key = (facts, model, repr(options))
    if key not in memo:  # an error is not kept: it is raised again from scratch
        memo[key] = _choices(facts, model, options)
    return _plan_of(problem, memo[key])


@dataclass(frozen=True)
class _Resolved:
    """What a plan resolves from a problem's Features alone: the model `spec`, its `options`, the notes on the
    automatic choices and the `trusted` regimes."""

    spec: models.Model
    options: Any
    notes: tuple[str, ...]
    trusted: frozenset[str]
    requested: str


def _choices(facts: Features, model: str, options) -> _Resolved | _Auto:
    """The resolution of `model` with `options` on a problem with `facts` (for 'auto', its candidates)."""
    if model == "auto":
        return _Auto(facts, _mapping(options, "auto"))
    name = model.partition(":")[0]
    spec = models.get(name)
    if dataclasses.is_dataclass(options) and not isinstance(options, type):
        if not isinstance(options, spec.options_type):
            raise InputError("options", f"must be {spec.options_type.__name__} for model '{name}', got "
                             f"{type(options).__name__}")
        given, resolved = _given_fields(options), options
    else:
        given = _mapping(options, name)
        for key in given:
            if key not in _fields(spec.options_type):
                raise InputError(f"solver.{key}", f"is not an option of model '{name}'"
                                 f"{suggest(key, sorted(_fields(spec.options_type)))}")
        _, given = models.variant_keys(model, given)
        resolved = None
    return _resolve(facts, spec, given, resolved, requested=model)


class _Auto:
    """The auto candidates of a problem with `facts` and the keys `given`, fastest first, each resolved when first
    needed (`resolution`): a plan stops at the first candidate whose trust covers its path, so later candidates
    are resolved (and their errors raised) only where a plan gets to them, as without a memo."""

    def __init__(self, facts: Features, given: dict):
        self.facts, self.given = facts, given
        self.candidates = sorted((models.get(n) for n in models.names() if models.declared(n).auto),
                                 key=lambda spec: spec.capabilities.speed)
        self.resolved: list[_Resolved | str] = []

    def resolution(self, i: int) -> _Resolved | str:
        """Candidate i resolved, or why it cannot solve the problem."""
        while len(self.resolved) <= i:
            spec = self.candidates[len(self.resolved)]
            foreign = sorted(set(self.given) - _fields(spec.options_type))
            if foreign:
                self.resolved.append(f"{spec.name}: has no option {', '.join(foreign)}")
                continue
            try:
                self.resolved.append(_resolve(self.facts, spec, self.given, None, requested="auto"))
            except UnsupportedFeatureError as exc:
                self.resolved.append(f"{spec.name}: {exc}")
        return self.resolved[i]

    def refused(self) -> Exception:
        """The error of a problem that no candidate can solve."""
        refusals, given = self.resolved, self.given
        if given and all("has no option" in r for r in refusals):
            key = sorted(given)[0]
            owner = models.owner_of(key)
            if owner is None:
                known = sorted({f.name for n in models.names()
                                for f in dataclasses.fields(models.get(n).options_type)})
                return InputError(f"solver.{key}", f"is not an option of any model{suggest(key, known)}; "
                                  "`layerjam options` lists them")
            return InputError(f"solver.{key}", f"is an option of model '{owner}', which model = \"auto\" does not "
                              f"choose; set solver.model = \"{owner}\"")
        return UnsupportedFeatureError("auto", "this case with any model that auto may choose",
                                       "; ".join(refusals) or "no model is registered for auto")


def _plan_of(problem: Problem, choices: _Resolved | _Auto) -> Plan:
    """The plan of `problem` from its resolution; for 'auto' the fastest candidate whose trust covers the path
    (see the module's rules), else the most trusted, marked untrusted."""
    if isinstance(choices, _Resolved):
        return _planned(problem, choices)
    plans = []
    for i in range(len(choices.candidates)):
        resolved = choices.resolution(i)
        if isinstance(resolved, str):
            continue
        candidate = _planned(problem, resolved)
        if candidate.covers_path:
            return candidate
        plans.append(candidate)
    if not plans:
        raise choices.refused()
    best = max(plans, key=lambda p: (len(p.trusted_regimes), -models.get(p.model).capabilities.speed))
    return dataclasses.replace(best, reason=best.reason + "; no model is trusted over the whole path here, so this "
                               "answer is marked untrusted past first slip")


def _resolve(facts: Features, spec: models.Model, given: dict, resolved, requested: str) -> _Resolved:
    """The resolution of model `spec` with the [solver] keys `given` (or the options object `resolved`)."""
    caps = spec.capabilities
    fields = _fields(spec.options_type)
    values = dict(given)
    notes = []
    if "geometry" in fields and values.get("geometry", _missing_geometry(spec.options_type)) == "auto":
        no_large = caps.refusal(facts, "large")
        values["geometry"] = "large" if no_large is None else "small"
        notes.append(f"geometry '{values['geometry']}' (auto: " + (
            "the model has large geometry here)" if no_large is None else f"this model does not solve {no_large})"))
    geometry = values.get("geometry", "small")
    if "contact_pressure" in fields and "contact_pressure" not in values:
        law = "curvature" if geometry == "large" and _curvature_allowed(caps, facts, values) else "vacuum"
        values["contact_pressure"] = law
        notes.append(f"contact law '{law}' (" + ("the curvature law in large geometry, docs/VALIDATION.md)"
                                                  if law == "curvature" else "the paper's vacuum law)"))
    if resolved is None or values != given:
        base = _given_fields(resolved) if resolved is not None else {}
        options = parse_options(spec.options_type, {**base, **values}, section="solver")
    else:
        options = resolved
    refusal = caps.refusal(facts, geometry, getattr(options, "contact_pressure", None))
    if refusal is not None:
        raise UnsupportedFeatureError(spec.name, refusal, _advice(facts, spec.name))
    return _Resolved(spec, options, tuple(notes), caps.trusted_regimes(facts, options, geometry), requested)


def _planned(problem: Problem, resolved: _Resolved) -> Plan:
    """The plan of `problem` by `resolved`: the first-slip load, the label and the reason are the problem's."""
    name, options, trusted = resolved.spec.name, resolved.options, resolved.trusted
    first = first_slip_factor(problem) if FULL_JAMMING in trusted and set(REGIMES) - trusted else math.nan
    why = _why(name, trusted, problem, first, resolved.requested)
    return Plan(problem, name, options, label_of(name, options, problem), "; ".join([why, *resolved.notes]),
                trusted, resolved.requested, first)


def _why(name: str, trusted: frozenset[str], problem: Problem, first: float, requested: str) -> str:
    if requested != "auto":
        return f"model '{requested}' as requested"
    if set(REGIMES) <= trusted:
        return f"auto: '{name}' is the fastest model trusted in every regime on this case"
    if FULL_JAMMING in trusted and _below(problem, first):
        load = first * math.hypot(*problem.total_load)
        return f"auto: '{name}' is trusted before first slip, and the path stays below it ({load:.4g} N)"
    return f"auto: '{name}'"


def _curvature_allowed(caps, facts: Features, values: dict) -> bool:
    """Whether the curvature law is available to this model for this path and formulation."""
    if "curvature" not in caps.contact_laws or (facts.cyclic and not caps.curvature_cycles and not facts.frictionless):
        return False
    return values.get("formulation") != "paper"


def first_slip_factor(problem: Problem) -> float:
    """|load factor| of the first interface slip of a straight beam in small geometry: the first-slip shear of
    the section law (Eq. 5; at y = ±δ/2 for odd n) over the largest |Q| per unit load factor, elastic redundants
    included (classic.bounds); inf when no load makes a shear force, NaN for a curved beam (not known here)."""
    from .classic.bounds import first_slip_shear, stations, unit_line
    from .cljm.section import SectionLaw

    if not problem.beam.is_straight or problem.support.load_transfer != "shared":
        return math.nan
    line = unit_line(problem, stations(problem, 401), "auto")
    peak = float(max(abs(line.Q.max()), abs(line.Q.min())))
    return first_slip_shear(SectionLaw.of(problem)) / peak if peak > 0 else math.inf


def _below(problem: Problem, first: float) -> bool:
    """Whether the whole path stays below the first-slip load factor `first`."""
    return math.isfinite(first) and max(abs(a) for a in problem.path) < BELOW_FIRST_SLIP * first or first == math.inf


def label_of(name: str, options, problem: Problem) -> str:
    """A legend's name: 'finite-n (layers = 15)', 'layer-wise, large', 'CalculiX', … with the non-default choices
    that matter (small/large geometry, curvature contact)."""
    if name == "cljm":
        return options.label.replace("finite-n", f"finite-n (layers = {problem.beam.layers})")
    base = {"calculix": "CalculiX", "layers": "layer-wise", "classic": "classic bounds",
            "sequential": "sequential slip"}.get(name, name)
    extras = [text for text, on in (("large", getattr(options, "geometry", None) == "large"),
                                    ("curvature contact", getattr(options, "contact_pressure", None) == "curvature"))
              if on]
    return f"{base}, {', '.join(extras)}" if extras else base


def advice_for(problem: Problem, refused_by: str | None = None) -> str:
    """Which models can solve `problem` (for a refusal's hint): only names a case would accept."""
    return _advice(features(problem), refused_by)


def _advice(facts: Features, refused_by: str | None = None) -> str:
    able = [n for n in models.names() if n != refused_by and models.declared(n).refusal(facts, "small") is None]
    return f"models that solve this case: {', '.join(able)} (or model = \"auto\")" if able else ""


def _mapping(options, name: str) -> dict:
    if options is None:
        return {}
    if isinstance(options, dict):
        return dict(options)
    if name == "auto":
        raise InputError("options", "with model = \"auto\" give the [solver] keys as a mapping such as "
                         "{\"geometry\": \"small\"}, or name the model")
    raise InputError("options", f"must be a mapping of [solver] keys or the model's options, got {shown(options)}")


def _missing_geometry(options_type) -> str:
    """What a missing geometry key means: 'auto' where the model accepts it, else the model's default."""
    field = next(f for f in dataclasses.fields(options_type) if f.name == "geometry")
    return "auto" if "auto" in (field.metadata.get("choices") or ()) else field.default


def _fields(options_type) -> set[str]:
    return {f.name for f in dataclasses.fields(options_type)}


def _given_fields(options) -> dict:
    """Every field of an options object (all of them count as given)."""
    return {f.name: getattr(options, f.name) for f in dataclasses.fields(options)}


def solve_plan(plan: Plan, progress=None):
    """Solve `plan` with its model on `plan.solved_problem`; the finished Result (`finish`:
    onsets, caveats, verdict) of `plan.problem`, with the profiles at its requested load factors only."""
    spec = models.get(plan.model)
    try:
        result = spec.solve(plan.solved_problem, plan.options, progress=progress)
    except SolverError as exc:
        if exc.partial is not None:
            exc.partial.problem = plan.problem
            finish(keep_profiles(exc.partial, plan.problem), plan.model, plan.options, plan)
            exc.partial.info["partial"] = True
        raise
    result.problem = plan.problem
    return finish(keep_profiles(result, plan.problem), plan.model, plan.options, plan)


def finish(result, model: str, options, chosen: Plan | None = None):
    """Record how `result` was solved (model name, options, the plan), settle its slip onsets by the one rule of
    `layerjam.verdict`, add the caveats that only the solution shows (stresses above beam.strength, a shape through
    itself or its clamp, a small-geometry answer its geometry cannot hold) to its flags, judge whether it is
    trusted and attach `resolve_at`; every solve goes through here (layerjam.solve, every command)."""
    chosen = chosen or plan(result.problem, model, options)
    result.info["solver"] = (model, options)
    result.info["plan"] = chosen.record()
    result.model, result.label = model, chosen.label
    settle_onsets(result)
    for note in result_caveats(result) + implausible(result):
        if note not in result.flags:
            result.flags.append(note)
    assess(result)
    result.resolver = resolve_at
    return result


def resolve_at(result, load_factor: float):
    """`result`'s problem solved again by its model and options on the steps its plan solved and on
    `load_factor` too (`Result.resolved_at`); a solve that stops gives its steps up to the stop."""
    name, options = result.info["solver"]
    problem = with_levels(with_levels(result.problem, landing_levels(result.problem)), (load_factor,))
    try:
        solved = models.get(name).solve(problem, options)
    except SolverError as exc:
        if exc.partial is None:
            raise
        solved = exc.partial
    solved.problem = result.problem
    return finish(solved, name, options)
