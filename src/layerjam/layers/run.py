"""`layers.solve`: the layer-wise model in small geometry (`solver.Solver`), in large geometry on a cantilever
(`large.LargeSolver`; initially curved: `curved.CurvedSolver`) or on two rollers (`rollers.RollerSolver`), each
followed along the load path."""

from __future__ import annotations

import time

from ..contact import ContactLaw
from ..problem import Problem
from .curved import CurvedHistory, CurvedSolver
from .large import LargeHistory, LargeSolver
from .large import check_supported as check_large
from .options import LayersOptions
from .output import History
from .pressure import separation_flags
from .rollers import RollerSolver
from .solver import Solver, check_supported, follow
from .supports import on_rollers


def solve(problem: Problem, options: LayersOptions | None = None, progress=None):
    """Solve `problem` with the layer-wise stick–slip model (see the package docstring); `options.geometry`
    'auto' is resolved by the declared capabilities."""
    options = (options or LayersOptions()).resolved(problem)
    started = time.perf_counter()
    if options.geometry == "large":
        check_large(problem)
        curved = not problem.beam.is_straight
        kind = RollerSolver if on_rollers(problem.support) else CurvedSolver if curved else LargeSolver
        run = kind(problem, options, ContactLaw.of(problem, options.contact_pressure), progress)
        history = (CurvedHistory if curved else LargeHistory)(run)
        return follow(run, history, history.result, started)
    check_supported(problem, options)
    run = Solver(problem, options, progress)
    first_slip = run.first_slip_factor()
    history = History(run)
    result = follow(run, history, lambda info: history.result(info, first_slip), started)
    return separation_flags(run, result)
