"""What each model solves and where the validation report trusts it, as data the planner and every front end read.

A model declares its `Capabilities` (supports, geometries, loads, contact laws, load paths) and its `Claim`s of
trust (the regimes, supports and load kinds where docs/VALIDATION.md shows it right, with the evidence). The problem
side is `features(problem)`: the facts about a case that capabilities and claims are written against. Nothing here
solves anything; `planner` decides with it, `compare` marks ✓ with it, and advice names only what a case accepts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .states import STATE_NAMES

#: every section state, in order of slip
REGIMES = tuple(STATE_NAMES.values())
ALL_SUPPORTS = frozenset({"cantilever", "three_point", "four_point", "simply_supported", "clamped"})
#: load kinds a case file can give (keys of [load])
ALL_LOADS = frozenset({"tip_force", "tip_moment", "point_forces", "distributed", "force"})


@dataclass(frozen=True)
class Features:
    """The facts about a problem that capabilities and trust are declared against.

    `support`: the support's case-file name; `loads`: the load kinds given; `single_force`: one point force at
    the tip of a cantilever or at mid-span between two supports, and no distributed load — the loads the
    continuum section law is validated for (tests/test_planner.py: a cantilever's force at 3/4 of its length is
    +198 % off past slip, a simply supported beam's at 3/10 of its span −24 %, four-point bending −58 %);
    `overhangs`: the beam reaches beyond its two supports; `cyclic`: the path
    reverses; `straight`: no initial curvature; `shear_free`: no load makes a shear force (a tip moment alone);
    `surface`: supports and noses act on single sheets; `axial`: a load along x; `unpressed`: p = 0;
    `frictionless`: μ = 0 (nothing is pressed into a friction limit, so the contact law does not matter)."""

    support: str
    loads: frozenset[str]
    single_force: bool
    overhangs: bool
    cyclic: bool
    straight: bool
    shear_free: bool
    surface: bool
    axial: bool
    unpressed: bool
    frictionless: bool


def features(problem) -> Features:
    """The `Features` of `problem`."""
    beam, loads, support = problem.beam, problem.loads, problem.support
    kinds = {name for name, given in (("tip_force", loads.tip_force != (0.0, 0.0)), ("tip_moment", loads.tip_moment),
                                      ("point_forces", loads.points), ("distributed", loads.has_distributed),
                                      ("force", loads.force)) if given}
    places = {p.at for p in problem.point_loads}
    ends = support.ends(beam)
    overhangs = support.has_overhangs(beam)
    where = beam.length if support.cantilevered else (ends[0] + ends[-1]) / 2  # the tip, or mid-span
    central = len(places) == 1 and abs(next(iter(places)) - where) <= 1e-9 * beam.length
    return Features(
        support=support.type, loads=frozenset(kinds),
        single_force=not loads.has_distributed and central,
        overhangs=overhangs, cyclic=not problem.is_monotonic, straight=beam.is_straight,
        shear_free=not problem.point_loads and not loads.has_distributed,
        surface=support.load_transfer == "surface",
        axial=any(p.force[0] != 0 for p in problem.point_loads) or (
            not callable(loads.distributed) and loads.distributed[0] != 0),
        unpressed=problem.pressure == 0, frictionless=beam.friction == 0)


@dataclass(frozen=True)
class Claim:
    """A regime of trust: the model (with `variant`: options with one value or one of several, e.g.
    formulation = "finite_n", if given) is right in
    `regimes` on `supports` in `geometries`, on problems with every feature flag of `requires` true and none of
    `excludes` ('single_force', 'overhangs', 'cyclic', 'straight', 'shear_free', 'surface', 'axial'), as
    `evidence` (a row or figure of docs/VALIDATION.md or a test) shows."""

    regimes: frozenset[str]
    evidence: str
    supports: frozenset[str] = ALL_SUPPORTS
    geometries: frozenset[str] = frozenset({"small", "large"})
    variant: tuple[tuple[str, str | tuple[str, ...]], ...] = ()
    requires: frozenset[str] = frozenset()
    excludes: frozenset[str] = frozenset()

    def covers(self, facts: Features, options, geometry: str) -> bool:
        """Whether this claim applies to a problem with `facts`, solved with `options` in `geometry`."""
        return (facts.support in self.supports and geometry in self.geometries
                and all(getattr(options, key, None) in (value if isinstance(value, tuple) else (value,))
                        for key, value in self.variant)
                and all(getattr(facts, flag) for flag in self.requires)
                and not any(getattr(facts, flag) for flag in self.excludes))


@dataclass(frozen=True)
class Capabilities:
    """What a model solves at all: `supports`; `large_geometry`, the supports it has large geometry for,
    `large_loads`, the load kinds it takes there, and whether it takes pressure 0 there (`large_unpressed`);
    `large_rollers`, the supports of `large_geometry` over whose rollers the stack slides (it needs overhangs there,
    and shared load transfer);
    `loads`, the load kinds; `curved`, the supports on which it takes an initially curved beam (in small geometry
    too unless `curved_small` is False); `contact_laws`,
    and whether the curvature law follows reversals
    (`curvature_cycles`); whether it follows load paths with reversals (`cycles`), pressure 0 (`unpressed`),
    single-sheet load transfer (`surface`), axial forces (`axial`); `speed` (0 ms, 1 seconds, 2 minutes), whether
    `model = "auto"` may pick it (`auto`) and whether it is a reference of the validation report (`reference`,
    preferred as the reference of `layerjam compare`); `trust`, its claims; `limits`, one sentence on where it is
    not trusted and why, for the advice."""

    supports: frozenset[str] = ALL_SUPPORTS
    large_geometry: frozenset[str] = frozenset()
    large_loads: frozenset[str] = ALL_LOADS
    large_unpressed: bool = True
    large_rollers: frozenset[str] = frozenset()
    loads: frozenset[str] = ALL_LOADS
    curved: frozenset[str] = frozenset()
    curved_small: bool = True
    contact_laws: frozenset[str] = frozenset({"vacuum"})
    curvature_cycles: bool = True
    cycles: bool = True
    unpressed: bool = True
    surface: bool = False
    axial: bool = True
    speed: int = 0
    auto: bool = False
    reference: bool = False
    trust: tuple[Claim, ...] = field(default_factory=tuple)
    limits: str = ""

    def refusal(self, facts: Features, geometry: str, contact: str | None = None) -> str | None:
        """Why a model with these capabilities cannot solve a problem with `facts` in `geometry` with contact law
        `contact` (a phrase for 'does not support …'), or None if it can."""
        if facts.support not in self.supports:
            return f"support.type = '{facts.support}'"
        if geometry == "large" and facts.support not in self.large_geometry:
            return f"geometry = 'large' with support.type = '{facts.support}'"
        if geometry == "large" and facts.support in self.large_rollers and not facts.overhangs:
            return "geometry = 'large' on two supports without overhangs (the stack would slide off its rollers)"
        if geometry == "large" and facts.support in self.large_rollers and facts.surface:
            return "geometry = 'large' with support.load_transfer = 'surface'"
        extra = sorted(facts.loads - self.loads)
        if extra:
            return f"load.{extra[0]}"
        extra = sorted(facts.loads - self.large_loads) if geometry == "large" else []
        if extra:
            return f"geometry = 'large' with load.{extra[0]}"
        if geometry == "large" and facts.unpressed and not self.large_unpressed:
            return "geometry = 'large' with load.pressure = 0"
        if not facts.straight and facts.support not in self.curved:
            return f"an initially curved beam with support.type = '{facts.support}'"
        if not facts.straight and geometry == "small" and not self.curved_small:
            return "an initially curved beam in geometry = 'small'"
        if contact is not None and contact not in self.contact_laws:
            return f"contact_pressure = '{contact}'"
        if contact == "curvature" and facts.cyclic and not self.curvature_cycles and not facts.frictionless:
            return "contact_pressure = 'curvature' on a load path with a reversal"
        if facts.cyclic and not self.cycles:
            return "a load path with reversals"
        if facts.surface and not self.surface:
            return "support.load_transfer = 'surface'"
        if facts.axial and not self.axial:
            return "axial forces"
        if facts.unpressed and not self.unpressed:
            return "load.pressure = 0"
        return None

    def trusted_regimes(self, facts: Features, options, geometry: str) -> frozenset[str]:
        """The regimes in which a claim trusts the model on a problem with `facts` (with `options`, `geometry`)."""
        out: set[str] = set()
        for claim in self.trust:
            if claim.covers(facts, options, geometry):
                out |= claim.regimes
        return frozenset(out)

    def evidence(self, facts: Features, options, geometry: str, regime: str) -> str | None:
        """The evidence of the first claim that trusts the model in `regime` on this problem, or None."""
        for claim in self.trust:
            if regime in claim.regimes and claim.covers(facts, options, geometry):
                return claim.evidence
        return None
