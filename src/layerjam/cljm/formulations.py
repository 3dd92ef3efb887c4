"""The formulations the CLJM solver can use (the protocol `Formulation`, responses.py: the paper's tangent law,
the consistent and finite-n secant laws; curvature.py: the latter two with the curvature contact law) and `make`,
the choice among them by the options."""

from __future__ import annotations

from ..contact import ContactLaw
from ..errors import UnsupportedFeatureError
from .curvature import CurvatureContinuumFormulation, CurvatureDiscreteFormulation
from .responses import (
    ConsistentFormulation,
    DiscreteFormulation,
    Formulation,
    PaperFormulation,
    eq10_profiles,
)
from .section import SectionLaw

__all__ = ["ConsistentFormulation", "CurvatureContinuumFormulation", "CurvatureDiscreteFormulation",
           "DiscreteFormulation", "Formulation", "PaperFormulation", "eq10_profiles", "make"]


def make(problem, options):
    """The formulation selected by the options."""
    section = SectionLaw.of(problem)
    E = problem.beam.youngs_modulus
    if options.formulation == "paper":
        tolerance = max(options.slip_step * section.delta, options.slip_step_floor * problem.beam.height)
        return PaperFormulation(section, E, options.inertia or "paper", options.step_rule == "trapezoid", tolerance)
    contact = ContactLaw.of(problem, options.contact_pressure)
    if contact.curved:
        if not problem.is_monotonic:
            raise UnsupportedFeatureError("cljm", "contact_pressure = 'curvature' on a load path with a reversal",
                                          "give a monotonic load.path or use model = 'layers'")
        if options.discrete_layers:
            return CurvatureDiscreteFormulation(section, E, contact)
        return CurvatureContinuumFormulation(section, E, contact)
    if options.discrete_layers:
        return DiscreteFormulation(section, E)
    return ConsistentFormulation(section, E)
