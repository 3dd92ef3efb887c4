"""The problem a user describes once and every model solves: beam, vacuum, support, loads, load path.

Everything here is in the core units N, mm, MPa (stresses and pressures in MPa = N/mm², moments in N·mm,
angles in rad). The dataclasses are frozen and validate themselves, so a Problem that exists is valid. The beam
and its loads live in `beam`, the supports in `supports`; this module exports them all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .beam import AngleFunction, Beam, LoadFunction, Loads, PointLoad, _numbers, _positive, finite_real
from .errors import InputError, shown
from .supports import (
    LOAD_TRANSFERS,
    SUPPORTS,
    Cantilever,
    Clamped,
    Constraint,
    FourPointBending,
    SimplySupported,
    Support,
    ThreePointBending,
)

__all__ = ["ATMOSPHERE", "LOAD_TRANSFERS", "SUPPORTS", "THINNEST_SHEET", "AngleFunction", "Beam", "Cantilever",
           "Clamped", "Constraint", "FourPointBending", "LoadFunction", "Loads", "PointLoad", "Problem",
           "SimplySupported", "Support", "ThreePointBending", "finite_real"]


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
