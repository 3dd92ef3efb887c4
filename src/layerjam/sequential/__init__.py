"""The sequential-slip model of Caruso et al. (Int. J. Mech. Sci. 251, 108325, 2023) for three-point bending."""

from ..capabilities import Capabilities, Claim
from ..models import Model
from .events import deflection_increments, event_shears, stage_inertias
from .options import SequentialOptions
from .solver import solve

CAPABILITIES = Capabilities(
    supports=frozenset({"three_point", "cantilever"}), loads=frozenset({"force", "tip_force"}), cycles=False,
    axial=False, trust=(Claim(frozenset({"full jamming"}), "before first slip it is the elastic solid beam "
                              "(tests/test_sequential.py)", geometries=frozenset({"small"})),))
MODEL = Model("sequential", SequentialOptions, solve, "Caruso et al. 2023 sequential slip of symmetric interface "
              "pairs (analytical, three-point bending and the tip-loaded cantilever, even n)", CAPABILITIES)

__all__ = ["MODEL", "SequentialOptions", "deflection_increments", "event_shears", "solve", "stage_inertias"]
