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


def solve(problem: Problem, model: str = "cljm", options=None, progress=None) -> Result:
    """Solve `problem` with `model` ('cljm', 'layers' or 'calculix') and its options (defaults if None); the
    result's flags include the caveats only the solution shows (result.finish)."""
    from . import models
    from .result import finish

    spec = models.get(model)
    if options is None:
        options = spec.options_type()
    return finish(spec.solve(problem, options, progress=progress), model, options)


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
