"""The classic bounds of layer jamming: the jammed and unjammed beams and the bilinear curve between them."""

from ..models import Model
from .options import ClassicOptions
from .solver import solve

MODEL = Model("classic", ClassicOptions, solve, "the classic jammed/unjammed bounds and their bilinear curve "
              "(analytical, every support)")

__all__ = ["MODEL", "ClassicOptions", "solve"]
