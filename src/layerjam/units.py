"""Quantities with units at the edge: "60 kPa", "40 mm" -> floats in the core units N, mm, MPa.

A quantity is a number followed by a unit expression ("0.3 GPa", "3 N/mm**3", "10 deg"); a bare number, or a
string holding only a number, is taken in the core unit. The text is checked against that grammar before pint
sees it, so that no input can make pint evaluate arbitrary arithmetic. pint is imported lazily so that the
core stays importable with numpy and scipy alone; the common units (`FAST_UNITS`: SI prefixes of m, g, s, N, Pa,
bar, and the angle units rad and deg) are converted without it, since building pint's registry takes seconds.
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
_TERM = re.compile(r"\s*(?P<op>[*/·])?\s*(?P<name>[^\W\d]\w*|%|°)(?:\s*(?:\*\*|\^)\s*(?P<power>[+-]?\d{1,2}))?")

_PREFIXES = {"n": 1e-9, "u": 1e-6, "µ": 1e-6, "m": 1e-3, "c": 1e-2, "d": 1e-1, "": 1.0, "h": 1e2, "k": 1e3,
             "M": 1e6, "G": 1e9}
#: SI factor and exponents of (kg, m, s) of the units that `FAST_UNITS` builds with every prefix
_BASE_UNITS = {"m": (1.0, (0, 1, 0)), "g": (1e-3, (1, 0, 0)), "s": (1.0, (0, 0, 1)), "N": (1.0, (1, 1, -2)),
               "Pa": (1.0, (1, -1, -2)), "bar": (1e5, (1, -1, -2))}
_NAMES = {"meter": "m", "metre": "m", "millimeter": "mm", "millimetre": "mm", "centimeter": "cm", "newton": "N",
          "pascal": "Pa", "second": "s", "gram": "g", "kilogram": "kg"}
#: unit -> (SI factor, exponents of kg, m, s), converted without pint (tests/test_layers_speed_units.py checks
#: every entry against pint)
FAST_UNITS = {prefix + unit: (scale * factor, dims) for unit, (factor, dims) in _BASE_UNITS.items()
              for prefix, scale in _PREFIXES.items() if prefix + unit != "hbar"}  # pint's hbar: Planck's constant
FAST_UNITS.update({name + plural: FAST_UNITS[symbol] for name, symbol in _NAMES.items()
                   for plural in ("", "s")})
FAST_UNITS["min"] = (60.0, (0, 0, 1))
#: angle units converted without pint, factor to rad
FAST_ANGLES = {"rad": 1.0, "radian": 1.0, "radians": 1.0, "deg": math.pi / 180, "degree": math.pi / 180,
               "degrees": math.pi / 180, "°": math.pi / 180}


def _fast(text: str) -> tuple[float, tuple[int, ...]] | None:
    """(SI factor, exponents of kg, m, s) of a unit expression of `FAST_UNITS` joined by *, · or / (left to right,
    as pint reads them), or None if pint has to read it (another unit, or factors joined by spaces only)."""
    factor, dims, end = 1.0, (0, 0, 0), 0
    for match in _TERM.finditer(text):
        if match.start() != end or match["name"] not in FAST_UNITS or (end > 0) != (match["op"] is not None):
            return None
        end = match.end()
        scale, unit_dims = FAST_UNITS[match["name"]]
        power = int(match["power"] or 1) * (-1 if match["op"] == "/" else 1)
        factor *= scale**power
        dims = tuple(d + power * e for d, e in zip(dims, unit_dims, strict=True))
    return (factor, dims) if end == len(text.rstrip()) and end else None


@cache
def _registry():
    import pint

    return pint.UnitRegistry()


@cache
def _factor(text: str, dimension: str) -> float | None:
    """Factor from the unit expression `text` (that matched the grammar) to the core unit of `dimension`;
    0 if pint does not know the unit, None if it is not of that dimension."""
    if dimension == "angle" and text.strip() in FAST_ANGLES:
        return FAST_ANGLES[text.strip()]
    fast, core = _fast(text), _fast(CORE_UNITS[dimension])
    if fast is not None and core is not None:
        return fast[0] / core[0] if fast[1] == core[1] else None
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

    A bare number is taken in the core unit of `dimension` (mm, N, MPa, ...); a pint Quantity is converted.
    """
    unit = CORE_UNITS[dimension]
    if hasattr(value, "magnitude") and hasattr(value, "units") and not isinstance(value, numbers.Real):
        value = f"{float(value.magnitude)!r} {value.units:~}" if finite_magnitude(value) else value.magnitude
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


def finite_magnitude(quantity) -> bool:
    """Whether a pint Quantity holds one finite real number."""
    magnitude = quantity.magnitude
    return isinstance(magnitude, numbers.Real) and not isinstance(magnitude, bool) and math.isfinite(magnitude)


#: the core unit names that messages use -> dimension, for values given with units through the Python API
DIMENSION_OF = {"mm": "length", "N": "force", "MPa": "pressure", "N/mm": "force_per_length", "N·mm": "moment"}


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
