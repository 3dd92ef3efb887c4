"""The beam and its loads: the dataclasses a Problem is made of, and the checks of their numbers.

Everything here is in the core units N, mm, MPa (stresses and pressures in MPa = N/mm², moments in N·mm,
angles in rad). The dataclasses are frozen and validate themselves, so one that exists is valid.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import InputError, shown
from .units import DIMENSION_OF, to_core

AngleFunction = Callable[[np.ndarray], np.ndarray]
LoadFunction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def finite_real(value) -> float | None:
    """`value` as a float if it is a finite real number (not a bool), else None."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        number = float(value)
    except (OverflowError, TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None


def _quantity(name: str, value, unit: str):
    """`value` in core units if it is a quantity with units ("80 mm", a pint Quantity), else unchanged."""
    if unit in DIMENSION_OF and (isinstance(value, str) or hasattr(value, "units")):
        return to_core(value, DIMENSION_OF[unit], name)
    return value


def _positive(name: str, value, unit: str, zero: bool = False) -> float:
    value = _quantity(name, value, unit)
    number = finite_real(value)
    if zero and number is not None and number >= 0:
        return number
    if zero:
        raise InputError(name, f"must be a finite number ≥ 0 ({unit}), got {shown(value)}")
    if number is None or number <= 0:
        raise InputError(name, f"must be a finite number > 0 ({unit}), got {shown(value)}")
    return number


def _finite(name: str, value, unit: str = "") -> float:
    number = finite_real(_quantity(name, value, unit))
    if number is None:
        raise InputError(name, f"must be a finite number{f' ({unit})' if unit else ''}, got {shown(value)}")
    return number


def _numbers(name: str, value, unit: str = "", length: int | None = None) -> tuple[float, ...]:
    """A sequence of finite numbers (exactly `length` of them if given)."""
    what = "two components [x, y]" if length == 2 else "a list of numbers"
    if isinstance(value, str | bytes | dict) or hasattr(value, "units"):
        raise InputError(name, f"must be {what}, got {shown(value)}")
    try:
        items = tuple(value)
    except TypeError:
        raise InputError(name, f"must be {what}, got {shown(value)}") from None
    if length is not None and len(items) != length:
        raise InputError(name, f"must be {what}, got {shown(value)}")
    return tuple(_finite(f"{name}[{i}]", v, unit) for i, v in enumerate(items))


@dataclass(frozen=True)
class Beam:
    """A stack of `layers` equal sheets: length, width, height (of the whole stack) in mm, modulus in MPa,
    friction coefficient; quantities with units ("80 mm", "4 GPa") are converted to these.

    The initial shape is straight unless `arc_radius` (mm, a circular arc curving towards +y for R > 0) or
    `initial_angle` (a function θ0(s) in rad of the arc length s in mm) is given. `strength` (MPa, optional):
    the sheets' strength; results note stresses above it.
    """

    length: float
    width: float
    height: float
    layers: int
    youngs_modulus: float
    friction: float
    arc_radius: float | None = None
    initial_angle: AngleFunction | None = None
    strength: float | None = None

    def __post_init__(self):
        for name, unit in (("length", "mm"), ("width", "mm"), ("height", "mm"), ("youngs_modulus", "MPa")):
            object.__setattr__(self, name, _positive(f"beam.{name}", getattr(self, name), unit))
        if isinstance(self.layers, bool) or not isinstance(self.layers, numbers.Integral) or self.layers < 2:
            raise InputError("beam.layers", f"must be an integer ≥ 2, got {shown(self.layers)}")
        object.__setattr__(self, "layers", int(self.layers))
        friction = finite_real(self.friction)
        if friction is None or friction < 0:
            raise InputError("beam.friction", f"must be a finite number ≥ 0, got {shown(self.friction)}")
        object.__setattr__(self, "friction", friction)
        if self.arc_radius is not None:
            radius = _finite("beam.arc_radius", self.arc_radius, "mm")
            if abs(radius) <= self.height / 2:
                raise InputError("beam.arc_radius", f"must exceed half the height, {self.height / 2:g} mm, in "
                                 f"magnitude, got {radius:g} mm")
            object.__setattr__(self, "arc_radius", radius)
        if self.initial_angle is not None:
            if self.arc_radius is not None:
                raise InputError("beam.initial_angle", "cannot be given together with beam.arc_radius; give one")
            if not callable(self.initial_angle):
                raise InputError("beam.initial_angle",
                                 f"must be a function θ0(s) in rad, got {shown(self.initial_angle)}")
        if self.strength is not None:
            object.__setattr__(self, "strength", _positive("beam.strength", self.strength, "MPa"))

    @property
    def layer_thickness(self) -> float:
        """δ = h/n, mm."""
        return self.height / self.layers

    @property
    def area(self) -> float:
        """A = b·h, mm²."""
        return self.width * self.height

    @property
    def solid_inertia(self) -> float:
        """b·h³/12 of the fully jammed stack, mm⁴."""
        return self.width * self.height**3 / 12

    @property
    def free_layers_inertia(self) -> float:
        """n·b·δ³/12 of n independent sheets, mm⁴."""
        return self.layers * self.width * self.layer_thickness**3 / 12

    @property
    def is_straight(self) -> bool:
        return self.arc_radius is None and self.initial_angle is None

    def theta0(self, s: np.ndarray) -> np.ndarray:
        """Initial tangent angle θ0(s), rad, counter-clockwise from global x."""
        s = np.asarray(s, dtype=float)
        if self.arc_radius is not None:
            return s / self.arc_radius
        if self.initial_angle is not None:
            theta = np.broadcast_to(np.asarray(self.initial_angle(s), dtype=float), s.shape).copy()
            if not np.all(np.isfinite(theta)):
                raise InputError("beam.initial_angle", "must return finite angles in rad on [0, length]")
            return theta
        return np.zeros_like(s)


@dataclass(frozen=True)
class PointLoad:
    """A dead point force (N, global x and y; y points up) at arc length `at` (mm) at load factor 1."""

    at: float
    force: tuple[float, float]

    def __post_init__(self):
        object.__setattr__(self, "at", _finite("load.point_forces.at", self.at, "mm"))
        object.__setattr__(self, "force", _numbers("load.point_forces.force", self.force, "N", length=2))


@dataclass(frozen=True)
class Loads:
    """Loads reached at load factor 1: dead tip force (N, global x and y; y points up; cantilever only),
    distributed dead load (N/mm, global components, constant or a function of s in mm returning (qx, qy)),
    tip moment (N·mm, CCW; cantilever only), point forces at any s (`points`), and `force`, the total machine
    force of a three- or four-point bending test (N, along y, shared equally by the loading noses)."""

    tip_force: tuple[float, float] = (0.0, 0.0)
    distributed: tuple[float, float] | LoadFunction = (0.0, 0.0)
    tip_moment: float = 0.0
    points: tuple[PointLoad, ...] = ()
    force: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "tip_force", _numbers("load.tip_force", self.tip_force, "N", length=2))
        if not callable(self.distributed):
            q = _numbers("load.distributed", self.distributed, "N/mm", length=2)
            object.__setattr__(self, "distributed", q)
        object.__setattr__(self, "tip_moment", _finite("load.tip_moment", self.tip_moment, "N·mm"))
        if isinstance(self.points, PointLoad | str | bytes | dict):
            raise InputError("load.point_forces", f"must be a list of point forces, got {shown(self.points)}")
        try:
            points = tuple(self.points)
        except TypeError:
            raise InputError("load.point_forces", f"must be a list of point forces, got {shown(self.points)}") from None
        for i, point in enumerate(points):
            if not isinstance(point, PointLoad):
                raise InputError(f"load.point_forces[{i}]", f"must be a layerjam.PointLoad, got {shown(point)}")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "force", _finite("load.force", self.force, "N"))

    def distributed_at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Global components (qx, qy) of the distributed load at s, N/mm."""
        s = np.asarray(s, dtype=float)
        if callable(self.distributed):
            qx, qy = self.distributed(s)
            qx = np.broadcast_to(np.asarray(qx, dtype=float), s.shape)
            qy = np.broadcast_to(np.asarray(qy, dtype=float), s.shape)
            if not (np.all(np.isfinite(qx)) and np.all(np.isfinite(qy))):
                raise InputError("load.distributed", "must return finite values in N/mm on [0, length]")
            return qx, qy
        return np.full(s.shape, self.distributed[0]), np.full(s.shape, self.distributed[1])

    @property
    def has_distributed(self) -> bool:
        return callable(self.distributed) or any(v != 0 for v in self.distributed)

    @property
    def tip_force_magnitude(self) -> float:
        return math.hypot(*self.tip_force)

