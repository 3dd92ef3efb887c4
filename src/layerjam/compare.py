"""Deflection tables between results of the same problem, the regimes the validation report trusts each model
in, the default reference, and measured curves to overlay."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from .errors import InputError
from .result import FULL_JAMMING, STATE_NAMES, Result

#: `layerjam compare` without --models: every model that runs in seconds (those that cannot solve the case are
#: skipped with a note)
DEFAULT_MODELS = "cljm,cljm:continuum,cljm:formulation=paper,layers"
#: the validation report's order of trust (docs/VALIDATION.md), best first: the default reference is the first
#: of these that solved the case
TRUST_ORDER = ("layers", "calculix", "cljm:finite_n", "cljm:continuum", "cljm:paper")
#: the regimes docs/VALIDATION.md trusts each model in
TRUSTED = {"layers": set(STATE_NAMES.values()), "calculix": set(STATE_NAMES.values()),
           "cljm:finite_n": set(STATE_NAMES.values()), "cljm:continuum": {"full jamming", "half slipping"},
           "cljm:paper": {"full jamming"}}
#: the figure of the validation report that shows where each model stands
FIGURE = "docs/images/validation/fea_n25_curve.png"


def kind(result: Result) -> str:
    """'layers', 'calculix' or 'cljm:<formulation>' of a result solved through `result.finish`."""
    name, options = result.info.get("solver", (result.model, None))
    formulation = getattr(options, "formulation", None)
    return f"{name}:{formulation}" if formulation else name


def label(name: str, options, problem) -> str:
    """A legend's name for a model and its options: 'finite-n (layers = 15)', 'continuum', 'paper CLJM', ..."""
    if name == "cljm":
        return options.label.replace("finite-n", f"finite-n (layers = {problem.beam.layers})")
    return {"calculix": "CalculiX", "layers": "layer-wise (layers)"}.get(name, name)


#: tip rotation (rad) past which, after first slip, the continuum model in large geometry with the local shear
#: measure leaves the layer-wise one (+1.8 % at 0.1 rad, +27 % at 0.5 rad on the FEA case, n = 10; docs/cljm.md)
LARGE_ROTATION = 0.1


def trusted(result: Result, regime: str | None, load_factor: float | None = None) -> bool:
    """Whether docs/VALIDATION.md trusts the model of `result` in `regime`. Past first slip no continuum
    formulation is trusted on a beam with overhangs (none represents the stuck overhangs' restraint), under a shear
    force that varies along the beam (`uniform_shear`), or in large geometry with the local shear measure beyond
    `LARGE_ROTATION` at `load_factor` (anywhere along the path when None)."""
    if regime is None or regime not in TRUSTED.get(kind(result), set()):
        return False
    return regime == "full jamming" or not (kind(result).startswith("cljm:") and continuum_caveat(result, load_factor))


def continuum_caveat(result: Result, load_factor: float | None = None) -> str | None:
    """Why the continuum model's section law does not hold past first slip for `result`, or None."""
    problem = result.problem
    if has_overhangs(problem):
        return (f"{result.model} does not represent the stuck overhangs' restraint past first slip (docs/cljm.md, "
                "docs/images/validation/caruso_three_point_curve.png): use model = \"layers\" for numbers there")
    if not uniform_shear(problem):
        return (f"{result.model}'s section law assumes a shear force that is uniform between the section and the "
                "point of zero moment, which a distributed load or several point forces break (+300 % and more "
                "past first slip under a uniform load, docs/cljm.md): use model = \"layers\" for numbers there")
    if rotated_far(result, load_factor):
        return (f"{result.model} in large geometry with shear_measure = \"local\" past first slip, with rotations "
                f"above {LARGE_ROTATION:g} rad, is softer than the layer-wise model (docs/cljm.md): use the default "
                "shear_measure, or model = \"layers\" with geometry = \"large\"")
    return None


def uniform_shear(problem) -> bool:
    """Whether the shear force is uniform between every section and its nearest point of zero moment on a
    straight beam: no distributed load, and a single point force (a cantilever's tip force, a three-point
    test's nose, one load.point_forces entry) or a four-point test's two symmetric noses."""
    if problem.loads.has_distributed:
        return False
    places = {p.at for p in problem.point_loads}
    return len(places) <= 1 or problem.support.type == "four_point" and not problem.loads.points


def rotated_far(result: Result, load_factor: float | None = None) -> bool:
    """Whether a large-geometry result with the local shear measure rotates beyond `LARGE_ROTATION` at the step
    nearest `load_factor` (or anywhere along its path)."""
    options = result.info.get("options") or {}
    theta = result.fields.get("theta")
    if options.get("geometry") != "large" or options.get("shear_measure") != "local" or theta is None:
        return False
    if load_factor is not None:
        theta = theta[int(np.argmin(np.abs(result.load_factor - load_factor)))]
    return float(np.max(np.abs(theta))) > LARGE_ROTATION


def has_overhangs(problem) -> bool:
    """Whether the beam reaches beyond its two supports."""
    ends = problem.support.ends(problem.beam)
    return len(ends) == 2 and (ends[0] > 0 or ends[1] < problem.beam.length)


def advice(result: Result) -> str | None:
    """Where the model of `result` is known to be poor in the regime it reached: which model to use instead."""
    regime = result.regime
    if regime is None or trusted(result, regime):
        return None
    if regime in TRUSTED.get(kind(result), set()):  # a formulation trusted where its section law holds
        return continuum_caveat(result)
    return (f"{result.model} is known to be poor in {regime} (docs/VALIDATION.md, {FIGURE}): use "
            "formulation = \"finite_n\" (the default of model \"cljm\") or model = \"layers\" for numbers there")


def reference_of(results: list[Result], name: str | None = None) -> Result:
    """The result of the model named `name` (a label or a --models entry); by default the best validated one."""
    if name is not None:
        for r in results:
            if name in (r.model, r.info.get("spec")):
                return r
        raise InputError("--reference", f"must be one of the compared models ({', '.join(r.model for r in results)}), "
                         f"got {name!r}")
    rank = {k: i for i, k in enumerate(TRUST_ORDER)}
    return min(results, key=lambda r: rank.get(kind(r), len(rank)))


def with_levels(problem, levels):
    """`problem` asked to land on `levels` too (the load factors a table reports)."""
    wanted = tuple(dict.fromkeys((*problem.profile_load_factors, *(float(a) for a in levels))))
    return dataclasses.replace(problem, profile_load_factors=wanted)


def keep_profiles(result: Result, problem) -> Result:
    """Keep only the profiles at the load factors `problem` requests (drop those of levels added for figures)."""
    from .schedule import is_requested

    result.profiles = [p for p in result.profiles if is_requested(problem, p.load_factor)]
    return result


def default_levels(problem) -> np.ndarray:
    """A quarter, half, three quarters and all of the path's largest load factor."""
    peak = max(problem.path, key=abs)
    return np.array([0.25, 0.5, 0.75, 1.0]) * peak


def regime_at(result: Result, load_factor: float) -> str | None:
    """The most slipped section state of `result` at its first solved step at `load_factor`."""
    states = result.fields.get("state")
    if states is None:
        return None
    step = result.step_at(load_factor) if np.any(np.abs(result.load_factor - load_factor) <= 1e-12) else \
        int(np.argmin(np.abs(result.load_factor - load_factor)))
    return STATE_NAMES[int(np.max(states[step], initial=FULL_JAMMING))]


def deflection_table(results: list[Result], load_factors, reference: Result | None = None) -> list[dict]:
    """One row per load factor: the load, the regime of the reference there, each model's deflection (mm) at a
    solved step of the first branch that reaches it, its difference to the reference and whether the
    validation report trusts it in that regime."""
    from .plot import applied_load

    reference = reference or results[0]
    rows = []
    for a in load_factors:
        regime = regime_at(reference, a)
        base = _deflection(reference, a)
        row = {"load_factor": float(a), "load": float(a) * applied_load(reference)[1], "regime": regime}
        for r in results:
            d = _deflection(r, a)
            row[r.model] = d
            row[f"{r.model} rel"] = (d - base) / base if base not in (0.0, None) and d is not None else None
            row[f"{r.model} trusted"] = trusted(r, regime, a)
        rows.append(row)
    return rows


def format_table(results: list[Result], rows: list[dict], reference: Result | None = None) -> str:
    """Plain-text table of `deflection_table` rows: deflections in mm, differences to the reference in %, ✓ where
    the validation report trusts the model in the reference's regime at that load."""
    from .plot import applied_load

    reference = reference or results[0]
    names = [r.model for r in results]
    widths = [max(len(n), 22) for n in names]
    name, _, unit = applied_load(reference)
    head = f"{f'{name} ({unit})':>12} {'regime':<14} " + " ".join(f"{n:>{w}}" for n, w in zip(names, widths,
                                                                                             strict=True))
    lines = [head, "-" * len(head)]
    for row in rows:
        cells = []
        for n, w in zip(names, widths, strict=True):
            d, rel, mark = row[n], row[f"{n} rel"], "✓" if row[f"{n} trusted"] else " "
            if d is None:
                text = "—"
            elif n == reference.model or rel is None:
                text = f"{d:.4f} mm {mark}"
            else:
                text = f"{d:.4f} ({100 * rel:+.2f} %) {mark}"
            cells.append(f"{text:>{w}}")
        lines.append(f"{row['load']:>12.4g} {row['regime'] or '—':<14} " + " ".join(cells))
    lines.append(f"deflection at the load point (mm); differences relative to {reference.model}; regime: "
                 f"{reference.model}'s most slipped section; ✓: trusted there by docs/VALIDATION.md")
    return "\n".join(lines)


def _deflection(result: Result, load_factor: float) -> float | None:
    try:
        return result.deflection_at(load_factor)
    except ValueError:
        return None


def read_measured(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(deflection mm, load N) of a measured curve, every test of the file in order, read by the same rules as
    `layerjam fit` (`design.data.read_csv`: a header naming the force/load and deflection/displacement columns,
    units in the header)."""
    from .design.data import read_csv

    measured = read_csv(path)
    return (np.concatenate([t.deflection for t in measured.tests]),
            np.concatenate([t.force for t in measured.tests]))


def rms_difference(result: Result, deflection: np.ndarray, load: np.ndarray) -> float:
    """RMS difference (mm) between measured deflections and the model's at the measured loads, over the
    measured points within the first branch's load range (the model's curve between its solved steps is the
    straight chord, as drawn)."""
    i, j = result.branches()[0]
    model_load, model_deflection = result.load[i:j + 1], result.deflection[i:j + 1]
    order = np.argsort(model_load)
    inside = (load >= model_load.min()) & (load <= model_load.max())
    if not np.any(inside):
        return float("nan")
    at = np.interp(load[inside], model_load[order], model_deflection[order])
    return float(np.sqrt(np.mean((at - deflection[inside]) ** 2)))


#: a drawn curve's chords span at most this fraction of its largest deflection (`refined`)
CHORD_TOLERANCE = 0.01
#: `refined` splits a wide step into this many times as many parts as its deflection change needs at a uniform
#: rate: the rate grows within a softening step, and the margin makes one re-solve enough on the demo's cases
SPLIT_MARGIN = 1.5


def refined(result: Result, tolerance: float = CHORD_TOLERANCE, rounds: int = 8) -> Result:
    """The curve of `result` solved again, without profiles, with extra requested load factors splitting every
    step whose deflection change exceeds `tolerance` × the largest deflection into equal parts (`split_levels`),
    until none does (or `rounds` re-solves): then a straight chord between solved steps is within that tolerance
    of the model's curve. A result that does not say how it was solved, or a CalculiX result (minutes a solve), is
    returned as is."""
    solver = result.info.get("solver")
    if solver is None or solver[0] == "calculix" or result.steps < 2:
        return result
    from . import models

    name, options = solver
    problem = dataclasses.replace(result.problem, stations=())
    current = result
    for _ in range(rounds):
        d = current.deflection
        extra = split_levels(current.load_factor, d, tolerance * max(float(np.max(np.abs(d))), 1e-300))
        if not extra.size:
            break
        problem = with_levels(problem, extra)
        current = models.get(name).solve(problem, options)
    current.model = result.model
    current.info["solver"] = solver
    return current


def split_levels(load_factor: np.ndarray, deflection: np.ndarray, chord: float) -> np.ndarray:
    """Load factors inside every step whose deflection change (mm) exceeds `chord` (mm): ceil(`SPLIT_MARGIN` ×
    change / chord) equal parts of the step (at least two)."""
    change = np.abs(np.diff(deflection))
    wide = np.flatnonzero(change > chord)
    parts = np.maximum(np.ceil(SPLIT_MARGIN * change[wide] / chord), 2).astype(int)
    return np.concatenate([load_factor[i] + (load_factor[i + 1] - load_factor[i]) * np.arange(1, n) / n
                           for i, n in zip(wide, parts, strict=True)] or [np.zeros(0)])
