"""Speed of the layer-wise model on the paper's FEA case, n = 25 sheets, 400 elements, 0 → 5.5 N: both contact
laws side by side, in large geometry (issue 10's target: under 5 s per monotonic curve) and in small geometry.

Run: python benchmarks/bench_large.py. Prints the wall and CPU time of a monotonic curve (50 load steps, the
default and that of the validation runs; 100 steps for comparison in large geometry), the solver's counters, the
ratio to the 5 s target and the ratio of the curvature law's time to the vacuum law's. The best of `REPEATS` runs
is reported (the machine may be shared: the CPU time is the steadier figure).
"""

from __future__ import annotations

import time

import layerjam as lj
from layerjam import cases
from layerjam.layers import LayersOptions

TARGET_S = 5.0
REPEATS = 2


def timed(problem, options) -> tuple[float, float, lj.Result]:
    """(best wall time, best CPU time, result) of `REPEATS` runs, s."""
    wall, cpu, result = float("inf"), float("inf"), None
    for _ in range(REPEATS):
        started, clock = time.perf_counter(), time.process_time()
        result = lj.solve(problem, "layers", options)
        wall, cpu = min(wall, time.perf_counter() - started), min(cpu, time.process_time() - clock)
    return wall, cpu, result


def main() -> None:
    problem = cases.paper_fea(layers=25)
    print(f"layers model, paper FEA case, n = 25, 400 elements, 0 → 5.5 N (target {TARGET_S:g} s per curve, "
          f"best of {REPEATS})")
    for geometry, steps in (("small", 50), ("large", 50), ("large", 100)):
        times = {}
        for contact in ("vacuum", "curvature"):
            options = LayersOptions(geometry=geometry, contact_pressure=contact, elements=400, steps=steps)
            wall, cpu, result = timed(problem, options)
            times[contact] = wall
            info = result.info
            print(f"{geometry:>5s} geometry, {contact:>9s} contact, {steps:3d} steps: {wall:6.2f} s wall "
                  f"{cpu:6.2f} s CPU ({wall / TARGET_S:4.2f} × target)  {info['newton_iterations']:4d} Newton "
                  f"iterations  {info['factorisations']:4d} factorisations  tip deflection "
                  f"{result.deflection[-1]:8.4f} mm")
        print(f"{'':>5s} {geometry} geometry, {steps} steps: curvature / vacuum = "
              f"{times['curvature'] / times['vacuum']:4.2f}")


if __name__ == "__main__":
    main()
