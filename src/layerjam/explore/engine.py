"""The one place where the explorer reads, solves and exports a case: every number on the page comes from
`solve_case` and every file from `export_case`, which are `layerjam run`'s own application layer
(`layerjam.app.run_case`, `layerjam.app.write_run`). Units: N, mm, MPa."""

from __future__ import annotations

from pathlib import Path

from ..app import run_case, write_run
from ..compare import read_measured
from ..config import Case, case_from_mapping
from ..errors import SolverError
from ..result import Result


def case_of(mapping: dict) -> Case:
    """The Case of a case-file mapping (its plan: solver.model = "auto" chosen as `run` chooses), or the CLI's
    one-line InputError ("key message")."""
    return case_from_mapping(mapping, source="layerjam explore")


def solve_case(case: Case, progress=None) -> Result:
    """Solve `case` as `layerjam run` does (`layerjam.app.run_case`); `progress(load_factor, message)` may raise
    to stop the solve. A solver that stops part-way raises SolverError whose `partial` result is flagged as
    `run` flags it."""
    try:
        return run_case(case, progress)
    except SolverError as exc:
        if exc.partial is not None:
            exc.partial.flags.append(f"partial: {exc}")
        raise


def measured_curve(path: str | Path) -> tuple:
    """(deflection mm, load N) of a measured CSV, read by the rules of `layerjam fit` and `run --data`."""
    return read_measured(path)


def export_case(case: Case, result: Result, folder: str | Path, formats=("png", "svg"), dpi: int = 200,
                measured: tuple | None = None, name: str = "measured") -> Path:
    """Write into `folder` what `layerjam run CASE --out folder [--data FILE] --format ...` writes for `result`
    (`layerjam.app.write_run`); `measured` = (deflection, load) of the --data curve from the file `name`."""
    reference = None if measured is None else [(f"measured ({name})", *measured)]
    return write_run(result, folder, case, figures=case.output.figures, measured=reference, formats=tuple(formats),
                     dpi=dpi)
