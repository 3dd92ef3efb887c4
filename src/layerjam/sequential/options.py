"""Options of the sequential-slip model (docs/peers.md)."""

from __future__ import annotations

from dataclasses import dataclass

from ..options import check_options, option


@dataclass(frozen=True)
class SequentialOptions:
    """Options of model "sequential", the sequential slip of symmetric interface pairs of Caruso et al. 2023
    (three-point bending and the tip-loaded cantilever, even n): how the overhangs act after the first slip,
    the plane-strain modulus and its Poisson ratio, the stations along s and the written steps; no units.

    Pass it to `layerjam.solve(problem, "sequential", SequentialOptions(overhangs="supports"))`, or the keys as
    a dict or as the case file's [solver] table; `layerjam options sequential` lists every field."""

    overhangs: str = option("clamps", "three-point bending after the first slip: 'clamps' treats the stuck overhangs "
                            "as clamps (mid-span stiffness 192·E·I/S³, the paper's model); 'supports' keeps simple "
                            "supports (48·E·I/S³, the lower bound of the authors' earlier paper); the cantilever has "
                            "no overhangs and ignores it", choices=("clamps", "supports"))
    plane_strain: bool = option(False, "use the plane-strain modulus E/(1 − ν²) as the paper did; default off: the "
                                "beam's E, as in the other models", kind=bool)
    poisson_ratio: float = option(0.3, "ν of the plane-strain modulus (used only with plane_strain = true)",
                                  low=0.0, high=0.499)
    sections: int = option(401, "number of evenly spaced stations along s for the deflection line (the supports, "
                           "the load point and the output stations are added)", integer=True, low=3, high=200001)
    points: int = option(4, "evenly spaced steps added inside each leg of the load path besides the slip events "
                         "(the curve is linear between events: they add rows, not accuracy)",
                         integer=True, low=0, high=100000)

    def __post_init__(self):
        check_options(self)
