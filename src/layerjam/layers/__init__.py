"""The layer-wise stick–slip model: n Euler–Bernoulli layers sharing one deflection w(s), each with its own
axial displacement u_i(s), coupled at the n − 1 interfaces by elastic–perfectly-plastic friction (stick
stiffness k_t, cap μ·p), solved by Newton–Raphson with a return mapping along any load path (docs/layers.md).

Result extras (nodes = the element nodes, `Result.s`):
- `interface_y` (n − 1,), `layer_y` (n,): heights of the interfaces and layer centroids, mm;
- `slip` (steps, n − 1, nodes): total slip g_k = u_{k+1} − u_k + δ·w' of each interface, mm;
- `tau` (steps, n − 1, nodes): interface shear traction, MPa, signed so that ∫τ·b dy = Q;
- `slipping` (steps, n − 1, nodes): whether each interface point is at its friction capacity;
- `layer_N`, `layer_Q`, `layer_M` (steps, n, nodes): axial force (N), shear force (N) and own bending moment
  (N·mm) of each layer;
- `layer_sigma` (steps, n, 2, nodes): axial stress at the bottom (0) and top (1) of each layer, MPa;
- `elastic_energy`, `external_work` (steps,): stored elastic energy and work of the loads, N·mm.
"""

from ..capabilities import REGIMES, Capabilities, Claim
from ..models import Model
from .options import LayersOptions
from .solver import solve

#: the supports on whose rollers the stack slides in large geometry (layers/rollers.py)
ROLLERS = frozenset({"three_point", "four_point", "simply_supported"})
CAPABILITIES = Capabilities(
    large_geometry=frozenset({"cantilever", *ROLLERS}),
    large_loads=frozenset({"tip_force", "tip_moment", "distributed", "force", "point_forces"}), large_rollers=ROLLERS,
    large_unpressed=False,  # free sheets in large geometry: its Newton does not converge (tests/test_caveats.py)
    contact_laws=frozenset({"vacuum", "curvature"}), surface=True, speed=1, auto=True, reference=True,
    trust=(
        Claim(frozenset(REGIMES), "docs/VALIDATION.md: the reference in small deflections, within 0.3 % of "
              "independent references (OpenSees) on cantilevers, three- and four-point bending, overhangs and "
              "clamped beams", geometries=frozenset({"small"})),
        Claim(frozenset({"full jamming"}), "tests/test_layers_large.py: the elastica in the stuck and frictionless "
              "limits", supports=frozenset({"cantilever"}), geometries=frozenset({"large"})),
        Claim(frozenset(REGIMES), "docs/VALIDATION.md, 'Large deflections': the reference there, with the curvature "
              "law (an outside contact FE check agrees within 1 % past slip, issue 21)",
              supports=frozenset({"cantilever"}), geometries=frozenset({"large"}),
              variant=(("contact_pressure", "curvature"),)),
        Claim(frozenset({"full jamming"}), "tests/test_layers_rollers.py::test_jammed_and_frictionless_stacks_are_"
              "the_elastica_of_a_strip_sliding_over_rollers: the elastica of a strip sliding over frictionless "
              "rollers in the stuck and frictionless limits (≤ 0.5 %)", supports=ROLLERS,
              geometries=frozenset({"large"})),
        Claim(frozenset(REGIMES), "tests/test_layers_rollers.py::test_small_rotations_equal_the_small_geometry_model_"
              "through_slip (three-, four-point bending, an off-centre force, ≤ 0.5 % of the small-deflection "
              "reference) and ::test_caruso_strips_match_small_geometry_at_small_loads_and_soften_past_slip; the "
              "curvature law as on the cantilever", supports=ROLLERS, geometries=frozenset({"large"}),
              variant=(("contact_pressure", "curvature"),)),
    ))
MODEL = Model("layers", LayersOptions, solve,
              "layer-wise stick–slip FE model: n real layers, friction interfaces, any load path", CAPABILITIES)

__all__ = ["MODEL", "LayersOptions", "solve"]
