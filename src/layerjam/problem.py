"""The problem a user describes once and every model solves: beam, vacuum, support, loads, load path.

Everything here is in the core units N, mm, MPa (stresses and pressures in MPa = N/mm², moments in N·mm,
angles in rad). The dataclasses are frozen and validate themselves, so a Problem that exists is valid.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError, shown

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


def _positive(name: str, value, unit: str) -> float:
    number = finite_real(value)
    if number is None or number <= 0:
        raise InputError(name, f"must be a finite number > 0 ({unit}), got {shown(value)}")
    return number


def _finite(name: str, value, unit: str = "") -> float:
    number = finite_real(value)
    if number is None:
        raise InputError(name, f"must be a finite number{f' ({unit})' if unit else ''}, got {shown(value)}")
    return number


def _numbers(name: str, value, unit: str = "", length: int | None = None) -> tuple[float, ...]:
    """A sequence of finite numbers (exactly `length` of them if given)."""
    what = "two components [x, y]" if length == 2 else "a list of numbers"
    if isinstance(value, str | bytes | dict):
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
    """A stack of `layers` equal sheets: length, width, height in mm, modulus in MPa, friction coefficient.

    The initial shape is straight unless `arc_radius` (mm, a circular arc curving towards +y for R > 0) or
    `initial_angle` (a function θ0(s) in rad of the arc length s in mm) is given.
    """

    length: float
    width: float
    height: float
    layers: int
    youngs_modulus: float
    friction: float
    arc_radius: float | None = None
    initial_angle: AngleFunction | None = None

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
class Loads:
    """Loads reached at load factor 1: dead tip force (N, global x and y; y points up), distributed dead load
    (N/mm, global components, constant or a function of s in mm returning (qx, qy)), tip moment (N·mm, CCW)."""

    tip_force: tuple[float, float] = (0.0, 0.0)
    distributed: tuple[float, float] | LoadFunction = (0.0, 0.0)
    tip_moment: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "tip_force", _numbers("load.tip_force", self.tip_force, "N", length=2))
        if not callable(self.distributed):
            q = _numbers("load.distributed", self.distributed, "N/mm", length=2)
            object.__setattr__(self, "distributed", q)
        object.__setattr__(self, "tip_moment", _finite("load.tip_moment", self.tip_moment, "N·mm"))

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


@dataclass(frozen=True)
class Cantilever:
    """All layers clamped at s = 0, free at s = L. Other supports can be added as further types."""

    name: str = "cantilever"


@dataclass(frozen=True)
class Problem:
    """One layer jamming problem: beam, vacuum pressure p (MPa), support, loads at load factor 1, the load
    path (a sequence of load factors visited in order, default 0 → 1), and what to record: the arc-length
    stations (mm) and load factors at which through-height stress profiles are wanted."""

    beam: Beam
    pressure: float
    loads: Loads = field(default_factory=Loads)
    support: Cantilever = field(default_factory=Cantilever)
    path: tuple[float, ...] = (0.0, 1.0)
    stations: tuple[float, ...] = ()
    profile_load_factors: tuple[float, ...] = ()

    def __post_init__(self):
        if not isinstance(self.beam, Beam):
            raise InputError("beam", f"must be a layerjam.Beam, got {shown(self.beam)}")
        if not isinstance(self.loads, Loads):
            raise InputError("loads", f"must be a layerjam.Loads, got {shown(self.loads)}")
        object.__setattr__(self, "pressure", _positive("load.pressure", self.pressure, "MPa"))
        if not isinstance(self.support, Cantilever):
            raise InputError("support", f"must be a Cantilever, got {shown(self.support)}")
        path = _numbers("load.path", self.path)
        if len(path) < 2:
            raise InputError("load.path", f"must list at least two load factors such as [0, 1], got {list(path)}")
        if path[0] != 0:
            raise InputError("load.path", f"must start at load factor 0 (the unloaded beam), got {path[0]!r}")
        if any(a == b for a, b in zip(path, path[1:], strict=False)):
            raise InputError("load.path", f"must not repeat a load factor twice in a row, got {list(path)}")
        object.__setattr__(self, "path", path)
        stations = _numbers("output.stations", self.stations, "mm")
        for i, s in enumerate(stations):
            if not 0 <= s <= self.beam.length:
                raise InputError(f"output.stations[{i}]",
                                 f"must lie on the beam, 0 mm ≤ s ≤ {self.beam.length:g} mm, got {s:g} mm")
        object.__setattr__(self, "stations", stations)
        factors = _numbers("output.load_factors", self.profile_load_factors)
        lo, hi = min(path), max(path)
        for i, a in enumerate(factors):
            if not lo <= a <= hi:
                raise InputError(f"output.load_factors[{i}]",
                                 f"must lie within the load path's range [{lo:g}, {hi:g}], got {a:g}")
        object.__setattr__(self, "profile_load_factors", factors)

    @property
    def is_monotonic(self) -> bool:
        """True when the path only loads in one sense, without any reversal."""
        steps = np.diff(self.path)
        return bool(np.all(steps > 0) or np.all(steps < 0))

    @property
    def caveats(self) -> list[str]:
        """One-line notes on valid inputs outside what the models represent well (reported with the results)."""
        beam, loads, notes = self.beam, self.loads, []
        if beam.length < 5 * beam.height:
            notes.append(f"beam.length / beam.height = {beam.length / beam.height:.3g} < 5: beam theory "
                         "(plane sections, no shear deformation) is rough for so short a beam")
        if beam.arc_radius is not None and beam.length > 2 * math.pi * abs(beam.arc_radius):
            notes.append(f"the initial arc turns by {beam.length / abs(beam.arc_radius):.3g} rad, more than a full "
                         "circle: the beam would pass through itself")
        if self.pressure > 0.01 * beam.youngs_modulus:
            notes.append(f"load.pressure is {self.pressure / beam.youngs_modulus:.2g} of beam.youngs_modulus: the "
                         "through-thickness compression of the sheets, which the models neglect, is not small")
        if loads.tip_force == (0.0, 0.0) and loads.tip_moment == 0 and not loads.has_distributed:
            notes.append("every load is zero: the beam keeps its initial shape")
        return notes
