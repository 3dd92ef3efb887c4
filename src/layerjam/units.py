"""Quantities with units at the edge: "60 kPa", "40 mm" -> floats in the core units N, mm, MPa.

A quantity is a number followed by a unit expression ("0.3 GPa", "3 N/mm**3", "10 deg"); a bare number, or a
string holding only a number, is taken in the core unit. The text is checked against that grammar before pint
sees it, so that no input can make pint evaluate arbitrary arithmetic. pint is imported lazily so that the
core stays importable with numpy and scipy alone.
"""

from __future__ import annotations

import math
import numbers
import re
from functools import cache

from .errors import InputError, shown

#: core unit of each physical dimension used in inputs
CORE_UNITS = {
    "length": "mm",
    "force": "N",
    "pressure": "MPa",
    "force_per_length": "N/mm",
    "moment": "N*mm",
    "stiffness_per_area": "N/mm**3",
    "angle": "rad",
    "time": "s",
    "density": "kg/m**3",  # only for the mass per unit area of design sweeps (not a core unit)
}

#: pint's names of the units accepted for angles (pint counts angles as dimensionless, like "%")
ANGLE_UNITS = {"radian", "degree", "arcminute", "arcsecond", "turn", "milliradian", "microradian", "gradian"}

_NUMBER = r"[+-]?(?:(?:\d[\d_]*(?:\.[\d_]*)?|\.\d[\d_]*)(?:[eE][+-]?\d+)?|inf|infinity|nan)"
_FACTOR = r"(?:[^\W\d]\w*|%|°)(?:\s*(?:\*\*|\^)\s*[+-]?\d{1,2})?"
_QUANTITY = re.compile(rf"\s*(?P<number>{_NUMBER})\s*(?P<unit>(?:{_FACTOR})(?:\s*[*/·]?\s*{_FACTOR})*)?\s*",
                       re.IGNORECASE)
_MAX_TEXT = 100


@cache
def _registry():
    import pint

    return pint.UnitRegistry()


@cache
def _factor(text: str, dimension: str) -> float | None:
    """Factor from the unit expression `text` (that matched the grammar) to the core unit of `dimension`;
    0 if pint does not know the unit, None if it is not of that dimension."""
    ureg = _registry()
    try:  # pint raises assorted exception types on unknown names
        units = ureg.parse_units(text.replace("·", "*"))
    except Exception:
        return 0.0
    if dimension == "angle" and str(units) not in ANGLE_UNITS:
        return None
    try:
        return float(ureg.Quantity(1.0, units).to(CORE_UNITS[dimension]).magnitude)
    except Exception:  # DimensionalityError, or offset units such as degC
        return None


def to_core(value, dimension: str, field: str) -> float:
    """Convert `value` (a number in core units or a string with units) to a float in core units.

    A bare number is taken in the core unit of `dimension` (mm, N, MPa, ...).
    """
    unit = CORE_UNITS[dimension]
    if isinstance(value, bool):
        raise InputError(field, f"must be a quantity in {unit} such as \"5 {unit}\", got {shown(value)}")
    if isinstance(value, numbers.Real):
        number = _float(value)
    elif isinstance(value, str):
        number = _parse(value, unit, dimension, field)
    else:
        raise InputError(field, f"must be a quantity such as \"5 {unit}\" or a number in {unit}, got {shown(value)}")
    if not math.isfinite(number):
        raise InputError(field, f"must be a finite quantity such as \"5 {unit}\", got {shown(value)}")
    return number


def _float(value) -> float:
    """float(value), or infinity for an integer too large for a float."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _parse(text: str, unit: str, dimension: str, field: str) -> float:
    example = f"must be a quantity such as \"5 {unit}\", got {shown(text)}"
    match = _QUANTITY.fullmatch(text) if len(text) <= _MAX_TEXT else None
    if match is None:
        raise InputError(field, example)
    try:
        number = float(match["number"])
    except ValueError:  # misplaced underscores such as "1__0"
        raise InputError(field, example) from None
    if match["unit"] is None:
        return number
    factor = _factor(match["unit"], dimension)
    if factor == 0:
        raise InputError(field, f"has an unknown unit in {shown(text)}; write it such as \"5 {unit}\"")
    if factor is None:
        kind = dimension.replace("_", " ")
        article = "an" if kind[0] in "aeiou" else "a"
        raise InputError(field, f"must be {article} {kind} such as \"5 {unit}\", got {shown(text)}")
    return number * factor
