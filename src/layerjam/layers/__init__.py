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

from ..models import Model
from .capabilities import CAPABILITIES
from .options import LayersOptions
from .run import solve

MODEL = Model("layers", LayersOptions, solve,
              "layer-wise stick–slip FE model: n real layers, friction interfaces, any load path", CAPABILITIES)

__all__ = ["MODEL", "LayersOptions", "solve"]
