"""layerjam: design layer jamming beams with the continuum layer jamming model (CLJM) and its references.

Core units: N, mm, MPa (N·mm for moments, rad for angles).
"""

from .cases import paper_experiment, paper_fea
from .config import load_case
from .errors import InputError, LayerjamError, SolverError, UnsupportedFeatureError
from .problem import (
    Beam,
    Cantilever,
    Clamped,
    Constraint,
    FourPointBending,
    Loads,
    PointLoad,
    Problem,
    SimplySupported,
    Support,
    ThreePointBending,
)
from .result import Profile, Result

__all__ = [
    "Beam", "Cantilever", "Clamped", "Constraint", "FourPointBending", "Loads", "PointLoad", "Problem",
    "SimplySupported", "Support", "ThreePointBending", "Profile", "Result", "InputError", "LayerjamError",
    "SolverError", "UnsupportedFeatureError", "load_case", "paper_experiment", "paper_fea", "solve", "fit",
    "sweep",
]
__version__ = "0.1.0"


def solve(problem: Problem, model: str = "auto", options=None, progress=None) -> Result:
    """Solve `problem` (layerjam.Problem, N/mm/MPa) and return a `Result`.

    `model`: "auto" (default: the fastest model the validation report trusts over the whole load path, see
    layerjam.planner), "cljm" (the continuum model; formulations finite_n, continuum, paper), "layers" (the
    layer-wise stick–slip model), "calculix" (FE with frictional contact, needs ccx), "classic" (the
    jammed/unjammed bounds) or "sequential" (Caruso et al.'s sequential slip). `options`: None (the defaults, with
    geometry and contact law resolved by the planner), a mapping of [solver] keys such as {"geometry": "small"},
    or the model's options object (layerjam.cljm.CljmOptions, layerjam.layers.LayersOptions,
    layerjam.fea.FeaOptions, layerjam.classic.ClassicOptions, layerjam.sequential.SequentialOptions), taken as
    given. `progress(load_factor, message)` is called while solving. The result says which model solved it and why
    (`result.model`, `result.label`, `result.info["plan"]`), whether it is trusted (`result.trusted`) and every
    caveat (`result.flags`)."""
    from .planner import plan, solve_plan

    return solve_plan(plan(problem, model, options), progress)


def fit(problem: Problem, data, **kwargs):
    """Fit case keys of `problem` to measured curves; see `layerjam.design.fitting.fit` (imported lazily)."""
    from .design.fitting import fit as _fit

    return _fit(problem, data, **kwargs)


def sweep(problem: Problem, vary, **kwargs):
    """Solve a grid or sample of designs; a pandas DataFrame; see `layerjam.design.sweeping.sweep`."""
    from .design.sweeping import sweep as _sweep

    return _sweep(problem, vary, **kwargs)


def explore(problem=None, **kw):
    """Show `layerjam explore` inside Jupyter: the app served by a background thread, displayed as an IFrame.
    `problem`: None (a gripper finger), a preset name, a case-file path or mapping, a Case or a Problem; `kw`:
    host, port, height (px). Returns the running server (`.url`, `.stop()`); see docs/explore.md."""
    from .explore import notebook

    return notebook(problem, **kw)
