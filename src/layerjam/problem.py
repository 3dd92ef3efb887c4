"""The problem a user describes once and every model solves: beam, vacuum, support, loads, load path.

Everything here is in the core units N, mm, MPa (stresses and pressures in MPa = N/mm², moments in N·mm,
angles in rad). The dataclasses are frozen and validate themselves, so a Problem that exists is valid.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

AngleFunction = Callable[[np.ndarray], np.ndarray]
LoadFunction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
        raise InputError(name, f"must be a finite number > 0, got {value!r}")
    return float(value)


def _finite(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(name, f"must be a finite number, got {value!r}")
    return float(value)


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
        for name in ("length", "width", "height", "youngs_modulus"):
            object.__setattr__(self, name, _positive(f"beam.{name}", getattr(self, name)))
        if isinstance(self.layers, bool) or not isinstance(self.layers, int | np.integer) or self.layers < 2:
            raise InputError("beam.layers", f"must be an integer ≥ 2, got {self.layers!r}")
        object.__setattr__(self, "layers", int(self.layers))
        friction = self.friction
        if isinstance(friction, bool) or not isinstance(friction, int | float) or not math.isfinite(friction) \
                or friction < 0:
            raise InputError("beam.friction", f"must be a finite number ≥ 0, got {friction!r}")
        object.__setattr__(self, "friction", float(friction))
        if self.arc_radius is not None:
            radius = _finite("beam.arc_radius", self.arc_radius)
            if radius == 0 or abs(radius) < self.height / 2:
                raise InputError("beam.arc_radius", f"must be larger than half the height in magnitude, got {radius!r}")
            object.__setattr__(self, "arc_radius", radius)
        if self.initial_angle is not None:
            if self.arc_radius is not None:
                raise InputError("beam.initial_angle", "cannot be given together with beam.arc_radius; give one")
            if not callable(self.initial_angle):
                raise InputError("beam.initial_angle", f"must be a function θ0(s) in rad, got {self.initial_angle!r}")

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
        if len(self.tip_force) != 2:
            raise InputError("load.tip_force", f"must be two components [x, y], got {self.tip_force!r}")
        fx, fy = (_finite(f"load.tip_force[{i}]", v) for i, v in enumerate(self.tip_force))
        object.__setattr__(self, "tip_force", (fx, fy))
        if not callable(self.distributed):
            if len(self.distributed) != 2:
                raise InputError("load.distributed", f"must be two components [x, y], got {self.distributed!r}")
            q = tuple(_finite(f"load.distributed[{i}]", v) for i, v in enumerate(self.distributed))
            object.__setattr__(self, "distributed", q)
        object.__setattr__(self, "tip_moment", _finite("load.tip_moment", self.tip_moment))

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
        object.__setattr__(self, "pressure", _positive("load.pressure", self.pressure))
        if not isinstance(self.support, Cantilever):
            raise InputError("support", f"must be a Cantilever, got {self.support!r}")
        path = tuple(_finite(f"load.path[{i}]", v) for i, v in enumerate(self.path))
        if len(path) < 2:
            raise InputError("load.path", f"must list at least two load factors such as [0, 1], got {list(path)}")
        if path[0] != 0:
            raise InputError("load.path", f"must start at load factor 0 (the unloaded beam), got {path[0]!r}")
        if any(a == b for a, b in zip(path, path[1:], strict=False)):
            raise InputError("load.path", f"must not repeat a load factor twice in a row, got {list(path)}")
        object.__setattr__(self, "path", path)
        stations = tuple(_finite(f"output.stations[{i}]", v) for i, v in enumerate(self.stations))
        for i, s in enumerate(stations):
            if not 0 <= s <= self.beam.length:
                raise InputError(f"output.stations[{i}]",
                                 f"must lie on the beam, 0 mm ≤ s ≤ {self.beam.length:g} mm, got {s:g} mm")
        object.__setattr__(self, "stations", stations)
        factors = tuple(_finite(f"output.load_factors[{i}]", v) for i, v in enumerate(self.profile_load_factors))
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
