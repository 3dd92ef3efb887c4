"""layerjam: design layer jamming beams — stacks of thin sheets pressed together by a vacuum, whose stiffness
changes with the pressure — with the continuum layer jamming model (CLJM) of the paper and its references.

Describe a beam and its load, solve it, read the curve, the slip loads and the stress profiles:

    >>> import layerjam as lj
    >>> problem = lj.Problem(beam=lj.Beam(length=40, width=20, height=5, layers=10, youngs_modulus=300,
    ...                                   friction=0.5), pressure="100 kPa", loads=lj.Loads(tip_force=(0, -5.5)))
    >>> result = lj.solve(problem)          # model = "auto": the fastest model trusted on this case
    >>> result.first_slip, result.deflection[-1]   # N, mm

Main functions and classes:
    solve(problem, model, options)   solve a Problem and return a Result (curve, fields, profiles, verdict)
    fit(problem, data, params)       calibrate case keys (E, μ, ...) against measured curves; a FitResult
    sweep(problem, vary)             solve a grid or Latin hypercube of designs; a pandas DataFrame
    load_case(path)                  read a TOML case file (docs/case-files.md) into a Case (.problem, .plan)
    explore(problem)                 the browser explorer inside Jupyter (extra `explore`)
    paper_fea(n), paper_experiment() the paper's two cases as Problems
    Problem, Beam, Loads, PointLoad  the case: geometry, material, pressure, loads and the load path
    Cantilever, SimplySupported, ThreePointBending, FourPointBending, Clamped, Support, Constraint
                                     how the beam is held
    Result, Profile                  what a model returns: per-step history, fields along s, stress profiles
    InputError, SolverError, UnsupportedFeatureError, LayerjamError
                                     the package's errors (one line, naming the field and the fix)

Models (`lj.solve(problem, model=NAME, options=...)`; options as a dict of [solver] keys or the options object;
`layerjam options NAME` lists every option with its default):
    auto        the fastest model the validation report trusts over the whole load path (layerjam.planner)
    cljm        the paper's continuum model, formulations finite_n, continuum, paper: layerjam.cljm.CljmOptions
    layers      the layer-wise stick–slip model (n real sheets, any load path): layerjam.layers.LayersOptions
    calculix    CalculiX FE with frictional contact (needs ccx; package layerjam.fea): layerjam.fea.FeaOptions
    classic     the jammed/unjammed bounds and their bilinear curve: layerjam.classic.ClassicOptions
    sequential  Caruso et al.'s sequential slip: layerjam.sequential.SequentialOptions

Units: the core works in N, mm and MPa (N·mm for moments, rad for angles); every input also takes a string with
units ("80 mm", "60 kPa", "4 GPa"), converted by layerjam.units.

Documentation: README.md (start), docs/case-files.md (every case key), docs/cljm.md and docs/layers.md (the
models), docs/VALIDATION.md (what each model is trusted for), docs/design.md (fit and sweep), docs/explore.md;
the command line: `layerjam --help`.
"""

from collections.abc import Mapping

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
    """Solve `problem` (a layerjam.Problem; N, mm, MPa) with `model` and return a `Result`.

    `model` (a variant such as "cljm:continuum" or "layers:elements=400" also works):
      - "auto" (default): the fastest model the validation report trusts over the whole load path
        (layerjam.planner); its options are the [solver] keys common to the models it may choose;
      - "cljm": the paper's continuum layer jamming model, formulations finite_n (default), continuum and
        paper; options layerjam.cljm.CljmOptions;
      - "layers": the layer-wise stick–slip model, n real sheets and friction interfaces, any load path;
        options layerjam.layers.LayersOptions;
      - "calculix": CalculiX 2D FE with frictional contact between the sheets (needs the `ccx` program);
        options layerjam.fea.FeaOptions;
      - "classic": the jammed/unjammed bounds and their bilinear curve; options layerjam.classic.ClassicOptions;
      - "sequential": Caruso et al. 2023's sequential slip of symmetric interface pairs (three-point bending and
        the tip-loaded cantilever, even n); options layerjam.sequential.SequentialOptions.

    `options`: None (the defaults, geometry and contact law chosen by the planner), a dict of [solver] keys such
    as {"geometry": "small", "elements": 400} (converted to the model's options class; quantities with units
    accepted; an unknown key is an InputError naming it and listing the valid ones), or the model's options
    object, taken as given. `layerjam options MODEL` lists every key with its default and meaning.
    `progress(load_factor, message)`: called while solving.

    The Result holds the history per solved step (`load_factor`, `load` N, `deflection` mm, `tip_dx`, `tip_dy`
    mm), the fields along s, the requested stress `profiles` (MPa), the slip loads (`first_slip`, `full_slip`
    N), which model solved it and why (`result.model`, `result.label`, `result.info["plan"]`), whether the
    validation report trusts it (`result.trusted`) and every caveat (`result.flags`)."""
    from .planner import plan, solve_plan

    if isinstance(options, Mapping):
        options = _checked_keys(dict(options), model)
    return solve_plan(plan(problem, model, options), progress)


def _checked_keys(options: dict, model) -> dict:
    """`options` if every key is an option of `model` (for "auto": of a model auto may choose), else a one-line
    InputError naming the key and listing the valid ones."""
    from . import models
    from .options import option_names, suggest

    if model is not None and not isinstance(model, str):
        return options  # the planner names a bad model
    name = (model or "auto").partition(":")[0]
    if name == "auto":
        owners = [n for n in models.names() if models.declared(n).auto]
    elif name in models.names():
        owners = [name]
    else:
        return options
    valid = sorted({k for n in owners for k in option_names(models.get(n).options_type)})
    for key in options:
        if key not in valid:
            raise InputError(f"options.{key}", f"is not an option of model '{name}' (valid keys: "
                             f"{', '.join(valid)}){suggest(key, valid)}")
    return options


def fit(problem: Problem, data, **kwargs):
    """Fit case keys of `problem` to measured load–deflection curves; returns a `FitResult`.

    `data`: a CSV path (a force and a deflection column, units in the header such as "force [kN]"; layerjam's
    own curve.csv works), a mapping with `force` (N) and `deflection` (mm) arrays, or a list of
    `layerjam.design.data.Curve(data, case={"pressure": 0.04})` for several curves fitted at once with shared
    parameters, each with its own case keys (core units). Keyword arguments: `params` (default
    ("youngs_modulus", "friction"); also height, pressure, ...), `model` ("auto" or a model or variant, planned as
    `solve` plans it) and `options`, `bounds` ({key: (low, high)} in core units), `loss` ("linear", "soft_l1",
    ...), `noise` (mm: the measurement noise for the verdict; default estimated from the data), `columns`
    ({"force": NAME, "deflection": NAME}). The fit starts from E and μ estimated from the data, screens starts on
    both sides of the slip boundary and refines the best by least squares. The FitResult holds
    `parameters[key]` (value, stderr, 95 % interval, identifiable), `rms` and `max_residual` (mm), `adequate`
    and `reason` (whether the model describes the data to within their noise), and `save(folder)` writes
    fit.json, fitted.toml and the figures. Needs scipy; see layerjam.design.fitting.fit and docs/design.md."""
    from .design.fitting import fit as _fit

    return _fit(problem, data, **kwargs)


def sweep(problem: Problem, vary, **kwargs):
    """Solve a grid (or a Latin hypercube) of designs around `problem`; a pandas DataFrame, one row per design.

    `vary`: {key: spec}, a spec being "low:high:count", "log:low:high:count", "v1,v2,..." (units allowed, e.g.
    {"pressure": "20kPa:90kPa:8", "layers": "8,12,16"}) or a list of values in core units; keys: length, width,
    height, layers, youngs_modulus, friction, arc_radius, pressure, tip_force, tip_moment. Keyword arguments:
    `samples` (Latin hypercube size instead of the grid) and `seed`, `model` and `options` (planned per design as
    `solve` plans it), `require` (["stiffness_range>=50", ...]: the column `meets` and best.csv), `workers`
    (local processes; 1 = serial), `scheduler` ("tcp://HOST:PORT" of a Dask scheduler or "local"), `out` (a
    folder for designs.csv, best.csv and the charts) and `resume`, `at_deflection` (mm: the load there),
    `density` (kg/m³, for the mass per area). Columns: the varied keys with their units (pressure_MPa, ...),
    the designer's metrics (stiffness in N/mm, slip loads in N, stiffness_range, ...), model, trusted, error.
    Needs the `design` extra (pandas); see layerjam.design.sweeping.sweep and docs/design.md."""
    from .design.sweeping import sweep as _sweep

    return _sweep(problem, vary, **kwargs)


def explore(problem=None, **kw):
    """Show `layerjam explore` inside Jupyter: the app served by a background thread, displayed as an IFrame.
    `problem`: None (a gripper finger), a preset name, a case-file path or mapping, a Case or a Problem; `kw`:
    host, port, height (px). Returns the running server (`.url`, `.stop()`); see docs/explore.md."""
    from .explore import notebook

    return notebook(problem, **kw)
