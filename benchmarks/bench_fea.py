"""Run time of the CalculiX model on a small case, beside the continuum model (CLJM) on the same problem, and of
the same stack in three-point bending (span 0.8 L, overhangs, machine force 2 × the tip force).

Usage: python benchmarks/bench_fea.py [--layers 4] [--mesh 1.0] [--force 4.0] [--repeat 1]
Prints wall-clock seconds (ccx needs to be installed; the CLJM line is skipped if layerjam.cljm is absent).
"""

from __future__ import annotations

import argparse
import importlib.util
import time

import layerjam as lj
from layerjam.fea import FeaOptions
from layerjam.fea import solve as solve_fea


def timed(function, repeat: int) -> tuple[float, object]:
    """Best wall time (s) of `repeat` calls and the last result."""
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layers", type=int, default=4)
    parser.add_argument("--mesh", type=float, default=1.0, help="element length, mm")
    parser.add_argument("--force", type=float, default=4.0, help="tip force, N")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    problem = lj.paper_fea(layers=args.layers, tip_force=args.force)
    options = FeaOptions(mesh_size=args.mesh)
    fe_time, fe = timed(lambda: solve_fea(problem, options), args.repeat)
    print(f"paper FEA case, n = {args.layers}, F = {args.force:g} N, FE mesh {args.mesh:g} mm "
          f"({fe.info['elements']} elements, {fe.info['increments']} ccx increments)")
    print(f"calculix  {fe_time:9.3f} s   tip deflection {fe.tip_deflection[-1]:.4f} mm")
    bending = lj.Problem(beam=problem.beam, pressure=problem.pressure, loads=lj.Loads(force=-2 * args.force),
                         support=lj.ThreePointBending(span=0.8 * problem.beam.length))
    bend_time, bent = timed(lambda: solve_fea(bending, options), args.repeat)
    print(f"calculix three-point bending {bend_time:9.3f} s   deflection {bent.deflection[-1]:.4f} mm, "
          f"first slip {bent.first_slip:.4g} N ({bent.info['increments']} increments)")
    if importlib.util.find_spec("layerjam.cljm") is None:
        print("cljm      not importable; no ratio")
        return
    cljm_time, cl = timed(lambda: lj.solve(problem, "cljm"), max(args.repeat, 3))
    print(f"cljm      {cljm_time:9.3f} s   tip deflection {cl.tip_deflection[-1]:.4f} mm")
    print(f"ratio calculix / cljm: {fe_time / cljm_time:.0f}")


if __name__ == "__main__":
    main()
