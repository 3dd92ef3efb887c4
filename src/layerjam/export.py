"""Results to files: CSV tables and a JSON summary, written as one set that replaces the target folder
only when complete (an interrupted or failed run leaves earlier results untouched)."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .files import atomic_directory
from .schedule import at_level
from .states import STATE_NAMES

if TYPE_CHECKING:
    from .result import Result

CURVE_COLUMNS = ("step", "load_factor", "load_N", "deflection_mm", "tip_force_N", "tip_dx_mm", "tip_dy_mm",
                 "tip_deflection_mm", "dissipated_Nmm")
PROFILE_COLUMNS = ("step", "s_mm", "load_factor", "y_mm", "tau_MPa", "sigma_MPa")
FIELD_UNITS = {"theta": "rad", "x": "mm", "y": "mm", "N": "N", "Q": "N", "M": "Nmm", "y_s": "mm", "state": ""}


def write_curve(result: Result, path: Path) -> None:
    """curve.csv: one row per solved step; the displacement columns share one round-off scale (a tip that does
    not move along x is written as 0 beside a deflection of millimetres)."""
    dissipated = result.dissipated if result.dissipated is not None else np.full(result.steps, np.nan)
    load = result.load
    moves = [tidy(d, _largest(result.deflection, result.tip_dx, result.tip_dy))
             for d in (result.deflection, result.tip_dx, result.tip_dy)]
    _write_csv(path, CURVE_COLUMNS, _tidied((np.arange(result.steps), result.load_factor, load, moves[0], load,
                                             moves[1], moves[2], moves[0], dissipated)))


def _largest(*columns) -> float:
    """The largest finite magnitude of `columns` (0 if none)."""
    finite = [np.abs(c[np.isfinite(c)]) for c in map(np.asarray, columns)]
    return max((float(c.max()) for c in finite if c.size), default=0.0)


def write_profiles(result: Result, path: Path) -> None:
    counts = [len(p.y) for p in result.profiles]
    each = [np.repeat(np.asarray([getattr(p, name) for p in result.profiles]), counts)
            for name in ("step", "s", "load_factor")]
    through = [np.concatenate([np.asarray(getattr(p, name)) for p in result.profiles] or [np.zeros(0)])
               for name in ("y", "tau", "sigma")]
    _write_csv(path, PROFILE_COLUMNS, _tidied(each + through))


def write_fields(result: Result, path: Path) -> None:
    names = [n for n in FIELD_UNITS if n in result.fields]
    header = ["step", "load_factor", "s_mm"] + [f"{n}_{FIELD_UNITS[n]}".rstrip("_") for n in names]
    sections = len(result.s)
    columns = [np.repeat(np.arange(result.steps), sections), np.repeat(result.load_factor, sections),
               np.tile(result.s, result.steps)]
    _write_csv(path, header, _tidied(columns + [np.asarray(result.fields[n])[:result.steps, :sections].ravel()
                                                for n in names]))


def summary(result: Result) -> dict:
    """The inputs as understood (N, mm, MPa) and the headline numbers of a result, JSON-ready: the model (registry
    name), its label, whether it is trusted and the plan that chose it; first and full slip (N, null where not
    reached or never, `never_slips` when no load makes a shear force), initial stiffness (N/mm), the deflection
    at load factor 1 (mm); the section law's Q_slip and Q_max (N, Eq. 5-6)."""
    problem = result.problem
    beam = problem.beam
    loads = problem.loads
    states = result.fields.get("state")
    return _clean({
        "model": result.model,
        "label": result.label,
        "trusted": result.trusted,
        "plan": result.info.get("plan"),
        "first_slip_N": result.first_slip,
        "full_slip_N": result.full_slip,
        "never_slips": result.first_slip == math.inf,
        "initial_stiffness_N_per_mm": result.initial_stiffness,
        "deflection_mm": _deflection_at_one(result),
        "q_slip_N": result.q_slip,
        "q_max_N": result.q_max,
        "inputs": {
            "beam": {"length_mm": beam.length, "width_mm": beam.width, "height_mm": beam.height,
                     "layers": beam.layers, "layer_thickness_mm": beam.layer_thickness,
                     "youngs_modulus_MPa": beam.youngs_modulus, "friction": beam.friction,
                     "arc_radius_mm": beam.arc_radius, "initial_angle": beam.initial_angle is not None},
            "support": _support(problem),
            "load": {"pressure_MPa": problem.pressure, "tip_force_N": list(loads.tip_force), "force_N": loads.force,
                     "point_forces": [{"at_mm": p.at, "force_N": list(p.force)} for p in loads.points],
                     "distributed_N_per_mm": None if callable(loads.distributed) else list(loads.distributed),
                     "tip_moment_Nmm": loads.tip_moment, "path": list(problem.path)},
            "output": {"stations_mm": list(problem.stations), "load_factors": list(problem.profile_load_factors)},
            "options": result.info.get("options", {}),
        },
        "final": {"load_factor": result.load_factor[-1], "load_N": result.load[-1],
                  "deflection_mm": result.deflection[-1], "tip_dx_mm": result.tip_dx[-1],
                  "tip_dy_mm": result.tip_dy[-1],
                  "state_counts": None if states is None else
                  {STATE_NAMES[c]: int(np.sum(states[-1] == c)) for c in STATE_NAMES}},
        "steps": result.steps,
        "partial": bool(result.info.get("partial", False)),
        "dissipated_Nmm": None if result.dissipated is None else result.dissipated[-1],
        "flags": result.flags,
        "caveats": problem.caveats,
        "run_time_s": result.info.get("run_time_s"),
    })


def _deflection_at_one(result: Result) -> float:
    """Deflection at the load point (mm) at the first solved step at load factor 1 (the case's load), else NaN."""
    hits = np.flatnonzero(at_level(result.problem, result.load_factor, 1.0))
    return float(result.deflection[hits[0]]) if hits.size else math.nan


def _support(problem) -> dict:
    """The support as understood: its type, span and load span (mm), load transfer, supports and noses."""
    support, beam = problem.support, problem.beam
    out = {"type": support.type, "load_transfer": support.load_transfer,
           "supports_at_mm": list(support.ends(beam)), "point_loads_at_mm": [p.at for p in problem.point_loads]}
    if hasattr(support, "span_of"):
        out["span_mm"] = support.span_of(beam)
    if getattr(support, "load_span", None) is not None:
        out["load_span_mm"] = support.load_span
    return out


def write_result(result: Result, folder: Path, figures: bool = True, prefix: str = "") -> None:
    """Write one result's files into an existing folder (use inside `atomic_directory`)."""
    write_curve(result, folder / f"{prefix}curve.csv")
    write_profiles(result, folder / f"{prefix}profiles.csv")
    write_fields(result, folder / f"{prefix}fields.csv")
    (folder / f"{prefix}summary.json").write_text(json.dumps(summary(result), indent=2), encoding="utf-8")
    if figures:
        from . import plot

        plot.result_figures(result, folder, prefix)


def save(result: Result, target: str | Path, figures: bool = True,
         extra: Callable[[Path], None] | None = None) -> Path:
    """Write a result's full set of files to folder `target` atomically; returns the folder."""
    with atomic_directory(target) as work:
        write_result(result, work, figures)
        if extra is not None:
            extra(work)
    return Path(target)


#: rows formatted at once by `_write_csv` (bounds the memory of the text of one block)
CSV_BLOCK = 20000


#: a value below this fraction of its column's largest magnitude is round-off and written as 0
ROUND_OFF = 1e-12


def tidy(values: np.ndarray, scale: float | None = None) -> np.ndarray:
    """A float column with round-off zeros (|x| < `ROUND_OFF` × `scale`, by default the column's largest finite
    |x|) set to 0."""
    values = np.array(values, dtype=float)
    finite = np.isfinite(values)
    if finite.any():
        scale = _largest(values) if scale is None else scale
        values[finite & (np.abs(values) < ROUND_OFF * scale)] = 0.0
    values[values == 0] = 0.0  # no '-0'
    return values


def _tidied(columns) -> list[np.ndarray]:
    """`columns` with every float column `tidy` (round-off zeros as 0), integer columns as they are."""
    return [np.asarray(c) if np.issubdtype(np.asarray(c).dtype, np.integer) else tidy(c) for c in columns]


def _write_csv(path: Path, header, columns) -> None:
    """Write equal-length columns as CSV rows (the csv module's default dialect, CRLF line ends): integer columns
    as integers, the others as '%.10g', NaN as an empty cell. Each block of rows is formatted by one
    %-operation (the text of formatting each number alone with f'{value:.10g}')."""
    columns = [np.asarray(c) for c in columns]
    with path.open("w", newline="", encoding="utf-8") as handle:
        csv.writer(handle).writerow(header)
        if not columns:
            return
        row = ",".join("%d" if np.issubdtype(c.dtype, np.integer) else "%.10g" for c in columns) + "\r\n"
        table = np.empty((len(columns[0]), len(columns)), dtype=object)
        for j, c in enumerate(columns):
            table[:, j] = c.tolist()  # Python ints and floats
        for start in range(0, len(table), CSV_BLOCK):
            block = table[start:start + CSV_BLOCK]
            handle.write(((row * len(block)) % tuple(block.ravel().tolist())).replace("nan", ""))


def _clean(value):
    """Make numpy scalars, arrays and dataclasses JSON-ready; NaN becomes null."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _clean(dataclasses.asdict(value))
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return None if not math.isfinite(value) else float(value)
    return value
