"""Options of the classic model (docs/peers.md)."""

from __future__ import annotations

from dataclasses import dataclass

from ..options import check_options, option


@dataclass(frozen=True)
class ClassicOptions:
    """Options of model "classic", the jammed (one solid section) and unjammed (n free sheets) bounds and their
    bilinear curve: where the deflection line is sampled (`sections` stations along s) and how many steps are
    written between the slip events (`points`); no units.

    Pass it to `layerjam.solve(problem, "classic", ClassicOptions(points=10))`, or the keys as a dict or as the
    case file's [solver] table; `layerjam options classic` lists every field with its default and meaning."""

    sections: int = option(401, "number of evenly spaced stations along s for the deflection line (the supports, "
                           "loads and output stations are added); the line is integrated by the trapezoidal rule, "
                           "relative error about 1e-5 at 401", integer=True, low=3, high=200001)
    points: int = option(4, "evenly spaced steps added inside each leg of the load path besides the slip events "
                         "(the curve is linear between events: they add rows to curve.csv and fields.csv, not "
                         "accuracy)", integer=True, low=0, high=100000)

    def __post_init__(self):
        check_options(self)
