"""The application layer: what `layerjam run` does with a case, for every front end (the command line, the
explorer, notebooks): plan it (layerjam.planner), solve it, keep what was asked for, write it."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from .compare import keep_profiles, refined, with_levels
from .config import Case
from .planner import Plan, solve_plan


def figure_plan(case: Case, figures: bool = True) -> Plan:
    """The case's plan, asked to land on the load levels the figures draw (the shapes drawn are solved steps)."""
    if not figures:
        return case.plan
    from .plot import shape_levels

    problem = with_levels(case.problem, shape_levels(case.problem))
    return dataclasses.replace(case.plan, problem=problem)


def run_case(case: Case, figures: bool = True, progress=None):
    """Solve `case` as `layerjam run` does: its plan (with the figures' load levels when `figures`), the profiles
    kept at the requested load factors only. Returns the finished Result (layerjam.result.finish)."""
    result = solve_plan(figure_plan(case, figures), progress)
    return keep_profiles(result, case.problem)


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
