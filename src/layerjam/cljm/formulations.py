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
        form = (CurvatureDiscreteFormulation if options.discrete_layers else CurvatureContinuumFormulation)(
            section, E, contact)
    else:
        form = (DiscreteFormulation if options.discrete_layers else ConsistentFormulation)(section, E)
    # a jump's work is the midpoint rule in the load factor: exact where the displacements are linear in it (small
    # geometry); in large geometry the energy balance keeps the plain steps (jumps moved the dissipated energy of a
    # cycle by 2.6e-4)
    form.jumps = options.geometry == "small" or not options.wants_energy(problem)
    return form
