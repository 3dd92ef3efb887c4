"""Model options as frozen dataclasses whose fields carry their own documentation and limits.

`option(...)` declares a field; `parse_options(cls, mapping, section)` builds the dataclass from a case-file
mapping (quantities with units accepted where the field has a dimension) and names the key on any error.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import numbers
from collections.abc import Hashable
from typing import Any

from .errors import InputError, shown
from .units import to_core


def option(default: Any, doc: str, *, choices: tuple | None = None, low: float | None = None,
           high: float | None = None, integer: bool = False, dimension: str | None = None,
           low_open: bool = False, kind: type | None = None):
    """A documented option: allowed `choices`, or numeric range [low, high] (open at low if `low_open`),
    `integer` values, a physical `dimension` (values then accept units), or a plain `kind` such as bool."""
    meta = dict(doc=doc, choices=choices, low=low, high=high, integer=integer, dimension=dimension,
                low_open=low_open, kind=kind)
    return dataclasses.field(default=default, metadata=meta)


def check_options(obj, section: str = "solver") -> None:
    """Validate every field of an options dataclass in place (call from __post_init__)."""
    for f in dataclasses.fields(obj):
        value = _check(f, getattr(obj, f.name), f"{section}.{f.name}")
        object.__setattr__(obj, f.name, value)


def _check(f: dataclasses.Field, value: Any, key: str) -> Any:
    m = f.metadata
    if m.get("choices") is not None:
        if not isinstance(value, Hashable) or value not in m["choices"]:
            allowed = ", ".join(repr(c) for c in m["choices"])
            raise InputError(key, f"must be one of {allowed}, got {shown(value)}")
        return value
    if m.get("kind") is bool:
        if not isinstance(value, bool):
            raise InputError(key, f"must be true or false, got {shown(value)}")
        return value
    if m.get("dimension") and isinstance(value, str):
        value = to_core(value, m["dimension"], key)
    if m.get("integer"):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise InputError(key, f"must be an integer{_range(m)}, got {shown(value)}")
        value = int(value)
    elif isinstance(value, bool) or not isinstance(value, numbers.Real) or not _finite(value):
        raise InputError(key, f"must be a finite number{_range(m)}, got {shown(value)}")
    low, high = m.get("low"), m.get("high")
    if low is not None and (value < low or (m.get("low_open") and value == low)):
        raise InputError(key, f"must be{_range(m)}, got {shown(value)}")
    if high is not None and value > high:
        raise InputError(key, f"must be{_range(m)}, got {shown(value)}")
    return value if m.get("integer") else float(value)


def _finite(value) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        return False


def _range(m) -> str:
    low, high = m.get("low"), m.get("high")
    gt = ">" if m.get("low_open") else "≥"
    if low is not None and high is not None:
        return f" {gt} {low:g} and ≤ {high:g}"
    if low is not None:
        return f" {gt} {low:g}"
    if high is not None:
        return f" ≤ {high:g}"
    return ""


def option_names(cls) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]


def parse_options(cls, mapping: dict[str, Any], section: str = "solver"):
    """Build options dataclass `cls` from `mapping`; unknown keys are errors with the closest key."""
    names = option_names(cls)
    if not isinstance(mapping, dict):
        raise InputError(section, f"must be a table of options, got {shown(mapping)}")
    for key in mapping:
        if key not in names:
            raise InputError(f"{section}.{key}", f"is not an option of this model{suggest(key, names)}")
    return cls(**mapping)


def suggest(key, names) -> str:
    """'; did you mean 'x'?' for the name closest to `key`, or ''."""
    close = difflib.get_close_matches(str(key), [str(n) for n in names], n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def describe(cls) -> list[tuple[str, Any, str]]:
    """(name, default, doc) of every option, for documentation and `layerjam options`."""
    return [(f.name, f.default, f.metadata.get("doc", "")) for f in dataclasses.fields(cls)]
