"""Speed of the layer-wise stick–slip model with n = 25 layers: the paper's FEA cantilever (400 elements) and a
three-point bending test with overhangs (Caruso et al. 2023 strips: 180 mm on a 100 mm span, δ = 0.1 mm,
b = 60 mm, E = 1.7 GPa, μ = 0.55, p = 68 kPa) loaded to 1.5 × its first-slip load.

Run: python benchmarks/bench_layers.py. Prints the wall time of a monotonic cantilever curve (100 load steps,
0 → 5.5 N), of one full load cycle 0 → 1 → 0 → −1 → 0 (100 and 25 steps per segment), and of the three-point curve
(50 steps, 200 and 400 elements), the solver's counters, and the ratios to the 2 s target. The best of `REPEATS`
runs is reported (the machine may be shared).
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
    bending = three_point(25)
    for elements in (200, 400):
        seconds, result = timed(bending, LayersOptions(elements=elements, steps=50))
        report(f"three-point, overhangs 40 mm, {elements} elements", seconds, result)
        print(f"{'':44s} ratio to the cantilever curve: {seconds / monotonic:5.2f}; first slip "
              f"{result.first_slip:.4f} N, deflection at {result.load[-1]:.3f} N: {result.deflection[-1]:.4f} mm")


def three_point(layers: int) -> lj.Problem:
    """Caruso et al.'s strip of `layers` sheets in three-point bending to 1.5 × the first-slip load 2·Q_slip."""
    beam = lj.Beam(length=180.0, width=60.0, height=0.1 * layers, layers=layers, youngs_modulus=1700.0,
                   friction=0.55)
    q_slip = 2 / 3 * 0.55 * 0.068 * beam.area  # Eq. 5
    return lj.Problem(beam=beam, pressure=0.068, loads=lj.Loads(force=-1.5 * 2 * q_slip),
                      support=lj.ThreePointBending(span=100.0))


if __name__ == "__main__":
    main()
