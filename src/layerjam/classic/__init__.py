"""The classic bounds of layer jamming: the jammed and unjammed beams and the bilinear curve between them."""

from ..capabilities import Capabilities, Claim
from ..models import Model
from .options import ClassicOptions
from .solver import solve

CAPABILITIES = Capabilities(trust=(Claim(frozenset({"full jamming"}), "the jammed bound is the elastic solid beam "
                                         "(tests/test_classic.py)", geometries=frozenset({"small"})),))
MODEL = Model("classic", ClassicOptions, solve, "the classic jammed/unjammed bounds and their bilinear curve "
              "(analytical, every support)", CAPABILITIES)

__all__ = ["MODEL", "ClassicOptions", "solve"]
