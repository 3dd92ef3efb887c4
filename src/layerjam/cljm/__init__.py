"""The continuum layer jamming model (CLJM) of the paper: section law, normal stress, incremental solver."""

from ..models import Model
from .options import CljmOptions
from .section import SectionLaw
from .solver import solve

MODEL = Model("cljm", CljmOptions, solve, "the paper's continuum layer jamming model (fast, analytical)")

__all__ = ["MODEL", "CljmOptions", "SectionLaw", "solve"]
