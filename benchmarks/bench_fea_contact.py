"""The FE reference in large deflection past slip (issue 21): CalculiX NLGEOM under displacement control with the
film over the stepped free end and u_z held on every node, beside the layer-wise model with the vacuum and the
curvature contact laws (`layerjam.fea.reference.compare`).

    python benchmarks/bench_fea_contact.py [--mesh MM] [--stick-slope K] [case ...]
    # cases: fea_n4 fea_n10 fea_n25 experiment outside_n4 outside_n8; --mesh: element length (default 2 mm);
    # --stick-slope: Coulomb stick slope in E/δ (default 10; the experiment on 1 mm with 1 gets to 2.85 N)

Prints, per case, the tip deflection (mm) along the load from the three models with the FE's share of slipping
contact nodes, then the contact pressure p_c/p along the beam at three loads (FE: mean and range over the
interfaces; the curvature law's p_k/p: mean), and the FE's stopping point and run time. Minutes per case (n = 25 and
the experiment: tens of minutes on a shared core).
"""

from __future__ import annotations

import argparse
import dataclasses

import layerjam as lj
from layerjam.fea.reference import OPTIONS, compare


def outside(layers: int) -> lj.Problem:
    """The outside check's stack: L 60, b 15, h 4 mm, E 1000 MPa, μ 0.4, p 80 kPa, tip force to 2 N."""
    beam = lj.Beam(length=60.0, width=15.0, height=4.0, layers=layers, youngs_modulus=1000.0, friction=0.4)
    return lj.Problem(beam=beam, pressure=0.08, loads=lj.Loads((0.0, -2.0)))


CASES = {  # problem, loads of the table (N), three loads of the pressure profiles (N)
    "fea_n4": (lambda: lj.paper_fea(layers=4, tip_force=5.5), (3.0, 3.5, 4.0, 4.25, 4.5, 5.0, 5.5), (4.0, 4.5, 5.5)),
    "fea_n10": (lambda: lj.paper_fea(layers=10, tip_force=5.5), (3.0, 3.5, 4.0, 4.25, 4.5, 4.75, 5.0, 5.25, 5.5),
                (4.0, 4.75, 5.5)),
    "fea_n25": (lambda: lj.paper_fea(layers=25, tip_force=5.5), (3.0, 3.5, 4.0, 4.25, 4.5, 4.75, 5.0, 5.5),
                (3.5, 4.0, 4.75)),
    "experiment": (lambda: lj.paper_experiment(tip_force=4.0), (1.0, 2.0, 2.2, 2.4, 2.6, 2.8, 3.0, 3.5, 4.0),
                   (2.4, 2.6, 2.8)),
    "outside_n4": (lambda: outside(4), (1.0, 1.2, 1.4, 1.6, 1.8, 1.9), (1.4, 1.6, 1.9)),
    "outside_n8": (lambda: outside(8), (1.0, 1.2, 1.4, 1.6, 1.8, 1.9), (1.4, 1.6, 1.9)),
}


def report(name: str, mesh: float, stick_slope: float) -> None:
    make, loads, profile_loads = CASES[name]
    out = compare(make(), loads, profile_loads, dataclasses.replace(OPTIONS, mesh_size=mesh, stick_slope=stick_slope))
    print(f"\n## {name} ({mesh:g} mm, stick slope {stick_slope:g}·E/δ): FE stopped at {out.stopped_at:.3f} N "
          f"({out.error or 'end of path'}), {out.seconds:.0f} s")
    print("| load (N) | FE | slipping | vacuum | curvature | FE − vac | FE − curv |")
    print("|---|---|---|---|---|---|---|")
    for load, fe, share, vacuum, curvature in out.rows:
        print(f"| {load:.3f} | {fe:.4f} | {share:.0%} | {vacuum:.4f} | {curvature:.4f} | {fe / vacuum - 1:+.1%} | "
              f"{fe / curvature - 1:+.1%} |")
    print("\ncontact pressure p_c/p at s (mm): FE mean [min, max] over interfaces | curvature law p_k/p mean")
    for load, s, mean, low, high, law in out.profiles:
        print(f"  {load:.3f} N  s = {s:4.0f}: {mean:.3f} [{low:.2f}, {high:.2f}] | {law:.3f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="the FE reference past slip in large deflection beside layers")
    parser.add_argument("cases", nargs="*", help="cases (default: all): " + " ".join(CASES))
    parser.add_argument("--mesh", type=float, default=OPTIONS.mesh_size, help="element length along the beam, mm")
    parser.add_argument("--stick-slope", type=float, default=OPTIONS.stick_slope, help="Coulomb stick slope, E/δ")
    args = parser.parse_args()
    if set(args.cases) - set(CASES):
        parser.error(f"unknown case {sorted(set(args.cases) - set(CASES))[0]!r}; cases: {' '.join(CASES)}")
    for case in args.cases or list(CASES):
        report(case, args.mesh, args.stick_slope)
