"""Speed of the layer-wise model on the paper's FEA case, n = 25 sheets, 400 elements, 0 → 5.5 N: both contact
laws side by side, in large geometry (issue 10's target: under 5 s per monotonic curve) and in small geometry;
then on two rollers (Caruso et al.'s strips, examples/three_point_caruso.toml, to 8.1 N, 200 elements, 18 steps),
small and large geometry side by side.

Run: python benchmarks/bench_large.py. Prints the wall and CPU time of a monotonic curve (50 load steps, the
default and that of the validation runs; 100 steps for comparison in large geometry), the solver's counters, the
ratio to the 5 s target and the ratio of the curvature law's time to the vacuum law's. The best of `REPEATS` runs
is reported (the machine may be shared: the CPU time is the steadier figure).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import layerjam as lj
from layerjam import cases
from layerjam.config import load_case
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
    rollers()


def rollers() -> None:
    """Caruso's strips to 8.1 N: large over small geometry, per contact law."""
    case = load_case(Path(__file__).resolve().parents[1] / "examples" / "three_point_caruso.toml").problem
    problem = dataclasses.replace(case, path=(0.0, 0.9), profile_load_factors=())
    print("two rollers, Caruso's strips (n = 20), 0 → 8.1 N, 200 elements, 18 steps")
    for contact in ("vacuum", "curvature"):
        times = {}
        for geometry in ("small", "large"):
            options = LayersOptions(geometry=geometry, contact_pressure=contact, elements=200, steps=18)
            wall, cpu, result = timed(problem, options)
            times[geometry] = wall
            print(f"{geometry:>5s} geometry, {contact:>9s} contact: {wall:6.2f} s wall {cpu:6.2f} s CPU  "
                  f"{result.info['newton_iterations']:4d} Newton iterations  deflection {result.deflection[-1]:7.4f} "
                  "mm")
        print(f"      {contact}: large / small = {times['large'] / times['small']:4.2f}")


if __name__ == "__main__":
    main()
