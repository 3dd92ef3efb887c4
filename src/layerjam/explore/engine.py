"""The one place where the explorer reads, solves and exports a case: every number on the page comes from
`solve_case` (what `layerjam run` does before it writes) and every file from `export_case` (what it writes).

When `layerjam.app` exists, `solve_case` becomes `layerjam.app.run_case(case)` and `case_of` its planning of
solver.model = "auto"; nothing else here or on the page needs to change. Units: N, mm, MPa.
"""

from __future__ import annotations

import copy
from pathlib import Path

from ..compare import keep_profiles, label, read_measured, refined, with_levels
from ..config import Case, case_from_mapping
from ..errors import SolverError
from ..export import save
from ..result import Result, finish

#: the first choice of solver.model on the page: the model `layerjam run` uses when the case file names none
AUTO = "auto"


def runnable(mapping: dict) -> dict:
    """The case-file mapping that `layerjam run` reads for what is on the page: solver.model = "auto" is the key
    left out (run's default model and its options' defaults, geometry "auto")."""
    out = copy.deepcopy(mapping)
    solver = out.get("solver")
    if isinstance(solver, dict) and solver.get("model") == AUTO:
        del solver["model"]
        if not solver:
            del out["solver"]
    return out


def case_of(mapping: dict) -> Case:
    """The Case of a case-file mapping, or the CLI's one-line InputError ("key: message")."""
    return case_from_mapping(runnable(mapping), source="layerjam explore")


def solve_case(case: Case, progress=None) -> Result:
    """Solve `case` exactly as `layerjam run` does before writing: the shapes' round loads requested when the case
    draws figures, the legend's label as model name, only the requested profiles kept. `progress(load_factor,
    message)` is passed to the model (it may raise to stop the solve). A solver that stops part-way raises
    SolverError whose `partial` result is marked partial, as `run` marks it."""
    problem = case.problem
    if case.output.figures:
        from ..plot import shape_levels

        problem = with_levels(problem, shape_levels(problem))  # the shapes drawn are solved steps
    name = label(case.model.name, case.options, problem)
    try:
        result = finish(case.model.solve(problem, case.options, progress=progress), case.model.name, case.options)
    except SolverError as exc:
        if exc.partial is not None:
            finish(exc.partial, case.model.name, case.options)
            exc.partial.model = name
            exc.partial.info["partial"] = True
            exc.partial.flags.append(f"partial: {exc}")
        raise
    result.model = name
    return keep_profiles(result, case.problem)


def measured_curve(path: str | Path) -> tuple:
    """(deflection mm, load N) of a measured CSV, read by the rules of `layerjam fit` and `run --data`."""
    return read_measured(path)


def export_case(case: Case, result: Result, folder: str | Path, formats=("png", "svg"), dpi: int = 200,
                measured: tuple | None = None, name: str = "measured") -> Path:
    """Write into `folder` what `layerjam run CASE --out folder [--data FILE] --format ...` writes for `result`:
    curve.csv, profiles.csv, fields.csv, summary.json and, when the case draws figures, the figures in
    `formats`; `measured` = (deflection, load) of the --data curve named `name`."""
    if not case.output.figures:
        return save(result, folder, figures=False)
    from ..plot import comparison_figures

    reference = None if measured is None else [(f"measured ({name})", *measured)]
    curve = refined(result)
    return save(result, folder, figures=False, extra=lambda work: comparison_figures(
        [result], work, reference=reference, formats=tuple(formats), dpi=dpi,
        load_factors=case.problem.profile_load_factors or None, curves=[curve]))
