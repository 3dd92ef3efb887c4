"""How the beam is held: the support types, each with the mathematics that is its own (where it holds which
degrees of freedom, its point loads, its overhangs and noses, its redundants), so that models ask the support
instead of testing its class. Units: arc lengths s in mm, forces in N.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .beam import Beam, Loads, PointLoad, _positive
from .errors import InputError, shown


@dataclass(frozen=True)
class Constraint:
    """A support condition at arc length `s` (mm): the DOFs held (`w` deflection, `theta` rotation, `u` axial
    displacement) of the sheets it acts on: 'all' (shared by the whole section) or 'bottom' (the outer sheet
    that a roller touches)."""

    s: float
    dofs: tuple[str, ...]
    sheets: str = "all"


LOAD_TRANSFERS = ("shared", "surface")
#: lengths of the supports' layout within this of the beam's length (relative to it) are equal to it: a span so much
#: longer is not longer than the beam, and an overhang so short is none
LENGTH_TOLERANCE = 1e-12


@dataclass(frozen=True)
class Support:
    """How the beam is held. `load_transfer`: 'shared' (supports and point loads act on all sheets equally, as
    through the whole section) or 'surface' (a roller acts on the bottom sheet and a loading nose on the top
    sheet; only models that represent single sheets accept it).

    What a model asks instead of testing the class (`type` is the case-file name, for messages and files only):
    `holds` (the DOFs held at every support: 'w' deflection, 'theta' rotation, 'u' axial displacement),
    `cantilevered` (one clamp at s = 0 and a free tip), `large_geometry` (whether the large-geometry kinematics
    exist for it), `redundants` (the redundant reactions, in the order of `statics.Statics.redundants`)."""

    load_transfer: str = "shared"
    type: ClassVar[str] = "support"
    holds: ClassVar[tuple[str, ...]] = ()
    cantilevered: ClassVar[bool] = False
    large_geometry: ClassVar[bool] = False
    redundants: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self):
        if self.load_transfer not in LOAD_TRANSFERS:
            raise InputError("support.load_transfer", f"must be one of 'shared', 'surface', got "
                             f"{shown(self.load_transfer)}")

    @property
    def statically_determinate(self) -> bool:
        """Whether statics alone gives the internal forces (no redundants)."""
        return not self.redundants

    def check(self, beam: Beam, loads: Loads) -> None:
        """Raise InputError for loads or dimensions this support cannot take."""

    def ends(self, beam: Beam) -> tuple[float, ...]:
        """Arc lengths of the supports, mm."""
        return (0.0,)

    def overhangs(self, beam: Beam) -> tuple[float, float]:
        """Lengths of the beam beyond the first and the last support, mm (a cantilever's free part is no
        overhang: (0, 0))."""
        return 0.0, 0.0

    def has_overhangs(self, beam: Beam) -> bool:
        """Whether the beam reaches beyond a support by more than 1e-12 of its length."""
        return max(self.overhangs(beam)) > LENGTH_TOLERANCE * beam.length

    def noses(self, beam: Beam) -> tuple[float, ...]:
        """Arc lengths of a test machine's loading noses, mm (none without a machine)."""
        return ()

    def clamps(self, beam: Beam) -> Support:
        """The beam held by clamps (w, θ, u) at these supports: a cantilever is itself, two supports are
        `Clamped` of the same span and load transfer 'shared' (what stuck overhangs make of the supports)."""
        return self

    def uniform_shear(self, beam: Beam, loads: Loads) -> bool:
        """Whether the shear force of a straight beam is uniform between every section and its nearest point of
        zero moment: no distributed load and every point force at one place (four-point bending is not: its
        noses bound a zone without shear)."""
        return not loads.has_distributed and len({p.at for p in self.point_loads(beam, loads)}) <= 1

    def constraints(self, beam: Beam) -> tuple[Constraint, ...]:
        """The support conditions: `holds` at every support, on all sheets; with load_transfer 'surface' a
        support that holds no rotation (a roller) acts on the bottom sheet."""
        sheets = "bottom" if self.load_transfer == "surface" and "theta" not in self.holds else "all"
        return tuple(Constraint(s, self.holds, sheets) for s in self.ends(beam))

    def point_loads(self, beam: Beam, loads: Loads) -> tuple[PointLoad, ...]:
        """Every point force at load factor 1, including a cantilever's tip force and a machine's noses."""
        return loads.points


@dataclass(frozen=True)
class Cantilever(Support):
    """All sheets clamped at s = 0, free at s = L (the default)."""

    type = "cantilever"
    holds = ("w", "theta", "u")
    cantilevered = True
    large_geometry = True

    def check(self, beam: Beam, loads: Loads) -> None:
        if loads.force:
            raise InputError("load.force", "is the machine force of a three- or four-point bending test; for a "
                             "cantilever give load.tip_force")
        _check_points(loads, 0.0, beam.length)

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

    def overhangs(self, beam: Beam) -> tuple[float, float]:
        a, b = self.ends(beam)
        return a, beam.length - b

    def clamps(self, beam: Beam) -> Support:
        return Clamped(span=self.span_of(beam))

    def check(self, beam: Beam, loads: Loads) -> None:
        if self.span_of(beam) > beam.length * (1 + LENGTH_TOLERANCE):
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


@dataclass(frozen=True)
class Clamped(SimplySupported):
    """Both supports clamp all sheets (w, θ and u held at s = a and s = L − a)."""

    type = "clamped"
    holds = ("w", "theta", "u")
    #: the support moments at s = a and s = b (N·mm); an axial load would be a third (not represented)
    redundants = ("M_a", "M_b")

    def clamps(self, beam: Beam) -> Support:
        return self


@dataclass(frozen=True)
class ThreePointBending(SimplySupported):
    """Two rollers `span` apart, the machine force `load.force` (N, along y) at mid-span."""

    type = "three_point"

    def noses(self, beam: Beam) -> tuple[float, ...]:
        return (beam.length / 2,)

    def check(self, beam: Beam, loads: Loads) -> None:
        if self.span_of(beam) > beam.length * (1 + LENGTH_TOLERANCE):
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

