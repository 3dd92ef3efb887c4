"""Numeric case keys that fits and sweeps change, with their units, and a Problem with new values for them.

Values are in the core units (mm, MPa, N). `tip_force` is the magnitude of the case's tip force along its own
direction (N); `layers` is an integer and can be swept but not fitted.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import InputError
from ..options import suggest
from ..problem import Problem

#: key -> (case-file table, dimension for layerjam.units, unit label, column suffix)
KEYS = {
    "length": ("beam", "length", "mm", "_mm"),
    "width": ("beam", "length", "mm", "_mm"),
    "height": ("beam", "length", "mm", "_mm"),
    "layers": ("beam", None, "", ""),
    "youngs_modulus": ("beam", "pressure", "MPa", "_MPa"),
    "friction": ("beam", None, "", ""),
    "arc_radius": ("beam", "length", "mm", "_mm"),
    "pressure": ("load", "pressure", "MPa", "_MPa"),
    "tip_force": ("load", "force", "N", "_N"),
    "tip_moment": ("load", "moment", "N*mm", "_Nmm"),
}


def check_key(key: str, where: str, fitting: bool = False) -> str:
    """`key` if it can be varied (or fitted), else a one-line InputError."""
    keys = [k for k in KEYS if not (fitting and k in ("layers", "tip_force", "tip_moment"))]
    if key == "layers" and fitting:
        raise InputError(where, "cannot fit beam.layers, an integer; fit once per layer count or sweep it")
    if key not in keys:
        raise InputError(where, f"{key!r} is not a numeric case key that can be "
                         f"{'fitted' if fitting else 'varied'} (keys: {', '.join(keys)}){suggest(key, keys)}")
    return key


def column(key: str) -> str:
    """Column name of a varied key in a designs table: 'pressure' -> 'pressure_MPa'."""
    return key + KEYS[key][3]


def value_of(problem: Problem, key: str) -> float:
    """The current value of `key` in `problem`, core units."""
    table = KEYS[key][0]
    if key == "pressure":
        return problem.pressure
    if key == "tip_force":
        return problem.loads.tip_force_magnitude
    if key == "tip_moment":
        return problem.loads.tip_moment
    value = getattr(problem.beam, key)
    if value is None:
        raise InputError(f"{table}.{key}", "is not set in the case; give it a value in the case file first")
    return value


def apply(problem: Problem, values: dict) -> Problem:
    """`problem` with the keys of `values` set (core units); the Problem validates them (InputError)."""
    beam_values = {k: v for k, v in values.items() if KEYS[k][0] == "beam"}
    if "layers" in beam_values:
        layers = beam_values["layers"]
        if isinstance(layers, float | np.floating) and not float(layers).is_integer():
            raise InputError("beam.layers", f"must be an integer ≥ 2, got {layers!r}")
        beam_values["layers"] = int(layers)
    for key in beam_values:
        beam_values[key] = float(beam_values[key]) if key != "layers" else beam_values[key]
    beam = dataclasses.replace(problem.beam, **beam_values) if beam_values else problem.beam
    loads = problem.loads
    if "tip_force" in values or "tip_moment" in values:
        force = loads.tip_force
        if "tip_force" in values:
            magnitude, old = float(values["tip_force"]), loads.tip_force_magnitude
            if old == 0:
                raise InputError("load.tip_force", "is zero in the case, so it has no direction to scale; give "
                                 "the case a tip force such as [\"0 N\", \"-1 N\"]")
            force = (force[0] * magnitude / old, force[1] * magnitude / old)
        loads = dataclasses.replace(loads, tip_force=force,
                                    tip_moment=float(values.get("tip_moment", loads.tip_moment)))
    pressure = float(values.get("pressure", problem.pressure))
    if not math.isfinite(pressure):
        raise InputError("load.pressure", f"must be finite, got {pressure!r}")
    return dataclasses.replace(problem, beam=beam, loads=loads, pressure=pressure)
