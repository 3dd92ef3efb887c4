"""fitted.toml: a case file with the fitted values (core units N, mm, MPa)."""

from __future__ import annotations

import dataclasses

from ..errors import InputError
from ..problem import Problem
from ..toml_text import toml_value


def _quantity(value: float, unit: str) -> str | float:
    return f"{value!r} {unit}" if unit else value


def case_text(problem: Problem, model_name: str, options, base: dict | None = None) -> str:
    """A case file (TOML) for `problem` solved by `model_name` with `options`; `base` is the mapping of the
    original case file, whose keys this writer cannot express (initial_angle, a distributed load) are kept."""
    beam, loads = problem.beam, problem.loads
    base = base or {}
    beam_t = {"length": _quantity(beam.length, "mm"), "width": _quantity(beam.width, "mm"),
              "height": _quantity(beam.height, "mm"), "layers": beam.layers,
              "youngs_modulus": _quantity(beam.youngs_modulus, "MPa"), "friction": beam.friction}
    if beam.arc_radius is not None:
        beam_t["arc_radius"] = _quantity(beam.arc_radius, "mm")
    if "initial_angle" in base.get("beam", {}):
        beam_t["initial_angle"] = base["beam"]["initial_angle"]
    load_t = {"pressure": _quantity(problem.pressure, "MPa")}
    if loads.tip_force != (0.0, 0.0):
        load_t["tip_force"] = [_quantity(loads.tip_force[0], "N"), _quantity(loads.tip_force[1], "N")]
    if loads.force:
        load_t["force"] = _quantity(loads.force, "N")
    if loads.points:
        load_t["point_forces"] = [{"at": _quantity(p.at, "mm"), "force": [_quantity(v, "N") for v in p.force]}
                                  for p in loads.points]
    if loads.tip_moment:
        load_t["tip_moment"] = _quantity(loads.tip_moment, "N*mm")
    if loads.has_distributed:
        if callable(loads.distributed):
            raise InputError("load.distributed", "is a function and cannot be written to a case file")
        load_t["distributed"] = [_quantity(v, "N/mm") for v in loads.distributed]
    load_t["path"] = list(problem.path)
    solver_t = {"model": model_name}
    for f in dataclasses.fields(options):
        value = getattr(options, f.name)
        if value is not None and value != f.default:
            solver_t[f.name] = value
    tables = {"beam": beam_t, "load": load_t, "solver": solver_t}
    support = problem.support
    if not support.cantilevered:
        support_t = {"type": support.type}
        for key in ("span", "load_span"):
            if getattr(support, key, None) is not None:
                support_t[key] = _quantity(getattr(support, key), "mm")
        if support.load_transfer != "shared":
            support_t["load_transfer"] = support.load_transfer
        tables = {"beam": beam_t, "support": support_t, "load": load_t, "solver": solver_t}
    if problem.stations:
        tables["output"] = {"stations": [_quantity(s, "mm") for s in problem.stations],
                            "load_factors": list(problem.profile_load_factors)}
    lines = ["# written by layerjam fit: the case with the fitted values (core units N, mm, MPa)"]
    for name, table in tables.items():
        lines.append(f"[{name}]")
        lines.extend(f"{k} = {toml_value(v)}" for k, v in table.items())
        lines.append("")
    return "\n".join(lines)


