"""Options of the layer-wise stick–slip model (docs/layers.md)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..options import check_options, option
from ..problem import Problem
from .mesh import automatic_elements

#: default stick stiffness k_t = AUTO_STICK_FACTOR·E/δ (N/mm³) when `stick_stiffness` is 0
AUTO_STICK_FACTOR = 100.0
#: `elements = 0` (automatic): the fewest elements, at least AUTO_ELEMENTS, whose mesh error bound (l_e/(2a))² is at
#: most AUTO_MESH_ERROR (`mesh.automatic_elements`; docs/layers.md, "Mesh convergence"); the floor resolves the slip
#: fronts (Caruso's strip at 9 N: 100 / 200 / 400 elements −0.33 / +0.42 / +0.25 % from 1600)
AUTO_ELEMENTS, AUTO_MESH_ERROR = 200, 2e-3


@dataclass(frozen=True)
class LayersOptions:
    """Options of model "layers", the layer-wise stick–slip model: n Euler–Bernoulli sheets joined by
    elastic–perfectly-plastic friction interfaces, any load path: the geometry (small, large, auto), the contact
    law, the interface stick stiffness (N/mm³), the mesh (elements along s), the load steps and the Newton
    controls. Pass it to `layerjam.solve(problem, "layers", LayersOptions(elements=400))`, or the keys as a dict or
    as the case file's [solver] table; `layerjam options layers` lists every field with its default and meaning."""

    geometry: str = option("small", "'small' (the default of this options object): linear kinematics, loads on "
                           "the initial shape; 'large': finite rotations of the shared centre line (cantilever); "
                           "'auto': large where the model has it (a cantilever without load.point_forces), small "
                           "elsewhere, as in every model — what a case file, the command line and lj.solve use when "
                           "the key is not given (layerjam.planner)", choices=("small", "large", "auto"))
    contact_pressure: str = option("vacuum", "interface pressure of the friction limit: 'vacuum' (μ·p) or "
                                   "'curvature' (μ·max(p_k, 0), p_k from the curved sheets' equilibrium)",
                                   choices=("vacuum", "curvature"))
    stick_stiffness: float = option(0.0, "k_t, interface shear stiffness per unit area while it sticks, N/mm³; "
                                    f"0 = automatic, {AUTO_STICK_FACTOR:g}·E/δ", low=0.0,
                                    dimension="stiffness_per_area")
    elements: int = option(0, "number of beam elements along s; 0 = automatic: in small geometry the fewest "
                           f"(at least {AUTO_ELEMENTS}) whose mesh error bound (l_e/(2a))² is at most "
                           f"{AUTO_MESH_ERROR:g}, a the shortest shear span; {AUTO_ELEMENTS} in large geometry",
                           integer=True, low=0, high=100000)
    steps: int = option(50, "initial number of load steps per segment of load.path", integer=True, low=1)
    max_iterations: int = option(100, "largest number of Newton iterations in one load step before it is cut",
                                 integer=True, low=1)
    tolerance: float = option(1e-8, "Newton tolerance: residual norm relative to the norm of the load vector "
                              "at load factor 1", low=0.0, low_open=True, high=1e-2)
    max_cuts: int = option(12, "largest number of successive halvings of a load step before the solver stops",
                           integer=True, low=0, high=60)

    def __post_init__(self):
        check_options(self)

    def element_count(self, problem: Problem) -> int:
        """Elements along s: `elements`, or the automatic count of `problem` when it is 0 (neither mesh has a chord
        mode: the co-rotational one's error is 6e-6 with 200 elements whatever n, docs/layers.md)."""
        if self.elements or self.resolved(problem).geometry == "large":
            return self.elements or AUTO_ELEMENTS
        return automatic_elements(problem, AUTO_MESH_ERROR, AUTO_ELEMENTS)

    def resolved(self, problem: Problem) -> LayersOptions:
        """These options with geometry 'auto' resolved for `problem` by the declared capabilities (the planner's
        rule)."""
        if self.geometry != "auto":
            return self
        from ..capabilities import features
        from .capabilities import CAPABILITIES

        large = CAPABILITIES.refusal(features(problem), "large") is None
        return dataclasses.replace(self, geometry="large" if large else "small")

    @property
    def label(self) -> str:
        return f"layers:{self.geometry}"
