"""Speed of the layer-wise model in large geometry on the paper's FEA case, n = 25 sheets, 400 elements, beside
the small-geometry model on the same mesh.

Run: python benchmarks/bench_large.py. Prints the wall time of a monotonic curve 0 → 5.5 N (50 load steps, the
large-geometry default of the validation runs; 100 steps for comparison) under both contact laws, the solver's
counters and the ratio to the 5 s target. The best of `REPEATS` runs is reported (the machine may be shared).
"""

from __future__ import annotations

import time

import layerjam as lj
from layerjam import cases
from layerjam.layers import LayersOptions

TARGET_S = 5.0
REPEATS = 2


def timed(problem, options) -> tuple[float, lj.Result]:
    best, result = float("inf"), None
    for _ in range(REPEATS):
        started = time.perf_counter()
        result = lj.solve(problem, "layers", options)
        best = min(best, time.perf_counter() - started)
    return best, result


def main() -> None:
    problem = cases.paper_fea(layers=25)
    print(f"layers model, paper FEA case, n = 25, 400 elements, 0 → 5.5 N (target {TARGET_S:g} s per curve, "
          f"best of {REPEATS})")
    for geometry, contact, steps in (("small", "vacuum", 100), ("large", "vacuum", 50), ("large", "vacuum", 100),
                                     ("large", "curvature", 50)):
        options = LayersOptions(geometry=geometry, contact_pressure=contact, elements=400, steps=steps)
        seconds, result = timed(problem, options)
        info = result.info
        print(f"{geometry:>5s} geometry, {contact:>9s} contact, {steps:3d} steps: {seconds:6.2f} s "
              f"({seconds / TARGET_S:4.2f} × target)  {info['newton_iterations']:4d} Newton iterations  "
              f"{info['factorisations']:4d} factorisations  tip deflection {result.deflection[-1]:8.4f} mm")


if __name__ == "__main__":
    main()
