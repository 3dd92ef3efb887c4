"""layerjam: design layer jamming beams with the continuum layer jamming model (CLJM) and its references.

Core units: N, mm, MPa (N·mm for moments, rad for angles).
"""

from .cases import paper_experiment, paper_fea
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
    "SolverError", "UnsupportedFeatureError", "paper_experiment", "paper_fea", "solve",
]
__version__ = "0.1.0"


def solve(problem: Problem, model: str = "cljm", options=None, progress=None) -> Result:
    """Solve `problem` with `model` ('cljm', 'layers' or 'calculix') and its options (defaults if None)."""
    from . import models

    spec = models.get(model)
    if options is None:
        options = spec.options_type()
    return spec.solve(problem, options, progress=progress)
