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


@dataclass(frozen=True)
class Constraint:
    """A support condition at arc length `s` (mm): the DOFs held (`w` deflection, `theta` rotation, `u` axial
    displacement) of the sheets it acts on: 'all' (shared by the whole section) or 'bottom' (the outer sheet
    that a roller touches)."""

    s: float
    dofs: tuple[str, ...]
    sheets: str = "all"


LOAD_TRANSFERS = ("shared", "surface")


@dataclass(frozen=True)
class Support:
    """How the beam is held. `load_transfer`: 'shared' (supports and point loads act on all sheets equally, as
    through the whole section) or 'surface' (a roller acts on the bottom sheet and a loading nose on the top
    sheet; only models that represent single sheets accept it)."""

    load_transfer: str = "shared"
    type = "support"

    def __post_init__(self):
        if self.load_transfer not in LOAD_TRANSFERS:
            raise InputError("support.load_transfer", f"must be one of 'shared', 'surface', got "
                             f"{shown(self.load_transfer)}")

    def check(self, beam: Beam, loads: Loads) -> None:
        """Raise InputError for loads or dimensions this support cannot take."""

    def ends(self, beam: Beam) -> tuple[float, ...]:
        """Arc lengths of the supports, mm."""
        return (0.0,)

    def constraints(self, beam: Beam) -> tuple[Constraint, ...]:
        raise NotImplementedError

    def point_loads(self, beam: Beam, loads: Loads) -> tuple[PointLoad, ...]:
        """Every point force at load factor 1, including a cantilever's tip force and a machine's noses."""
        return loads.points


@dataclass(frozen=True)
class Cantilever(Support):
    """All sheets clamped at s = 0, free at s = L (the default)."""

    type = "cantilever"

    def check(self, beam: Beam, loads: Loads) -> None:
        if loads.force:
            raise InputError("load.force", "is the machine force of a three- or four-point bending test; for a "
                             "cantilever give load.tip_force")
        _check_points(loads, 0.0, beam.length)

    def constraints(self, beam: Beam) -> tuple[Constraint, ...]:
        return (Constraint(0.0, ("w", "theta", "u"), "all"),)

    def point_loads(self, beam: Beam, loads: Loads) -> tuple[PointLoad, ...]:
        tip = (PointLoad(beam.length, loads.tip_force),) if loads.tip_force != (0.0, 0.0) else ()
        return tip + loads.points


@dataclass(frozen=True)
class SimplySupported(Support):
    """Two supports `span` mm apart (default: the beam's length), centred on the beam; a longer beam has
    overhangs of (L − span)/2 at each end. Holds w at both supports; point forces and distributed loads."""

    span: float | None = None
    type = "simply_supported"
    holds = ("w",)

    def __post_init__(self):
        super().__post_init__()
        if self.span is not None:
            object.__setattr__(self, "span", _positive("support.span", self.span, "mm"))

    def span_of(self, beam: Beam) -> float:
        return beam.length if self.span is None else self.span

    def ends(self, beam: Beam) -> tuple[float, float]:
        overhang = (beam.length - self.span_of(beam)) / 2
        return overhang, beam.length - overhang

    def check(self, beam: Beam, loads: Loads) -> None:
        if self.span_of(beam) > beam.length * (1 + 1e-12):
            raise InputError("support.span", f"must not exceed beam.length = {beam.length:g} mm, got "
                             f"{self.span_of(beam):g} mm")
        for key, value in (("load.tip_force", loads.tip_force != (0.0, 0.0)), ("load.tip_moment", loads.tip_moment)):
            if value:
                raise InputError(key, f"belongs to the cantilever; for support.type = '{self.type}' give "
                                 "load.point_forces")
        if loads.force:
            raise InputError("load.force", f"is the machine force of a three- or four-point bending test; for "
                             f"support.type = '{self.type}' give load.point_forces")
        _check_points(loads, *self.ends(beam))

    def constraints(self, beam: Beam) -> tuple[Constraint, ...]:
        sheets = "bottom" if self.load_transfer == "surface" else "all"
        return tuple(Constraint(s, self.holds, sheets) for s in self.ends(beam))


@dataclass(frozen=True)
class Clamped(SimplySupported):
    """Both supports clamp all sheets (w, θ and u held at s = a and s = L − a)."""

    type = "clamped"
    holds = ("w", "theta", "u")

    def constraints(self, beam: Beam) -> tuple[Constraint, ...]:
        return tuple(Constraint(s, self.holds, "all") for s in self.ends(beam))


@dataclass(frozen=True)
class ThreePointBending(SimplySupported):
    """Two rollers `span` apart, the machine force `load.force` (N, along y) at mid-span."""

    type = "three_point"

    def noses(self, beam: Beam) -> tuple[float, ...]:
        """Arc lengths of the loading noses, mm."""
        return (beam.length / 2,)

    def check(self, beam: Beam, loads: Loads) -> None:
        if self.span_of(beam) > beam.length * (1 + 1e-12):
            raise InputError("support.span", f"must not exceed beam.length = {beam.length:g} mm, got "
                             f"{self.span_of(beam):g} mm")
        for key, value in (("load.tip_force", loads.tip_force != (0.0, 0.0)), ("load.tip_moment", loads.tip_moment),
                           ("load.point_forces", loads.points)):
            if value:
                raise InputError(key, f"is not a load of a bending test (support.type = '{self.type}'); give the "
                                 "machine force as load.force")

    def point_loads(self, beam: Beam, loads: Loads) -> tuple[PointLoad, ...]:
        noses = self.noses(beam)
        share = loads.force / len(noses)
        return tuple(PointLoad(s, (0.0, share)) for s in noses) if loads.force else ()


@dataclass(frozen=True)
class FourPointBending(ThreePointBending):
    """Two rollers `span` apart and two loading noses `load_span` apart, both centred; `load.force` (N, along
    y) is the total machine force, F/2 on each nose."""

    load_span: float | None = None
    type = "four_point"

    def __post_init__(self):
        super().__post_init__()
        if self.load_span is None:
            raise InputError("support.load_span", "is missing; four-point bending needs the distance between the "
                             "two loading noses, such as \"40 mm\"")
        object.__setattr__(self, "load_span", _positive("support.load_span", self.load_span, "mm"))

    def noses(self, beam: Beam) -> tuple[float, float]:
        return beam.length / 2 - self.load_span / 2, beam.length / 2 + self.load_span / 2

    def check(self, beam: Beam, loads: Loads) -> None:
        super().check(beam, loads)
        if self.load_span >= self.span_of(beam):
            raise InputError("support.load_span", f"must be shorter than support.span = {self.span_of(beam):g} mm "
                             f"(the noses lie between the rollers), got {self.load_span:g} mm")


SUPPORTS = {cls.type: cls for cls in (Cantilever, ThreePointBending, FourPointBending, SimplySupported, Clamped)}


def _check_points(loads: Loads, lo: float, hi: float) -> None:
    """Point forces must act between the supports lo … hi (mm)."""
    for i, point in enumerate(loads.points):
        if not lo - 1e-9 <= point.at <= hi + 1e-9:
            raise InputError(f"load.point_forces[{i}].at", f"must lie within the span, {lo:g} mm … {hi:g} mm, got "
                             f"{point.at:g} mm")


@dataclass(frozen=True)
class Problem:
    """One layer jamming problem: beam, vacuum pressure p (MPa, "70 kPa" accepted; 0 = the unjammed stack of
    free sheets), support, loads at load factor 1, the load
    path (a sequence of load factors visited in order, default 0 → 1), and what to record: the arc-length
    stations (mm) and load factors at which through-height stress profiles are wanted."""

    beam: Beam
    pressure: float
    loads: Loads = field(default_factory=Loads)
    support: Support = field(default_factory=Cantilever)
    path: tuple[float, ...] = (0.0, 1.0)
    stations: tuple[float, ...] = ()
    profile_load_factors: tuple[float, ...] = ()

    def __post_init__(self):
        if not isinstance(self.beam, Beam):
            raise InputError("beam", f"must be a layerjam.Beam, got {shown(self.beam)}")
        if not isinstance(self.loads, Loads):
            raise InputError("loads", f"must be a layerjam.Loads, got {shown(self.loads)}")
        object.__setattr__(self, "pressure", _positive("load.pressure", self.pressure, "MPa", zero=True))
        if not isinstance(self.support, Support) or type(self.support) is Support:
            raise InputError("support", f"must be a layerjam support such as Cantilever() or "
                             f"ThreePointBending(span=100), got {shown(self.support)}")
        self.support.check(self.beam, self.loads)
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
    def point_loads(self) -> tuple[PointLoad, ...]:
        """Every point force at load factor 1 (a cantilever's tip force, a machine's noses, load.point_forces)."""
        return self.support.point_loads(self.beam, self.loads)

    @property
    def total_load(self) -> tuple[float, float]:
        """Resultant (x, y) of the point forces at load factor 1, N; of the distributed load if there are none."""
        points = self.point_loads
        if points:
            return (math.fsum(p.force[0] for p in points), math.fsum(p.force[1] for p in points))
        if self.loads.has_distributed:
            s = np.linspace(0.0, self.beam.length, 2001)
            qx, qy = self.loads.distributed_at(s)
            return float(np.trapezoid(qx, s)), float(np.trapezoid(qy, s))
        return (0.0, 0.0)

    @property
    def is_monotonic(self) -> bool:
        """True when the path only loads in one sense, without any reversal."""
        steps = np.diff(self.path)
        return bool(np.all(steps > 0) or np.all(steps < 0))

    @property
    def caveats(self) -> list[str]:
        """One-line notes on valid inputs outside what the models represent well, or that look like a slip of
        units (reported with the results, never silent)."""
        beam, loads, notes = self.beam, self.loads, []
        if beam.length < 5 * beam.height:
            notes.append(f"beam.length / beam.height = {beam.length / beam.height:.3g} < 5: beam theory "
                         "(plane sections, no shear deformation) is rough for so short a beam")
        if beam.arc_radius is not None and beam.length > 2 * math.pi * abs(beam.arc_radius):
            notes.append(f"the initial arc turns by {beam.length / abs(beam.arc_radius):.3g} rad, more than a full "
                         "circle: the beam would pass through itself")
        notes += _unit_caveats(beam, self.pressure)
        if self.pressure > 0.01 * beam.youngs_modulus:
            notes.append(f"load.pressure is {self.pressure / beam.youngs_modulus:.2g} of beam.youngs_modulus: the "
                         "through-thickness compression of the sheets, which the models neglect, is not small")
        if self.pressure == 0:
            notes.append("load.pressure = 0: the unjammed stack, n free sheets without friction")
        if beam.layer_thickness < THINNEST_SHEET:
            notes.append(f"each sheet is beam.height / beam.layers = {1e3 * beam.layer_thickness:.3g} µm thick: "
                         "beam.height is the height of the whole stack (layers × sheet thickness), not of one sheet")
        if not self.point_loads and loads.tip_moment == 0 and not loads.has_distributed:
            notes.append("every load is zero: the beam keeps its initial shape")
        return notes

    def __repr__(self) -> str:
        beam, (fx, fy) = self.beam, self.total_load
        load = f"{math.hypot(fx, fy):.4g} N" if (fx, fy) != (0.0, 0.0) else \
            f"tip moment {self.loads.tip_moment:.4g} N·mm"
        return (f"Problem({self.support.type}, {beam.layers} sheets, {beam.length:g} × {beam.width:g} × "
                f"{beam.height:g} mm, E = {beam.youngs_modulus:.4g} MPa, μ = {beam.friction:g}, "
                f"p = {1e3 * self.pressure:.4g} kPa, load {load}, path {_short(self.path)})")


#: one atmosphere, MPa: the most a vacuum bag can press with
ATMOSPHERE = 0.101325
#: sheets thinner than this (mm) suggest a height given per sheet rather than for the stack
THINNEST_SHEET = 0.025


def _unit_caveats(beam: Beam, pressure: float) -> list[str]:
    """Pressures and moduli that look like a slip of units (bare numbers are MPa)."""
    notes = []
    if pressure >= 1000:
        notes.append(f"load.pressure = {pressure:.4g} MPa looks like pascals (bare numbers are MPa): did you mean "
                     f"{pressure:.4g} Pa = {pressure * 1e-3:.4g} kPa? Write it with its unit, such as \"60 kPa\"")
    elif pressure > 1:
        notes.append(f"load.pressure = {pressure:.4g} MPa (bare numbers are MPa): did you mean {pressure:.4g} kPa? "
                     "Write it with its unit, such as \"60 kPa\"")
    if pressure > ATMOSPHERE:
        notes.append(f"load.pressure = {1e3 * pressure:.4g} kPa is above one atmosphere (101.3 kPa): a vacuum bag "
                     "cannot press harder unless an outer chamber is pressurised")
    if beam.youngs_modulus >= 1e7:
        notes.append(f"beam.youngs_modulus = {beam.youngs_modulus:.4g} MPa looks like pascals (bare numbers are "
                     f"MPa): did you mean {beam.youngs_modulus * 1e-6:.4g} MPa? Write it such as \"4 GPa\"")
    return notes


def _short(values, limit: int = 6) -> str:
    items = [f"{v:g}" for v in values]
    return "[" + ", ".join(items if len(items) <= limit else items[:limit - 1] + ["…"]) + "]"
