"""The units converted without pint (`units.FAST_UNITS`, `units.FAST_ANGLES`) agree with pint, and the fast path
accepts and rejects what pint does."""

import math

import pint
import pytest

from layerjam import units
from layerjam.errors import InputError

UREG = pint.UnitRegistry()
SI = {(1, 0, 0): "kg", (0, 1, 0): "m", (0, 0, 1): "s"}


def si_of(dims):
    return " * ".join(f"{SI[tuple(int(i == k) for k in range(3))]} ** {d}" for i, d in enumerate(dims) if d) or ""


@pytest.mark.parametrize("name", sorted(units.FAST_UNITS))
def test_every_fast_unit_is_pints(name):
    factor, dims = units.FAST_UNITS[name]
    quantity = UREG.Quantity(1.0, UREG.parse_units(name))
    assert quantity.to(si_of(dims)).magnitude == pytest.approx(factor, rel=1e-12)


def test_every_fast_angle_is_pints():
    for name, factor in units.FAST_ANGLES.items():
        assert UREG.Quantity(1.0, UREG.parse_units(name)).to("rad").magnitude == pytest.approx(factor, rel=1e-12)


@pytest.mark.parametrize("text, dimension", [
    ("60 kPa", "pressure"), ("40 mm", "length"), ("4 GPa", "pressure"), ("-4 N", "force"), ("10 deg", "angle"),
    ("1380 kg/m^3", "density"), ("2 N/mm", "force_per_length"), ("3 N·mm", "moment"), ("3 N*m", "moment"),
    ("1e5 N/mm^3", "stiffness_per_area"), ("1 N/mm/mm/mm", "stiffness_per_area"), ("1.5 cm", "length"),
    ("-1200 mN", "force"), ("0.6 bar", "pressure"), ("2 g/cm**3", "density"), ("1 N / mm ** 2", "pressure"),
    ("5 kN*mm/m", "force"), ("0.2 rad", "angle"), ("3 °", "angle"), ("2 min", "time")])
def test_fast_path_equals_pint(text, dimension):
    value = units.to_core(text, dimension, "x")
    number, unit = text.split(" ", 1)
    expected = UREG.Quantity(float(number), UREG.parse_units(unit.replace("·", "*")))
    expected = expected.to(units.CORE_UNITS[dimension]).magnitude
    assert value == pytest.approx(expected, rel=1e-12)
    assert units._fast(unit) is not None or dimension == "angle"


@pytest.mark.parametrize("text, dimension, message", [
    ("300 mm", "pressure", "must be a pressure"), ("-4 mm", "force", "must be a force"),
    ("1 N", "force_per_length", "force per length"), ("4 GPa", "length", "must be a length"),
    ("1 mm", "angle", "must be an angle"), ("40 zorks", "length", "unknown unit")])
def test_fast_path_rejects_as_pint_does(text, dimension, message):
    with pytest.raises(InputError, match=message):
        units.to_core(text, dimension, "x")


def test_pint_reads_the_unusual():
    assert units._fast("inch") is None and units.to_core("1 inch", "length", "x") == pytest.approx(25.4)
    assert units._fast("N mm") is None and units.to_core("2 N mm", "moment", "x") == pytest.approx(2.0)
    assert units.to_core("90 deg", "angle", "x") == pytest.approx(math.pi / 2)
