"""TOML case files -> Problem, model, options and output request. Every error names the key and the fix.

Quantities are strings with units ("40 mm", "60 kPa") or bare numbers in the core units (mm, N, MPa).
See docs/case-files.md for every key.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import models
from .errors import InputError, shown
from .options import suggest
from .planner import Plan, plan
from .problem import SUPPORTS, Beam, Loads, PointLoad, Problem, finite_real
from .units import to_core

BEAM_KEYS = ("length", "width", "height", "layers", "youngs_modulus", "friction", "arc_radius", "initial_angle",
             "strength")
LOAD_KEYS = ("pressure", "tip_force", "distributed", "tip_moment", "point_forces", "force", "path")
SUPPORT_KEYS = ("type", "span", "load_span", "load_transfer")
OUTPUT_KEYS = ("stations", "load_factors", "figures")
SECTIONS = {"beam": BEAM_KEYS, "support": SUPPORT_KEYS, "load": LOAD_KEYS, "solver": None, "output": OUTPUT_KEYS}
REQUIRED_BEAM = ("length", "width", "height", "layers", "youngs_modulus", "friction")


@dataclass(frozen=True)
class Output:
    """What to write besides curve, fields and summary: figures (PNG) or not."""

    figures: bool = True


@dataclass(frozen=True)
class Case:
    """A parsed case file: the problem, its plan (layerjam.planner: the model, its options with every automatic
    choice resolved, the label and why), the output request and the [solver] keys the file sets (besides model)."""

    problem: Problem
    plan: Plan
    output: Output = field(default_factory=Output)
    source: str = ""
    solver_keys: tuple[str, ...] = ()
    solver: dict = field(default_factory=dict)  # the [solver] table as written, without model

    @property
    def model(self) -> models.Model:
        """The registered model the plan chose."""
        return models.get(self.plan.model)

    @property
    def options(self) -> Any:
        """The chosen model's options, resolved."""
        return self.plan.options


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("case file", f"{str(path)!r} does not exist; give the path of a .toml case file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("case file", f"{str(path)!r} cannot be read as UTF-8 text ({type(exc).__name__})") from None
    return parse_case(text, source=str(path))


def parse_case(text: str, source: str = "<string>") -> Case:
    """Parse the text of a TOML case file."""
    if not isinstance(text, str):
        raise InputError("case file", f"must be TOML text, got {shown(text)}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("case file", f"is not valid TOML: {exc}") from None
    except RecursionError:
        raise InputError("case file", "nests arrays or tables too deeply to be a case file") from None
    return case_from_mapping(data, source)


def case_from_mapping(data: dict[str, Any], source: str = "<mapping>") -> Case:
    """Build a Case from the mapping of a case file's tables."""
    if not isinstance(data, dict):
        raise InputError("case file", f"must be a mapping of tables such as {{'beam': {{...}}}}, got {shown(data)}")
    for table, value in data.items():
        if table not in SECTIONS:
            raise InputError(table, f"is not a table of a case file (tables: beam, support, load, solver, output)"
                             f"{suggest(table, SECTIONS)}")
        if not isinstance(value, dict):
            raise InputError(table, f"must be a table such as [{table}], got {shown(value)}")
    for table in ("beam", "load"):
        if table not in data:
            raise InputError(f"[{table}]", "is missing; every case file needs the tables [beam] and [load]")
    beam = _beam(_known(data["beam"], "beam", BEAM_KEYS))
    load = _known(data["load"], "load", LOAD_KEYS)
    output = _known(data.get("output", {}), "output", OUTPUT_KEYS)
    name, solver = _solver(dict(data.get("solver", {})))
    problem = Problem(
        beam=beam,
        pressure=_required(load, "pressure", "load", lambda v: to_core(v, "pressure", "load.pressure")),
        loads=Loads(
            tip_force=_vector(load.get("tip_force", [0, 0]), "force", "load.tip_force"),
            distributed=_vector(load.get("distributed", [0, 0]), "force_per_length", "load.distributed"),
            tip_moment=to_core(load.get("tip_moment", 0.0), "moment", "load.tip_moment"),
            points=_point_forces(load.get("point_forces", [])),
            force=to_core(load.get("force", 0.0), "force", "load.force"),
        ),
        support=_support(_known(data.get("support", {}), "support", SUPPORT_KEYS)),
        path=tuple(_numbers(load.get("path", [0, 1]), "load.path")),
        stations=tuple(to_core(v, "length", f"output.stations[{i}]")
                       for i, v in enumerate(_list(output.get("stations", []), "output.stations"))),
        profile_load_factors=tuple(_numbers(output.get("load_factors", []), "output.load_factors")),
    )
    _nonempty(output, "stations")
    _nonempty(output, "load_factors")
    if "stations" in output and "load_factors" not in output:
        raise InputError("output.load_factors", "is missing; give the load factors at which to record the "
                         "profiles at output.stations, such as [0.5, 1.0]")
    figures = output.get("figures", True)
    if not isinstance(figures, bool):
        raise InputError("output.figures", f"must be true or false, got {shown(figures)}")
    return Case(problem=problem, plan=plan(problem, name, solver), output=Output(figures=figures), source=source,
                solver_keys=tuple(solver), solver=solver)


def _known(table: dict, name: str, keys) -> dict:
    for key in table:
        if key not in keys:
            raise InputError(f"{name}.{key}", f"is not a key of [{name}] (keys: {', '.join(keys)})"
                             f"{suggest(key, keys)}")
    return table


def _required(table: dict, key: str, name: str, convert):
    if key not in table:
        raise InputError(f"{name}.{key}", "is missing; it is required")
    return convert(table[key])


def _beam(table: dict) -> Beam:
    for key in REQUIRED_BEAM:
        if key not in table:
            raise InputError(f"beam.{key}", "is missing; it is required")
    lengths = {k: to_core(table[k], "length", f"beam.{k}") for k in ("length", "width", "height")}
    arc, strength = table.get("arc_radius"), table.get("strength")
    return Beam(
        **lengths, layers=table["layers"],
        youngs_modulus=to_core(table["youngs_modulus"], "pressure", "beam.youngs_modulus"),
        friction=table["friction"], arc_radius=None if arc is None else to_core(arc, "length", "beam.arc_radius"),
        initial_angle=_initial_angle(table.get("initial_angle"), lengths["length"]),
        strength=None if strength is None else to_core(strength, "pressure", "beam.strength"),
    )


def _support(table: dict):
    """[support] -> a Support (the cantilever when the table is absent)."""
    kind = table.get("type", "cantilever")
    if not isinstance(kind, str) or kind not in SUPPORTS:
        raise InputError("support.type", f"must be one of {', '.join(map(repr, SUPPORTS))}, got {shown(kind)}"
                         f"{suggest(kind, SUPPORTS)}")
    cls = SUPPORTS[kind]
    values = {}
    for key in ("span", "load_span"):
        if key in table:
            if key not in cls.__dataclass_fields__:
                raise InputError(f"support.{key}", f"does not apply to support.type = '{kind}'; remove it")
            values[key] = to_core(table[key], "length", f"support.{key}")
    if "load_transfer" in table:
        values["load_transfer"] = table["load_transfer"]
    return cls(**values)


def _point_forces(value) -> tuple[PointLoad, ...]:
    """[{ at = "30 mm", force = ["0 N", "-2 N"] }, ...] -> point loads."""
    out = []
    for i, item in enumerate(_list(value, "load.point_forces")):
        key = f"load.point_forces[{i}]"
        if not isinstance(item, dict):
            raise InputError(key, f"must be a table {{ at = \"30 mm\", force = [\"0 N\", \"-2 N\"] }}, got "
                             f"{shown(item)}")
        _known(item, key, ("at", "force"))
        for name in ("at", "force"):
            if name not in item:
                raise InputError(f"{key}.{name}", "is missing; give both at and force")
        out.append(PointLoad(to_core(item["at"], "length", f"{key}.at"),
                             _vector(item["force"], "force", f"{key}.force")))
    return tuple(out)


def _initial_angle(spec, length: float):
    """{s = [...], angle = [...]} -> θ0(s) by linear interpolation (angles with units such as "10 deg")."""
    if spec is None:
        return None
    key = "beam.initial_angle"
    if not isinstance(spec, dict):
        raise InputError(key, f"must be a table {{ s = [\"0 mm\", ...], angle = [\"0 deg\", ...] }}, got {shown(spec)}")
    _known(spec, key, ("s", "angle"))
    for name in ("s", "angle"):
        if name not in spec:
            raise InputError(f"{key}.{name}", "is missing; give both s = [\"0 mm\", ...] and angle = [\"0 deg\", ...]")
    s = [to_core(v, "length", f"{key}.s[{i}]") for i, v in enumerate(_list(spec["s"], f"{key}.s"))]
    angle = [to_core(v, "angle", f"{key}.angle[{i}]") for i, v in enumerate(_list(spec["angle"], f"{key}.angle"))]
    if len(s) < 2 or len(s) != len(angle):
        raise InputError(key, f"needs two or more points and as many angles as positions, got {len(s)} and "
                         f"{len(angle)}")
    if np.any(np.diff(s) <= 0) or s[0] > 0 or s[-1] < length:
        raise InputError(f"{key}.s", f"must increase strictly and cover 0 … {length:g} mm, got {s}")
    s_points, angles = np.array(s), np.array(angle)
    return lambda x: np.interp(x, s_points, angles)


def _list(value, key: str) -> list:
    if not isinstance(value, list):
        raise InputError(key, f"must be a list such as [1, 2], got {shown(value)}")
    return value


def _nonempty(table: dict, key: str) -> None:
    if key in table and not table[key]:
        raise InputError(f"output.{key}", "must not be an empty list; leave the key out instead")


def _numbers(value, key: str) -> list[float]:
    items = _list(value, key)
    out = []
    for i, v in enumerate(items):
        number = finite_real(v)
        if number is None:
            raise InputError(f"{key}[{i}]", f"must be a finite number, got {shown(v)}")
        out.append(number)
    return out


def _vector(value, dimension: str, key: str) -> tuple[float, float]:
    items = _list(value, key)
    if len(items) != 2:
        raise InputError(key, f"must have two components [x, y], got {shown(value)}")
    return tuple(to_core(v, dimension, f"{key}[{i}]") for i, v in enumerate(items))


def _solver(table: dict) -> tuple[str, dict]:
    """[solver] -> (model name or 'auto', the other keys); every key must be an option of that model (of some
    model for 'auto')."""
    name = table.pop("model", "auto")
    if not isinstance(name, str):
        raise InputError("solver.model", f"must be a model name such as \"auto\" or \"layers\", got {shown(name)}")
    if name == "auto":
        known = set().union(*(_own(n) for n in models.names()))
        for key in table:
            if key not in known:
                raise InputError(f"solver.{key}", f"is not an option of any model{suggest(key, sorted(known))}")
        return name, table
    own = _own(name)
    for key in table:
        if key not in own:
            owner = models.owner_of(key)
            if owner:
                raise InputError(f"solver.{key}", f"is an option of model '{owner}', not of '{name}'; remove it or "
                                 f"set solver.model = \"{owner}\"")
            raise InputError(f"solver.{key}", f"is not an option of model '{name}'{suggest(key, own)}")
    return name, table


def _own(name: str) -> set[str]:
    return set(models.get(name).options_type.__dataclass_fields__)
