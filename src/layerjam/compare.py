"""Deflection tables between results of the same problem with the validation report's verdict on each row, the
advice where a result is not trusted, the default reference, and measured curves to overlay."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError
from .levels import applied_load, landing_levels, with_levels
from .schedule import at_level
from .states import FULL_JAMMING, STATE_NAMES
from .verdict import reached, trusted_at, trusted_regimes

if TYPE_CHECKING:
    from .result import Result

#: `layerjam compare` without --models: every model that runs in seconds (those that cannot solve the case are
#: skipped with a note)
DEFAULT_MODELS = "auto,cljm,cljm:continuum,cljm:formulation=paper,layers"


def trusted(result: Result, regime: str | None, load_factor: float | None = None) -> bool:
    """Whether the validation report trusts `result` in `regime` at `load_factor` (layerjam.verdict: the model's
    declared trust on its problem, and a geometry that holds the answer there)."""
    return trusted_at(result, regime, load_factor)


def advice(result: Result) -> str | None:
    """Where `result` is not trusted: why, and the models (with the options the case accepts) that are trusted
    over its path, from the declared trust of every model (layerjam.capabilities); None where it is trusted."""
    from . import models
    from .errors import InputError as Refused
    from .planner import plan

    if result.trusted is not False:
        return None
    regimes = [r for r in reached(result) if r not in trusted_regimes(result)]
    limits = models.declared(result.model).limits
    why = (f"{result.label or result.model} is not trusted in {', '.join(regimes)} on this case"
           + (f": {limits}" if limits else " (docs/VALIDATION.md)")) if regimes else ""
    for note in result.flags:
        if note.startswith("small geometry cannot hold"):
            why = why or note.split(":")[0]
    better = []
    for name in [result.model] + [n for n in models.names() if n != result.model]:
        try:
            other = plan(result.problem, name)
        except Refused:
            continue
        if other.options == (result.info.get("solver") or (None, None))[1]:
            continue  # the same model and options: no advice
        if other.covers_path or set(reached(result)) <= other.trusted_regimes:
            default = " with its default options" if name == result.model else ""
            better.append(f'model = "{name}"{default} ({other.label})')
    if not better:
        return f"{why}; no model here is trusted over this path" if why else None
    return f"{why}: use {' or '.join(better[:2])} for numbers there, or model = \"auto\""


def reference_of(results: list[Result], name: str | None = None) -> Result:
    """The result of the model named `name` (a label or a --models entry); by default the most trusted one: trusted
    over its path first, then a reference of the validation report (layers, CalculiX), then the fastest."""
    from . import models

    if name is not None:
        for r in results:
            if name in (r.model, r.label, r.info.get("spec")):
                return r
        raise InputError("--reference", f"must be one of the compared models ({', '.join(_names(results))}), "
                         f"got {name!r}")

    def rank(r: Result):
        caps = models.declared(r.model)
        return (r.trusted is not True, not caps.reference, caps.speed)

    return min(results, key=rank)


def _names(results: list[Result]) -> list[str]:
    return [r.label or r.model for r in results]


def regime_at(result: Result, load_factor: float) -> str | None:
    """The most slipped section state of `result` at its first solved step at `load_factor`."""
    states = result.fields.get("state")
    if states is None:
        return None
    step = result.step_at(load_factor) if at_level(result.problem, result.load_factor, load_factor).any() else \
        int(np.argmin(np.abs(result.load_factor - load_factor)))
    return STATE_NAMES[int(np.max(states[step], initial=FULL_JAMMING))]


def deflection_table(results: list[Result], load_factors, reference: Result | None = None) -> list[dict]:
    """One row per load factor: the load, the regime of the reference there, each model's deflection (mm) at a
    solved step of the first branch that reaches it, its difference to the reference and whether the
    validation report trusts it in that regime."""
    reference = reference or results[0]
    rows = []
    for a in load_factors:
        regime = regime_at(reference, a)
        base = _deflection(reference, a)
        row = {"load_factor": float(a), "load": float(a) * applied_load(reference.problem)[1], "regime": regime}
        for r in results:
            d = _deflection(r, a)
            row[r.label] = d
            row[f"{r.label} rel"] = (d - base) / base if base not in (0.0, None) and d is not None else None
            row[f"{r.label} trusted"] = trusted(r, regime, a)
        rows.append(row)
    return rows


def format_table(results: list[Result], rows: list[dict], reference: Result | None = None) -> str:
    """Plain-text table of `deflection_table` rows: deflections in mm, differences to the reference in %, ✓ where
    the validation report trusts the model in the reference's regime at that load."""
    reference = reference or results[0]
    names = [r.label for r in results]
    widths = [max(len(n), 22) for n in names]
    name, _, unit = applied_load(reference.problem)
    head = f"{f'{name} ({unit})':>12} {'regime':<14} " + " ".join(f"{n:>{w}}" for n, w in zip(names, widths,
                                                                                             strict=True))
    lines = [head, "-" * len(head)]
    for row in rows:
        cells = []
        for n, w in zip(names, widths, strict=True):
            d, rel, mark = row[n], row[f"{n} rel"], "✓" if row[f"{n} trusted"] else " "
            if d is None:
                text = "—"
            elif n == reference.label or rel is None:
                text = f"{d:.4f} mm {mark}"
            else:
                text = f"{d:.4f} ({100 * rel:+.2f} %) {mark}"
            cells.append(f"{text:>{w}}")
        lines.append(f"{row['load']:>12.4g} {row['regime'] or '—':<14} " + " ".join(cells))
    lines.append(f"deflection at the load point (mm); differences relative to {reference.label}; regime: "
                 f"{reference.label}'s most slipped section; ✓: trusted there by docs/VALIDATION.md (the models' "
                 "declared trust) with a geometry that holds the answer")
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
    if "plan" in result.info:  # the steps the plan solved (layerjam.planner.landing_levels)
        problem = with_levels(problem, landing_levels(problem))
    current = result
    for _ in range(rounds):
        d = current.deflection
        extra = split_levels(current.load_factor, d, tolerance * max(float(np.max(np.abs(d))), 1e-300))
        if not extra.size:
            break
        problem = with_levels(problem, extra)
        current = models.get(name).solve(problem, options)
    current.model, current.label, current.resolver = result.model, result.label, result.resolver
    current.first_slip, current.full_slip = result.first_slip, result.full_slip  # settled once (layerjam.verdict)
    current.info["solver"], current.info["plan"] = solver, result.info.get("plan")
    return current


def split_levels(load_factor: np.ndarray, deflection: np.ndarray, chord: float) -> np.ndarray:
    """Load factors inside every step whose deflection change (mm) exceeds `chord` (mm): ceil(`SPLIT_MARGIN` ×
    change / chord) equal parts of the step (at least two)."""
    change = np.abs(np.diff(deflection))
    wide = np.flatnonzero(change > chord)
    parts = np.maximum(np.ceil(SPLIT_MARGIN * change[wide] / chord), 2).astype(int)
    return np.concatenate([load_factor[i] + (load_factor[i + 1] - load_factor[i]) * np.arange(1, n) / n
                           for i, n in zip(wide, parts, strict=True)] or [np.zeros(0)])
