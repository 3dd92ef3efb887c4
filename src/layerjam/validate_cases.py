"""The validation report's cases and variants (which models, with which options, on which cases), how each is
solved, and how a row reads a result: the deflection at a load and the section-law regime there."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .cases import caruso_strip, paper_experiment, paper_fea
from .errors import LayerjamError, SolverError, UnsupportedFeatureError
from .planner import plan, solve_plan
from .result import Result
from .statics import statics

REFERENCE = "layer-wise"
SHARED = Path(__file__).resolve().parents[2] / "tests" / "data" / "reference"  # copies of shared/reference-data


@dataclass(frozen=True)
class Variant:
    label: str
    model: str
    options: dict
    extra: bool = False  # shown, but not part of the small-geometry comparison


def variants(quick: bool, tag: str = "", layers: int = 10) -> list[Variant]:
    """The models compared. FE mesh: 0.5 mm on the FEA case (1 mm when quick; with 1 mm, n = 25 stopped at 4.3 N on
    a too small increment under force control), 1 mm on the 100 mm experiment beam (2 mm stopped at 2.6 N); FE load
    control per case: FE_CONTROL.
    The layer-wise reference mesh is 32·n elements (at least 200), finer than its automatic default: its error in full
    jamming, (n·l_e/(2a))² (docs/layers.md), is then below 3e-3 on every case (Caruso's strip +0.26 %)."""
    fe_mesh = fe_mesh_size(quick, tag)
    out = [
        Variant("CLJM paper (Eq. 20)", "cljm", dict(geometry="small", formulation="paper")),
        Variant("CLJM paper, blocks I", "cljm", dict(geometry="small", formulation="paper", inertia="blocks")),
        Variant("CLJM consistent", "cljm", dict(geometry="small", formulation="continuum")),
        Variant("CLJM finite-n", "cljm", dict(geometry="small", formulation="finite_n")),
        Variant(REFERENCE, "layers", dict(geometry="small", elements=max(200, 32 * layers))),
        Variant("CalculiX", "calculix", dict(mesh_size=fe_mesh, **FE_CONTROL.get("" if quick else tag, FORCE))),
        Variant("classic bounds", "classic", {}),
        Variant("sequential (Caruso 2023)", "sequential", {}),
    ]
    if tag == CARUSO:  # the stuck overhangs: the continuum model's restraining reading
        out.insert(4, Variant("CLJM finite-n, overhangs restrain", "cljm",
                              dict(geometry="small", formulation="finite_n", overhangs="restrain")))
        if quick:  # 20 sheets on 180 mm: minutes of ccx, too long for the quick report
            out = [v for v in out if v.model != "calculix"]
    return out


def fe_mesh_size(quick: bool, tag: str) -> float:
    """Element length (mm) of the CalculiX model in the report (2 mm on Caruso's 180 mm strip)."""
    if tag == CARUSO:
        return 2.0
    return 1.0 if quick or tag == "experiment" else 0.5


CARUSO = "caruso_three_point"
#: CalculiX load control per case (docs/fea.md, "Where the runs stop"): force control where it reaches the full
#: load (the FEA case n = 10; displacement control gives the same curve to 1e-4 mm) or where displacement control
#: stops at the same load (Caruso's strip, 7.2 N); else displacement control with a stick slope of 1·E/δ (with
#: 10·E/δ ccx stalls at Q_slip) and deflection steps of up to max_increment × the stuck stack's deflection at the
#: full load (n = 25: to 5.5 N, 147 mm, 231 increments, 11.5 min on a shared core); the experiment prescribed up
#: to 60 mm only (about 3 N): its 4 N needs 733 mm (7.3 L) of small-deflection theory, hundreds of increments more
FORCE = dict(max_increment=0.05)
DISPLACEMENT = dict(control="displacement", stick_slope=1.0, max_increment=0.5)
FE_CONTROL = {"experiment": dict(DISPLACEMENT, target_deflection=60.0), "fea_n25": DISPLACEMENT}


@dataclass(frozen=True)
class Case:
    tag: str
    title: str
    problem: object
    loads: tuple[float, ...]
    profile_loads: tuple[float, ...] = ()


def cases(quick: bool) -> list[Case]:
    fea_loads = (3.0, 3.6, 3.8, 4.0, 4.5, 5.5)
    out = []
    for n in (10,) if quick else (10, 25):
        problem = paper_fea(n, fea_loads[-1], stations=(1.0, 10.0, 30.0),
                            profile_load_factors=tuple(f / fea_loads[-1] for f in fea_loads))
        out.append(Case(f"fea_n{n}", f"FEA case, n = {n} (L = 40, b = 20, h = 5 mm, E = 300 MPa, μ = 0.5, "
                                     f"p = 0.1 MPa)", problem, fea_loads, (3.0, 4.0, 5.5)))
    if not quick:
        loads = (1.0, 2.0, 2.6, 3.0, 3.5, 4.0)
        problem = paper_experiment(loads[-1], stations=(1.0, 10.0, 30.0),
                                   profile_load_factors=tuple(f / loads[-1] for f in loads))
        out.append(Case("experiment", "experiment case, n = 20 (L = 100, b = 20, h = 5 mm, E = 755 MPa, μ = 0.55, "
                                      "p = 60 kPa)", problem, loads, (2.0, 3.0, 4.0)))
    out.append(caruso_case())
    return out


def caruso_case() -> Case:
    """Caruso et al. 2023's paper strip in three-point bending (also in the quick report: the peer models are
    instant): 20 sheets of 0.1 mm, 180 × 60 mm on a 100 mm span, E = 1.7 GPa, μ = 0.55, 68 kPa, up to 9 N, near the
    end of sequential slip (9.28 N)."""
    loads = (3.0, 6.0, 7.0, 8.0, 8.5, 9.0)
    problem = caruso_strip(loads[-1], stations=(50.0, 70.0),
                           profile_load_factors=tuple(f / loads[-1] for f in loads))  # every column lands: no re-solve
    return Case(CARUSO, "Caruso's strip in three-point bending, n = 20 (L = 180, span 100, b = 60, h = 2 mm, "
                "E = 1.7 GPa, μ = 0.55, p = 68 kPa)", problem, loads, (3.0, 7.0, 9.0))


def shear_per_load(problem) -> float:
    """Largest |Q| per unit of the measured load (1 for a tip-loaded cantilever, 1/2 in three-point bending)."""
    s = np.linspace(0.0, problem.beam.length, 2001)
    return float(np.max(np.abs(statics(problem, s).Q)) / np.hypot(*problem.total_load))


def deflection_or_none(result: Result, force: float) -> float | None:
    """Deflection (mm) at `force` (N), or None where the result (a partial one) does not reach it. A run under
    displacement control (CalculiX `control = "displacement"`) cannot land on a load: its curve is interpolated
    between its increments on the first branch."""
    if (result.info.get("options") or {}).get("control") == "displacement":
        i, j = result.branches()[0]
        falls = np.flatnonzero(np.diff(result.load[i:j + 1]) <= 0)  # the reaction's first drop ends the curve
        j = i + int(falls[0]) if falls.size else j
        load, deflection = result.load[i:j + 1], result.deflection[i:j + 1]
        return float(np.interp(force, load, deflection)) if load[0] <= force <= load[-1] else None
    try:
        return result.deflection_at(force=force)
    except ValueError:
        return None


def regime(force: float, result: Result) -> str:
    """The paper's section-law regime at the largest shear force that the load `force` (N) causes."""
    shear = force * shear_per_load(result.problem)
    if shear <= result.q_slip:
        return "full jamming"
    return "half slipping" if shear < result.q_max else "full slipping"


def solve_variants(tag: str, problem, variants: list[Variant], log) -> tuple[list, list[str], list[str]]:
    """([(variant, result)], failures, skipped) of every variant on `problem`. A model that does not cover the
    case is a note; a solver that stops part-way keeps its partial result as a row and says where it stopped."""
    solved, failures, skipped = [], [], []
    for v in variants:
        log(f"{tag}: {v.label} …")
        started = time.perf_counter()
        try:
            result = solve_plan(plan(problem, v.model, dict(v.options)))
        except UnsupportedFeatureError as exc:  # the model does not cover this case: a note, not a row
            skipped.append(f"{v.label}: {exc}")
            log(f"{tag}: {v.label} skipped: {exc}")
            continue
        except SolverError as exc:  # the report says so, with what was solved
            failures.append(f"{v.label}: {exc}")
            log(f"{tag}: {v.label} stopped: {exc}")
            result = exc.partial
            if result is None or result.steps < 2:
                continue
        except LayerjamError as exc:
            failures.append(f"{v.label}: {exc}")
            log(f"{tag}: {v.label} failed: {exc}")
            continue
        result.label = v.label
        result.info["wall_time_s"] = time.perf_counter() - started
        solved.append((v, result))
    return solved, failures, skipped
