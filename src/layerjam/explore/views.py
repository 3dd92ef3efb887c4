"""What the page shows of solved results, JSON-ready: the numbers under their summary.json keys, the curve with
its slip onsets and bounds, the slip-state map, the deformed shapes with the supports, the τ profiles, the
notes `layerjam run` prints, the one-parameter sweeps and the check against the layer-wise model.

Every number is read from the Result and the library's own functions; none is computed here. Units: N, mm, MPa.
"""

from __future__ import annotations

import math

import numpy as np

from ..compare import advice, deflection_table, trusted
from ..export import summary
from ..levels import applied_load, default_levels, shape_steps
from ..result import Result
from ..states import STATE_NAMES
from ..verdict import peak_stress


def clean(value):
    """numpy scalars and arrays to lists and floats; NaN and infinities to None (JSON has neither)."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [clean(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "iub" or (value.dtype.kind == "f" and np.isfinite(value).all()):
            return value.tolist()
        return clean(value.tolist())
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def numbers(result: Result) -> list[dict]:
    """The key numbers, each under its summary.json key (top-level keys the summary lacks fall back to the
    metrics of `layerjam sweep`, whose designs.csv uses the same names)."""
    from ..design.metrics import result_row

    s = summary(result)
    row = result_row(result, result.problem, None, math.nan)
    strength = result.problem.beam.strength
    rows = [
        ("first_slip_N", "first slip", s.get("first_slip_N"), "N"),
        ("full_slip_N", "full slip", s.get("full_slip_N", row["full_slip_N"]), "N"),
        ("initial_stiffness_N_per_mm", "initial stiffness", s.get("initial_stiffness_N_per_mm"), "N/mm"),
        ("stiffness_range", "jammed / unjammed", s.get("stiffness_range", row["stiffness_range"]), "×"),
        ("deflection_mm", "deflection at the load", s.get("deflection_mm", row["deflection_mm"]), "mm"),
        ("peak_stress_MPa", "peak stress", peak_stress(result), "MPa"),
        ("strength_MPa", "strength", strength, "MPa"),
        ("q_slip_N", "Q_slip (Eq. 5)", s.get("q_slip_N"), "N"),
        ("q_max_N", "Q_max (Eq. 6)", s.get("q_max_N"), "N"),
    ]
    return [{"key": k, "label": label, "value": clean(v), "unit": unit} for k, label, v, unit in rows
            if k != "strength_MPa" or v is not None]


def notes(result: Result) -> dict:
    """The model chosen (summary.json's label and plan), the trust verdict and every note `layerjam run` prints
    (problem caveats, result flags, the advice on a better model)."""
    s = summary(result)
    regime = result.regime
    hint = advice(result)
    return clean({"model": s.get("label", result.label or result.model), "plan": s.get("plan"), "regime": regime,
                  "trusted": s.get("trusted", trusted(result, regime) if regime else None),
                  "notes": list(result.problem.caveats) + list(result.flags) + ([hint] if hint else []),
                  "partial": bool(result.info.get("partial")), "run_time_s": result.info.get("run_time_s")})


def curve(result: Result) -> dict:
    """Load (N) against the deflection at the load point (mm) at the solved steps, with the first-slip and
    full-slip onsets (`plot.onsets`)."""
    from ..plot import onsets

    name, magnitude, unit = applied_load(result.problem)
    load = result.load_factor * magnitude
    out = {"name": result.label or result.model, "deflection": result.deflection, "load": load,
           "axis": f"{name} ({unit})"}
    for key, point in zip(("first_slip", "full_slip"), onsets(result), strict=True):
        out[key] = point
    return clean(out)


def bounds(result: Result) -> dict:
    """The jammed and unjammed stiffness (N/mm) of the classic model's result."""
    return clean({k: result.extras[f"{k}_stiffness_N_per_mm"] for k in ("jammed", "unjammed")})


def states(result: Result) -> dict | None:
    """The slip-state map: state (0 full jamming, 1 half slipping, 2 full slipping) over s (mm) and the load
    (monotonic paths) or the solved step."""
    field = result.fields.get("state")
    if field is None:
        return None

    monotonic = result.problem.is_monotonic
    name, magnitude, unit = applied_load(result.problem)
    rows = result.load_factor * magnitude if monotonic else np.arange(result.steps)
    return clean({"s": result.s, "rows": rows, "state": np.asarray(field)[:, :len(result.s)],
                  "axis": f"{name} ({unit})" if monotonic else "solved step", "names": list(STATE_NAMES.values())})


def shapes(result: Result) -> dict | None:
    """Deformed centre lines (mm) at the round loads `plot_shapes` draws, the supports and the load points on
    the unloaded line."""
    if "x" not in result.fields:
        return None

    _, magnitude, unit = applied_load(result.problem)
    load = np.abs(result.load_factor) * magnitude
    steps = shape_steps(result)
    x, y = result.fields["x"], result.fields["y"]
    problem = result.problem
    clamp = problem.support.type in ("cantilever", "clamped")

    def at(s):
        return [float(np.interp(s, result.s, x[0])), float(np.interp(s, result.s, y[0]))]

    return clean({
        "lines": [{"label": f"{load[k]:.3g} {unit}", "x": x[k], "y": y[k]} for k in steps],
        "supports": [{"at": at(s), "kind": "clamp" if clamp else "roller"} for s in problem.support.ends(problem.beam)],
        "loads": [at(p.at) for p in problem.point_loads], "height": problem.beam.height})


def profiles(result: Result) -> list[dict]:
    """τ (MPa) through the height y (mm) at each recorded station and load."""

    _, magnitude, unit = applied_load(result.problem)
    return clean([{"s": p.s, "label": f"{p.load_factor * magnitude:.3g} {unit}", "y": p.y, "tau": p.tau}
                  for p in result.profiles])


def check(result: Result, reference: Result) -> dict:
    """The layer-wise model against the page's result: the deflection table of `layerjam compare` at the
    requested (or default) load factors, both curves and both key numbers."""
    levels = result.problem.profile_load_factors or tuple(default_levels(result.problem))
    rows = deflection_table([result, reference], levels, reference)
    mine, theirs = result.label, reference.label  # the table's columns (compare.deflection_table)
    return clean({"model": theirs, "curve": curve(reference), "numbers": numbers(reference),
                  "rows": [{"load": r["load"], "regime": r["regime"], "deflection": r[mine], "reference": r[theirs],
                            "relative": r[f"{mine} rel"]} for r in rows]})


def sweep_point(result: Result) -> dict:
    """One point of a one-parameter sweep: initial stiffness (N/mm) and first slip (N)."""
    s = summary(result)
    return clean({"initial_stiffness_N_per_mm": s.get("initial_stiffness_N_per_mm"),
                  "first_slip_N": s.get("first_slip_N")})
