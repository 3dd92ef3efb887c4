"""The application layer: what `layerjam run` does with a case, for every front end (the command line, the
explorer, notebooks): plan it (layerjam.planner), solve it, keep what was asked for, write it."""

from __future__ import annotations

from pathlib import Path

from .compare import refined
from .config import Case
from .planner import solve_plan


def run_case(case: Case, progress=None):
    """Solve `case` as `layerjam run` does: its plan (layerjam.planner), the finished Result."""
    return solve_plan(case.plan, progress)


def own_keys(solver: dict, spec: str) -> dict:
    """The case file's [solver] keys that the model of `spec` has ('auto': all of them; an 'auto' variant none)."""
    from . import models

    name = spec.partition(":")[0]
    if name == "auto":
        return dict(solver) if spec == "auto" else {}
    own = set(models.get(name).options_type.__dataclass_fields__)
    return {k: v for k, v in solver.items() if k in own}


def compare_case(case: Case, specs: list[str], strict: bool = False, progress=None):
    """Solve `case` with every model of `specs` ('auto', 'cljm:continuum', 'layers:elements=400', …), each planned
    with the case's [solver] keys it has: ([results], [notes on the models that cannot solve it]); with `strict` a
    model that cannot solve the case is an error. Labels are made unique ('auto: …' for the default row).
    `progress(plan)` gives each solve's progress callback (or None)."""
    from .errors import InputError, UnsupportedFeatureError
    from .planner import plan

    results, skipped = [], []
    for spec in specs:
        try:
            planned = plan(case.problem, spec, own_keys(case.solver, spec))
            bar = progress(planned) if progress else None
            try:
                result = solve_plan(planned, bar)
            finally:
                if bar is not None:
                    bar.close()
        except UnsupportedFeatureError as exc:
            if strict:
                raise
            skipped.append(f"{spec} skipped: {exc}")
            continue
        if spec == "auto":
            result.label = f"auto: {result.label}"
        if result.label in [r.label for r in results]:
            result.label = f"{result.label} [{spec}]"
        result.info["spec"] = spec
        results.append(result)
    if not results:
        raise InputError("--models", "no model could solve the case: " + "; ".join(skipped))
    return results, skipped


def write_run(result, out: str | Path, case: Case, figures: bool = True, measured=None, formats=("png",),
              dpi: int = 200) -> Path:
    """Write `result` of `case` into folder `out` atomically, as `layerjam run` does: curve.csv, profiles.csv,
    fields.csv, summary.json and (with `figures`) the figures of the refined curve in `formats` at `dpi`;
    `measured`: [(label, deflection mm, load N)] overlaid."""
    from .export import save

    if not figures:
        return save(result, out, figures=False)
    from .plot import comparison_figures

    curve = refined(result)
    return save(result, out, figures=False, extra=lambda work: comparison_figures(
        [result], work, reference=measured, formats=tuple(formats), dpi=dpi,
        load_factors=case.problem.profile_load_factors or None, curves=[curve]))
