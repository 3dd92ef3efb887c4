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
