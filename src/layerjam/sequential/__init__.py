"""The sequential-slip model of Caruso et al. (Int. J. Mech. Sci. 251, 108325, 2023) for three-point bending."""

from ..models import Model
from .events import deflection_increments, event_shears, stage_inertias
from .options import SequentialOptions
from .solver import solve

MODEL = Model("sequential", SequentialOptions, solve, "Caruso et al. 2023 sequential slip of symmetric interface "
              "pairs (analytical, three-point bending and the tip-loaded cantilever, even n)")

__all__ = ["MODEL", "SequentialOptions", "deflection_increments", "event_shears", "solve", "stage_inertias"]
