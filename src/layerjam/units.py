"""Quantities with units at the edge: "60 kPa", "40 mm" -> floats in the core units N, mm, MPa.

pint is imported lazily so that the core stays importable with numpy and scipy alone.
"""

from __future__ import annotations

import math
from functools import cache

from .errors import InputError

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
}


@cache
def _registry():
    import pint

    return pint.UnitRegistry()


def to_core(value, dimension: str, field: str) -> float:
    """Convert `value` (a number in core units or a string with units) to a float in core units.

    A bare number is taken in the core unit of `dimension` (mm, N, MPa, ...).
    """
    unit = CORE_UNITS[dimension]
    if isinstance(value, bool):
        raise InputError(field, f"must be a quantity in {unit} such as \"5 {unit}\", got {value!r}")
    if isinstance(value, int | float):
        number = float(value)
    elif isinstance(value, str):
        number = _parse(value, unit, dimension, field)
    else:
        raise InputError(field, f"must be a quantity such as \"5 {unit}\" or a number in {unit}, got {value!r}")
    if not math.isfinite(number):
        raise InputError(field, f"must be finite, got {value!r}")
    return number


def _parse(text: str, unit: str, dimension: str, field: str) -> float:
    import pint

    ureg = _registry()
    example = f"must be a quantity such as \"5 {unit}\", got {text!r}"
    try:  # pint's parser raises assorted exception types on garbage text
        quantity = ureg.Quantity(text.strip())
    except Exception:
        raise InputError(field, example) from None
    if quantity.dimensionless and quantity.units == ureg.dimensionless:
        return float(quantity.magnitude)
    try:
        return float(quantity.to(unit).magnitude)
    except pint.errors.DimensionalityError:
        kind = dimension.replace("_", " ")
        raise InputError(field, f"must be a {kind} such as \"5 {unit}\", got {text!r}") from None
    except Exception:
        raise InputError(field, example) from None
