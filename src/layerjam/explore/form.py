"""The page's form: one input per case-file key (its `name` is the key), read back as a case-file mapping, and
a mapping written as the fields of the form or as the text of a case file (TOML).

A field's text is read as the case file reads a value: a TOML value where it is one (`10`, `0.5`, `[0, 1, 0]`,
`{ at = "30 mm", force = ["0 N", "-2 N"] }`), otherwise the text itself, such as `60 kPa` or `paper`.
"""

from __future__ import annotations

import re
import tomllib

from ..toml_text import toml_value

#: tables in the order a case file lists them
TABLES = ("beam", "support", "load", "solver", "output")
#: keys whose value is a list: a field may leave out the brackets ("0, 1, 0, -1")
LISTS = ("load.path", "load.point_forces", "output.stations", "output.load_factors")
#: keys with two components [x, y], one field each (`load.tip_force[1]`)
VECTORS = ("load.tip_force", "load.distributed")
_COMPONENT = re.compile(r"^(?P<key>[\w.]+)\[(?P<i>[01])\]$")


def _field(name, label, unit="", slider=None, choices=None, hint=""):
    return {"name": name, "label": label, "unit": unit, "slider": slider, "choices": choices, "hint": hint}


#: the form, section by section; `slider` = [low, high, step] in `unit`
SCHEMA = [
    ("Beam", [
        _field("beam.length", "length L", "mm", [10, 300, 1]),
        _field("beam.width", "width b", "mm", [2, 100, 1]),
        _field("beam.height", "height h (the stack)", "mm", [0.5, 20, 0.1]),
        _field("beam.layers", "layers n", "", [2, 60, 1]),
        _field("beam.youngs_modulus", "Young's modulus E", "MPa", [10, 5000, 5]),
        _field("beam.friction", "friction μ", "", [0, 1.5, 0.01]),
        _field("beam.strength", "strength", "MPa", hint="optional: results note a stress above it"),
        _field("beam.arc_radius", "initial arc radius", "mm", hint="optional: a curved beam"),
    ]),
    ("Load", [
        _field("load.pressure", "vacuum pressure p", "kPa", [0, 101, 1], hint="a bare number is MPa: write 60 kPa"),
        _field("load.tip_force[1]", "tip force y", "N", [-20, 20, 0.1]),
        _field("load.tip_force[0]", "tip force x", "N"),
        _field("load.force", "machine force (3/4-point)", "N", [-50, 50, 0.5]),
        _field("load.tip_moment", "tip moment", "N*mm"),
        _field("load.distributed[1]", "distributed load y", "N/mm"),
        _field("load.distributed[0]", "distributed load x", "N/mm"),
        _field("load.point_forces", "point forces", "", hint='[{ at = "30 mm", force = ["0 N", "-2 N"] }]'),
        _field("load.path", "load path (load factors)", "", hint="0, 1, 0, -1, 0, 1 for a cycle"),
    ]),
    ("Support", [
        _field("support.type", "type", choices=["cantilever", "three_point", "four_point", "simply_supported",
                                                 "clamped"]),
        _field("support.span", "span", "mm", hint="between the supports; default: the length"),
        _field("support.load_span", "load span (4-point)", "mm"),
        _field("support.load_transfer", "load transfer", choices=["", "shared", "surface"]),
    ]),
    ("Solver", [
        _field("solver.model", "model", choices=["auto", "cljm", "layers", "calculix", "classic", "sequential"]),
        _field("solver.geometry", "geometry", choices=["", "auto", "small", "large"]),
        _field("solver.contact_pressure", "contact pressure", choices=["", "vacuum", "curvature"]),
    ]),
    ("Output", [
        _field("output.stations", "τ stations", "mm", hint='"1 mm", "10 mm"'),
        _field("output.load_factors", "profile load factors", "", hint="0.5, 1.0"),
    ]),
]


def value_of(text: str, name: str = ""):
    """A field's text as a case-file value: a TOML value where it is one, else the text (a quantity, a word)."""
    text = text.strip()
    if name in LISTS and not text.startswith("["):
        text = f"[{text}]"
    if "\n" not in text:
        try:
            return tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            pass
    return text


def mapping_of(fields: dict[str, str]) -> dict:
    """The case-file mapping of the form's fields {name: text}; empty fields are keys left out, a vector's
    empty component is 0."""
    mapping: dict = {}
    vectors: dict = {}
    for name, text in fields.items():
        if not isinstance(text, str) or not text.strip():
            continue
        component = _COMPONENT.match(name)
        if component:
            vectors.setdefault(component["key"], [0, 0])[int(component["i"])] = value_of(text)
            continue
        _put(mapping, name, value_of(text, name))
    for name, vector in vectors.items():
        _put(mapping, name, vector)
    return {t: mapping[t] for t in (*TABLES, *mapping) if t in mapping}


def _put(mapping: dict, name: str, value) -> None:
    table, dot, key = name.partition(".")
    if dot:
        mapping.setdefault(table, {})[key] = value
    else:
        mapping[table] = value


def fields_of(mapping: dict) -> dict[str, str]:
    """The form's fields {name: text} of a case-file mapping (keys without a field of their own included)."""
    fields = {}
    for table, values in mapping.items():
        if not isinstance(values, dict):
            fields[table] = toml_value(values)
            continue
        for key, value in values.items():
            name = f"{table}.{key}"
            if name in VECTORS and isinstance(value, list) and len(value) == 2:
                for i, v in enumerate(value):
                    fields[f"{name}[{i}]"] = text_of(v)
            else:
                fields[name] = text_of(value)
    return fields


def text_of(value) -> str:
    """A value as a field shows it: a string as it is, anything else as TOML."""
    return value if isinstance(value, str) else toml_value(value)


def toml_text(mapping: dict) -> str:
    """A case file (TOML) of a mapping of tables."""
    lines = ["# written by layerjam explore: the case on screen (layerjam run FILE --out DIR gives its numbers)"]
    lines.extend(f"{k} = {toml_value(v)}" for k, v in mapping.items() if not isinstance(v, dict))
    for table, values in mapping.items():
        if not isinstance(values, dict):
            continue
        lines.append(f"\n[{table}]")
        lines.extend(f"{key} = {toml_value(value)}" for key, value in values.items())
    return "\n".join(lines) + "\n"
