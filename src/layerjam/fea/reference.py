"""The FE reference past slip in large deflection (issue 21): the `calculix` model in NLGEOM under displacement
control with the film over the stepped free end and u_z held on every node (a 2D model), beside the layer-wise
model with the vacuum and the curvature contact laws (a cantilever with one tip force).

`compare(problem, loads, profile_loads)` returns the rows of a verdict table, for `benchmarks/bench_fea_contact.py`
or a validation report. The FE may stop before the end of the path (docs/fea.md, "Past slip in large deflection");
the rows then end where it stopped.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import SolverError
from ..layers import LayersOptions
from ..problem import Problem
from ..result import Result
from .options import FeaOptions

#: the FE settings of the reference (2 mm elements, the film is the default free end in large geometry; u_z held on
#: every node: with the slab's face free the NLGEOM runs stop before full slip, docs/fea.md)
OPTIONS = FeaOptions(mesh_size=2.0, geometry="large", control="displacement", out_of_plane="held", time_limit=3600)
#: stations (mm) of the contact-pressure profiles (node columns of 2 and 4 mm meshes of the FEA case, off the clamp)
STATIONS = (4.0, 12.0, 20.0, 32.0)


@dataclass
class Comparison:
    """`rows`: (load N, FE tip deflection mm, FE share of slipping contact nodes, layers vacuum mm, layers curvature
    mm); `profiles`: (load N, station s mm, FE p_c/p mean, min, max over the interfaces, curvature law's p_k/p mean
    over the interfaces); `stopped_at` (N, the FE's last load), `error` (ccx's message, "" if the path was
    completed), `seconds` (FE run time); `fe` and `laws` (law -> Result): the solves compared."""

    rows: list[tuple[float, float, float, float, float]] = field(default_factory=list)
    profiles: list[tuple[float, float, float, float, float, float]] = field(default_factory=list)
    stopped_at: float = 0.0
    error: str = ""
    seconds: float = 0.0
    fe: Result | None = None
    laws: dict[str, Result] = field(default_factory=dict)


def fe_reference(problem: Problem, options: FeaOptions = OPTIONS):
    """The FE result (up to where ccx got), ccx's message if it stopped early, run time (s)."""
    from . import solve  # the package's solve, imported here to avoid a cycle

    start = time.perf_counter()
    try:
        result, error = solve(problem, options), ""
    except SolverError as stop:
        result, error = stop.partial, stop.reason
    return result, error, time.perf_counter() - start


def compare(problem: Problem, loads: tuple[float, ...], profile_loads: tuple[float, ...],
            options: FeaOptions = OPTIONS) -> Comparison:
    """The FE reference and `layers` (large geometry, both contact laws) at `loads` (N, those the FE reached, plus
    its last load), and the contact pressure at `profile_loads` (N; the nearest FE increments)."""
    from .. import solve

    fe, error, seconds = fe_reference(problem, options)
    if fe is None:
        return Comparison(error=error, seconds=seconds)
    full = abs(problem.point_loads[0].force[1])
    reached = [a for a in profile_loads if a <= fe.load[-1] + 1e-9] or [float(fe.load[-1])]
    index = [int(np.argmin(abs(fe.load - a))) for a in reached]
    profiled = dataclasses.replace(problem, profile_load_factors=tuple(sorted({round(float(fe.load[i]) / full, 6)
                                                                            for i in index})))
    laws = {law: solve(profiled, "layers", LayersOptions(geometry="large", contact_pressure=law))
            for law in ("vacuum", "curvature")}
    out = Comparison(stopped_at=float(fe.load[-1]), error=error, seconds=seconds, fe=fe, laws=laws)
    slip = fe.extras["slip_fraction"].mean(axis=1)
    for a in [a for a in loads if a < fe.load[-1] - 1e-9] + [float(fe.load[-1])]:
        share = float(slip[int(np.argmin(abs(fe.load - a)))])
        vacuum, curvature = (float(np.interp(a, laws[k].load, laws[k].deflection)) for k in ("vacuum", "curvature"))
        out.rows.append((a, float(np.interp(a, fe.load, fe.deflection)), share, vacuum, curvature))
    cp, p, curved = fe.extras["contact_pressure"], problem.pressure, laws["curvature"]
    for i in index:
        k = int(np.argmin(abs(curved.load_factor * full - fe.load[i])))
        for s in (s for s in STATIONS if s <= problem.beam.length):
            j = int(np.argmin(abs(cp["s"] - s)))
            values = cp["pressure"][i][:, j] / p
            law = float(np.mean([np.interp(cp["s"][j], curved.s, pk) for pk in curved.extras["pressure"][k]])) / p
            out.profiles.append((float(fe.load[i]), float(cp["s"][j]), float(values.mean()), float(values.min()),
                                 float(values.max()), law))
    return out
