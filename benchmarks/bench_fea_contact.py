"""The FE reference in large deflection past slip (issue 21): CalculiX NLGEOM under displacement control with the
film over the stepped free end, beside the layer-wise model with the vacuum and the curvature contact laws.

    python benchmarks/bench_fea_contact.py [case ...]      # cases: fea_n10 fea_n25 experiment outside_n4 outside_n8

Prints, per case, the tip deflection (mm) along the load from the three models with the FE's share of slipping
contact nodes, then the contact pressure p_c/p along the beam at three loads (FE: mean and range over the
interfaces; the curvature law's p_k/p: mean), and the FE's stopping point and run time. Minutes per case (n = 25 and
the experiment: tens of minutes on a shared core).
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

import layerjam as lj
from layerjam.errors import SolverError
from layerjam.fea import FeaOptions
from layerjam.layers import LayersOptions


def outside(layers: int, **fields) -> lj.Problem:
    """The outside check's stack: L 60, b 15, h 4 mm, E 1000 MPa, μ 0.4, p 80 kPa, tip force to 2 N."""
    beam = lj.Beam(length=60.0, width=15.0, height=4.0, layers=layers, youngs_modulus=1000.0, friction=0.4)
    return lj.Problem(beam=beam, pressure=0.08, loads=lj.Loads((0.0, -2.0)), **fields)


CASES = {  # problem, loads of the table (N), three loads of the pressure profiles (N)
    "fea_n10": (lambda: lj.paper_fea(layers=10, tip_force=5.5), (3.0, 3.5, 4.0, 4.25, 4.5, 4.75), (4.0, 4.5, 4.75)),
    "fea_n25": (lambda: lj.paper_fea(layers=25, tip_force=5.5), (3.0, 3.5, 4.0, 4.25, 4.5, 4.75), (4.0, 4.5, 4.75)),
    "experiment": (lambda: lj.paper_experiment(tip_force=4.0), (1.0, 2.0, 2.2, 2.3, 2.35), (2.2, 2.3, 2.35)),
    "outside_n4": (lambda: outside(4), (1.0, 1.2, 1.4, 1.6, 1.8, 1.9), (1.4, 1.6, 1.9)),
    "outside_n8": (lambda: outside(8), (1.0, 1.2, 1.4, 1.6, 1.8, 1.9), (1.4, 1.6, 1.9)),
}
STATIONS = (2.0, 10.0, 20.0, 30.0)


def fe_run(problem: lj.Problem):
    """The FE curve (possibly stopped early), its error message and run time (s)."""
    start = time.perf_counter()
    try:
        result, error = lj.solve(problem, "calculix", FeaOptions(mesh_size=2.0, geometry="large",
                                                                   control="displacement", time_limit=3600)), ""
    except SolverError as stop:
        result, error = stop.partial, str(stop).split(":")[-2].strip()
    return result, error, time.perf_counter() - start


def report(name: str) -> None:
    make, loads, profile_loads = CASES[name]
    problem = make()
    fe, error, seconds = fe_run(problem)
    full = abs(problem.point_loads[0].force[1])
    reached = [a for a in profile_loads if a <= fe.load[-1] + 1e-9] or [float(fe.load[-1])]
    fe_index = [int(np.argmin(abs(fe.load - a))) for a in reached]
    levels = tuple(sorted({round(float(fe.load[i]) / full, 6) for i in fe_index}))
    profiled = dataclasses.replace(problem, profile_load_factors=levels)
    laws = {law: lj.solve(profiled, "layers", LayersOptions(geometry="large", contact_pressure=law))
            for law in ("vacuum", "curvature")}
    print(f"\n## {name}: FE stopped at {fe.load[-1]:.3f} N ({error or 'end of path'}), {seconds:.0f} s, "
          f"{fe.info['increments']} increments")
    print("| load (N) | FE | slipping | vacuum | curvature | FE − vac | FE − curv |")
    print("|---|---|---|---|---|---|---|")
    slip = fe.extras["slip_fraction"].mean(axis=1)
    for a in [a for a in loads if a <= fe.load[-1] + 1e-9] + [float(fe.load[-1])]:
        d = float(np.interp(a, fe.load, fe.deflection))
        share = float(slip[int(np.argmin(abs(fe.load - a)))])
        vac, cur = (float(np.interp(a, laws[k].load, laws[k].deflection)) for k in ("vacuum", "curvature"))
        print(f"| {a:.3f} | {d:.4f} | {share:.0%} | {vac:.4f} | {cur:.4f} | {d / vac - 1:+.1%} | {d / cur - 1:+.1%} |")
    cp, p = fe.extras["contact_pressure"], problem.pressure
    curvature = laws["curvature"]
    print("\ncontact pressure p_c/p: FE mean [min, max] over interfaces | curvature law p_k/p mean")
    for i in fe_index:
        k = int(np.argmin(abs(curvature.load_factor * full - fe.load[i])))
        cells = []
        for s in STATIONS:
            if s > problem.beam.length:
                continue
            j = int(np.argmin(abs(cp["s"] - s)))
            values = cp["pressure"][i][:, j] / p
            law = np.mean([np.interp(cp["s"][j], curvature.s, pk) for pk in curvature.extras["pressure"][k]]) / p
            cells.append(f"s={cp['s'][j]:.0f}: {values.mean():.3f} [{values.min():.2f}, {values.max():.2f}]"
                         f" | {law:.3f}")
        print(f"  {fe.load[i]:.3f} N  " + ";  ".join(cells))


if __name__ == "__main__":
    for case in sys.argv[1:] or list(CASES):
        report(case)
