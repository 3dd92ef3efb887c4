"""Speed of the layer-wise stick–slip model on the paper's FEA case with n = 25 layers and 400 elements.

Run: python benchmarks/bench_layers.py. Prints the wall time of a monotonic curve (100 load steps, 0 → 5.5 N)
and of one full load cycle 0 → 1 → 0 → −1 → 0 (100 and 25 steps per segment), the solver's counters, and the
ratios to the 2 s target. The best of `REPEATS` runs is reported (the machine may be shared).
"""

from __future__ import annotations

import time

import layerjam as lj
from layerjam import cases
from layerjam.layers import LayersOptions

TARGET_S = 2.0
REPEATS = 3


def timed(problem, options) -> tuple[float, lj.Result]:
    best, result = float("inf"), None
    for _ in range(REPEATS):
        started = time.perf_counter()
        result = lj.solve(problem, "layers", options)
        best = min(best, time.perf_counter() - started)
    return best, result


def report(label: str, seconds: float, result: lj.Result) -> None:
    info = result.info
    print(f"{label:<44s} {seconds:7.3f} s  {seconds / TARGET_S:5.2f} × target  {result.steps - 1:4d} steps  "
          f"{info['newton_iterations']:4d} Newton iterations  {info['factorisations']:4d} factorisations  "
          f"{1e3 * seconds / (result.steps - 1):6.2f} ms/step")


def main() -> None:
    print(f"layers model, paper FEA case, n = 25, 400 elements (target {TARGET_S:g} s each, best of {REPEATS})")
    monotonic, curve = timed(cases.paper_fea(layers=25), LayersOptions(elements=400, steps=100))
    report("monotonic 0 → 5.5 N, 100 steps", monotonic, curve)
    cycle_path = (0.0, 1.0, 0.0, -1.0, 0.0)
    for steps in (100, 25):
        seconds, cycle = timed(cases.paper_fea(layers=25, path=cycle_path), LayersOptions(elements=400, steps=steps))
        report(f"cycle 0 → 1 → 0 → −1 → 0, {steps} steps/segment", seconds, cycle)
        print(f"{'':44s} ratio to the monotonic curve: {seconds / monotonic:5.2f}")
    print(f"tip deflection at 5.5 N: {curve.tip_deflection[-1]:.4f} mm; dofs {curve.info['dofs']}, "
          f"half-bandwidth {curve.info['half_bandwidth']}")


if __name__ == "__main__":
    main()
