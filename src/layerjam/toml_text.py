"""TOML text of case-file values (the standard library reads TOML but does not write it): one writer for the
fitted case of `layerjam fit` and the case file the explorer downloads."""

from __future__ import annotations

import json
import math

from .errors import LayerjamError


def toml_value(value) -> str:
    """`value` (bool, int, float, str, list or dict of these) as TOML text, arrays and tables inline."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("nan" if math.isnan(value) else
                                                         ("inf" if value > 0 else "-inf"))
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise LayerjamError(f"cannot write {value!r} to a case file")
