"""The continuum layer jamming model (CLJM) of the paper: section law, normal stress, incremental solver."""

from ..capabilities import REGIMES, Capabilities, Claim
from ..models import Model
from .options import CljmOptions
from .section import SectionLaw
from .solver import solve

#: before first slip every formulation is the elastic solid stack
_JAMMED = Claim(frozenset({"full jamming"}), "docs/VALIDATION.md, 'Which model to trust': all models agree within a "
                "fraction of a percent before first slip (and tests/test_cljm.py against closed forms)")
_TWO_SUPPORTS = frozenset({"cantilever", "three_point", "simply_supported", "clamped"})
CAPABILITIES = Capabilities(
    large_geometry=frozenset({"cantilever"}), curved=frozenset({"cantilever"}),
    contact_laws=frozenset({"vacuum", "curvature"}), curvature_cycles=False, speed=0, auto=True,
    trust=(
        _JAMMED,
        Claim(frozenset(REGIMES), "docs/VALIDATION.md (FEA and experiment cases: finite-n within about 1 % of the "
              "layer-wise model through every regime; cycles: tests/test_consistent_vs_layers.py; three-point and "
              "clamped beams: tests/test_planner.py)", supports=_TWO_SUPPORTS, geometries=frozenset({"small"}),
              variant=(("formulation", "finite_n"),), requires=frozenset({"single_force", "straight"}),
              excludes=frozenset({"overhangs"})),
        Claim(frozenset(REGIMES), "docs/VALIDATION.md, 'Large deflections': finite-n with the curvature law within "
              "2.1 % of the layer-wise model with it", supports=frozenset({"cantilever"}),
              geometries=frozenset({"large"}), variant=(("formulation", "finite_n"), ("contact_pressure", "curvature"),
                                                        ("shear_measure", ("auto", "outboard"))),
              requires=frozenset({"single_force", "straight"})),
        Claim(frozenset({"full jamming", "half slipping"}), "docs/VALIDATION.md: the continuum formulation in half "
              "slipping for many layers", supports=_TWO_SUPPORTS, geometries=frozenset({"small"}),
              variant=(("formulation", "continuum"),), requires=frozenset({"single_force", "straight"}),
              excludes=frozenset({"overhangs"})),
    ),
    limits="past first slip the continuum section law holds under one point force at a cantilever's tip or at "
           "mid-span between two supports without overhangs (off-centre forces −24 … +198 %, four-point bending "
           "−58 %, overhangs +140 … +220 %, a distributed load +300 %: docs/cljm.md), and in large geometry with the "
           "curvature contact law and the outboard shear measure (the vacuum law alone: up to +49 %, "
           "docs/VALIDATION.md)")
MODEL = Model("cljm", CljmOptions, solve, "the paper's continuum layer jamming model (fast, analytical)",
              CAPABILITIES)

__all__ = ["MODEL", "CljmOptions", "SectionLaw", "solve"]
